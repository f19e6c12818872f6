//! `ridechaos autocorr`: autocorrelation of one coordinate over the kept window.

use anyhow::Result;
use clap::Args;
use ridechaos_core::analysis::autocorr::autocorrelation;
use ridechaos_core::Linearized;
use ridechaos_plot::{autocorrelation as autocorrelation_figure, Curve, FigureSpec};
use serde_json::json;

use crate::args::SimArgs;
use crate::args::{FigureArgs, SystemArgs};
use crate::bad_input;
use ridechaos::limits::{check_kept, check_samples_per_period, check_series_work, Need};
use ridechaos::output::Output;
use ridechaos::system::{with_system, Analysis, Model};

/// Options of `autocorr`.
///
/// `autocorr.csv` holds the normalised biased autocorrelation `R(lag)` of --coord (mean
/// removed, `R(0) = 1`). The decorrelation time is the first lag after which `|R|` stays
/// below --threshold (0.1) up to --max-lag.
#[derive(Debug, Args)]
pub struct AutocorrArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Coordinate analysed [default: z_s for the vehicle, the first state otherwise].
    #[arg(long, value_name = "NAME")]
    pub coord: Option<String>,
    /// Largest lag in seconds [default: 20 periods].
    #[arg(long, value_name = "SECONDS")]
    pub max_lag: Option<f64>,
    /// Samples per period of the analysed series.
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub samples_per_period: u64,
    /// Level of |R| that defines the decorrelation time.
    #[arg(long, value_name = "X", default_value_t = 0.1)]
    pub threshold: f64,
    #[command(flatten)]
    pub figure: FigureArgs,
}

pub fn run(args: &AutocorrArgs) -> Result<()> {
    with_system(&args.sim.options(), args.system.system, Autocorr(args))
}

struct Autocorr<'a>(&'a AutocorrArgs);

impl Analysis for Autocorr<'_> {
    type Output = ();

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> Result<()> {
        let args = self.0;
        let coord = model.coord(args.coord.as_deref())?;
        let spp = args.samples_per_period;
        check_samples_per_period(spp, 1)?;
        check_kept(
            model.setup.periods,
            &[Need::one_period("an autocorrelation")],
        )?;
        check_series_work(
            &model.setup,
            model.period(),
            spp,
            N,
            1.0,
            &format!("--samples-per-period {spp}"),
        )?;
        if !(args.threshold > 0.0 && args.threshold < 1.0) {
            return Err(bad_input(format!(
                "--threshold {}: must lie in (0, 1)",
                args.threshold
            )));
        }
        let period = model.period();
        let dt = period / spp as f64;
        let max_lag_s = args.max_lag.unwrap_or(20.0 * period);
        let samples = (model.setup.periods * spp) as usize + 1;
        let window_s = model.setup.periods as f64 * period;
        if !(max_lag_s.is_finite() && max_lag_s > 0.0 && max_lag_s < window_s) {
            return Err(bad_input(format!(
                "--max-lag {max_lag_s}: must be positive and shorter than the kept window of {window_s} s (raise --periods)"
            )));
        }
        let max_lag = ((max_lag_s / dt).round() as usize).clamp(1, samples - 1);
        let output = Output::begin_for(&args.sim.options(), "autocorr")?;
        let (trajectory, contact) = model.simulate_with_contact(&model.window(spp));
        let trajectory = trajectory?;
        let name = &model.names[coord];
        super::refuse_at_rest("autocorrelation", name, &trajectory, coord)?;
        let series: Vec<f64> = trajectory.states.iter().map(|y| y[coord]).collect();
        let acf = autocorrelation(&series, dt, max_lag)
            .map_err(|e| anyhow::anyhow!("autocorrelation of {name}: {e}"))?;
        let header = vec!["lag_s".to_string(), "r".to_string()];
        let rows: Vec<Vec<f64>> = acf
            .lag_s
            .iter()
            .zip(&acf.r)
            .map(|(l, r)| vec![*l, *r])
            .collect();
        output.write_csv("autocorr.csv", &header, &rows)?;
        if let Some(path) = args.figure.path(&output, "autocorr")? {
            let spec = FigureSpec::new(
                path,
                format!("Autocorrelation of {}", model.names[coord]),
                "lag (s)",
                format!("R of {}", model.names[coord]),
            );
            autocorrelation_figure(
                &spec,
                &[Curve::new(&model.names[coord], &acf.lag_s, &acf.r)],
            )?;
        }
        let decorrelation = acf.decorrelation_time(args.threshold);
        let zero = acf.first_zero_crossing();
        let elapsed = output.elapsed_s();
        let path = model.commit(
            output,
            json!({
                "command": "autocorr",
                "columns": header,
                "coord": model.names[coord],
                "samples_per_period": spp,
                "max_lag_s": acf.lag_s.last(),
                "figure": args.figure.name("autocorr"),
            }),
        )?;
        if model.setup.json {
            super::print_json_with_contact(
                &model,
                json!({
                    "decorrelation_time_s": decorrelation,
                    "decorrelation_threshold": args.threshold,
                    "first_zero_crossing_s": zero,
                    "max_lag_s": acf.lag_s.last(),
                    "variance": acf.variance,
                    "out": path,
                    "elapsed_s": elapsed,
                }),
                contact.as_ref(),
            );
        } else {
            eprintln!(
                "|R| stays below {} from lag {} s; first zero crossing at {} s; wrote {}",
                args.threshold,
                decorrelation.map_or("(not within --max-lag)".into(), |t| format!("{t:.4}")),
                zero.map_or("(none)".into(), |t| format!("{t:.4}")),
                path.display()
            );
            super::print_contact(contact.as_ref());
        }
        Ok(())
    }
}

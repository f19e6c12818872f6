//! `ridechaos modes`: the body's heave, pitch and roll side by side (the paper's
//! "nonlinear normal modes").

use anyhow::Result;
use clap::Args;
use ridechaos_core::Linearized;
use ridechaos_plot::{modes as modes_figure, FigureSpec};
use serde_json::{json, Map, Value};

use crate::args::SimArgs;
use crate::args::{FigureArgs, SystemArgs};
use crate::bad_input;
use ridechaos::limits::{check_kept, check_samples_per_period, check_series_work, Need};
use ridechaos::output::Output;
use ridechaos::system::{with_system, Analysis, Model, SystemName};

/// Options of `modes`.
///
/// Writes `modes.csv` (`t, z_s, theta, phi`: heave in m, pitch and roll in rad) over the
/// kept window. The vehicle only.
#[derive(Debug, Args)]
pub struct ModesArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Samples per forcing period.
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub samples_per_period: u64,
    #[command(flatten)]
    pub figure: FigureArgs,
}

pub fn run(args: &ModesArgs) -> Result<()> {
    if args.system.system != SystemName::Vehicle {
        return Err(bad_input(format!(
            "--system {}: `modes` shows the vehicle body's heave, pitch and roll; use --system vehicle",
            args.system.system.as_str()
        )));
    }
    with_system(&args.sim.options(), args.system.system, Modes(args))
}

struct Modes<'a>(&'a ModesArgs);

/// The modes: state name and axis label with units.
const MODES: [(&str, &str); 3] = [
    ("z_s", "heave z_s (m)"),
    ("theta", "pitch θ (rad)"),
    ("phi", "roll φ (rad)"),
];

impl Analysis for Modes<'_> {
    type Output = ();

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> Result<()> {
        let args = self.0;
        let spp = args.samples_per_period;
        check_samples_per_period(spp, 1)?;
        check_kept(model.setup.periods, &[Need::one_period("the modes")])?;
        check_series_work(
            &model.setup,
            model.period(),
            spp,
            N,
            1.0,
            &format!("--samples-per-period {spp}"),
        )?;
        let indices: Vec<usize> = MODES
            .iter()
            .map(|(name, _)| model.coord(Some(name)))
            .collect::<Result<_>>()?;
        let output = Output::begin_for(&args.sim.options(), "modes")?;
        let (trajectory, contact) = model.simulate_with_contact(&model.window(spp));
        let trajectory = trajectory?;
        let series: Vec<Vec<f64>> = indices
            .iter()
            .map(|&i| trajectory.states.iter().map(|y| y[i]).collect())
            .collect();
        let header: Vec<String> = std::iter::once("t")
            .chain(MODES.iter().map(|(n, _)| *n))
            .map(String::from)
            .collect();
        let rows: Vec<Vec<f64>> = trajectory
            .times
            .iter()
            .enumerate()
            .map(|(n, t)| {
                std::iter::once(*t)
                    .chain(series.iter().map(|s| s[n]))
                    .collect()
            })
            .collect();
        output.write_csv("modes.csv", &header, &rows)?;
        if let Some(path) = args.figure.path(&output, "modes")? {
            let spec = FigureSpec::new(path, "Body heave, pitch and roll", "t (s)", "")
                .with_size(1000, 900);
            modes_figure(
                &spec,
                &trajectory.times,
                [
                    (MODES[0].1, &series[0]),
                    (MODES[1].1, &series[1]),
                    (MODES[2].1, &series[2]),
                ],
            )?;
        }
        let mut rms = Map::new();
        let mut range = Map::new();
        for ((name, _), s) in MODES.iter().zip(&series) {
            let mean = s.iter().sum::<f64>() / s.len() as f64;
            let var = s.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / s.len() as f64;
            let (lo, hi) = s
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(*v), hi.max(*v))
                });
            rms.insert(name.to_string(), json!(var.sqrt()));
            range.insert(name.to_string(), json!(hi - lo));
        }
        let elapsed = output.elapsed_s();
        let path = model.commit(
            output,
            json!({
                "command": "modes",
                "columns": header,
                "samples_per_period": spp,
                "figure": args.figure.name("modes"),
            }),
        )?;
        if model.setup.json {
            super::print_json_with_contact(
                &model,
                json!({
                    "samples": rows.len(),
                    "rms_about_mean": Value::Object(rms),
                    "peak_to_peak": Value::Object(range),
                    "out": path,
                    "elapsed_s": elapsed,
                }),
                contact.as_ref(),
            );
        } else {
            eprintln!("wrote {} ({} samples)", path.display(), rows.len());
            super::print_contact(contact.as_ref());
        }
        Ok(())
    }
}

//! `ridechaos classify`: the verdict on the motion, with its evidence.

use std::time::Instant;

use anyhow::Result;
use clap::Args;
use ridechaos_core::analysis::classify::{
    classify_trajectory, Classification, ClassifySettings, Indicators,
};
use ridechaos_core::analysis::spectrum::{periodogram, PeriodogramParams};
use ridechaos_core::Linearized;
use ridechaos_plot::{four_panel, FigureSpec, FourPanel, VLine};
use serde_json::{json, Value};

use super::print_json;
use crate::args::SimArgs;
use crate::args::{FigureArgs, SystemArgs};
use crate::progress::Progress;
use ridechaos::limits::{check_kept, check_samples_per_period, check_series_work, Need};
use ridechaos::output::Output;
use ridechaos::system::{with_system, Analysis, Model, Rate};

/// Options of `classify`.
///
/// The verdict comes from the stroboscopic section (period detection, then the 0-1 test),
/// refined by the maximal Lyapunov exponent over the kept window and the spectral lines of
/// --coord. Without --out nothing is written; with --out the folder holds
/// `classification.json` and a four-panel figure of --coord (time series, phase portrait,
/// spectrum, Poincare map); its time-series and phase-portrait panels show the last 20
/// periods. For the vehicle the summary adds the tyre law (`tyre_contact`) and the contact
/// statistics per wheel over the kept window (`contact`: `airborne_fraction`, `flights`,
/// `longest_flight_s`, `tension_fraction`), as every analysis of the vehicle does.
#[derive(Debug, Args)]
pub struct ClassifyArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Observable of the 0-1 test and the spectrum [default: z_s for the vehicle, the first
    /// state otherwise].
    #[arg(long, value_name = "NAME")]
    pub coord: Option<String>,
    /// Decide from the section (and the 0-1 test) only, without the maximal exponent.
    #[arg(long)]
    pub no_lyapunov: bool,
    /// Samples per period of the series used for the spectrum.
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub samples_per_period: u64,
    #[command(flatten)]
    pub figure: FigureArgs,
}

pub fn run(args: &ClassifyArgs) -> Result<()> {
    with_system(
        &ridechaos::system::long_window(&args.sim.options(), args.system.system),
        args.system.system,
        Classify(args),
    )
}

struct Classify<'a>(&'a ClassifyArgs);

/// Periods shown in the time-series and phase-portrait panels of the figure.
const FIGURE_PERIODS: u64 = 20;

impl Analysis for Classify<'_> {
    type Output = ();

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> Result<()> {
        let args = self.0;
        let started = Instant::now();
        let coord = model.coord(args.coord.as_deref())?;
        let spp = args.samples_per_period;
        check_samples_per_period(spp, 2)?;
        // The exponent decides between quasi-periodic and chaotic when computed; without
        // it, the 0-1 test must be able to run.
        let needs = if args.no_lyapunov {
            vec![Need::classifier_periods(), Need::zero_one_test()]
        } else {
            vec![Need::classifier_periods(), Need::lyapunov_blocks(1)]
        };
        check_kept(model.setup.periods, &needs)?;
        // The exponent integrates the kept window again with a tangent vector (about three
        // times the cost of a step of the state alone).
        let kept_share = model.setup.periods as f64
            / (model.setup.transient as f64 + model.setup.periods as f64).max(1.0);
        let cost = if args.no_lyapunov {
            1.0
        } else {
            1.0 + 3.0 * kept_share
        };
        check_series_work(
            &model.setup,
            model.period(),
            spp,
            N,
            cost,
            &format!("--samples-per-period {spp}"),
        )?;
        let output = match &args.sim.out {
            Some(_) => Some(Output::begin_for(&args.sim.options(), "classify")?),
            None => None,
        };
        let settings = ClassifySettings {
            observable: coord,
            observable_rate: match model.rate(coord) {
                Rate::State(j) => Some(j),
                Rate::Derivative => None,
            },
            ..ClassifySettings::default()
        };
        let indicators = Indicators {
            lyapunov: !args.no_lyapunov,
            spectrum: true,
        };
        let window = model.window(spp);
        let progress = Progress::spinner(
            &format!(
                "classifying: {} + {} periods{}",
                model.setup.transient,
                model.setup.periods,
                if args.no_lyapunov {
                    ""
                } else {
                    ", then the exponent"
                }
            ),
            model.setup.json,
        );
        let (trajectory, contact) = model.simulate_with_contact(&window);
        let classification = match &trajectory {
            Ok(tr) => classify_trajectory(
                &model.system,
                &model.setup.integrator,
                tr,
                &window,
                &settings,
                indicators,
            ),
            Err(e) => Classification::diverged(e),
        };
        progress.finish();
        let mut summary = serde_json::to_value(&classification)?;
        model.note_contact(&mut summary, contact.as_ref());

        let mut path = None;
        if let Some(output) = output {
            std::fs::write(
                output.file("classification.json")?,
                serde_json::to_string_pretty(&summary)? + "\n",
            )?;
            let mut figure = None;
            if let (Ok(tr), Some(fig)) = (&trajectory, args.figure.path(&output, "classify")?) {
                let x: Vec<f64> = tr.states.iter().map(|y| y[coord]).collect();
                // The time-series and phase-portrait panels show the last periods only, so that
                // single oscillations stay visible; spectrum and section use the whole window.
                let shown_from = x.len().saturating_sub((FIGURE_PERIODS * spp) as usize + 1);
                let t = &tr.times[shown_from..];
                let derivative = |ts: &[f64], ys: &[[f64; N]]| -> Vec<f64> {
                    ts.iter()
                        .zip(ys)
                        .map(|(t, y)| model.system.rhs(*t, y)[coord])
                        .collect()
                };
                let x_dot = derivative(&tr.times, &tr.states);
                let samples = (model.setup.periods * spp) as usize;
                let dt = tr.period / spp as f64;
                let spectrum = periodogram(&x[..samples], dt, &PeriodogramParams::default())?;
                let forcing = model.forcing_hz();
                let max_hz = forcing.map_or(0.5 / dt, |f| (4.5 * f).min(0.5 / dt));
                let shown = spectrum.freq_hz.partition_point(|&f| f <= max_hz).max(2);
                let db = spectrum.psd_db();
                let markers: Vec<VLine<'_>> =
                    forcing.map(|f| VLine::new(f, "f")).into_iter().collect();
                let section_x: Vec<f64> = tr.section.iter().map(|y| y[coord]).collect();
                let section_x_dot = derivative(&tr.section_times, &tr.section);
                let title = format!(
                    "{} of --system {}: {}",
                    model.names[coord],
                    model.name.as_str(),
                    verdict_text(&classification)
                );
                let spec = FigureSpec::new(fig, title, "", "").with_size(1400, 1000);
                four_panel(
                    &spec,
                    &FourPanel {
                        name: &model.names[coord],
                        unit: model.unit(coord).unwrap_or("1"),
                        t,
                        x: &x[shown_from..],
                        x_dot: &x_dot[shown_from..],
                        freq: &spectrum.freq_hz[..shown],
                        power_db: &db[..shown],
                        spectrum_markers: &markers,
                        section_x: &section_x,
                        section_x_dot: &section_x_dot,
                    },
                )?;
                figure = args.figure.name("classify");
            }
            path = Some(model.commit(
                output,
                json!({
                    "command": "classify",
                    "coord": model.names[coord],
                    "indicators": indicators,
                    "settings": settings,
                    "samples_per_period": spp,
                    "figure": figure,
                }),
            )?);
        }

        if model.setup.json {
            if let Value::Object(map) = &mut summary {
                map.insert("elapsed_s".into(), json!(started.elapsed().as_secs_f64()));
                if let Some(p) = &path {
                    map.insert("out".into(), json!(p));
                }
            }
            print_json(&summary);
        } else {
            println!("{}", model.context());
            print_summary(&model.names[coord], &classification);
            super::print_contact(contact.as_ref());
            if let Some(p) = &path {
                eprintln!("wrote {}", p.display());
            }
        }
        Ok(())
    }
}

fn verdict_text(c: &Classification) -> String {
    match c.period {
        Some(k) => format!("{} (period {k})", c.verdict.name()),
        None => c.verdict.name().to_string(),
    }
}

fn print_summary(coord: &str, c: &Classification) {
    let e = &c.evidence;
    println!("verdict: {}", verdict_text(c));
    if let Some(x) = &e.exponent {
        println!(
            "maximal Lyapunov exponent: {:.6} 1/s (block mean {:.6} +- {:.6}; {}; {})",
            x.running_estimate,
            x.block_mean,
            x.standard_error,
            if x.converged {
                "converged"
            } else {
                "not converged"
            },
            if x.positive {
                "significantly positive"
            } else {
                "not significantly positive"
            }
        );
    }
    println!(
        "section: {} points{}",
        e.section_points,
        e.distinct_section_points
            .map_or(String::new(), |d| format!(", {d} distinct"))
    );
    if let Some(k) = e.zero_one_k {
        println!("0-1 test on {coord}: K = {k:.3}");
    }
    if let (Some(n), Some(b)) = (e.spectral_lines, e.broadband_fraction) {
        println!("spectrum of {coord}: {n} significant lines, broadband fraction {b:.3}");
    }
    if let Some(r) = e.rotation_number {
        println!("rotation number: {r:.6} turns per period");
    }
    if let Some(t) = e.diverged_at {
        println!("diverged at t = {} s", ridechaos::limits::num(t));
    }
    for note in &e.notes {
        println!("note: {note}");
    }
}

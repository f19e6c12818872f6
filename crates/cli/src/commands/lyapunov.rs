//! `ridechaos lyapunov`: the maximal exponent (or the first K) with its running estimate.

use anyhow::{anyhow, Result};
use clap::Args;
use ridechaos_core::analysis::lyapunov::{
    exponents, max_exponent, max_exponent_two_trajectories, LyapunovSettings,
};
use ridechaos_core::Linearized;
use ridechaos_plot::{lyapunov as lyapunov_figure, Curve, FigureSpec};
use serde_json::json;

use crate::args::SimArgs;
use crate::args::{FigureArgs, SystemArgs};
use crate::bad_input;
use crate::progress::Progress;
use ridechaos::limits::{check_kept, check_series_work, Need};
use ridechaos::output::Output;
use ridechaos::system::{with_system, Analysis, Model};

/// Options of `lyapunov`.
///
/// The tangent method: the linearised flow carries one tangent vector (K with --spectrum,
/// re-orthonormalised by Gram-Schmidt) renormalised every --renormalise-every periods; the
/// running estimate is the accumulated log growth divided by the time since the end of the
/// transient. Exponents are in 1/s. `lyapunov.csv` has columns `t` (s since the end of the
/// transient), `mle_per_s`, then `lambda_1..lambda_K` with --spectrum K, and
/// `mle_two_trajectory_per_s` with --check.
#[derive(Debug, Args)]
pub struct LyapunovArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Compute the first K exponents instead of the maximal one only.
    #[arg(long, value_name = "K")]
    pub spectrum: Option<usize>,
    /// Also estimate the maximal exponent from two nearby trajectories (no Jacobian).
    #[arg(long)]
    pub check: bool,
    /// Initial and reset separation of the two trajectories of --check (state units).
    #[arg(long, value_name = "D", default_value_t = 1e-8)]
    pub separation: f64,
    /// Periods between renormalisations.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub renormalise_every: u64,
    /// Seed of the initial tangent directions.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub figure: FigureArgs,
}

pub fn run(args: &LyapunovArgs) -> Result<()> {
    with_system(
        &ridechaos::system::long_window(&args.sim.options(), args.system.system),
        args.system.system,
        Lyapunov(args),
    )
}

struct Lyapunov<'a>(&'a LyapunovArgs);

impl Analysis for Lyapunov<'_> {
    type Output = ();

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> Result<()> {
        let args = self.0;
        let dim = model.dim();
        if let Some(k) = args.spectrum {
            if k == 0 || k > dim || k > M - 1 {
                return Err(bad_input(format!(
                    "--spectrum {k}: must lie between 1 and {} (the state dimension)",
                    dim.min(M - 1)
                )));
            }
        }
        if args.renormalise_every == 0 {
            return Err(bad_input("--renormalise-every must be at least 1"));
        }
        check_kept(
            model.setup.periods,
            &[Need::lyapunov_blocks(args.renormalise_every)],
        )?;
        if args.check && !(args.separation.is_finite() && args.separation > 0.0) {
            return Err(bad_input(format!(
                "--separation {}: must be positive",
                args.separation
            )));
        }
        // Each tangent vector costs about two steps of the state; --check integrates a
        // second trajectory.
        let vectors = args.spectrum.unwrap_or(1) as f64;
        let cost = 1.0 + 2.0 * vectors + if args.check { 1.0 } else { 0.0 };
        check_series_work(&model.setup, model.period(), 0, 0, cost, "")?;
        let output = Output::begin_for(&args.sim.options(), "lyapunov")?;
        let progress = Progress::spinner(
            &format!(
                "integrating {} + {} periods with {} tangent vector{}",
                model.setup.transient,
                model.setup.periods,
                args.spectrum.unwrap_or(1),
                if args.spectrum.unwrap_or(1) > 1 {
                    "s"
                } else {
                    ""
                }
            ),
            model.setup.json,
        );
        let settings = LyapunovSettings {
            integrator: model.setup.integrator,
            transient_periods: model.setup.transient,
            periods: model.setup.periods,
            renormalise_every: args.renormalise_every,
            max_step: f64::INFINITY,
            seed: args.seed,
        };
        let estimate = || match args.spectrum {
            Some(k) => exponents::<S, N, M>(&model.system, model.y0, k, &settings),
            None => max_exponent(&model.system, model.y0, &settings),
        };
        // The exponents integrate a tangent state: the contact comes from the state alone,
        // on another thread when there is one.
        let (result, contact) = if model.setup.threads >= 2 {
            std::thread::scope(|scope| {
                let contact = scope.spawn(|| model.contact_over_window());
                let result = estimate();
                (result, contact.join())
            })
        } else {
            (estimate(), Ok(model.contact_over_window()))
        };
        let result = result?;
        let contact = contact.map_err(|_| anyhow!("the contact tally panicked"))?;
        let check = if args.check {
            Some(max_exponent_two_trajectories(
                &model.system,
                model.y0,
                args.separation,
                &settings,
            )?)
        } else {
            None
        };

        progress.finish();
        let mut header = vec!["t".to_string(), "mle_per_s".to_string()];
        if let Some(k) = args.spectrum {
            header.extend((1..=k).map(|i| format!("lambda_{i}")));
        }
        if check.is_some() {
            header.push("mle_two_trajectory_per_s".to_string());
        }
        let rows: Vec<Vec<f64>> = result
            .times
            .iter()
            .enumerate()
            .map(|(n, t)| {
                let mut row = vec![*t, result.running[0][n]];
                if args.spectrum.is_some() {
                    row.extend(result.running.iter().map(|r| r[n]));
                }
                if let Some(c) = &check {
                    row.push(c.running[0].get(n).copied().unwrap_or(f64::NAN));
                }
                row
            })
            .collect();
        output.write_csv("lyapunov.csv", &header, &rows)?;

        if let Some(path) = args.figure.path(&output, "lyapunov")? {
            let names: Vec<String> = match args.spectrum {
                Some(_) => (1..=result.running.len())
                    .map(|i| format!("λ{i} (tangent, QR)"))
                    .collect(),
                None => vec!["λ1 (tangent)".to_string()],
            };
            let mut curves: Vec<Curve<'_>> = names
                .iter()
                .zip(&result.running)
                .map(|(name, r)| Curve::new(name, &result.times, r))
                .collect();
            if let Some(c) = &check {
                curves.push(Curve::new("λ1 (two trajectories)", &c.times, &c.running[0]));
            }
            let title = format!(
                "Running Lyapunov estimate{} of --system {}",
                if curves.len() > 1 { "s" } else { "" },
                model.name.as_str()
            );
            let spec = FigureSpec::new(
                path,
                title,
                "t since the transient (s)",
                "running estimate (1/s)",
            );
            lyapunov_figure(&spec, &curves)?;
        }

        let c = &result.convergence;
        let elapsed = output.elapsed_s();
        let path = model.commit(
            output,
            json!({
                "command": "lyapunov",
                "columns": header,
                "method": result.method,
                "renormalise_every": args.renormalise_every,
                "seed": args.seed,
                "exponents_per_s": result.exponents,
                "figure": args.figure.name("lyapunov"),
            }),
        )?;
        let two = check.as_ref().map(|c| c.maximal());
        if model.setup.json {
            super::print_json_with_contact(
                &model,
                json!({
                    "mle_per_s": result.maximal(),
                    "exponents_per_s": result.exponents,
                    "converged": c.converged,
                    "block_mean_per_s": finite(c.block_mean),
                    "standard_error_per_s": finite(c.standard_error),
                    "mle_two_trajectory_per_s": two,
                    "out": path,
                    "elapsed_s": elapsed,
                }),
                contact.as_ref(),
            );
        } else {
            let list: Vec<String> = result.exponents.iter().map(|e| format!("{e:.5}")).collect();
            eprintln!(
                "exponents (1/s): {}; block mean {:.5} +- {:.5}; {}{}; wrote {}",
                list.join(", "),
                c.block_mean,
                c.standard_error,
                if c.converged {
                    "converged"
                } else {
                    "not converged"
                },
                two.map_or(String::new(), |m| format!("; two-trajectory {m:.5}")),
                path.display()
            );
            super::print_contact(contact.as_ref());
        }
        Ok(())
    }
}

/// `None` (JSON null) for a NaN.
fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

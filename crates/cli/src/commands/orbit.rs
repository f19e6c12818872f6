//! `ridechaos orbit`: a periodic orbit by Newton shooting, with its Floquet multipliers.

use std::time::Instant;

use anyhow::Result;
use clap::Args;
use ridechaos::output::Output;
use ridechaos::system::{with_system, Analysis, Model};
use ridechaos_core::integrate::integrate;
use ridechaos_core::integrate::Stepper;
use ridechaos_core::periodic::{find_periodic_orbit, PeriodicOrbit, ShootingSettings};
use ridechaos_core::simulation::time_scale;
use ridechaos_core::Linearized;
use serde_json::{json, Map, Value};

use super::print_json;
use crate::args::{SimArgs, SystemArgs};
use crate::bad_input;

/// Options of `orbit`.
///
/// Newton shooting on the K-th iterate of the stroboscopic map `P` (the state advanced by
/// K forcing periods): each step solves `(M - I) dy = -(P^K(y) - y)` with the monodromy
/// matrix `M` from the tangent dynamics and is halved until the residual decreases. The
/// start is the state at the end of --transient periods simulated from rest (so the
/// default finds the orbit the motion settles near). The residual is
/// `max_i |P^K(y)_i - y_i|` in state units; the orbit has converged when it is at most
/// --tolerance. The reported period is the minimal one (a divisor of K is tried first).
/// Multipliers are the eigenvalues of `M` over the active coordinates, sorted by
/// decreasing modulus; the orbit is stable when all lie inside the unit circle. With
/// --out the folder holds `orbit.json` and a manifest.
#[derive(Debug, Args)]
pub struct OrbitArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Period K of the orbit sought, in forcing periods.
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub period: u64,
    /// Residual (state units) at which Newton has converged.
    #[arg(long, value_name = "X", default_value_t = 1e-9)]
    pub tolerance: f64,
    /// Newton iterations allowed.
    #[arg(long, value_name = "N", default_value_t = 40)]
    pub max_iterations: usize,
}

pub fn run(args: &OrbitArgs) -> Result<()> {
    if args.period == 0 {
        return Err(bad_input("--period must be at least 1"));
    }
    if !(args.tolerance.is_finite() && args.tolerance > 0.0) {
        return Err(bad_input("--tolerance must be a positive number"));
    }
    if args.max_iterations == 0 {
        return Err(bad_input("--max-iterations must be at least 1"));
    }
    with_system(&args.sim.options(), args.system.system, Orbit(args))
}

struct Orbit<'a>(&'a OrbitArgs);

impl Analysis for Orbit<'_> {
    type Output = ();

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> Result<()> {
        let args = self.0;
        if model.system.forcing_period().is_none() {
            return Err(bad_input(format!(
                "--system {} is autonomous: orbit needs a forced system",
                model.name.as_str()
            )));
        }
        let started = Instant::now();
        let output = match &args.sim.out {
            Some(dir) => Some(Output::begin(Some(dir), "orbit")?),
            None => None,
        };
        let period = time_scale(&model.system);
        let window = model.window(0);
        let mut stepper = model
            .setup
            .integrator
            .stepper(0.0, model.y0, period, window.max_step);
        let t_start = window.transient_periods as f64 * period;
        let start = match integrate(&model.system, &mut stepper, t_start, &mut ()) {
            Ok(_) => *Stepper::<S>::y(&stepper),
            Err(e) => return Err(anyhow::anyhow!("the simulation to the start diverged: {e}")),
        };
        let settings = ShootingSettings {
            integrator: model.setup.integrator,
            max_step: window.max_step,
            max_iterations: args.max_iterations,
            tolerance: args.tolerance,
            ..ShootingSettings::default()
        };
        let orbit = find_periodic_orbit(&model.system, start, args.period, &settings);
        let mut summary = orbit_json(&orbit, &model.names);
        if let Value::Object(map) = &mut summary {
            map.insert(
                "start_transient_periods".into(),
                json!(window.transient_periods),
            );
        }
        let mut path = None;
        if let Some(output) = output {
            std::fs::write(
                output.file("orbit.json")?,
                serde_json::to_string_pretty(&summary)? + "\n",
            )?;
            path = Some(model.commit(
                output,
                json!({
                    "command": "orbit",
                    "period": args.period,
                    "shooting": settings,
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
            print_summary(&orbit);
            if let Some(p) = &path {
                eprintln!("wrote {}", p.display());
            }
        }
        Ok(())
    }
}

/// The JSON summary of an orbit: the state by coordinate name, multipliers as
/// `{re, im, abs}`.
pub fn orbit_json(orbit: &PeriodicOrbit, names: &[String]) -> Value {
    let mut state = Map::new();
    for (name, v) in names.iter().zip(&orbit.state) {
        state.insert(name.clone(), json!(v));
    }
    json!({
        "converged": orbit.converged,
        "failure": orbit.failure,
        "period": orbit.period,
        "requested_period": orbit.requested_period,
        "residual": orbit.residual,
        "iterations": orbit.iterations,
        "forcing_period_s": orbit.forcing_period,
        "state": state,
        "multipliers": orbit.multipliers,
        "max_abs_multiplier": orbit.max_abs_multiplier(),
        "stable": orbit.stable,
        "complex_pair_angle_turns": orbit.complex_pair_angle_turns,
        "secondary_frequency_hz": orbit.secondary_frequency_hz,
    })
}

fn print_summary(orbit: &PeriodicOrbit) {
    if orbit.converged {
        println!(
            "period-{} orbit converged in {} Newton iterations (residual {:.2e})",
            orbit.period, orbit.iterations, orbit.residual
        );
    } else {
        println!(
            "Newton did not converge on period {} ({:?} after {} iterations, residual {:.2e})",
            orbit.requested_period, orbit.failure, orbit.iterations, orbit.residual
        );
    }
    println!(
        "{}: largest multiplier modulus {:.6}",
        if orbit.stable { "stable" } else { "unstable" },
        orbit.max_abs_multiplier()
    );
    for m in &orbit.multipliers {
        println!("  {:+.6} {:+.6}i  |mu| = {:.6}", m.re, m.im, m.abs);
    }
    if let (Some(a), Some(f)) = (orbit.complex_pair_angle_turns, orbit.secondary_frequency_hz) {
        println!("leading complex pair: angle {a:.6} turn, {f:.6} Hz");
    }
}

//! `ridechaos orbit`: a periodic orbit by Newton shooting, with its Floquet multipliers.

use anyhow::Result;
use clap::Args;
use ridechaos::defaults;
use ridechaos::orbit::{orbit, OrbitRequest};
use ridechaos_core::periodic::PeriodicOrbit;

use super::print_json_run;
use crate::args::{SimArgs, SystemArgs};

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
    #[arg(long, value_name = "K", default_value_t = defaults::ORBIT_PERIOD)]
    pub period: u64,
    /// Residual (state units) at which Newton has converged.
    #[arg(long, value_name = "X", default_value_t = defaults::NEWTON_TOLERANCE)]
    pub tolerance: f64,
    /// Newton iterations allowed.
    #[arg(long, value_name = "N", default_value_t = defaults::NEWTON_MAX_ITERATIONS)]
    pub max_iterations: usize,
}

pub fn run(args: &OrbitArgs) -> Result<()> {
    let sim = args.sim.options();
    let request = OrbitRequest {
        period: args.period,
        tolerance: args.tolerance,
        max_iterations: args.max_iterations,
    };
    let run = orbit(&sim, args.system.system, request)?;
    if sim.json {
        print_json_run(run.summary, run.elapsed_s, run.out.as_deref());
    } else {
        print_summary(&run.orbit);
        if let Some(p) = &run.out {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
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

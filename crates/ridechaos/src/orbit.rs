//! A periodic orbit by Newton shooting, with its Floquet multipliers (`orbit`).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use ridechaos_core::integrate::{integrate, Stepper};
use ridechaos_core::periodic::{find_periodic_orbit, PeriodicOrbit, ShootingSettings};
use ridechaos_core::simulation::time_scale;
use ridechaos_core::Linearized;
use serde_json::{json, Map, Value};

use crate::bad_input;
use crate::output::Output;
use crate::setup::SimOptions;
use crate::system::{with_system, Analysis, Model, SystemName};

/// What `orbit` looks for.
#[derive(Debug, Clone, Copy)]
pub struct OrbitRequest {
    /// Period K of the orbit, in forcing periods.
    pub period: u64,
    /// Residual (state units) at which Newton has converged.
    pub tolerance: f64,
    /// Newton iterations allowed.
    pub max_iterations: usize,
}

/// An orbit found (or not) and where it was written.
pub struct OrbitRun {
    pub orbit: PeriodicOrbit,
    /// The JSON summary (see [`orbit_json`]) with the start's transient periods.
    pub summary: Value,
    /// The folder written (`sim.out` given).
    pub out: Option<PathBuf>,
    /// Seconds taken.
    pub elapsed_s: f64,
}

/// Newton shooting for the period-`request.period` orbit of `system` from the state after
/// the transient; writes `orbit.json` and a manifest into `sim.out` when given.
pub fn orbit(sim: &SimOptions, system: SystemName, request: OrbitRequest) -> Result<OrbitRun> {
    if request.period == 0 {
        return Err(bad_input("--period must be at least 1"));
    }
    if !(request.tolerance.is_finite() && request.tolerance > 0.0) {
        return Err(bad_input("--tolerance must be a positive number"));
    }
    if request.max_iterations == 0 {
        return Err(bad_input("--max-iterations must be at least 1"));
    }
    with_system(sim, system, Orbit { sim, request })
}

struct Orbit<'a> {
    sim: &'a SimOptions,
    request: OrbitRequest,
}

impl Analysis for Orbit<'_> {
    type Output = OrbitRun;

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> Result<OrbitRun> {
        let request = self.request;
        if model.system.forcing_period().is_none() {
            return Err(bad_input(format!(
                "--system {} is autonomous: orbit needs a forced system",
                model.name.as_str()
            )));
        }
        let started = Instant::now();
        let output = match &self.sim.out {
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
            max_iterations: request.max_iterations,
            tolerance: request.tolerance,
            ..ShootingSettings::default()
        };
        let orbit = find_periodic_orbit(&model.system, start, request.period, &settings);
        let mut summary = orbit_json(&orbit, &model.names);
        if let Value::Object(map) = &mut summary {
            map.insert(
                "start_transient_periods".into(),
                json!(window.transient_periods),
            );
        }
        let mut out = None;
        if let Some(output) = output {
            std::fs::write(
                output.file("orbit.json")?,
                serde_json::to_string_pretty(&summary)? + "\n",
            )?;
            out = Some(model.commit(
                output,
                json!({
                    "command": "orbit",
                    "period": request.period,
                    "shooting": settings,
                }),
            )?);
        }
        Ok(OrbitRun {
            orbit,
            summary,
            out,
            elapsed_s: started.elapsed().as_secs_f64(),
        })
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

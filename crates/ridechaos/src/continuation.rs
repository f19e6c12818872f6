//! Branches of periodic orbits of the vehicle in one of its parameters: the start settled
//! from rest, pseudo-arclength continuation and the doubled branches at period doublings.

use anyhow::Result;
use ridechaos_core::integrate::{integrate, Integrator, Stepper};
use ridechaos_core::periodic::{
    continue_orbits, switch_at_period_doubling, Bifurcation, BifurcationKind, Branch,
    ContinuationError, ContinuationSettings, ShootingSettings,
};
use ridechaos_core::simulation::{time_scale, Window};
use ridechaos_models::vehicle::{Params, Seats, Vehicle, VehicleState, STATE_LEN};

use crate::bad_input;

/// The vehicle at any value of one parameter.
pub struct Family {
    /// The other parameters.
    pub base: Params,
    /// Passengers present.
    pub seats: Seats,
    /// The parameter that varies.
    pub name: String,
    /// Lower end of the range (both ends validated by [`Family::check_range`]).
    pub lo: f64,
    /// Upper end of the range.
    pub hi: f64,
}

impl Family {
    /// The vehicle at `p`, or why it is not valid.
    pub fn at(&self, p: f64) -> Result<Vehicle> {
        let mut params = self.base;
        params
            .set(&self.name, p)
            .map_err(|e| bad_input(format!("--param {}: {e}", self.name)))?;
        Vehicle::new(&params, self.seats)
            .map_err(|e| bad_input(format!("--param {} = {p}: {e}", self.name)))
    }

    /// Both ends of the range give valid vehicles.
    pub fn check_range(&self) -> Result<()> {
        self.at(self.lo)?;
        self.at(self.hi)?;
        Ok(())
    }

    /// The vehicle at `p`; a value just outside the valid set (a predictor or a difference
    /// quotient overshooting an end of the range) uses the nearest end instead.
    pub fn vehicle(&self, p: f64) -> Vehicle {
        self.at(p)
            .or_else(|_| self.at(p.clamp(self.lo, self.hi)))
            .expect("both ends of the range were validated")
    }
}

/// The state reached after the window's transient from rest.
pub fn settled(
    vehicle: &Vehicle,
    integrator: &Integrator,
    window: &Window,
) -> Result<VehicleState> {
    let period = time_scale(vehicle);
    let mut stepper = integrator.stepper(0.0, [0.0; STATE_LEN], period, window.max_step);
    integrate(
        vehicle,
        &mut stepper,
        window.transient_periods as f64 * period,
        &mut (),
    )
    .map_err(|e| anyhow::anyhow!("the simulation to the start diverged: {e}"))?;
    Ok(*Stepper::<Vehicle>::y(&stepper))
}

/// The period-`k` branch from `from` to `to` (started from the state settled at `from`),
/// then, with `switch`, the doubled branch at each of its period doublings.
#[allow(clippy::too_many_arguments)]
pub fn vehicle_branches(
    family: &Family,
    from: f64,
    to: f64,
    step: f64,
    k: u64,
    integrator: Integrator,
    window: &Window,
    switch: bool,
) -> Result<(Vec<Branch>, ContinuationSettings)> {
    family.check_range()?;
    let start = settled(&family.vehicle(from), &integrator, window)?;
    let settings = ContinuationSettings {
        step,
        shooting: ShootingSettings {
            integrator,
            max_step: window.max_step,
            ..ShootingSettings::default()
        },
        ..ContinuationSettings::default()
    };
    let build = |p: f64| family.vehicle(p);
    let primary = match continue_orbits(&build, start, k, from, to, &settings) {
        Ok(b) => b,
        Err(ContinuationError::StartNotConverged { residual, failure }) => {
            return Err(bad_input(format!(
                "Newton did not converge on a period-{k} orbit at {} = {from} \
                 (residual {residual:.2e}, {failure:?}): try another --period, a longer \
                 --transient or another --from",
                family.name
            )))
        }
        Err(e) => return Err(bad_input(e.to_string())),
    };
    let mut all = vec![primary];
    if switch {
        let doublings: Vec<Bifurcation> = all[0]
            .bifurcations
            .iter()
            .filter(|b| b.kind == BifurcationKind::PeriodDoubling)
            .cloned()
            .collect();
        for b in &doublings {
            if let Some(branch) = switch_at_period_doubling(&build, b, from, to, &settings) {
                all.push(branch);
            }
        }
    }
    Ok((all, settings))
}

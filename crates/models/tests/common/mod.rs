//! Helpers shared by the integration tests.

use ridechaos_core::simulation::Trajectory;
use ridechaos_core::IntegrationError;
use ridechaos_models::vehicle::VehicleState;

/// A simulation's result, as the tests compare it.
pub type Outcome = Result<Trajectory<VehicleState>, IntegrationError>;

/// Every byte of a result (section, series, final state, extremes, their times and the
/// integrator's work), or the divergence time after `u64::MAX`.
pub fn bits(outcome: &Outcome) -> Vec<u64> {
    match outcome {
        Err(IntegrationError::Diverged { t, .. }) => vec![u64::MAX, t.to_bits()],
        Err(e) => panic!("unexpected {e}"),
        Ok(t) => t
            .section
            .iter()
            .chain(&t.states)
            .chain([&t.final_state, &t.min_state, &t.max_state])
            .flatten()
            .chain(&t.section_times)
            .chain(&t.times)
            .map(|x| x.to_bits())
            .chain([t.stats.evaluations, t.stats.accepted])
            .collect(),
    }
}

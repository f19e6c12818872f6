//! The defaults of the commands and the Python bindings, in one place: the window of the
//! vehicle, the integrators' settings, the roads along the distance and Newton's. The
//! command-line help states them; a test checks that it states these values.

/// Forcing periods integrated and discarded before recording (the vehicle).
pub const TRANSIENT_PERIODS: u64 = 300;
/// Forcing periods recorded (the vehicle).
pub const KEPT_PERIODS: u64 = 200;
/// Kept periods of the vehicle's exponent-based commands (`classify`, `lyapunov`) when
/// neither `--periods` nor the `[integration]` table of `--config` gives them: the running
/// exponent needs a long window to settle.
pub const EXPONENT_PERIODS: u64 = 1000;
/// RK4 steps per forcing period.
pub const STEPS_PER_PERIOD: u32 = 200;
/// DOP853 relative tolerance.
pub const RTOL: f64 = 1e-10;
/// DOP853 absolute tolerance.
pub const ATOL: f64 = 1e-12;

/// Forcing periods between renormalisations of the tangent vector (`lyapunov`).
pub const LYAPUNOV_RENORMALISE_EVERY: u64 = 1;
/// Seed of the initial tangent directions (`lyapunov`).
pub const LYAPUNOV_SEED: u64 = 1;

/// Vehicle speed over roads along the distance (m/s).
pub const ROAD_SPEED: f64 = 20.0;
/// Seed of an ISO 8608 profile's phases and frequencies.
pub const ROAD_SEED: u64 = 1;
/// Seconds recorded on a road along the distance.
pub const ROAD_DURATION_S: u64 = 20;
/// RK4 steps per second on roads along the distance.
pub const TRACK_STEPS_PER_SECOND: u32 = 1000;

/// Period of the orbit Newton shooting seeks, in forcing periods (`orbit`, `continuation`).
pub const ORBIT_PERIOD: u64 = 1;
/// Residual (state units) at which Newton shooting has converged.
pub const NEWTON_TOLERANCE: f64 = 1e-9;
/// Newton iterations allowed.
pub const NEWTON_MAX_ITERATIONS: usize = 40;
/// The continuation's largest parameter step is the range divided by this.
pub const CONTINUATION_STEPS_PER_RANGE: f64 = 360.0;

#[cfg(test)]
mod tests {
    use super::*;
    use ridechaos_core::periodic::ShootingSettings;

    #[test]
    fn newton_defaults_are_the_shooting_solvers() {
        let shooting = ShootingSettings::default();
        assert_eq!(shooting.tolerance.to_bits(), NEWTON_TOLERANCE.to_bits());
        assert_eq!(shooting.max_iterations, NEWTON_MAX_ITERATIONS);
    }
}

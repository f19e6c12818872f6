//! Verdicts and periodic orbits of the vehicle on cases checked against an independent
//! implementation of the same model (Newton on the k-th iterate, Floquet multipliers by
//! finite differences).

use ridechaos_core::analysis::classify::{classify, ClassifySettings, Indicators, Verdict};
use ridechaos_core::integrate::{integrate, Integrator, Stepper};
use ridechaos_core::periodic::{find_periodic_orbit, ShootingSettings};
use ridechaos_core::simulation::Window;
use ridechaos_core::System;
use ridechaos_models::vehicle::{Params, Seats, Vehicle, STATE_LEN};

const RK4: Integrator = Integrator::Rk4 {
    steps_per_period: 200,
};

/// The classification window of `ridechaos classify` on the vehicle.
const WINDOW: Window = Window {
    transient_periods: 300,
    kept_periods: 1000,
    samples_per_period: 0,
    max_step: f64::INFINITY,
};

fn vehicle(phase_fr: f64, seats: Seats) -> Vehicle {
    let params = Params {
        phase_fr,
        ..Params::default()
    };
    Vehicle::new(&params, seats).unwrap()
}

fn verdict(vehicle: &Vehicle) -> ridechaos_core::analysis::classify::Classification {
    let settings = ClassifySettings {
        observable: vehicle.index_of("z_s").unwrap(),
        observable_rate: vehicle.index_of("z_s_dot"),
        ..ClassifySettings::default()
    };
    classify(
        vehicle,
        &RK4,
        [0.0; STATE_LEN],
        &WINDOW,
        &settings,
        Indicators {
            lyapunov: true,
            spectrum: false,
        },
    )
}

#[test]
fn seven_dof_chaos_at_phase_fr_51_is_chaotic() {
    // Independent check: over 5000 periods the exponent is 0.18 +- 0.01 1/s.
    let c = verdict(&vehicle(51.0, Seats::none()));
    assert_eq!(c.verdict, Verdict::Chaotic, "{c:?}");
    let e = c.evidence.exponent.unwrap();
    assert!(e.block_mean > 3.0 * e.standard_error && e.block_mean > e.floor);
    assert!((e.block_mean - 0.18).abs() < 0.06, "{e:?}");
}

#[test]
fn seven_dof_phase_fr_105_is_a_stable_period_33_orbit() {
    let c = verdict(&vehicle(105.0, Seats::none()));
    assert_eq!(
        (c.verdict, c.period),
        (Verdict::Periodic, Some(33)),
        "{c:?}"
    );
    let orbit = c.evidence.orbit.unwrap();
    assert!(orbit.converged && orbit.stable && orbit.max_abs_multiplier < 1.0);
    assert!(orbit.residual <= 1e-9);
}

#[test]
fn seven_dof_slow_focus_at_phase_fr_285_is_period_1_never_period_5() {
    // A stable period-1 focus with multiplier modulus 0.97 at 0.178 turn.
    let c = verdict(&vehicle(285.0, Seats::none()));
    assert_eq!((c.verdict, c.period), (Verdict::Periodic, Some(1)), "{c:?}");
    let orbit = c.evidence.orbit.unwrap();
    assert!((orbit.max_abs_multiplier - 0.97).abs() < 0.01, "{orbit:?}");
    let angle = orbit.complex_pair_angle_turns.unwrap();
    assert!((angle - 0.178).abs() < 0.005, "{angle}");
}

fn settled(vehicle: &Vehicle, periods: u64) -> [f64; STATE_LEN] {
    let t = vehicle.forcing_period().unwrap();
    let mut stepper = RK4.stepper(0.0, [0.0; STATE_LEN], t, f64::INFINITY);
    integrate(vehicle, &mut stepper, periods as f64 * t, &mut ()).unwrap();
    *Stepper::<Vehicle>::y(&stepper)
}

#[test]
fn default_case_period_1_orbit_is_unstable_with_a_complex_pair_outside() {
    // The paper's default case (11 DOF, phase_fr 35) moves on a torus: its period-1 orbit
    // exists but has lost stability through a Neimark-Sacker bifurcation.
    let vehicle = vehicle(35.0, Seats::all());
    let y0 = settled(&vehicle, 300);
    let settings = ShootingSettings {
        integrator: RK4,
        ..ShootingSettings::default()
    };
    let orbit = find_periodic_orbit(&vehicle, y0, 1, &settings);
    assert!(orbit.converged, "{orbit:?}");
    assert!(orbit.residual <= 1e-9);
    assert_eq!(orbit.period, 1);
    assert!(!orbit.stable);
    assert_eq!(orbit.multipliers.len(), vehicle.dim());
    let leading = orbit.multipliers[0];
    assert!(leading.abs > 1.0 && !leading.is_real(), "{leading:?}");
    // Both members of the pair lie outside, and they are the only ones.
    assert!(orbit.multipliers[1].abs > 1.0 && (orbit.multipliers[1].im + leading.im).abs() < 1e-9);
    assert!(orbit.multipliers[2].abs < 1.0);
}

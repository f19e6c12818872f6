//! Periodic orbits, Floquet multipliers and continuation against known answers.

use ridechaos_core::analysis::period::{detect_period, PeriodParams};
use ridechaos_core::integrate::{integrate, Integrator, Stepper};
use ridechaos_core::observe::GridSampler;
use ridechaos_core::periodic::{
    continue_orbits, find_periodic_orbit, switch_at_period_doubling, BifurcationKind,
    ContinuationError, ContinuationSettings, Failure, ShootingSettings, Stop,
};
use ridechaos_core::problems::{Duffing, ForcedLinearOscillator};
use ridechaos_core::System;

fn rk4(steps_per_period: u32) -> ShootingSettings {
    ShootingSettings {
        integrator: Integrator::Rk4 { steps_per_period },
        ..ShootingSettings::default()
    }
}

const OSCILLATOR: ForcedLinearOscillator = ForcedLinearOscillator {
    zeta: 0.1,
    omega_n: 2.0,
    force: 1.0,
    omega: 1.3,
};

#[test]
fn forced_linear_oscillator_multipliers_are_exp_lambda_t() {
    // Eigenvalues of x'' + 2 zeta wn x' + wn^2 x = 0: -zeta wn +- i wn sqrt(1 - zeta^2); over
    // one forcing period T the flow multiplies by exp(lambda T). RK4 at 400 steps per period
    // (wn h = 0.024) has a relative error near (wn h)^4 / 120 per step: 1e-7 over a period.
    let system = OSCILLATOR;
    let t = system.forcing_period().unwrap();
    let orbit = find_periodic_orbit(&system, [3.0, -2.0], 1, &rk4(400));
    assert!(orbit.converged && orbit.stable, "{orbit:?}");
    assert_eq!(orbit.period, 1);
    // A linear problem: one Newton step lands on the orbit.
    assert!(orbit.iterations <= 2, "{}", orbit.iterations);
    assert!(orbit.residual <= 1e-9);
    let sigma = system.zeta * system.omega_n;
    let wd = system.omega_n * (1.0 - system.zeta * system.zeta).sqrt();
    let modulus = (-sigma * t).exp();
    let angle = (wd * t).rem_euclid(std::f64::consts::TAU);
    let (re, im) = (modulus * angle.cos(), modulus * angle.sin());
    assert_eq!(orbit.multipliers.len(), 2);
    for m in &orbit.multipliers {
        assert!(
            (m.re - re).abs() < 1e-6 && (m.im.abs() - im.abs()).abs() < 1e-6,
            "{m:?}"
        );
        assert!((m.abs - modulus).abs() < 1e-6);
    }
    // The orbit is the analytic steady state at phase 0.
    let exact = system.steady_state(0.0);
    assert!((orbit.state[0] - exact[0]).abs() < 1e-6 * system.steady_state_amplitude());
    assert!((orbit.state[1] - exact[1]).abs() < 1e-6 * system.steady_state_amplitude());
    // Angle of the pair: wd T / (2 pi) folded into (0, 1/2] turns per period.
    let turns = orbit.complex_pair_angle_turns.unwrap();
    let expect = {
        let a = angle / std::f64::consts::TAU;
        a.min(1.0 - a)
    };
    assert!((turns - expect).abs() < 1e-6, "{turns} vs {expect}");
}

#[test]
fn a_period_one_orbit_asked_for_as_period_four_reports_its_minimal_period() {
    let orbit = find_periodic_orbit(&OSCILLATOR, [0.0, 0.0], 4, &rk4(200));
    assert!(orbit.converged);
    assert_eq!((orbit.period, orbit.requested_period), (1, 4));
    assert_eq!(orbit.multipliers.len(), 2);
    // Multipliers of P itself, not of P^4: |mu| = exp(-zeta wn T).
    let t = OSCILLATOR.forcing_period().unwrap();
    assert!((orbit.max_abs_multiplier() - (-0.2 * t).exp()).abs() < 1e-6);
}

#[test]
fn a_start_that_does_not_converge_reports_its_residual() {
    // Two Newton iterations from far outside the hardening Duffing's orbits cannot reach
    // the tolerance on this strongly nonlinear map.
    let settings = ShootingSettings {
        max_iterations: 2,
        ..rk4(200)
    };
    let orbit = find_periodic_orbit(&Duffing::hardening(1.4), [6.0, 0.0], 1, &settings);
    assert!(!orbit.converged && !orbit.stable);
    assert!(orbit.residual > settings.tolerance && orbit.residual.is_finite());
    assert!(matches!(
        orbit.failure,
        Some(Failure::IterationLimit | Failure::NoDescent)
    ));
}

fn settle(system: &Duffing, y0: [f64; 2], periods: u64, steps: u32) -> [f64; 2] {
    let t = system.forcing_period().unwrap();
    let mut stepper = Integrator::Rk4 {
        steps_per_period: steps,
    }
    .stepper(0.0, y0, t, f64::INFINITY);
    integrate(system, &mut stepper, periods as f64 * t, &mut ()).unwrap();
    *Stepper::<Duffing>::y(&stepper)
}

#[test]
fn hardening_duffing_folds_match_harmonic_balance_and_the_middle_branch_is_unstable() {
    // First-order harmonic balance puts the folds at 1.2516 and 1.5184 rad/s (see
    // `Duffing::hardening`; the sweep tests find the jumps there). It neglects the third
    // harmonic, about 2 % of the fundamental here, so the true folds may differ by a few
    // tenths of a percent: the test allows 0.5 %.
    let settings = ContinuationSettings {
        step: 0.01,
        shooting: rk4(200),
        ..ContinuationSettings::default()
    };
    let branch = continue_orbits(&Duffing::hardening, [0.0, 0.0], 1, 1.0, 1.8, &settings).unwrap();
    assert_eq!(branch.stop, Stop::ReachedEnd);
    let folds: Vec<_> = branch.bifurcations.iter().collect();
    assert_eq!(folds.len(), 2, "{folds:?}");
    assert!(folds.iter().all(|b| b.kind == BifurcationKind::Fold));
    let (upper, lower) = (folds[0].param, folds[1].param);
    assert!((upper - 1.5184).abs() < 0.005 * 1.5184, "{upper}");
    assert!((lower - 1.2516).abs() < 0.005 * 1.2516, "{lower}");
    for b in &folds {
        assert!(b.param_bracket <= 0.01 * settings.step);
        // A real multiplier at +1.
        assert!(b
            .multipliers
            .iter()
            .any(|m| m.is_real() && (m.re - 1.0).abs() < 0.01));
    }
    // Along the branch: stable up to the upper fold, unstable between the folds, stable
    // after the lower fold.
    let i_upper = branch.points.iter().position(|p| !p.stable).unwrap();
    let after_upper = &branch.points[i_upper..];
    let i_lower = after_upper.iter().position(|p| p.stable).unwrap();
    let middle = &after_upper[..i_lower];
    assert!(middle.len() >= 5, "{}", middle.len());
    let slack = 0.01 * settings.step;
    assert!(middle
        .iter()
        .all(|p| p.param <= upper + slack && p.param >= lower - slack));
    assert!(branch.points[..i_upper].iter().all(|p| p.stable));
    assert!(after_upper[i_lower..].iter().all(|p| p.stable));
    // The three branches coexist at 1.4 rad/s with amplitudes ordered large, middle, small.
    let at_14: Vec<f64> = branch
        .points
        .windows(2)
        .filter(|w| (w[0].param - 1.4) * (w[1].param - 1.4) <= 0.0)
        .map(|w| w[0].state[0].hypot(w[0].state[1] / 1.4))
        .collect();
    assert_eq!(at_14.len(), 3, "{at_14:?}");
}

/// The smallest period (up to 8) of the brute-force section at each `gamma`, state carried
/// from point to point (1000 transient periods: the slowest multiplier near the period
/// doublings, about 0.97 in modulus, decays below 1e-12 over them).
fn brute_force_periods(gammas: &[f64], steps: u32) -> Vec<Option<usize>> {
    let mut y = [1.0, 0.0];
    gammas
        .iter()
        .map(|&g| {
            let system = Duffing::double_well(g);
            y = settle(&system, y, 1000, steps);
            let t = system.forcing_period().unwrap();
            let mut stepper = Integrator::Rk4 {
                steps_per_period: steps,
            }
            .stepper(0.0, y, t, f64::INFINITY);
            let mut sampler = GridSampler::new(t, 0, 32);
            integrate(&system, &mut stepper, 32.0 * t, &mut sampler).unwrap();
            y = *Stepper::<Duffing>::y(&stepper);
            let params = PeriodParams {
                k_max: 8,
                rel_tol: 1e-5,
                abs_floor: 1e-7,
            };
            detect_period(&sampler.states, &params).unwrap().period
        })
        .collect()
}

#[test]
fn double_well_period_doublings_lie_inside_the_brute_force_transitions() {
    let steps = 400;
    let settings = ContinuationSettings {
        step: 0.005,
        shooting: rk4(steps),
        ..ContinuationSettings::default()
    };
    let y0 = settle(&Duffing::double_well(0.2), [1.0, 0.0], 300, steps);
    let branch = continue_orbits(&Duffing::double_well, y0, 1, 0.2, 0.3, &settings).unwrap();
    let pd1 = branch
        .bifurcations
        .iter()
        .find(|b| b.kind == BifurcationKind::PeriodDoubling)
        .expect("a period doubling of the period-1 branch");
    assert!(pd1.param_bracket <= 0.01 * settings.step);
    assert!(pd1
        .multipliers
        .iter()
        .any(|m| m.is_real() && (m.re + 1.0).abs() < 0.01));
    let doubled = switch_at_period_doubling(&Duffing::double_well, pd1, 0.2, 0.3, &settings)
        .expect("branch switching");
    assert_eq!(doubled.period, 2);
    // The switched branch starts at the period doubling and is made of period-2 orbits.
    assert!((doubled.points[0].param - pd1.param).abs() < settings.step);
    let pd2 = doubled
        .bifurcations
        .iter()
        .find(|b| b.kind == BifurcationKind::PeriodDoubling)
        .expect("a period doubling of the period-2 branch");
    assert!(pd2.param > pd1.param);
    let between: Vec<_> = doubled
        .points
        .iter()
        .filter(|p| p.param > pd1.param + 0.002 && p.param < pd2.param - 0.002)
        .collect();
    assert!(!between.is_empty() && between.iter().all(|p| p.stable));
    let probe = between[between.len() / 2];
    let mut y = [0.0; 2];
    y.copy_from_slice(&probe.state);
    let orbit = find_periodic_orbit(&Duffing::double_well(probe.param), y, 2, &rk4(steps));
    assert!(orbit.converged && orbit.stable);
    assert_eq!(orbit.period, 2, "minimal period of the switched branch");

    // Brute force over the same range: the first period doubling falls between the last
    // period-1 point and the first period-2 point, the second between the last period-2
    // and the first period-4 point.
    let gammas: Vec<f64> = (0..=25).map(|i| 0.25 + i as f64 * 0.002).collect();
    let periods = brute_force_periods(&gammas, steps);
    let last = |k: usize| {
        gammas
            .iter()
            .zip(&periods)
            .filter(|(_, p)| **p == Some(k))
            .map(|(g, _)| *g)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let first = |k: usize| {
        gammas
            .iter()
            .zip(&periods)
            .find(|(_, p)| **p == Some(k))
            .map(|(g, _)| *g)
            .unwrap()
    };
    assert!(
        last(1) < pd1.param && pd1.param < first(2),
        "{periods:?} {}",
        pd1.param
    );
    assert!(
        last(2) < pd2.param && pd2.param < first(4),
        "{periods:?} {}",
        pd2.param
    );
}

#[test]
fn a_range_of_zero_length_is_refused() {
    let settings = ContinuationSettings::default();
    let r = continue_orbits(&Duffing::hardening, [0.0, 0.0], 1, 1.2, 1.2, &settings);
    assert!(matches!(r, Err(ContinuationError::BadRange { .. })));
}

#[test]
fn a_range_too_wide_for_its_step_is_refused() {
    // The parameter is held in units of the step: 1e308 / 0.5 overflows, and so does
    // 1e308 - (-1e308). Both once gave a NaN parameter deep in the continuation.
    let settings = ContinuationSettings {
        step: 0.5,
        ..ContinuationSettings::default()
    };
    for (from, to) in [(1e308, 1.0), (1.0, -1e308), (-1e308, 1e308)] {
        let r = continue_orbits(&Duffing::hardening, [0.0, 0.0], 1, from, to, &settings);
        let Err(e @ ContinuationError::BadRange { .. }) = r else {
            panic!("[{from}, {to}]: {r:?}");
        };
        let message = e.to_string();
        assert!(
            message.contains("1.0000e308") && message.len() < 300,
            "{message}"
        );
    }
}

#[test]
fn continuation_runs_down_as_well_as_up() {
    let settings = ContinuationSettings {
        step: 0.02,
        shooting: rk4(200),
        ..ContinuationSettings::default()
    };
    let down = continue_orbits(&Duffing::hardening, [0.0, 0.0], 1, 1.8, 1.0, &settings).unwrap();
    assert_eq!(down.stop, Stop::ReachedEnd);
    assert!((down.points.last().unwrap().param - 1.0).abs() < 1e-12);
    // Coming down the small branch first: the lower fold, then the upper one.
    let folds: Vec<f64> = down.bifurcations.iter().map(|b| b.param).collect();
    assert_eq!(folds.len(), 2, "{folds:?}");
    assert!(folds[0] < folds[1]);
}

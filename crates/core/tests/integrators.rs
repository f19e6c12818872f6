//! Conformance suite: every stepper (RK4 and DOP853) against problems with exact solutions,
//! plus the contract of `Stepper::step`, the integration loop and the observers.

use std::f64::consts::PI;

use ridechaos_core::integrate::{
    integrate, DenseOutput, Dop853, Dop853Settings, Outcome, Rk4, Step, Stepper,
};
use ridechaos_core::observe::{Control, GridSampler, Observer, Recorder, SkipTransient};
use ridechaos_core::problems::{Blowup, ForcedLinearOscillator, HarmonicOscillator, LinearSystem};
use ridechaos_core::{IntegrationError, System};

/// Euclidean distance between two states.
fn distance<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Whether two states are the same values bit for bit (copies, not computations).
fn identical<const N: usize>(a: &[f64; N], b: &[f64; N]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn dop853(rtol: f64, atol: f64) -> Dop853Settings {
    Dop853Settings {
        rtol,
        atol,
        ..Dop853Settings::default()
    }
}

/// Integrates `system` from `(0, y0)` to `t_end` and returns the final state.
fn run_to<S, St>(system: &S, stepper: &mut St, t_end: f64) -> S::State
where
    S: System,
    St: Stepper<S>,
{
    let outcome = integrate(system, stepper, t_end, &mut ()).unwrap();
    assert_eq!(outcome, Outcome::Reached);
    *stepper.y()
}

/// Largest error of the dense output at interior points of every step, measured against the
/// exact flow from the step's own start `(t_prev, y_prev)` (so that the global error carried
/// into the step does not count), and the largest such error at the step ends.
struct DenseCheck<F> {
    /// `flow(t0, y0, t)`: the exact state at `t` of the solution through `(t0, y0)`.
    flow: F,
    interior: f64,
    ends: f64,
}

impl<F: Fn(f64, &[f64; 2], f64) -> [f64; 2]> DenseCheck<F> {
    fn new(flow: F) -> Self {
        DenseCheck {
            flow,
            interior: 0.0,
            ends: 0.0,
        }
    }
}

impl<F: Fn(f64, &[f64; 2], f64) -> [f64; 2]> Observer<[f64; 2]> for DenseCheck<F> {
    fn on_step(&mut self, step: &Step<'_, [f64; 2]>) -> Control {
        let exact = |t: f64| (self.flow)(step.t_prev, step.y_prev, t);
        self.ends = self.ends.max(distance(step.y, &exact(step.t)));
        let mut interior: f64 = 0.0;
        for k in 1..8 {
            let t = step.t_prev + (step.t - step.t_prev) * k as f64 / 8.0;
            interior = interior.max(distance(&step.dense.at(t), &exact(t)));
        }
        self.interior = self.interior.max(interior);
        Control::Continue
    }
}

// ---------------------------------------------------------------------------------------
// Harmonic oscillator against its exact solution.

const OMEGA: f64 = 1.0;
const Y0: [f64; 2] = [1.0, 0.5];

fn oscillator() -> HarmonicOscillator {
    HarmonicOscillator { omega: OMEGA }
}

/// Amplitude of the oscillation from `Y0` (with `omega = 1` the flow is a rotation, so the
/// Euclidean norm is conserved and errors are neither amplified nor damped).
fn amplitude() -> f64 {
    Y0[0].hypot(Y0[1] / OMEGA)
}

/// RK4 applied to `y' = i omega y` has a phase error of `(omega h)^5 / 120` per step and a
/// much smaller amplitude error, so after time `t` the error is about
/// `R omega t (omega h)^4 / 120`.
fn rk4_predicted_error(h: f64, t: f64) -> f64 {
    amplitude() * OMEGA * t * (OMEGA * h).powi(4) / 120.0
}

#[test]
fn rk4_matches_the_harmonic_oscillator_to_its_leading_error_term() {
    let sys = oscillator();
    let (h, t_end) = (0.01, 10.0);
    let mut stepper = Rk4::new(0.0, Y0, h);
    let y = run_to(&sys, &mut stepper, t_end);
    let err = distance(&y, &sys.exact(t_end, &Y0));
    let predicted = rk4_predicted_error(h, t_end);
    assert!(
        err > 0.5 * predicted && err < 1.5 * predicted,
        "{err} vs {predicted}"
    );
}

#[test]
fn rk4_observed_order_is_four() {
    let sys = oscillator();
    let t_end = 10.0;
    let err = |h: f64| {
        let mut stepper = Rk4::new(0.0, Y0, h);
        let y = run_to(&sys, &mut stepper, t_end);
        distance(&y, &sys.exact(t_end, &Y0))
    };
    let ratio = err(0.05) / err(0.025);
    assert!(ratio > 14.0 && ratio < 18.0, "error ratio {ratio}");
}

/// Global error bound of an adaptive run: the oscillator's flow is an isometry, so the global
/// error is at most the sum of the local errors; each accepted step has Hairer's RMS-scaled
/// error estimate at most 1, i.e. a Euclidean local error at most
/// `sqrt(n) (atol + rtol max|y_i|) <= sqrt(2) (atol + rtol R)`.
fn dop853_error_bound(accepted: u64, rtol: f64, atol: f64) -> f64 {
    accepted as f64 * 2f64.sqrt() * (atol + rtol * amplitude())
}

#[test]
fn dop853_error_on_the_harmonic_oscillator_follows_the_tolerance() {
    let sys = oscillator();
    let t_end = 20.0;
    let mut errors = Vec::new();
    for rtol in [1e-6, 1e-9, 1e-12] {
        let atol = 1e-3 * rtol;
        let mut stepper = Dop853::new(0.0, Y0, dop853(rtol, atol));
        let y = run_to(&sys, &mut stepper, t_end);
        let err = distance(&y, &sys.exact(t_end, &Y0));
        let accepted = Stepper::<HarmonicOscillator>::stats(&stepper).accepted;
        let bound = dop853_error_bound(accepted, rtol, atol);
        assert!(err < bound, "rtol {rtol}: error {err} above {bound}");
        errors.push(err);
    }
    // With per-step error control an order-8 method's error scales like tol^(8/9): a
    // thousand-fold tighter tolerance predicts about 460 times less error; require 30.
    for pair in errors.windows(2) {
        assert!(pair[1] < pair[0] / 30.0, "{errors:?}");
    }
}

#[test]
fn dop853_error_on_a_linear_system_is_bounded_by_the_tolerance() {
    // A rotation-dominated non-normal 3x3 system with eigenvalues -0.1 +- 2i and -0.3.
    let sys = LinearSystem::new([[-0.1, 2.0, 0.0], [-2.0, -0.1, 0.5], [0.0, 0.0, -0.3]]);
    let y0 = [1.0, -0.5, 2.0];
    let t_end = 10.0;
    // Error propagation factor: the global error is at most the sum of local errors times
    // max_s |exp(A s)|, bounded here by the Frobenius norm on a fine grid of s.
    let growth = (0..=1000)
        .map(|i| {
            let e = sys.matrix_exp(t_end * i as f64 / 1000.0);
            e.iter().flatten().map(|x| x * x).sum::<f64>().sqrt()
        })
        .fold(0.0, f64::max);
    let y_max = (0..=1000)
        .map(|i| {
            let y = sys.exact(t_end * i as f64 / 1000.0, &y0);
            y.iter().fold(0.0f64, |m, v| m.max(v.abs()))
        })
        .fold(0.0, f64::max);
    let mut errors = Vec::new();
    for rtol in [1e-6, 1e-9, 1e-12] {
        let atol = 1e-3 * rtol;
        let mut stepper = Dop853::new(0.0, y0, dop853(rtol, atol));
        let y = run_to(&sys, &mut stepper, t_end);
        let err = distance(&y, &sys.exact(t_end, &y0));
        let accepted = Stepper::<LinearSystem<3>>::stats(&stepper).accepted;
        // 1.01 covers the up-to-1 % error of sampling max_s |y(s)| on the grid.
        let bound = growth * accepted as f64 * 3f64.sqrt() * (atol + rtol * 1.01 * y_max);
        assert!(err < bound, "rtol {rtol}: error {err} above {bound}");
        errors.push(err);
    }
    for pair in errors.windows(2) {
        assert!(pair[1] < pair[0] / 30.0, "{errors:?}");
    }
}

#[test]
fn dop853_with_fixed_steps_has_order_eight() {
    // A huge tolerance accepts every step, and h_max fixes its size: the global error must
    // then fall by 2^8 = 256 when h is halved (pre-asymptotic spread allowed: +-13 %).
    let sys = oscillator();
    let t_end = 20.0;
    let err = |h: f64| {
        let settings = Dop853Settings {
            rtol: 1e6,
            atol: 1e6,
            h_max: h,
            ..Dop853Settings::default()
        };
        let mut stepper = Dop853::new(0.0, Y0, settings).with_initial_step(h);
        let y = run_to(&sys, &mut stepper, t_end);
        assert_eq!(
            Stepper::<HarmonicOscillator>::stats(&stepper).accepted,
            (t_end / h).round() as u64
        );
        distance(&y, &sys.exact(t_end, &Y0))
    };
    let ratio = err(0.5) / err(0.25);
    assert!(ratio > 220.0 && ratio < 290.0, "error ratio {ratio}");
}

#[test]
fn rk4_dense_output_is_accurate_to_the_hermite_bound() {
    // Cubic Hermite interpolation of exact end values and slopes errs by at most
    // h^4 / 384 max|y^(4)| (= R h^4 / 384 for omega = 1); the step's end-point error adds at
    // most a factor 1 + 2 (4/27) omega h through the Hermite basis.
    let sys = oscillator();
    let h = 0.1;
    let mut stepper = Rk4::new(0.0, Y0, h);
    let mut check = DenseCheck::new(|t0: f64, y0: &[f64; 2], t: f64| sys.exact(t - t0, y0));
    integrate(&sys, &mut stepper, 10.0, &mut check).unwrap();
    let hermite = amplitude() * h.powi(4) / 384.0;
    let bound = hermite + check.ends * (1.0 + 8.0 / 27.0 * h);
    assert!(check.interior < bound, "{} vs {bound}", check.interior);
    // The bound is nearly attained for a sinusoid: the interpolant is no better than cubic.
    assert!(
        check.interior > 0.5 * hermite,
        "{} vs {hermite}",
        check.interior
    );
}

#[test]
fn dop853_dense_output_is_accurate_to_the_tolerance() {
    // The seventh-order interpolant's local error is of the order of the step's local
    // error, which the controller keeps below the tolerance: interior errors must stay
    // within a small multiple of (end-point error + tolerance). Without the dense stages
    // the cubic Hermite fallback errs by about R h^4 / 384, far more.
    let sys = oscillator();
    let (rtol, atol) = (1e-10, 1e-12);
    for dense in [true, false] {
        let mut stepper = Dop853::new(0.0, Y0, dop853(rtol, atol)).with_dense_output(dense);
        let mut check = DenseCheck::new(|t0: f64, y0: &[f64; 2], t: f64| sys.exact(t - t0, y0));
        integrate(&sys, &mut stepper, 10.0, &mut check).unwrap();
        let tol = atol + rtol * amplitude();
        let within = check.interior < 10.0 * (check.ends + tol);
        assert_eq!(
            within, dense,
            "interior {} ends {}",
            check.interior, check.ends
        );
    }
}

#[test]
fn dop853_dense_output_reproduces_the_step_ends() {
    let sys = oscillator();
    let mut stepper = Dop853::new(0.0, Y0, dop853(1e-8, 1e-10));
    for _ in 0..5 {
        stepper.step(&sys, 10.0).unwrap();
        let (t0, t1) = (
            Stepper::<HarmonicOscillator>::t_prev(&stepper),
            Stepper::<HarmonicOscillator>::t(&stepper),
        );
        let start = DenseOutput::at(&stepper, t0);
        let end = DenseOutput::at(&stepper, t1);
        assert!(distance(&start, Stepper::<HarmonicOscillator>::y_prev(&stepper)) < 1e-15);
        assert!(distance(&end, Stepper::<HarmonicOscillator>::y(&stepper)) < 1e-14);
    }
}

// ---------------------------------------------------------------------------------------
// The stepping contract, for both steppers.

fn assert_steps_stop_at<St: Stepper<HarmonicOscillator>>(mut stepper: St, t_limit: f64) {
    let sys = oscillator();
    let mut n = 0;
    while stepper.t() < t_limit {
        let before = stepper.t();
        stepper.step(&sys, t_limit).unwrap();
        assert!(stepper.t() <= t_limit, "{} passed {t_limit}", stepper.t());
        assert!(stepper.t() > before);
        n += 1;
        assert!(n < 100_000);
    }
    // The last step lands on t_limit exactly, not merely close to it.
    assert_eq!(stepper.t().to_bits(), t_limit.to_bits());
}

#[test]
fn steps_never_pass_the_limit_and_land_on_it() {
    let t_limit = 1.234_567_89;
    assert_steps_stop_at(Rk4::new(0.0, Y0, 0.1), t_limit);
    assert_steps_stop_at(Dop853::new(0.0, Y0, dop853(1e-8, 1e-10)), t_limit);
    // A limit closer than one proposed step, right from the start.
    assert_steps_stop_at(Dop853::new(0.0, Y0, Dop853Settings::default()), 1e-7);
}

#[test]
fn integrate_ends_at_t_end() {
    let sys = oscillator();
    for t_end in [3.0, 3.05, 7.777] {
        let mut rk4 = Rk4::new(0.0, Y0, 0.1);
        run_to(&sys, &mut rk4, t_end);
        // RK4 keeps its grid t = n h; an end on the grid is reached within rounding.
        assert!((Stepper::<HarmonicOscillator>::t(&rk4) - t_end).abs() <= 1e-9 * 0.1);
        let mut dop = Dop853::new(0.0, Y0, dop853(1e-9, 1e-12));
        run_to(&sys, &mut dop, t_end);
        assert_eq!(
            Stepper::<HarmonicOscillator>::t(&dop).to_bits(),
            t_end.to_bits()
        );
    }
}

#[test]
fn landing_on_a_limit_keeps_the_step_size_proposal() {
    let sys = oscillator();
    let settings = dop853(1e-10, 1e-12);
    let mut single = Dop853::new(0.0, Y0, settings);
    run_to(&sys, &mut single, 100.0);
    // The same run in 100 segments of 1 s, stepping by hand.
    let mut segmented = Dop853::new(0.0, Y0, settings);
    let mut checked = 0;
    for i in 1..=100 {
        let t_limit = i as f64;
        while Stepper::<HarmonicOscillator>::t(&segmented) < t_limit {
            let proposal = Stepper::<HarmonicOscillator>::step_size(&segmented);
            let t_before = Stepper::<HarmonicOscillator>::t(&segmented);
            let rejected = Stepper::<HarmonicOscillator>::stats(&segmented).rejected;
            segmented.step(&sys, t_limit).unwrap();
            let taken = Stepper::<HarmonicOscillator>::t(&segmented) - t_before;
            let clean = Stepper::<HarmonicOscillator>::stats(&segmented).rejected == rejected;
            if clean && taken < 0.5 * proposal {
                // A step shortened well below the proposal to land on the limit (its error
                // estimate, ~h^8, is then far below the acceptance level) leaves the
                // proposal intact instead of shrinking it towards the short step.
                assert!(Stepper::<HarmonicOscillator>::step_size(&segmented) >= proposal);
                checked += 1;
            }
        }
    }
    assert!(checked > 20, "{checked}");
    // So segmenting costs at most about one extra (shortened) step per segment.
    let a = Stepper::<HarmonicOscillator>::stats(&single).accepted;
    let b = Stepper::<HarmonicOscillator>::stats(&segmented).accepted;
    assert!(b <= a + 100, "segmented {b} vs single {a}");
    let err = distance(
        Stepper::<HarmonicOscillator>::y(&segmented),
        &sys.exact(100.0, &Y0),
    );
    assert!(err < dop853_error_bound(b, 1e-10, 1e-12), "{err}");
}

#[test]
fn blowup_is_reported_as_divergence() {
    let sys = Blowup;
    let y0 = [1.0, 0.5];
    let t_blowup = sys.blowup_time(&y0);
    let check = |result: Result<Outcome, IntegrationError>, slack: f64| match result {
        Err(IntegrationError::Diverged { t, bound }) => {
            // y = 1 / (1 - t) exceeds `bound` only within 1 / bound of the blow-up time.
            assert!(t <= t_blowup + slack && t > t_blowup - slack, "{t}");
            assert!(bound > 0.0);
        }
        other => panic!("expected divergence, got {other:?}"),
    };
    let mut rk4 = Rk4::new(0.0, y0, 1e-3);
    check(integrate(&sys, &mut rk4, 2.0, &mut ()), 5e-3);
    let mut dop = Dop853::new(0.0, y0, Dop853Settings::default());
    check(integrate(&sys, &mut dop, 2.0, &mut ()), 1e-6);
}

fn assert_reset_restarts<St: Stepper<HarmonicOscillator>>(mut stepper: St, tol: f64) {
    let sys = oscillator();
    run_to(&sys, &mut stepper, 1.0);
    let y_new = [-0.3, 2.0];
    stepper.reset(1.0, y_new);
    assert!(identical(stepper.y(), &y_new));
    run_to(&sys, &mut stepper, 3.0);
    // Time-invariant system: the state 2 s after the reset is exact(2, y_new).
    let err = distance(stepper.y(), &sys.exact(2.0, &y_new));
    assert!(err < tol, "{err}");
}

#[test]
fn reset_restarts_from_the_new_state() {
    // RK4 with h = 0.01 over 2 s: leading error R t h^4 / 120 ~ 3e-10 for R ~ 2.
    assert_reset_restarts(Rk4::new(0.0, Y0, 0.01), 1e-9);
    assert_reset_restarts(Dop853::new(0.0, Y0, dop853(1e-11, 1e-13)), 1e-9);
}

#[test]
fn dop853_reset_reevaluates_the_slope() {
    // After a reset the first stage is recomputed (FSAL re-initialised): one evaluation more
    // than an ordinary accepted step (12 + 3 dense).
    let sys = oscillator();
    let mut stepper = Dop853::new(0.0, Y0, dop853(1e-3, 1e-6));
    stepper.step(&sys, 10.0).unwrap();
    let before = Stepper::<HarmonicOscillator>::stats(&stepper);
    stepper.step(&sys, 10.0).unwrap();
    let mid = Stepper::<HarmonicOscillator>::stats(&stepper);
    let t = Stepper::<HarmonicOscillator>::t(&stepper);
    Stepper::<HarmonicOscillator>::reset(&mut stepper, t, [0.0, 1.0]);
    stepper.step(&sys, 10.0).unwrap();
    let after = Stepper::<HarmonicOscillator>::stats(&stepper);
    if mid.rejected == before.rejected && after.rejected == mid.rejected {
        assert_eq!(mid.evaluations - before.evaluations, 15);
        assert_eq!(after.evaluations - mid.evaluations, 16);
    }
}

// ---------------------------------------------------------------------------------------
// Observers, for both steppers.

fn forced() -> ForcedLinearOscillator {
    ForcedLinearOscillator {
        zeta: 0.05,
        omega_n: 2.0,
        force: 1.0,
        omega: 1.3,
    }
}

fn assert_grid_samples_exact<St: Stepper<ForcedLinearOscillator>>(mut stepper: St, tol: f64) {
    let sys = forced();
    let y0 = [0.2, -0.1];
    let dt = sys.forcing_period().unwrap() / 7.0;
    let (first, count) = (3, 40);
    let mut sampler = GridSampler::new(dt, first, count);
    integrate(
        &sys,
        &mut stepper,
        (first + count) as f64 * dt,
        &mut sampler,
    )
    .unwrap();
    assert!(sampler.is_complete());
    assert_eq!(sampler.times.len(), count as usize);
    for (n, (t, y)) in sampler.times.iter().zip(&sampler.states).enumerate() {
        let expected_t = (first + n as u64) as f64 * dt;
        assert!(
            (t - expected_t).abs() <= 1e-12 * expected_t,
            "{t} vs {expected_t}"
        );
        let err = distance(y, &sys.exact(*t, &y0));
        assert!(err < tol, "sample {n} at {t}: error {err}");
    }
}

#[test]
fn grid_sampler_samples_on_the_grid_with_both_steppers() {
    // RK4 with h = T / 40: steps and samples never line up (7 does not divide 40), so
    // samples come from the Hermite interpolant, accurate to about h^4 |y^(4)| / 384
    // ~ 1e-4 for |y^(4)| <= omega_n^4 X ~ 16 here; allow 2e-4 (with the global error).
    let h = forced().forcing_period().unwrap() / 40.0;
    assert_grid_samples_exact(Rk4::new(0.0, [0.2, -0.1], h), 2e-4);
    // DOP853 at rtol 1e-10: dense output to within a small multiple of the tolerance.
    assert_grid_samples_exact(Dop853::new(0.0, [0.2, -0.1], dop853(1e-10, 1e-12)), 1e-8);
}

fn assert_skip_transient_forwards_later_steps<St: Stepper<HarmonicOscillator>>(mut stepper: St) {
    let sys = oscillator();
    let t_start = 1.0;
    let mut all = Recorder::new();
    let mut later = SkipTransient {
        t_start,
        inner: Recorder::new(),
    };
    integrate(&sys, &mut stepper, 2.0, &mut (&mut all, &mut later)).unwrap();
    let inner = &later.inner;
    assert!(!inner.times.is_empty());
    // Every forwarded step starts at or after t_start (up to the observer's 1e-9 h).
    assert!(inner.times[0] >= t_start - 1e-9);
    // And exactly the steps of the full record that start at or after t_start arrive.
    let first = all.times.iter().position(|t| *t >= t_start - 1e-9).unwrap();
    assert_eq!(&all.times[first..], &inner.times[..]);
}

#[test]
fn skip_transient_forwards_only_later_steps() {
    assert_skip_transient_forwards_later_steps(Rk4::new(0.0, Y0, 0.1));
    assert_skip_transient_forwards_later_steps(Dop853::new(0.0, Y0, dop853(1e-8, 1e-10)));
}

fn assert_recorder_starts_at_the_initial_point<St: Stepper<HarmonicOscillator>>(mut stepper: St) {
    let sys = oscillator();
    let t0 = stepper.t();
    let y0 = *stepper.y();
    let mut rec = Recorder::new();
    integrate(&sys, &mut stepper, t0 + 2.0, &mut rec).unwrap();
    assert_eq!(rec.times[0].to_bits(), t0.to_bits());
    assert!(identical(&rec.states[0], &y0));
    assert_eq!(rec.times.len() as u64, stepper.stats().accepted + 1);
    assert!(rec.times.windows(2).all(|w| w[1] > w[0]));
}

#[test]
fn recorder_records_the_first_start_point() {
    assert_recorder_starts_at_the_initial_point(Rk4::new(0.5, Y0, 0.1));
    assert_recorder_starts_at_the_initial_point(Dop853::new(0.5, Y0, dop853(1e-8, 1e-10)));
}

// ---------------------------------------------------------------------------------------
// Work counters, failures.

#[test]
fn stiff_problem_rejects_steps_and_counters_add_up() {
    // Eigenvalues -1 and -500: after the fast transient the explicit method's stability
    // limit, not accuracy, bounds the step, and the controller keeps hitting it.
    let sys = LinearSystem::new([[-1.0, 0.0], [1.0, -500.0]]);
    let y0 = [1.0, 1.0];
    let mut stepper = Dop853::new(0.0, y0, dop853(1e-6, 1e-9));
    let y = run_to(&sys, &mut stepper, 5.0);
    let stats = Stepper::<LinearSystem<2>>::stats(&stepper);
    assert!(stats.rejected > 0, "{stats:?}");
    // f(t0, y0) and the probe of the initial-step heuristic, 11 stages per attempt, and per
    // accepted step the end slope and the 3 dense-output stages.
    let attempts = stats.accepted + stats.rejected;
    assert_eq!(stats.evaluations, 2 + 11 * attempts + 4 * stats.accepted);
    let err = distance(&y, &sys.exact(5.0, &y0));
    assert!(err < 1e-4, "{err}");
}

#[test]
fn dop853_without_dense_output_saves_three_evaluations_per_step() {
    let sys = oscillator();
    let mut stepper = Dop853::new(0.0, Y0, dop853(1e-9, 1e-12)).with_dense_output(false);
    run_to(&sys, &mut stepper, 10.0);
    let stats = Stepper::<HarmonicOscillator>::stats(&stepper);
    let attempts = stats.accepted + stats.rejected;
    assert_eq!(stats.evaluations, 2 + 11 * attempts + stats.accepted);
}

#[test]
fn dop853_reports_too_many_steps() {
    let sys = oscillator();
    let settings = Dop853Settings {
        max_steps: 10,
        ..dop853(1e-12, 1e-14)
    };
    let mut stepper = Dop853::new(0.0, Y0, settings);
    match integrate(&sys, &mut stepper, 1000.0, &mut ()) {
        Err(IntegrationError::TooManySteps { t, max_steps }) => {
            assert_eq!(max_steps, 10);
            assert!(t > 0.0 && t < 1000.0);
        }
        other => panic!("expected too many steps, got {other:?}"),
    }
}

/// `y' = -sign(y)`: the right-hand side jumps at `y = 0`, so no step across it meets a tight
/// tolerance, whatever its size.
struct Chatter;

impl System for Chatter {
    type State = [f64; 1];
    fn rhs(&self, _t: f64, y: &[f64; 1]) -> [f64; 1] {
        [if y[0] > 0.0 { -1.0 } else { 1.0 }]
    }
}

#[test]
fn dop853_reports_a_step_size_too_small() {
    // At t ~ 1e6 the spacing of doubles is ~1e-10, far above the ~1e-12 steps that the
    // absolute tolerance would need at the jump.
    let mut stepper = Dop853::new(1e6, [1e-3], dop853(1e-12, 1e-12));
    match integrate(&Chatter, &mut stepper, 1e6 + 1.0, &mut ()) {
        Err(IntegrationError::StepSizeTooSmall { t, h }) => {
            assert!(t > 1e6 && t < 1e6 + 1.0);
            // Hairer's criterion: 0.1 h no longer exceeds the rounding of t.
            assert!(h <= 10.0 * f64::EPSILON * t, "{h}");
        }
        other => panic!("expected step size too small, got {other:?}"),
    }
}

#[test]
fn the_oscillator_period_is_two_pi_over_omega() {
    // A full period returns the exact solution to its start: a check of the reference itself.
    let sys = HarmonicOscillator { omega: 3.0 };
    let y = sys.exact(2.0 * PI / 3.0, &Y0);
    assert!(distance(&y, &Y0) < 1e-14);
}

#[test]
fn hyperplane_section_finds_the_crossings_of_a_harmonic_oscillator() {
    use ridechaos_core::observe::{Crossing, HyperplaneSection};
    use ridechaos_core::problems::HarmonicOscillator;
    // x = sin(2 t) crosses 0 upwards at t = k pi, where v = 2.
    let oscillator = HarmonicOscillator { omega: 2.0 };
    for adaptive in [false, true] {
        let mut section = HyperplaneSection::new(0, 0.0, Crossing::Up);
        if adaptive {
            let mut stepper = ridechaos_core::integrate::Dop853::new(
                0.0,
                [0.0, 2.0],
                ridechaos_core::integrate::Dop853Settings {
                    rtol: 1e-11,
                    atol: 1e-13,
                    ..Default::default()
                },
            );
            integrate(&oscillator, &mut stepper, 20.0, &mut section).unwrap();
        } else {
            let mut stepper = Rk4::new(0.0, [0.0, 2.0], 0.01);
            integrate(&oscillator, &mut stepper, 20.0, &mut section).unwrap();
        }
        // Crossings at pi, 2 pi, ..., 6 pi (t = 0 starts on the plane and is not a crossing).
        assert_eq!(
            section.times.len(),
            6,
            "adaptive {adaptive}: {:?}",
            section.times
        );
        // Hermite interpolation of RK4 (h = 0.01) is accurate to ~h^4; DOP853 to ~rtol.
        let tol = if adaptive { 1e-8 } else { 1e-7 };
        for (k, (t, y)) in section.times.iter().zip(&section.states).enumerate() {
            let expect = (k + 1) as f64 * std::f64::consts::PI;
            assert!(
                (t - expect).abs() < tol,
                "crossing {k} at {t}, expected {expect}"
            );
            assert!(y[0].abs() < tol && (y[1] - 2.0).abs() < 1e-6, "{y:?}");
        }
    }
}

/// Records the time span `(t_prev, t)` (s) of every step it sees.
#[derive(Default)]
struct Spans(Vec<(f64, f64)>);

impl<X> Observer<X> for Spans {
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        self.0.push((step.t_prev, step.t));
        Control::Continue
    }
}

#[test]
fn simulate_from_observed_hands_over_exactly_the_kept_steps_and_changes_nothing() {
    use ridechaos_core::integrate::Integrator;
    use ridechaos_core::simulation::{simulate_from, simulate_from_observed, Window};
    let system = ForcedLinearOscillator {
        zeta: 0.1,
        omega_n: 1.0,
        force: 1.0,
        omega: 0.8,
    };
    let period = 2.0 * PI / 0.8;
    let window = Window {
        transient_periods: 3,
        kept_periods: 4,
        samples_per_period: 10,
        max_step: f64::INFINITY,
    };
    for integrator in [
        Integrator::Rk4 {
            steps_per_period: 50,
        },
        Integrator::Dop853 {
            rtol: 1e-9,
            atol: 1e-12,
        },
    ] {
        let mut kept = Spans::default();
        let observed =
            simulate_from_observed(&system, &integrator, 0.0, [0.0, 0.0], &window, &mut kept)
                .unwrap();
        // Every step of the run, counted independently of the simulation.
        let mut all = Spans::default();
        let mut stepper = integrator.stepper(0.0, [0.0, 0.0], period, f64::INFINITY);
        integrate(&system, &mut stepper, 7.0 * period, &mut all).unwrap();
        // Kept: the steps that start at or after the end of the transient, 3 T (within a
        // billionth of the step, for rounding).
        let first_kept = all
            .0
            .iter()
            .position(|&(t_prev, t)| t_prev + 1e-9 * (t - t_prev) >= 3.0 * period)
            .unwrap();
        assert!(first_kept > 0);
        assert_eq!(kept.0, all.0[first_kept..], "{integrator:?}");
        if let Integrator::Rk4 { .. } = integrator {
            // RK4 lands on the end of the transient: the kept steps tile the kept window.
            assert_eq!(kept.0.len(), 4 * 50);
            assert!((kept.0[0].0 - 3.0 * period).abs() < 1e-9 * period);
        }
        assert!((kept.0.last().unwrap().1 - 7.0 * period).abs() < 1e-9 * period);
        let plain = simulate_from(&system, &integrator, 0.0, [0.0, 0.0], &window).unwrap();
        assert_eq!(observed.times, plain.times);
        assert_eq!(observed.states, plain.states);
        assert_eq!(observed.section, plain.section);
        assert!(identical(&observed.final_state, &plain.final_state));
        assert!(identical(&observed.min_state, &plain.min_state));
        assert!(identical(&observed.max_state, &plain.max_state));
        assert_eq!(observed.t_end.to_bits(), plain.t_end.to_bits());
    }
}

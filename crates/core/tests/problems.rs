//! The validation problems: analytic Jacobian-vector products against finite differences,
//! closed-form solutions against the equations, and the documented behaviour of the
//! nonlinear problems against integration.

use std::f64::consts::PI;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridechaos_core::integrate::{integrate, Dop853, Dop853Settings};
use ridechaos_core::observe::GridSampler;
use ridechaos_core::problems::{
    Blowup, Duffing, ForcedLinearOscillator, ForcedVanDerPol, HarmonicOscillator, LinearSystem,
    Lorenz, Rossler, Torus, GOLDEN_RATIO,
};
use ridechaos_core::{Linearized, System};

/// Whether two states are the same values bit for bit.
fn identical<const N: usize>(a: &[f64; N], b: &[f64; N]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Random draws per system.
const DRAWS: usize = 200;

/// Checks `jvp(t, y, v)` against the central difference `(f(y + e v) - f(y - e v)) / (2 e)`
/// at random `t`, `y` (components uniform in `[-scale, scale]`) and `v` (unit cube).
///
/// With `e = 1e-5 (1 + |y|)` the truncation error is `e^2 |f'''| / 6` (zero for the quadratic
/// systems, `e^2 beta |v|^3` for the cubic one) and the rounding error is about
/// `1e-16 |f| / e`; both stay below `1e-8 (1 + |f|)` for the ranges drawn, so the relative
/// tolerance `1e-6` on `max(1, |J v|)` leaves two orders of margin.
fn check_jvp<S: Linearized<N>, const N: usize>(system: &S, scale: f64, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..DRAWS {
        let t = rng.gen_range(0.0..100.0);
        let y: [f64; N] = std::array::from_fn(|_| rng.gen_range(-scale..scale));
        let v: [f64; N] = std::array::from_fn(|_| rng.gen_range(-1.0..1.0));
        let y_norm = y.iter().map(|x| x * x).sum::<f64>().sqrt();
        let e = 1e-5 * (1.0 + y_norm);
        let plus: [f64; N] = std::array::from_fn(|i| y[i] + e * v[i]);
        let minus: [f64; N] = std::array::from_fn(|i| y[i] - e * v[i]);
        let (fp, fm) = (system.rhs(t, &plus), system.rhs(t, &minus));
        let jv = system.jvp(t, &y, &v);
        let size = jv.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for i in 0..N {
            let fd = (fp[i] - fm[i]) / (2.0 * e);
            assert!(
                (jv[i] - fd).abs() <= 1e-6 * size,
                "component {i} at t = {t}, y = {y:?}, v = {v:?}: jvp {} vs difference {fd}",
                jv[i]
            );
        }
    }
}

#[test]
fn jacobian_vector_products_match_finite_differences() {
    check_jvp(&HarmonicOscillator { omega: 2.5 }, 5.0, 1);
    check_jvp(
        &LinearSystem::new([[-0.1, 2.0, 0.0], [-2.0, -0.1, 0.5], [0.3, 0.0, -0.3]]),
        5.0,
        2,
    );
    check_jvp(&Lorenz::default(), 30.0, 3);
    check_jvp(&Rossler::default(), 15.0, 4);
    check_jvp(&Duffing::double_well(0.3), 2.0, 5);
    check_jvp(&ForcedVanDerPol::off_resonance(), 3.0, 6);
    check_jvp(&Duffing::hardening(1.4), 2.0, 6);
    check_jvp(
        &ForcedLinearOscillator {
            zeta: 0.05,
            omega_n: 2.0,
            force: 1.0,
            omega: 1.3,
        },
        5.0,
        7,
    );
    check_jvp(&Torus::default(), 5.0, 8);
    check_jvp(&Blowup, 5.0, 9);
}

#[test]
fn default_rhs_and_jvps_agrees_with_rhs_and_jvp() {
    let lorenz = Lorenz::default();
    let y = [1.0, -2.0, 20.0];
    let vs = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut out = [[0.0; 3]; 3];
    let f = lorenz.rhs_and_jvps(0.0, &y, &vs, &mut out);
    assert!(identical(&f, &lorenz.rhs(0.0, &y)));
    for (o, v) in out.iter().zip(&vs) {
        assert!(identical(o, &lorenz.jvp(0.0, &y, v)));
    }
}

#[test]
fn jacobian_traces_are_the_documented_divergences() {
    // Trace of J from the columns J e_i: Lorenz -(sigma + 1 + beta), Rossler a + x - c,
    // Duffing -delta.
    let trace = |jv: &dyn Fn(usize) -> f64, n: usize| (0..n).map(jv).sum::<f64>();
    let lorenz = Lorenz::default();
    let y = [3.0, -1.0, 25.0];
    let t = trace(
        &|i| {
            let mut e = [0.0; 3];
            e[i] = 1.0;
            lorenz.jvp(0.0, &y, &e)[i]
        },
        3,
    );
    assert!((t - lorenz.divergence()).abs() < 1e-12);
    assert!((lorenz.divergence() + 13.0 + 2.0 / 3.0).abs() < 1e-12);
    let published: f64 = Lorenz::PUBLISHED_EXPONENTS.iter().sum();
    // The published exponents are given to 4 decimals.
    assert!((published - lorenz.divergence()).abs() < 2e-4);

    let rossler = Rossler::default();
    let t = trace(
        &|i| {
            let mut e = [0.0; 3];
            e[i] = 1.0;
            rossler.jvp(0.0, &y, &e)[i]
        },
        3,
    );
    assert!((t - (rossler.a + y[0] - rossler.c)).abs() < 1e-12);

    let duffing = Duffing::double_well(0.3);
    let x = [0.7, -0.2];
    let t = duffing.jvp(0.0, &x, &[1.0, 0.0])[0] + duffing.jvp(0.0, &x, &[0.0, 1.0])[1];
    assert!((t + duffing.delta).abs() < 1e-12);
}

/// Checks that `exact(t, y0)` starts at `y0` and satisfies the equation: its central time
/// difference (step 1e-5, truncation ~1e-10 |y'''|) matches `rhs` to `1e-7 (1 + |f|)`.
fn check_exact<S, F, const N: usize>(system: &S, exact: F, y0: [f64; N], times: &[f64])
where
    S: System<State = [f64; N]>,
    F: Fn(f64, &[f64; N]) -> [f64; N],
{
    let start = exact(0.0, &y0);
    for (a, b) in start.iter().zip(&y0) {
        assert!((a - b).abs() < 1e-14, "{start:?} vs {y0:?}");
    }
    let dt = 1e-5;
    for &t in times {
        let (p, m) = (exact(t + dt, &y0), exact(t - dt, &y0));
        let f = system.rhs(t, &exact(t, &y0));
        for i in 0..N {
            let d = (p[i] - m[i]) / (2.0 * dt);
            assert!(
                (d - f[i]).abs() < 1e-7 * (1.0 + f[i].abs()),
                "t = {t}, component {i}: {d} vs {}",
                f[i]
            );
        }
    }
}

#[test]
fn closed_form_solutions_satisfy_their_equations() {
    let times = [0.3, 1.0, 2.7, 10.0];
    let h = HarmonicOscillator { omega: 2.5 };
    check_exact(&h, |t, y| h.exact(t, y), [1.0, -0.5], &times);
    let l = LinearSystem::new([[-0.1, 2.0, 0.0], [-2.0, -0.1, 0.5], [0.0, 0.0, -0.3]]);
    check_exact(&l, |t, y| l.exact(t, y), [1.0, -0.5, 2.0], &times);
    let f = ForcedLinearOscillator {
        zeta: 0.05,
        omega_n: 2.0,
        force: 1.0,
        omega: 1.3,
    };
    check_exact(&f, |t, y| f.exact(t, y), [0.2, -0.1], &times);
    let torus = Torus::default();
    check_exact(&torus, |t, y| torus.exact(t, y), [0.2, -0.1], &times);
    check_exact(
        &Blowup,
        |t, y| Blowup.exact(t, y),
        [0.05, -0.3],
        &[0.3, 1.0, 2.7, 10.0],
    );
}

#[test]
fn forced_linear_steady_state_has_the_documented_amplitude_and_phase() {
    // At resonance (omega = omega_n) the amplitude is force / (2 zeta omega_n^2), the lag pi/2.
    let f = ForcedLinearOscillator {
        zeta: 0.05,
        omega_n: 2.0,
        force: 1.0,
        omega: 2.0,
    };
    assert!((f.steady_state_amplitude() - 1.0 / (2.0 * 0.05 * 4.0)).abs() < 1e-12);
    assert!((f.steady_state_phase() - PI / 2.0).abs() < 1e-12);
    assert!((f.lyapunov_exponent() + 0.1).abs() < 1e-15);
    // The transient decays: after 200 s the exact solution is the steady state.
    let y = f.exact(200.0, &[1.0, 1.0]);
    let p = f.steady_state(200.0);
    assert!((y[0] - p[0]).abs() < 1e-8 && (y[1] - p[1]).abs() < 1e-8);
}

#[test]
fn torus_section_follows_the_documented_curve_and_rotation_number() {
    // Integrate past the transient (exp(-0.1 * 300) ~ 1e-13) and compare the stroboscopic
    // samples with the closed curve at phase theta_n = 2 pi ratio n.
    let torus = Torus::default();
    assert!((torus.rotation_number() - (GOLDEN_RATIO - 1.0)).abs() < 1e-15);
    assert!((GOLDEN_RATIO - (1.0 + 5f64.sqrt()) / 2.0).abs() < 1e-15);
    let period = torus.forcing_period().unwrap();
    let first = (300.0 / period).ceil() as u64;
    let count = 60;
    let settings = Dop853Settings {
        rtol: 1e-10,
        atol: 1e-12,
        ..Dop853Settings::default()
    };
    let mut stepper = Dop853::new(0.0, [0.5, 0.0], settings);
    let mut sampler = GridSampler::new(period, first, count);
    integrate(
        &torus,
        &mut stepper,
        (first + count) as f64 * period,
        &mut sampler,
    )
    .unwrap();
    assert_eq!(sampler.states.len(), count as usize);
    for (k, y) in sampler.states.iter().enumerate() {
        let n = (first + k as u64) as f64;
        let theta = 2.0 * PI * (torus.ratio * n).fract();
        let c = torus.section_curve(theta);
        let err = (y[0] - c[0]).hypot(y[1] - c[1]);
        assert!(err < 1e-7, "sample {k}: {err}");
    }
}

/// The smallest `p <= 16` such that the section repeats with period `p` (to `1e-6`), if any.
fn section_period(samples: &[[f64; 2]]) -> Option<usize> {
    (1..=16).find(|&p| {
        samples
            .windows(p + 1)
            .all(|w| (w[0][0] - w[p][0]).hypot(w[0][1] - w[p][1]) < 1e-6)
    })
}

#[test]
fn double_well_duffing_follows_the_documented_period_doubling_sequence() {
    // Transient: 400 forcing periods (2094 s) with damping rate delta / 2 = 0.15 1/s leave
    // the periodic attractors converged far below the 1e-6 repetition threshold.
    let settings = Dop853Settings {
        rtol: 1e-10,
        atol: 1e-12,
        ..Dop853Settings::default()
    };
    let expected = [
        (0.20, Some(1)),
        (0.28, Some(2)),
        (0.29, Some(4)),
        (0.37, Some(5)),
        (0.50, None),
        (0.65, Some(2)),
    ];
    for (gamma, period) in expected {
        let system = Duffing::double_well(gamma);
        let t_force = system.forcing_period().unwrap();
        let mut stepper = Dop853::new(0.0, [1.0, 0.0], settings);
        let mut sampler = GridSampler::new(t_force, 400, 64);
        integrate(&system, &mut stepper, 464.0 * t_force, &mut sampler).unwrap();
        assert_eq!(sampler.states.len(), 64);
        assert_eq!(section_period(&sampler.states), period, "gamma = {gamma}");
    }
}

#[test]
fn hardening_duffing_has_the_documented_hysteresis_band() {
    let inside = Duffing::hardening(1.4);
    assert_eq!(inside.harmonic_balance_amplitudes().len(), 3);
    // Just outside and just inside the documented band edges 1.2516 and 1.5184 rad/s.
    for (omega, n) in [(1.2506, 1), (1.2526, 3), (1.5174, 3), (1.5194, 1)] {
        let count = Duffing::hardening(omega)
            .harmonic_balance_amplitudes()
            .len();
        assert_eq!(count, n, "omega = {omega}");
    }
    // With no cubic term harmonic balance is exact and agrees with the linear oscillator.
    let linear = Duffing {
        beta: 0.0,
        ..Duffing::hardening(1.4)
    };
    let reference = ForcedLinearOscillator {
        zeta: 0.1 / 2.0,
        omega_n: 1.0,
        force: 0.2,
        omega: 1.4,
    };
    let a = linear.harmonic_balance_amplitudes();
    assert_eq!(a.len(), 1);
    assert!((a[0] - reference.steady_state_amplitude()).abs() < 1e-12);
    // Backbone: omega^2 = alpha + 3/4 beta A^2.
    assert!((inside.backbone_frequency(2.0) - 4f64.sqrt()).abs() < 1e-12);
}

#[test]
fn hardening_duffing_has_two_coexisting_responses_in_the_band() {
    // At omega = 1.4 a start at rest settles on the lower branch, a start at x = 1.5 on the
    // upper one. First-order harmonic balance neglects the third harmonic, of relative size
    // about beta A^2 / (4 (9 omega^2 - alpha)) ~ 2 % at A = 1.2: allow 5 %. The transient
    // (150 periods, 673 s, damping rate 0.05 1/s) has decayed by exp(-34).
    let system = Duffing::hardening(1.4);
    let amplitudes = system.harmonic_balance_amplitudes();
    let (lower, upper) = (amplitudes[0], amplitudes[2]);
    let t_force = system.forcing_period().unwrap();
    let settings = Dop853Settings {
        rtol: 1e-9,
        atol: 1e-12,
        ..Dop853Settings::default()
    };
    let response = |y0: [f64; 2]| {
        let mut stepper = Dop853::new(0.0, y0, settings);
        let mut sampler = GridSampler::new(t_force / 64.0, 64 * 150, 64 * 4);
        integrate(&system, &mut stepper, 155.0 * t_force, &mut sampler).unwrap();
        sampler.states.iter().fold(0.0f64, |m, y| m.max(y[0].abs()))
    };
    let low = response([0.0, 0.0]);
    let high = response([1.5, 0.0]);
    assert!((low / lower - 1.0).abs() < 0.05, "{low} vs {lower}");
    assert!((high / upper - 1.0).abs() < 0.05, "{high} vs {upper}");
}

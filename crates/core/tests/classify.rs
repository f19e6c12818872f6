//! The classifier on systems whose motion is known.

use ridechaos_core::analysis::classify::{classify, ClassifySettings, Indicators, Verdict};
use ridechaos_core::integrate::Integrator;
use ridechaos_core::problems::{Blowup, Duffing, ForcedLinearOscillator, ForcedVanDerPol, Torus};
use ridechaos_core::simulation::Window;

fn window(transient: u64, kept: u64) -> Window {
    Window {
        transient_periods: transient,
        kept_periods: kept,
        samples_per_period: 64,
        max_step: f64::INFINITY,
    }
}

fn rk4(steps: u32) -> Integrator {
    Integrator::Rk4 {
        steps_per_period: steps,
    }
}

const ALL: Indicators = Indicators {
    lyapunov: true,
    spectrum: true,
};

fn settings() -> ClassifySettings {
    ClassifySettings {
        observable: 0,
        observable_rate: Some(1),
        ..ClassifySettings::default()
    }
}

#[test]
fn forced_damped_oscillator_is_periodic_1_with_exponent_minus_zeta_omega_n() {
    let oscillator = ForcedLinearOscillator {
        zeta: 0.1,
        omega_n: 2.0,
        force: 1.0,
        omega: 1.3,
    };
    let c = classify(
        &oscillator,
        &rk4(200),
        [0.0, 0.0],
        &window(100, 300),
        &settings(),
        ALL,
    );
    assert_eq!(c.verdict, Verdict::Periodic, "{c:?}");
    assert_eq!(c.period, Some(1));
    let mle = c.mle_per_s.unwrap();
    assert!((mle + 0.2).abs() < 5e-3, "{mle}");
    assert_eq!(c.evidence.distinct_section_points, Some(1));
    assert_eq!(c.evidence.spectral_lines, Some(1), "{:?}", c.evidence);
}

#[test]
fn a_confirmed_orbit_takes_its_exponent_from_its_floquet_multipliers_when_asked() {
    // Linear: the multipliers of the flow's period map are exp((-zeta omega_n +- i omega_d) T),
    // so the exponent is -zeta omega_n = -0.2 1/s; those of RK4's period map are R(h lambda)^n
    // with R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, n = 200 steps of h = T / n.
    let oscillator = ForcedLinearOscillator {
        zeta: 0.1,
        omega_n: 2.0,
        force: 1.0,
        omega: 1.3,
    };
    let run = |floquet| {
        let settings = ClassifySettings {
            floquet_exponent_at_orbits: floquet,
            ..settings()
        };
        classify(
            &oscillator,
            &rk4(200),
            [0.0, 0.0],
            &window(100, 300),
            &settings,
            ALL,
        )
    };
    let (floquet, tangent) = (run(true), run(false));
    assert_eq!(floquet.verdict, Verdict::Periodic, "{floquet:?}");
    assert_eq!(floquet.period, Some(1));
    let mle = floquet.mle_per_s.unwrap();
    let h = 2.0 * std::f64::consts::PI / oscillator.omega / 200.0;
    let (re, im) = (-0.2 * h, 2.0 * (1.0 - 0.01_f64).sqrt() * h);
    let times = |(a, b): (f64, f64), (c, d): (f64, f64)| (a * c - b * d, a * d + b * c);
    let (mut r, mut term) = ((1.0, 0.0), (1.0, 0.0));
    for k in 1..=4 {
        term = times(term, (re / k as f64, im / k as f64));
        r = (r.0 + term.0, r.1 + term.1);
    }
    let rk4_exponent = r.0.hypot(r.1).ln() / h;
    assert!((rk4_exponent + 0.2).abs() < 1e-7, "{rk4_exponent}");
    assert!(
        (mle - rk4_exponent).abs() < 1e-12,
        "{mle} vs {rk4_exponent}"
    );
    let e = floquet.evidence.exponent.unwrap();
    assert_eq!(e.standard_error.to_bits(), 0.0_f64.to_bits());
    assert_eq!(e.block_mean.to_bits(), mle.to_bits());
    assert!(e.negative && !e.zero && e.converged, "{e:?}");
    // The tangent method's running estimate tends to the same value (to its 1/t tail).
    let running = tangent.mle_per_s.unwrap();
    assert!((running - mle).abs() < 5e-3, "{running} vs {mle}");
    assert!(tangent.evidence.exponent.unwrap().standard_error > 0.0);
}

#[test]
fn forced_van_der_pol_torus_is_quasi_periodic_with_its_rotation_number() {
    let system = ForcedVanDerPol::off_resonance();
    let c = classify(
        &system,
        &rk4(200),
        [2.0, 0.0],
        &window(300, 2000),
        &settings(),
        ALL,
    );
    assert_eq!(c.verdict, Verdict::QuasiPeriodic, "{c:?}");
    let exponent = c.evidence.exponent.unwrap();
    assert!(exponent.zero && !exponent.positive, "{exponent:?}");
    let k = c.evidence.zero_one_k.unwrap();
    assert!(k < 0.2, "K = {k}");
    // Angles turn counter-clockwise in the (x, x') plane, the motion clockwise: the measured
    // number is 1 - the free one, which the weak forcing shifts by a little.
    let rho = c.evidence.rotation_number.unwrap();
    let free = system.free_rotation_number();
    assert!((rho - (1.0 - free)).abs() < 0.01, "{rho} vs 1 - {free}");
    let t = 2.0 * std::f64::consts::PI / system.omega;
    assert!((c.evidence.secondary_frequency_hz.unwrap() - rho / t).abs() < 1e-12);
}

#[test]
fn a_section_that_never_repeats_with_a_negative_exponent_is_undetermined() {
    // The oscillator forced at two incommensurate frequencies has a dense closed curve as
    // its section, but its exponent is -zeta omega_n (the second forcing phase is no state):
    // neither a torus with a zero exponent nor a confirmed periodic orbit.
    let c = classify(
        &Torus::default(),
        &rk4(200),
        [0.0, 0.0],
        &window(100, 1000),
        &settings(),
        ALL,
    );
    assert_eq!(c.verdict, Verdict::Undetermined, "{c:?}");
    let exponent = c.evidence.exponent.unwrap();
    assert!(exponent.negative);
    assert!((exponent.block_mean + 0.1).abs() < 1e-3);
    let reason = c.reason.unwrap();
    assert!(reason.contains("SE below zero"), "{reason}");
    assert!(c.advice.unwrap().contains("--transient"));
}

#[test]
fn duffing_subharmonics_get_their_period() {
    for (gamma, period) in [(0.20, 1), (0.28, 2), (0.29, 4)] {
        let duffing = Duffing::double_well(gamma);
        for steps in [200, 400] {
            let c = classify(
                &duffing,
                &rk4(steps),
                [1.0, 0.0],
                &window(300, 200),
                &settings(),
                Indicators {
                    lyapunov: false,
                    spectrum: false,
                },
            );
            assert_eq!(
                c.verdict,
                Verdict::Periodic,
                "gamma {gamma}, {steps} steps: {c:?}"
            );
            assert_eq!(c.period, Some(period), "gamma {gamma}, {steps} steps");
        }
    }
}

#[test]
fn duffing_chaos_is_chaotic_by_every_indicator() {
    let duffing = Duffing::double_well(0.5);
    for steps in [200, 400] {
        let c = classify(
            &duffing,
            &rk4(steps),
            [1.0, 0.0],
            &window(100, 1000),
            &settings(),
            ALL,
        );
        assert_eq!(c.verdict, Verdict::Chaotic, "{steps} steps: {c:?}");
        let exponent = c.evidence.exponent.unwrap();
        assert!(
            exponent.positive && exponent.block_mean > 0.05,
            "{exponent:?}"
        );
        assert!(c.evidence.zero_one_k.unwrap() > 0.8, "{c:?}");
        assert!(c.notes_are_empty(), "{:?}", c.evidence.notes);
    }
}

#[test]
fn a_blow_up_is_diverged() {
    let c = classify(
        &Blowup,
        &rk4(100),
        [1.0, 0.0],
        &window(10, 10),
        &settings(),
        ALL,
    );
    assert_eq!(c.verdict, Verdict::Diverged);
    assert!(c.evidence.diverged_at.unwrap() < 1.5);
}

#[test]
fn rest_is_an_equilibrium() {
    let oscillator = ForcedLinearOscillator {
        zeta: 0.1,
        omega_n: 2.0,
        force: 0.0,
        omega: 1.3,
    };
    let c = classify(
        &oscillator,
        &rk4(100),
        [0.0, 0.0],
        &window(10, 300),
        &settings(),
        ALL,
    );
    assert_eq!(c.verdict, Verdict::Equilibrium, "{c:?}");
}

trait NotesEmpty {
    fn notes_are_empty(&self) -> bool;
}
impl NotesEmpty for ridechaos_core::analysis::classify::Classification {
    fn notes_are_empty(&self) -> bool {
        self.evidence.notes.is_empty()
    }
}

#[test]
fn a_slowly_settling_period_1_orbit_is_periodic() {
    // zeta omega_n = 0.01 1/s: after 180 periods of 7.85 s the transient is e^-14 = 8e-7 of
    // its start, so the section still drifts by about 1e-6 while the motion spans about 6:
    // far below the motion-relative floor of the tolerance (1e-5 of the motion), far above
    // the section-relative one (1e-3 of a section of size 1e-6).
    let oscillator = ForcedLinearOscillator {
        zeta: 0.01,
        omega_n: 1.0,
        force: 1.0,
        omega: 0.8,
    };
    let no_indicators = Indicators {
        lyapunov: false,
        spectrum: false,
    };
    let c = classify(
        &oscillator,
        &rk4(200),
        [0.0, 0.0],
        &window(180, 200),
        &settings(),
        no_indicators,
    );
    assert_eq!((c.verdict, c.period), (Verdict::Periodic, Some(1)), "{c:?}");
    let size = c.evidence.attractor_size.unwrap();
    assert!(
        size > 1e-8 && size < 1e-5,
        "the section still drifts: size {size}"
    );
    // Without the motion-relative floor the drift is not within the tolerance and the
    // section alone suggests no period; without the exponent the motion is undetermined.
    let strict = ClassifySettings {
        motion_rel_tol: 0.0,
        exponent_when_undecided: false,
        ..settings()
    };
    let c = classify(
        &oscillator,
        &rk4(200),
        [0.0, 0.0],
        &window(180, 200),
        &strict,
        no_indicators,
    );
    assert_eq!(c.verdict, Verdict::Undetermined, "{c:?}");
    assert_eq!(c.evidence.section_period, None);
    // With it, the exponent is significantly negative (-zeta omega_n = -0.01 1/s) and
    // Newton from the last section point confirms the stable period-1 orbit.
    let c = classify(
        &oscillator,
        &rk4(200),
        [0.0, 0.0],
        &window(180, 200),
        &ClassifySettings {
            exponent_when_undecided: true,
            ..strict
        },
        no_indicators,
    );
    assert_eq!((c.verdict, c.period), (Verdict::Periodic, Some(1)), "{c:?}");
    let e = c.evidence.exponent.unwrap();
    assert!(e.negative && (e.block_mean + 0.01).abs() < 1e-4);
    let orbit = c.evidence.orbit.unwrap();
    assert!(orbit.stable && orbit.residual <= 1e-9);
}

#[test]
fn classify_reports_the_exponent_lyapunov_computes_over_the_same_window() {
    use ridechaos_core::analysis::lyapunov::{max_exponent, LyapunovSettings};
    let duffing = Duffing::double_well(0.5);
    let c = classify(
        &duffing,
        &rk4(200),
        [1.0, 0.0],
        &window(100, 400),
        &settings(),
        ALL,
    );
    let alone = max_exponent(
        &duffing,
        [1.0, 0.0],
        &LyapunovSettings {
            integrator: rk4(200),
            transient_periods: 100,
            periods: 400,
            ..LyapunovSettings::default()
        },
    )
    .unwrap();
    assert_eq!(c.mle_per_s.unwrap().to_bits(), alone.maximal().to_bits());
    let e = c.evidence.exponent.unwrap();
    assert_eq!(
        e.block_mean.to_bits(),
        alone.convergence.block_mean.to_bits()
    );
}

#[test]
fn without_orbit_confirmation_a_repeating_section_is_undetermined_never_periodic() {
    // The settings of frequency responses: the section's period is kept as evidence, but
    // with no Newton solve behind it no motion is called periodic, exponent or not.
    let oscillator = ForcedLinearOscillator {
        zeta: 0.1,
        omega_n: 2.0,
        force: 1.0,
        omega: 1.3,
    };
    let unconfirmed = ClassifySettings {
        confirm_orbits: false,
        ..settings()
    };
    let none = Indicators {
        lyapunov: false,
        spectrum: false,
    };
    for indicators in [ALL, none] {
        let c = classify(
            &oscillator,
            &rk4(200),
            [0.0, 0.0],
            &window(100, 300),
            &unconfirmed,
            indicators,
        );
        assert_eq!(c.verdict, Verdict::Undetermined, "{c:?}");
        assert_eq!(c.period, None);
        assert_eq!(c.evidence.section_period, Some(1));
        assert!(c.evidence.orbit.is_none(), "{c:?}");
        assert!(c.reason.unwrap().contains("period 1"));
    }
}

//! Checks of the full-vehicle model against its specification.

use ridechaos_core::integrate::{integrate, Rk4, Stepper};
use ridechaos_core::observe::Recorder;
use ridechaos_core::{Linearized, System};
use ridechaos_models::vehicle::{Params, Seats, TyreContact, Vehicle, VehicleState, STATE_LEN};

/// Every subset of the four seats.
fn all_seat_sets() -> Vec<Seats> {
    (0..16u8)
        .map(|mask| {
            let list: Vec<&str> = ["a", "b", "c", "d"]
                .iter()
                .enumerate()
                .filter(|(i, _)| mask & (1 << i) != 0)
                .map(|(_, s)| *s)
                .collect();
            Seats::parse(
                if list.is_empty() {
                    "none".to_string()
                } else {
                    list.join(",")
                }
                .as_str(),
            )
            .unwrap()
        })
        .collect()
}

/// A small deterministic pseudo-random generator (SplitMix64) for test states.
struct Mix(u64);
impl Mix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn random_state(vehicle: &Vehicle, rng: &mut Mix, scale: f64) -> VehicleState {
    let mut y = [0.0; STATE_LEN];
    let dof = vehicle.dof();
    for (i, v) in y.iter_mut().enumerate().take(2 * dof) {
        // Angles ~0.05 rad, displacements ~scale m, velocities ~10 scale.
        let s = if i < dof { scale } else { 10.0 * scale };
        *v = s * rng.next();
    }
    y
}

#[test]
fn zero_state_is_an_equilibrium_for_every_seat_set() {
    let params = Params {
        amp: 0.0,
        ..Params::default()
    };
    for seats in all_seat_sets() {
        let vehicle = Vehicle::new(&params, seats).unwrap();
        let f = vehicle.rhs(0.37, &[0.0; STATE_LEN]);
        let worst = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(worst < 1e-9, "seats {seats}: largest acceleration {worst}");
    }
}

#[test]
fn static_deflections_match_the_reference_values() {
    let vehicle = Vehicle::new(&Params::default(), Seats::all()).unwrap();
    let statics = vehicle.statics();
    for (corner, expect_s, expect_t) in [
        (0, 0.0588, 0.0236),
        (1, 0.0588, 0.0236),
        (2, 0.0491, 0.0207),
        (3, 0.0491, 0.0207),
    ] {
        let c = statics[corner];
        assert!((c.suspension_deflection - expect_s).abs() < 1e-4, "{c:?}");
        assert!((c.tyre_deflection - expect_t).abs() < 1e-4, "{c:?}");
    }
    // The corner loads carry the whole sprung weight (body + passengers).
    let total: f64 = statics.iter().map(|c| c.suspension_load).sum();
    let p = Params::default();
    let weight = (p.m_s + p.m_a + p.m_b + p.m_c + p.m_d) * p.g;
    assert!((total - weight).abs() < 1e-8 * weight);
}

#[test]
fn linearised_natural_frequencies_match_the_reference_values() {
    // Damped natural frequencies: imaginary parts (Hz) of the eigenvalues of the Jacobian at
    // rest, with each damper on its rebound coefficient (the branch taken at zero rate).
    let vehicle = Vehicle::new(
        &Params {
            amp: 0.0,
            ..Params::default()
        },
        Seats::all(),
    )
    .unwrap();
    let n = 2 * vehicle.dof();
    let mut jacobian = nalgebra::DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        let mut e = [0.0; STATE_LEN];
        e[j] = 1.0;
        let column = vehicle.jvp(0.0, &[0.0; STATE_LEN], &e);
        for i in 0..n {
            jacobian[(i, j)] = column[i];
        }
    }
    let mut freqs: Vec<f64> = jacobian
        .complex_eigenvalues()
        .iter()
        .filter(|e| e.im > 0.0)
        .map(|e| e.im / std::f64::consts::TAU)
        .collect();
    freqs.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(freqs.len(), 11, "every mode is underdamped: {freqs:?}");
    // Reference: 1.54, 1.67-1.68 (three seat modes), 2.62, 3.17, 6.29, 13.4-14.1 Hz.
    let expect = [
        (1.54, 0.01),
        (1.675, 0.012),
        (1.675, 0.012),
        (1.675, 0.012),
        (2.62, 0.01),
        (3.17, 0.01),
        (6.29, 0.01),
    ];
    for (f, (e, tol)) in freqs.iter().zip(expect) {
        assert!((f - e).abs() <= tol, "frequencies {freqs:?}");
    }
    for f in &freqs[7..] {
        assert!((13.25..=14.15).contains(f), "wheel modes {freqs:?}");
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    let mut rng = Mix(7);
    for seats in [Seats::all(), Seats::none(), Seats::parse("b,c").unwrap()] {
        let vehicle = Vehicle::new(&Params::default(), seats).unwrap();
        for _ in 0..20 {
            let y = random_state(&vehicle, &mut rng, 0.05);
            let v = random_state(&vehicle, &mut rng, 1.0);
            let t = 0.3 * rng.next().abs();
            let jv = vehicle.jvp(t, &y, &v);
            let eps = 1e-7;
            let fp = vehicle.rhs(t, &std::array::from_fn(|i| y[i] + eps * v[i]));
            let fm = vehicle.rhs(t, &std::array::from_fn(|i| y[i] - eps * v[i]));
            let scale = jv.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            for i in 0..STATE_LEN {
                let fd = (fp[i] - fm[i]) / (2.0 * eps);
                // Central differences: error O(eps^2 f''') plus rounding O(|f| 1e-16 / eps).
                assert!(
                    (fd - jv[i]).abs() <= 1e-5 * scale,
                    "component {i}: fd {fd}, jvp {}",
                    jv[i]
                );
            }
            for (i, x) in jv.iter().enumerate().skip(2 * vehicle.dof()) {
                assert!(x.abs() < 1e-300, "inactive slot {i} moved");
            }
        }
    }
}

#[test]
fn specialised_powers_agree_with_the_general_law() {
    let mut rng = Mix(11);
    let params = Params::default();
    let fast = Vehicle::new(&params, Seats::all()).unwrap();
    let general = Vehicle::with_general_powers(&params, Seats::all()).unwrap();
    for _ in 0..200 {
        let y = random_state(&fast, &mut rng, 0.1);
        let t = rng.next();
        let a = fast.rhs(t, &y);
        let b = general.rhs(t, &y);
        for i in 0..STATE_LEN {
            assert!(
                (a[i] - b[i]).abs() <= 1e-10 * a[i].abs().max(1.0),
                "slot {i}: {} vs {}",
                a[i],
                b[i]
            );
        }
    }
}

#[test]
fn energy_is_conserved_without_dampers_on_a_flat_road() {
    let mut params = Params {
        amp: 0.0,
        ..Params::default()
    };
    for name in [
        "c_suf", "c_sdf", "c_sur", "c_sdr", "c_a", "c_b", "c_c", "c_d", "c_usf", "c_usr",
    ] {
        params.set(name, 0.0).unwrap();
    }
    let vehicle = Vehicle::new(&params, Seats::all()).unwrap();
    let rest = vehicle.energy(0.0, &[0.0; STATE_LEN]);
    let mut y0 = [0.0; STATE_LEN];
    for (name, value) in [
        ("z_s", 0.03),
        ("phi", 0.01),
        ("theta", -0.008),
        ("zu_fl", 0.005),
        ("z_b", -0.02),
        ("z_c_dot", 0.1),
    ] {
        y0[vehicle.index_of(name).unwrap()] = value;
    }
    let e0 = vehicle.energy(0.0, &y0) - rest;
    let period = 1.0 / params.freq;
    // RK4 is slightly dissipative: its energy error per unit time scales as h^4, about
    // 4e-4 here at 200 steps per period, so use 1000 steps per period (~6e-7).
    let mut rk4 = Rk4::new(0.0, y0, period / 1000.0);
    let mut recorder = Recorder::new();
    integrate(&vehicle, &mut rk4, 100.0 * period, &mut recorder).unwrap();
    let worst = recorder
        .times
        .iter()
        .zip(&recorder.states)
        .map(|(t, y)| ((vehicle.energy(*t, y) - rest - e0) / e0).abs())
        .fold(0.0f64, f64::max);
    assert!(e0 > 1.0, "the start must hold real energy, got {e0} J");
    assert!(worst < 1e-5, "relative energy drift {worst}");
}

#[test]
fn coordinate_names_and_indices_follow_the_layout() {
    let vehicle = Vehicle::new(&Params::default(), Seats::parse("b,d").unwrap()).unwrap();
    assert_eq!(
        vehicle.coordinate_names(),
        ["z_b", "z_d", "z_s", "phi", "theta", "zu_fl", "zu_fr", "zu_rl", "zu_rr"]
    );
    assert_eq!(vehicle.index_of("z_s"), Some(2));
    assert_eq!(vehicle.index_of("z_s_dot"), Some(11));
    assert_eq!(vehicle.index_of("z_a"), None);
    assert_eq!(vehicle.dim(), 18);
}

#[test]
fn sign_conventions_follow_the_geometry() {
    // Positive roll lifts the left side: the left suspensions extend, so their springs pull
    // the body back (negative roll acceleration) and lift the left wheels.
    let params = Params {
        amp: 0.0,
        ..Params::default()
    };
    let vehicle = Vehicle::new(&params, Seats::none()).unwrap();
    let mut y = [0.0; STATE_LEN];
    y[vehicle.index_of("phi").unwrap()] = 0.01;
    let f = vehicle.rhs(0.0, &y);
    let d = vehicle.dof();
    assert!(f[d + vehicle.index_of("phi").unwrap()] < 0.0);
    assert!(f[d + vehicle.index_of("zu_fl").unwrap()] > 0.0);
    assert!(f[d + vehicle.index_of("zu_fr").unwrap()] < 0.0);
    // Positive pitch lowers the front: the front suspensions compress and push the front
    // wheels down.
    let mut y = [0.0; STATE_LEN];
    y[vehicle.index_of("theta").unwrap()] = 0.01;
    let f = vehicle.rhs(0.0, &y);
    assert!(f[d + vehicle.index_of("theta").unwrap()] < 0.0);
    assert!(f[d + vehicle.index_of("zu_fl").unwrap()] < 0.0);
    assert!(f[d + vehicle.index_of("zu_rl").unwrap()] > 0.0);
}

/// Largest difference over the positions between RK4 with `steps` steps per period and
/// DOP853 (rtol 1e-10) after 20 periods from rest.
fn rk4_position_error(vehicle: &Vehicle, steps: u32) -> f64 {
    use ridechaos_core::integrate::Integrator;
    use ridechaos_core::simulation::{simulate, Window};
    let window = Window {
        transient_periods: 0,
        kept_periods: 20,
        samples_per_period: 0,
        max_step: f64::INFINITY,
    };
    let run = |integrator| simulate(vehicle, &integrator, [0.0; STATE_LEN], &window).unwrap();
    let rk4 = run(Integrator::Rk4 {
        steps_per_period: steps,
    });
    let dop = run(Integrator::Dop853 {
        rtol: 1e-10,
        atol: 1e-12,
    });
    assert!((rk4.t_end - dop.t_end).abs() < 1e-12);
    (0..vehicle.dof())
        .map(|i| (rk4.final_state[i] - dop.final_state[i]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn rk4_and_dop853_agree_after_20_periods() {
    // Measured at the default case from rest: 1.5e-6 m (11 DOF), 0.3e-6 (7 DOF), 0.7e-6
    // (8 DOF) at 200 steps per period, dominated by the wheel coordinates. The damper law
    // switches coefficient at zero rate, so the right-hand side is only piecewise smooth and
    // the difference does not fall exactly as h^4; 400 steps per period bring every seat set
    // below 1e-6 m.
    for seats in [Seats::all(), Seats::none(), Seats::paper_order(1)] {
        let vehicle = Vehicle::new(&Params::default(), seats).unwrap();
        let coarse = rk4_position_error(&vehicle, 200);
        let fine = rk4_position_error(&vehicle, 400);
        assert!(coarse < 2e-6, "{seats}: {coarse} at 200 steps per period");
        assert!(fine < 1e-6, "{seats}: {fine} at 400 steps per period");
    }
}

#[test]
fn tangent_and_two_trajectory_exponents_agree_at_a_regular_setting() {
    use ridechaos_core::analysis::lyapunov::{
        max_exponent, max_exponent_two_trajectories, LyapunovSettings,
    };
    let params = Params {
        k_b: 25000.0,
        k_sf: 50000.0,
        ..Params::default()
    };
    let vehicle = Vehicle::new(&params, Seats::all()).unwrap();
    let settings = LyapunovSettings {
        transient_periods: 200,
        periods: 400,
        ..LyapunovSettings::default()
    };
    let tangent = max_exponent(&vehicle, [0.0; STATE_LEN], &settings).unwrap();
    let pair = max_exponent_two_trajectories(&vehicle, [0.0; STATE_LEN], 1e-9, &settings).unwrap();
    let (a, b) = (tangent.maximal(), pair.maximal());
    assert!(
        a < -0.1,
        "a stable periodic orbit has a negative exponent, got {a}"
    );
    assert!(
        (a - b).abs() < 0.02 * a.abs(),
        "tangent {a} vs two-trajectory {b}"
    );
}

#[test]
fn verdicts_do_not_depend_on_the_step() {
    use ridechaos_core::analysis::classify::{classify, ClassifySettings, Indicators, Verdict};
    use ridechaos_core::integrate::Integrator;
    use ridechaos_core::simulation::Window;
    // The window of `ridechaos classify` on the vehicle: 1000 kept periods give the
    // exponent the precision a torus verdict needs (its 3-SE interval within the floor).
    let window = Window {
        transient_periods: 300,
        kept_periods: 1000,
        samples_per_period: 0,
        max_step: f64::INFINITY,
    };
    // A torus (35, 58 deg) and a period-1 orbit (27 deg).
    for phase_fr in [35.0, 58.0, 27.0] {
        let params = Params {
            phase_fr,
            ..Params::default()
        };
        let vehicle = Vehicle::new(&params, Seats::all()).unwrap();
        let settings = ClassifySettings {
            observable: vehicle.index_of("z_s").unwrap(),
            observable_rate: vehicle.index_of("z_s_dot"),
            ..ClassifySettings::default()
        };
        let verdicts: Vec<_> = [200, 400]
            .iter()
            .map(|&steps| {
                let c = classify(
                    &vehicle,
                    &Integrator::Rk4 {
                        steps_per_period: steps,
                    },
                    [0.0; STATE_LEN],
                    &window,
                    &settings,
                    Indicators {
                        lyapunov: true,
                        spectrum: false,
                    },
                );
                (c.verdict, c.period)
            })
            .collect();
        assert_eq!(verdicts[0], verdicts[1], "phase_fr = {phase_fr}");
        // The verdicts are grounded (no fallback): the tori have an exponent consistent
        // with zero.
        if phase_fr > 28.0 {
            assert_eq!(
                verdicts[0],
                (Verdict::QuasiPeriodic, None),
                "phase_fr = {phase_fr}"
            );
        }
        if phase_fr < 28.0 {
            // Between the paper's irregular bands 0-25 and 28-86 deg: period 1.
            assert_eq!(verdicts[0], (Verdict::Periodic, Some(1)));
        }
    }
}

#[test]
fn fast_path_gives_the_bits_of_the_scalar_reference() {
    let mut rng = Mix(23);
    for seats in [Seats::all(), Seats::none(), Seats::parse("a,d").unwrap()] {
        for params in [
            Params::default(),
            Params {
                n_sf: 1.3,
                n_sr: 1.3,
                n_usf: 1.0,
                n_usr: 1.0,
                ..Params::default()
            },
            // Front and rear laws differ.
            Params {
                n_sf: 1.4,
                ..Params::default()
            },
        ] {
            for vehicle in [
                Vehicle::new(&params, seats).unwrap(),
                Vehicle::with_general_powers(&params, seats).unwrap(),
                Vehicle::new(&params, seats)
                    .unwrap()
                    .with_tyre_contact(TyreContact::Unilateral),
            ] {
                for _ in 0..100 {
                    // Angles beyond the series limit now and then.
                    let y = random_state(&vehicle, &mut rng, 0.5);
                    let t = rng.next();
                    let fast = vehicle.rhs(t, &y).map(f64::to_bits);
                    let reference = vehicle.rhs_reference(t, &y).map(f64::to_bits);
                    assert_eq!(fast, reference, "{seats} at t = {t}");
                }
            }
        }
    }
}

#[test]
fn tangent_model_matches_dual_numbers_with_the_rhs_own_f() {
    let mut rng = Mix(31);
    let general = Params {
        n_sf: 1.37,
        n_sr: 1.62,
        n_usf: 1.1,
        n_usr: 1.83,
        ..Params::default()
    };
    // Unilateral corners seen off and on the road, over every case.
    let (mut airborne, mut in_contact) = (0, 0);
    for seats in all_seat_sets() {
        for (params, law) in [
            (Params::default(), TyreContact::Bilateral),
            (Params::default(), TyreContact::Unilateral),
            (general, TyreContact::Bilateral),
            (general, TyreContact::Unilateral),
        ] {
            let vehicle = Vehicle::new(&params, seats).unwrap().with_tyre_contact(law);
            // Small states, and large ones: angles past the series limit, tyres in tension.
            for scale in [0.01, 0.05, 0.5, 2.0] {
                for _ in 0..10 {
                    let y = random_state(&vehicle, &mut rng, scale);
                    let vs: Vec<VehicleState> = (0..3)
                        .map(|_| random_state(&vehicle, &mut rng, 1.0))
                        .collect();
                    let t = rng.next();
                    let mut jvs = vec![[0.0; STATE_LEN]; vs.len()];
                    let f = vehicle.rhs_and_jvps(t, &y, &vs, &mut jvs);
                    assert_eq!(
                        f.map(f64::to_bits),
                        vehicle.rhs(t, &y).map(f64::to_bits),
                        "{seats}: f is the right-hand side's own"
                    );
                    for (v, jv) in vs.iter().zip(&jvs) {
                        let (_, dual) = vehicle.dual_rhs(t, &y, v);
                        let scale = dual.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                        for i in 0..STATE_LEN {
                            assert!(
                                (jv[i] - dual[i]).abs() <= 1e-12 * scale,
                                "{seats}, {law:?}, component {i}: {} vs dual {}",
                                jv[i],
                                dual[i]
                            );
                        }
                        assert_eq!(
                            jv.map(f64::to_bits),
                            vehicle.jvp(t, &y, v).map(f64::to_bits)
                        );
                    }
                    if law == TyreContact::Unilateral {
                        for reading in vehicle.corner_readings(t, &y) {
                            if reading.airborne {
                                airborne += 1;
                            } else {
                                in_contact += 1;
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(
        airborne > 100 && in_contact > 100,
        "{airborne} airborne, {in_contact} in contact"
    );
}

/// The tyre loads the contact statistics count are the tyre law of the specification,
/// evaluated here from the parameters alone: `F = K sgn(e) |e|^n + c (z_u' - r')`, `K = 100^(n-1)
/// k`, `e = z_u - r - e0` with the static deflection `e0` that carries the static load.
#[test]
fn tyre_loads_follow_the_specified_tyre_law() {
    use ridechaos_models::vehicle::{Road, SineRoad, TyreContact};
    let mut rng = Mix(47);
    let params = Params {
        n_usr: 1.6,
        ..Params::default()
    };
    let road = SineRoad::new(params.amp, params.freq, params.phase_lr, params.phase_fr);
    let (mut pulling, mut airborne) = (0, 0);
    for seats in [Seats::none(), Seats::parse("b,c").unwrap(), Seats::all()] {
        for law in [TyreContact::Bilateral, TyreContact::Unilateral] {
            let vehicle = Vehicle::new(&params, seats).unwrap().with_tyre_contact(law);
            let (np, dof) = (seats.dof() - 7, seats.dof());
            for _ in 0..50 {
                let y = random_state(&vehicle, &mut rng, 0.05);
                let t = rng.next().abs();
                let inputs = road.inputs(t);
                for (j, reading) in vehicle.corner_readings(t, &y).iter().enumerate() {
                    let (k, n, c) = if j < 2 {
                        (params.k_usf, params.n_usf, params.c_usf)
                    } else {
                        (params.k_usr, params.n_usr, params.c_usr)
                    };
                    let coefficient = 100f64.powf(n - 1.0) * k;
                    let e0 = (reading.static_tyre_load / coefficient).powf(1.0 / n);
                    let e = y[np + 3 + j] - inputs.height[j] - e0;
                    let spring_damper = coefficient * e.signum() * e.abs().powf(n)
                        + c * (y[dof + np + 3 + j] - inputs.rate[j]);
                    let expected = match law {
                        TyreContact::Unilateral if spring_damper >= 0.0 => 0.0,
                        _ => -spring_damper,
                    };
                    let scale = reading.static_tyre_load;
                    assert!(
                        (reading.tyre_load - expected).abs() <= 1e-9 * scale,
                        "{seats} {law:?} corner {j}: {} against {expected}",
                        reading.tyre_load
                    );
                    assert_eq!(
                        reading.airborne,
                        law == TyreContact::Unilateral && spring_damper >= 0.0
                    );
                    pulling += (spring_damper > 0.0) as usize;
                    airborne += reading.airborne as usize;
                }
            }
        }
    }
    // The states reach both signs of the tyre force.
    assert!(
        pulling > 20 && airborne > 10,
        "{pulling} pulling, {airborne} airborne"
    );
}

/// The bits of the state after 20 periods of RK4 (200 steps a period) from rest.
fn rk4_bits<S: System<State = VehicleState>>(system: &S, period: f64) -> [u64; STATE_LEN] {
    let mut rk4 = Rk4::new(0.0, [0.0; STATE_LEN], period / 200.0);
    integrate(system, &mut rk4, 20.0 * period, &mut ()).unwrap();
    Stepper::<S>::y(&rk4).map(f64::to_bits)
}

/// The vehicle with the default stages: RK4 forms each in memory, then calls the right-hand
/// side.
struct StagesInMemory<'a>(&'a Vehicle);

impl System for StagesInMemory<'_> {
    type State = VehicleState;
    fn rhs(&self, t: f64, y: &VehicleState) -> VehicleState {
        self.0.rhs(t, y)
    }
    fn rhs_into(&self, t: f64, y: &VehicleState, out: &mut VehicleState) {
        self.0.rhs_into(t, y, out)
    }
    fn forcing_period(&self) -> Option<f64> {
        self.0.forcing_period()
    }
}

#[test]
fn stages_formed_as_the_right_hand_side_reads_them_keep_the_bits_of_rk4() {
    // The vehicle forms each RK4 stage `y + a k` inside its right-hand side; the default
    // forms it in memory first. Every seat count and both contact laws, 20 periods.
    for seats in all_seat_sets() {
        for law in [TyreContact::Bilateral, TyreContact::Unilateral] {
            let mut vehicle = Vehicle::new(&Params::default(), seats)
                .unwrap()
                .with_tyre_contact(law);
            vehicle.tabulate_road(200);
            let period = vehicle.forcing_period().unwrap();
            let inside = rk4_bits(&vehicle, period);
            let in_memory = rk4_bits(&StagesInMemory(&vehicle), period);
            assert_eq!(inside, in_memory, "seats {seats:?}, {law:?}");
            // The integration moved the state (not a comparison of two zero states).
            assert!(inside.iter().any(|&b| b != 0));
        }
    }
}

//! Vehicles in SIMD lanes give, lane by lane, the bytes each vehicle gives alone.

use crate::common::{bits, Outcome};
use ridechaos_core::integrate::Integrator;
use ridechaos_core::simulation::{simulate_from, Window};
use ridechaos_core::sweep::PointSettings;
use ridechaos_models::vehicle::{
    simulate_vehicles, Coord, LaneWidth, Params, Seats, Vehicle, VehicleState, STATE_LEN,
};

/// A phase sweep with a point that diverges from its start among them.
fn vehicles(seats: Seats, tabulated: bool) -> (Vec<Vehicle>, Vec<VehicleState>) {
    let mut vehicles = Vec::new();
    let mut starts = Vec::new();
    for i in 0..19 {
        let params = Params {
            phase_fr: 20.0 * i as f64,
            amp: if i == 6 { 0.4 } else { 0.05 },
            ..Params::default()
        };
        let mut vehicle = Vehicle::new(&params, seats).unwrap();
        if tabulated {
            assert!(vehicle.tabulate_road(64));
        }
        let mut start = [0.0; STATE_LEN];
        if i == 9 {
            // Far beyond any physical motion: diverges within a few steps.
            start[seats.dof()] = 1e9;
        }
        vehicles.push(vehicle);
        starts.push(start);
    }
    (vehicles, starts)
}

/// The recorded coordinates `names` of `vehicle`.
fn coords(vehicle: &Vehicle, names: &[&str]) -> Vec<Coord> {
    names
        .iter()
        .map(|name| Coord {
            name: name.to_string(),
            index: vehicle.index_of(name).unwrap(),
        })
        .collect()
}

/// Sweep points of `transient` + `periods` periods of RK4 with `steps_per_period` steps.
fn rk4_points(
    steps_per_period: u32,
    transient: u64,
    periods: u64,
    lyapunov: bool,
) -> PointSettings {
    PointSettings {
        integrator: Integrator::Rk4 { steps_per_period },
        transient,
        periods,
        min_transient_s: 0.0,
        min_window_s: 0.0,
        max_step: f64::INFINITY,
        lyapunov,
    }
}

#[test]
fn lanes_reproduce_each_vehicle_alone_whatever_the_width() {
    let integrator = Integrator::Rk4 {
        steps_per_period: 64,
    };
    let window = Window {
        transient_periods: 6,
        kept_periods: 5,
        samples_per_period: 4,
        max_step: f64::INFINITY,
    };
    for seats in [Seats::all(), Seats::none()] {
        for tabulated in [false, true] {
            let (vehicles, starts) = vehicles(seats, tabulated);
            let alone: Vec<Vec<u64>> = vehicles
                .iter()
                .zip(&starts)
                .map(|(v, y0)| bits(&simulate_from(v, &integrator, 0.0, *y0, &window)))
                .collect();
            assert_eq!(alone[9][0], u64::MAX, "the point started far away diverges");
            assert!(alone.iter().filter(|b| b[0] != u64::MAX).count() >= 17);
            for width in [LaneWidth::One, LaneWidth::Four, LaneWidth::Eight] {
                let lanes = simulate_vehicles(&vehicles, &integrator, &starts, &window, width);
                assert_eq!(lanes.len(), vehicles.len());
                for (i, (l, a)) in lanes.iter().zip(&alone).enumerate() {
                    assert!(
                        bits(l) == *a,
                        "{seats}, {width:?}, point {i}, table {tabulated}"
                    );
                }
            }
            // Split between two threads at an odd place: the same bytes again.
            let halves: Vec<Outcome> = std::thread::scope(|s| {
                let (a, b) = (vehicles.split_at(7), starts.split_at(7));
                let first = s.spawn(|| {
                    simulate_vehicles(
                        a.0,
                        &integrator,
                        b.0,
                        &window,
                        LaneWidth::for_trajectories(),
                    )
                });
                let second = s.spawn(|| {
                    simulate_vehicles(
                        a.1,
                        &integrator,
                        b.1,
                        &window,
                        LaneWidth::for_trajectories(),
                    )
                });
                let mut all = first.join().unwrap();
                all.extend(second.join().unwrap());
                all
            });
            for (i, (l, a)) in halves.iter().zip(&alone).enumerate() {
                assert!(bits(l) == *a, "{seats}, two threads, point {i}");
            }
        }
    }
}

#[test]
fn vehicles_that_cannot_share_lanes_are_computed_alone() {
    let integrator = Integrator::default();
    let window = Window {
        transient_periods: 2,
        kept_periods: 2,
        samples_per_period: 0,
        max_step: f64::INFINITY,
    };
    // Different frequencies (time grids) and spring laws side by side.
    let vehicles: Vec<Vehicle> = [
        Params::default(),
        Params {
            freq: 2.0,
            ..Params::default()
        },
        Params {
            n_sf: 1.4,
            ..Params::default()
        },
        Params::default(),
    ]
    .iter()
    .map(|p| Vehicle::new(p, Seats::all()).unwrap())
    .collect();
    let starts = vec![[0.0; STATE_LEN]; vehicles.len()];
    let lanes = simulate_vehicles(&vehicles, &integrator, &starts, &window, LaneWidth::Eight);
    for ((l, v), y0) in lanes.iter().zip(&vehicles).zip(&starts) {
        assert!(bits(l) == bits(&simulate_from(v, &integrator, 0.0, *y0, &window)));
    }
}

#[test]
fn sweep_points_in_lanes_give_the_outcomes_computed_one_by_one() {
    use ridechaos_models::vehicle::VehicleTask;
    let seats = Seats::all();
    let vehicle = Vehicle::new(&Params::default(), seats).unwrap();
    let coords = coords(&vehicle, &["z_s", "theta"]);
    // With the exponent at every point too: then computed side by side in lanes.
    for lyapunov in [false, true] {
        let settings = rk4_points(100, 20, 30, lyapunov);
        let task = VehicleTask::new(
            Params::default(),
            seats,
            vec!["phase_fr".into(), "amp".into()],
            coords.clone(),
            settings,
            seats.dof(),
        );
        // Phases and amplitudes, and a point whose parameters are refused (negative amplitude).
        let values: Vec<Vec<f64>> = (0..11)
            .map(|i| {
                let amp = match i {
                    4 => 0.5,
                    7 => -1.0,
                    _ => 0.05,
                };
                vec![36.0 * i as f64, amp]
            })
            .collect();
        let start = [0.0; STATE_LEN];
        let batch = task.compute_batch(&values, &start);
        for (v, b) in values.iter().zip(&batch) {
            let alone = task.compute(v, &start);
            // Debug prints every float with round-trip digits.
            assert_eq!(format!("{b:?}"), format!("{alone:?}"), "point {v:?}");
        }
        assert!(batch[7].is_err() && batch.iter().filter(|b| b.is_ok()).count() == 10);
        let with_exponent = batch
            .iter()
            .filter(|b| b.as_ref().is_ok_and(|(o, _)| o.mle_per_s.is_some()))
            .count();
        assert_eq!(
            with_exponent,
            if lyapunov { 10 } else { 0 },
            "lyapunov {lyapunov}"
        );
    }
}

#[test]
fn a_periodic_sweep_point_reports_its_floquet_exponent_which_the_tangent_estimate_approaches() {
    use ridechaos_core::analysis::classify::{
        classify_trajectory, ClassifySettings, Indicators, Verdict,
    };
    use ridechaos_models::vehicle::VehicleTask;
    let seats = Seats::all();
    let vehicle = Vehicle::new(&Params::default(), seats).unwrap();
    let coords = coords(&vehicle, &["z_s"]);
    let settings = rk4_points(200, 300, 200, true);
    let task = VehicleTask::new(
        Params::default(),
        seats,
        vec!["phase_fr".into()],
        coords.clone(),
        settings.clone(),
        seats.dof(),
    );
    // phase_fr = 27 deg: a stable period-1 orbit of the 11-DOF model.
    let start = [0.0; STATE_LEN];
    let (point, _) = task.compute(&[27.0], &start).unwrap();
    assert_eq!((point.verdict, point.period), (Verdict::Periodic, Some(1)));
    let floquet = point.mle_per_s.unwrap();
    // The same point classified with the tangent method over the 1000 periods the sweep
    // would integrate for its exponent.
    let params = Params {
        phase_fr: 27.0,
        ..Params::default()
    };
    let vehicle = Vehicle::new(&params, seats).unwrap();
    let window = settings.window(1.0 / params.freq);
    let trajectory = simulate_from(&vehicle, &settings.integrator, 0.0, start, &window).unwrap();
    let classify = ClassifySettings {
        min_exponent_periods: 1000,
        observable: coords[0].index,
        ..ClassifySettings::default()
    };
    let indicators = Indicators {
        lyapunov: true,
        spectrum: false,
    };
    let tangent = classify_trajectory(
        &vehicle,
        &settings.integrator,
        &trajectory,
        &window,
        &classify,
        indicators,
    );
    assert_eq!(tangent.verdict, Verdict::Periodic);
    // Its running estimate carries a 1/t tail (the log of the start vector's share of the
    // leading direction over 1000 T = 312.5 s): a few thousandths of 1/s here.
    let running = tangent.mle_per_s.unwrap();
    assert!(floquet < -0.1, "{floquet}");
    assert!((running - floquet).abs() < 0.01, "{running} vs {floquet}");
}

#[test]
fn unilateral_sweep_points_lift_off_differ_from_bilateral_and_match_one_by_one() {
    use ridechaos_models::vehicle::{TyreContact, VehicleTask};
    let seats = Seats::all();
    let vehicle = Vehicle::new(&Params::default(), seats).unwrap();
    let coords = coords(&vehicle, &["z_s"]);
    let settings = rk4_points(100, 20, 30, false);
    let task = |law| {
        VehicleTask::new(
            Params::default(),
            seats,
            vec!["amp".into()],
            coords.clone(),
            settings.clone(),
            seats.dof(),
        )
        .with_tyre_contact(law)
    };
    let (bilateral, unilateral) = (task(TyreContact::Bilateral), task(TyreContact::Unilateral));
    // Road amplitudes of 8 to 15 cm, where the tyres of the default car would pull.
    let values: Vec<Vec<f64>> = (0..9).map(|i| vec![0.08 + 0.01 * i as f64]).collect();
    let start = [0.0; STATE_LEN];

    // At these amplitudes the unilateral law lets a wheel leave the ground.
    let lifting = Vehicle::new(
        &Params {
            amp: values[0][0],
            ..Params::default()
        },
        seats,
    )
    .unwrap()
    .with_tyre_contact(TyreContact::Unilateral);
    let window = Window {
        transient_periods: 20,
        kept_periods: 10,
        samples_per_period: 100,
        max_step: f64::INFINITY,
    };
    let run = simulate_from(&lifting, &settings.integrator, 0.0, start, &window).unwrap();
    let airborne = run
        .times
        .iter()
        .zip(&run.states)
        .filter(|(t, y)| lifting.corner_readings(**t, y).iter().any(|r| r.airborne))
        .count();
    assert!(airborne > 0, "no wheel left the ground");

    let lanes = unilateral.compute_batch(&values, &start);
    for (v, b) in values.iter().zip(&lanes) {
        let alone = unilateral.compute(v, &start);
        assert_eq!(format!("{b:?}"), format!("{alone:?}"), "point {v:?}");
    }
    let other = bilateral.compute_batch(&values, &start);
    let differing = lanes
        .iter()
        .zip(&other)
        .filter(|(u, b)| format!("{u:?}") != format!("{b:?}"))
        .count();
    assert_eq!(differing, values.len(), "the laws gave the same outcomes");
}

#[test]
fn maximal_exponents_in_lanes_reproduce_each_vehicle_alone_whatever_the_width() {
    use ridechaos_core::analysis::lyapunov::{max_exponent_from, LyapunovSettings};
    use ridechaos_models::vehicle::max_exponents;
    let steps = 64;
    let settings = LyapunovSettings {
        integrator: Integrator::Rk4 {
            steps_per_period: steps,
        },
        transient_periods: 0,
        periods: 40,
        ..LyapunovSettings::default()
    };
    for seats in [Seats::all(), Seats::none()] {
        for tabulated in [false, true] {
            let (mut vehicles, mut starts) = vehicles(seats, tabulated);
            // A point with another forcing period (it cannot share lanes) in the middle.
            let mut other = Vehicle::new(
                &Params {
                    freq: 2.0,
                    ..Params::default()
                },
                seats,
            )
            .unwrap();
            if tabulated {
                assert!(other.tabulate_road(64));
            }
            vehicles.insert(3, other);
            starts.insert(3, [0.0; STATE_LEN]);
            // Start from the end of a short transient, at a whole number of periods.
            let t1 = 4.0 / Params::default().freq;
            let window = Window {
                transient_periods: 4,
                kept_periods: 0,
                samples_per_period: 0,
                max_step: f64::INFINITY,
            };
            let starts: Vec<VehicleState> = vehicles
                .iter()
                .zip(&starts)
                .map(
                    |(v, y0)| match simulate_from(v, &settings.integrator, 0.0, *y0, &window) {
                        Ok(t) => t.final_state,
                        Err(_) => *y0,
                    },
                )
                .collect();
            let refs: Vec<&Vehicle> = vehicles.iter().collect();
            let alone: Vec<String> = refs
                .iter()
                .zip(&starts)
                .map(|(v, y)| format!("{:?}", max_exponent_from(*v, t1, *y, &settings)))
                .collect();
            assert!(
                alone[10].contains("Diverged"),
                "the point started far away diverges"
            );
            assert_eq!(alone.iter().filter(|a| a.contains("Diverged")).count(), 1);
            for width in [LaneWidth::One, LaneWidth::Four, LaneWidth::Eight] {
                let lanes = max_exponents(&refs, t1, &starts, &settings, width);
                assert_eq!(lanes.len(), refs.len());
                for (i, (l, a)) in lanes.iter().zip(&alone).enumerate() {
                    // Debug prints every float with round-trip digits.
                    assert!(
                        format!("{l:?}") == *a,
                        "{seats}, {width:?}, point {i}, table {tabulated}"
                    );
                }
            }
        }
    }
}

#[test]
fn continuation_points_classified_later_share_lanes_for_their_exponents_with_the_same_bytes() {
    use ridechaos_models::vehicle::VehicleTask;
    let seats = Seats::none();
    let vehicle = Vehicle::new(&Params::default(), seats).unwrap();
    let coords = coords(&vehicle, &["z_s"]);
    let settings = rk4_points(64, 10, 20, true);
    let task = VehicleTask::new(
        Params::default(),
        seats,
        vec!["phase_fr".into()],
        coords,
        settings,
        seats.dof(),
    );
    // A chain of points, each from the end of the one before: one by one, and advanced all
    // before any is classified (so that the first classification computes four exponents
    // in lanes), classified in reverse order on two threads, one of them never classified.
    let values: Vec<Vec<f64>> = (0..9).map(|i| vec![40.0 * i as f64]).collect();
    let mut start = [0.0; STATE_LEN];
    let mut alone = Vec::new();
    for v in &values {
        let (outcome, end) = task.compute(v, &start).unwrap();
        alone.push(format!("{outcome:?}"));
        start = end;
    }
    let mut start = [0.0; STATE_LEN];
    let mut deferred = Vec::new();
    for v in &values {
        let (rest, end) = task.advance(v, &start).unwrap();
        deferred.push(rest);
        start = end;
    }
    drop(deferred.remove(4));
    let later: Vec<(usize, String)> = std::thread::scope(|s| {
        let mut pairs: Vec<_> = deferred.into_iter().enumerate().rev().collect();
        let odd: Vec<_> = pairs.split_off(pairs.len() / 2);
        let a = s.spawn(move || {
            odd.into_iter()
                .map(|(i, rest)| (i, format!("{:?}", rest())))
                .collect::<Vec<_>>()
        });
        let mut all: Vec<_> = pairs
            .into_iter()
            .map(|(i, rest)| (i, format!("{:?}", rest())))
            .collect();
        all.extend(a.join().unwrap());
        all
    });
    assert_eq!(later.len(), 8);
    for (i, outcome) in later {
        let point = if i >= 4 { i + 1 } else { i };
        assert!(outcome == alone[point], "point {point}");
        assert!(
            outcome.contains("mle_per_s: Some("),
            "point {point}: {outcome}"
        );
    }
}

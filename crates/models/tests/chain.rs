//! A settling frequency response started from the secant predictor settles in fewer
//! periods than the plain continuation, at the same orbits.

use ridechaos_core::integrate::Integrator;
use ridechaos_core::sweep::{
    Collect, Direction, Grid, PointOutcome, PointSettings, PointTask, RunControl, Sweep, SweepMode,
};
use ridechaos_models::vehicle::{
    Coord, Params, PredictedChain, Seats, Settling, Vehicle, VehicleTask, CHAIN_START, STATE_LEN,
};

/// The frequency response's points on `grid`, up, from `initial`.
fn response<T: PointTask<Output = PointOutcome>>(
    task: &T,
    grid: Grid,
    initial: &T::State,
) -> Vec<PointOutcome> {
    let mut sink = Collect::new();
    Sweep::new(grid, Direction::Up, SweepMode::Continuation)
        .run(task, initial, &RunControl::new(), &mut sink, &mut ())
        .unwrap_or_else(|_| panic!("the sweep failed"));
    sink.records.into_iter().map(|r| r.output).collect()
}

/// The 11-DOF frequency response's task, z_s recorded, settling to 1e-6 within a cap of
/// `cap` transient periods, the fixed window 10 periods and at least 2 s.
fn settling_task(cap: u64) -> VehicleTask {
    let vehicle = Vehicle::new(&Params::default(), Seats::all()).unwrap();
    let coords = vec![Coord {
        name: "z_s".into(),
        index: vehicle.index_of("z_s").unwrap(),
    }];
    let settings = PointSettings {
        integrator: Integrator::Rk4 {
            steps_per_period: 200,
        },
        transient: cap,
        periods: 10,
        min_transient_s: 0.0,
        min_window_s: 2.0,
        max_step: 1.0 / 280.0,
        lyapunov: false,
    };
    VehicleTask::new(
        Params::default(),
        Seats::all(),
        vec!["freq".into()],
        coords,
        settings,
        vehicle.dof(),
    )
    .without_orbit_confirmation()
    .with_settling(Settling {
        tolerance: 1e-6,
        kept_periods: 2,
    })
}

/// The recorded amplitudes of `a` and `b` point by point agree within 1e-4 of the largest
/// of `a`'s.
fn assert_same_amplitudes(a: &[PointOutcome], b: &[PointOutcome]) {
    assert_eq!(a.len(), b.len());
    let largest = a.iter().map(|p| p.amplitude[0]).fold(0.0, f64::max);
    for (i, (p, q)) in a.iter().zip(b).enumerate() {
        let d = (p.amplitude[0] - q.amplitude[0]).abs();
        assert!(d < 1e-4 * largest, "point {i}: {d:e} of {largest}");
    }
}

#[test]
fn a_predicted_start_settles_a_lightly_damped_branch_sooner_at_the_same_orbits() {
    // 3.00-3.06 Hz by 0.001 Hz, 11 DOF: period-1 orbits whose slowest Floquet multipliers
    // lie near 0.8 per period, so that the plain continuation needs 20-30 periods to settle
    // to 1e-6 of the range. The cap of 200 periods lets every point settle either way.
    let task = settling_task(200);
    let grid = Grid::new(3.0, 3.06, 0.001).unwrap();
    let plain = response(&task, grid, &[0.0; STATE_LEN]);
    let predicted = response(&PredictedChain(&task), grid, &CHAIN_START);
    assert_eq!(plain.len(), 61);
    let periods = |points: &[PointOutcome]| -> Vec<u64> {
        points
            .iter()
            .map(|p| p.settled_after.expect("settled within the cap"))
            .collect()
    };
    let (plain_periods, predicted_periods) = (periods(&plain), periods(&predicted));
    assert!(
        plain_periods
            .iter()
            .chain(&predicted_periods)
            .all(|&n| n < 200),
        "{plain_periods:?} {predicted_periods:?}"
    );
    // The first three points have nothing to extrapolate from: the same bytes.
    assert_eq!(plain_periods[..3], predicted_periods[..3]);
    let (a, b): (u64, u64) = (plain_periods.iter().sum(), predicted_periods.iter().sum());
    assert!(2 * b < a, "predicted {b} periods against {a}");
    // Both settled to 1e-6 of the range per period on orbits whose slowest multiplier is
    // about 0.8, so each end state lies within about 1e-6 / (1 - 0.8) = 5e-6 of the range
    // from its orbit: the amplitudes agree to well within 1e-4 of the largest.
    assert_same_amplitudes(&plain, &predicted);
    for (i, (p, q)) in plain.iter().zip(&predicted).enumerate() {
        assert_eq!(p.section_period, q.section_period, "point {i}");
    }
}

#[test]
fn a_window_that_ends_settled_starts_the_prediction_where_no_transient_settles() {
    // 8.00-8.03 Hz: the slowest multiplier is about 0.93 per period, so that a plain
    // continuation needs about 27 periods to settle and never does within the cap of 20.
    // Once the kept windows (16 periods, 2 s) of three points in a row end settled, the
    // predicted starts settle within the cap.
    let task = settling_task(20);
    let grid = Grid::new(8.0, 8.03, 0.001).unwrap();
    let plain = response(&task, grid, &[0.0; STATE_LEN]);
    let predicted = response(&PredictedChain(&task), grid, &CHAIN_START);
    let settled = |points: &[PointOutcome]| {
        points
            .iter()
            .filter(|p| p.settled_after.is_some_and(|n| n < 20))
            .count()
    };
    assert_eq!(settled(&plain), 0);
    assert!(settled(&predicted) >= 20, "{} of 31", settled(&predicted));
    assert_same_amplitudes(&plain, &predicted);
}

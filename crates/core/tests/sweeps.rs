//! The sweep engine on closed-form tasks and on small forced oscillators with known answers.

use std::f64::consts::PI;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use approx::assert_relative_eq;
use ridechaos_core::integrate::{integrate, Rk4, Stepper};
use ridechaos_core::observe::{Control, Observer};
use ridechaos_core::problems::Duffing;
use ridechaos_core::sweep::jumps::{find_jumps, hysteresis_bands, response_features};
use ridechaos_core::sweep::{
    Cell, Collect, Direction, Grid, Grid2, GridError, GridOptions, MapSweep, Parallelism, Point,
    PointTask, Record, Resume, RunControl, Shard, ShardError, StopReason, Sweep, SweepError,
    SweepMode, SweepSink, Threshold,
};
use ridechaos_core::System;

// ---------------------------------------------------------------------------------------
// Closed-form tasks
// ---------------------------------------------------------------------------------------

/// Output: `sin(value)` and the state the point started from; end state: `value`.
struct Sine;

#[derive(Debug, Clone, Copy, PartialEq)]
struct SineOut {
    sin: f64,
    start: f64,
}

impl PointTask for Sine {
    type State = f64;
    type Output = SineOut;
    type Error = Failure;
    fn run(&self, p: &Point, start: &f64) -> Result<(SineOut, f64), Failure> {
        Ok((
            SineOut {
                sin: p.value.sin(),
                start: *start,
            },
            p.value,
        ))
    }
}

/// As [`Sine`], but each point sleeps a pseudo-random time so that workers finish out of
/// order, and the point at `fail_at` (grid index) fails.
struct Jittery {
    fail_at: Option<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Failure {
    index: usize,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "point {} failed", self.index)
    }
}

fn jitter(index: usize) {
    std::thread::sleep(Duration::from_micros(((index * 7919) % 11) as u64 * 40));
}

impl PointTask for Jittery {
    type State = f64;
    type Output = SineOut;
    type Error = Failure;
    fn run(&self, p: &Point, start: &f64) -> Result<(SineOut, f64), Failure> {
        jitter(p.index);
        if self.fail_at == Some(p.index) {
            return Err(Failure { index: p.index });
        }
        Sine.run(p, start)
    }
}

/// For maps: output is the start state and the cell; end state is the flat index.
impl PointTask<Cell> for Jittery {
    type State = f64;
    type Output = (f64, usize);
    type Error = Failure;
    fn run(&self, c: &Cell, start: &f64) -> Result<((f64, usize), f64), Failure> {
        jitter(c.index);
        Ok(((*start, c.index), c.index as f64 + 0.5 * c.row_value))
    }
}

type SineRecords = Vec<Record<Point, SineOut, f64>>;

fn run_all<T>(sweep: &Sweep, task: &T, initial: T::State) -> Vec<Record<Point, T::Output, T::State>>
where
    T: PointTask,
    T::Output: Clone,
    T::Error: std::fmt::Debug,
{
    let mut sink = Collect::new();
    let report = sweep
        .run(task, &initial, &RunControl::new(), &mut sink, &mut ())
        .unwrap();
    assert_eq!(report.stop, StopReason::Finished);
    assert_eq!(report.completed, sweep.total());
    sink.records
}

fn indices<O, S>(records: &[Record<Point, O, S>]) -> Vec<usize> {
    records.iter().map(|r| r.point.index).collect()
}

/// A sink that checks it is fed in the sweep's visiting order and can be told to fail or to
/// raise a cancellation flag after a number of records.
struct Checked<'a> {
    expected: Vec<usize>,
    records: SineRecords,
    cancel_after: Option<(usize, &'a AtomicBool)>,
    fail_at_record: Option<usize>,
}

impl<'a> Checked<'a> {
    fn new(expected: impl IntoIterator<Item = usize>) -> Self {
        Checked {
            expected: expected.into_iter().collect(),
            records: Vec::new(),
            cancel_after: None,
            fail_at_record: None,
        }
    }
}

#[derive(Debug)]
struct DiskFull;

impl SweepSink<Point, SineOut, f64> for Checked<'_> {
    type Error = DiskFull;
    fn record(&mut self, p: &Point, out: &SineOut, end: &f64) -> Result<(), DiskFull> {
        if self.fail_at_record == Some(self.records.len()) {
            return Err(DiskFull);
        }
        assert_eq!(
            p.index,
            self.expected[self.records.len()],
            "out of visiting order"
        );
        self.records.push(Record {
            point: *p,
            output: *out,
            end_state: *end,
        });
        if let Some((n, flag)) = self.cancel_after {
            if self.records.len() >= n {
                flag.store(true, Ordering::SeqCst);
            }
        }
        Ok(())
    }
}

fn sine_grid() -> Grid {
    Grid::new(-1.0, 2.0, 0.05).unwrap()
}

// ---------------------------------------------------------------------------------------
// Modes, order, threads
// ---------------------------------------------------------------------------------------

#[test]
fn continuation_starts_each_point_from_the_previous_end_state() {
    let grid = sine_grid();
    assert_eq!(grid.len(), 61);
    for direction in [Direction::Up, Direction::Down] {
        let sweep = Sweep::new(grid, direction, SweepMode::Continuation);
        let records = run_all(&sweep, &Sine, 7.0);
        let order: Vec<usize> = grid.visiting_order(direction).collect();
        assert_eq!(indices(&records), order);
        assert_relative_eq!(records[0].output.start, 7.0);
        for pair in records.windows(2) {
            // The end state of a Sine point is its parameter value.
            assert_relative_eq!(pair[1].output.start, pair[0].point.value);
        }
        for r in &records {
            assert_relative_eq!(r.point.value, -1.0 + r.point.index as f64 * 0.05);
            assert_relative_eq!(r.output.sin, r.point.value.sin(), max_relative = 1e-15);
        }
    }
}

#[test]
fn independent_points_all_start_from_the_initial_state() {
    let sweep = Sweep::new(sine_grid(), Direction::Down, SweepMode::Independent)
        .with_parallelism(Parallelism::new(3).unwrap());
    let records = run_all(&sweep, &Sine, 7.0);
    assert_eq!(records.len(), 61);
    assert_eq!(records[0].point.index, 60);
    assert!(records.iter().all(|r| (r.output.start - 7.0).abs() < 1e-15));
}

#[test]
fn thread_count_does_not_change_the_records_or_their_order() {
    let task = Jittery { fail_at: None };
    let base = Sweep::new(sine_grid(), Direction::Down, SweepMode::Independent);
    let mut runs = Vec::new();
    for threads in [1, 2, 4] {
        let sweep = base.with_parallelism(Parallelism::new(threads).unwrap());
        let mut sink = Checked::new(sweep.order());
        let mut seen = Vec::new();
        let mut progress = |done: usize, total: usize| seen.push((done, total));
        sweep
            .run(&task, &0.0, &RunControl::new(), &mut sink, &mut progress)
            .unwrap();
        let expected: Vec<(usize, usize)> = (1..=61).map(|d| (d, 61)).collect();
        assert_eq!(seen, expected);
        runs.push(sink.records);
    }
    assert_eq!(runs[0], runs[1]);
    assert_eq!(runs[0], runs[2]);

    let o = GridOptions::DEFAULT;
    let map = Grid2::new(
        Grid::new(0.0, 4.0, 1.0).unwrap(),
        Grid::new(0.0, 6.0, 1.0).unwrap(),
        &o,
        &o,
    )
    .unwrap();
    let maps: Vec<_> = [1, 3]
        .into_iter()
        .map(|threads| {
            let sweep = MapSweep::new(map, Direction::Up, SweepMode::Continuation)
                .with_parallelism(Parallelism::new(threads).unwrap());
            let mut sink = Collect::new();
            sweep
                .run(&task, &-1.0, &RunControl::new(), &mut sink, &mut ())
                .unwrap();
            sink.records
        })
        .collect();
    assert_eq!(maps[0], maps[1]);
    // Each row is a continuation sweep from the initial state.
    for r in &maps[0] {
        let expected = if r.point.col == 0 {
            -1.0
        } else {
            (r.point.index - 1) as f64 + 0.5 * r.point.row_value
        };
        assert_relative_eq!(r.output.0, expected);
    }
}

/// As [`Sine`], but the point at grid index 0 takes 30 ms and every point logs when it ends.
struct SlowFirst {
    finished: std::sync::Mutex<Vec<usize>>,
}

impl PointTask for SlowFirst {
    type State = f64;
    type Output = SineOut;
    type Error = Failure;
    fn run(&self, p: &Point, start: &f64) -> Result<(SineOut, f64), Failure> {
        if p.index == 0 {
            std::thread::sleep(Duration::from_millis(30));
        }
        self.finished.lock().unwrap().push(p.index);
        Sine.run(p, start)
    }
}

#[test]
fn completions_out_of_order_reach_the_sink_in_visiting_order() {
    let task = SlowFirst {
        finished: std::sync::Mutex::new(Vec::new()),
    };
    let sweep = Sweep::new(
        Grid::new(0.0, 1.0, 0.05).unwrap(),
        Direction::Up,
        SweepMode::Independent,
    )
    .with_parallelism(Parallelism::new(2).unwrap());
    let mut sink = Checked::new(sweep.order());
    sweep
        .run(&task, &0.0, &RunControl::new(), &mut sink, &mut ())
        .unwrap();
    // While the first point sleeps the other worker finishes the rest.
    let finished = task.finished.into_inner().unwrap();
    assert_ne!(finished[0], 0, "{finished:?}");
    assert_eq!(indices(&sink.records), (0..21).collect::<Vec<_>>());
}

#[test]
fn zero_threads_is_refused_naming_the_option() {
    let e = Parallelism::new(0).unwrap_err();
    assert!(e.to_string().contains("--threads"));
}

// ---------------------------------------------------------------------------------------
// Cancel, limit, resume, errors
// ---------------------------------------------------------------------------------------

#[test]
fn a_limited_run_resumed_gives_the_uninterrupted_records() {
    for (mode, threads) in [
        (SweepMode::Continuation, 1),
        (SweepMode::Independent, 1),
        (SweepMode::Independent, 3),
    ] {
        let sweep = Sweep::new(sine_grid(), Direction::Down, mode)
            .with_parallelism(Parallelism::new(threads).unwrap());
        let task = Jittery { fail_at: None };
        let whole = run_all(&sweep, &task, 3.0);

        let mut first = Collect::new();
        let control = RunControl {
            max_points: Some(17),
            ..RunControl::new()
        };
        let report = sweep
            .run(&task, &3.0, &control, &mut first, &mut ())
            .unwrap();
        assert_eq!(report.stop, StopReason::LimitReached);
        assert_eq!((report.completed, report.computed), (17, 17));
        assert_eq!(first.records.len(), 17);

        let mut rest = Collect::new();
        let mut seen = Vec::new();
        let control = RunControl {
            resume: Some(report.resume),
            ..RunControl::new()
        };
        let report = sweep
            .run(&task, &3.0, &control, &mut rest, &mut |d, _| seen.push(d))
            .unwrap();
        assert_eq!(report.stop, StopReason::Finished);
        assert_eq!(report.computed, 61 - 17);
        assert_eq!(seen, (18..=61).collect::<Vec<_>>());
        first.records.extend(rest.records);
        assert_eq!(first.records, whole, "{mode:?} with {threads} threads");
    }
}

#[test]
fn a_cancelled_run_keeps_its_prefix_and_resumes_exactly() {
    for (mode, threads) in [(SweepMode::Continuation, 1), (SweepMode::Independent, 4)] {
        let sweep = Sweep::new(sine_grid(), Direction::Up, mode)
            .with_parallelism(Parallelism::new(threads).unwrap());
        let task = Jittery { fail_at: None };
        let whole = run_all(&sweep, &task, 0.0);

        let flag = AtomicBool::new(false);
        let mut sink = Checked::new(sweep.order());
        sink.cancel_after = Some((10, &flag));
        let control = RunControl {
            cancel: Some(&flag),
            ..RunControl::new()
        };
        let report = sweep
            .run(&task, &0.0, &control, &mut sink, &mut ())
            .unwrap();
        // The flag is raised after the 10th record; points already finished by then are
        // recorded too, and a sequential continuation stops exactly there.
        assert!(report.completed >= 10, "{}", report.completed);
        if threads == 1 {
            assert_eq!(report.completed, 10);
        }
        let expected_stop = if report.completed == 61 {
            StopReason::Finished
        } else {
            StopReason::Cancelled
        };
        assert_eq!(report.stop, expected_stop);
        assert_eq!(sink.records.len(), report.completed);
        assert_eq!(sink.records[..], whole[..report.completed]);

        let mut rest = Collect::new();
        let control = RunControl {
            resume: Some(report.resume),
            ..RunControl::new()
        };
        sweep
            .run(&task, &0.0, &control, &mut rest, &mut ())
            .unwrap();
        sink.records.extend(rest.records);
        assert_eq!(sink.records, whole);
    }
}

#[test]
fn a_map_interrupted_inside_a_row_resumes_that_row_from_its_state() {
    let o = GridOptions::DEFAULT;
    let map = Grid2::new(
        Grid::new(0.0, 3.0, 1.0).unwrap(),
        Grid::new(0.0, 4.0, 1.0).unwrap(),
        &o,
        &o,
    )
    .unwrap();
    let sweep = MapSweep::new(map, Direction::Down, SweepMode::Continuation)
        .with_parallelism(Parallelism::new(2).unwrap());
    let task = Jittery { fail_at: None };
    let mut whole = Collect::new();
    sweep
        .run(&task, &-1.0, &RunControl::new(), &mut whole, &mut ())
        .unwrap();
    let mut parts = Collect::new();
    let mut control = RunControl::new();
    // 7 = one row of 5 and two points of the next.
    for limit in [7, 6, 100] {
        control.max_points = Some(limit);
        let report = sweep
            .run(&task, &-1.0, &control, &mut parts, &mut ())
            .unwrap();
        control.resume = Some(report.resume);
    }
    assert_eq!(parts.records, whole.records);

    let missing = RunControl {
        resume: Some(Resume {
            done: 7,
            state: None,
        }),
        ..RunControl::new()
    };
    let e = sweep
        .run(&task, &-1.0, &missing, &mut Collect::new(), &mut ())
        .unwrap_err();
    assert!(matches!(e, SweepError::ResumeStateMissing { done: 7 }));
    // At a row boundary no state is needed.
    let boundary = RunControl {
        resume: Some(Resume {
            done: 10,
            state: None,
        }),
        ..RunControl::new()
    };
    let mut tail = Collect::new();
    sweep
        .run(&task, &-1.0, &boundary, &mut tail, &mut ())
        .unwrap();
    assert_eq!(tail.records[..], whole.records[10..]);
}

#[test]
fn resume_beyond_the_end_is_refused() {
    let sweep = Sweep::new(sine_grid(), Direction::Up, SweepMode::Independent);
    let control = RunControl {
        resume: Some(Resume {
            done: 62,
            state: None,
        }),
        ..RunControl::new()
    };
    let e = sweep
        .run(&Sine, &0.0, &control, &mut Collect::new(), &mut ())
        .unwrap_err();
    assert!(matches!(
        e,
        SweepError::ResumeBeyondEnd {
            done: 62,
            total: 61
        }
    ));
}

#[test]
fn a_failing_point_aborts_after_recording_every_point_before_it() {
    let grid = sine_grid();
    for (mode, threads) in [
        (SweepMode::Continuation, 1),
        (SweepMode::Independent, 1),
        (SweepMode::Independent, 4),
    ] {
        let sweep = Sweep::new(grid, Direction::Up, mode)
            .with_parallelism(Parallelism::new(threads).unwrap());
        let mut sink = Checked::new(sweep.order());
        let task = Jittery { fail_at: Some(25) };
        let e = sweep
            .run(&task, &0.0, &RunControl::new(), &mut sink, &mut ())
            .unwrap_err();
        match e {
            SweepError::Task { index, error } => {
                assert_eq!(index, 25);
                assert_eq!(error, Failure { index: 25 });
            }
            other => panic!("unexpected {other:?}"),
        }
        assert_eq!(indices(&sink.records), (0..25).collect::<Vec<_>>());
    }
}

#[test]
fn a_failing_sink_aborts_the_sweep() {
    let sweep = Sweep::new(sine_grid(), Direction::Down, SweepMode::Independent)
        .with_parallelism(Parallelism::new(2).unwrap());
    let mut sink = Checked::new(sweep.order());
    sink.fail_at_record = Some(3);
    let e = sweep
        .run(
            &Jittery { fail_at: None },
            &0.0,
            &RunControl::new(),
            &mut sink,
            &mut (),
        )
        .unwrap_err();
    assert!(matches!(e, SweepError::Sink { index: 57, .. }), "{e:?}");
    assert_eq!(sink.records.len(), 3);
}

// ---------------------------------------------------------------------------------------
// Shards and merging
// ---------------------------------------------------------------------------------------

#[test]
fn shards_merged_equal_the_unsharded_sweep() {
    let base = Sweep::new(sine_grid(), Direction::Down, SweepMode::Independent)
        .with_parallelism(Parallelism::new(2).unwrap());
    let whole = run_all(&base, &Sine, 1.0);
    let parts: Vec<SineRecords> = (1..=3)
        .map(|i| {
            let shard: Shard = format!("{i}/3").parse().unwrap();
            run_all(&base.with_shard(shard).unwrap(), &Sine, 1.0)
        })
        .collect();
    // Contiguous blocks of the visiting order: a down sweep's first shard holds the top.
    assert_eq!(
        parts.iter().map(Vec::len).collect::<Vec<_>>(),
        vec![20, 20, 21]
    );
    assert_eq!(parts[0][0].point.index, 60);
    // Merge in any order of shards.
    let shuffled = vec![parts[2].clone(), parts[0].clone(), parts[1].clone()];
    assert_eq!(base.merge(shuffled).unwrap(), whole);

    let incomplete = vec![parts[0].clone(), parts[2].clone()];
    let e = base.merge(incomplete).unwrap_err();
    let mut expected_missing: Vec<usize> = parts[1].iter().map(|r| r.point.index).collect();
    expected_missing.sort_unstable();
    assert_eq!(e.missing, expected_missing);
    assert!(e.duplicated.is_empty());

    let overlapping = vec![
        parts[0].clone(),
        parts[1].clone(),
        parts[1].clone(),
        parts[2].clone(),
    ];
    let e = base.merge(overlapping).unwrap_err();
    assert!(e.missing.is_empty());
    assert_eq!(e.duplicated, expected_missing);
    assert!(e.to_string().contains("20 duplicated"), "{e}");
}

#[test]
fn continuation_sweeps_cannot_be_sharded_but_continuation_maps_can() {
    let sweep = Sweep::new(sine_grid(), Direction::Up, SweepMode::Continuation);
    let e = sweep.with_shard(Shard::new(2, 3).unwrap()).unwrap_err();
    assert!(matches!(e, ShardError::Continuation { index: 2, count: 3 }));
    assert!(e.to_string().contains("--mode independent"));
    assert!(sweep.with_shard(Shard::WHOLE).is_ok());

    let o = GridOptions::DEFAULT;
    let map = Grid2::new(
        Grid::new(0.0, 6.0, 1.0).unwrap(),
        Grid::new(0.0, 4.0, 1.0).unwrap(),
        &o,
        &o,
    )
    .unwrap();
    let task = Jittery { fail_at: None };
    for mode in [SweepMode::Continuation, SweepMode::Independent] {
        let base = MapSweep::new(map, Direction::Down, mode)
            .with_parallelism(Parallelism::new(2).unwrap());
        let run = |sweep: &MapSweep| {
            let mut sink = Collect::new();
            sweep
                .run(&task, &-1.0, &RunControl::new(), &mut sink, &mut ())
                .unwrap();
            sink.records
        };
        let whole = run(&base);
        assert_eq!(whole.len(), 35);
        let parts: Vec<_> = (1..=3)
            .map(|i| run(&base.with_shard(Shard::new(i, 3).unwrap())))
            .collect();
        if mode == SweepMode::Continuation {
            // 7 rows split 2 + 2 + 3: shards hold whole rows.
            let rows: Vec<usize> = parts.iter().map(|p| p.len() / 5).collect();
            assert_eq!(rows, vec![2, 2, 3]);
            assert!(parts
                .iter()
                .all(|p| p.len() % 5 == 0 && p[0].point.col == 4));
        } else {
            assert_eq!(
                parts.iter().map(Vec::len).collect::<Vec<_>>(),
                vec![11, 12, 12]
            );
        }
        assert_eq!(base.merge(parts).unwrap(), whole, "{mode:?}");
    }
}

// ---------------------------------------------------------------------------------------
// Grid validation
// ---------------------------------------------------------------------------------------

#[test]
fn grid_errors_name_the_option_to_fix() {
    let cases: [(f64, f64, f64, &str); 7] = [
        (0.0, 1.0, 0.0, "--step"),
        (0.0, 1.0, -0.1, "--step"),
        (0.0, 1.0, f64::NAN, "--step"),
        (f64::NAN, 1.0, 0.1, "--from"),
        (0.0, f64::NEG_INFINITY, 0.1, "--to"),
        (2.0, 1.0, 0.1, "--to"),
        (0.0, 1.0, 1e-8, "--step"),
    ];
    for (from, to, step, option) in cases {
        let e = Grid::new(from, to, step).unwrap_err();
        assert_eq!(e.option(), option, "{e}");
        assert!(e.to_string().contains(option), "{e}");
    }
    assert!(matches!(
        Grid::new(0.0, 1.0, 1e-8),
        Err(GridError::TooManyPoints {
            max: 10_000_000,
            ..
        })
    ));
    // The frequency-response default grid: 0.01..10 Hz by 0.001 Hz, both ends included.
    let g = Grid::new(0.01, 10.0, 0.001).unwrap();
    assert_eq!(g.len(), 9991);
    assert_relative_eq!(g.value(5000), 5.01, max_relative = 1e-14);
    // A second axis names its own options.
    let axis = GridOptions {
        from: "--from2",
        to: "--to2",
        step: "--step2",
    };
    let e = Grid::with_options(0.0, 1.0, 0.0, &axis).unwrap_err();
    assert!(e.to_string().contains("--step2"));
}

// ---------------------------------------------------------------------------------------
// Forced oscillators
// ---------------------------------------------------------------------------------------

/// `x'' + c x' + k x = force cos(omega t)`, state `[x, x']`.
#[derive(Debug, Clone, Copy)]
struct LinearOscillator {
    c: f64,
    k: f64,
    force: f64,
    omega: f64,
}

impl System for LinearOscillator {
    type State = [f64; 2];
    fn rhs(&self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        let [x, v] = *y;
        [
            v,
            self.force * (self.omega * t).cos() - self.c * v - self.k * x,
        ]
    }
    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * PI / self.omega)
    }
}

/// Largest `|x|` over the observed steps.
struct MaxAbs(f64);

impl Observer<[f64; 2]> for MaxAbs {
    fn on_step(&mut self, step: &ridechaos_core::integrate::Step<'_, [f64; 2]>) -> Control {
        self.0 = self.0.max(step.y[0].abs());
        Control::Continue
    }
}

/// One frequency-response point: integrate `transient` periods, then measure over `kept`.
/// The parameter is the forcing frequency `omega` (rad/s) and `system(omega)` the system at
/// it. Each point starts at `t = 0`, where the forcing phase is the same as at the end of the
/// previous point (a whole number of periods), so the carried state continues the motion.
struct Response<F> {
    system: F,
    transient: u32,
    kept: u32,
    steps_per_period: u32,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Amplitude {
    /// Max `|x|` over the kept window, and `sqrt(x^2 + (x'/omega)^2)` at its end.
    Steady {
        max_abs: f64,
        phase_radius: f64,
    },
    Diverged,
}

impl<F, S> PointTask for Response<F>
where
    F: Fn(f64) -> S + Sync,
    S: System<State = [f64; 2]>,
{
    type State = [f64; 2];
    type Output = Amplitude;
    type Error = std::convert::Infallible;
    fn run(&self, p: &Point, start: &[f64; 2]) -> Result<(Amplitude, [f64; 2]), Self::Error> {
        let system = (self.system)(p.value);
        let period = 2.0 * PI / p.value;
        let mut stepper = Rk4::new(0.0, *start, period / f64::from(self.steps_per_period));
        let t_transient = f64::from(self.transient) * period;
        let t_end = f64::from(self.transient + self.kept) * period;
        let mut max = MaxAbs(0.0);
        let run = integrate(&system, &mut stepper, t_transient, &mut ())
            .and_then(|_| integrate(&system, &mut stepper, t_end, &mut max));
        Ok(match run {
            Ok(_) => {
                let [x, v] = *Stepper::<S>::y(&stepper);
                (
                    Amplitude::Steady {
                        max_abs: max.0,
                        phase_radius: x.hypot(v / p.value),
                    },
                    [x, v],
                )
            }
            // The next point restarts from rest.
            Err(_) => (Amplitude::Diverged, [0.0, 0.0]),
        })
    }
}

fn max_abs(a: &Amplitude) -> f64 {
    match a {
        Amplitude::Steady { max_abs, .. } => *max_abs,
        Amplitude::Diverged => f64::NAN,
    }
}

/// Amplitudes indexed by grid index (ascending frequency).
fn by_index(records: &[Record<Point, Amplitude, [f64; 2]>], count: usize) -> Vec<f64> {
    let mut out = vec![f64::NAN; count];
    for r in records {
        out[r.point.index] = max_abs(&r.output);
    }
    out
}

#[test]
fn linear_oscillator_response_matches_the_analytic_amplitude_in_both_modes() {
    // x'' + 2 zeta wn x' + wn^2 x = F cos(w t): steady amplitude
    // F / sqrt((wn^2 - w^2)^2 + (2 zeta wn w)^2).
    let (wn, zeta, force) = (1.0_f64, 0.1_f64, 0.5_f64);
    let task = Response {
        system: |omega| LinearOscillator {
            c: 2.0 * zeta * wn,
            k: wn * wn,
            force,
            omega,
        },
        // The free motion decays like exp(-zeta wn t): 40 periods of at least 3.1 s leave
        // less than exp(-12.5) of it.
        transient: 40,
        kept: 2,
        steps_per_period: 200,
    };
    let grid = Grid::new(0.5, 2.0, 0.05).unwrap();
    let continuation = run_all(
        &Sweep::new(grid, Direction::Up, SweepMode::Continuation),
        &task,
        [0.0, 0.0],
    );
    let independent = run_all(
        &Sweep::new(grid, Direction::Up, SweepMode::Independent)
            .with_parallelism(Parallelism::new(4).unwrap()),
        &task,
        [0.0, 0.0],
    );
    for (a, b) in continuation.iter().zip(&independent) {
        let w = a.point.value;
        let exact = force / ((wn * wn - w * w).powi(2) + (2.0 * zeta * wn * w).powi(2)).sqrt();
        for r in [a, b] {
            let Amplitude::Steady {
                max_abs,
                phase_radius,
            } = r.output
            else {
                panic!("diverged at {w}");
            };
            assert_relative_eq!(phase_radius, exact, max_relative = 1e-4);
            // Sampled at 200 steps per period the peak is missed by at most 1 - cos(pi/200).
            assert_relative_eq!(max_abs, exact, max_relative = 2e-4);
        }
        assert_relative_eq!(max_abs(&a.output), max_abs(&b.output), max_relative = 1e-4);
    }
}

/// The frequencies where the one-harmonic balance of `x'' + c x' + x + beta x^3 = F cos(w t)`,
/// `A ((1 + 3/4 beta A - w^2)^2 + (c w)^2) = F^2` with `A = a^2`, has three positive roots:
/// the band between the two saddle-node folds of the response curve.
fn harmonic_balance_band(c: f64, beta: f64, force: f64) -> (f64, f64) {
    let roots = |w: f64| {
        let g = |a2: f64| {
            a2 * ((1.0 + 0.75 * beta * a2 - w * w).powi(2) + (c * w).powi(2)) - force * force
        };
        let samples: Vec<f64> = (0..4000).map(|k| g(1e-4 * 1.004_f64.powi(k))).collect();
        samples.windows(2).filter(|s| s[0] * s[1] < 0.0).count()
    };
    let multi: Vec<f64> = (0..4000)
        .map(|k| 0.8 + k as f64 * 2.5e-4)
        .filter(|&w| roots(w) == 3)
        .collect();
    (multi[0], *multi.last().unwrap())
}

#[test]
fn hardening_duffing_jumps_at_different_frequencies_up_and_down() {
    // The hardening problem of the zoo, x'' + 0.1 x' + x + x^3 = 0.2 cos(w t). The harmonic
    // balance bends the resonance to the right along the backbone w^2 = 1 + 3/4 a^2 and
    // predicts three amplitudes for w in about [1.252, 1.518]: an up sweep rides the large
    // branch to the upper fold (~1.52) and drops; a down sweep stays on the small branch to
    // the lower fold (~1.25) and climbs.
    let model = Duffing::hardening(1.0);
    assert_relative_eq!(model.alpha, 1.0);
    let (c, beta, force) = (model.delta, model.beta, model.gamma);
    let (fold_low, fold_high) = harmonic_balance_band(c, beta, force);
    assert!((fold_low - 1.252).abs() < 2e-3 && (fold_high - 1.518).abs() < 2e-3);

    let task = Response {
        system: Duffing::hardening,
        transient: 60,
        kept: 5,
        steps_per_period: 100,
    };
    let grid = Grid::new(1.0, 1.8, 0.01).unwrap();
    let up = run_all(
        &Sweep::new(grid, Direction::Up, SweepMode::Continuation),
        &task,
        [0.0, 0.0],
    );
    let down = run_all(
        &Sweep::new(grid, Direction::Down, SweepMode::Continuation),
        &task,
        [0.0, 0.0],
    );
    let freqs: Vec<f64> = grid.values().collect();
    let up = by_index(&up, grid.len());
    let down = by_index(&down, grid.len());
    assert!(up.iter().chain(&down).all(|a| a.is_finite()));

    let jump = Threshold {
        relative: 0.3,
        absolute: 0.05,
    };
    let up_jumps = find_jumps(&freqs, &up, Direction::Up, &jump).unwrap();
    let down_jumps = find_jumps(&freqs, &down, Direction::Down, &jump).unwrap();
    assert_eq!(up_jumps.len(), 1, "{up_jumps:?}");
    assert_eq!(down_jumps.len(), 1, "{down_jumps:?}");
    let (u, d) = (up_jumps[0], down_jumps[0]);
    // The up sweep drops, the down sweep climbs, each near its fold.
    assert!(u.change() < 0.0 && d.change() > 0.0);
    assert!((u.frequency() - fold_high).abs() < 0.02, "{u:?}");
    assert!((d.frequency() - fold_low).abs() < 0.02, "{d:?}");
    // The large branch just before the drop is near the backbone peak F / (c w).
    assert_relative_eq!(
        u.amplitude_before,
        force / (c * fold_high),
        max_relative = 0.1
    );

    let hysteresis = Threshold {
        relative: 0.3,
        absolute: 0.05,
    };
    let bands = hysteresis_bands(&freqs, &up, &down, &hysteresis).unwrap();
    assert_eq!(bands.len(), 1, "{bands:?}");
    let band = bands[0];
    assert!((band.frequency_low - fold_low).abs() < 0.03, "{band:?}");
    assert!((band.frequency_high - fold_high).abs() < 0.03, "{band:?}");
    // Outside the band both sweeps agree closely (the response is unique there).
    for (i, w) in freqs.iter().enumerate() {
        if *w < fold_low - 0.03 || *w > fold_high + 0.03 {
            assert_relative_eq!(up[i], down[i], max_relative = 1e-3);
        }
    }

    let features = response_features(&freqs, &up, &down, &jump, &hysteresis).unwrap();
    assert_eq!(features.jumps_up, up_jumps);
    assert_eq!(features.jumps_down, down_jumps);
    assert_eq!(features.bands, bands);
}

/// [`Jittery`] computing independent points in batches of `size`, with every batch checked
/// to hold consecutive positions of the visiting order.
struct Batched {
    size: usize,
    inner: Jittery,
    batches: std::sync::Mutex<Vec<usize>>,
}

impl PointTask for Batched {
    type State = f64;
    type Output = SineOut;
    type Error = Failure;
    fn run(&self, p: &Point, start: &f64) -> Result<(SineOut, f64), Failure> {
        self.inner.run(p, start)
    }
    fn batch_size(&self) -> usize {
        self.size
    }
    fn run_batch(&self, points: &[Point], start: &f64) -> Vec<Result<(SineOut, f64), Failure>> {
        assert!(points.len() <= self.size);
        self.batches.lock().unwrap().push(points.len());
        points.iter().map(|p| self.inner.run(p, start)).collect()
    }
}

#[test]
fn batched_independent_points_give_the_unbatched_records() {
    let sweep = Sweep::new(sine_grid(), Direction::Down, SweepMode::Independent);
    let whole = run_all(&sweep, &Jittery { fail_at: None }, 3.0);
    for (size, threads) in [(4, 1), (8, 2), (5, 3)] {
        let sweep = sweep.with_parallelism(Parallelism::new(threads).unwrap());
        let task = Batched {
            size,
            inner: Jittery { fail_at: None },
            batches: Default::default(),
        };
        assert_eq!(run_all(&sweep, &task, 3.0), whole, "batches of {size}");
        let batches = task.batches.lock().unwrap().clone();
        assert_eq!(batches.iter().sum::<usize>(), 61);
        assert!(batches.iter().filter(|&&n| n < size).count() <= 1);

        // Limited, resumed inside a batch, and failing inside one.
        let mut first = Collect::new();
        let control = RunControl {
            max_points: Some(11),
            ..RunControl::new()
        };
        let report = sweep
            .run(&task, &3.0, &control, &mut first, &mut ())
            .unwrap();
        assert_eq!(report.completed, 11);
        let control = RunControl {
            resume: Some(report.resume),
            ..RunControl::new()
        };
        let mut rest = Collect::new();
        sweep
            .run(&task, &3.0, &control, &mut rest, &mut ())
            .unwrap();
        first.records.extend(rest.records);
        assert_eq!(first.records, whole);
        let failing = Batched {
            size,
            inner: Jittery { fail_at: Some(25) },
            batches: Default::default(),
        };
        let mut sink =
            Checked::new(Sweep::new(sine_grid(), Direction::Up, SweepMode::Independent).order());
        let up = Sweep::new(sine_grid(), Direction::Up, SweepMode::Independent)
            .with_parallelism(Parallelism::new(threads).unwrap());
        match up.run(&failing, &0.0, &RunControl::new(), &mut sink, &mut ()) {
            Err(SweepError::Task { index, .. }) => assert_eq!(index, 25),
            other => panic!("unexpected {other:?}"),
        }
        assert_eq!(indices(&sink.records), (0..25).collect::<Vec<_>>());
    }
}

/// [`Jittery`] with its output left to deferred work that sleeps (so that it is slower than
/// the chain), logging the thread that finished each point and how many points were
/// advanced but not finished when one was finished.
struct Deferring {
    fail_at: Option<usize>,
    finishers: std::sync::Mutex<Vec<std::thread::ThreadId>>,
    /// What `deferred_batch` says.
    waiting: usize,
    advanced: AtomicUsize,
    finished: AtomicUsize,
    most_in_flight: AtomicUsize,
}

impl Deferring {
    fn new(fail_at: Option<usize>) -> Self {
        Deferring {
            fail_at,
            finishers: Default::default(),
            waiting: 1,
            advanced: AtomicUsize::new(0),
            finished: AtomicUsize::new(0),
            most_in_flight: AtomicUsize::new(0),
        }
    }
}

impl PointTask for Deferring {
    type State = f64;
    type Output = SineOut;
    type Error = Failure;
    fn run(&self, p: &Point, start: &f64) -> Result<(SineOut, f64), Failure> {
        let (rest, end) = self.advance(p, start)?;
        Ok((rest(), end))
    }
    fn advance<'a>(
        &'a self,
        p: &Point,
        start: &f64,
    ) -> Result<(ridechaos_core::sweep::Deferred<'a, SineOut>, f64), Failure>
    where
        SineOut: 'a,
    {
        if self.fail_at == Some(p.index) {
            return Err(Failure { index: p.index });
        }
        let (p, start) = (*p, *start);
        self.advanced.fetch_add(1, Ordering::SeqCst);
        let rest = move || {
            let in_flight =
                self.advanced.load(Ordering::SeqCst) - self.finished.fetch_add(1, Ordering::SeqCst);
            self.most_in_flight.fetch_max(in_flight, Ordering::SeqCst);
            std::thread::sleep(Duration::from_micros(
                300 + ((p.index * 7919) % 11) as u64 * 60,
            ));
            self.finishers
                .lock()
                .unwrap()
                .push(std::thread::current().id());
            Sine.run(&p, &start).unwrap().0
        };
        Ok((Box::new(rest), p.value))
    }
    fn defers(&self) -> bool {
        true
    }
    fn deferred_batch(&self) -> usize {
        self.waiting
    }
}

#[test]
fn deferred_work_of_a_continuation_gives_the_records_of_one_thread() {
    let sweep = Sweep::new(sine_grid(), Direction::Down, SweepMode::Continuation);
    let whole = run_all(&sweep, &Sine, 3.0);
    // Threads, and points a single thread lets wait.
    for (threads, waiting) in [(1, 1), (1, 4), (2, 1), (4, 1), (2, 4)] {
        let sweep = sweep.with_parallelism(Parallelism::new(threads).unwrap());
        let task = Deferring {
            waiting,
            ..Deferring::new(None)
        };
        let mut sink = Checked::new(sweep.order());
        let mut seen = Vec::new();
        let mut progress = |done: usize, _: usize| seen.push(done);
        sweep
            .run(&task, &3.0, &RunControl::new(), &mut sink, &mut progress)
            .unwrap();
        assert_eq!(sink.records, whole, "{threads} threads");
        assert_eq!(seen, (1..=61).collect::<Vec<_>>());
        // With spare threads, some points are finished off the chain's thread.
        let mut finishers = task.finishers.lock().unwrap().clone();
        finishers.sort_by_key(|id| format!("{id:?}"));
        finishers.dedup();
        if threads > 1 {
            assert!(finishers.len() > 1, "{threads} threads: work was not lent");
        } else {
            assert_eq!(finishers.len(), 1);
            // One thread finishes each point at once, or once `waiting` are advanced.
            assert_eq!(task.most_in_flight.load(Ordering::SeqCst), waiting);
        }

        // Cancelled after 10 records and resumed; limited and resumed.
        let flag = AtomicBool::new(false);
        let mut sink = Checked::new(sweep.order());
        sink.cancel_after = Some((10, &flag));
        let control = RunControl {
            cancel: Some(&flag),
            ..RunControl::new()
        };
        let report = sweep
            .run(&task, &3.0, &control, &mut sink, &mut ())
            .unwrap();
        assert!(report.completed >= 10);
        assert_eq!(sink.records[..], whole[..report.completed]);
        let control = RunControl {
            resume: Some(report.resume),
            max_points: Some(20),
            ..RunControl::new()
        };
        let mut rest = Collect::new();
        let report = sweep
            .run(&task, &3.0, &control, &mut rest, &mut ())
            .unwrap();
        assert_eq!(report.stop, StopReason::LimitReached);
        let resume = RunControl {
            resume: Some(report.resume),
            ..RunControl::new()
        };
        sink.records.extend(rest.records);
        let mut last = Collect::new();
        sweep.run(&task, &3.0, &resume, &mut last, &mut ()).unwrap();
        sink.records.extend(last.records);
        assert_eq!(sink.records, whole);

        // A failing point: every point before it is recorded, none after.
        let failing = Deferring {
            waiting,
            ..Deferring::new(Some(25))
        };
        let up = Sweep::new(sine_grid(), Direction::Up, SweepMode::Continuation)
            .with_parallelism(Parallelism::new(threads).unwrap());
        let mut sink = Checked::new(up.order());
        match up.run(&failing, &0.0, &RunControl::new(), &mut sink, &mut ()) {
            Err(SweepError::Task { index, .. }) => assert_eq!(index, 25),
            other => panic!("unexpected {other:?}"),
        }
        assert_eq!(indices(&sink.records), (0..25).collect::<Vec<_>>());
    }
}

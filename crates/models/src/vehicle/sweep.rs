//! The vehicle computed at one point of a sweep: the base parameters with the swept ones
//! set, simulated from the start state and classified. Independent points are simulated
//! several at a time in SIMD lanes, with the bytes each gives alone.

use ridechaos_core::analysis::classify::{
    classify_until_exponent, exponent_request, finish_classification, Classification,
    ClassifySettings, ExponentRequest, Indicators, Stage, Verdict,
};
use ridechaos_core::analysis::lyapunov::{max_exponent_from, LyapunovExponents};
use ridechaos_core::simulation::{simulate_from, simulate_from_observed, Trajectory, Window};
use ridechaos_core::sweep::{
    Cell as MapCell, Deferred, Point, PointOutcome, PointSettings, PointTask,
};
use ridechaos_core::{IntegrationError, System};

use super::contact_stats::{contact_column_names, contact_columns, ContactTally};
use super::coords::Coord;
use super::ensemble::{max_exponents, simulate_vehicles, LaneWidth};
use super::exponent_pool::{ExponentPool, Ticket};
use super::{ParamError, Params, Seats, TyreContact, Vehicle, VehicleState, STATE_LEN};

/// Least number of periods over which a sweep point's maximal exponent is measured (from
/// the end of the transient), whatever the kept window. The exponent is computed only with
/// `--lyapunov` (without it a point whose periodic orbit Newton does not confirm is
/// undetermined); it needs about this many periods for its block estimate to be precise
/// enough (standard error below a third of the 0.01-per-period floor on the paper's tori)
/// to tell a torus from chaos. On the 11-DOF `phase_fr` sweep (121 points, 300 + 200
/// periods, both cores of the 2-core AMD EPYC) the cost is about 1.2 s without
/// `--lyapunov` and 5 s with it, the exponents four at a time in SIMD lanes (9.6 s one at
/// a time).
pub const SWEEP_EXPONENT_PERIODS: u64 = 1000;

/// When a point may end its transient early: after `n >= 2` transient periods, once the
/// stroboscopic section moved, from `(n-2)T` to `(n-1)T` and from `(n-1)T` to `nT`, by at
/// most `tolerance` times the motion's range over that period, in the norm of the
/// classifier's period test (largest change of any state component, every coordinate and
/// rate, against the largest range of any component; a range below [`REST_RANGE`] counts
/// as that much). The transient never exceeds the point's fixed one (its cap). A settled
/// point then keeps `kept_periods`; a point that does not settle within the cap keeps its
/// fixed window, so it is computed as with fixed windows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settling {
    /// Largest change per period, relative to the range over the period.
    pub tolerance: f64,
    /// Periods kept once settled.
    pub kept_periods: u64,
}

/// Range (state units: m, rad, m/s, rad/s) below which a coordinate counts as at rest when
/// a transient settles: the classifier's equilibrium tolerance.
pub const REST_RANGE: f64 = 1e-9;

/// The vehicle computed at one point: the base parameters with the swept ones set.
pub struct VehicleTask {
    base: Params,
    seats: Seats,
    tyre_contact: TyreContact,
    names: Vec<String>,
    coords: Vec<Coord>,
    settings: PointSettings,
    classify: ClassifySettings,
    settling: Option<Settling>,
    /// The exponents of advanced points whose classification is still to do.
    exponents: ExponentPool,
}

impl VehicleTask {
    /// The task setting `names` (one per sweep dimension) at each point.
    pub fn new(
        base: Params,
        seats: Seats,
        names: Vec<String>,
        coords: Vec<Coord>,
        settings: PointSettings,
        dof: usize,
    ) -> VehicleTask {
        let first = coords[0].index;
        let classify = ClassifySettings {
            min_exponent_periods: SWEEP_EXPONENT_PERIODS,
            exponent_when_undecided: settings.lyapunov,
            floquet_exponent_at_orbits: true,
            observable: first,
            observable_rate: (first < dof).then_some(first + dof),
            ..ClassifySettings::default()
        };
        VehicleTask {
            base,
            seats,
            tyre_contact: TyreContact::Bilateral,
            names,
            coords,
            settings,
            classify,
            settling: None,
            exponents: ExponentPool::default(),
        }
    }

    /// The same task ending each point's transient early by `settling` (continuation sweeps
    /// only: the points then run one at a time, not in SIMD lanes).
    pub fn with_settling(mut self, settling: Settling) -> VehicleTask {
        self.settling = Some(settling);
        self
    }

    /// The same task with the points' tyres under `law` (bilateral unless set).
    pub fn with_tyre_contact(mut self, law: TyreContact) -> VehicleTask {
        self.tyre_contact = law;
        self
    }

    /// The same task with no periodic orbit confirmed by Newton shooting: for studies that
    /// read only the section's period and the amplitude (frequency responses, thousands of
    /// points). No point is then called periodic: one whose section repeats is
    /// `undetermined` with its section period in the reason, and, without the exponent, so
    /// is one whose section does not repeat. Saves Newton's 3-8 ms (11 DOF, period 1, one
    /// forcing period of 200 steps; up to 125 ms at 0.01 Hz with steps of 1/280 s) at every
    /// point with a candidate period; costs the periodic verdicts.
    pub fn without_orbit_confirmation(mut self) -> VehicleTask {
        self.classify.confirm_orbits = false;
        self
    }

    /// Whether each point also reports its contact statistics: under the unilateral law.
    fn tallies_contact(&self) -> bool {
        self.tyre_contact == TyreContact::Unilateral
    }

    /// Names of the extra values of each point ([`PointOutcome::extra`]): under the
    /// unilateral law `airborne_fraction_fl..rr` and `longest_flight_s_fl..rr` (s) over the
    /// kept window; none under the bilateral law.
    pub fn extra_columns(&self) -> Vec<String> {
        if self.tallies_contact() {
            contact_column_names()
        } else {
            Vec::new()
        }
    }

    /// The vehicle at `values` (one per swept name), its road tabulated for the integrator.
    fn vehicle(&self, values: &[f64]) -> Result<Vehicle, ParamError> {
        let mut params = self.base;
        for (name, &value) in self.names.iter().zip(values) {
            params.set(name, value)?;
        }
        let mut vehicle = Vehicle::new(&params, self.seats)?.with_tyre_contact(self.tyre_contact);
        vehicle.tabulate_road_for(&self.settings.integrator, self.settings.max_step);
        Ok(vehicle)
    }

    fn window(&self, vehicle: &Vehicle) -> Window {
        self.settings.window(1.0 / vehicle.params().freq)
    }

    /// Simulate and classify at `values` (one per swept name) from `start`.
    pub fn compute(
        &self,
        values: &[f64],
        start: &VehicleState,
    ) -> Result<(PointOutcome, VehicleState), ParamError> {
        let (rest, end) = self.advance(values, start)?;
        Ok((rest(), end))
    }

    /// Simulate at `values` (one per swept name) from `start`: the end state (the rest state
    /// when the simulation diverged), and the classification still to do, which another
    /// thread may run while a continuation goes on from that state.
    pub fn advance(
        &self,
        values: &[f64],
        start: &VehicleState,
    ) -> Result<(Deferred<'_, PointOutcome>, VehicleState), ParamError> {
        self.advance_settling(values, start)
            .map(|(rest, end, _)| (rest, end))
    }

    /// As [`VehicleTask::advance`], and whether the point ended on a settled orbit: its
    /// transient settled, or the last two periods of its kept window moved by at most the
    /// settling tolerance (always `false` for a task without settling, or one that tallies
    /// its contact, and at a diverged point).
    pub fn advance_settling(
        &self,
        values: &[f64],
        start: &VehicleState,
    ) -> Result<(Deferred<'_, PointOutcome>, VehicleState, bool), ParamError> {
        let vehicle = self.vehicle(values)?;
        let window = self.window(&vehicle);
        let integrator = &self.settings.integrator;
        if self.tallies_contact() {
            let mut tally = ContactTally::new(&vehicle);
            let trajectory =
                simulate_from_observed(&vehicle, integrator, 0.0, *start, &window, &mut tally);
            let stats = tally.stats();
            let end = end_state(&trajectory);
            let later = self.classify_later(vehicle, window, trajectory);
            let rest = move || {
                let mut outcome = later.outcome();
                if outcome.verdict != Verdict::Diverged {
                    outcome.extra = contact_columns(&stats);
                }
                outcome
            };
            return Ok((Box::new(rest), end, false));
        }
        let Some(settling) = self.settling else {
            let trajectory = simulate_from(&vehicle, integrator, 0.0, *start, &window);
            let end = end_state(&trajectory);
            let later = self.classify_later(vehicle, window, trajectory);
            return Ok((Box::new(move || later.outcome()), end, false));
        };
        let (state, transient) = match self.settle(&vehicle, &window, &settling, *start) {
            Ok(settled) => settled,
            Err(e) => {
                let later = self.classify_later(vehicle, window, Err(e));
                return Ok((Box::new(move || later.outcome()), [0.0; STATE_LEN], false));
            }
        };
        let settled = transient < window.transient_periods;
        let kept = if settled {
            settling.kept_periods
        } else {
            window.kept_periods
        };
        let kept_window = Window {
            transient_periods: 0,
            kept_periods: kept,
            ..window
        };
        let trajectory = simulate_from(&vehicle, integrator, 0.0, state, &kept_window);
        // A point that reached its cap may still have settled by the end of its window.
        let end_settled = trajectory
            .as_ref()
            .is_ok_and(|t| settled || window_end_settled(t, vehicle.dim(), settling.tolerance));
        let end = end_state(&trajectory);
        let later = self.classify_later(vehicle, kept_window, trajectory);
        let rest = move || {
            let mut outcome = later.outcome();
            if outcome.verdict != Verdict::Diverged {
                outcome.settled_after = Some(transient);
            }
            outcome
        };
        Ok((Box::new(rest), end, end_settled))
    }

    /// Integrate the transient of `window` from `start` period by period until the section
    /// settles by `settling`; returns the state there and the transient periods integrated.
    fn settle(
        &self,
        vehicle: &Vehicle,
        window: &Window,
        settling: &Settling,
        start: VehicleState,
    ) -> Result<(VehicleState, u64), IntegrationError> {
        let one_period = Window {
            transient_periods: 0,
            kept_periods: 1,
            ..*window
        };
        let dim = vehicle.dim();
        let mut state = start;
        let mut settled_before = false;
        for n in 1..=window.transient_periods {
            let t = simulate_from(vehicle, &self.settings.integrator, 0.0, state, &one_period)?;
            let settled = moved_within(&t, 0, t.section.len() - 1, dim, settling.tolerance);
            state = t.final_state;
            if settled && settled_before {
                return Ok((state, n));
            }
            settled_before = settled;
        }
        Ok((state, window.transient_periods))
    }

    /// As [`VehicleTask::compute`] at every point of `values`, each from `start`: the
    /// simulations run side by side in SIMD lanes, with the same results. Points that tally
    /// their contact run one at a time.
    pub fn compute_batch(
        &self,
        values: &[Vec<f64>],
        start: &VehicleState,
    ) -> Vec<Result<(PointOutcome, VehicleState), ParamError>> {
        if self.tallies_contact() {
            return values.iter().map(|v| self.compute(v, start)).collect();
        }
        let vehicles: Vec<Result<Vehicle, ParamError>> =
            values.iter().map(|v| self.vehicle(v)).collect();
        let mut results = Vec::with_capacity(values.len());
        let mut next = 0;
        while next < vehicles.len() {
            // A run of buildable points that share their window.
            let window = match &vehicles[next] {
                Ok(v) => self.window(v),
                Err(e) => {
                    results.push(Err(e.clone()));
                    next += 1;
                    continue;
                }
            };
            let mut end = next;
            while end < vehicles.len()
                && vehicles[end]
                    .as_ref()
                    .is_ok_and(|v| self.window(v) == window)
            {
                end += 1;
            }
            let group: Vec<Vehicle> = vehicles[next..end]
                .iter()
                .filter_map(|v| v.as_ref().ok().cloned())
                .collect();
            let starts = vec![*start; group.len()];
            let trajectories = simulate_vehicles(
                &group,
                &self.settings.integrator,
                &starts,
                &window,
                LaneWidth::for_trajectories(),
            );
            let ends: Vec<VehicleState> = trajectories.iter().map(end_state).collect();
            let outcomes = self.outcomes(&group, &window, trajectories);
            results.extend(outcomes.into_iter().zip(ends).map(Ok));
            next = end;
        }
        results
    }

    /// Classify simulated points as [`VehicleTask::outcome`] does one by one, the maximal
    /// exponents of those that need one computed side by side in SIMD lanes (the same bits).
    fn outcomes(
        &self,
        vehicles: &[Vehicle],
        window: &Window,
        trajectories: Vec<Result<Trajectory<VehicleState>, IntegrationError>>,
    ) -> Vec<PointOutcome> {
        let integrator = &self.settings.integrator;
        let mut stages: Vec<Option<Stage>> = vehicles
            .iter()
            .zip(&trajectories)
            .map(|(v, t)| t.as_ref().ok().map(|t| self.stage(v, window, t)))
            .collect();
        // The points that need an exponent, with what it is.
        let (needs, requests): (Vec<usize>, Vec<ExponentRequest<STATE_LEN>>) = stages
            .iter()
            .enumerate()
            .filter(|(_, stage)| matches!(stage, Some(Stage::NeedsExponent(_))))
            .map(|(i, _)| {
                let trajectory = trajectories[i].as_ref().expect("a classified trajectory");
                (
                    i,
                    exponent_request(integrator, trajectory, window, &self.classify),
                )
            })
            .unzip();
        let mut exponents: Vec<Option<Result<LyapunovExponents, IntegrationError>>> =
            (0..vehicles.len()).map(|_| None).collect();
        let mut next = 0;
        while next < needs.len() {
            // A run measured from the same time with the same settings.
            let same = |r: &ExponentRequest<STATE_LEN>| {
                r.t1.to_bits() == requests[next].t1.to_bits()
                    && r.settings == requests[next].settings
            };
            let end = next + requests[next..].iter().take_while(|r| same(r)).count();
            let group: Vec<&Vehicle> = needs[next..end].iter().map(|&i| &vehicles[i]).collect();
            let starts: Vec<VehicleState> = requests[next..end].iter().map(|r| r.start).collect();
            let (t1, settings) = (requests[next].t1, &requests[next].settings);
            let measured = max_exponents(&group, t1, &starts, settings, LaneWidth::for_exponents());
            for (&i, exponent) in needs[next..end].iter().zip(measured) {
                exponents[i] = Some(exponent);
            }
            next = end;
        }
        trajectories
            .into_iter()
            .enumerate()
            .map(|(i, trajectory)| {
                let Ok(trajectory) = trajectory else {
                    return PointOutcome::diverged(self.coords.len());
                };
                let c = match stages[i].take().expect("a stage per classified point") {
                    Stage::Done(c) => c,
                    Stage::NeedsExponent(pending) => finish_classification(
                        &vehicles[i],
                        integrator,
                        &trajectory,
                        window,
                        &self.classify,
                        pending,
                        exponents[i]
                            .take()
                            .expect("an exponent per point that needs one"),
                    ),
                };
                self.outcome_of(c, &trajectory)
            })
            .collect()
    }

    /// Continuation points whose classification may wait so that their exponents share SIMD
    /// lanes: the lanes with `--lyapunov`, else one.
    fn exponent_lanes(&self) -> usize {
        if self.settings.lyapunov {
            LaneWidth::for_exponents().lanes()
        } else {
            1
        }
    }

    /// Points per batch: the SIMD lanes, or one when each point tallies its contact or settles
    /// its transient.
    fn lanes(&self) -> usize {
        if self.tallies_contact() || self.settling.is_some() {
            1
        } else {
            LaneWidth::for_trajectories().lanes()
        }
    }

    /// The classification of a simulated point, to run later, maybe on another thread. With
    /// the exponent at every point (`--lyapunov`), the point is classified now as far as it
    /// can be without its exponent, and an exponent it still needs (a confirmed periodic
    /// orbit takes its own from its Floquet multipliers) is registered, so that it can be
    /// computed in SIMD lanes with those of the points advanced around it.
    fn classify_later(
        &self,
        vehicle: Vehicle,
        window: Window,
        trajectory: Result<Trajectory<VehicleState>, IntegrationError>,
    ) -> LaterOutcome<'_> {
        let staged = match &trajectory {
            Ok(t) if self.settings.lyapunov => {
                let stage = self.stage(&vehicle, &window, t);
                let ticket = matches!(stage, Stage::NeedsExponent(_)).then(|| {
                    let integrator = &self.settings.integrator;
                    let request = exponent_request(integrator, t, &window, &self.classify);
                    self.exponents.register(vehicle.clone(), request)
                });
                Some((stage, ticket))
            }
            _ => None,
        };
        LaterOutcome {
            task: self,
            vehicle,
            window,
            trajectory,
            staged,
        }
    }

    /// What the classification computes besides the verdict: the exponent at every point
    /// with `--lyapunov` (a periodic orbit's from its Floquet multipliers).
    fn indicators(&self) -> Indicators {
        Indicators {
            lyapunov: self.settings.lyapunov,
            spectrum: false,
        }
    }

    /// A simulated point classified as far as it can be without its exponent.
    fn stage(
        &self,
        vehicle: &Vehicle,
        window: &Window,
        trajectory: &Trajectory<VehicleState>,
    ) -> Stage {
        let integrator = &self.settings.integrator;
        classify_until_exponent(
            vehicle,
            integrator,
            trajectory,
            window,
            &self.classify,
            self.indicators(),
        )
    }

    /// The point's outcome from its classification and trajectory.
    fn outcome_of(&self, c: Classification, trajectory: &Trajectory<VehicleState>) -> PointOutcome {
        if c.verdict == Verdict::Diverged {
            return PointOutcome::diverged(self.coords.len());
        }
        let section = self
            .coords
            .iter()
            .map(|k| {
                trajectory
                    .section
                    .iter()
                    .skip(1)
                    .map(|y| y[k.index])
                    .collect()
            })
            .collect();
        let amplitude = self
            .coords
            .iter()
            .map(|k| {
                trajectory.max_state[k.index]
                    .abs()
                    .max(trajectory.min_state[k.index].abs())
            })
            .collect();
        PointOutcome {
            verdict: c.verdict,
            period: c.period,
            mle_per_s: c.mle_per_s,
            zero_one_k: c.evidence.zero_one_k,
            distinct_points: c.evidence.distinct_section_points,
            section_period: c.evidence.section_period,
            section,
            amplitude,
            extra: Vec::new(),
            settled_after: None,
        }
    }
}

/// A simulated point whose classification is still to do: see
/// [`VehicleTask::classify_later`].
struct LaterOutcome<'a> {
    task: &'a VehicleTask,
    vehicle: Vehicle,
    window: Window,
    trajectory: Result<Trajectory<VehicleState>, IntegrationError>,
    /// With `--lyapunov`: the classification so far, and the exponent registered for it
    /// when it needs one.
    staged: Option<(Stage, Option<Ticket<'a>>)>,
}

impl LaterOutcome<'_> {
    /// Classify the point: what [`classify_trajectory`](ridechaos_core::analysis::classify::classify_trajectory) gives, its exponent taken from the
    /// pool where registered.
    fn outcome(self) -> PointOutcome {
        let LaterOutcome {
            task,
            vehicle,
            window,
            trajectory,
            staged,
        } = self;
        let Ok(trajectory) = trajectory else {
            return PointOutcome::diverged(task.coords.len());
        };
        let integrator = &task.settings.integrator;
        let (stage, ticket) =
            staged.unwrap_or_else(|| (task.stage(&vehicle, &window, &trajectory), None));
        let c = match stage {
            Stage::Done(c) => c,
            Stage::NeedsExponent(pending) => {
                let exponent = match ticket {
                    Some(ticket) => ticket.take(),
                    None => {
                        let r = exponent_request(integrator, &trajectory, &window, &task.classify);
                        max_exponent_from(&vehicle, r.t1, r.start, &r.settings)
                    }
                };
                finish_classification(
                    &vehicle,
                    integrator,
                    &trajectory,
                    &window,
                    &task.classify,
                    pending,
                    exponent,
                )
            }
        };
        task.outcome_of(c, &trajectory)
    }
}

/// Whether the section of `t` moved from point `from` to point `to` by at most `tolerance`
/// times the motion's range over `t` (largest change of any of the `dim` state components
/// against their largest range, at least [`REST_RANGE`]): the test of [`Settling`].
fn moved_within(
    t: &Trajectory<VehicleState>,
    from: usize,
    to: usize,
    dim: usize,
    tolerance: f64,
) -> bool {
    let (a, b) = (&t.section[from], &t.section[to]);
    let range = (0..dim)
        .map(|j| t.max_state[j] - t.min_state[j])
        .fold(REST_RANGE, f64::max);
    let change = largest_magnitude((0..dim).map(|j| b[j] - a[j]));
    change <= tolerance * range
}

/// The largest magnitude of `values` (0 for none): the norm of the settling test.
pub(super) fn largest_magnitude(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// Whether the kept window of `t` ends settled by [`Settling`]'s test: its section moved by
/// at most `tolerance` of the range over the window in each of its last two periods.
fn window_end_settled(t: &Trajectory<VehicleState>, dim: usize, tolerance: f64) -> bool {
    let n = t.section.len();
    n >= 3
        && moved_within(t, n - 3, n - 2, dim, tolerance)
        && moved_within(t, n - 2, n - 1, dim, tolerance)
}

/// Where a continuation goes on after a point: the end of its trajectory, or the rest state
/// when it diverged. (A point whose trajectory stayed bounded but whose classification
/// diverged, in the exponent's longer run, still hands on its trajectory's end.)
fn end_state(trajectory: &Result<Trajectory<VehicleState>, IntegrationError>) -> VehicleState {
    match trajectory {
        Ok(t) => t.final_state,
        Err(_) => [0.0; STATE_LEN],
    }
}

impl PointTask<Point> for VehicleTask {
    type State = VehicleState;
    type Output = PointOutcome;
    type Error = ParamError;

    fn run(
        &self,
        point: &Point,
        start: &VehicleState,
    ) -> Result<(PointOutcome, VehicleState), ParamError> {
        self.compute(&[point.value], start)
    }

    fn advance<'a>(
        &'a self,
        point: &Point,
        start: &VehicleState,
    ) -> Result<(Deferred<'a, PointOutcome>, VehicleState), ParamError>
    where
        PointOutcome: 'a,
    {
        VehicleTask::advance(self, &[point.value], start)
    }

    fn defers(&self) -> bool {
        true
    }

    fn deferred_batch(&self) -> usize {
        self.exponent_lanes()
    }

    fn batch_size(&self) -> usize {
        self.lanes()
    }

    fn run_batch(
        &self,
        points: &[Point],
        start: &VehicleState,
    ) -> Vec<Result<(PointOutcome, VehicleState), ParamError>> {
        let values: Vec<Vec<f64>> = points.iter().map(|p| vec![p.value]).collect();
        self.compute_batch(&values, start)
    }
}

impl PointTask<MapCell> for VehicleTask {
    type State = VehicleState;
    type Output = PointOutcome;
    type Error = ParamError;

    fn run(
        &self,
        cell: &MapCell,
        start: &VehicleState,
    ) -> Result<(PointOutcome, VehicleState), ParamError> {
        self.compute(&[cell.row_value, cell.col_value], start)
    }

    fn advance<'a>(
        &'a self,
        cell: &MapCell,
        start: &VehicleState,
    ) -> Result<(Deferred<'a, PointOutcome>, VehicleState), ParamError>
    where
        PointOutcome: 'a,
    {
        VehicleTask::advance(self, &[cell.row_value, cell.col_value], start)
    }

    fn defers(&self) -> bool {
        true
    }

    fn deferred_batch(&self) -> usize {
        self.exponent_lanes()
    }

    fn batch_size(&self) -> usize {
        self.lanes()
    }

    fn run_batch(
        &self,
        cells: &[MapCell],
        start: &VehicleState,
    ) -> Vec<Result<(PointOutcome, VehicleState), ParamError>> {
        let values: Vec<Vec<f64>> = cells
            .iter()
            .map(|c| vec![c.row_value, c.col_value])
            .collect();
        self.compute_batch(&values, start)
    }
}

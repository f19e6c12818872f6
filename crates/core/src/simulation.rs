//! A simulation over a window: a transient that is integrated but not kept, then a kept
//! window sampled on a uniform grid and on the stroboscopic section.

use serde::Serialize;

use crate::error::IntegrationError;
use crate::integrate::{integrate, Integrator, StepStats, Stepper};
use crate::integrate::{Step, DIVERGENCE_BOUND};
use crate::lanes::{Bundle, LaneState};
use crate::observe::{Control, Extremes, GridSampler, GridStream, Observer, SkipTransient};
use crate::system::System;

/// Time window of a simulation, in units of the system's time scale `T` (the forcing
/// period, or 1 s for an autonomous system).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Window {
    /// Periods integrated and discarded.
    pub transient_periods: u64,
    /// Periods kept.
    pub kept_periods: u64,
    /// Samples per period of the kept time series (0: no time series).
    pub samples_per_period: u64,
    /// Largest step allowed (s), `f64::INFINITY` for none.
    pub max_step: f64,
}

/// What a simulation recorded.
#[derive(Debug, Clone)]
pub struct Trajectory<X> {
    /// Time scale `T` (s).
    pub period: f64,
    /// Times (s) of the kept series, uniform with `samples_per_period` per period.
    pub times: Vec<f64>,
    /// States at `times`.
    pub states: Vec<X>,
    /// Section times `t = n T` (s) of the kept window, both ends included.
    pub section_times: Vec<f64>,
    /// States at the section times.
    pub section: Vec<X>,
    /// End time (s).
    pub t_end: f64,
    /// State at `t_end`.
    pub final_state: X,
    /// Componentwise minimum over the kept window, at every integration step.
    pub min_state: X,
    /// Componentwise maximum over the kept window, at every integration step.
    pub max_state: X,
    /// Integrator work.
    pub stats: StepStats,
}

/// The time scale of `system`: its forcing period, or 1 s when autonomous.
pub fn time_scale<S: System>(system: &S) -> f64 {
    system.forcing_period().unwrap_or(1.0)
}

/// Integrate `system` from `(t0 = 0, y0)` over `window` and record the kept series and the
/// stroboscopic section `t = n T`, `n = transient ..= transient + kept`.
pub fn simulate<S: System>(
    system: &S,
    integrator: &Integrator,
    y0: S::State,
    window: &Window,
) -> Result<Trajectory<S::State>, IntegrationError> {
    simulate_from(system, integrator, 0.0, y0, window)
}

/// As [`simulate`] but starting at time `t0` (s), which must be a multiple of `T` for the
/// section to stay at the forcing phase of `t = 0`.
pub fn simulate_from<S: System>(
    system: &S,
    integrator: &Integrator,
    t0: f64,
    y0: S::State,
    window: &Window,
) -> Result<Trajectory<S::State>, IntegrationError> {
    simulate_observed(system, integrator, t0, y0, window, &mut ())
}

/// As [`simulate_from`], also handing every accepted step of the kept window (those
/// starting at or after the end of the transient, as the extremes see them) to `kept`.
/// The integration and the trajectory are those of [`simulate_from`], bit for bit.
pub fn simulate_from_observed<S: System, O: Observer<S::State>>(
    system: &S,
    integrator: &Integrator,
    t0: f64,
    y0: S::State,
    window: &Window,
    kept: &mut O,
) -> Result<Trajectory<S::State>, IntegrationError> {
    let period = time_scale(system);
    let plan = Plan::new(period, t0, window);
    let mut kept = plan.kept_steps(period, kept);
    simulate_observed(system, integrator, t0, y0, window, &mut kept)
}

/// As [`simulate_from`], also handing every step to `extra`.
#[inline(always)]
fn simulate_observed<S: System, O: Observer<S::State>>(
    system: &S,
    integrator: &Integrator,
    t0: f64,
    y0: S::State,
    window: &Window,
    extra: &mut O,
) -> Result<Trajectory<S::State>, IntegrationError> {
    let period = time_scale(system);
    let plan = Plan::new(period, t0, window);
    if plan.empty {
        return Ok(Trajectory::at_rest(period, t0, y0));
    }
    let mut series = GridSampler::<S::State>::new(plan.dt, plan.first_sample, plan.samples);
    let mut observed = (&mut series, extra);
    let mut trajectory = run(system, integrator, t0, y0, window, &plan, &mut observed)?;
    trajectory.times = series.times;
    trajectory.states = series.states;
    Ok(trajectory)
}

/// As [`simulate_from`], but each sample `(t, state)` of the kept series goes to `on_sample`
/// as soon as it is computed instead of into [`Trajectory::times`] and
/// [`Trajectory::states`] (which stay empty): memory does not grow with the window. The
/// section and the extremes are recorded as usual. `on_sample` may stop the integration by
/// returning [`Control::Stop`]; the trajectory then ends early (`t_end` is where it stopped).
/// `on_step` sees the end time (s) of every accepted step, transient included, for progress
/// reports; `kept` sees every accepted step of the kept window (as in
/// [`simulate_from_observed`]).
#[allow(clippy::too_many_arguments)]
pub fn simulate_streaming<S: System, O: Observer<S::State>>(
    system: &S,
    integrator: &Integrator,
    t0: f64,
    y0: S::State,
    window: &Window,
    on_sample: impl FnMut(f64, &S::State) -> Control,
    on_step: impl FnMut(f64),
    kept: &mut O,
) -> Result<Trajectory<S::State>, IntegrationError> {
    let period = time_scale(system);
    let plan = Plan::new(period, t0, window);
    let mut on_sample = on_sample;
    if plan.empty {
        if window.samples_per_period > 0 {
            on_sample(t0, &y0);
        }
        return Ok(Trajectory::at_rest(period, t0, y0));
    }
    let series = GridStream::new(plan.dt, plan.first_sample, plan.samples, on_sample);
    let mut observed = ((series, StepTimes(on_step)), plan.kept_steps(period, kept));
    run(system, integrator, t0, y0, window, &plan, &mut observed)
}

/// Hands the end time of every step to a callback.
struct StepTimes<F>(F);

impl<X, F: FnMut(f64)> Observer<X> for StepTimes<F> {
    #[inline]
    fn on_step(&mut self, step: &crate::integrate::Step<'_, X>) -> Control {
        (self.0)(step.t);
        Control::Continue
    }
}

/// Times and counts of a window.
struct Plan {
    first: u64,
    t_end: f64,
    dt: f64,
    first_sample: u64,
    samples: u64,
    empty: bool,
}

impl Plan {
    fn new(period: f64, t0: f64, window: &Window) -> Plan {
        let spp = window.samples_per_period;
        let start = (t0 / period).round() as u64;
        let first = start + window.transient_periods;
        Plan {
            first,
            t_end: (first + window.kept_periods) as f64 * period,
            dt: if spp > 0 { period / spp as f64 } else { period },
            first_sample: first * spp.max(1),
            samples: if spp > 0 {
                window.kept_periods * spp + 1
            } else {
                0
            },
            empty: window.kept_periods == 0 && window.transient_periods == 0,
        }
    }

    /// `observer` seeing only the steps of the kept window: those that start at or after
    /// its first period (s).
    fn kept_steps<O>(&self, period: f64, observer: O) -> SkipTransient<O> {
        SkipTransient {
            t_start: self.first as f64 * period,
            inner: observer,
        }
    }
}

impl<X: Copy> Trajectory<X> {
    /// No time elapsed: every record is the initial state.
    fn at_rest(period: f64, t0: f64, y0: X) -> Trajectory<X> {
        Trajectory {
            period,
            times: vec![t0],
            states: vec![y0],
            section_times: vec![t0],
            section: vec![y0],
            t_end: t0,
            final_state: y0,
            min_state: y0,
            max_state: y0,
            stats: StepStats::default(),
        }
    }
}

/// Integrates over the window with `series` observing the kept steps alongside the section
/// and the extremes; the returned trajectory has an empty series.
#[inline(always)]
fn run<S: System, O: Observer<S::State>>(
    system: &S,
    integrator: &Integrator,
    t0: f64,
    y0: S::State,
    window: &Window,
    plan: &Plan,
    series: &mut O,
) -> Result<Trajectory<S::State>, IntegrationError> {
    let period = time_scale(system);
    let mut section = GridSampler::<S::State>::new(period, plan.first, window.kept_periods + 1);
    let mut stepper = integrator.stepper(t0, y0, period, window.max_step);
    let mut extremes = plan.kept_steps(period, Extremes::new());
    let mut observers = ((series, &mut section), &mut extremes);
    integrate(system, &mut stepper, plan.t_end, &mut observers)?;
    let (min, max) = extremes.inner.range();
    // The nominal end unless an observer stopped the integration early.
    let t = Stepper::<S>::t(&stepper);
    let t_end = if t >= plan.t_end - 1e-9 * period {
        plan.t_end
    } else {
        t
    };
    Ok(Trajectory {
        period,
        times: Vec::new(),
        states: Vec::new(),
        section_times: section.times,
        section: section.states,
        t_end,
        final_state: *Stepper::<S>::y(&stepper),
        min_state: min,
        max_state: max,
        stats: Stepper::<S>::stats(&stepper),
    })
}

/// Records, lane by lane, the first step end at which a lane left the divergence bound.
pub(crate) struct LaneDivergence<const L: usize> {
    pub(crate) diverged_at: [Option<f64>; L],
}

impl<X: LaneState<L>, const L: usize> Observer<X> for LaneDivergence<L> {
    #[inline(always)]
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        let bounded = step.y.bounded_lanes(DIVERGENCE_BOUND);
        for (at, ok) in self.diverged_at.iter_mut().zip(bounded) {
            if at.is_none() && !ok {
                *at = Some(step.t);
            }
        }
        Control::Continue
    }
}

/// [`simulate_from`] for up to `L` copies of a problem advanced in lock-step, one per lane of
/// a [`Bundle`] (`system` evaluates every lane at once; all lanes share the time grid). Lane
/// `k < lanes` gets exactly the result [`simulate_from`] gives its copy alone: the same
/// trajectory bytes, or the same divergence error. Lanes from `lanes` on are padding.
#[inline(always)]
pub fn simulate_lanes<S, const N: usize, const L: usize>(
    system: &S,
    integrator: &Integrator,
    t0: f64,
    y0: Bundle<N, L>,
    window: &Window,
    lanes: usize,
) -> Vec<Result<Trajectory<[f64; N]>, IntegrationError>>
where
    S: System<State = Bundle<N, L>>,
{
    let mut divergence = LaneDivergence {
        diverged_at: [None; L],
    };
    let all = simulate_observed(system, integrator, t0, y0, window, &mut divergence);
    (0..lanes.min(L))
        .map(|k| {
            let diverged = |t: f64| IntegrationError::Diverged {
                t,
                bound: DIVERGENCE_BOUND,
            };
            if let Some(t) = divergence.diverged_at[k] {
                return Err(diverged(t));
            }
            match &all {
                Ok(b) => Ok(Trajectory {
                    period: b.period,
                    times: b.times.clone(),
                    states: b.states.iter().map(|y| y.lane(k)).collect(),
                    section_times: b.section_times.clone(),
                    section: b.section.iter().map(|y| y.lane(k)).collect(),
                    t_end: b.t_end,
                    final_state: b.final_state.lane(k),
                    min_state: b.min_state.lane(k),
                    max_state: b.max_state.lane(k),
                    stats: b.stats,
                }),
                Err(IntegrationError::Diverged { t, .. }) => Err(diverged(*t)),
                Err(e) => Err(*e),
            }
        })
        .collect()
}

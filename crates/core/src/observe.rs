//! Observers: what happens to each accepted step (recording, sampling, transient skipping).

use crate::integrate::Step;
use crate::state::{Line, State};

/// Whether the integration goes on after an observer has seen a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Keep integrating.
    Continue,
    /// Stop after this step.
    Stop,
}

/// Receives every accepted step of [`integrate`](crate::integrate::integrate).
///
/// `integrate` compiles its loop once per instruction set ([`crate::isa`]), and an observer
/// is part of that loop only where LLVM inlines its `on_step`; otherwise each step calls
/// a separate baseline copy. An observer that does work at every step of a costly system
/// (a tally, a running statistic) marks `on_step` and what it calls `#[inline(always)]`:
/// with `#[inline]` alone the vehicle's contact tally stayed a call per step, 10 % of a
/// trajectory's time. One that acts rarely (a sampler) may keep its rare part out of line.
pub trait Observer<X> {
    /// Called once per accepted step.
    fn on_step(&mut self, step: &Step<'_, X>) -> Control;
}

/// Observes nothing.
impl<X> Observer<X> for () {
    #[inline]
    fn on_step(&mut self, _: &Step<'_, X>) -> Control {
        Control::Continue
    }
}

impl<X, O: Observer<X> + ?Sized> Observer<X> for &mut O {
    #[inline(always)]
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        (**self).on_step(step)
    }
}

/// Observes through the observer when there is one.
impl<X, O: Observer<X>> Observer<X> for Option<O> {
    #[inline]
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        match self {
            Some(o) => o.on_step(step),
            None => Control::Continue,
        }
    }
}

impl<X, A: Observer<X>, B: Observer<X>> Observer<X> for (A, B) {
    #[inline(always)]
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        let a = self.0.on_step(step);
        let b = self.1.on_step(step);
        if a == Control::Stop || b == Control::Stop {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

/// Records the end point of every accepted step, and the start point of the first one.
#[derive(Debug, Clone, Default)]
pub struct Recorder<X> {
    /// Times (s).
    pub times: Vec<f64>,
    /// States at those times.
    pub states: Vec<X>,
}

impl<X: State> Recorder<X> {
    /// An empty recorder.
    pub fn new() -> Self {
        Recorder {
            times: Vec::new(),
            states: Vec::new(),
        }
    }
}

impl<X: State> Observer<X> for Recorder<X> {
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        if self.times.is_empty() {
            self.times.push(step.t_prev);
            self.states.push(*step.y_prev);
        }
        self.times.push(step.t);
        self.states.push(*step.y);
        Control::Continue
    }
}

/// Samples the state on the uniform grid `t_n = (first + n) dt`, `n = 0, 1, ... count - 1`,
/// using the stepper's dense output between steps.
///
/// With `dt` the forcing period this is the stroboscopic Poincare section; with `dt` a
/// fraction of it, a uniformly sampled time series whatever the integrator's steps.
#[derive(Debug, Clone)]
pub struct GridSampler<X> {
    dt: f64,
    first: u64,
    next: u64,
    count: u64,
    /// Sample times (s).
    pub times: Vec<f64>,
    /// Sampled states.
    pub states: Vec<X>,
}

impl<X: State> GridSampler<X> {
    /// Sample `count` times at `t = (first + n) dt`.
    pub fn new(dt: f64, first: u64, count: u64) -> Self {
        GridSampler {
            dt,
            first,
            next: 0,
            count,
            times: Vec::with_capacity(count.min(1 << 20) as usize),
            states: Vec::with_capacity(count.min(1 << 20) as usize),
        }
    }

    /// Time of sample `n` (s).
    pub fn time_of(&self, n: u64) -> f64 {
        (self.first + n) as f64 * self.dt
    }

    /// Whether every requested sample has been taken.
    pub fn is_complete(&self) -> bool {
        self.next >= self.count
    }
}

/// Takes the grid samples `t = (first + n) dt`, `n = next .. count`, that fall in `step`,
/// advancing `next`; `take` receives each and may stop the integration.
#[inline]
fn sample_grid<X: State>(
    (dt, first, count): (f64, u64, u64),
    next: &mut u64,
    step: &Step<'_, X>,
    mut take: impl FnMut(f64, X) -> Control,
) -> Control {
    let tol = 1e-9 * (step.t - step.t_prev).abs().max(f64::MIN_POSITIVE);
    let mut control = Control::Continue;
    while *next < count {
        let t = (first + *next) as f64 * dt;
        if t > step.t + tol {
            break;
        }
        if t >= step.t_prev - tol && take(t, step.state_at(t, tol)) == Control::Stop {
            control = Control::Stop;
        }
        *next += 1;
    }
    control
}

impl<X: State> Observer<X> for GridSampler<X> {
    #[inline(always)]
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        let grid = (self.dt, self.first, self.count);
        let (times, states) = (&mut self.times, &mut self.states);
        sample_grid(grid, &mut self.next, step, |t, y| {
            times.push(t);
            states.push(y);
            Control::Continue
        })
    }
}

/// Samples the state on the same grid as [`GridSampler`] but hands each sample `(t, state)`
/// to a callback instead of storing it, so that a long series can go straight to disk in
/// constant memory. The callback may stop the integration (for example after a write
/// error).
pub struct GridStream<F> {
    dt: f64,
    first: u64,
    next: u64,
    count: u64,
    on_sample: F,
}

impl<F> GridStream<F> {
    /// Hand `count` samples at `t = (first + n) dt` to `on_sample`.
    pub fn new(dt: f64, first: u64, count: u64, on_sample: F) -> Self {
        GridStream {
            dt,
            first,
            next: 0,
            count,
            on_sample,
        }
    }

    /// Samples handed over so far (including those before the first step, none).
    pub fn taken(&self) -> u64 {
        self.next
    }
}

impl<X: State, F: FnMut(f64, &X) -> Control> Observer<X> for GridStream<F> {
    #[inline]
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        let on_sample = &mut self.on_sample;
        sample_grid(
            (self.dt, self.first, self.count),
            &mut self.next,
            step,
            |t, y| on_sample(t, &y),
        )
    }
}

/// Forwards to `inner` only the steps that start at or after `t_start` (s): the transient
/// before `t_start` is integrated but not observed.
#[derive(Debug, Clone)]
pub struct SkipTransient<O> {
    /// Time (s) from which steps are forwarded.
    pub t_start: f64,
    /// The observer that sees the steps after the transient.
    pub inner: O,
}

impl<X, O: Observer<X>> Observer<X> for SkipTransient<O> {
    #[inline(always)]
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        let tol = 1e-9 * (step.t - step.t_prev).abs();
        if step.t_prev + tol >= self.t_start {
            self.inner.on_step(step)
        } else {
            Control::Continue
        }
    }
}

/// Which crossings of a hyperplane count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Crossing {
    /// The component increases through the level.
    Up,
    /// The component decreases through the level.
    Down,
    /// Either way.
    Both,
}

/// The Poincare section on the hyperplane `y[index] = level`: each crossing in the chosen
/// direction is located inside its step on the stepper's dense output (bisection refined by
/// the secant rule, to `time_tol` s) and the interpolated state recorded.
#[derive(Debug, Clone)]
pub struct HyperplaneSection<X> {
    /// Component that defines the plane.
    pub index: usize,
    /// Level of the plane (state units).
    pub level: f64,
    /// Which crossings count.
    pub direction: Crossing,
    /// Tolerance on crossing times (s).
    pub time_tol: f64,
    /// Crossing times (s).
    pub times: Vec<f64>,
    /// States at the crossings (component `index` equals `level` to interpolation accuracy).
    pub states: Vec<X>,
}

impl<X: State> HyperplaneSection<X> {
    /// A section on `y[index] = level`.
    pub fn new(index: usize, level: f64, direction: Crossing) -> Self {
        HyperplaneSection {
            index,
            level,
            direction,
            time_tol: 1e-12,
            times: Vec::new(),
            states: Vec::new(),
        }
    }
}

impl<X: State> Observer<X> for HyperplaneSection<X> {
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        let g = |y: &X| y.as_slice()[self.index] - self.level;
        let (g0, g1) = (g(step.y_prev), g(step.y));
        let up = g0 < 0.0 && g1 >= 0.0;
        let down = g0 > 0.0 && g1 <= 0.0;
        let wanted = match self.direction {
            Crossing::Up => up,
            Crossing::Down => down,
            Crossing::Both => up || down,
        };
        if !wanted {
            return Control::Continue;
        }
        // Bracket [a, b] with g(a) and g(b) of opposite signs; secant steps kept inside the
        // bracket, bisection when the secant stalls.
        let (mut a, mut b, mut ga, mut gb) = (step.t_prev, step.t, g0, g1);
        let mut t = b;
        let mut y = *step.y;
        for iteration in 0..100 {
            if (b - a).abs() <= self.time_tol {
                break;
            }
            let secant = b - gb * (b - a) / (gb - ga);
            let mid = 0.5 * (a + b);
            t = if iteration % 3 == 2 || !(secant > a && secant < b) {
                mid
            } else {
                secant
            };
            y = step.dense.at(t);
            let gt = g(&y);
            if gt.abs() < f64::MIN_POSITIVE {
                break;
            }
            if (gt < 0.0) == (ga < 0.0) {
                a = t;
                ga = gt;
            } else {
                b = t;
                gb = gt;
            }
        }
        self.times.push(t);
        self.states.push(y);
        Control::Continue
    }
}

/// Componentwise minimum and maximum of the states at the ends of the observed steps (and
/// the start of the first): the range of the motion without storing it.
#[derive(Debug, Clone)]
pub struct Extremes<X> {
    /// Componentwise minimum.
    min: Line<X>,
    /// Componentwise maximum.
    max: Line<X>,
    /// Whether any state has been seen.
    pub seen: bool,
}

impl<X: State> Extremes<X> {
    /// Nothing seen yet.
    pub fn new() -> Self {
        Extremes {
            min: Line(X::zero()),
            max: Line(X::zero()),
            seen: false,
        }
    }

    #[inline(always)]
    fn include(&mut self, y: &X) {
        if !self.seen {
            self.min.0 = *y;
            self.max.0 = *y;
            self.seen = true;
            return;
        }
        // The new extremes are computed from copies of the old ones and of the state into
        // fresh arrays, then stored whole. Written from its own old value, a slot compiles
        // to a masked store for lane bundles (slow on AMD processors); written into `self`
        // from its fields, one vehicle's 22 slots compiled to scalar code with spills (135
        // instructions more per step with AVX2). Same bits every way.
        let (old_lo, old_hi, v) = (self.min.0, self.max.0, *y);
        let (mut lo, mut hi) = (X::zero(), X::zero());
        let olds = old_lo.as_slice().iter().zip(old_hi.as_slice());
        let news = lo.as_mut_slice().iter_mut().zip(hi.as_mut_slice());
        for ((new_lo, new_hi), ((&lo, &hi), &v)) in news.zip(olds.zip(v.as_slice())) {
            // Comparisons rather than `f64::min`, whose NaN rule costs instructions: a state
            // with NaN never reaches an observer (the integration stops as diverged).
            *new_lo = if v < lo { v } else { lo };
            *new_hi = if v > hi { v } else { hi };
        }
        (self.min.0, self.max.0) = (lo, hi);
    }
}

impl<X: Copy> Extremes<X> {
    /// Componentwise minimum and maximum (zero when nothing has been seen).
    pub fn range(&self) -> (X, X) {
        (self.min.0, self.max.0)
    }
}

impl<X: State> Default for Extremes<X> {
    fn default() -> Self {
        Self::new()
    }
}

impl<X: State> Observer<X> for Extremes<X> {
    #[inline(always)]
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        if !self.seen {
            self.include(step.y_prev);
        }
        self.include(step.y);
        Control::Continue
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::DenseOutput;

    /// An interpolant the extremes never ask for.
    struct NoInterpolant;

    impl DenseOutput<[f64; 3]> for NoInterpolant {
        fn at(&self, _: f64) -> [f64; 3] {
            unreachable!("the extremes read only the step ends")
        }
    }

    fn bits(x: [f64; 3]) -> [u64; 3] {
        x.map(f64::to_bits)
    }

    #[test]
    fn extremes_are_componentwise_over_the_first_start_and_every_step_end() {
        // The first start holds the smallest third component; each other extreme is reached
        // at a different step end.
        let states = [
            [1.0, -2.0, 0.25],
            [3.0, -5.0, 0.5],
            [-1.0, 4.0, 0.75],
            [2.0, 0.0, 1.0],
        ];
        let mut extremes = Extremes::new();
        for (i, pair) in states.windows(2).enumerate() {
            let step = Step {
                t_prev: i as f64,
                y_prev: &pair[0],
                t: (i + 1) as f64,
                y: &pair[1],
                dense: &NoInterpolant,
            };
            assert_eq!(extremes.on_step(&step), Control::Continue);
        }
        assert!(extremes.seen);
        let (min, max) = extremes.range();
        assert_eq!(bits(min), bits([-1.0, -5.0, 0.25]));
        assert_eq!(bits(max), bits([3.0, 4.0, 1.0]));
    }

    #[test]
    fn the_extremes_start_on_cache_lines() {
        let extremes = Extremes::<[f64; 22]>::new();
        for line in [&extremes.min, &extremes.max] {
            assert_eq!(line as *const Line<[f64; 22]> as usize % 64, 0);
        }
    }
}

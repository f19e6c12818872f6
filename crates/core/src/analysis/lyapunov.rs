//! Lyapunov exponents: tangent dynamics with periodic renormalisation (Benettin / Wolf),
//! the two-trajectory method as a cross-check, and the first `k` exponents by repeated
//! Gram-Schmidt (QR) re-orthonormalisation.
//!
//! # Conventions
//! - Exponents are in 1/s (natural logarithm per second of simulated time).
//! - A forced system is integrated in its non-autonomous form `y' = f(t, y)`: time is not a
//!   state component, so there is no exponent along the time direction. Written as an
//!   autonomous system with a forcing phase, it would have one extra exponent, exactly 0.
//! - The stroboscopic (Poincare) map `y(nT) -> y((n+1)T)` has exponents `lambda_i T` per
//!   iterate; a stable period-k orbit has every `lambda_i < 0`, a quasi-periodic torus has
//!   `lambda_1 = 0`, chaos `lambda_1 > 0`.
//! - Renormalisation happens every `renormalise_every` forcing periods (every
//!   `renormalise_every` seconds for an autonomous system), always at the same forcing phase.
//! - Only the first [`System::dim`] components count in norms and inner products.
//!
//! The running estimate `lambda(t) = S(t) / t`, with `S` the accumulated log growth, starts
//! biased by the initial alignment of the tangent vector and by the bounded fluctuations of
//! the growth: on a torus it decays to zero like `1/t` and can stay positive for a long
//! time. [`Convergence`] therefore also reports block estimates (the growth rate over
//! disjoint blocks of the last 90 % of the run) and their standard error, which do not
//! carry that `1/t` tail.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::error::IntegrationError;
use crate::integrate::{integrate, Integrator, Stepper, DIVERGENCE_BOUND};
use crate::lanes::TangentLanes;
use crate::simulation::{time_scale, LaneDivergence};
use crate::state::{State, TangentState};
use crate::system::{Linearized, System, Variational};

/// Settings of a Lyapunov computation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LyapunovSettings {
    /// Integration method.
    pub integrator: Integrator,
    /// Periods (time scale units) integrated before measuring, trajectory only.
    pub transient_periods: u64,
    /// Periods over which the exponents are measured.
    pub periods: u64,
    /// Periods between renormalisations.
    pub renormalise_every: u64,
    /// Largest step (s).
    pub max_step: f64,
    /// Seed of the initial tangent directions.
    pub seed: u64,
}

impl Default for LyapunovSettings {
    fn default() -> Self {
        LyapunovSettings {
            integrator: Integrator::default(),
            transient_periods: 300,
            periods: 1000,
            renormalise_every: 1,
            max_step: f64::INFINITY,
            seed: 1,
        }
    }
}

/// How well the running estimate has settled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Convergence {
    /// Growth rate (1/s) of each of ten blocks of the last 90 % of the run.
    pub block_estimates: Vec<f64>,
    /// Mean of the block estimates (1/s).
    pub block_mean: f64,
    /// Standard error of the block mean (1/s).
    pub standard_error: f64,
    /// Change of the running estimate over the second half (1/s).
    pub drift: f64,
    /// Whether the estimate is settled: standard error and drift below
    /// `max(5 % of |estimate|, 0.002 / T)`.
    pub converged: bool,
}

/// Lyapunov exponents with their running estimates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LyapunovExponents {
    /// How they were computed: `tangent`, `two-trajectory` or `qr`.
    pub method: &'static str,
    /// Final estimates (1/s), largest first.
    pub exponents: Vec<f64>,
    /// Times (s, from the start of the measurement) of the running estimates.
    pub times: Vec<f64>,
    /// Running estimate of each exponent at `times` (1/s): `running[i][n]`.
    pub running: Vec<Vec<f64>>,
    /// Convergence of the largest exponent.
    pub convergence: Convergence,
}

impl LyapunovExponents {
    /// The largest exponent (1/s).
    pub fn maximal(&self) -> f64 {
        self.exponents[0]
    }
}

/// Accumulated log growth at each renormalisation.
struct Growth {
    times: Vec<f64>,
    cumulative: Vec<Vec<f64>>,
}

/// Integrate `wrapper` from `(t0, x0)`, renormalising `count` times every `interval`
/// seconds with `renormalise`, which rescales the state and returns the log growth of each
/// tracked direction.
fn renormalised_run<W: System>(
    wrapper: &W,
    settings: &LyapunovSettings,
    period: f64,
    t0: f64,
    x0: W::State,
    directions: usize,
    mut renormalise: impl FnMut(&mut W::State, &mut [f64]),
) -> Result<Growth, IntegrationError> {
    let interval = period * settings.renormalise_every.max(1) as f64;
    let count = settings.periods / settings.renormalise_every.max(1);
    let mut stepper = settings
        .integrator
        .stepper(t0, x0, period, settings.max_step);
    let mut growth = Growth {
        times: Vec::with_capacity(count as usize),
        cumulative: vec![Vec::with_capacity(count as usize); directions],
    };
    let mut sums = vec![0.0; directions];
    let mut logs = vec![0.0; directions];
    for n in 1..=count {
        let t_next = t0 + n as f64 * interval;
        integrate(wrapper, &mut stepper, t_next, &mut ())?;
        let mut x = *Stepper::<W>::y(&stepper);
        renormalise(&mut x, &mut logs);
        for ((sum, log), series) in sums.iter_mut().zip(&logs).zip(&mut growth.cumulative) {
            *sum += log;
            series.push(*sum);
        }
        growth.times.push(n as f64 * interval);
        Stepper::<W>::reset(&mut stepper, t_next, x);
    }
    Ok(growth)
}

/// Integrate the trajectory alone over the transient; returns `(t, y)` at its end.
fn transient<S: System>(
    system: &S,
    settings: &LyapunovSettings,
    y0: S::State,
) -> Result<(f64, S::State), IntegrationError> {
    let period = time_scale(system);
    let t1 = settings.transient_periods as f64 * period;
    let mut stepper = settings
        .integrator
        .stepper(0.0, y0, period, settings.max_step);
    integrate(system, &mut stepper, t1, &mut ())?;
    Ok((t1, *Stepper::<S>::y(&stepper)))
}

/// Unit vectors spanning `k` random directions of the first `dim` components (seeded),
/// orthonormalised.
fn initial_directions<const N: usize>(dim: usize, k: usize, seed: u64) -> Vec<[f64; N]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut vectors: Vec<[f64; N]> = (0..k)
        .map(|_| {
            let mut v = [0.0; N];
            for x in v.iter_mut().take(dim) {
                *x = rng.gen_range(-1.0..1.0);
            }
            v
        })
        .collect();
    let mut scratch = vec![0.0; k];
    gram_schmidt(&mut vectors, dim, &mut scratch);
    vectors
}

/// Modified Gram-Schmidt on the first `dim` components; `norms[i]` receives the length of
/// vector `i` after removing its projections on the previous ones (the diagonal of R).
fn gram_schmidt<const N: usize>(vectors: &mut [[f64; N]], dim: usize, norms: &mut [f64]) {
    for (i, norm_i) in norms.iter_mut().enumerate().take(vectors.len()) {
        let (done, rest) = vectors.split_at_mut(i);
        let v = &mut rest[0];
        for u in done.iter() {
            let dot: f64 = (0..dim).map(|j| u[j] * v[j]).sum();
            for j in 0..dim {
                v[j] -= dot * u[j];
            }
        }
        let norm = crate::state::norm(v, dim);
        *norm_i = norm;
        for x in v.iter_mut().take(dim) {
            *x /= norm;
        }
    }
}

fn finish(method: &'static str, growth: Growth, period: f64) -> LyapunovExponents {
    let running: Vec<Vec<f64>> = growth
        .cumulative
        .iter()
        .map(|s| s.iter().zip(&growth.times).map(|(s, t)| s / t).collect())
        .collect();
    let exponents = running
        .iter()
        .map(|r| r.last().copied().unwrap_or(f64::NAN))
        .collect();
    let convergence = convergence(&growth.times, &growth.cumulative[0], period);
    LyapunovExponents {
        method,
        exponents,
        times: growth.times,
        running,
        convergence,
    }
}

/// Blocks behind the block estimate of an exponent: it needs at least
/// `2 * CONVERGENCE_BLOCKS` renormalisations, and is NaN with fewer.
pub const CONVERGENCE_BLOCKS: usize = 10;

/// Block statistics of a cumulative log-growth series: blocks over its last 90 % (the
/// first tenth lets the tangent vector align), drift over its second half.
pub fn convergence(times: &[f64], cumulative: &[f64], period: f64) -> Convergence {
    const BLOCKS: usize = CONVERGENCE_BLOCKS;
    let n = times.len();
    let half = n / 2;
    let first = (n / 10).max(1);
    let mut block_estimates = Vec::new();
    if n >= 2 * BLOCKS {
        let len = (n - first) / BLOCKS;
        for b in 0..BLOCKS {
            let i0 = first + b * len - 1;
            let i1 = first + (b + 1) * len - 1;
            block_estimates.push((cumulative[i1] - cumulative[i0]) / (times[i1] - times[i0]));
        }
    }
    let m = block_estimates.len() as f64;
    let block_mean = if m > 0.0 {
        block_estimates.iter().sum::<f64>() / m
    } else {
        f64::NAN
    };
    let standard_error = if m > 1.0 {
        (block_estimates
            .iter()
            .map(|b| (b - block_mean).powi(2))
            .sum::<f64>()
            / (m - 1.0)
            / m)
            .sqrt()
    } else {
        f64::NAN
    };
    let estimate = |i: usize| cumulative[i] / times[i];
    let drift = if n >= 2 {
        (estimate(n - 1) - estimate(half.max(1) - 1)).abs()
    } else {
        f64::NAN
    };
    let scale = (0.05 * estimate(n.max(1) - 1).abs()).max(0.002 / period);
    Convergence {
        converged: standard_error <= scale && drift <= scale,
        block_estimates,
        block_mean,
        standard_error,
        drift,
    }
}

/// Largest exponent from the tangent dynamics (one tangent vector, renormalised every
/// `renormalise_every` periods).
pub fn max_exponent<S: Linearized<N>, const N: usize>(
    system: &S,
    y0: [f64; N],
    settings: &LyapunovSettings,
) -> Result<LyapunovExponents, IntegrationError> {
    let spectrum = exponents::<S, N, 2>(system, y0, 1, settings)?;
    Ok(LyapunovExponents {
        method: "tangent",
        ..spectrum
    })
}

/// The first `k` exponents (`k <= M - 1`, `k <= dim`) by QR re-orthonormalisation of `k`
/// tangent vectors.
pub fn exponents<S: Linearized<N>, const N: usize, const M: usize>(
    system: &S,
    y0: [f64; N],
    k: usize,
    settings: &LyapunovSettings,
) -> Result<LyapunovExponents, IntegrationError> {
    let (t1, y1) = transient(system, settings, y0)?;
    exponents_from::<S, N, M>(system, t1, y1, k, settings)
}

/// The largest exponent measured from `(t1, y1)` with no transient: `t1` must be a
/// multiple of the forcing period. [`max_exponent`] is this after its transient.
pub fn max_exponent_from<S: Linearized<N>, const N: usize>(
    system: &S,
    t1: f64,
    y1: [f64; N],
    settings: &LyapunovSettings,
) -> Result<LyapunovExponents, IntegrationError> {
    let spectrum = exponents_from::<S, N, 2>(system, t1, y1, 1, settings)?;
    Ok(LyapunovExponents {
        method: "tangent",
        ..spectrum
    })
}

fn exponents_from<S: Linearized<N>, const N: usize, const M: usize>(
    system: &S,
    t1: f64,
    y1: [f64; N],
    k: usize,
    settings: &LyapunovSettings,
) -> Result<LyapunovExponents, IntegrationError> {
    let dim = system.dim();
    let k = k.clamp(1, (M - 1).min(dim));
    let period = time_scale(system);
    let wrapper = Variational::<S, N, M>::new(system, k);
    let mut x0 = TangentState::<N, M>::zero();
    x0.0[0] = y1;
    for (i, v) in initial_directions::<N>(dim, k, settings.seed)
        .into_iter()
        .enumerate()
    {
        x0.0[i + 1] = v;
    }
    let growth = renormalised_run(&wrapper, settings, period, t1, x0, k, |x, logs| {
        let mut norms = [0.0; M];
        gram_schmidt(&mut x.0[1..=k], dim, &mut norms[..k]);
        for (log, norm) in logs.iter_mut().zip(&norms) {
            *log = norm.ln();
        }
    })?;
    Ok(finish("qr", growth, period))
}

/// [`max_exponent_from`] for up to `L` copies of a problem side by side, one per SIMD lane:
/// `system` is their variational system in lanes (row 0 of [`TangentLanes`] the states, row
/// 1 one tangent vector each, as [`Variational`] carries it for one copy), `dim` the active
/// components of one copy and `starts[k]` copy `k`'s state at `t1` (a multiple of the
/// forcing period; `starts.len() <= L`, further lanes are padding).
///
/// Lane `k` gets exactly what [`max_exponent_from`] gives copy `k` alone, bit for bit: the
/// same exponent, running estimates and block statistics, or the same divergence error (a
/// lane that diverges stops being renormalised and never affects the others). The lanes
/// share their steps, so the integrator must have a fixed step (RK4); `None` for an adaptive
/// one, whose step sizes depend on each copy's own error.
pub fn max_exponents_in_lanes<S, const N: usize, const L: usize>(
    system: &S,
    dim: usize,
    t1: f64,
    starts: &[[f64; N]],
    settings: &LyapunovSettings,
) -> Option<Vec<Result<LyapunovExponents, IntegrationError>>>
where
    S: System<State = TangentLanes<N, L>>,
{
    if !matches!(settings.integrator, Integrator::Rk4 { .. }) || starts.is_empty() {
        return None;
    }
    let lanes = starts.len().min(L);
    let period = time_scale(system);
    let direction = initial_directions::<N>(dim, 1, settings.seed)[0];
    let x0 = TangentLanes::from_lanes(&starts[..lanes], &[direction]);
    // As `renormalised_run` does for one copy, lane by lane.
    let interval = period * settings.renormalise_every.max(1) as f64;
    let count = settings.periods / settings.renormalise_every.max(1);
    let mut stepper = settings
        .integrator
        .stepper(t1, x0, period, settings.max_step);
    let mut times = Vec::with_capacity(count as usize);
    let mut cumulative = vec![Vec::with_capacity(count as usize); lanes];
    let mut sums = vec![0.0; lanes];
    let mut divergence = LaneDivergence {
        diverged_at: [None; L],
    };
    let mut failure = None;
    for n in 1..=count {
        let t_next = t1 + n as f64 * interval;
        if let Err(e) = integrate(system, &mut stepper, t_next, &mut divergence) {
            // Every lane left the bound at once (or the step failed): those still running
            // end with this error.
            failure = Some(e);
            break;
        }
        let mut x = *Stepper::<S>::y(&stepper);
        for k in 0..lanes {
            if divergence.diverged_at[k].is_some() {
                continue;
            }
            let mut v = [x.vector(k)];
            let mut norm = [0.0];
            gram_schmidt(&mut v, dim, &mut norm);
            x.set_vector(k, &v[0]);
            sums[k] += norm[0].ln();
            cumulative[k].push(sums[k]);
        }
        times.push(n as f64 * interval);
        Stepper::<S>::reset(&mut stepper, t_next, x);
    }
    let results = cumulative
        .into_iter()
        .enumerate()
        .map(|(k, cumulative)| {
            if let Some(t) = divergence.diverged_at[k] {
                return Err(IntegrationError::Diverged {
                    t,
                    bound: DIVERGENCE_BOUND,
                });
            }
            if let Some(e) = failure {
                return Err(e);
            }
            let growth = Growth {
                times: times.clone(),
                cumulative: vec![cumulative],
            };
            Ok(finish("tangent", growth, period))
        })
        .collect();
    Some(results)
}

/// A system integrated twice: row 0 the reference trajectory, row 1 a neighbour.
struct Pair<'a, S>(&'a S);

impl<S: System<State = [f64; N]>, const N: usize> System for Pair<'_, S> {
    type State = TangentState<N, 2>;
    #[inline]
    fn rhs(&self, t: f64, y: &Self::State) -> Self::State {
        TangentState([self.0.rhs(t, &y.0[0]), self.0.rhs(t, &y.0[1])])
    }
    fn forcing_period(&self) -> Option<f64> {
        self.0.forcing_period()
    }
    const WIDE_INSTRUCTIONS: bool = S::WIDE_INSTRUCTIONS;
}

/// Largest exponent from two nearby trajectories (separation `d0` in the first `dim`
/// components, reset to `d0` at every renormalisation): a check of [`max_exponent`] that
/// uses no Jacobian.
pub fn max_exponent_two_trajectories<S: System<State = [f64; N]>, const N: usize>(
    system: &S,
    y0: [f64; N],
    d0: f64,
    settings: &LyapunovSettings,
) -> Result<LyapunovExponents, IntegrationError> {
    let dim = system.dim();
    let period = time_scale(system);
    let (t1, y1) = transient(system, settings, y0)?;
    let direction = initial_directions::<N>(dim, 1, settings.seed)[0];
    let neighbour = y1.add_scaled(d0, &direction);
    let pair = Pair(system);
    let growth = renormalised_run(
        &pair,
        settings,
        period,
        t1,
        TangentState([y1, neighbour]),
        1,
        |x, logs| {
            let mut d = [0.0; N];
            for ((dj, b), a) in d.iter_mut().zip(&x.0[1]).zip(&x.0[0]).take(dim) {
                *dj = b - a;
            }
            let dist = crate::state::norm(&d, dim);
            logs[0] = (dist / d0).ln();
            x.0[1] = x.0[0].add_scaled(d0 / dist, &d);
        },
    )?;
    Ok(finish("two-trajectory", growth, period))
}

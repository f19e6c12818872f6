//! Pseudo-arclength continuation of periodic orbits in one parameter, with the detection
//! and location of folds, period doublings and Neimark-Sacker bifurcations, and the switch
//! to the doubled branch at a period doubling.
//!
//! # Method
//! The unknowns are `z = (y / y_scale, p / step)`: the section state at forcing phase 0,
//! scaled by the size of the starting orbit, and the parameter in units of the largest
//! parameter step. A branch point solves `G(y, p) = P^k(y; p) - y = 0`. From a point `z_a`
//! with unit tangent `t_a` (the null vector of `dG/dz`, oriented along the previous one), the
//! predictor is `z_a + ds t_a` and the corrector is Newton on `G = 0` together with the
//! pseudo-arclength condition `t_a . (z - z_a - ds t_a) = 0`, so the branch is followed
//! through folds and along unstable orbits alike. `dG/dy = M - I` comes from the monodromy
//! matrix, `dG/dp` from a central difference of `P^k` in the parameter.
//!
//! # Step control
//! `ds` starts at half a parameter step and never exceeds one (a scaled length of 1: one
//! parameter step, or one orbit size in the state); it grows by 1.5 after a corrector that
//! needed at most two iterations, halves after one that needed five or more, and halves on
//! a failure, a turn of the tangent by more than about 18 degrees or a corrected point farther
//! than 0.3 ds from the predictor (a jump to another sheet of the branch), down to
//! [`ContinuationSettings::min_step_fraction`].
//!
//! # Bifurcations
//! Between consecutive points the [`Signature`] of the multipliers is compared
//! ([`BifurcationKind::between`]); each change is located by bisection on the arclength
//! (every trial point corrected onto the branch) until the parameter is bracketed to
//! [`ContinuationSettings::location_tolerance`] times the parameter step and the scaled
//! arclength to the same tolerance.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use thiserror::Error;

use super::floquet::{multipliers, spectral_radius, BifurcationKind, Multiplier, Signature};
use super::map::{max_difference, StroboscopicMap};
use super::shooting::{newton, Failure, ShootingSettings};
use crate::error::IntegrationError;
use crate::system::Linearized;

/// Least cosine between consecutive tangents: a sharper turn is retried with half the step,
/// so that folds are passed in short steps and bisection stays on the branch.
const MIN_TANGENT_COSINE: f64 = 0.95;

/// Largest distance between predictor and corrected point, relative to the step.
const MAX_CORRECTION: f64 = 0.3;

/// Settings of a continuation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContinuationSettings {
    /// Shooting settings (integrator, residual tolerance) of every corrector.
    pub shooting: ShootingSettings,
    /// Largest parameter step (parameter units); also the parameter's scale.
    pub step: f64,
    /// Smallest scaled step tried before giving up.
    pub min_step_fraction: f64,
    /// Corrector iterations allowed.
    pub corrector_iterations: usize,
    /// Bisection stops when the parameter is bracketed to this fraction of `step`.
    pub location_tolerance: f64,
    /// Largest number of branch points.
    pub max_points: usize,
}

impl Default for ContinuationSettings {
    fn default() -> Self {
        ContinuationSettings {
            shooting: ShootingSettings::default(),
            step: 1.0,
            min_step_fraction: 1e-4,
            corrector_iterations: 8,
            location_tolerance: 1e-3,
            max_points: 20_000,
        }
    }
}

/// Why a continuation cannot start.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum ContinuationError {
    /// Newton did not converge on the starting orbit.
    #[error("the starting orbit did not converge (residual {residual:e}, {failure:?})")]
    StartNotConverged {
        /// Residual reached (state units).
        residual: f64,
        /// Why Newton stopped.
        failure: Failure,
    },
    /// The parameter range or step is empty, not finite or not positive, or the range is
    /// too wide for the step (the continuation measures the parameter in steps: `from /
    /// step`, `to / step` and `(to - from) / step` must be finite).
    #[error(
        "the parameter range [{}, {}] with step {} is empty, not finite, or too wide for its step (from, to and to - from, divided by the step, must be finite numbers)",
        crate::error::short(*.from),
        crate::error::short(*.to),
        crate::error::short(*.step)
    )]
    BadRange {
        /// First parameter value.
        from: f64,
        /// Last parameter value.
        to: f64,
        /// Largest step.
        step: f64,
    },
}

/// How a branch ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "reason")]
pub enum Stop {
    /// The far end of the range was reached.
    ReachedEnd,
    /// The branch turned back and left the range at its start.
    LeftRange,
    /// The corrector failed even with the smallest step, at this parameter value.
    StepTooSmall {
        /// Parameter of the last point.
        param: f64,
    },
    /// The point limit was reached.
    PointLimit,
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BranchPoint {
    /// Parameter value.
    pub param: f64,
    /// Section state (active components).
    pub state: Vec<f64>,
    /// Multipliers of `P^k`, sorted by decreasing modulus.
    pub multipliers: Vec<Multiplier>,
    /// Largest multiplier modulus.
    pub max_abs_multiplier: f64,
    /// Whether every multiplier lies inside the unit circle.
    pub stable: bool,
    /// `max |P^k(y) - y|` (state units).
    pub residual: f64,
}

/// A located bifurcation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bifurcation {
    /// What crosses the unit circle.
    pub kind: BifurcationKind,
    /// Parameter value (middle of the final bracket).
    pub param: f64,
    /// Width of the final bracket (parameter units).
    pub param_bracket: f64,
    /// Period of the branch (forcing periods).
    pub period: u64,
    /// Section state at the located point.
    pub state: Vec<f64>,
    /// Multipliers at the located point.
    pub multipliers: Vec<Multiplier>,
    /// At a Neimark-Sacker point: `angle / (k T)` (Hz) of the pair nearest the unit circle.
    pub secondary_frequency_hz: Option<f64>,
}

/// A continued branch of period-`k` orbits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Branch {
    /// Period of the orbits (forcing periods).
    pub period: u64,
    /// Points in the order they were found.
    pub points: Vec<BranchPoint>,
    /// Bifurcations in the order they were found.
    pub bifurcations: Vec<Bifurcation>,
    /// How the branch ended.
    pub stop: Stop,
}

/// The branch's equations at one point.
struct Evaluation {
    residual: f64,
    g: DVector<f64>,
    /// `dG/dz` (dim x (dim + 1)), scaled.
    jacobian: DMatrix<f64>,
    monodromy: DMatrix<f64>,
}

/// A converged point with its tangent.
#[derive(Clone)]
struct Solved {
    z: DVector<f64>,
    tangent: DVector<f64>,
    evaluation_monodromy: DMatrix<f64>,
    residual: f64,
}

/// The continuation problem: a family of systems, its scales and settings.
struct Problem<'a, F, const N: usize> {
    family: &'a F,
    settings: &'a ContinuationSettings,
    period: u64,
    dim: usize,
    y_scale: f64,
    lo: f64,
    hi: f64,
}

impl<F, S, const N: usize> Problem<'_, F, N>
where
    F: Fn(f64) -> S,
    S: Linearized<N>,
{
    fn state_of(&self, z: &DVector<f64>) -> [f64; N] {
        let mut y = [0.0; N];
        for (i, yi) in y.iter_mut().enumerate().take(self.dim) {
            *yi = z[i] * self.y_scale;
        }
        y
    }

    fn param_of(&self, z: &DVector<f64>) -> f64 {
        z[self.dim] * self.settings.step
    }

    fn scaled(&self, y: &[f64; N], p: f64) -> DVector<f64> {
        DVector::from_iterator(
            self.dim + 1,
            (0..self.dim)
                .map(|i| y[i] / self.y_scale)
                .chain(std::iter::once(p / self.settings.step)),
        )
    }

    fn advance(&self, y: &[f64; N], p: f64) -> Result<[f64; N], IntegrationError> {
        let system = (self.family)(p);
        let s = &self.settings.shooting;
        StroboscopicMap::new(&system, s.integrator, s.max_step).advance(y, self.period)
    }

    fn evaluate(&self, z: &DVector<f64>) -> Result<Evaluation, IntegrationError> {
        let (y, p) = (self.state_of(z), self.param_of(z));
        let system = (self.family)(p);
        let s = &self.settings.shooting;
        let map = StroboscopicMap::new(&system, s.integrator, s.max_step);
        let (end, monodromy) = map.advance_linearized(&y, self.period)?;
        let h = 1e-6 * (p.abs() + self.settings.step);
        let plus = self.advance(&y, p + h)?;
        let minus = self.advance(&y, p - h)?;
        let dim = self.dim;
        let g = DVector::from_iterator(dim, (0..dim).map(|i| end[i] - y[i]));
        let mut jacobian = DMatrix::<f64>::zeros(dim, dim + 1);
        for r in 0..dim {
            for c in 0..dim {
                let identity = if r == c { 1.0 } else { 0.0 };
                jacobian[(r, c)] = (monodromy[(r, c)] - identity) * self.y_scale;
            }
            jacobian[(r, dim)] = (plus[r] - minus[r]) / (2.0 * h) * self.settings.step;
        }
        Ok(Evaluation {
            residual: max_difference(&end, &y, dim),
            g,
            jacobian,
            monodromy,
        })
    }

    /// The unit null vector of `jacobian` with a positive component along `reference`.
    fn tangent(jacobian: &DMatrix<f64>, reference: &DVector<f64>) -> Option<DVector<f64>> {
        let n = jacobian.ncols();
        let mut bordered = DMatrix::<f64>::zeros(n, n);
        bordered.rows_mut(0, n - 1).copy_from(jacobian);
        bordered.row_mut(n - 1).copy_from(&reference.transpose());
        let mut rhs = DVector::<f64>::zeros(n);
        rhs[n - 1] = 1.0;
        let t = bordered.lu().solve(&rhs)?;
        let norm = t.norm();
        (norm.is_finite() && norm > 0.0).then(|| t / norm)
    }

    /// Newton on `G = 0` and `tangent . (z - z_pred) = 0` from `z_pred`.
    fn correct(
        &self,
        z_pred: &DVector<f64>,
        tangent: &DVector<f64>,
    ) -> Option<(DVector<f64>, Evaluation, usize)> {
        let mut z = z_pred.clone();
        let n = self.dim + 1;
        for iteration in 0..=self.settings.corrector_iterations {
            let ev = self.evaluate(&z).ok()?;
            let arclength = tangent.dot(&(&z - z_pred));
            if ev.residual <= self.settings.shooting.tolerance && arclength.abs() < 1e-9 {
                return Some((z, ev, iteration));
            }
            if iteration == self.settings.corrector_iterations {
                return None;
            }
            let mut a = DMatrix::<f64>::zeros(n, n);
            a.rows_mut(0, n - 1).copy_from(&ev.jacobian);
            a.row_mut(n - 1).copy_from(&tangent.transpose());
            let mut rhs = DVector::<f64>::zeros(n);
            for i in 0..n - 1 {
                rhs[i] = -ev.g[i];
            }
            rhs[n - 1] = -arclength;
            let dz = a.lu().solve(&rhs)?;
            if !dz.iter().all(|v| v.is_finite()) || dz.norm() > 10.0 {
                return None;
            }
            z += dz;
        }
        None
    }

    fn point(&self, solved: &Solved) -> BranchPoint {
        let mult = multipliers(&solved.evaluation_monodromy);
        let y = self.state_of(&solved.z);
        BranchPoint {
            param: self.param_of(&solved.z),
            state: y[..self.dim].to_vec(),
            max_abs_multiplier: spectral_radius(&mult),
            stable: spectral_radius(&mult) < 1.0,
            multipliers: mult,
            residual: solved.residual,
        }
    }

    /// A point on the branch at arclength `s` from `from` (predictor along its tangent).
    fn point_at(&self, from: &Solved, s: f64) -> Option<Solved> {
        let z_pred = &from.z + &from.tangent * s;
        let (z, ev, _) = self.correct(&z_pred, &from.tangent)?;
        let tangent = Self::tangent(&ev.jacobian, &from.tangent)?;
        Some(Solved {
            z,
            tangent,
            evaluation_monodromy: ev.monodromy,
            residual: ev.residual,
        })
    }

    /// Locate a bifurcation of `kind` between `a` and the point at arclength `ds` from it.
    fn locate(&self, a: &Solved, b: &Solved, ds: f64, kind: BifurcationKind) -> Bifurcation {
        let signature = |s: &Solved| Signature::of(&multipliers(&s.evaluation_monodromy));
        let sig_a = signature(a);
        let same_as_a = |s: &Signature| match kind {
            BifurcationKind::Fold => s.real_above_one % 2 == sig_a.real_above_one % 2,
            BifurcationKind::PeriodDoubling => {
                s.real_below_minus_one % 2 == sig_a.real_below_minus_one % 2
            }
            BifurcationKind::NeimarkSacker => s.complex_outside == sig_a.complex_outside,
        };
        let (mut s_lo, mut s_hi) = (0.0, ds);
        let mut hi = b.clone();
        let mut p_lo = self.param_of(&a.z);
        let tolerance = self.settings.location_tolerance;
        for _ in 0..60 {
            let p_hi = self.param_of(&hi.z);
            // Both the parameter and the arclength are bracketed: at a fold the parameter
            // is stationary and says little about where on the branch the fold lies.
            if ((p_hi - p_lo).abs() <= tolerance * self.settings.step && (s_hi - s_lo) <= tolerance)
                || (s_hi - s_lo) <= 1e-9 * ds.abs()
            {
                break;
            }
            let s_mid = 0.5 * (s_lo + s_hi);
            let Some(mid) = self.point_at(a, s_mid) else {
                break;
            };
            if same_as_a(&signature(&mid)) {
                s_lo = s_mid;
                p_lo = self.param_of(&mid.z);
            } else {
                s_hi = s_mid;
                hi = mid;
            }
        }
        let p_hi = self.param_of(&hi.z);
        let point = self.point(&hi);
        let secondary_frequency_hz = (kind == BifurcationKind::NeimarkSacker)
            .then(|| {
                let forcing = crate::simulation::time_scale(&(self.family)(p_hi));
                point
                    .multipliers
                    .iter()
                    .filter(|m| !m.is_real())
                    .min_by(|x, y| (x.abs - 1.0).abs().total_cmp(&(y.abs - 1.0).abs()))
                    .map(|m| m.angle_turns() / (self.period as f64 * forcing))
            })
            .flatten();
        Bifurcation {
            kind,
            param: 0.5 * (p_lo + p_hi),
            param_bracket: (p_hi - p_lo).abs(),
            period: self.period,
            state: point.state,
            multipliers: point.multipliers,
            secondary_frequency_hz,
        }
    }

    fn in_range(&self, p: f64) -> bool {
        let slack = 1e-9 * self.settings.step;
        p >= self.lo - slack && p <= self.hi + slack
    }

    /// Solve at the fixed parameter `p_end` from a state interpolated between `a` and `b`.
    fn end_point(&self, a: &Solved, b: &Solved, p_end: f64) -> Option<Solved> {
        let (pa, pb) = (self.param_of(&a.z), self.param_of(&b.z));
        let w = if (pb - pa).abs() > 0.0 {
            ((p_end - pa) / (pb - pa)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let z_guess = &a.z * (1.0 - w) + &b.z * w;
        let system = (self.family)(p_end);
        let s = &self.settings.shooting;
        let map = StroboscopicMap::new(&system, s.integrator, s.max_step);
        let solve = newton(&map, self.state_of(&z_guess), self.period, s);
        if solve.failure.is_some() {
            return None;
        }
        let z = self.scaled(&solve.state, p_end);
        let ev = self.evaluate(&z).ok()?;
        let tangent = Self::tangent(&ev.jacobian, &b.tangent)?;
        Some(Solved {
            z,
            tangent,
            evaluation_monodromy: ev.monodromy,
            residual: ev.residual,
        })
    }

    /// Follow the branch from `start` until it leaves the range.
    fn trace(&self, start: Solved, towards_hi: bool, ds0: f64) -> Branch {
        let settings = self.settings;
        let mut points = vec![self.point(&start)];
        let mut bifurcations = Vec::new();
        let mut current = start;
        let mut ds = ds0;
        let stop = loop {
            if points.len() >= settings.max_points {
                break Stop::PointLimit;
            }
            let z_pred = &current.z + &current.tangent * ds;
            let corrected = self.correct(&z_pred, &current.tangent);
            // A corrector that lands far from the predictor has likely jumped to another
            // sheet of the branch (across an S-shaped pair of folds): retry shorter.
            let corrected =
                corrected.filter(|(z, _, _)| (z - &z_pred).norm() <= MAX_CORRECTION * ds);
            let Some((z, ev, iterations)) = corrected else {
                ds *= 0.5;
                if ds < settings.min_step_fraction {
                    break Stop::StepTooSmall {
                        param: self.param_of(&current.z),
                    };
                }
                continue;
            };
            let Some(tangent) = Self::tangent(&ev.jacobian, &current.tangent) else {
                ds *= 0.5;
                if ds < settings.min_step_fraction {
                    break Stop::StepTooSmall {
                        param: self.param_of(&current.z),
                    };
                }
                continue;
            };
            if tangent.dot(&current.tangent) < MIN_TANGENT_COSINE && ds > settings.min_step_fraction
            {
                ds *= 0.5;
                continue;
            }
            let mut next = Solved {
                z,
                tangent,
                evaluation_monodromy: ev.monodromy,
                residual: ev.residual,
            };
            let p_next = self.param_of(&next.z);
            let leaving = !self.in_range(p_next);
            if leaving {
                let end = if (p_next > self.hi) == towards_hi {
                    if towards_hi {
                        self.hi
                    } else {
                        self.lo
                    }
                } else if p_next > self.hi {
                    self.hi
                } else {
                    self.lo
                };
                match self.end_point(&current, &next, end) {
                    Some(e) => next = e,
                    None => {
                        break Stop::StepTooSmall {
                            param: self.param_of(&current.z),
                        }
                    }
                }
            }
            let sig_a = Signature::of(&multipliers(&current.evaluation_monodromy));
            let sig_b = Signature::of(&multipliers(&next.evaluation_monodromy));
            let step_length = (&next.z - &current.z).dot(&current.tangent);
            for kind in BifurcationKind::between(&sig_a, &sig_b) {
                bifurcations.push(self.locate(&current, &next, step_length, kind));
            }
            points.push(self.point(&next));
            current = next;
            if leaving {
                let p = self.param_of(&current.z);
                let at_far_end = if towards_hi {
                    (p - self.hi).abs() < 1e-9 * settings.step
                } else {
                    (p - self.lo).abs() < 1e-9 * settings.step
                };
                break if at_far_end {
                    Stop::ReachedEnd
                } else {
                    Stop::LeftRange
                };
            }
            if iterations <= 2 {
                ds = (ds * 1.5).min(1.0);
            } else if iterations >= 5 {
                ds *= 0.5;
            }
        };
        Branch {
            period: self.period,
            points,
            bifurcations,
            stop,
        }
    }
}

/// Continue the period-`k` orbits of `family(p)` from `p = from` (starting Newton at the
/// section state `y0`) to `p = to`, either direction.
pub fn continue_orbits<F, S, const N: usize>(
    family: &F,
    y0: [f64; N],
    k: u64,
    from: f64,
    to: f64,
    settings: &ContinuationSettings,
) -> Result<Branch, ContinuationError>
where
    F: Fn(f64) -> S,
    S: Linearized<N>,
{
    let bad_range = ContinuationError::BadRange {
        from,
        to,
        step: settings.step,
    };
    // The arclength coordinates hold the parameter in units of the step.
    let in_steps = |p: f64| (p / settings.step).is_finite();
    if !(from.is_finite() && to.is_finite() && settings.step.is_finite())
        || settings.step <= 0.0
        || (to - from).abs() <= 0.0
        || !(in_steps(from) && in_steps(to) && in_steps(to - from))
    {
        return Err(bad_range);
    }
    let k = k.max(1);
    let system = family(from);
    let map = StroboscopicMap::new(
        &system,
        settings.shooting.integrator,
        settings.shooting.max_step,
    );
    let dim = map.dim();
    let solve = newton(&map, y0, k, &settings.shooting);
    if let Some(failure) = solve.failure {
        return Err(ContinuationError::StartNotConverged {
            residual: solve.residual,
            failure,
        });
    }
    let y_scale = solve.state[..dim]
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(1e-9);
    let problem = Problem {
        family,
        settings,
        period: k,
        dim,
        y_scale,
        lo: from.min(to),
        hi: from.max(to),
    };
    let z0 = problem.scaled(&solve.state, from);
    let ev = problem
        .evaluate(&z0)
        .map_err(|_| ContinuationError::StartNotConverged {
            residual: solve.residual,
            failure: Failure::Diverged,
        })?;
    let mut reference = DVector::<f64>::zeros(dim + 1);
    reference[dim] = (to - from).signum();
    let tangent = Problem::<F, N>::tangent(&ev.jacobian, &reference).ok_or(
        ContinuationError::StartNotConverged {
            residual: solve.residual,
            failure: Failure::SingularJacobian,
        },
    )?;
    let start = Solved {
        z: z0,
        tangent,
        evaluation_monodromy: ev.monodromy,
        residual: ev.residual,
    };
    Ok(problem.trace(start, to > from, 0.5))
}

/// Switch at a period doubling of `branch_period` onto the branch of period
/// `2 * branch_period` that it creates, and continue that branch within `[from, to]`.
///
/// The new branch leaves the located point along the eigenvector of the multiplier `-1`
/// (the null vector of `M + I`); the first point is corrected onto it at a scaled
/// distance of 0.05 of the old orbit's size (halved until the corrector converges), and
/// the branch is then followed away from the old one.
pub fn switch_at_period_doubling<F, S, const N: usize>(
    family: &F,
    bifurcation: &Bifurcation,
    from: f64,
    to: f64,
    settings: &ContinuationSettings,
) -> Option<Branch>
where
    F: Fn(f64) -> S,
    S: Linearized<N>,
{
    if bifurcation.kind != BifurcationKind::PeriodDoubling {
        return None;
    }
    let dim = bifurcation.state.len();
    let mut y = [0.0; N];
    y[..dim].copy_from_slice(&bifurcation.state);
    let p = bifurcation.param;
    let system = family(p);
    let s = &settings.shooting;
    let map = StroboscopicMap::new(&system, s.integrator, s.max_step);
    let (_, monodromy) = map.advance_linearized(&y, bifurcation.period).ok()?;
    let plus_identity = monodromy + DMatrix::<f64>::identity(dim, dim);
    let svd = plus_identity.svd(false, true);
    let v_t = svd.v_t?;
    let smallest = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?
        .0;
    let direction: Vec<f64> = v_t.row(smallest).iter().copied().collect();
    let y_scale = y[..dim]
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(1e-9);
    let problem = Problem {
        family,
        settings,
        period: 2 * bifurcation.period,
        dim,
        y_scale,
        lo: from.min(to),
        hi: from.max(to),
    };
    let z_star = problem.scaled(&y, p);
    let mut t = DVector::<f64>::zeros(dim + 1);
    for i in 0..dim {
        t[i] = direction[i];
    }
    let t = &t / t.norm();
    let star = Solved {
        z: z_star,
        tangent: t,
        evaluation_monodromy: DMatrix::zeros(dim, dim),
        residual: 0.0,
    };
    let mut ds = 0.05;
    while ds >= settings.min_step_fraction {
        if let Some(first) = problem.point_at(&star, ds) {
            // Orient the continuation away from the old branch: along the growth of the
            // component on the eigenvector.
            let p_first = problem.param_of(&first.z);
            let towards_hi = p_first >= p;
            return Some(problem.trace(first, towards_hi, 0.5));
        }
        ds *= 0.5;
    }
    None
}

//! Periodic orbits by Newton shooting on the `k`-th iterate of the stroboscopic map.
//!
//! # Method
//! A period-`k` orbit is a zero of `F(y) = P^k(y) - y`. Each Newton step solves
//! `(M - I) dy = -F(y)` with the monodromy matrix `M = dP^k/dy` of
//! [`StroboscopicMap::advance_linearized`], then backtracks: the step is halved until the
//! residual decreases (Armijo condition on `|F|_2`), down to [`ShootingSettings::min_damping`].
//!
//! # Residual and convergence
//! The residual is `max_i |P^k(y)_i - y_i|` over the active components, in state units. The
//! solve has converged when it is at most [`ShootingSettings::tolerance`].
//!
//! # Minimal period
//! A converged fixed point of `P^k` may be a fixed point of `P^d` for a divisor `d` of `k`.
//! Every proper divisor is tried in increasing order: when `|P^d(y) - y|` is at most
//! [`ShootingSettings::repeat_tolerance`], the orbit is solved again at period `d` and
//! reported with that (minimal) period.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::floquet::{leading_complex_pair, multipliers, spectral_radius, Multiplier};
use super::map::{max_difference, StroboscopicMap};
use crate::error::IntegrationError;
use crate::integrate::Integrator;
use crate::system::Linearized;

/// Settings of a shooting solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShootingSettings {
    /// Integration method.
    pub integrator: Integrator,
    /// Largest step (s).
    pub max_step: f64,
    /// Newton iterations allowed.
    pub max_iterations: usize,
    /// Residual (state units, max-norm) at which the solve has converged.
    pub tolerance: f64,
    /// Smallest fraction of a Newton step tried by the backtracking.
    pub min_damping: f64,
    /// Largest `|P^d(y) - y|` (state units) for which a divisor `d` of the period is the
    /// orbit's period.
    pub repeat_tolerance: f64,
}

impl Default for ShootingSettings {
    fn default() -> Self {
        ShootingSettings {
            integrator: Integrator::default(),
            max_step: f64::INFINITY,
            max_iterations: 40,
            tolerance: 1e-9,
            min_damping: 1.0 / 1024.0,
            repeat_tolerance: 1e-6,
        }
    }
}

/// Why a solve stopped without converging.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Failure {
    /// The iteration limit was reached.
    IterationLimit,
    /// No damped step decreased the residual.
    NoDescent,
    /// `M - I` is singular (a multiplier equals 1).
    SingularJacobian,
    /// The integration diverged from the current iterate.
    Diverged,
}

/// The outcome of a shooting solve: a periodic orbit when converged, with its multipliers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeriodicOrbit {
    /// Whether the residual reached the tolerance.
    pub converged: bool,
    /// Why not, when not converged.
    pub failure: Option<Failure>,
    /// The orbit's period in forcing periods (the minimal one when converged).
    pub period: u64,
    /// The period asked for.
    pub requested_period: u64,
    /// Forcing period `T` (s).
    pub forcing_period: f64,
    /// The section state at forcing phase 0 (active components).
    pub state: Vec<f64>,
    /// `max_i |P^k(y)_i - y_i|` at `state` (state units).
    pub residual: f64,
    /// Newton iterations done.
    pub iterations: usize,
    /// Floquet multipliers of `P^period` at `state`, sorted by decreasing modulus.
    pub multipliers: Vec<Multiplier>,
    /// Whether every multiplier lies inside the unit circle.
    pub stable: bool,
    /// Angle of the leading complex pair, turns per iterate of `P^period`, when there is one.
    pub complex_pair_angle_turns: Option<f64>,
    /// The frequency that pair implies, `angle / (period T)` (Hz).
    pub secondary_frequency_hz: Option<f64>,
}

impl PeriodicOrbit {
    /// Largest multiplier modulus.
    pub fn max_abs_multiplier(&self) -> f64 {
        spectral_radius(&self.multipliers)
    }

    /// The section state as a full-length array (zeros beyond the active components).
    pub fn state_array<const N: usize>(&self) -> [f64; N] {
        let mut y = [0.0; N];
        y[..self.state.len()].copy_from_slice(&self.state);
        y
    }
}

/// The result of one Newton solve of `P^k(y) = y`, before any period reduction.
pub(crate) struct Solve<const N: usize> {
    pub state: [f64; N],
    pub residual: f64,
    pub iterations: usize,
    pub monodromy: DMatrix<f64>,
    pub failure: Option<Failure>,
}

/// Newton with backtracking on `P^k(y) - y`.
pub(crate) fn newton<S: Linearized<N>, const N: usize>(
    map: &StroboscopicMap<S>,
    y0: [f64; N],
    k: u64,
    settings: &ShootingSettings,
) -> Solve<N> {
    let dim = map.dim();
    let residual_of = |y: &[f64; N]| -> Result<([f64; N], f64), IntegrationError> {
        let p = map.advance(y, k)?;
        Ok((p, max_difference(&p, y, dim)))
    };
    let two_norm = |p: &[f64; N], y: &[f64; N]| -> f64 {
        (0..dim).map(|i| (p[i] - y[i]).powi(2)).sum::<f64>().sqrt()
    };
    let mut y = y0;
    let fail = |y: [f64; N], residual, iterations, monodromy, failure| Solve {
        state: y,
        residual,
        iterations,
        monodromy,
        failure: Some(failure),
    };
    let (mut p, mut monodromy) = match map.advance_linearized(&y, k) {
        Ok(r) => r,
        Err(_) => {
            return fail(
                y,
                f64::INFINITY,
                0,
                DMatrix::zeros(dim, dim),
                Failure::Diverged,
            )
        }
    };
    let mut residual = max_difference(&p, &y, dim);
    for iteration in 0..=settings.max_iterations {
        if residual <= settings.tolerance {
            return Solve {
                state: y,
                residual,
                iterations: iteration,
                monodromy,
                failure: None,
            };
        }
        if iteration == settings.max_iterations {
            break;
        }
        let jacobian = &monodromy - DMatrix::<f64>::identity(dim, dim);
        let rhs = DVector::from_iterator(dim, (0..dim).map(|i| y[i] - p[i]));
        let Some(step) = jacobian.lu().solve(&rhs) else {
            return fail(y, residual, iteration, monodromy, Failure::SingularJacobian);
        };
        if step.iter().any(|s| !s.is_finite()) {
            return fail(y, residual, iteration, monodromy, Failure::SingularJacobian);
        }
        let merit = two_norm(&p, &y);
        let mut damping = 1.0;
        let accepted = loop {
            let mut trial = y;
            for i in 0..dim {
                trial[i] += damping * step[i];
            }
            if let Ok((p_trial, _)) = residual_of(&trial) {
                if two_norm(&p_trial, &trial) <= (1.0 - 1e-4 * damping) * merit {
                    break Some(trial);
                }
            }
            damping *= 0.5;
            if damping < settings.min_damping {
                break None;
            }
        };
        let Some(next) = accepted else {
            return fail(y, residual, iteration, monodromy, Failure::NoDescent);
        };
        y = next;
        match map.advance_linearized(&y, k) {
            Ok((p_new, m_new)) => {
                p = p_new;
                monodromy = m_new;
            }
            Err(_) => return fail(y, residual, iteration + 1, monodromy, Failure::Diverged),
        }
        residual = max_difference(&p, &y, dim);
    }
    fail(
        y,
        residual,
        settings.max_iterations,
        monodromy,
        Failure::IterationLimit,
    )
}

/// Assemble the reported orbit from a solve.
pub(crate) fn orbit_from_solve<const N: usize>(
    solve: &Solve<N>,
    period: u64,
    requested_period: u64,
    forcing_period: f64,
    dim: usize,
) -> PeriodicOrbit {
    let multipliers = multipliers(&solve.monodromy);
    let stable = spectral_radius(&multipliers) < 1.0;
    let angle = leading_complex_pair(&multipliers).map(|m| m.angle_turns());
    PeriodicOrbit {
        converged: solve.failure.is_none(),
        failure: solve.failure,
        period,
        requested_period,
        forcing_period,
        state: solve.state[..dim].to_vec(),
        residual: solve.residual,
        iterations: solve.iterations,
        stable: stable && solve.failure.is_none(),
        complex_pair_angle_turns: angle,
        secondary_frequency_hz: angle.map(|a| a / (period as f64 * forcing_period)),
        multipliers,
    }
}

/// The period-`k` orbit of `system` nearest (in Newton's sense) to the section state `y0`,
/// with its minimal period and Floquet multipliers. `k` must be at least 1.
pub fn find_periodic_orbit<S: Linearized<N>, const N: usize>(
    system: &S,
    y0: [f64; N],
    k: u64,
    settings: &ShootingSettings,
) -> PeriodicOrbit {
    let k = k.max(1);
    let map = StroboscopicMap::new(system, settings.integrator, settings.max_step);
    let dim = map.dim();
    let solve = newton(&map, y0, k, settings);
    if solve.failure.is_none() {
        if let Some(d) = minimal_period(&map, &solve.state, k, settings) {
            let reduced = newton(&map, solve.state, d, settings);
            if reduced.failure.is_none() {
                return orbit_from_solve(&reduced, d, k, map.period(), dim);
            }
        }
    }
    orbit_from_solve(&solve, k, k, map.period(), dim)
}

/// The smallest proper divisor `d` of `k` with `|P^d(y) - y| <= repeat_tolerance`.
fn minimal_period<S: Linearized<N>, const N: usize>(
    map: &StroboscopicMap<S>,
    y: &[f64; N],
    k: u64,
    settings: &ShootingSettings,
) -> Option<u64> {
    (1..k).filter(|d| k.is_multiple_of(*d)).find(|&d| {
        map.advance(y, d)
            .map(|p| max_difference(&p, y, map.dim()) <= settings.repeat_tolerance)
            .unwrap_or(false)
    })
}

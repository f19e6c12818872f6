//! The stroboscopic map `P`: a state at forcing phase 0 advanced by whole forcing periods,
//! and its linearisation, the monodromy matrix.
//!
//! # Conventions
//! - States are sampled at `t = n T` (forcing phase 0); `P^k` advances by `k` periods.
//! - The monodromy matrix `M = dP^k/dy` acts on the first [`System::dim`] components only
//!   (`dim x dim`). It is the product of the one-period tangent flows, each integrated from
//!   the identity by the variational system (the system's own Jacobian-vector products, dual
//!   numbers for the vehicle), so a fixed-step integrator gives the exact derivative of its
//!   own discrete map and Newton converges quadratically on it.
//! - Products are formed period by period, so a strongly unstable orbit never carries
//!   tangent vectors beyond the divergence bound.

use nalgebra::DMatrix;

use crate::error::IntegrationError;
use crate::integrate::{integrate, Integrator, Stepper};
use crate::simulation::time_scale;
use crate::state::{State, TangentState};
use crate::system::{Linearized, System, Variational};

/// Tangent vectors carried by one integration pass (columns of the monodromy per pass).
const COLUMNS_PER_PASS: usize = 8;

/// The stroboscopic map of a forced system with the integrator that advances it.
#[derive(Debug, Clone, Copy)]
pub struct StroboscopicMap<'a, S> {
    /// The system.
    pub system: &'a S,
    /// Integration method.
    pub integrator: Integrator,
    /// Largest step (s), `f64::INFINITY` for none.
    pub max_step: f64,
}

impl<'a, S: System> StroboscopicMap<'a, S> {
    /// The map of `system` advanced by `integrator`.
    pub fn new(system: &'a S, integrator: Integrator, max_step: f64) -> Self {
        StroboscopicMap {
            system,
            integrator,
            max_step,
        }
    }

    /// Forcing period `T` (s), 1 for an autonomous system.
    pub fn period(&self) -> f64 {
        time_scale(self.system)
    }

    /// Active components.
    pub fn dim(&self) -> usize {
        self.system.dim()
    }

    /// `P^k(y)`.
    pub fn advance<const N: usize>(
        &self,
        y: &[f64; N],
        periods: u64,
    ) -> Result<[f64; N], IntegrationError>
    where
        S: Linearized<N>,
    {
        let period = self.period();
        let mut stepper = self.integrator.stepper(0.0, *y, period, self.max_step);
        integrate(self.system, &mut stepper, periods as f64 * period, &mut ())?;
        Ok(*Stepper::<S>::y(&stepper))
    }

    /// `P^k(y)` and the monodromy matrix `dP^k/dy` (`dim x dim`).
    pub fn advance_linearized<const N: usize>(
        &self,
        y: &[f64; N],
        periods: u64,
    ) -> Result<([f64; N], DMatrix<f64>), IntegrationError>
    where
        S: Linearized<N>,
    {
        let dim = self.dim();
        let period = self.period();
        let mut monodromy = DMatrix::<f64>::identity(dim, dim);
        let mut base = *y;
        let mut one_period = DMatrix::<f64>::zeros(dim, dim);
        for n in 0..periods {
            let t0 = n as f64 * period;
            let mut next = base;
            for first in (0..dim).step_by(COLUMNS_PER_PASS) {
                let columns = COLUMNS_PER_PASS.min(dim - first);
                let wrapper =
                    Variational::<S, N, { COLUMNS_PER_PASS + 1 }>::new(self.system, columns);
                let mut x = TangentState::<N, { COLUMNS_PER_PASS + 1 }>::zero();
                x.0[0] = base;
                for c in 0..columns {
                    x.0[c + 1][first + c] = 1.0;
                }
                let mut stepper = self.integrator.stepper(t0, x, period, self.max_step);
                integrate(&wrapper, &mut stepper, t0 + period, &mut ())?;
                let end = Stepper::<Variational<S, N, { COLUMNS_PER_PASS + 1 }>>::y(&stepper);
                if first == 0 {
                    next = end.0[0];
                }
                for c in 0..columns {
                    for r in 0..dim {
                        one_period[(r, first + c)] = end.0[c + 1][r];
                    }
                }
            }
            monodromy = &one_period * &monodromy;
            base = next;
        }
        Ok((base, monodromy))
    }
}

/// Largest absolute component of the first `dim` components of `a - b`.
pub(crate) fn max_difference<const N: usize>(a: &[f64; N], b: &[f64; N], dim: usize) -> f64 {
    a.iter()
        .zip(b)
        .take(dim)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

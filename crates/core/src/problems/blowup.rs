//! A system that reaches infinity in finite time, for divergence handling.

use crate::system::{Linearized, System};

/// `y_i' = y_i^2` for both components of a two-dimensional state.
///
/// Known answer: `y_i(t) = y_i(0) / (1 - y_i(0) t)`, which blows up at `t = 1 / y_i(0)` for
/// `y_i(0) > 0` ([`Blowup::exact`], [`Blowup::blowup_time`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Blowup;

impl Blowup {
    /// The exact state at time `t` (s) of the solution that starts from `y0` at time 0, valid
    /// before the blow-up time.
    pub fn exact(&self, t: f64, y0: &[f64; 2]) -> [f64; 2] {
        [y0[0] / (1.0 - y0[0] * t), y0[1] / (1.0 - y0[1] * t)]
    }

    /// The first time (s) at which a component of the solution from `y0` becomes infinite,
    /// `1 / max(y0)`; infinite when no component is positive.
    pub fn blowup_time(&self, y0: &[f64; 2]) -> f64 {
        let m = y0[0].max(y0[1]);
        if m > 0.0 {
            1.0 / m
        } else {
            f64::INFINITY
        }
    }
}

impl System for Blowup {
    const WIDE_INSTRUCTIONS: bool = false;
    type State = [f64; 2];

    #[inline]
    fn rhs(&self, _t: f64, y: &[f64; 2]) -> [f64; 2] {
        [y[0] * y[0], y[1] * y[1]]
    }
}

impl Linearized<2> for Blowup {
    #[inline]
    fn jvp(&self, _t: f64, y: &[f64; 2], v: &[f64; 2]) -> [f64; 2] {
        [2.0 * y[0] * v[0], 2.0 * y[1] * v[1]]
    }
}

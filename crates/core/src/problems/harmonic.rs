//! The undamped harmonic oscillator, the reference problem with a closed-form solution.

use crate::system::{Linearized, System};

/// `x'' + omega^2 x = 0`, state `[x, v]` with `v = x'`.
///
/// Known answers: the solution is
/// `x(t) = x0 cos(omega t) + (v0 / omega) sin(omega t)`,
/// `v(t) = -x0 omega sin(omega t) + v0 cos(omega t)` ([`HarmonicOscillator::exact`]); the
/// energy `(v^2 + omega^2 x^2) / 2` is conserved; the period is `2 pi / omega`; both Lyapunov
/// exponents are 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicOscillator {
    /// Angular frequency (rad/s), positive.
    pub omega: f64,
}

impl HarmonicOscillator {
    /// The exact state at time `t` (s) of the solution that starts from `y0` at time 0.
    pub fn exact(&self, t: f64, y0: &[f64; 2]) -> [f64; 2] {
        let w = self.omega;
        let (s, c) = (w * t).sin_cos();
        [y0[0] * c + y0[1] / w * s, -y0[0] * w * s + y0[1] * c]
    }

    /// The conserved energy per unit mass, `(v^2 + omega^2 x^2) / 2`.
    pub fn energy(&self, y: &[f64; 2]) -> f64 {
        0.5 * (y[1] * y[1] + self.omega * self.omega * y[0] * y[0])
    }
}

impl System for HarmonicOscillator {
    const WIDE_INSTRUCTIONS: bool = false;
    type State = [f64; 2];

    #[inline]
    fn rhs(&self, _t: f64, y: &[f64; 2]) -> [f64; 2] {
        [y[1], -self.omega * self.omega * y[0]]
    }
}

impl Linearized<2> for HarmonicOscillator {
    #[inline]
    fn jvp(&self, _t: f64, _y: &[f64; 2], v: &[f64; 2]) -> [f64; 2] {
        [v[1], -self.omega * self.omega * v[0]]
    }
}

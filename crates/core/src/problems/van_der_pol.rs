//! The forced van der Pol oscillator: a self-excited limit cycle driven off resonance, whose
//! attractor is a torus with a zero maximal exponent.

use std::f64::consts::PI;

use crate::system::{Linearized, System};

/// `x'' - mu (1 - x^2) x' + x = force cos(omega t)`, state `[x, v]` with `v = x'`.
///
/// The forcing period is `2 pi / omega`.
///
/// # Known answers
/// For small `mu` the free oscillator has a limit cycle of amplitude 2 and angular frequency
/// `1 - mu^2 / 16 + O(mu^4)`. A weak forcing far from the low-order resonances (outside the
/// Arnold tongues) leaves the self-oscillation's phase free: the attractor is a
/// two-frequency torus, the maximal Lyapunov exponent is 0 (the phase of the
/// self-oscillation is neutral) and the stroboscopic section is a closed curve around which
/// the points turn by about `(1 - mu^2 / 16) / omega` of a turn per forcing period
/// ([`ForcedVanDerPol::free_rotation_number`]), shifted slightly by the forcing.
/// [`ForcedVanDerPol::off_resonance`] is such a case: `mu = 0.2`, `force = 0.1`,
/// `omega` the golden ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcedVanDerPol {
    /// Strength of the nonlinear damping (1/s).
    pub mu: f64,
    /// Forcing amplitude.
    pub force: f64,
    /// Forcing angular frequency (rad/s).
    pub omega: f64,
}

impl ForcedVanDerPol {
    /// `mu = 0.2`, `force = 0.1`, `omega = (1 + sqrt 5) / 2`.
    pub fn off_resonance() -> Self {
        ForcedVanDerPol {
            mu: 0.2,
            force: 0.1,
            omega: super::GOLDEN_RATIO,
        }
    }

    /// Turns of the free limit cycle per forcing period, `(1 - mu^2 / 16) / omega`, mod 1.
    pub fn free_rotation_number(&self) -> f64 {
        ((1.0 - self.mu * self.mu / 16.0) / self.omega).fract()
    }
}

impl System for ForcedVanDerPol {
    const WIDE_INSTRUCTIONS: bool = false;
    type State = [f64; 2];

    #[inline]
    fn rhs(&self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        let [x, v] = *y;
        [
            v,
            self.force * (self.omega * t).cos() + self.mu * (1.0 - x * x) * v - x,
        ]
    }

    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * PI / self.omega)
    }
}

impl Linearized<2> for ForcedVanDerPol {
    #[inline]
    fn jvp(&self, _t: f64, y: &[f64; 2], v: &[f64; 2]) -> [f64; 2] {
        let [x, u] = *y;
        [
            v[1],
            (-1.0 - 2.0 * self.mu * x * u) * v[0] + self.mu * (1.0 - x * x) * v[1],
        ]
    }
}

//! A quasi-periodic flow: a damped linear oscillator forced at two incommensurate frequencies.

use std::f64::consts::PI;

use super::forced_linear::{damped_free_response, ForcedLinearOscillator};
use crate::system::{Linearized, System};

/// The golden ratio `(1 + sqrt 5) / 2`, the "most irrational" frequency ratio.
pub const GOLDEN_RATIO: f64 = 1.618_033_988_749_895;

/// `x'' + 2 zeta omega_n x' + omega_n^2 x = force1 cos(omega t) + force2 cos(ratio omega t)`,
/// state `[x, v]` with `v = x'`.
///
/// The forcing period is that of the first forcing, `T = 2 pi / omega`; with an irrational
/// `ratio` the response is quasi-periodic with two frequencies.
///
/// # Known answers
/// - The steady state is the sum of the two linear responses
///   ([`Torus::steady_state`]); at the section times `t_n = n T` the first is the same point
///   and the second has phase `theta_n = 2 pi ratio n`, so the stroboscopic section is the
///   closed curve (an ellipse) [`Torus::section_curve`]`(theta)`, filled densely.
/// - The section points turn around that curve by `ratio mod 1` of a turn per forcing
///   period: the rotation number is `ratio - floor(ratio)` ([`Torus::rotation_number`]),
///   `0.618 034` for the golden ratio.
/// - Both Lyapunov exponents of the underdamped oscillator are `-zeta omega_n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Torus {
    /// Damping ratio (dimensionless), `0 <= zeta < 1` for [`Torus::exact`].
    pub zeta: f64,
    /// Undamped natural angular frequency (rad/s).
    pub omega_n: f64,
    /// Angular frequency of the first forcing (rad/s).
    pub omega: f64,
    /// Ratio of the second forcing frequency to the first.
    pub ratio: f64,
    /// Amplitude of the first forcing (per unit mass).
    pub force1: f64,
    /// Amplitude of the second forcing (per unit mass).
    pub force2: f64,
}

impl Default for Torus {
    /// `zeta = 0.1`, `omega_n = 1`, `omega = 1`, `ratio` the golden ratio, unit forces.
    fn default() -> Self {
        Torus {
            zeta: 0.1,
            omega_n: 1.0,
            omega: 1.0,
            ratio: GOLDEN_RATIO,
            force1: 1.0,
            force2: 1.0,
        }
    }
}

impl Torus {
    /// The two single-frequency oscillators whose responses add up to this one's.
    pub fn components(&self) -> [ForcedLinearOscillator; 2] {
        [
            ForcedLinearOscillator {
                zeta: self.zeta,
                omega_n: self.omega_n,
                force: self.force1,
                omega: self.omega,
            },
            ForcedLinearOscillator {
                zeta: self.zeta,
                omega_n: self.omega_n,
                force: self.force2,
                omega: self.ratio * self.omega,
            },
        ]
    }

    /// The steady-state (quasi-periodic) solution `[x(t), x'(t)]`.
    pub fn steady_state(&self, t: f64) -> [f64; 2] {
        let [a, b] = self.components();
        let (p, q) = (a.steady_state(t), b.steady_state(t));
        [p[0] + q[0], p[1] + q[1]]
    }

    /// The point of the stroboscopic section of the steady state where the second forcing
    /// has phase `theta` (rad): `steady_state(0)` of the first component plus the second
    /// component at `t = theta / (ratio omega)`.
    pub fn section_curve(&self, theta: f64) -> [f64; 2] {
        let [a, b] = self.components();
        let p = a.steady_state(0.0);
        let q = b.steady_state(theta / b.omega);
        [p[0] + q[0], p[1] + q[1]]
    }

    /// Rotation number of the section (turns per forcing period), `ratio mod 1`.
    pub fn rotation_number(&self) -> f64 {
        self.ratio - self.ratio.floor()
    }

    /// Both Lyapunov exponents (1/s) of the underdamped oscillator, `-zeta omega_n`.
    pub fn lyapunov_exponent(&self) -> f64 {
        -self.zeta * self.omega_n
    }

    /// The exact state at time `t` (s) of the solution that starts from `y0` at time 0
    /// (underdamped case).
    pub fn exact(&self, t: f64, y0: &[f64; 2]) -> [f64; 2] {
        let p0 = self.steady_state(0.0);
        let p = self.steady_state(t);
        let h = damped_free_response(self.zeta, self.omega_n, t, [y0[0] - p0[0], y0[1] - p0[1]]);
        [p[0] + h[0], p[1] + h[1]]
    }
}

impl System for Torus {
    const WIDE_INSTRUCTIONS: bool = false;
    type State = [f64; 2];

    #[inline]
    fn rhs(&self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        let [x, v] = *y;
        let forcing = self.force1 * (self.omega * t).cos()
            + self.force2 * (self.ratio * self.omega * t).cos();
        [
            v,
            forcing - 2.0 * self.zeta * self.omega_n * v - self.omega_n * self.omega_n * x,
        ]
    }

    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * PI / self.omega)
    }
}

impl Linearized<2> for Torus {
    #[inline]
    fn jvp(&self, _t: f64, _y: &[f64; 2], v: &[f64; 2]) -> [f64; 2] {
        [
            v[1],
            -self.omega_n * self.omega_n * v[0] - 2.0 * self.zeta * self.omega_n * v[1],
        ]
    }
}

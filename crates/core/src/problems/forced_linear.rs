//! The harmonically forced, damped linear oscillator: exact transient and steady state.

use std::f64::consts::PI;

use crate::system::{Linearized, System};

/// `x'' + 2 zeta omega_n x' + omega_n^2 x = force cos(omega t)`, state `[x, v]`, `v = x'`.
///
/// The forcing period is `2 pi / omega`.
///
/// # Known answers
/// - Steady state `x_p(t) = X cos(omega t - phi)` with amplitude
///   `X = force / sqrt((omega_n^2 - omega^2)^2 + (2 zeta omega_n omega)^2)` and phase lag
///   `phi = atan2(2 zeta omega_n omega, omega_n^2 - omega^2)` in `[0, pi]`
///   ([`ForcedLinearOscillator::steady_state_amplitude`],
///   [`ForcedLinearOscillator::steady_state_phase`]). The stroboscopic section of the steady
///   state is a single point: period 1.
/// - For `0 < zeta < 1` (underdamped) the transient decays as `exp(-zeta omega_n t)` and
///   oscillates at `omega_d = omega_n sqrt(1 - zeta^2)`; the full solution is
///   [`ForcedLinearOscillator::exact`]. Both Lyapunov exponents equal `-zeta omega_n`
///   ([`ForcedLinearOscillator::lyapunov_exponent`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcedLinearOscillator {
    /// Damping ratio (dimensionless).
    pub zeta: f64,
    /// Undamped natural angular frequency (rad/s).
    pub omega_n: f64,
    /// Forcing amplitude (per unit mass).
    pub force: f64,
    /// Forcing angular frequency (rad/s).
    pub omega: f64,
}

impl ForcedLinearOscillator {
    /// Steady-state amplitude `X`.
    pub fn steady_state_amplitude(&self) -> f64 {
        let k = self.omega_n * self.omega_n - self.omega * self.omega;
        let c = 2.0 * self.zeta * self.omega_n * self.omega;
        self.force / k.hypot(c)
    }

    /// Steady-state phase lag `phi` (rad) of the displacement behind the force.
    pub fn steady_state_phase(&self) -> f64 {
        let k = self.omega_n * self.omega_n - self.omega * self.omega;
        let c = 2.0 * self.zeta * self.omega_n * self.omega;
        c.atan2(k)
    }

    /// The steady-state (particular) solution `[x_p(t), x_p'(t)]`.
    pub fn steady_state(&self, t: f64) -> [f64; 2] {
        let x = self.steady_state_amplitude();
        let (s, c) = (self.omega * t - self.steady_state_phase()).sin_cos();
        [x * c, -x * self.omega * s]
    }

    /// Both Lyapunov exponents (1/s) of the underdamped oscillator, `-zeta omega_n`.
    pub fn lyapunov_exponent(&self) -> f64 {
        -self.zeta * self.omega_n
    }

    /// The exact state at time `t` (s) of the solution that starts from `y0` at time 0
    /// (underdamped case, `0 <= zeta < 1`).
    pub fn exact(&self, t: f64, y0: &[f64; 2]) -> [f64; 2] {
        let p0 = self.steady_state(0.0);
        let p = self.steady_state(t);
        let h = damped_free_response(self.zeta, self.omega_n, t, [y0[0] - p0[0], y0[1] - p0[1]]);
        [p[0] + h[0], p[1] + h[1]]
    }
}

/// Free response at time `t` of `x'' + 2 zeta omega_n x' + omega_n^2 x = 0` from `h0`
/// (underdamped).
pub(crate) fn damped_free_response(zeta: f64, omega_n: f64, t: f64, h0: [f64; 2]) -> [f64; 2] {
    let sigma = zeta * omega_n;
    let wd = omega_n * (1.0 - zeta * zeta).sqrt();
    let a = h0[0];
    let b = (h0[1] + sigma * a) / wd;
    let (s, c) = (wd * t).sin_cos();
    let e = (-sigma * t).exp();
    [
        e * (a * c + b * s),
        e * ((b * wd - sigma * a) * c - (a * wd + sigma * b) * s),
    ]
}

impl System for ForcedLinearOscillator {
    const WIDE_INSTRUCTIONS: bool = false;
    type State = [f64; 2];

    #[inline]
    fn rhs(&self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        let [x, v] = *y;
        [
            v,
            self.force * (self.omega * t).cos()
                - 2.0 * self.zeta * self.omega_n * v
                - self.omega_n * self.omega_n * x,
        ]
    }

    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * PI / self.omega)
    }
}

impl Linearized<2> for ForcedLinearOscillator {
    #[inline]
    fn jvp(&self, _t: f64, _y: &[f64; 2], v: &[f64; 2]) -> [f64; 2] {
        [
            v[1],
            -self.omega_n * self.omega_n * v[0] - 2.0 * self.zeta * self.omega_n * v[1],
        ]
    }
}

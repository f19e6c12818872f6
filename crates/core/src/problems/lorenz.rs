//! The Lorenz system, the reference chaotic flow with published Lyapunov exponents.

use crate::system::{Linearized, System};

/// `x' = sigma (y - x)`, `y' = x (rho - z) - y`, `z' = x y - beta z`, state `[x, y, z]`.
///
/// Known answers for the classical parameters (`sigma = 10`, `rho = 28`, `beta = 8/3`, the
/// [`Default`]): the Lyapunov exponents are `0.9056, 0, -14.5723` per second
/// ([`Lorenz::PUBLISHED_EXPONENTS`]; J. C. Sprott, *Chaos and Time-Series Analysis*, Oxford
/// University Press 2003, table of exponents of common flows). Their sum is exactly the
/// constant divergence `-(sigma + 1 + beta) = -13.6667`, whatever the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lorenz {
    /// Prandtl number.
    pub sigma: f64,
    /// Rayleigh number.
    pub rho: f64,
    /// Geometric factor.
    pub beta: f64,
}

impl Lorenz {
    /// Published Lyapunov exponents (1/s) of the classical parameters, largest first.
    pub const PUBLISHED_EXPONENTS: [f64; 3] = [0.9056, 0.0, -14.5723];

    /// Divergence of the flow, `-(sigma + 1 + beta)` (1/s): the sum of the exponents.
    pub fn divergence(&self) -> f64 {
        -(self.sigma + 1.0 + self.beta)
    }
}

impl Default for Lorenz {
    fn default() -> Self {
        Lorenz {
            sigma: 10.0,
            rho: 28.0,
            beta: 8.0 / 3.0,
        }
    }
}

impl System for Lorenz {
    const WIDE_INSTRUCTIONS: bool = false;
    type State = [f64; 3];

    #[inline]
    fn rhs(&self, _t: f64, s: &[f64; 3]) -> [f64; 3] {
        let [x, y, z] = *s;
        [
            self.sigma * (y - x),
            x * (self.rho - z) - y,
            x * y - self.beta * z,
        ]
    }
}

impl Linearized<3> for Lorenz {
    #[inline]
    fn jvp(&self, _t: f64, s: &[f64; 3], v: &[f64; 3]) -> [f64; 3] {
        let [x, y, z] = *s;
        [
            self.sigma * (v[1] - v[0]),
            (self.rho - z) * v[0] - v[1] - x * v[2],
            y * v[0] + x * v[1] - self.beta * v[2],
        ]
    }
}

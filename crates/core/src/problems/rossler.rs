//! The Rossler system, a chaotic flow with a small positive Lyapunov exponent.

use crate::system::{Linearized, System};

/// `x' = -y - z`, `y' = x + a y`, `z' = b + z (x - c)`, state `[x, y, z]`.
///
/// Known answers for `a = 0.2`, `b = 0.2`, `c = 5.7` (the [`Default`]): the Lyapunov exponents
/// are `0.0714, 0, -5.3943` per second ([`Rossler::PUBLISHED_EXPONENTS`]; J. C. Sprott,
/// *Chaos and Time-Series Analysis*, Oxford University Press 2003). The divergence is
/// `a + x - c`, so the exponents sum to `a - c + <x>` with `<x>` the time average of `x` on
/// the attractor; integrating 2e4 s gives `<x> = 0.177`, a sum of `-5.323`, consistent with
/// the published `0.0714 - 5.3943 = -5.3229`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rossler {
    /// Coefficient `a`.
    pub a: f64,
    /// Coefficient `b`.
    pub b: f64,
    /// Coefficient `c`.
    pub c: f64,
}

impl Rossler {
    /// Published Lyapunov exponents (1/s) of the default parameters, largest first.
    pub const PUBLISHED_EXPONENTS: [f64; 3] = [0.0714, 0.0, -5.3943];
}

impl Default for Rossler {
    fn default() -> Self {
        Rossler {
            a: 0.2,
            b: 0.2,
            c: 5.7,
        }
    }
}

impl System for Rossler {
    const WIDE_INSTRUCTIONS: bool = false;
    type State = [f64; 3];

    #[inline]
    fn rhs(&self, _t: f64, s: &[f64; 3]) -> [f64; 3] {
        let [x, y, z] = *s;
        [-y - z, x + self.a * y, self.b + z * (x - self.c)]
    }
}

impl Linearized<3> for Rossler {
    #[inline]
    fn jvp(&self, _t: f64, s: &[f64; 3], v: &[f64; 3]) -> [f64; 3] {
        let [x, _y, z] = *s;
        [
            -v[1] - v[2],
            v[0] + self.a * v[1],
            z * v[0] + (x - self.c) * v[2],
        ]
    }
}

//! The forced Duffing oscillator: period doubling, chaos and frequency-response hysteresis.

use std::f64::consts::PI;

use crate::system::{Linearized, System};

/// `x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t)`, state `[x, v]` with `v = x'`.
///
/// The forcing period is `2 pi / omega`. The divergence of the flow is `-delta`, so the two
/// Lyapunov exponents (per second) sum to `-delta` for every attractor.
///
/// # Known answers
///
/// **Double well** ([`Duffing::double_well`]: `delta = 0.3`, `alpha = -1`, `beta = 1`,
/// `omega = 1.2`, started from `x = 1`, `v = 0`). Increasing the forcing amplitude
/// `gamma` gives the period-doubling route to chaos shown in the standard examples of the
/// Duffing equation (Wikipedia, "Duffing equation", section "Examples"):
/// `gamma = 0.20` period 1 (one point per forcing period in the stroboscopic section),
/// `0.28` period 2, `0.29` period 4, `0.37` period 5, `0.50` chaotic (positive largest
/// exponent), `0.65` period 2. Integration with [`Dop853`](crate::integrate::Dop853)
/// reproduces this sequence (400 periods of transient, section repeating to 1e-6).
///
/// **Hardening spring** ([`Duffing::hardening`]: `delta = 0.1`, `alpha = 1`, `beta = 1`,
/// `gamma = 0.2`). First-order harmonic balance, `x = A cos(omega t - phi)`, gives the
/// frequency response
/// `A^2 [(omega^2 - alpha - 3/4 beta A^2)^2 + (delta omega)^2] = gamma^2`
/// ([`Duffing::harmonic_balance_amplitudes`]) and the backbone
/// `omega^2 = alpha + 3/4 beta A^2` ([`Duffing::backbone_frequency`]). For this setting three
/// amplitudes (two stable, one unstable) coexist for `1.2516 < omega < 1.5184` rad/s: a sweep
/// up in frequency follows the upper branch and jumps down at `omega = 1.5184` (from
/// `A = 1.315`), a sweep down follows the lower branch and jumps up at `omega = 1.2516`
/// (where the lower and middle branches meet at `A = 0.521`). These first-order values
/// neglect the third harmonic (about 2 % of the fundamental here): at `omega = 1.4`
/// integration gives peak displacements 0.2135 (lower branch, from rest) and 1.2006 (upper
/// branch, from `x = 1.5`) against the harmonic-balance amplitudes 0.2136 and 1.1855.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Duffing {
    /// Linear damping coefficient (1/s).
    pub delta: f64,
    /// Linear stiffness (1/s^2); negative for the double well.
    pub alpha: f64,
    /// Cubic stiffness (1/(s^2 m^2)); positive for a hardening spring.
    pub beta: f64,
    /// Forcing amplitude.
    pub gamma: f64,
    /// Forcing angular frequency (rad/s).
    pub omega: f64,
}

impl Duffing {
    /// The double-well oscillator `x'' + 0.3 x' - x + x^3 = gamma cos(1.2 t)`.
    pub fn double_well(gamma: f64) -> Self {
        Duffing {
            delta: 0.3,
            alpha: -1.0,
            beta: 1.0,
            gamma,
            omega: 1.2,
        }
    }

    /// The hardening oscillator `x'' + 0.1 x' + x + x^3 = 0.2 cos(omega t)`.
    pub fn hardening(omega: f64) -> Self {
        Duffing {
            delta: 0.1,
            alpha: 1.0,
            beta: 1.0,
            gamma: 0.2,
            omega,
        }
    }

    /// The backbone: the frequency (rad/s) of free undamped oscillation of amplitude
    /// `amplitude`, to first order, `sqrt(alpha + 3/4 beta A^2)` (NaN where negative).
    pub fn backbone_frequency(&self, amplitude: f64) -> f64 {
        (self.alpha + 0.75 * self.beta * amplitude * amplitude).sqrt()
    }

    /// The steady-state amplitudes `A > 0` of first-order harmonic balance at the forcing
    /// frequency, in increasing order: one or three values (the middle one of three is
    /// unstable).
    pub fn harmonic_balance_amplitudes(&self) -> Vec<f64> {
        let w = self.omega;
        let s = w * w - self.alpha;
        let dw2 = (self.delta * w).powi(2);
        let g2 = self.gamma * self.gamma;
        let k = 0.75 * self.beta;
        // G(u) = u ((s - k u)^2 + (delta omega)^2), u = A^2; solve G(u) = gamma^2 for u > 0.
        let g = |u: f64| u * ((s - k * u).powi(2) + dw2) - g2;
        if g2 <= 0.0 {
            return Vec::new();
        }
        if k.abs() < f64::MIN_POSITIVE {
            return vec![(g2 / (s * s + dw2)).sqrt()];
        }
        // Critical points of G: z = s - k u with 3 z^2 - 2 s z + dw2 = 0.
        let mut breaks = vec![0.0];
        let disc = s * s - 3.0 * dw2;
        if disc > 0.0 {
            let mut crit: Vec<f64> = [(s + disc.sqrt()) / 3.0, (s - disc.sqrt()) / 3.0]
                .iter()
                .map(|z| (s - z) / k)
                .filter(|u| *u > 0.0)
                .collect();
            crit.sort_by(f64::total_cmp);
            breaks.extend(crit);
        }
        let mut top = breaks[breaks.len() - 1].max(1.0);
        while g(top) < 0.0 {
            top *= 2.0;
        }
        breaks.push(top);
        let mut roots: Vec<f64> = Vec::new();
        for pair in breaks.windows(2) {
            let (mut lo, mut hi) = (pair[0], pair[1]);
            if g(lo) * g(hi) > 0.0 {
                continue;
            }
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if g(lo) * g(mid) <= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let a = (0.5 * (lo + hi)).sqrt();
            let repeated = matches!(roots.last(), Some(r) if (a - r).abs() <= 1e-12 * a);
            if !repeated {
                roots.push(a);
            }
        }
        roots
    }
}

impl System for Duffing {
    const WIDE_INSTRUCTIONS: bool = false;
    type State = [f64; 2];

    #[inline]
    fn rhs(&self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        let [x, v] = *y;
        [
            v,
            self.gamma * (self.omega * t).cos()
                - self.delta * v
                - x * (self.alpha + self.beta * x * x),
        ]
    }

    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * PI / self.omega)
    }
}

impl Linearized<2> for Duffing {
    #[inline]
    fn jvp(&self, _t: f64, y: &[f64; 2], v: &[f64; 2]) -> [f64; 2] {
        let x = y[0];
        [
            v[1],
            -(self.alpha + 3.0 * self.beta * x * x) * v[0] - self.delta * v[1],
        ]
    }
}

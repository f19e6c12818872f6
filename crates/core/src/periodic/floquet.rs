//! Floquet multipliers: the eigenvalues of a monodromy matrix, and what they say about the
//! orbit's stability and its bifurcations.
//!
//! # Conventions
//! - Multipliers are sorted by decreasing modulus (ties by decreasing real part, then
//!   decreasing imaginary part), so the first one decides stability.
//! - A multiplier counts as real when `|im| <= REAL_TOLERANCE * max(1, |mu|)`.
//! - The angle of a complex pair is `|arg mu| / (2 pi)` in turns per iterate of `P^k`, in
//!   `(0, 1/2)`; the secondary frequency of the torus born at a Neimark-Sacker point is
//!   `angle / (k T)` Hz (modulo the forcing frequency `1 / T`).

use nalgebra::DMatrix;
use serde::Serialize;

/// Imaginary parts below this (relative to `max(1, |mu|)`) count as zero.
pub const REAL_TOLERANCE: f64 = 1e-9;

/// One Floquet multiplier.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Multiplier {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// Modulus.
    pub abs: f64,
}

impl Multiplier {
    /// Whether the multiplier is real (see [`REAL_TOLERANCE`]).
    pub fn is_real(&self) -> bool {
        self.im.abs() <= REAL_TOLERANCE * self.abs.max(1.0)
    }

    /// `|arg mu| / (2 pi)`, turns per iterate, in `[0, 1/2]`.
    pub fn angle_turns(&self) -> f64 {
        self.im.atan2(self.re).abs() / std::f64::consts::TAU
    }
}

/// The multipliers of a monodromy matrix, sorted (see the module docs).
pub fn multipliers(monodromy: &DMatrix<f64>) -> Vec<Multiplier> {
    let eigen = monodromy.clone().complex_eigenvalues();
    let mut out: Vec<Multiplier> = eigen
        .iter()
        .map(|z| Multiplier {
            re: z.re,
            im: z.im,
            abs: z.norm(),
        })
        .collect();
    out.sort_by(|a, b| {
        b.abs
            .total_cmp(&a.abs)
            .then(b.re.total_cmp(&a.re))
            .then(b.im.total_cmp(&a.im))
    });
    out
}

/// Largest modulus (0 for none).
pub fn spectral_radius(multipliers: &[Multiplier]) -> f64 {
    multipliers.first().map_or(0.0, |m| m.abs)
}

/// The complex pair of largest modulus, as the member with positive imaginary part.
pub fn leading_complex_pair(multipliers: &[Multiplier]) -> Option<Multiplier> {
    multipliers
        .iter()
        .find(|m| !m.is_real() && m.im > 0.0)
        .copied()
}

/// How many multipliers lie outside the unit circle, and of which kind: the counts whose
/// changes along a branch mark its bifurcations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Signature {
    /// Real multipliers above `+1`.
    pub real_above_one: usize,
    /// Real multipliers below `-1`.
    pub real_below_minus_one: usize,
    /// Complex multipliers (counting both members of a pair) of modulus above 1.
    pub complex_outside: usize,
}

impl Signature {
    /// The counts for a set of multipliers.
    pub fn of(multipliers: &[Multiplier]) -> Self {
        let mut s = Signature {
            real_above_one: 0,
            real_below_minus_one: 0,
            complex_outside: 0,
        };
        for m in multipliers {
            if m.is_real() {
                if m.re > 1.0 {
                    s.real_above_one += 1;
                } else if m.re < -1.0 {
                    s.real_below_minus_one += 1;
                }
            } else if m.abs > 1.0 {
                s.complex_outside += 1;
            }
        }
        s
    }

    /// Multipliers outside the unit circle.
    pub fn outside(&self) -> usize {
        self.real_above_one + self.real_below_minus_one + self.complex_outside
    }

    /// Whether every multiplier is inside the unit circle.
    pub fn stable(&self) -> bool {
        self.outside() == 0
    }
}

/// A bifurcation of a branch of periodic orbits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BifurcationKind {
    /// A real multiplier crosses `+1` (saddle-node, turning point of the branch).
    Fold,
    /// A real multiplier crosses `-1`.
    PeriodDoubling,
    /// A complex pair crosses the unit circle (a torus is born or dies).
    NeimarkSacker,
}

impl BifurcationKind {
    /// The name used in files and JSON.
    pub fn name(self) -> &'static str {
        match self {
            BifurcationKind::Fold => "fold",
            BifurcationKind::PeriodDoubling => "period-doubling",
            BifurcationKind::NeimarkSacker => "neimark-sacker",
        }
    }

    /// The bifurcations between two signatures, in a fixed order: fold when the parity of
    /// real multipliers above `+1` changes, period doubling when that of real multipliers
    /// below `-1` changes, Neimark-Sacker when the number of complex multipliers outside
    /// changes and so does the total outside (a complex pair colliding on the real axis
    /// outside the circle changes neither the total nor the parities and is no bifurcation).
    pub fn between(a: &Signature, b: &Signature) -> Vec<BifurcationKind> {
        let mut out = Vec::new();
        if a.real_above_one % 2 != b.real_above_one % 2 {
            out.push(BifurcationKind::Fold);
        }
        if a.real_below_minus_one % 2 != b.real_below_minus_one % 2 {
            out.push(BifurcationKind::PeriodDoubling);
        }
        let real_change = |s: &Signature| s.real_above_one + s.real_below_minus_one;
        let reals = real_change(a) as i64 - real_change(b) as i64;
        let complex = a.complex_outside as i64 - b.complex_outside as i64;
        if complex != 0 && complex + reals != 0 {
            out.push(BifurcationKind::NeimarkSacker);
        }
        out
    }
}

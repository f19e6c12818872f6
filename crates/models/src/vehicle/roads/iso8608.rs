//! ISO 8608 random road profiles: a sum of harmonics with seeded random phases.
//!
//! Displacement PSD `Gd(n) = Gd(n0) (n / n0)^(-w)` (m^3) in spatial frequency `n`
//! (cycles/m), `n0 = 0.1`. The band [`ISO8608_BAND`] is split into
//! [`HARMONICS_PER_OCTAVE`] logarithmic bins per octave; bin `i` holds one harmonic at a
//! frequency `n_i` drawn uniformly in `log n` inside the bin, of amplitude
//! `A_i = sqrt(2 P_i)`, `P_i` the integral of `Gd` over the bin, so the power in every bin is
//! exactly the standard's. Phases are uniform in `[0, 2 pi)`. Left track:
//! `hL(x) = sum_i A_i cos(2 pi n_i x + phiL_i)`; right track
//! `hR = c hL + sqrt(1 - c^2) hR'` with `hR'` built like `hL` from independent phases, so
//! both tracks have the PSD `Gd` and their coherence is `c^2` at every frequency (`c = 0`:
//! independent tracks, `c = 1`: identical ones). All random numbers come from ChaCha8
//! seeded with the seed, in a fixed order: the same seed gives the same profile, bit for
//! bit, on every machine.
//!
//! The car starts at rest on level road: the profile fades in over the first
//! [`FADE_IN_M`] metres (a C1 smoothstep) and is level before `x = 0`.
//!
//! Evaluation: over the distance range given at construction the profile is tabulated
//! (height and exact slope every `dx = 1 / (32 n_max)` m) and read back by cubic Hermite
//! interpolation (C1, relative error below 1e-5 at the top of the band); anywhere else it
//! is summed directly. Both are smooth, so RK4 can evaluate the road at any time.

use std::f64::consts::TAU;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::TrackPoint;

/// Reference spatial frequency `n0` of ISO 8608 (cycles/m).
pub const ISO8608_N0: f64 = 0.1;
/// Spatial-frequency band of the generated profile (cycles/m): ISO 8608's band, wavelengths
/// from about 91 m down to 0.35 m.
pub const ISO8608_BAND: (f64, f64) = (0.011, 2.83);
/// Harmonics per octave of the band.
pub const HARMONICS_PER_OCTAVE: usize = 24;
/// Length over which the profile fades in from level road (m).
pub const FADE_IN_M: f64 = 10.0;
/// Most table nodes (beyond that the profile is summed directly).
const MAX_TABLE_NODES: usize = 1 << 22;

/// The description of an ISO 8608 random profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomProfileSpec {
    /// `Gd(n0)` (m^3).
    pub gd_n0: f64,
    /// Waviness `w` (2 for the classes).
    pub waviness: f64,
    /// Seed of the phases and frequencies.
    pub seed: u64,
    /// Coherence factor `c` in `[0, 1]` between left and right tracks (see the module docs).
    pub coherence: f64,
}

impl RandomProfileSpec {
    /// Class `A`..`H` (ISO 8608's geometric mean `Gd(n0)` = 16e-6 m^3 times 4^k), `w = 2`.
    pub fn class(letter: char, seed: u64, coherence: f64) -> Option<Self> {
        let k = "ABCDEFGH".find(letter.to_ascii_uppercase())?;
        Some(RandomProfileSpec {
            gd_n0: 16e-6 * 4f64.powi(k as i32),
            waviness: 2.0,
            seed,
            coherence,
        })
    }

    /// `Gd(n)` (m^3) at spatial frequency `n` (cycles/m).
    pub fn psd(&self, n: f64) -> f64 {
        self.gd_n0 * (n / ISO8608_N0).powf(-self.waviness)
    }

    /// Integral of `Gd` from `lo` to `hi` (m^2).
    pub fn band_power(&self, lo: f64, hi: f64) -> f64 {
        let w = self.waviness;
        let c = self.gd_n0 * ISO8608_N0.powf(w);
        if (w - 1.0).abs() < 1e-12 {
            c * (hi / lo).ln()
        } else {
            c * (hi.powf(1.0 - w) - lo.powf(1.0 - w)) / (1.0 - w)
        }
    }
}

/// One harmonic: spatial frequency (cycles/m), amplitude (m), phases of the left and of the
/// independent right component.
#[derive(Debug, Clone, Copy)]
struct Harmonic {
    n: f64,
    amplitude: f64,
    phase: [f64; 2],
}

/// Tabulated raw profile (before the fade-in) at `x = k dx`, `k = 0..len`.
#[derive(Debug, Clone)]
struct Table {
    dx: f64,
    /// Per node: left height, right height, left slope, right slope.
    nodes: Vec<[f64; 4]>,
}

/// An ISO 8608 random profile (see the module documentation).
#[derive(Debug, Clone)]
pub struct RandomProfile {
    spec: RandomProfileSpec,
    harmonics: Vec<Harmonic>,
    table: Option<Table>,
}

impl RandomProfile {
    /// The profile of `spec`, tabulated over `0 <= x <= length` (m) for fast evaluation.
    pub fn new(spec: RandomProfileSpec, length: f64) -> Self {
        let (lo, hi) = ISO8608_BAND;
        let bins = ((hi / lo).log2() * HARMONICS_PER_OCTAVE as f64).ceil() as usize;
        let ratio = (hi / lo).powf(1.0 / bins as f64);
        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
        let harmonics = (0..bins)
            .map(|i| {
                let edge = lo * ratio.powi(i as i32);
                let next = if i + 1 == bins { hi } else { edge * ratio };
                let u: f64 = rng.gen();
                let phase_left = TAU * rng.gen::<f64>();
                let phase_right = TAU * rng.gen::<f64>();
                Harmonic {
                    n: edge * ratio.powf(u),
                    amplitude: (2.0 * spec.band_power(edge, next)).sqrt(),
                    phase: [phase_left, phase_right],
                }
            })
            .collect();
        let mut profile = RandomProfile {
            spec,
            harmonics,
            table: None,
        };
        let dx = 1.0 / (32.0 * hi);
        let len = (length.max(0.0) / dx).ceil() as usize + 2;
        if length.is_finite() && len <= MAX_TABLE_NODES {
            profile.table = Some(profile.tabulate(dx, len));
        }
        profile
    }

    /// The specification.
    pub fn spec(&self) -> &RandomProfileSpec {
        &self.spec
    }

    /// The harmonics' spatial frequencies (cycles/m) and amplitudes (m).
    pub fn harmonics(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.harmonics.iter().map(|h| (h.n, h.amplitude))
    }

    /// Right-track mixing weights `(c, sqrt(1 - c^2))`.
    fn mixing(&self) -> (f64, f64) {
        let c = self.spec.coherence;
        (c, (1.0 - c * c).max(0.0).sqrt())
    }

    /// Raw left, right-independent heights and slopes by direct summation.
    fn direct(&self, x: f64) -> [f64; 4] {
        let mut out = [0.0; 4];
        for h in &self.harmonics {
            let theta = TAU * h.n * x;
            for (track, &phase) in h.phase.iter().enumerate() {
                let (s, c) = (theta + phase).sin_cos();
                out[track] += h.amplitude * c;
                out[2 + track] -= TAU * h.n * h.amplitude * s;
            }
        }
        out
    }

    /// Nodes `x = k dx`, `k < len`: harmonics advanced by complex rotation, re-anchored
    /// exactly every 256 nodes.
    fn tabulate(&self, dx: f64, len: usize) -> Table {
        let mut nodes = vec![[0.0; 4]; len];
        for h in &self.harmonics {
            let (rs, rc) = (TAU * h.n * dx).sin_cos();
            let k_n = TAU * h.n;
            let phases = h.phase.map(f64::sin_cos);
            let mut start = 0;
            while start < len {
                let (mut ws, mut wc) = (TAU * h.n * (start as f64 * dx)).sin_cos();
                for node in &mut nodes[start..(start + 256).min(len)] {
                    for (track, &(ps, pc)) in phases.iter().enumerate() {
                        // cos and sin of theta + phase.
                        let c = wc * pc - ws * ps;
                        let s = ws * pc + wc * ps;
                        node[track] += h.amplitude * c;
                        node[2 + track] -= k_n * h.amplitude * s;
                    }
                    let next_c = wc * rc - ws * rs;
                    ws = ws * rc + wc * rs;
                    wc = next_c;
                }
                start += 256;
            }
        }
        Table { dx, nodes }
    }

    /// Raw (not faded) left, right-independent heights and slopes.
    fn raw(&self, x: f64) -> [f64; 4] {
        if let Some(table) = &self.table {
            let position = x / table.dx;
            let k = position.floor();
            // Compared as floats: `k as usize` saturates for a huge `x`, and the `+ 1`
            // after it would wrap.
            if k >= 0.0 && k + 1.0 < table.nodes.len() as f64 {
                let k = k as usize;
                let u = position - k as f64;
                let (a, b) = (&table.nodes[k], &table.nodes[k + 1]);
                let dx = table.dx;
                let (u2, u3) = (u * u, u * u * u);
                let (h00, h10, h01, h11) = (
                    2.0 * u3 - 3.0 * u2 + 1.0,
                    u3 - 2.0 * u2 + u,
                    3.0 * u2 - 2.0 * u3,
                    u3 - u2,
                );
                let (d00, d10, d01, d11) = (
                    6.0 * u2 - 6.0 * u,
                    3.0 * u2 - 4.0 * u + 1.0,
                    6.0 * u - 6.0 * u2,
                    3.0 * u2 - 2.0 * u,
                );
                let mut out = [0.0; 4];
                for track in 0..2 {
                    let (p0, m0, p1, m1) = (a[track], a[2 + track], b[track], b[2 + track]);
                    out[track] = h00 * p0 + h10 * dx * m0 + h01 * p1 + h11 * dx * m1;
                    out[2 + track] = (d00 * p0 + d01 * p1) / dx + d10 * m0 + d11 * m1;
                }
                return out;
            }
        }
        self.direct(x)
    }

    /// Height and slope of both tracks at distance `x` (m), fade-in included.
    pub fn at(&self, x: f64) -> TrackPoint {
        if x <= 0.0 {
            return TrackPoint::default();
        }
        let raw = self.raw(x);
        let (c, s) = self.mixing();
        let left = (raw[0], raw[2]);
        let right = (c * raw[0] + s * raw[1], c * raw[2] + s * raw[3]);
        let (ramp, ramp_slope) = if x >= FADE_IN_M {
            (1.0, 0.0)
        } else {
            let u = x / FADE_IN_M;
            (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) / FADE_IN_M)
        };
        TrackPoint {
            height: [ramp * left.0, ramp * right.0],
            slope: [
                ramp * left.1 + ramp_slope * left.0,
                ramp * right.1 + ramp_slope * right.0,
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_follow_the_standard() {
        let c = RandomProfileSpec::class('C', 1, 0.0).unwrap();
        assert!((c.gd_n0 - 256e-6).abs() < 1e-18);
        assert!((RandomProfileSpec::class('h', 1, 0.0).unwrap().gd_n0 - 262144e-6).abs() < 1e-12);
        assert!(RandomProfileSpec::class('I', 1, 0.0).is_none());
        assert!((c.psd(0.2) - 64e-6).abs() < 1e-18);
    }

    #[test]
    fn bins_hold_the_standard_power_and_the_table_matches_the_sum() {
        let spec = RandomProfileSpec::class('C', 7, 0.5).unwrap();
        let p = RandomProfile::new(spec, 200.0);
        let total: f64 = p.harmonics().map(|(_, a)| a * a / 2.0).sum();
        let expect = spec.band_power(ISO8608_BAND.0, ISO8608_BAND.1);
        assert!((total / expect - 1.0).abs() < 1e-12);
        let rms = expect.sqrt();
        for &x in &[0.5, 3.3, 17.77, 123.456, 199.9] {
            let (t, d) = (p.raw(x), p.direct(x));
            for i in 0..2 {
                assert!((t[i] - d[i]).abs() < 1e-6 * rms, "height at {x}");
                assert!((t[2 + i] - d[2 + i]).abs() < 1e-4 * rms, "slope at {x}");
            }
        }
    }

    #[test]
    fn distances_past_the_table_are_summed_directly() {
        // Past the tabulated 200 m (and its two extra nodes), up to where `k as usize`
        // saturates (1e30 m, as `--speed 1e30` once gave), heights come from the sum
        // itself: the same bits as `direct`, never an index past the table.
        let p = RandomProfile::new(RandomProfileSpec::class('C', 3, 0.0).unwrap(), 200.0);
        for x in [250.0, 1e6, 1e19, 1e30, 1e300] {
            let (t, d) = (p.raw(x), p.direct(x));
            assert_eq!(t.map(f64::to_bits), d.map(f64::to_bits), "at {x} m");
        }
    }
}

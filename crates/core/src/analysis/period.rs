//! Period detection on stroboscopic section samples.
//!
//! # Input
//! The samples are a slice of points, one per section crossing (e.g. per forcing period), in
//! order; each point is anything that views as `&[f64]` (`Vec<f64>`, `[f64; D]`, `&[f64]`),
//! holding the same `D >= 1` coordinates (e.g. several state components).
//!
//! # Tolerance
//! The attractor size `S` is the largest range `max_i x_i[d] - min_i x_i[d]` over the
//! coordinates `d`. Two points agree when their largest coordinate difference (the max-norm
//! distance) is at most
//!
//! ```text
//! tol = max(rel_tol * S, abs_floor),
//! ```
//!
//! in the units of the coordinates. The relative part makes the test independent of the
//! amplitude; the absolute floor only matters for a fixed point, whose size `S` is its noise
//! (round-off, integration error): for a period-1 orbit to be recognised, `abs_floor` must
//! exceed that noise, so set it from the accuracy of the samples.
//!
//! # Period
//! The period is the smallest `k` in `1 ..= k_max` such that `dist(x_i, x_{i+k}) <= tol` for
//! every `i` in `0 .. N-k`. The largest such distance for each `k` is returned as evidence.
//!
//! # Distinct points
//! Points are clustered greedily in order: a point joins the first existing cluster whose
//! first member is within `tol`, otherwise it starts a new cluster. A period-`k` orbit gives
//! `k` clusters; a quasi-periodic or chaotic one gives many (up to `N`).

use serde::Serialize;
use thiserror::Error;

/// Parameters of period detection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PeriodParams {
    /// Largest period tried (default 16).
    pub k_max: usize,
    /// Tolerance relative to the attractor size (default `1e-3`).
    pub rel_tol: f64,
    /// Absolute floor of the tolerance, in coordinate units (default `1e-9`); it must exceed
    /// the noise of the samples for a fixed point to count as period 1.
    pub abs_floor: f64,
}

impl Default for PeriodParams {
    fn default() -> Self {
        Self {
            k_max: 16,
            rel_tol: 1e-3,
            abs_floor: 1e-9,
        }
    }
}

/// Why period detection could not run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PeriodError {
    /// Fewer than `2 k_max` points were given, so the largest period would be checked against
    /// fewer than `k_max` pairs.
    #[error("{len} section points are too few to test periods up to {k_max} (need {min})")]
    TooShort {
        /// Points given.
        len: usize,
        /// Largest period asked for.
        k_max: usize,
        /// Points needed.
        min: usize,
    },
    /// `k_max` is zero.
    #[error("the largest period k_max must be at least 1")]
    ZeroMaxPeriod,
    /// A point has a different number of coordinates from the first one (or none).
    #[error("point {index} has {dim} coordinates, expected {expected} (at least 1)")]
    DimensionMismatch {
        /// Index of the offending point.
        index: usize,
        /// Its coordinate count.
        dim: usize,
        /// The first point's coordinate count.
        expected: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate")]
    NonFinite {
        /// Index of the offending point.
        index: usize,
    },
}

/// Evidence of periodicity of a sequence of section points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Periodicity {
    /// Smallest `k <= k_max` with every `x_{i+k}` within `tolerance` of `x_i`, or `None`.
    pub period: Option<usize>,
    /// Number of clusters of points within `tolerance` (see the module docs).
    pub distinct_points: usize,
    /// The tolerance used, in coordinate units.
    pub tolerance: f64,
    /// Attractor size `S`, the largest coordinate range, in coordinate units.
    pub size: f64,
    /// For `k = 1 ..= k_max` (index `k - 1`), the largest distance `dist(x_i, x_{i+k})`.
    pub max_mismatch_per_k: Vec<f64>,
    /// Number of points.
    pub points: usize,
}

/// The largest coordinate difference `max_i |a_i - b_i|` of two finite points.
fn distance(a: &[f64], b: &[f64]) -> f64 {
    // Four running maxima side by side (so the loop vectorises), then the largest of them:
    // the maximum of finite values is the same in any order.
    let (quads_a, quads_b) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail = quads_a
        .remainder()
        .iter()
        .zip(quads_b.remainder())
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    let mut largest = [0.0_f64; 4];
    for (x, y) in quads_a.zip(quads_b) {
        for k in 0..4 {
            let d = (x[k] - y[k]).abs();
            largest[k] = if d > largest[k] { d } else { largest[k] };
        }
    }
    largest.iter().fold(tail, |m, &d| m.max(d))
}

/// Detects the period of the section points `points` (see the module docs).
pub fn detect_period<P: AsRef<[f64]>>(
    points: &[P],
    params: &PeriodParams,
) -> Result<Periodicity, PeriodError> {
    let k_max = params.k_max;
    if k_max == 0 {
        return Err(PeriodError::ZeroMaxPeriod);
    }
    let len = points.len();
    if len < 2 * k_max {
        return Err(PeriodError::TooShort {
            len,
            k_max,
            min: 2 * k_max,
        });
    }
    let dim = points[0].as_ref().len();
    let mut lo = vec![f64::INFINITY; dim];
    let mut hi = vec![f64::NEG_INFINITY; dim];
    for (index, point) in points.iter().enumerate() {
        let point = point.as_ref();
        if point.len() != dim || dim == 0 {
            return Err(PeriodError::DimensionMismatch {
                index,
                dim: point.len(),
                expected: dim,
            });
        }
        if point.iter().any(|v| !v.is_finite()) {
            return Err(PeriodError::NonFinite { index });
        }
        for ((l, h), &v) in lo.iter_mut().zip(hi.iter_mut()).zip(point) {
            *l = l.min(v);
            *h = h.max(v);
        }
    }
    let size = lo.iter().zip(&hi).fold(0.0_f64, |m, (l, h)| m.max(h - l));
    let tolerance = (params.rel_tol * size).max(params.abs_floor);

    let max_mismatch_per_k: Vec<f64> = (1..=k_max)
        .map(|k| {
            (0..len - k).fold(0.0_f64, |m, i| {
                m.max(distance(points[i].as_ref(), points[i + k].as_ref()))
            })
        })
        .collect();
    let period = max_mismatch_per_k
        .iter()
        .position(|&m| m <= tolerance)
        .map(|i| i + 1);

    let mut leaders: Vec<usize> = Vec::new();
    for (i, point) in points.iter().enumerate() {
        let point = point.as_ref();
        if !leaders
            .iter()
            .any(|&l| distance(points[l].as_ref(), point) <= tolerance)
        {
            leaders.push(i);
        }
    }

    Ok(Periodicity {
        period,
        distinct_points: leaders.len(),
        tolerance,
        size,
        max_mismatch_per_k,
        points: len,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_point_uses_the_absolute_floor() {
        let points = vec![[0.25_f64, -1.0]; 40];
        let p = detect_period(&points, &PeriodParams::default()).unwrap();
        assert_eq!(p.period, Some(1));
        assert_eq!(p.distinct_points, 1);
        assert!((p.tolerance - 1e-9).abs() < 1e-21);
    }

    #[test]
    fn largest_coordinate_range_sets_the_tolerance() {
        let points: Vec<[f64; 2]> = (0..40)
            .map(|i| [if i % 2 == 0 { 0.0 } else { 1.0 }, 10.0 * (i % 2) as f64])
            .collect();
        let p = detect_period(&points, &PeriodParams::default()).unwrap();
        assert!((p.size - 10.0).abs() < 1e-12);
        assert!((p.tolerance - 1e-2).abs() < 1e-14);
        assert_eq!(p.period, Some(2));
        assert_eq!(p.distinct_points, 2);
    }

    #[test]
    fn distance_is_the_largest_coordinate_difference_at_every_length() {
        // Lengths below, at and past multiples of four, with the largest difference in every
        // position (the four running maxima and the tail).
        for len in 0..=11 {
            for peak in 0..len.max(1) {
                let a: Vec<f64> = (0..len).map(|i| (i as f64 * 0.37).sin()).collect();
                let mut b: Vec<f64> = a.iter().map(|x| x + 1e-3).collect();
                if peak < len {
                    b[peak] -= 2.5;
                }
                let expected = if peak < len {
                    (a[peak] - b[peak]).abs()
                } else {
                    0.0
                };
                assert_eq!(
                    distance(&a, &b).to_bits(),
                    expected.to_bits(),
                    "{len} {peak}"
                );
            }
        }
    }

    #[test]
    fn errors_carry_data() {
        let params = PeriodParams::default();
        assert_eq!(
            detect_period(&[[0.0_f64]; 10], &params),
            Err(PeriodError::TooShort {
                len: 10,
                k_max: 16,
                min: 32
            })
        );
        let mut ragged = vec![vec![0.0, 1.0]; 40];
        ragged[7] = vec![0.0];
        assert_eq!(
            detect_period(&ragged, &params),
            Err(PeriodError::DimensionMismatch {
                index: 7,
                dim: 1,
                expected: 2
            })
        );
    }
}

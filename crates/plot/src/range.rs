//! Robust axis ranges and tick-label formatting.

use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;

use crate::error::PlotError;

/// Smallest and largest finite value, `None` when there is none.
pub(crate) fn finite_extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Merges two optional extents.
pub(crate) fn union(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some((a0, a1)), Some((b0, b1))) => Some((a0.min(b0), a1.max(b1))),
        (x, None) | (None, x) => x,
    }
}

/// An axis range around a data extent: `pad` (fraction of the span) added on both sides,
/// constant or vanishingly thin data widened around its value, no data mapped to `[0, 1]`.
///
/// The range is finite and so is its width, whatever the finite extent: it is computed from
/// half-values (no `lo + hi` or `hi - lo` that overflows near `f64::MAX`), its half-width
/// is at most `f64::MAX / 2` around the extent's centre and its bounds at most `f64::MAX`
/// in magnitude (an extent wider than `f64::MAX` is cut to the middle part).
pub(crate) fn padded(extent: Option<(f64, f64)>, pad: f64) -> (f64, f64) {
    let Some((lo, hi)) = extent else {
        return (0.0, 1.0);
    };
    let scale = lo.abs().max(hi.abs());
    let centre = 0.5 * lo + 0.5 * hi;
    let half_span = 0.5 * hi - 0.5 * lo;
    let half = if 2.0 * half_span <= 1e-9 * scale || half_span < 0.5e-300 {
        if scale > 1e-300 {
            0.05 * scale
        } else {
            1.0
        }
    } else {
        half_span * (1.0 + 2.0 * pad)
    };
    let half = half.min(0.5 * f64::MAX);
    // `half` is at least 5e-10 of `scale` >= |centre|, so the bounds differ.
    (
        (centre - half).max(-f64::MAX),
        (centre + half).min(f64::MAX),
    )
}

/// Checks a caller-fixed range (finite, non-empty; reversed order is accepted and sorted).
pub(crate) fn fixed(range: (f64, f64), option: &'static str) -> Result<(f64, f64), PlotError> {
    let (a, b) = range;
    if !a.is_finite() || !b.is_finite() {
        return Err(PlotError::InvalidOption {
            option,
            reason: "range bounds must be finite",
        });
    }
    let (lo, hi) = (a.min(b), a.max(b));
    if hi - lo <= 0.0 {
        return Err(PlotError::InvalidOption {
            option,
            reason: "range must have distinct bounds",
        });
    }
    Ok((lo, hi))
}

/// The fixed range if given, else the padded data extent.
pub(crate) fn choose(
    fixed_range: Option<(f64, f64)>,
    extent: Option<(f64, f64)>,
    pad: f64,
    option: &'static str,
) -> Result<(f64, f64), PlotError> {
    match fixed_range {
        Some(r) => fixed(r, option),
        None => Ok(padded(extent, pad)),
    }
}

/// Formats tick values of one axis with a common, sufficient number of decimals.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TickFormat {
    scientific: bool,
    decimals: usize,
}

impl TickFormat {
    /// The format for the ticks plotters places on `[lo, hi]` with at most `max_ticks`.
    pub fn new(lo: f64, hi: f64, max_ticks: usize) -> Self {
        let ticks = RangedCoordf64::from(lo..hi).key_points(max_ticks);
        let step = ticks
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(f64::INFINITY, f64::min);
        let step = if step.is_finite() && step > 0.0 {
            step
        } else {
            (hi - lo).abs().max(f64::MIN_POSITIVE)
        };
        let magnitude = lo.abs().max(hi.abs());
        let step_exp = step.log10().floor();
        let scientific = magnitude >= 1e5 || (magnitude < 1e-3 && magnitude > 0.0);
        let decimals = if scientific {
            (magnitude.log10().floor() - step_exp).clamp(0.0, 4.0) as usize
        } else {
            (-step_exp).clamp(0.0, 10.0) as usize
        };
        TickFormat {
            scientific,
            decimals,
        }
    }

    /// The label of one tick.
    pub fn label(&self, v: f64) -> String {
        let s = if self.scientific {
            if v.abs() < f64::MIN_POSITIVE {
                "0".to_string()
            } else {
                format!("{:.*e}", self.decimals, v)
            }
        } else {
            format!("{:.*}", self.decimals, v)
        };
        // "-0.00" reads as a different value from "0.00".
        if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
            s[1..].to_string()
        } else {
            s
        }
    }

    /// The widest label over `[lo, hi]`, in characters.
    pub fn max_chars(&self, lo: f64, hi: f64) -> usize {
        self.label(lo)
            .chars()
            .count()
            .max(self.label(hi).chars().count())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn extent_skips_non_finite() {
        let e = finite_extent([f64::NAN, 2.0, f64::INFINITY, -1.0]).unwrap();
        assert_relative_eq!(e.0, -1.0);
        assert_relative_eq!(e.1, 2.0);
        assert!(finite_extent([f64::NAN]).is_none());
    }

    #[test]
    fn constant_and_empty_ranges_widen() {
        let (lo, hi) = padded(Some((3.0, 3.0)), 0.05);
        assert!(lo < 3.0 && hi > 3.0);
        let (lo, hi) = padded(Some((0.0, 0.0)), 0.05);
        assert!(lo < 0.0 && hi > 0.0);
        let (lo, hi) = padded(Some((1.0, 1.0 + 1e-14)), 0.05);
        assert!(hi - lo > 1e-3);
        let (lo, hi) = padded(None, 0.05);
        assert!(hi > lo);
        let (lo, hi) = padded(Some((1e-7, 2e-7)), 0.0);
        assert_relative_eq!(lo, 1e-7);
        assert_relative_eq!(hi, 2e-7);
    }

    #[test]
    fn extreme_extents_give_finite_ranges_of_finite_width() {
        let m = f64::MAX;
        for e in [
            (1.7e308, 1.7e308),
            (m, m),
            (-m, -m),
            (-m, m),
            (-1e308, 1e308),
            (1e308, m),
            (5e-324, 5e-324),
            (-5e-324, 5e-324),
        ] {
            for pad in [0.0, 0.05] {
                let (lo, hi) = padded(Some(e), pad);
                assert!(lo.is_finite() && hi.is_finite(), "{e:?}: ({lo}, {hi})");
                assert!(lo < hi && (hi - lo).is_finite(), "{e:?}: ({lo}, {hi})");
                let centre = 0.5 * e.0 + 0.5 * e.1;
                assert!(lo <= centre && centre <= hi, "{e:?}: ({lo}, {hi})");
            }
        }
        // Extents that fit keep all their data.
        for e in [(1.7e308, 1.7e308), (m, m), (1e308, m), (-4e307, 4e307)] {
            let (lo, hi) = padded(Some(e), 0.05);
            assert!(lo <= e.0 && e.1 <= hi, "{e:?}: ({lo}, {hi})");
        }
        // Ordinary extents are padded as before: 5 % of the span on each side.
        let (lo, hi) = padded(Some((-1.0, 3.0)), 0.05);
        assert_relative_eq!(lo, -1.2);
        assert_relative_eq!(hi, 3.2);
    }

    #[test]
    fn fixed_range_validation() {
        assert!(fixed((1.0, 0.0), "x").is_ok());
        assert!(fixed((1.0, 1.0), "x").is_err());
        assert!(fixed((f64::NAN, 1.0), "x").is_err());
    }

    #[test]
    fn tick_labels() {
        let f = TickFormat::new(0.0, 1.0, 8);
        assert_eq!(f.label(0.5), "0.5");
        assert_eq!(f.label(-0.0), "0.0");
        let f = TickFormat::new(0.0, 360.0, 10);
        assert_eq!(f.label(50.0), "50");
        let f = TickFormat::new(0.0, 2e-4, 6);
        assert!(f.scientific);
        assert_eq!(f.label(0.0), "0");
    }
}

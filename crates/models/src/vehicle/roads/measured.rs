//! A measured road profile: `distance, left, right` (m) samples, interpolated by monotone
//! cubic Hermite splines (Fritsch-Carlson slopes: C1, no overshoot between samples).
//! Before the first sample and after the last the heights are held at the end values.

use thiserror::Error;

use super::TrackPoint;

/// A profile file that cannot be used, with the (1-based) line at fault.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("line {line}: {reason}")]
pub struct ProfileError {
    /// Line number (1-based; 0 for the file as a whole).
    pub line: usize,
    /// What is wrong.
    pub reason: String,
}

/// A measured profile (see the module documentation).
#[derive(Debug, Clone)]
pub struct MeasuredProfile {
    distance: Vec<f64>,
    /// Heights and Fritsch-Carlson slopes of the left and right tracks.
    height: [Vec<f64>; 2],
    slope: [Vec<f64>; 2],
}

impl MeasuredProfile {
    /// Parse CSV text: one row `distance,left,right` (m) per line, distance strictly
    /// increasing, at least two rows; an optional header line of names; blank lines and lines
    /// starting with `#` are skipped.
    pub fn from_csv(text: &str) -> Result<Self, ProfileError> {
        let mut rows: Vec<[f64; 3]> = Vec::new();
        let mut header_allowed = true;
        for (i, line) in text.lines().enumerate() {
            let number = i + 1;
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let parsed: Vec<Option<f64>> = fields.iter().map(|f| f.parse().ok()).collect();
            if header_allowed && parsed.iter().all(Option::is_none) {
                header_allowed = false;
                if fields.len() != 3 {
                    return Err(error(
                        number,
                        "the header must name 3 columns: distance,left,right",
                    ));
                }
                continue;
            }
            header_allowed = false;
            if fields.len() != 3 {
                return Err(error(
                    number,
                    &format!(
                        "expected 3 columns (distance,left,right), found {}",
                        fields.len()
                    ),
                ));
            }
            let mut row = [0.0; 3];
            for ((value, field), name) in row
                .iter_mut()
                .zip(&parsed)
                .zip(["distance", "left", "right"])
            {
                match field {
                    Some(v) if v.is_finite() => *value = *v,
                    _ => return Err(error(number, &format!("{name} is not a finite number"))),
                }
            }
            if let Some(last) = rows.last() {
                if row[0] <= last[0] {
                    return Err(error(
                        number,
                        &format!(
                            "distance {} does not increase (previous row: {})",
                            row[0], last[0]
                        ),
                    ));
                }
            }
            rows.push(row);
        }
        if rows.len() < 2 {
            return Err(error(0, "a profile needs at least two rows"));
        }
        let distance: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let height = [1, 2].map(|c| rows.iter().map(|r| r[c]).collect::<Vec<f64>>());
        let slope = [0, 1].map(|t| monotone_slopes(&distance, &height[t]));
        Ok(MeasuredProfile {
            distance,
            height,
            slope,
        })
    }

    /// First and last distance of the samples (m).
    pub fn range(&self) -> (f64, f64) {
        (self.distance[0], *self.distance.last().expect("two rows"))
    }

    /// Height and slope of both tracks at distance `x` (m).
    pub fn at(&self, x: f64) -> TrackPoint {
        let d = &self.distance;
        let last = d.len() - 1;
        let mut point = TrackPoint::default();
        if x <= d[0] || x >= d[last] {
            let k = if x <= d[0] { 0 } else { last };
            point.height = [self.height[0][k], self.height[1][k]];
            return point;
        }
        let k = d.partition_point(|&v| v <= x) - 1;
        let h = d[k + 1] - d[k];
        let u = (x - d[k]) / h;
        let (u2, u3) = (u * u, u * u * u);
        for t in 0..2 {
            let (p0, p1) = (self.height[t][k], self.height[t][k + 1]);
            let (m0, m1) = (self.slope[t][k], self.slope[t][k + 1]);
            point.height[t] = (2.0 * u3 - 3.0 * u2 + 1.0) * p0
                + (u3 - 2.0 * u2 + u) * h * m0
                + (3.0 * u2 - 2.0 * u3) * p1
                + (u3 - u2) * h * m1;
            point.slope[t] = (6.0 * u2 - 6.0 * u) * (p0 - p1) / h
                + (3.0 * u2 - 4.0 * u + 1.0) * m0
                + (3.0 * u2 - 2.0 * u) * m1;
        }
        point
    }
}

fn error(line: usize, reason: &str) -> ProfileError {
    ProfileError {
        line,
        reason: reason.to_string(),
    }
}

/// Fritsch-Carlson slopes: harmonic-mean-like interior slopes, zero at local extrema, so the
/// interpolant is monotone wherever the data are.
fn monotone_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let secant: Vec<f64> = (0..n - 1)
        .map(|k| (y[k + 1] - y[k]) / (x[k + 1] - x[k]))
        .collect();
    let mut m = vec![0.0; n];
    m[0] = secant[0];
    m[n - 1] = secant[n - 2];
    for k in 1..n - 1 {
        let (a, b) = (secant[k - 1], secant[k]);
        if a * b > 0.0 {
            let (h0, h1) = (x[k] - x[k - 1], x[k + 1] - x[k]);
            let (w1, w2) = (2.0 * h1 + h0, h1 + 2.0 * h0);
            m[k] = (w1 + w2) / (w1 / a + w2 / b);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_the_samples_smoothly_and_without_overshoot() {
        let p = MeasuredProfile::from_csv(
            "distance,left,right\n0,0,0\n1,0.01,0\n2,0.01,0.02\n3,0,0.02\n",
        )
        .unwrap();
        for (x, l, r) in [(0.0, 0.0, 0.0), (1.0, 0.01, 0.0), (2.0, 0.01, 0.02)] {
            let at = p.at(x);
            assert!((at.height[0] - l).abs() < 1e-15 && (at.height[1] - r).abs() < 1e-15);
        }
        for i in 0..300 {
            let x = 0.01 * i as f64;
            let at = p.at(x);
            assert!(
                (-1e-15..=0.01 + 1e-15).contains(&at.height[0]),
                "overshoot at {x}"
            );
            let d = 1e-7;
            let fd = (p.at(x + d).height[0] - p.at(x - d).height[0]) / (2.0 * d);
            if (x - x.round()).abs() > 1e-3 {
                assert!((fd - at.slope[0]).abs() < 1e-5, "slope at {x}");
            }
        }
        assert!(p.at(-5.0).height.iter().all(|h| h.abs() < 1e-300));
        let end = p.at(10.0).height;
        assert!(end[0].abs() < 1e-300 && (end[1] - 0.02).abs() < 1e-15);
    }

    #[test]
    fn bad_files_name_the_line() {
        let cases = [
            ("0,0,0\n1,0\n", 2, "3 columns"),
            ("0,0,0\n1,nan,0\n", 2, "left"),
            ("# c\n0,0,0\n2,0,0\n1,0,0\n", 4, "increase"),
            ("d,l,r\n0,0,0\n0,0,0\n", 3, "increase"),
            ("0,0,x\n", 1, "right"),
        ];
        for (text, line, word) in cases {
            let e = MeasuredProfile::from_csv(text).unwrap_err();
            assert_eq!(e.line, line, "{text}: {e}");
            assert!(e.to_string().contains(word), "{e}");
        }
        assert!(MeasuredProfile::from_csv("0,0,0\n").is_err());
    }
}

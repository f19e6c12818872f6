//! Machine-readable summaries of the studies: parameter bands of a sweep, jump events of a
//! frequency response, the evidence of a case, and the check of each claim of the paper.

use ridechaos_core::analysis::classify::{Classification, Verdict};
use ridechaos_core::sweep::Jump;
use serde::Serialize;
use serde_json::{json, Value};

use super::cases::Observable;
use super::figures::Expect;

/// How a finding compares with a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Agreement {
    /// The finding matches the claim.
    #[serde(rename = "agrees")]
    Agrees,
    /// Part of the claim holds.
    #[serde(rename = "partly agrees")]
    PartlyAgrees,
    /// The finding contradicts the claim.
    #[serde(rename = "disagrees")]
    Disagrees,
}

impl Agreement {
    /// The word used in summaries and the report.
    pub fn name(self) -> &'static str {
        match self {
            Agreement::Agrees => "agrees",
            Agreement::PartlyAgrees => "partly agrees",
            Agreement::Disagrees => "disagrees",
        }
    }

    /// The verdict on a figure from the checks of its claims (`None`: no claim).
    pub fn overall(checks: &[ClaimCheck]) -> Option<Agreement> {
        if checks.is_empty() {
            return None;
        }
        if checks.iter().all(|c| c.agreement == Agreement::Agrees) {
            Some(Agreement::Agrees)
        } else if checks.iter().all(|c| c.agreement == Agreement::Disagrees) {
            Some(Agreement::Disagrees)
        } else {
            Some(Agreement::PartlyAgrees)
        }
    }
}

/// A claim of the paper with what ridechaos finds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClaimCheck {
    /// The claim.
    pub claim: String,
    /// What ridechaos finds, with numbers.
    pub finding: String,
    /// The comparison.
    pub agreement: Agreement,
}

/// A maximal run of neighbouring grid points with the same verdict and period.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Band {
    /// First parameter value.
    pub from: f64,
    /// Last parameter value.
    pub to: f64,
    /// Grid index of `from`.
    pub index_from: usize,
    /// Grid index of `to`.
    pub index_to: usize,
    /// Grid points in the band.
    pub points: usize,
    /// The verdict (`irregular` for a band of irregular motion).
    pub verdict: String,
    /// The period, for periodic motion.
    pub period: Option<usize>,
}

/// The verdict and period of one grid point.
pub type PointVerdict = (Verdict, Option<usize>);

fn runs<K: PartialEq + Copy>(
    params: &[f64],
    keys: &[K],
    label: impl Fn(K) -> (String, Option<usize>),
) -> Vec<Band> {
    let mut bands: Vec<Band> = Vec::new();
    let mut start = 0;
    for i in 1..=keys.len() {
        if i == keys.len() || keys[i] != keys[start] {
            let (verdict, period) = label(keys[start]);
            bands.push(Band {
                from: params[start],
                to: params[i - 1],
                index_from: start,
                index_to: i - 1,
                points: i - start,
                verdict,
                period,
            });
            start = i;
        }
    }
    bands
}

/// The bands of equal verdict and period of a sweep (points in ascending grid order).
pub fn bands(params: &[f64], points: &[PointVerdict]) -> Vec<Band> {
    runs(params, points, |(v, k)| (v.name().to_string(), k))
}

/// The bands of irregular (quasi-periodic or chaotic) motion.
pub fn irregular_bands(params: &[f64], points: &[PointVerdict]) -> Vec<Band> {
    let flags: Vec<bool> = points.iter().map(|(v, _)| v.is_irregular()).collect();
    runs(params, &flags, |_| ("irregular".to_string(), None))
        .into_iter()
        .filter(|b| flags[b.index_from])
        .collect()
}

/// The bands where the motion is not periodic with period 1.
pub fn non_period1_bands(params: &[f64], points: &[PointVerdict]) -> Vec<Band> {
    let flags: Vec<bool> = points
        .iter()
        .map(|p| *p != (Verdict::Periodic, Some(1)))
        .collect();
    runs(params, &flags, |_| ("not period-1".to_string(), None))
        .into_iter()
        .filter(|b| flags[b.index_from])
        .collect()
}

/// Counts of each verdict.
pub fn verdict_counts(points: &[PointVerdict]) -> Value {
    let mut map = serde_json::Map::new();
    for (v, _) in points {
        let entry = map.entry(v.name()).or_insert(json!(0));
        *entry = json!(entry.as_u64().unwrap_or(0) + 1);
    }
    Value::Object(map)
}

/// A group of jumps of one sweep lying within `merge_hz` of each other.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JumpEvent {
    /// Frequency of the largest jump of the group (Hz, midpoint of its two frequencies).
    pub frequency_hz: f64,
    /// Lowest and highest frequency of the group (Hz).
    pub range_hz: (f64, f64),
    /// Jumps in the group.
    pub jumps: usize,
    /// Amplitude before and after the largest jump (m).
    pub amplitude_before: f64,
    /// Amplitude after the largest jump (m).
    pub amplitude_after: f64,
    /// Relative change of the largest jump, `|after - before| / max`.
    pub relative_change: f64,
}

/// Group the jumps of one sweep (in visiting order) into events.
pub fn jump_events(jumps: &[Jump], merge_hz: f64) -> Vec<(JumpEvent, Jump)> {
    let mut sorted: Vec<Jump> = jumps.to_vec();
    sorted.sort_by(|a, b| a.frequency().total_cmp(&b.frequency()));
    let mut events = Vec::new();
    let mut i = 0;
    while i < sorted.len() {
        let mut j = i + 1;
        while j < sorted.len() && sorted[j].frequency() - sorted[j - 1].frequency() <= merge_hz {
            j += 1;
        }
        let group = &sorted[i..j];
        let largest = *group
            .iter()
            .max_by(|a, b| a.change().abs().total_cmp(&b.change().abs()))
            .expect("a group holds a jump");
        let scale = largest
            .amplitude_before
            .abs()
            .max(largest.amplitude_after.abs());
        events.push((
            JumpEvent {
                frequency_hz: largest.frequency(),
                range_hz: (group[0].frequency(), group[group.len() - 1].frequency()),
                jumps: group.len(),
                amplitude_before: largest.amplitude_before,
                amplitude_after: largest.amplitude_after,
                relative_change: if scale > 0.0 {
                    largest.change().abs() / scale
                } else {
                    0.0
                },
            },
            largest,
        ));
        i = j;
    }
    events
}

/// `None` (JSON null) for a NaN.
pub fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The verdict in words, with the period.
pub fn verdict_text(verdict: Verdict, period: Option<usize>) -> String {
    match period {
        Some(k) => format!("{} (period {k})", verdict.name()),
        None => verdict.name().to_string(),
    }
}

/// The evidence of one observable of a case.
pub fn observable_json(label: &str, o: &Observable) -> Value {
    let c: &Classification = &o.classification;
    let e = &c.evidence;
    let x = e.exponent.as_ref();
    json!({
        "label": label,
        "coord": o.name,
        "verdict": c.verdict.name(),
        "period": c.period,
        "mle_per_s": c.mle_per_s.and_then(finite),
        "mle_block_per_s": x.and_then(|x| finite(x.block_mean)),
        "mle_standard_error_per_s": x.and_then(|x| finite(x.standard_error)),
        "mle_positive": x.map(|x| x.positive),
        "zero_one_k": e.zero_one_k.and_then(finite),
        "spectral_lines": e.spectral_lines,
        "broadband_fraction": e.broadband_fraction.and_then(finite),
        "line_frequencies_hz": o.lines.iter().take(8).map(|l| l.freq_hz).collect::<Vec<_>>(),
        "lines": o.lines.iter().take(8).collect::<Vec<_>>(),
        "rotation_number": e.rotation_number.and_then(finite),
        "distinct_section_points": e.distinct_section_points,
        "section_points": e.section_points,
        "notes": e.notes,
    })
}

/// How a verdict compares with an expectation.
pub fn compare_motion(expect: Expect, verdict: Verdict, period: Option<usize>) -> Agreement {
    match expect {
        Expect::Chaotic => match verdict {
            Verdict::Chaotic => Agreement::Agrees,
            Verdict::QuasiPeriodic => Agreement::PartlyAgrees,
            _ => Agreement::Disagrees,
        },
        Expect::Irregular => {
            if verdict.is_irregular() {
                Agreement::Agrees
            } else {
                Agreement::Disagrees
            }
        }
        Expect::Period1 => match (verdict, period) {
            (Verdict::Periodic, Some(1)) => Agreement::Agrees,
            (Verdict::Periodic, _) => Agreement::PartlyAgrees,
            _ => Agreement::Disagrees,
        },
    }
}

/// The check of a motion claim against a classification.
pub fn check_motion(text: &str, expect: Expect, what: &str, c: &Classification) -> ClaimCheck {
    let mut finding = format!(
        "{what}: {} (paper: {})",
        verdict_text(c.verdict, c.period),
        expect.name()
    );
    if let Some(x) = &c.evidence.exponent {
        finding.push_str(&format!(
            "; maximal exponent block estimate {:.4} +- {:.4} 1/s ({})",
            x.block_mean,
            x.standard_error,
            if x.positive {
                "positive"
            } else {
                "not positive"
            }
        ));
    }
    if let Some(k) = c.evidence.zero_one_k {
        finding.push_str(&format!("; 0-1 K = {k:.3}"));
    }
    if let Some(rho) = c.evidence.rotation_number {
        finding.push_str(&format!("; rotation number {rho:.4}"));
    }
    ClaimCheck {
        claim: text.to_string(),
        finding,
        agreement: compare_motion(expect, c.verdict, c.period),
    }
}

/// Share of grid points at or above which a band claim counts as met.
pub const BAND_AGREES: f64 = 0.9;
/// Share below which a band claim counts as contradicted.
pub const BAND_DISAGREES: f64 = 0.6;

/// The check of a claim "irregular exactly in `claimed` (inclusive), period-1 elsewhere".
pub fn check_bands(
    text: &str,
    params: &[f64],
    points: &[PointVerdict],
    claimed: &[(f64, f64)],
) -> ClaimCheck {
    let inside = |p: f64| {
        claimed
            .iter()
            .any(|&(lo, hi)| p >= lo - 1e-9 && p <= hi + 1e-9)
    };
    let n = params.len();
    let mut matched = 0;
    let mut claimed_irregular = 0;
    let mut found_irregular_there = 0;
    let mut found_irregular = 0;
    for (&p, (v, k)) in params.iter().zip(points) {
        let irregular = v.is_irregular();
        found_irregular += usize::from(irregular);
        let expected = inside(p);
        if expected {
            claimed_irregular += 1;
            found_irregular_there += usize::from(irregular);
            matched += usize::from(irregular);
        } else {
            matched += usize::from(*v == Verdict::Periodic && *k == Some(1));
        }
    }
    let share = if n > 0 {
        matched as f64 / n as f64
    } else {
        0.0
    };
    let agreement = if share >= BAND_AGREES {
        Agreement::Agrees
    } else if share >= BAND_DISAGREES {
        Agreement::PartlyAgrees
    } else {
        Agreement::Disagrees
    };
    let found: Vec<String> = irregular_bands(params, points)
        .iter()
        .map(|b| format!("{}-{}", short(b.from), short(b.to)))
        .collect();
    ClaimCheck {
        claim: text.to_string(),
        finding: format!(
            "irregular at {found_irregular} of {n} points; irregular bands found: {}; of the \
             {claimed_irregular} points in the claimed bands {found_irregular_there} are \
             irregular; {:.0} % of all points have the claimed status (irregular inside the \
             bands, period-1 outside)",
            if found.is_empty() {
                "none".to_string()
            } else {
                summarise_list(&found, 12)
            },
            100.0 * share
        ),
        agreement,
    }
}

/// A number printed briefly (integers without decimals).
pub fn short(x: f64) -> String {
    if (x - x.round()).abs() < 1e-9 && x.abs() < 1e15 {
        format!("{}", x.round() as i64)
    } else {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The first `max` items joined, with a count of the rest.
pub fn summarise_list(items: &[String], max: usize) -> String {
    if items.len() <= max {
        items.join(", ")
    } else {
        format!("{} and {} more", items[..max].join(", "), items.len() - max)
    }
}

/// The check of claimed jump frequencies against the events found on the up-sweep.
pub fn check_jumps(
    text: &str,
    claimed: &[f64],
    tolerance_hz: f64,
    events_by_coord: &[(String, Vec<JumpEvent>)],
) -> ClaimCheck {
    let mut hits = 0;
    let mut total = 0;
    let mut parts = Vec::new();
    for (coord, events) in events_by_coord {
        let mut found = Vec::new();
        for &f in claimed {
            total += 1;
            let nearest = events.iter().min_by(|a, b| {
                (a.frequency_hz - f)
                    .abs()
                    .total_cmp(&(b.frequency_hz - f).abs())
            });
            match nearest {
                Some(e) if (e.frequency_hz - f).abs() <= tolerance_hz => {
                    hits += 1;
                    found.push(format!(
                        "{} Hz found at {:.3} Hz ({:.0} %)",
                        short(f),
                        e.frequency_hz,
                        100.0 * e.relative_change
                    ));
                }
                Some(e) => found.push(format!(
                    "{} Hz not found (nearest jump {:.3} Hz)",
                    short(f),
                    e.frequency_hz
                )),
                None => found.push(format!("{} Hz not found (no jump)", short(f))),
            }
        }
        let all: Vec<String> = events
            .iter()
            .map(|e| format!("{:.3}", e.frequency_hz))
            .collect();
        parts.push(format!(
            "{coord}: {}; up-sweep jumps at {} Hz",
            found.join(", "),
            if all.is_empty() {
                "none".to_string()
            } else {
                summarise_list(&all, 10)
            }
        ));
    }
    let agreement = if hits == total {
        Agreement::Agrees
    } else if hits == 0 {
        Agreement::Disagrees
    } else {
        Agreement::PartlyAgrees
    };
    ClaimCheck {
        claim: text.to_string(),
        finding: format!(
            "{hits} of {total} claimed jumps found within {} Hz. {}",
            short(tolerance_hz),
            parts.join(". ")
        ),
        agreement,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_cover_the_grid() {
        let p = [0.0, 1.0, 2.0, 3.0, 4.0];
        let v = [
            (Verdict::Periodic, Some(1)),
            (Verdict::Periodic, Some(1)),
            (Verdict::Chaotic, None),
            (Verdict::QuasiPeriodic, None),
            (Verdict::Periodic, Some(1)),
        ];
        let b = bands(&p, &v);
        assert_eq!(b.len(), 4);
        assert_eq!(b.iter().map(|b| b.points).sum::<usize>(), 5);
        let irregular = irregular_bands(&p, &v);
        assert_eq!(irregular.len(), 1);
        assert_eq!((irregular[0].index_from, irregular[0].index_to), (2, 3));
        let check = check_bands("x", &p, &v, &[(2.0, 3.0)]);
        assert_eq!(check.agreement, Agreement::Agrees);
        let check = check_bands("x", &p, &v, &[(0.0, 1.0)]);
        assert_eq!(check.agreement, Agreement::Disagrees);
    }

    #[test]
    fn motion_comparison() {
        assert_eq!(
            compare_motion(Expect::Chaotic, Verdict::QuasiPeriodic, None),
            Agreement::PartlyAgrees
        );
        assert_eq!(
            compare_motion(Expect::Period1, Verdict::Periodic, Some(1)),
            Agreement::Agrees
        );
        assert_eq!(
            compare_motion(Expect::Irregular, Verdict::Periodic, Some(3)),
            Agreement::Disagrees
        );
    }
}

//! Whole-body vibration by ISO 2631-1:1997: frequency weightings Wk, Wd, Wf built from the
//! standard's filter definition (Annex A, parameters as in ISO 8041), and the evaluation
//! values of a weighted acceleration: r.m.s., running r.m.s. (linear integration,
//! `tau = 1 s`) and its maximum MTVV, VDV, crest factor, and the comfort reactions of
//! Annex C.
//!
//! Weighting `H(p) = Hh Hl Ht Hs`, `p = j 2 pi f`: band-limiting high pass
//! `1 / (1 + sqrt2 w1/p + (w1/p)^2)` and low pass `1 / (1 + sqrt2 p/w2 + (p/w2)^2)`,
//! acceleration-velocity transition `(1 + p/w3) / (1 + p/(Q4 w4) + (p/w4)^2)`, upward step
//! `(1 + p/(Q5 w5) + (p/w5)^2) / (1 + p/(Q6 w6) + (p/w6)^2) (w5/w6)^2`. A signal is weighted
//! in the frequency domain (real FFT, zero-padded to twice its length so that the filter's
//! response does not wrap around), which applies `H` exactly, phase included.

use std::f64::consts::{SQRT_2, TAU};

use realfft::num_complex::Complex;
use realfft::RealFftPlanner;
use serde::Serialize;

/// A frequency weighting of ISO 2631-1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Weighting {
    /// Vertical (z) acceleration, seated, for health, comfort and perception.
    Wk,
    /// Horizontal (x, y) acceleration.
    Wd,
    /// Vertical acceleration, motion sickness.
    Wf,
}

/// Corner frequencies (Hz) and quality factors of a weighting; `None` for an absent term.
struct FilterParams {
    f1: f64,
    f2: f64,
    f3: Option<f64>,
    f4: f64,
    q4: f64,
    step: Option<(f64, f64, f64, f64)>,
}

impl Weighting {
    fn params(self) -> FilterParams {
        match self {
            Weighting::Wk => FilterParams {
                f1: 0.4,
                f2: 100.0,
                f3: Some(12.5),
                f4: 12.5,
                q4: 0.63,
                step: Some((2.37, 0.91, 3.35, 0.91)),
            },
            Weighting::Wd => FilterParams {
                f1: 0.4,
                f2: 100.0,
                f3: Some(2.0),
                f4: 2.0,
                q4: 0.63,
                step: None,
            },
            Weighting::Wf => FilterParams {
                f1: 0.08,
                f2: 0.63,
                f3: None,
                f4: 0.25,
                q4: 0.86,
                step: Some((0.0625, 0.80, 0.1, 0.80)),
            },
        }
    }

    /// The complex weighting `H(j 2 pi f)` at `f` (Hz); `H(0) = 0`.
    pub fn response(self, f: f64) -> Complex<f64> {
        if f <= 0.0 {
            return Complex::new(0.0, 0.0);
        }
        let one = Complex::new(1.0, 0.0);
        let p = Complex::new(0.0, TAU * f);
        let w = |hz: f64| TAU * hz;
        let k = self.params();
        let (w1, w2, w4) = (w(k.f1), w(k.f2), w(k.f4));
        let high = one / (one + SQRT_2 * w1 / p + (w1 / p) * (w1 / p));
        let low = one / (one + SQRT_2 * p / w2 + (p / w2) * (p / w2));
        let numerator = k.f3.map_or(one, |f3| one + p / w(f3));
        let transition = numerator / (one + p / (k.q4 * w4) + (p / w4) * (p / w4));
        let step = k.step.map_or(one, |(f5, q5, f6, q6)| {
            let (w5, w6) = (w(f5), w(f6));
            (one + p / (q5 * w5) + (p / w5) * (p / w5))
                / (one + p / (q6 * w6) + (p / w6) * (p / w6))
                * (w5 / w6).powi(2)
        });
        high * low * transition * step
    }

    /// `|H|` at `f` (Hz).
    pub fn magnitude(self, f: f64) -> f64 {
        self.response(f).norm()
    }

    /// The weighted signal of `signal` sampled every `dt` seconds.
    pub fn apply(self, signal: &[f64], dt: f64) -> Vec<f64> {
        let n = signal.len();
        if n == 0 {
            return Vec::new();
        }
        let m = 2 * n;
        let mut planner = RealFftPlanner::<f64>::new();
        let forward = planner.plan_fft_forward(m);
        let inverse = planner.plan_fft_inverse(m);
        let mut padded = vec![0.0; m];
        padded[..n].copy_from_slice(signal);
        let mut spectrum = forward.make_output_vec();
        forward
            .process(&mut padded, &mut spectrum)
            .expect("FFT sizes match");
        let df = 1.0 / (m as f64 * dt);
        for (k, c) in spectrum.iter_mut().enumerate() {
            *c *= self.response(k as f64 * df) / m as f64;
        }
        // The Nyquist and DC bins of a real signal's transform must be real.
        spectrum[0].im = 0.0;
        if let Some(last) = spectrum.last_mut() {
            last.im = 0.0;
        }
        let mut out = inverse.make_output_vec();
        inverse
            .process(&mut spectrum, &mut out)
            .expect("FFT sizes match");
        out.truncate(n);
        out
    }
}

/// Evaluation values of a weighted acceleration (m/s^2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct VibrationValues {
    /// Weighted r.m.s. `a_w` (m/s^2) over the whole record.
    pub weighted_rms: f64,
    /// Maximum transient vibration value (m/s^2): the largest running r.m.s. (linear
    /// integration over the last `tau = 1 s`; the whole record when it is shorter).
    pub mtvv: f64,
    /// Vibration dose value `(integral a_w^4 dt)^(1/4)` (m/s^1.75).
    pub vdv: f64,
    /// Largest `|a_w|` (m/s^2).
    pub peak: f64,
    /// Crest factor `peak / a_w` (the standard asks for MTVV and VDV above 9).
    pub crest_factor: f64,
}

/// Running r.m.s. integration time of ISO 2631-1 (s).
pub const RUNNING_RMS_TAU: f64 = 1.0;

/// Running r.m.s. (m/s^2) of `weighted` sampled every `dt` seconds: linear integration over
/// the last `tau = 1 s` (the whole record when it is shorter), one value per sample from the
/// first whole window on.
pub fn running_rms(weighted: &[f64], dt: f64) -> Vec<f64> {
    let n = weighted.len();
    let window = ((RUNNING_RMS_TAU / dt).round() as usize).clamp(1, n.max(1));
    let mut sum = 0.0;
    let mut out = Vec::with_capacity(n.saturating_sub(window) + 1);
    for (i, a) in weighted.iter().enumerate() {
        sum += a * a;
        if i >= window {
            sum -= weighted[i - window] * weighted[i - window];
        }
        if i + 1 >= window {
            out.push((sum.max(0.0) / window as f64).sqrt());
        }
    }
    out
}

/// Evaluation values of the weighted acceleration `weighted` sampled every `dt` seconds.
pub fn vibration_values(weighted: &[f64], dt: f64) -> VibrationValues {
    let n = weighted.len().max(1);
    let mean_square = weighted.iter().map(|a| a * a).sum::<f64>() / n as f64;
    let weighted_rms = mean_square.sqrt();
    let mtvv = running_rms(weighted, dt).into_iter().fold(0.0, f64::max);
    let vdv = (weighted.iter().map(|a| a.powi(4)).sum::<f64>() * dt).powf(0.25);
    let peak = weighted.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    VibrationValues {
        weighted_rms,
        mtvv,
        vdv,
        peak,
        crest_factor: if weighted_rms > 0.0 {
            peak / weighted_rms
        } else {
            0.0
        },
    }
}

/// The comfort reactions of ISO 2631-1 Annex C for an overall weighted r.m.s. `a_w`
/// (m/s^2), as `(lower, upper, reaction)` with bounds in m/s^2. The bands overlap.
pub const COMFORT_BANDS: [(f64, f64, &str); 6] = [
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, f64::INFINITY, "extremely uncomfortable"),
];

/// The likely reaction(s) to `a_w` (m/s^2): every Annex C band holding it, joined by " / "
/// where bands overlap.
pub fn comfort_reaction(a_w: f64) -> String {
    COMFORT_BANDS
        .iter()
        .filter(|(lo, hi, _)| a_w >= *lo && a_w < *hi)
        .map(|(_, _, name)| *name)
        .collect::<Vec<_>>()
        .join(" / ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO 2631-1:1997 Table 3 (Wk, Wd) and Table 4 (Wf): weights times 1000 at the
    /// one-third-octave bands x = -17 (0.02 Hz) ... 26 (400 Hz), computed by the standard at
    /// the nominal centre frequencies.
    const TABLE: &[(i32, f64, f64, f64)] = &[
        // (band number x, Wk, Wd, Wf); NaN where the table gives no value.
        (-17, f64::NAN, f64::NAN, 24.2),
        (-16, f64::NAN, f64::NAN, 37.7),
        (-15, f64::NAN, f64::NAN, 59.7),
        (-14, f64::NAN, f64::NAN, 97.1),
        (-13, f64::NAN, f64::NAN, 157.0),
        (-12, f64::NAN, f64::NAN, 267.0),
        (-11, f64::NAN, f64::NAN, 461.0),
        (-10, 31.2, 62.4, 695.0),
        (-9, 48.6, 97.3, 895.0),
        (-8, 79.0, 158.0, 1006.0),
        (-7, 121.0, 243.0, 992.0),
        (-6, 182.0, 365.0, 854.0),
        (-5, 263.0, 530.0, 619.0),
        (-4, 352.0, 713.0, 384.0),
        (-3, 418.0, 853.0, 224.0),
        (-2, 459.0, 944.0, 116.0),
        (-1, 477.0, 992.0, 53.0),
        (0, 482.0, 1011.0, 23.5),
        (1, 484.0, 1008.0, 9.98),
        (2, 494.0, 968.0, 3.77),
        (3, 531.0, 890.0, 1.55),
        (4, 631.0, 776.0, 0.64),
        (5, 804.0, 642.0, 0.25),
        (6, 967.0, 512.0, 0.097),
        (7, 1039.0, 409.0, f64::NAN),
        (8, 1054.0, 323.0, f64::NAN),
        (9, 1036.0, 253.0, f64::NAN),
        (10, 988.0, 202.0, f64::NAN),
        (11, 902.0, 161.0, f64::NAN),
        (12, 768.0, 125.0, f64::NAN),
        (13, 636.0, 100.0, f64::NAN),
        (14, 513.0, 80.0, f64::NAN),
        (15, 405.0, 63.2, f64::NAN),
        (16, 314.0, 49.4, f64::NAN),
        (17, 246.0, 38.8, f64::NAN),
        (18, 186.0, 29.5, f64::NAN),
        (19, 132.0, 21.1, f64::NAN),
        (20, 88.7, 14.1, f64::NAN),
        (21, 54.0, 8.63, f64::NAN),
        (22, 28.5, 4.55, f64::NAN),
        (23, 15.2, 2.43, f64::NAN),
        (24, 7.9, 1.26, f64::NAN),
        (25, 3.98, 0.64, f64::NAN),
        (26, 1.95, 0.31, f64::NAN),
    ];

    /// The nominal one-third-octave centre frequency of band `x` (Hz), as the tables print
    /// it (IEC 61260 preferred numbers: 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8 per decade).
    fn nominal(x: i32) -> f64 {
        const MANTISSA: [f64; 10] = [1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0];
        let decade = x.div_euclid(10);
        MANTISSA[x.rem_euclid(10) as usize] * 10f64.powi(decade)
    }

    #[test]
    fn weightings_match_the_standard_tables() {
        let mut worst: f64 = 0.0;
        for &(x, wk, wd, wf) in TABLE {
            let f = nominal(x);
            for (weighting, table) in [
                (Weighting::Wk, wk),
                (Weighting::Wd, wd),
                (Weighting::Wf, wf),
            ] {
                if table.is_nan() {
                    continue;
                }
                let ours = 1000.0 * weighting.magnitude(f);
                let db = 20.0 * (ours / table).log10();
                worst = worst.max(db.abs());
                // The tables print 3 significant figures (rounding < 0.05 dB), 2 for the
                // entries below 1 (rounding < 0.2 dB); instruments may deviate far more
                // (ISO 8041 tolerances are of the order of 1 dB).
                let tolerance = if table < 1.0 { 0.2 } else { 0.1 };
                assert!(
                    db.abs() < tolerance,
                    "{weighting:?} at {f:.4} Hz: {ours:.4} vs table {table} ({db:.3} dB)"
                );
            }
        }
        assert!(worst > 0.0);
    }

    #[test]
    fn weighting_a_sine_scales_it_by_the_magnitude() {
        let dt = 1e-3;
        for &f in &[1.0, 3.15, 6.3] {
            let x: Vec<f64> = (0..20_000)
                .map(|i| (TAU * f * i as f64 * dt).sin())
                .collect();
            let y = Weighting::Wk.apply(&x, dt);
            // Away from the ends, the r.m.s. is |H| / sqrt 2.
            let mid = &y[5000..15000];
            let rms = (mid.iter().map(|v| v * v).sum::<f64>() / mid.len() as f64).sqrt();
            let expect = Weighting::Wk.magnitude(f) / SQRT_2;
            assert!(
                (rms / expect - 1.0).abs() < 2e-3,
                "{f} Hz: {rms} vs {expect}"
            );
        }
    }

    #[test]
    fn evaluation_values_of_known_signals() {
        let dt = 1e-3;
        // A constant-amplitude sine: r.m.s. A/sqrt2, MTVV the same, crest sqrt2, VDV
        // (3/8 A^4 T)^(1/4).
        let x: Vec<f64> = (0..10_000)
            .map(|i| 2.0 * (TAU * 5.0 * i as f64 * dt).sin())
            .collect();
        let v = vibration_values(&x, dt);
        assert!((v.weighted_rms - SQRT_2).abs() < 1e-9);
        assert!((v.mtvv - SQRT_2).abs() < 1e-9);
        assert!((v.crest_factor - SQRT_2).abs() < 1e-6);
        assert!((v.vdv - (0.375 * 16.0 * 10.0f64).powf(0.25)).abs() < 1e-6);
        // One second of a burst in ten: MTVV sees the burst, the overall r.m.s. does not.
        let burst: Vec<f64> = (0..10_000)
            .map(|i| if (3000..4000).contains(&i) { 1.0 } else { 0.0 })
            .collect();
        let b = vibration_values(&burst, dt);
        assert!((b.mtvv - 1.0).abs() < 1e-12);
        assert!((b.weighted_rms - 0.1f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn comfort_bands_overlap_as_in_annex_c() {
        assert_eq!(comfort_reaction(0.2), "not uncomfortable");
        assert_eq!(
            comfort_reaction(0.55),
            "a little uncomfortable / fairly uncomfortable"
        );
        assert_eq!(comfort_reaction(3.0), "extremely uncomfortable");
    }
}

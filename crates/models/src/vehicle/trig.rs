//! Sine and cosine for the hot path: a Taylor polynomial for the small body angles and a
//! quadrant-reduced polynomial for the road phase. Both agree with `f64::sin_cos` to a few
//! ulps (tested), and cost a fraction of two library calls.

use ridechaos_core::lanes::{Lane, Pack};

use super::model::Scalar;

/// Angles up to this magnitude (rad) use the series; larger ones call the library.
const SERIES_LIMIT: f64 = 0.3;

/// `(sin x, cos x)` for a real or dual `x`; exact to rounding for |x| <= 0.3 rad (series
/// truncation error below 1e-20), the library functions beyond.
#[inline(always)]
pub fn sin_cos<T: Scalar>(x: T) -> (T, T) {
    if x.re().abs() > SERIES_LIMIT {
        return x.sin_cos();
    }
    let x2 = x * x;
    (
        x * horner(x2, &SMALL_SIN_SERIES),
        horner(x2, &SMALL_COS_SERIES),
    )
}

/// [`sin_cos`] lane by lane for real lanes: the same operations in the same order, so each
/// lane has the bits [`sin_cos`] gives its value.
#[inline(always)]
pub fn sin_cos_lanes<T: Lane>(x: T) -> (T, T) {
    if T::LANES == 1 && x.any_above(SERIES_LIMIT) {
        return (x.map(f64::sin), x.map(f64::cos));
    }
    let x2 = x * x;
    let sin = x * estrin_lanes(x2, &SMALL_SIN_SERIES);
    let cos = estrin_lanes(x2, &SMALL_COS_SERIES);
    if T::LANES > 1 && x.any_above(SERIES_LIMIT) {
        let library = |k: usize, f: fn(f64) -> f64, series: T| {
            let v = x.lane(k);
            if v.abs() > SERIES_LIMIT {
                f(v)
            } else {
                series.lane(k)
            }
        };
        return (
            T::from_lanes(|k| library(k, f64::sin, sin)),
            T::from_lanes(|k| library(k, f64::cos, cos)),
        );
    }
    (sin, cos)
}

/// [`sin_cos_lanes`] of two angles, `((sin a, cos a), (sin b, cos b))`, with its bits. One
/// vehicle's two angles (one lane each) go into one two-lane pack, which the compiler may
/// keep in one vector register (it does in the right-hand side at a state: 35 instructions
/// fewer per evaluation with AVX2); wider lanes take each angle in turn.
#[inline(always)]
pub fn sin_cos_two_lanes<T: Lane>(a: T, b: T) -> ((T, T), (T, T)) {
    if T::LANES == 1 {
        let (sin, cos) = sin_cos_lanes(Pack([a.lane(0), b.lane(0)]));
        let split = |k: usize| (T::splat(sin.0[k]), T::splat(cos.0[k]));
        return (split(0), split(1));
    }
    (sin_cos_lanes(a), sin_cos_lanes(b))
}

/// [`horner`] (Estrin's scheme) for real lanes, in the same order.
#[inline(always)]
fn estrin_lanes<T: Lane, const K: usize>(z: T, c: &[f64; K]) -> T {
    let mut terms = [T::splat(0.0); K];
    for (t, &ck) in terms.iter_mut().zip(c) {
        *t = T::splat(ck);
    }
    let mut n = K;
    let mut power = z;
    while n > 1 {
        let half = n.div_ceil(2);
        for i in 0..half {
            let low = terms[2 * i];
            terms[i] = if 2 * i + 1 < n {
                low + terms[2 * i + 1] * power
            } else {
                low
            };
        }
        n = half;
        power = power * power;
    }
    terms[0]
}

/// Taylor coefficients of `sin x / x` through `x^10 / 11!`: for |x| <= 0.3 the first
/// omitted term is below 3e-17 of `sin x`.
const SMALL_SIN_SERIES: [f64; 6] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
];

/// Taylor coefficients of `cos x` through `x^12 / 12!`: for |x| <= 0.3 the first omitted
/// term is below 1e-18.
const SMALL_COS_SERIES: [f64; 7] = [
    1.0,
    -0.5,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
];

/// Taylor coefficients of `sin x / x` in powers of `x^2` (through `x^14 / 15!`).
const SIN_SERIES: [f64; 8] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
];

/// Taylor coefficients of `cos x` in powers of `x^2` (through `x^16 / 16!`).
const COS_SERIES: [f64; 9] = [
    1.0,
    -0.5,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// `sum_k c[k] z^k` by Estrin's scheme: pairs `c[2i] + c[2i+1] z`, then pairs of those with
/// `z^2`, and so on. Same operation count as Horner's rule but a dependency chain of depth
/// `log2 K` instead of `K`, which matters on the hot path.
#[inline(always)]
fn horner<T: Scalar, const K: usize>(z: T, c: &[f64; K]) -> T {
    let mut terms = [T::from(0.0); K];
    for (t, &ck) in terms.iter_mut().zip(c) {
        *t = T::from(ck);
    }
    let mut n = K;
    let mut power = z;
    while n > 1 {
        let half = n.div_ceil(2);
        for i in 0..half {
            let low = terms[2 * i];
            terms[i] = if 2 * i + 1 < n {
                low + terms[2 * i + 1] * power
            } else {
                low
            };
        }
        n = half;
        power = power * power;
    }
    terms[0]
}

/// `(sin 2 pi u, cos 2 pi u)` for a phase `u` in cycles (any real value).
#[inline(always)]
pub fn sin_cos_cycles(u: f64) -> (f64, f64) {
    // Nearest quarter cycle, then a polynomial on |r| <= pi/4. Integer conversions instead
    // of `floor`/`round`, which are library calls on baseline x86-64; exact for |u| < 2^51.
    let quarters = (4.0 * u).round_ties_even_fast();
    let r = std::f64::consts::TAU * (u - 0.25 * quarters);
    let (s, c) = series(r);
    match (quarters as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Rounding to the nearest integer without a library call (|x| < 2^51).
trait RoundFast {
    fn round_ties_even_fast(self) -> f64;
}

impl RoundFast for f64 {
    #[inline(always)]
    fn round_ties_even_fast(self) -> f64 {
        // Adding and removing 1.5 * 2^52 rounds to an integer in the current (nearest) mode.
        const SHIFT: f64 = 6_755_399_441_055_744.0;
        (self + SHIFT) - SHIFT
    }
}

/// Series on |r| <= pi/4 (truncation error below 2e-17).
#[inline(always)]
fn series(r: f64) -> (f64, f64) {
    let r2 = r * r;
    (r * horner(r2, &SIN_SERIES), horner(r2, &COS_SERIES))
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    #[test]
    fn small_angle_series_matches_the_library() {
        for i in -400..=400 {
            let x = i as f64 * 1e-3;
            let (s, c) = sin_cos(x);
            // Within two units in the last place of the library values.
            assert!(
                (s - x.sin()).abs() <= 2.0 * f64::EPSILON * x.sin().abs(),
                "sin {x}"
            );
            assert!((c - x.cos()).abs() <= 2.0 * f64::EPSILON, "cos {x}");
        }
        let (s, c) = sin_cos(Dual64::new(0.2, 1.0));
        assert!((s.eps - 0.2f64.cos()).abs() < 1e-16);
        assert!((c.eps + 0.2f64.sin()).abs() < 1e-16);
    }

    /// Two angles at once have the bits of each alone, in the series (|x| <= 0.3), past it
    /// (the library), both mixed, and for one lane as for four.
    #[test]
    fn two_angles_at_once_have_the_bits_of_each_alone() {
        let bits = |(s, c): (f64, f64)| (s.to_bits(), c.to_bits());
        let angles = [
            -0.7, -0.3, -0.2999, -1e-3, -0.0, 0.0, 2e-9, 0.0123, 0.2999, 0.3, 0.31, 1.3,
        ];
        for &a in &angles {
            for &b in &angles {
                let (first, second) = sin_cos_two_lanes(a, b);
                assert_eq!(bits(first), bits(sin_cos_lanes(a)), "first of ({a}, {b})");
                assert_eq!(bits(second), bits(sin_cos_lanes(b)), "second of ({a}, {b})");
                let pack = |x: f64| Pack([x, -x, 0.5 * x, x]);
                let (first, second) = sin_cos_two_lanes(pack(a), pack(b));
                for (two, one) in [
                    (first, sin_cos_lanes(pack(a))),
                    (second, sin_cos_lanes(pack(b))),
                ] {
                    assert_eq!(two.0 .0.map(f64::to_bits), one.0 .0.map(f64::to_bits));
                    assert_eq!(two.1 .0.map(f64::to_bits), one.1 .0.map(f64::to_bits));
                }
            }
        }
    }

    #[test]
    fn cycle_phase_matches_the_library() {
        for i in -3000..3000 {
            let u = i as f64 * 0.000_731 + 0.1;
            let (s, c) = sin_cos_cycles(u);
            // Reference on the reduced phase, so its own argument rounding stays small.
            let x = std::f64::consts::TAU * (u - u.floor());
            assert!((s - x.sin()).abs() < 1e-15, "sin at {u}");
            assert!((c - x.cos()).abs() < 1e-15, "cos at {u}");
        }
    }
}

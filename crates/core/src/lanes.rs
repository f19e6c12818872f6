//! Lanes across independent copies of a problem: [`Pack`] holds one `f64` per copy and
//! [`Bundle`] holds `L` states advanced in lock-step by the ordinary integrators.
//!
//! Lane arithmetic is element by element, with the same IEEE operations in the same order as
//! on a single `f64` (no fused multiply-add, no reduction across lanes), so each lane of a
//! computation written for any [`Lane`] type reproduces the single-copy result bit for bit,
//! whatever the lane count or the instruction set the compiler vectorises it with.

use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::state::State;

/// A real number or a pack of independent real numbers (one per lane).
pub trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Number of lanes.
    const LANES: usize;
    /// Every lane equal to `x`.
    fn splat(x: f64) -> Self;
    /// Lane `k`.
    fn lane(self, k: usize) -> f64;
    /// Lane by lane `|x|`.
    fn abs(self) -> Self;
    /// Lane by lane square root.
    fn sqrt(self) -> Self;
    /// Lane by lane `if self >= 0 { a } else { b }` (NaN takes `b`).
    fn select_nonnegative(self, a: Self, b: Self) -> Self;
    /// Lane by lane `if self < 0 { a } else { b }` (NaN takes `b`).
    fn select_negative(self, a: Self, b: Self) -> Self;
    /// Lane by lane `if |self| < limit { 0 } else { value }` (NaN takes `value`).
    fn zero_where_below(self, limit: f64, value: Self) -> Self;
    /// Whether `|x| > limit` in some lane.
    fn any_above(self, limit: f64) -> bool;
    /// Lane by lane `f`.
    fn map(self, f: impl Fn(f64) -> f64) -> Self;
    /// Lane `k` equal to `f(k)`.
    fn from_lanes(f: impl Fn(usize) -> f64) -> Self;
}

impl Lane for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn select_nonnegative(self, a: Self, b: Self) -> Self {
        if self >= 0.0 {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn select_negative(self, a: Self, b: Self) -> Self {
        if self < 0.0 {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn zero_where_below(self, limit: f64, value: Self) -> Self {
        if f64::abs(self) < limit {
            0.0
        } else {
            value
        }
    }
    #[inline(always)]
    fn any_above(self, limit: f64) -> bool {
        f64::abs(self) > limit
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }
    #[inline(always)]
    fn from_lanes(f: impl Fn(usize) -> f64) -> Self {
        f(0)
    }
}

/// `L` independent `f64` values, one per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct Pack<const L: usize>(pub [f64; L]);

impl<const L: usize> Pack<L> {
    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Pack(std::array::from_fn(|k| f(self.0[k], other.0[k])))
    }

    /// All ones in the lanes where `test` holds, all zeros elsewhere.
    #[inline(always)]
    fn mask(self, test: impl Fn(f64) -> bool) -> [u64; L] {
        self.0.map(|x| u64::from(test(x)).wrapping_neg())
    }
}

/// Lane by lane `a` where `mask` is all ones, else `b`: bitwise, without branches, so that
/// the selection stays in vector registers (the selected bits are copied unchanged).
#[inline(always)]
fn blend<const L: usize>(mask: [u64; L], a: Pack<L>, b: Pack<L>) -> Pack<L> {
    Pack(std::array::from_fn(|k| {
        f64::from_bits((a.0[k].to_bits() & mask[k]) | (b.0[k].to_bits() & !mask[k]))
    }))
}

macro_rules! lane_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const L: usize> $trait for Pack<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                self.zip(other, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const L: usize> Neg for Pack<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Pack(self.0.map(|a| -a))
    }
}

impl<const L: usize> Lane for Pack<L> {
    const LANES: usize = L;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Pack([x; L])
    }
    #[inline(always)]
    fn lane(self, k: usize) -> f64 {
        self.0[k]
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Pack(self.0.map(f64::abs))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Pack(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn select_nonnegative(self, a: Self, b: Self) -> Self {
        blend(self.mask(|x| x >= 0.0), a, b)
    }
    #[inline(always)]
    fn select_negative(self, a: Self, b: Self) -> Self {
        blend(self.mask(|x| x < 0.0), a, b)
    }
    #[inline(always)]
    fn zero_where_below(self, limit: f64, value: Self) -> Self {
        blend(self.mask(|x| x.abs() < limit), Pack::splat(0.0), value)
    }
    #[inline(always)]
    fn any_above(self, limit: f64) -> bool {
        self.0.iter().fold(false, |any, x| any | (x.abs() > limit))
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Pack(self.0.map(f))
    }
    #[inline(always)]
    fn from_lanes(f: impl Fn(usize) -> f64) -> Self {
        Pack(std::array::from_fn(f))
    }
}

/// `L` states of `N` components advanced in lock-step, stored component-major (component
/// `i` of every lane is contiguous), so that the integrators' component-wise linear
/// combinations act on every lane at once.
///
/// The divergence check of the integration loop passes while any lane is bounded: a lane
/// that diverges (its values may become infinite or NaN) never affects the others, and
/// [`crate::simulation::simulate_lanes`] reports it as diverged on its own.
///
/// Aligned to a cache line, so that no pack of four lanes straddles two lines (the
/// components start at offset 0, so [`State::as_slice`] sees them unchanged).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Bundle<const N: usize, const L: usize>(pub [Pack<L>; N]);

impl<const N: usize, const L: usize> Bundle<N, L> {
    /// Lanes `states[k]`; lanes beyond `states.len()` repeat the last state.
    pub fn from_lanes(states: &[[f64; N]]) -> Self {
        let last = states.len().saturating_sub(1);
        Bundle(std::array::from_fn(|i| {
            Pack(std::array::from_fn(|k| {
                states.get(k).map_or(states[last][i], |s| s[i])
            }))
        }))
    }

    /// The state of lane `k`.
    #[inline]
    pub fn lane(&self, k: usize) -> [f64; N] {
        std::array::from_fn(|i| self.0[i].0[k])
    }

    /// Lane by lane, whether every component is finite and at most `bound` in magnitude
    /// (component by component, so that the test runs on every lane at once).
    #[inline(always)]
    pub fn bounded_lanes(&self, bound: f64) -> [bool; L] {
        let mut bounded = [true; L];
        for component in &self.0 {
            for (ok, v) in bounded.iter_mut().zip(&component.0) {
                *ok &= v.abs() <= bound;
            }
        }
        bounded
    }
}

impl<const N: usize, const L: usize> State for Bundle<N, L> {
    #[inline]
    fn zero() -> Self {
        Bundle([Pack([0.0; L]); N])
    }
    #[inline]
    fn as_slice(&self) -> &[f64] {
        // SAFETY: `Pack<L>` is a transparent `[f64; L]`, so `[Pack<L>; N]` is `N * L`
        // contiguous `f64`s.
        unsafe { std::slice::from_raw_parts(self.0.as_ptr().cast::<f64>(), N * L) }
    }
    #[inline]
    fn as_mut_slice(&mut self) -> &mut [f64] {
        // SAFETY: as in `as_slice`.
        unsafe { std::slice::from_raw_parts_mut(self.0.as_mut_ptr().cast::<f64>(), N * L) }
    }
    /// Bounded while any lane is: lanes diverge on their own.
    #[inline(always)]
    fn is_bounded_by(&self, bound: f64) -> bool {
        self.bounded_lanes(bound).iter().any(|&ok| ok)
    }
}

/// A state of `L` lanes that tells, lane by lane, whether it stayed bounded, so that a lane
/// leaving the divergence bound is reported on its own while the others go on.
pub trait LaneState<const L: usize>: State {
    /// Lane by lane, whether every component is finite and at most `bound` in magnitude.
    fn bounded_lanes(&self, bound: f64) -> [bool; L];
}

impl<const N: usize, const L: usize> LaneState<L> for Bundle<N, L> {
    #[inline(always)]
    fn bounded_lanes(&self, bound: f64) -> [bool; L] {
        Bundle::bounded_lanes(self, bound)
    }
}

/// `L` states of `N` components, each with one tangent vector, advanced in lock-step: row 0
/// holds the states (lane by lane, as a [`Bundle`]), row 1 the tangent vectors. Lane `k` is
/// the [`TangentState<N, 2>`](crate::state::TangentState) of copy `k` that the
/// [`Variational`](crate::Variational) system carries for one tangent vector, component
/// for component, so the integrators combine each lane exactly as they combine it alone.
/// Aligned to a cache line, as a [`Bundle`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct TangentLanes<const N: usize, const L: usize>(pub [[Pack<L>; N]; 2]);

impl<const N: usize, const L: usize> TangentLanes<N, L> {
    /// Lane `k`: state `states[k]` with tangent vector `vectors[k]`; lanes beyond
    /// `states.len()` repeat the last.
    pub fn from_lanes(states: &[[f64; N]], vectors: &[[f64; N]]) -> Self {
        TangentLanes([Bundle::from_lanes(states).0, Bundle::from_lanes(vectors).0])
    }

    /// The state of lane `k`.
    #[inline]
    pub fn state(&self, k: usize) -> [f64; N] {
        std::array::from_fn(|i| self.0[0][i].0[k])
    }

    /// The tangent vector of lane `k`.
    #[inline]
    pub fn vector(&self, k: usize) -> [f64; N] {
        std::array::from_fn(|i| self.0[1][i].0[k])
    }

    /// Replace the tangent vector of lane `k`.
    #[inline]
    pub fn set_vector(&mut self, k: usize, v: &[f64; N]) {
        for (component, x) in self.0[1].iter_mut().zip(v) {
            component.0[k] = *x;
        }
    }
}

impl<const N: usize, const L: usize> State for TangentLanes<N, L> {
    #[inline]
    fn zero() -> Self {
        TangentLanes([[Pack([0.0; L]); N]; 2])
    }
    #[inline]
    fn as_slice(&self) -> &[f64] {
        // SAFETY: `Pack<L>` is a transparent `[f64; L]`, so `[[Pack<L>; N]; 2]` is
        // `2 * N * L` contiguous `f64`s.
        unsafe { std::slice::from_raw_parts(self.0.as_ptr().cast::<f64>(), 2 * N * L) }
    }
    #[inline]
    fn as_mut_slice(&mut self) -> &mut [f64] {
        // SAFETY: as in `as_slice`.
        unsafe { std::slice::from_raw_parts_mut(self.0.as_mut_ptr().cast::<f64>(), 2 * N * L) }
    }
    /// Bounded while any lane is: lanes diverge on their own.
    #[inline(always)]
    fn is_bounded_by(&self, bound: f64) -> bool {
        self.bounded_lanes(bound).iter().any(|&ok| ok)
    }
}

impl<const N: usize, const L: usize> LaneState<L> for TangentLanes<N, L> {
    #[inline(always)]
    fn bounded_lanes(&self, bound: f64) -> [bool; L] {
        let mut bounded = [true; L];
        for component in self.0.as_flattened() {
            for (ok, v) in bounded.iter_mut().zip(&component.0) {
                *ok &= v.abs() <= bound;
            }
        }
        bounded
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_are_independent_and_match_scalar_bits() {
        let a = Pack([1.5, -2.0, f64::NAN, 0.1]);
        let b = Pack([0.3, 7.0, 1.0, 3.0]);
        let c = (a * b + a) / b - a.sqrt();
        for k in [0, 1, 3] {
            let (x, y) = (a.0[k], b.0[k]);
            let expect = (x * y + x) / y - x.sqrt();
            assert_eq!(c.0[k].to_bits(), expect.to_bits(), "lane {k}");
        }
        assert!(c.0[2].is_nan());
        let s = Pack([1.0, -1.0, f64::NAN, 0.0]).select_nonnegative(Pack::splat(1.0), b);
        assert_eq!(
            s.0.map(f64::to_bits),
            [1.0, 7.0, 1.0, 1.0].map(f64::to_bits)
        );
    }

    #[test]
    fn mask_selections_follow_the_scalar_comparisons_bit_for_bit() {
        // Signed zeros, a subnormal, NaN and infinities: each lane must take exactly the
        // operand the scalar `if` takes, with its bits unchanged.
        let x = Pack([
            -0.0,
            0.0,
            4.9e-324,
            -f64::NAN,
            f64::NEG_INFINITY,
            -2.5,
            3.0,
            f64::MAX,
        ]);
        let a = Pack([-0.0, f64::NAN, -1.0, 2.0, 3.0, -4.0, 5.0, 6.0]);
        let b = Pack([7.0, -8.0, 9.0, -0.0, 1e-310, f64::INFINITY, -3.0, 0.5]);
        let bits = |p: Pack<8>| p.0.map(f64::to_bits);
        for k in 0..8 {
            let (xs, a_s, bs) = (x.0[k], a.0[k], b.0[k]);
            let scalar = [
                xs.select_nonnegative(a_s, bs),
                xs.select_negative(a_s, bs),
                xs.zero_where_below(f64::MIN_POSITIVE, bs),
            ];
            let lanes = [
                x.select_nonnegative(a, b),
                x.select_negative(a, b),
                x.zero_where_below(f64::MIN_POSITIVE, b),
            ];
            for (s, l) in scalar.iter().zip(lanes) {
                assert_eq!(s.to_bits(), bits(l)[k], "lane {k}");
            }
        }
        assert_eq!(
            bits(x.zero_where_below(f64::MIN_POSITIVE, b)),
            bits(Pack([
                0.0,
                0.0,
                0.0,
                -0.0,
                1e-310,
                f64::INFINITY,
                -3.0,
                0.5
            ]))
        );
        assert_eq!(
            bits(x.select_negative(a, b)),
            bits(Pack([7.0, -8.0, 9.0, -0.0, 3.0, -4.0, -3.0, 0.5]))
        );
    }

    #[test]
    fn tangent_lanes_hold_each_lane_as_its_state_and_vector() {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mut x = TangentLanes::<2, 3>::from_lanes(&[[1.0, 2.0], [3.0, 4.0]], &[[5.0, 6.0]]);
        assert_eq!(bits(&x.state(1)), bits(&[3.0, 4.0]));
        assert_eq!(bits(&x.state(2)), bits(&[3.0, 4.0]));
        assert_eq!(bits(&x.vector(2)), bits(&[5.0, 6.0]));
        // Storage: row 0 component-major, then row 1.
        assert_eq!(
            bits(x.as_slice()),
            bits(&[1.0, 3.0, 3.0, 2.0, 4.0, 4.0, 5.0, 5.0, 5.0, 6.0, 6.0, 6.0])
        );
        x.set_vector(0, &[7.0, f64::NAN]);
        assert_eq!(bits(&x.vector(1)), bits(&[5.0, 6.0]));
        assert_eq!(x.bounded_lanes(1e10), [false, true, true]);
        x.0[0][0].0[1] = 2e10;
        assert_eq!(x.bounded_lanes(1e10), [false, false, true]);
        assert!(x.is_bounded_by(1e10));
        x.0[1][1].0[2] = f64::INFINITY;
        assert!(!x.is_bounded_by(1e10));
    }

    #[test]
    fn a_bundle_stays_bounded_while_one_lane_is() {
        let mut x = Bundle::<2, 3>::from_lanes(&[[1.0, 2.0], [3.0, 4.0]]);
        assert_eq!(x.lane(2).map(f64::to_bits), [3.0f64, 4.0].map(f64::to_bits));
        x.0[1].0[0] = f64::NAN;
        x.0[0].0[1] = 1e12;
        assert_eq!(x.bounded_lanes(1e10), [false, false, true]);
        assert!(x.is_bounded_by(1e10));
        x.0[0].0[2] = f64::INFINITY;
        assert!(!x.is_bounded_by(1e10));
    }
}

//! State vectors: fixed-size arrays of `f64` that integrators combine linearly.

/// A state an integrator can advance: a fixed number of `f64` components stored contiguously.
///
/// Integrators only ever need linear combinations and a view of the components, so this trait
/// is all they see. It is implemented for `[f64; N]` (the state of an ODE) and for
/// [`TangentState`] (a state together with tangent vectors).
pub trait State: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// The state whose every component is zero.
    fn zero() -> Self;
    /// The components, in storage order.
    fn as_slice(&self) -> &[f64];
    /// The components, mutable.
    fn as_mut_slice(&mut self) -> &mut [f64];

    /// `self + a * x`, component by component.
    #[inline]
    fn add_scaled(&self, a: f64, x: &Self) -> Self {
        let mut out = *self;
        for (o, xi) in out.as_mut_slice().iter_mut().zip(x.as_slice()) {
            *o += a * xi;
        }
        out
    }

    /// `out = self + a * x`, component by component (no temporary state).
    #[inline(always)]
    fn add_scaled_into(&self, a: f64, x: &Self, out: &mut Self) {
        let (y, x) = (self.as_slice(), x.as_slice());
        for (i, o) in out.as_mut_slice().iter_mut().enumerate() {
            *o = y[i] + a * x[i];
        }
    }

    /// Whether every component is finite and no larger in magnitude than `bound`.
    #[inline]
    fn is_bounded_by(&self, bound: f64) -> bool {
        // Branch-free (and so vectorisable): NaN compares false.
        self.as_slice()
            .iter()
            .fold(true, |ok, v| ok & (v.abs() <= bound))
    }
}

impl<const N: usize> State for [f64; N] {
    #[inline]
    fn zero() -> Self {
        [0.0; N]
    }
    #[inline]
    fn as_slice(&self) -> &[f64] {
        self
    }
    #[inline]
    fn as_mut_slice(&mut self) -> &mut [f64] {
        self
    }
    #[inline]
    fn add_scaled(&self, a: f64, x: &Self) -> Self {
        // Built in place: no copy of `self` first (a 176-byte copy is a library call).
        std::array::from_fn(|i| self[i] + a * x[i])
    }
}

/// A state that starts on a cache line (64 bytes), wherever its holder lies: for the states
/// written at every step (a stepper's states and slopes, the running extremes). Under
/// AVX-512 the vehicle's 1000-period trajectory from the command line took 9 % longer at
/// six of the eight 8-byte offsets of its stepper within a line than at the other two, and
/// 7 % longer at some offsets of the extremes; which ones a build got followed unrelated
/// code. Aligned, every build gets the fast ones (and the same bits).
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub(crate) struct Line<X>(pub(crate) X);

/// A base state of dimension `N` with `M - 1` tangent vectors, stored as `M` rows.
///
/// Row 0 is the point on the trajectory, rows `1..M` are tangent (variational) vectors that
/// evolve with the linearised flow. Used by the Lyapunov analyses through
/// [`crate::Variational`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TangentState<const N: usize, const M: usize>(pub [[f64; N]; M]);

impl<const N: usize, const M: usize> TangentState<N, M> {
    /// The point on the trajectory.
    #[inline]
    pub fn base(&self) -> &[f64; N] {
        &self.0[0]
    }
    /// Tangent vector `i` (0-based).
    #[inline]
    pub fn vector(&self, i: usize) -> &[f64; N] {
        &self.0[i + 1]
    }
    /// Tangent vector `i` (0-based), mutable.
    #[inline]
    pub fn vector_mut(&mut self, i: usize) -> &mut [f64; N] {
        &mut self.0[i + 1]
    }
}

impl<const N: usize, const M: usize> State for TangentState<N, M> {
    #[inline]
    fn zero() -> Self {
        TangentState([[0.0; N]; M])
    }
    #[inline]
    fn as_slice(&self) -> &[f64] {
        self.0.as_flattened()
    }
    #[inline]
    fn as_mut_slice(&mut self) -> &mut [f64] {
        self.0.as_flattened_mut()
    }
}

/// Euclidean norm of the first `dim` components of `v`.
#[inline]
pub fn norm(v: &[f64], dim: usize) -> f64 {
    v[..dim].iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn add_scaled_combines_componentwise() {
        let a = [1.0, 2.0, 3.0];
        let b = [0.5, -1.0, 2.0];
        let c = a.add_scaled(2.0, &b);
        for (x, e) in c.iter().zip([2.0, 0.0, 7.0]) {
            assert!((x - e).abs() < 1e-15);
        }
    }

    #[test]
    fn tangent_state_flattens_rows_in_order() {
        let s = TangentState([[1.0, 2.0], [3.0, 4.0]]);
        let flat: Vec<u64> = s.as_slice().iter().map(|x| x.to_bits()).collect();
        let expect: Vec<u64> = [1.0f64, 2.0, 3.0, 4.0]
            .iter()
            .map(|x| x.to_bits())
            .collect();
        assert_eq!(flat, expect);
        assert!((s.vector(0)[0] - 3.0).abs() < 1e-15 && (s.vector(0)[1] - 4.0).abs() < 1e-15);
    }

    #[test]
    fn bound_check_rejects_nan_and_large_values() {
        assert!([1.0, -2.0].is_bounded_by(10.0));
        assert!(![1.0, f64::NAN].is_bounded_by(10.0));
        assert!(![1.0, 11.0].is_bounded_by(10.0));
    }
}

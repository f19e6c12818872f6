//! Dynamical systems: the right-hand side of `y' = f(t, y)` and its linearisation.

use crate::state::{State, TangentState};

/// An ordinary differential equation `y' = f(t, y)`.
///
/// Time is in seconds for every system of this crate; a forced system reports its forcing
/// period so that stroboscopic sections and per-period renormalisation can be placed.
pub trait System: Sync {
    /// The state type the integrators advance.
    type State: State;

    /// The right-hand side `f(t, y)`.
    fn rhs(&self, t: f64, y: &Self::State) -> Self::State;

    /// The right-hand side written into `out`; override to avoid the copy of a returned
    /// state on the hot path (large states are copied by a library call).
    #[inline]
    fn rhs_into(&self, t: f64, y: &Self::State, out: &mut Self::State) {
        *out = self.rhs(t, y);
    }

    /// `f(t, y + a k)` written into `out`: the right-hand side at a Runge-Kutta stage. By
    /// default the stage's state `y + a k` is formed in `probe` (scratch space), component by
    /// component, and read back. Override to form it inside the right-hand side, where it
    /// need not go through memory (the vehicle's: see `README.md`, Benchmarks); the bits must be
    /// those of the default.
    #[inline(always)]
    fn rhs_at_stage_into(
        &self,
        t: f64,
        y: &Self::State,
        a: f64,
        k: &Self::State,
        probe: &mut Self::State,
        out: &mut Self::State,
    ) {
        y.add_scaled_into(a, k, probe);
        self.rhs_into(t, probe, out);
    }

    /// Number of active components (a model may store fewer than the state's capacity).
    fn dim(&self) -> usize {
        Self::State::zero().as_slice().len()
    }

    /// Period of the external forcing in seconds, `None` for an autonomous system.
    fn forcing_period(&self) -> Option<f64> {
        None
    }

    /// Whether [`integrate`](crate::integrate::integrate) compiles its loop for this system
    /// also for AVX2 and AVX-512, chosen at run time ([`crate::isa`]: the same bits). Worth
    /// it for a costly right-hand side such as the vehicle's; a small one (the validation
    /// problems) keeps the baseline loop alone, which is compiled once instead of three
    /// times in every analysis that integrates it.
    const WIDE_INSTRUCTIONS: bool = true;
}

/// A system whose Jacobian-vector product `J(t, y) v = (df/dy)(t, y) v` is available.
///
/// The active components must come first: components `dim()..N` of `f` and of `J v` are zero,
/// so tangent vectors started in the active subspace stay there.
pub trait Linearized<const N: usize>: System<State = [f64; N]> {
    /// `J(t, y) v`.
    fn jvp(&self, t: f64, y: &[f64; N], v: &[f64; N]) -> [f64; N];

    /// `f(t, y)` and `J(t, y) v_i` for every `i` at once; override to share work.
    fn rhs_and_jvps(
        &self,
        t: f64,
        y: &[f64; N],
        vs: &[[f64; N]],
        out: &mut [[f64; N]],
    ) -> [f64; N] {
        for (o, v) in out.iter_mut().zip(vs) {
            *o = self.jvp(t, y, v);
        }
        self.rhs(t, y)
    }

    /// [`Linearized::rhs_and_jvps`] with `f` written into `f_out`; override to avoid the
    /// copy of a returned state on the hot path.
    #[inline]
    fn rhs_and_jvps_into(
        &self,
        t: f64,
        y: &[f64; N],
        vs: &[[f64; N]],
        f_out: &mut [f64; N],
        out: &mut [[f64; N]],
    ) {
        *f_out = self.rhs_and_jvps(t, y, vs, out);
    }
}

/// The variational system: a trajectory of `system` with `vectors` tangent vectors
/// (at most `M - 1`) transported by the linearised flow.
pub struct Variational<'a, S, const N: usize, const M: usize> {
    /// The underlying system.
    pub system: &'a S,
    /// Number of tangent vectors carried (rows `1..=vectors` of the state).
    pub vectors: usize,
}

impl<'a, S: Linearized<N>, const N: usize, const M: usize> Variational<'a, S, N, M> {
    /// Carry `vectors` tangent vectors (clamped to `M - 1`).
    pub fn new(system: &'a S, vectors: usize) -> Self {
        Variational {
            system,
            vectors: vectors.min(M - 1),
        }
    }
}

impl<S: Linearized<N>, const N: usize, const M: usize> System for Variational<'_, S, N, M> {
    type State = TangentState<N, M>;

    #[inline]
    fn rhs(&self, t: f64, y: &Self::State) -> Self::State {
        let mut out = TangentState::<N, M>::zero();
        let (head, tail) = out.0.split_at_mut(1);
        let k = self.vectors;
        head[0] = self
            .system
            .rhs_and_jvps(t, &y.0[0], &y.0[1..=k], &mut tail[..k]);
        out
    }

    /// As [`System::rhs`], written in place (a returned state of `M` rows would be copied).
    #[inline]
    fn rhs_into(&self, t: f64, y: &Self::State, out: &mut Self::State) {
        let (head, tail) = out.0.split_at_mut(1);
        let k = self.vectors;
        let (carried, unused) = tail.split_at_mut(k);
        self.system
            .rhs_and_jvps_into(t, &y.0[0], &y.0[1..=k], &mut head[0], carried);
        for row in unused {
            *row = [0.0; N];
        }
    }

    fn dim(&self) -> usize {
        self.system.dim() * (self.vectors + 1)
    }

    fn forcing_period(&self) -> Option<f64> {
        self.system.forcing_period()
    }

    const WIDE_INSTRUCTIONS: bool = S::WIDE_INSTRUCTIONS;
}

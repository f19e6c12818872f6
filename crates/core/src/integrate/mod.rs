//! Time integration: steppers (one step of a method) driven by one loop, [`integrate`].
//!
//! A [`Stepper`] knows how to take one step and how to interpolate inside the step it just
//! took ([`DenseOutput`]). [`integrate`] owns the loop: it steps up to `t_end`, checks for
//! divergence and hands every accepted step to an [`Observer`]
//! (recording, stroboscopic sampling, section crossing...). Analyses that must change the
//! state between segments (Lyapunov renormalisation) call [`integrate`] segment by segment and
//! [`Stepper::reset`] in between.

mod choice;
mod dop853;
mod rk4;

pub use choice::{AnyStepper, Integrator};
pub use dop853::{Dop853, Dop853Settings};
pub use rk4::Rk4;

use crate::error::IntegrationError;
use crate::observe::{Control, Observer};
use crate::state::State;
use crate::system::System;

/// Any state component larger than this (or non-finite) means the simulation diverged.
pub const DIVERGENCE_BOUND: f64 = 1e10;

/// Interpolation inside the last step taken.
pub trait DenseOutput<X> {
    /// The state at time `t`, which must lie in the last step `[t_prev, t]`.
    fn at(&self, t: f64) -> X;
}

/// One accepted step, as observers see it.
pub struct Step<'a, X> {
    /// Start of the step (s).
    pub t_prev: f64,
    /// State at the start of the step.
    pub y_prev: &'a X,
    /// End of the step (s).
    pub t: f64,
    /// State at the end of the step.
    pub y: &'a X,
    /// Interpolant valid on `[t_prev, t]`.
    pub dense: &'a dyn DenseOutput<X>,
}

impl<X: State> Step<'_, X> {
    /// The state at `t` in `[t_prev, t]`: an end point when `t` is within `tol` of it,
    /// otherwise the stepper's interpolant.
    pub fn state_at(&self, t: f64, tol: f64) -> X {
        if (t - self.t).abs() <= tol {
            *self.y
        } else if (t - self.t_prev).abs() <= tol {
            *self.y_prev
        } else {
            self.dense.at(t)
        }
    }
}

/// Counters of the work an integration did.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct StepStats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps (adaptive methods).
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
}

/// One step of an integration method, plus interpolation inside that step.
pub trait Stepper<S: System>: DenseOutput<S::State> {
    /// Current time (s).
    fn t(&self) -> f64;
    /// Current state.
    fn y(&self) -> &S::State;
    /// Start of the last step (s).
    fn t_prev(&self) -> f64;
    /// State at the start of the last step.
    fn y_prev(&self) -> &S::State;
    /// The step size the next step would use (s).
    fn step_size(&self) -> f64;
    /// Take one step, never beyond `t_limit`.
    fn step(&mut self, system: &S, t_limit: f64) -> Result<(), IntegrationError>;
    /// Replace the current state (for example after renormalising tangent vectors).
    fn reset(&mut self, t: f64, y: S::State);
    /// Work counters so far.
    fn stats(&self) -> StepStats;
}

/// How an integration segment ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// `t_end` was reached.
    Reached,
    /// An observer asked to stop at this time (s).
    Stopped(f64),
}

/// Integrate `system` with `stepper` from its current time up to `t_end`, handing every
/// accepted step to `observer`. The one integration loop of the project, compiled three
/// times: for the baseline instruction set and, chosen at run time where the processor has
/// them, for AVX2 and for AVX-512 (see [`crate::isa`]: the same bits); for the baseline
/// alone where the system asks for it ([`System::WIDE_INSTRUCTIONS`]). The stepper and the
/// observers are inlined into it; a right-hand side that is not inlined keeps its own
/// choice.
#[inline(always)]
pub fn integrate<S, St, O>(
    system: &S,
    stepper: &mut St,
    t_end: f64,
    observer: &mut O,
) -> Result<Outcome, IntegrationError>
where
    S: System,
    St: Stepper<S>,
    O: Observer<S::State> + ?Sized,
{
    #[cfg(target_arch = "x86_64")]
    if S::WIDE_INSTRUCTIONS && crate::isa::avx512() {
        // SAFETY: the processor has AVX-512F and AVX-512VL.
        return unsafe { integrate_avx512(system, stepper, t_end, observer) };
    }
    #[cfg(target_arch = "x86_64")]
    if S::WIDE_INSTRUCTIONS && crate::isa::avx2() {
        // SAFETY: the processor has AVX2.
        return unsafe { integrate_avx2(system, stepper, t_end, observer) };
    }
    integration_loop(system, stepper, t_end, observer)
}

/// [`integration_loop`] compiled for the instruction sets `$features`, as `$name`.
macro_rules! integration_loop_for {
    ($(#[$doc:meta])* $name:ident, $features:literal) => {
        $(#[$doc])*
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        unsafe fn $name<S, St, O>(
            system: &S,
            stepper: &mut St,
            t_end: f64,
            observer: &mut O,
        ) -> Result<Outcome, IntegrationError>
        where
            S: System,
            St: Stepper<S>,
            O: Observer<S::State> + ?Sized,
        {
            integration_loop(system, stepper, t_end, observer)
        }
    };
}

integration_loop_for!(
    /// [`integration_loop`] compiled for AVX2.
    integrate_avx2,
    "avx2"
);
integration_loop_for!(
    /// [`integration_loop`] compiled for AVX-512 (F and VL: 32 vector registers).
    integrate_avx512,
    "avx512f,avx512vl"
);

/// The body of [`integrate`].
#[inline(always)]
fn integration_loop<S, St, O>(
    system: &S,
    stepper: &mut St,
    t_end: f64,
    observer: &mut O,
) -> Result<Outcome, IntegrationError>
where
    S: System,
    St: Stepper<S>,
    O: Observer<S::State> + ?Sized,
{
    loop {
        if stepper.t() + 1e-9 * stepper.step_size().abs() >= t_end {
            return Ok(Outcome::Reached);
        }
        stepper.step(system, t_end)?;
        if !stepper.y().is_bounded_by(DIVERGENCE_BOUND) {
            return Err(IntegrationError::Diverged {
                t: stepper.t(),
                bound: DIVERGENCE_BOUND,
            });
        }
        let step = Step {
            t_prev: stepper.t_prev(),
            y_prev: stepper.y_prev(),
            t: stepper.t(),
            y: stepper.y(),
            dense: stepper,
        };
        if observer.on_step(&step) == Control::Stop {
            return Ok(Outcome::Stopped(stepper.t()));
        }
    }
}

//! The integrator chosen at run time: RK4 with a fixed number of steps per forcing period,
//! or adaptive DOP853, behind one [`Stepper`] type.

use serde::{Deserialize, Serialize};

use super::{DenseOutput, Dop853, Dop853Settings, Rk4, StepStats, Stepper};
use crate::error::IntegrationError;
use crate::state::State;
use crate::system::System;

/// Which integration method, with its settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "lowercase", deny_unknown_fields)]
pub enum Integrator {
    /// Classical RK4 with `steps_per_period` steps per forcing period (or per time unit for
    /// an autonomous system), refined if a maximum step size demands it.
    Rk4 {
        /// Steps per forcing period.
        steps_per_period: u32,
    },
    /// Dormand-Prince 8(5,3) with the given tolerances.
    Dop853 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

impl Default for Integrator {
    fn default() -> Self {
        Integrator::Rk4 {
            steps_per_period: 200,
        }
    }
}

impl Integrator {
    /// RK4 steps per period actually used: at least `steps_per_period`, and enough that no
    /// step exceeds `max_step` (s).
    pub fn rk4_steps(steps_per_period: u32, period: f64, max_step: f64) -> u64 {
        let needed = if max_step.is_finite() && max_step > 0.0 {
            (period / max_step).ceil() as u64
        } else {
            0
        };
        (steps_per_period as u64).max(needed).max(1)
    }

    /// A stepper starting at `(t0, y0)` for a system whose time scale is `period` (s): the
    /// forcing period, or 1 for an autonomous system. `max_step` (s) bounds every step
    /// (`f64::INFINITY` for no bound).
    pub fn stepper<X: State>(&self, t0: f64, y0: X, period: f64, max_step: f64) -> AnyStepper<X> {
        match *self {
            Integrator::Rk4 { steps_per_period } => {
                let steps = Self::rk4_steps(steps_per_period, period, max_step);
                AnyStepper::Rk4(Rk4::new(t0, y0, period / steps as f64))
            }
            Integrator::Dop853 { rtol, atol } => AnyStepper::Dop853(Dop853::new(
                t0,
                y0,
                Dop853Settings {
                    rtol,
                    atol,
                    h_max: max_step,
                    ..Dop853Settings::default()
                },
            )),
        }
    }
}

/// A stepper of either method (static dispatch through a `match`).
#[derive(Debug, Clone)]
pub enum AnyStepper<X: State> {
    /// Fixed-step RK4.
    Rk4(Rk4<X>),
    /// Adaptive DOP853.
    Dop853(Dop853<X>),
}

impl<X: State> DenseOutput<X> for AnyStepper<X> {
    #[inline]
    fn at(&self, t: f64) -> X {
        match self {
            AnyStepper::Rk4(s) => s.at(t),
            AnyStepper::Dop853(s) => s.at(t),
        }
    }
}

impl<S: System> Stepper<S> for AnyStepper<S::State> {
    #[inline]
    fn t(&self) -> f64 {
        match self {
            AnyStepper::Rk4(s) => Stepper::<S>::t(s),
            AnyStepper::Dop853(s) => Stepper::<S>::t(s),
        }
    }
    #[inline]
    fn y(&self) -> &S::State {
        match self {
            AnyStepper::Rk4(s) => Stepper::<S>::y(s),
            AnyStepper::Dop853(s) => Stepper::<S>::y(s),
        }
    }
    #[inline]
    fn t_prev(&self) -> f64 {
        match self {
            AnyStepper::Rk4(s) => Stepper::<S>::t_prev(s),
            AnyStepper::Dop853(s) => Stepper::<S>::t_prev(s),
        }
    }
    #[inline]
    fn y_prev(&self) -> &S::State {
        match self {
            AnyStepper::Rk4(s) => Stepper::<S>::y_prev(s),
            AnyStepper::Dop853(s) => Stepper::<S>::y_prev(s),
        }
    }
    #[inline]
    fn step_size(&self) -> f64 {
        match self {
            AnyStepper::Rk4(s) => Stepper::<S>::step_size(s),
            AnyStepper::Dop853(s) => Stepper::<S>::step_size(s),
        }
    }
    #[inline(always)]
    fn step(&mut self, system: &S, t_limit: f64) -> Result<(), IntegrationError> {
        match self {
            AnyStepper::Rk4(s) => s.step(system, t_limit),
            AnyStepper::Dop853(s) => s.step(system, t_limit),
        }
    }
    fn reset(&mut self, t: f64, y: S::State) {
        match self {
            AnyStepper::Rk4(s) => Stepper::<S>::reset(s, t, y),
            AnyStepper::Dop853(s) => Stepper::<S>::reset(s, t, y),
        }
    }
    fn stats(&self) -> StepStats {
        match self {
            AnyStepper::Rk4(s) => Stepper::<S>::stats(s),
            AnyStepper::Dop853(s) => Stepper::<S>::stats(s),
        }
    }
}

//! Numerical core of ridechaos: integrators, observers and chaos analyses for any system
//! `y' = f(t, y)`, independent of the vehicle models.
//!
//! # Conventions
//! - Time is in seconds; a forced system reports its forcing period `T` (s) through
//!   [`System::forcing_period`].
//! - The state is a fixed-size array; the first [`System::dim`] components are active.
//! - One integration loop, [`integrate::integrate`], drives any [`integrate::Stepper`] and
//!   hands each accepted step to an [`observe::Observer`].

pub mod analysis;
pub mod error;
pub mod integrate;
pub mod isa;
pub mod lanes;
pub mod observe;
pub mod periodic;
pub mod problems;
pub mod simulation;
pub mod state;
pub mod sweep;
pub mod system;

pub use error::IntegrationError;
pub use state::{State, TangentState};
pub use system::{Linearized, System, Variational};

//! Vehicle ride models for ridechaos.
//!
//! Each model lives in its own module and implements the core's
//! [`System`](ridechaos_core::System) and [`Linearized`](ridechaos_core::Linearized) traits;
//! [`MODELS`] lists them.

pub mod vehicle;

/// One line per model: name and description.
pub const MODELS: &[(&str, &str)] = &[(
    "full-vehicle",
    "nonlinear full-vehicle model with 0-4 passengers (7-11 DOF) on the paper's phased sinusoid or roads along the distance (ISO 8608, bumps, measured profiles), bilateral or unilateral tyres",
)];

//! Validation problems with analytic or published answers.
//!
//! Every problem implements [`System`](crate::System) (with its forcing period when forced)
//! and [`Linearized`](crate::Linearized) with an analytic Jacobian-vector product, and
//! documents what is known about it: closed-form solutions ([`HarmonicOscillator`],
//! [`LinearSystem`], [`ForcedLinearOscillator`], [`Torus`], [`Blowup`]), published Lyapunov
//! exponents ([`Lorenz`], [`Rossler`]), known bifurcation and hysteresis behaviour
//! ([`Duffing`]) and a torus with a zero exponent ([`ForcedVanDerPol`]). The integrators and analyses are tested against these answers.

mod blowup;
mod duffing;
mod forced_linear;
mod harmonic;
mod linear;
mod lorenz;
mod rossler;
mod torus;
mod van_der_pol;

pub use blowup::Blowup;
pub use duffing::Duffing;
pub use forced_linear::ForcedLinearOscillator;
pub use harmonic::HarmonicOscillator;
pub use linear::LinearSystem;
pub use lorenz::Lorenz;
pub use rossler::Rossler;
pub use torus::{Torus, GOLDEN_RATIO};
pub use van_der_pol::ForcedVanDerPol;

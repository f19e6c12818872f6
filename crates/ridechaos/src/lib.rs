//! ridechaos: simulate the nonlinear full-vehicle ride model of Fakhraei et al. (2017) and
//! the validation systems with known answers, and tell, with evidence, whether the motion is
//! periodic, quasi-periodic or chaotic.
//!
//! This crate is the library behind the `ridechaos` command: validated setups from options
//! ([`setup`]) with their roads ([`road`]), the registry of systems every analysis runs on ([`system`]), output folders
//! ([`output`]), what sweeps share ([`sweep`]) and the paper's studies ([`reproduce`]). The
//! building blocks are re-exported: [`core`] (integrators, analyses, the sweep engine),
//! [`models`] (the vehicle), [`io`] (file formats) and [`plot`] (figures).

pub mod error;
pub mod limits;
pub mod output;
pub mod reproduce;
pub mod road;
pub mod setup;
pub mod sweep;
pub mod system;

pub use error::{bad_input, is_bad_input, BadInput};
pub use ridechaos_core as core;
pub use ridechaos_io as io;
pub use ridechaos_io::command_line;
pub use ridechaos_models as models;
pub use ridechaos_plot as plot;

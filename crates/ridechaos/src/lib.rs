//! ridechaos: simulate the nonlinear full-vehicle ride model of Fakhraei et al. (2017) and
//! the validation systems with known answers, and tell, with evidence, whether the motion is
//! periodic, quasi-periodic or chaotic.
//!
//! This crate is the library behind the `ridechaos` command: validated setups from options
//! ([`setup`]) with their roads ([`road`]), the registry of systems every analysis runs on ([`system`]), output folders
//! ([`output`]), what sweeps share ([`sweep`]) and the paper's studies ([`reproduce`]). The
//! building blocks are re-exported: [`core`] (integrators, analyses, the sweep engine),
//! [`models`] (the vehicle), [`io`] (file formats) and [`plot`] (figures); [`prelude`] holds
//! what most programs use. The model's equations and conventions are in `docs/model.md`, the
//! analyses in `docs/analyses.md`.
//!
//! # Build a model, simulate, classify
//! ```
//! use ridechaos::prelude::*;
//!
//! // Table 1 of the paper, one override, the driver alone (8 DOF).
//! let mut params = Params::default();
//! params.set("phase_fr", 66.0)?;
//! let vehicle = Vehicle::new(&params, Seats::parse("b")?)?;
//! let integrator = Integrator::Rk4 { steps_per_period: 200 };
//! // 300 periods discarded, 200 kept, 64 samples per period.
//! let window = Window { transient_periods: 300, kept_periods: 200, samples_per_period: 64,
//!                       max_step: f64::INFINITY };
//! let trajectory = simulate(&vehicle, &integrator, [0.0; STATE_LEN], &window)?;
//! assert_eq!(trajectory.section.len(), 201); // t = 300 T ..= 500 T
//! let z_s = vehicle.index_of("z_s").unwrap();
//! let settings = ClassifySettings { observable: z_s, ..ClassifySettings::default() };
//! let indicators = Indicators { lyapunov: false, spectrum: true };
//! let verdict = classify_trajectory(&vehicle, &integrator, &trajectory, &window, &settings,
//!                                   indicators);
//! assert_ne!(verdict.verdict, Verdict::Diverged);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Sweep a parameter
//! ```
//! use ridechaos::prelude::*;
//!
//! let params = Params::default();
//! let seats = Seats::all();
//! let vehicle = Vehicle::new(&params, seats)?;
//! let coords = vec![Coord { name: "z_s".into(), index: vehicle.index_of("z_s").unwrap() }];
//! let settings = PointSettings {
//!     integrator: Integrator::Rk4 { steps_per_period: 200 },
//!     transient: 50, periods: 20, min_transient_s: 0.0, min_window_s: 0.0,
//!     max_step: f64::INFINITY, lyapunov: false,
//! };
//! let task = VehicleTask::new(params, seats, vec!["phase_fr".into()], coords, settings,
//!                             vehicle.dof());
//! let sweep = Sweep::new(Grid::new(0.0, 20.0, 10.0)?, Direction::Up, SweepMode::Continuation);
//! let mut sink = Collect::new();
//! let report = sweep.run(&task, &[0.0; STATE_LEN], &RunControl::new(), &mut sink, &mut ())?;
//! assert!(report.is_finished());
//! let values: Vec<f64> = sink.records.iter().map(|r| r.point.value).collect();
//! assert_eq!(values, [0.0, 10.0, 20.0]);
//! // 20 section samples of z_s per point (the one at the end of the transient left out).
//! assert!(sink.records.iter().all(|r| r.output.section[0].len() == 20));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Any registered system
//! An [`system::Analysis`] is written once for every system and run on the one named:
//! ```
//! use ridechaos::prelude::*;
//!
//! struct FinalState;
//! impl Analysis for FinalState {
//!     type Output = Vec<f64>;
//!     fn run<S: Linearized<N>, const N: usize, const M: usize>(
//!         self,
//!         model: Model<S, N>,
//!     ) -> anyhow::Result<Vec<f64>> {
//!         let tr = simulate(&model.system, &model.setup.integrator, model.y0, &model.window(1))?;
//!         Ok(tr.final_state[..model.dim()].to_vec())
//!     }
//! }
//!
//! // The forced damped linear oscillator (zeta 0.1, omega_n 1, force 1, omega 0.8) settles
//! // on its steady state X cos(omega t - delta); at t = n T the phase is zero.
//! let options = SimOptions { transient: Some(100), periods: Some(1), ..SimOptions::default() };
//! let x = with_system(&options, SystemName::ForcedLinear, FinalState)?;
//! let (w, zeta) = (0.8_f64, 0.1_f64);
//! let amplitude = 1.0 / ((1.0 - w * w).powi(2) + (2.0 * zeta * w).powi(2)).sqrt();
//! let delta = (2.0 * zeta * w).atan2(1.0 - w * w);
//! assert!((x[0] - amplitude * delta.cos()).abs() < 1e-6);
//! # Ok::<(), anyhow::Error>(())
//! ```

pub mod continuation;
pub mod defaults;
pub mod error;
pub mod limits;
pub mod orbit;
pub mod output;
pub mod reproduce;
pub mod ride;
pub mod road;
pub mod setup;
pub mod simulate;
pub mod sweep;
pub mod system;
pub mod units;

pub use error::{bad_input, is_bad_input, BadInput};
pub use ridechaos_core as core;
pub use ridechaos_io as io;
pub use ridechaos_io::command_line;
pub use ridechaos_models as models;
pub use ridechaos_plot as plot;

/// What most programs use: the vehicle, integrators and windows, simulation, the classifier,
/// exponents, spectra, the sweep engine and the system registry.
pub mod prelude {
    pub use crate::setup::{Setup, SimOptions};
    pub use crate::system::{with_system, Analysis, Model, SystemName};
    pub use ridechaos_core::analysis::classify::{
        classify_trajectory, Classification, ClassifySettings, Indicators, Verdict,
    };
    pub use ridechaos_core::analysis::lyapunov::{max_exponent, LyapunovSettings};
    pub use ridechaos_core::analysis::spectrum::{
        periodogram, welch, PeriodogramParams, WelchParams,
    };
    pub use ridechaos_core::integrate::Integrator;
    pub use ridechaos_core::simulation::{simulate, simulate_from, Trajectory, Window};
    pub use ridechaos_core::sweep::{
        Collect, Direction, Grid, PointOutcome, PointSettings, RunControl, Sweep, SweepMode,
    };
    pub use ridechaos_core::{Linearized, System};
    pub use ridechaos_models::vehicle::{Coord, Params, Seats, Vehicle, VehicleTask, STATE_LEN};
}

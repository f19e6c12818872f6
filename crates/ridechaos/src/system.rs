//! The system an analysis command works on: the vehicle, or one of the validation problems
//! with known answers, with its state names, parameters, initial state and default window.
//!
//! Commands write their analysis once, generic over `S: Linearized<N>`, as an [`Analysis`];
//! [`with_system`] builds the chosen system and hands it over.

use std::path::PathBuf;

use anyhow::Result;
use ridechaos_core::integrate::Integrator;
use ridechaos_core::problems::{Duffing, ForcedLinearOscillator, Lorenz, Rossler, Torus};
use ridechaos_core::simulation::{simulate_from_observed, time_scale, Trajectory, Window};
use ridechaos_core::{IntegrationError, Linearized};
use ridechaos_io::format_f64;
use ridechaos_models::vehicle::{ContactStats, ContactTally};
use serde_json::{json, Map, Value};

use crate::bad_input;
use crate::defaults;
use crate::output::Output;
use crate::setup::{Setup, SimOptions};

/// Which system to analyse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum SystemName {
    /// The full-vehicle ride model (parameters from --set, --config and --seats).
    Vehicle,
    /// Lorenz flow x, y, z (sigma, rho, beta = 10, 28, 8/3), from (1, 1, 1); autonomous.
    Lorenz,
    /// Rossler flow x, y, z (a, b, c = 0.2, 0.2, 5.7), from (1, 1, 1); autonomous.
    Rossler,
    /// Double-well Duffing x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t)
    /// (delta, alpha, beta, gamma, omega = 0.3, -1, 1, 0.5, 1.2: chaotic), state x, v, from (1, 0).
    Duffing,
    /// Hardening Duffing (delta, alpha, beta, gamma, omega = 0.1, 1, 1, 0.2, 1.4), from (0, 0).
    DuffingHardening,
    /// Linear oscillator forced at two incommensurate frequencies, a torus (zeta, omega_n,
    /// omega, ratio, force1, force2 = 0.1, 1, 1, golden ratio, 1, 1), from (0, 0).
    Torus,
    /// Damped linear oscillator x'' + 2 zeta omega_n x' + omega_n^2 x = force cos(omega t)
    /// (zeta, omega_n, force, omega = 0.1, 1, 1, 0.8), from (0, 0).
    ForcedLinear,
}

impl SystemName {
    /// The name as written on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            SystemName::Vehicle => "vehicle",
            SystemName::Lorenz => "lorenz",
            SystemName::Rossler => "rossler",
            SystemName::Duffing => "duffing",
            SystemName::DuffingHardening => "duffing-hardening",
            SystemName::Torus => "torus",
            SystemName::ForcedLinear => "forced-linear",
        }
    }

    /// Every system, the vehicle first.
    pub const ALL: [SystemName; 7] = [
        SystemName::Vehicle,
        SystemName::Lorenz,
        SystemName::Rossler,
        SystemName::Duffing,
        SystemName::DuffingHardening,
        SystemName::Torus,
        SystemName::ForcedLinear,
    ];

    /// The system called `name` (as on the command line), if any.
    pub fn from_name(name: &str) -> Option<SystemName> {
        SystemName::ALL.into_iter().find(|s| s.as_str() == name)
    }

    /// Parameters of a validation system with their defaults (empty for the vehicle, whose
    /// parameters live in `Setup`).
    pub fn parameters(self) -> Vec<(&'static str, f64)> {
        match self {
            SystemName::Vehicle => Vec::new(),
            SystemName::Lorenz => vec![("sigma", 10.0), ("rho", 28.0), ("beta", 8.0 / 3.0)],
            SystemName::Rossler => vec![("a", 0.2), ("b", 0.2), ("c", 5.7)],
            SystemName::Duffing => duffing_parameters(Duffing::double_well(0.5)),
            SystemName::DuffingHardening => duffing_parameters(Duffing::hardening(1.4)),
            SystemName::Torus => {
                let t = Torus::default();
                vec![
                    ("zeta", t.zeta),
                    ("omega_n", t.omega_n),
                    ("omega", t.omega),
                    ("ratio", t.ratio),
                    ("force1", t.force1),
                    ("force2", t.force2),
                ]
            }
            SystemName::ForcedLinear => vec![
                ("zeta", 0.1),
                ("omega_n", 1.0),
                ("force", 1.0),
                ("omega", 0.8),
            ],
        }
    }

    /// Default `(transient, kept periods, RK4 steps per period)` in units of the time scale.
    pub fn default_window(self) -> (u64, u64, u32) {
        match self {
            SystemName::Vehicle => (
                defaults::TRANSIENT_PERIODS,
                defaults::KEPT_PERIODS,
                defaults::STEPS_PER_PERIOD,
            ),
            SystemName::Lorenz | SystemName::Rossler => (100, 10_000, 100),
            SystemName::Duffing => (100, 500, 200),
            SystemName::DuffingHardening | SystemName::ForcedLinear => (100, 200, 200),
            SystemName::Torus => (100, 500, 200),
        }
    }
}

fn duffing_parameters(d: Duffing) -> Vec<(&'static str, f64)> {
    vec![
        ("delta", d.delta),
        ("alpha", d.alpha),
        ("beta", d.beta),
        ("gamma", d.gamma),
        ("omega", d.omega),
    ]
}

pub use crate::defaults::EXPONENT_PERIODS as VEHICLE_EXPONENT_PERIODS;

/// `sim` with the vehicle's long default window for exponent-based commands.
pub fn long_window(sim: &SimOptions, system: SystemName) -> SimOptions {
    let mut sim = sim.clone();
    if system == SystemName::Vehicle
        && sim.periods.is_none()
        && !crate::sweep::config_sets(sim.config.as_deref(), "periods")
    {
        sim.periods = Some(VEHICLE_EXPONENT_PERIODS);
    }
    sim
}

/// What the rate of a coordinate is, for phase-plane figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rate {
    /// Another state component.
    State(usize),
    /// The coordinate's time derivative from the right-hand side.
    Derivative,
}

/// A system ready for analysis.
pub struct Model<S, const N: usize> {
    /// The system.
    pub system: S,
    /// Which one it is.
    pub name: SystemName,
    /// Names of the active state components.
    pub names: Vec<String>,
    /// Initial state at `t = 0`.
    pub y0: [f64; N],
    /// Integrator and window (with the system's defaults filled in).
    pub setup: Setup,
    /// Parameters of a validation system.
    params: Vec<(&'static str, f64)>,
}

impl<S: Linearized<N>, const N: usize> Model<S, N> {
    /// Whether this is the vehicle.
    pub fn is_vehicle(&self) -> bool {
        self.name == SystemName::Vehicle
    }

    /// The vehicle model, when this is the vehicle.
    pub fn vehicle(&self) -> Option<ridechaos_models::vehicle::Vehicle> {
        self.is_vehicle()
            .then(|| self.setup.vehicle().ok())
            .flatten()
    }

    /// The simulation of `window` from `(0, y0)` ([`simulate`](ridechaos_core::simulation::simulate)'s
    /// result, bit for bit) and, for the vehicle, its contact statistics over every step of
    /// the kept window (`None` for a validation system or when the simulation failed).
    #[allow(clippy::type_complexity)]
    pub fn simulate_with_contact(
        &self,
        window: &Window,
    ) -> (
        Result<Trajectory<[f64; N]>, IntegrationError>,
        Option<ContactStats>,
    ) {
        let vehicle = self.vehicle();
        let mut tally = vehicle.as_ref().map(ContactTally::new);
        let trajectory = simulate_from_observed(
            &self.system,
            &self.setup.integrator,
            0.0,
            self.y0,
            window,
            &mut tally,
        );
        let stats = tally.filter(|_| trajectory.is_ok()).map(|t| t.stats());
        (trajectory, stats)
    }

    /// The vehicle's contact statistics over the kept window, from a simulation of its own:
    /// for analyses whose integration is not the state's alone (the exponents'). The same
    /// numbers as [`Model::simulate_with_contact`] gives over the same window.
    pub fn contact_over_window(&self) -> Option<ContactStats> {
        if !self.is_vehicle() {
            return None;
        }
        self.simulate_with_contact(&self.window(0)).1
    }

    /// Adds to the JSON object `summary`, for the vehicle, the tyre law (`tyre_contact`) and
    /// the per-wheel statistics (`contact`, when there are any); nothing for a validation
    /// system.
    pub fn note_contact(&self, summary: &mut Value, stats: Option<&ContactStats>) {
        if let (true, Value::Object(map)) = (self.is_vehicle(), summary) {
            map.insert("tyre_contact".into(), json!(self.setup.road.tyre_contact));
            if let Some(stats) = stats {
                map.insert("contact".into(), json!(stats));
            }
        }
    }

    /// Number of active state components.
    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// Index of `--coord` (default `z_s` for the vehicle, the first component otherwise).
    pub fn coord(&self, name: Option<&str>) -> Result<usize> {
        let name = name.unwrap_or(if self.is_vehicle() {
            "z_s"
        } else {
            &self.names[0]
        });
        self.names.iter().position(|n| n == name).ok_or_else(|| {
            bad_input(format!(
                "--coord {name}: not a state of --system {}; valid names: {}",
                self.name.as_str(),
                self.names.join(", ")
            ))
        })
    }

    /// The rate plotted against coordinate `i`: the vehicle's velocity `NAME_dot` (the
    /// derivative for a velocity), the next component for a validation system.
    pub fn rate(&self, i: usize) -> Rate {
        if self.is_vehicle() {
            let half = self.dim() / 2;
            if i < half {
                Rate::State(i + half)
            } else {
                Rate::Derivative
            }
        } else {
            Rate::State((i + 1) % self.dim())
        }
    }

    /// Values of the rate of coordinate `i` at the states `ys` at times `ts`.
    pub fn rate_values(&self, i: usize, ts: &[f64], ys: &[[f64; N]]) -> Vec<f64> {
        match self.rate(i) {
            Rate::State(j) => ys.iter().map(|y| y[j]).collect(),
            Rate::Derivative => ts
                .iter()
                .zip(ys)
                .map(|(t, y)| self.system.rhs(*t, y)[i])
                .collect(),
        }
    }

    /// Axis label of the rate of coordinate `i`, with units.
    pub fn rate_label(&self, i: usize) -> String {
        match self.rate(i) {
            Rate::State(j) => self.label(j),
            Rate::Derivative => match self.unit(i) {
                Some(u) => format!("d{}/dt ({u}/s)", self.names[i]),
                None => format!("d{}/dt (1/s)", self.names[i]),
            },
        }
    }

    /// Unit of component `i`: m, rad, m/s or rad/s for the vehicle; `None` (dimensionless)
    /// for the validation systems.
    pub fn unit(&self, i: usize) -> Option<&'static str> {
        if !self.is_vehicle() {
            return None;
        }
        let name = &self.names[i];
        let (base, velocity) = match name.strip_suffix("_dot") {
            Some(b) => (b, true),
            None => (name.as_str(), false),
        };
        let angle = base == "phi" || base == "theta";
        Some(match (angle, velocity) {
            (false, false) => "m",
            (true, false) => "rad",
            (false, true) => "m/s",
            (true, true) => "rad/s",
        })
    }

    /// Axis label of component `i`: `z_s (m)`, or the bare name when dimensionless.
    pub fn label(&self, i: usize) -> String {
        match self.unit(i) {
            Some(u) => format!("{} ({u})", self.names[i]),
            None => self.names[i].clone(),
        }
    }

    /// Time scale `T` (s): the forcing period, 1 s for an autonomous system.
    pub fn period(&self) -> f64 {
        time_scale(&self.system)
    }

    /// Forcing frequency (Hz), `None` for an autonomous system.
    pub fn forcing_hz(&self) -> Option<f64> {
        self.system.forcing_period().map(|t| 1.0 / t)
    }

    /// The simulation window with `samples_per_period` samples of the kept series.
    pub fn window(&self, samples_per_period: u64) -> Window {
        self.setup.window(samples_per_period)
    }

    /// Which model, parameters and window an analysis used, in two lines for people.
    pub fn context(&self) -> String {
        let model = if self.is_vehicle() {
            let table = ridechaos_models::vehicle::Params::default();
            let changed: Vec<String> = ridechaos_models::vehicle::Params::INFO
                .iter()
                .filter_map(|info| {
                    let value = self.setup.params.get(info.name).ok()?;
                    let default = table.get(info.name).ok()?;
                    (value.to_bits() != default.to_bits())
                        .then(|| format!("{} = {} {}", info.name, format_f64(value), info.unit))
                })
                .collect();
            format!(
                "vehicle, {} DOF (seats {}), Table 1 parameters{}",
                self.dim() / 2,
                self.setup.seat_letters().join(","),
                if changed.is_empty() {
                    String::new()
                } else {
                    format!(" with {}", changed.join(", "))
                }
            )
        } else {
            let params: Vec<String> = self
                .params
                .iter()
                .map(|(n, v)| format!("{n} = {}", format_f64(*v)))
                .collect();
            format!("--system {} ({})", self.name.as_str(), params.join(", "))
        };
        let integrator = match self.setup.integrator {
            Integrator::Rk4 { steps_per_period } => {
                format!("RK4 with {steps_per_period} steps per period")
            }
            Integrator::Dop853 { rtol, atol } => {
                format!("DOP853 with rtol {rtol:e}, atol {atol:e}")
            }
        };
        format!(
            "model: {model}\nwindow: {} periods discarded, {} kept (T = {} s), {integrator}",
            self.setup.transient,
            self.setup.periods,
            format_f64(self.period()),
        )
    }

    /// The system's description for JSON and manifests.
    pub fn description(&self) -> Value {
        if self.is_vehicle() {
            json!({"name": "vehicle"})
        } else {
            let params: Map<String, Value> = self
                .params
                .iter()
                .map(|(n, v)| (n.to_string(), json!(v)))
                .collect();
            json!({
                "name": self.name.as_str(),
                "params": params,
                "initial_state": self.y0.to_vec(),
                "state_names": self.names,
            })
        }
    }

    /// Write the manifest (with the system and `extra`) and commit the folder.
    pub fn commit(&self, output: Output, extra: Value) -> Result<PathBuf> {
        let mut extra = match extra {
            Value::Object(map) => map,
            other => {
                let mut map = Map::new();
                map.insert("extra".into(), other);
                map
            }
        };
        extra.insert("system".into(), self.description());
        if self.is_vehicle() {
            output.commit(Some(&self.setup), Value::Object(extra))
        } else {
            extra.insert("integration".into(), self.setup.integration_json());
            output.commit(None, Value::Object(extra))
        }
    }
}

/// An analysis written once for every system. `M = N + 1` is the capacity of a
/// tangent state carrying up to `N` vectors (for the Lyapunov spectrum).
pub trait Analysis {
    type Output;
    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> Result<Self::Output>;
}

/// Build the system chosen by `system` from `sim` and run `analysis` on it.
pub fn with_system<A: Analysis>(
    sim: &SimOptions,
    system: SystemName,
    analysis: A,
) -> Result<A::Output> {
    if system == SystemName::Vehicle {
        let setup = Setup::from_options(sim)?;
        let vehicle = setup.vehicle()?;
        let names = vehicle.state_names();
        return analysis.run::<_, 22, 23>(Model {
            system: vehicle,
            name: system,
            names,
            y0: [0.0; 22],
            setup,
            params: Vec::new(),
        });
    }
    if sim.seats.is_some() {
        return Err(bad_input(format!(
            "--seats applies to --system vehicle only, not to --system {}",
            system.as_str()
        )));
    }
    let params = system_parameters(system, &sim.set)?;
    // The vehicle's parameters are not used; `--config` is still read for its
    // [integration] table.
    let mut args = sim.clone();
    args.set.clear();
    let mut setup = Setup::from_options(&args)?;
    let (transient, periods, steps) = system.default_window();
    if !setup.given.transient {
        setup.transient = transient;
    }
    if !setup.given.periods {
        setup.periods = periods;
    }
    if !setup.given.steps_per_period {
        if let Integrator::Rk4 { .. } = setup.integrator {
            setup.integrator = Integrator::Rk4 {
                steps_per_period: steps,
            };
        }
    }
    let get = |name: &str| {
        params
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| *v)
            .expect("parameter listed")
    };
    let xy = |names: &[&str]| names.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    match system {
        SystemName::Vehicle => unreachable!("handled above"),
        SystemName::Lorenz => analysis.run::<_, 3, 4>(Model {
            system: Lorenz {
                sigma: get("sigma"),
                rho: get("rho"),
                beta: get("beta"),
            },
            name: system,
            names: xy(&["x", "y", "z"]),
            y0: [1.0, 1.0, 1.0],
            setup,
            params,
        }),
        SystemName::Rossler => analysis.run::<_, 3, 4>(Model {
            system: Rossler {
                a: get("a"),
                b: get("b"),
                c: get("c"),
            },
            name: system,
            names: xy(&["x", "y", "z"]),
            y0: [1.0, 1.0, 1.0],
            setup,
            params,
        }),
        SystemName::Duffing | SystemName::DuffingHardening => {
            let duffing = Duffing {
                delta: get("delta"),
                alpha: get("alpha"),
                beta: get("beta"),
                gamma: get("gamma"),
                omega: get("omega"),
            };
            let y0 = if system == SystemName::Duffing {
                [1.0, 0.0]
            } else {
                [0.0, 0.0]
            };
            analysis.run::<_, 2, 3>(Model {
                system: duffing,
                name: system,
                names: xy(&["x", "v"]),
                y0,
                setup,
                params,
            })
        }
        SystemName::Torus => analysis.run::<_, 2, 3>(Model {
            system: Torus {
                zeta: get("zeta"),
                omega_n: get("omega_n"),
                omega: get("omega"),
                ratio: get("ratio"),
                force1: get("force1"),
                force2: get("force2"),
            },
            name: system,
            names: xy(&["x", "v"]),
            y0: [0.0, 0.0],
            setup,
            params,
        }),
        SystemName::ForcedLinear => analysis.run::<_, 2, 3>(Model {
            system: ForcedLinearOscillator {
                zeta: get("zeta"),
                omega_n: get("omega_n"),
                force: get("force"),
                omega: get("omega"),
            },
            name: system,
            names: xy(&["x", "v"]),
            y0: [0.0, 0.0],
            setup,
            params,
        }),
    }
}

/// The parameters of a validation system: defaults, then each `--set NAME=VALUE`.
fn system_parameters(system: SystemName, sets: &[String]) -> Result<Vec<(&'static str, f64)>> {
    let mut params = system.parameters();
    let known = || {
        params_names(system)
            .iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    for assignment in sets {
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| bad_input(format!("--set {assignment}: expected NAME=VALUE")))?;
        let (name, value) = (name.trim(), value.trim());
        let value: f64 = value
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| {
                bad_input(format!(
                    "--set {assignment}: `{value}` is not a finite number"
                ))
            })?;
        let slot = params.iter_mut().find(|(n, _)| *n == name).ok_or_else(|| {
            bad_input(format!(
                "--set {assignment}: `{name}` is not a parameter of --system {}; its parameters are: {}",
                system.as_str(),
                known()
            ))
        })?;
        slot.1 = value;
    }
    // A forced system needs a positive forcing frequency for its period 2 pi / omega (s)
    // to exist and be finite.
    if let Some((_, omega)) = params.iter().find(|(n, _)| *n == "omega") {
        if *omega <= 0.0 || !(std::f64::consts::TAU / omega).is_finite() {
            return Err(bad_input(format!(
                "omega = {}: the forcing frequency of --system {} must be positive, and at least 3.5e-308 rad/s for a finite period 2 pi / omega (fix it with --set omega=...)",
                ridechaos_core::error::short(*omega),
                system.as_str()
            )));
        }
    }
    Ok(params)
}

fn params_names(system: SystemName) -> Vec<&'static str> {
    system.parameters().into_iter().map(|(n, _)| n).collect()
}

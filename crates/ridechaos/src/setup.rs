//! From raw options to a validated setup: parameters, seats, integrator, window.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use ridechaos_core::integrate::Integrator;
use ridechaos_core::simulation::Window;
use ridechaos_models::vehicle::{AnyRoad, FullVehicle, Params, Seats, Vehicle};
use serde::Deserialize;
use serde_json::{json, Value};

use ridechaos_core::sweep::PointSettings;
use ridechaos_io::ManifestInfo;

use crate::bad_input;
use crate::defaults;
use crate::limits::{check_window_counts, num, series_bytes, Work};
use crate::road::{RoadOptions, RoadSetup, RoadTable, TRACK_STEPS_PER_SECOND};

/// Smallest DOP853 relative tolerance: a few hundred times the `f64` rounding unit.
pub const MIN_RTOL: f64 = 1e-14;

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Method {
    /// Fixed-step classical Runge-Kutta.
    Rk4,
    /// Adaptive Dormand-Prince 8(5,3).
    Dop853,
}

/// The options every simulating command (and library call) accepts; `None` means the
/// default (or the `--config` file's value).
#[derive(Debug, Clone, Default)]
pub struct SimOptions {
    /// TOML file with parameters, `seats` and an `[integration]` table.
    pub config: Option<PathBuf>,
    /// `NAME=VALUE` parameter overrides, applied after `config`.
    pub set: Vec<String>,
    /// Passengers present, e.g. `b,a,c,d`.
    pub seats: Option<String>,
    /// Integrator.
    pub integrator: Option<Method>,
    /// RK4 steps per forcing period.
    pub steps_per_period: Option<u32>,
    /// DOP853 relative tolerance.
    pub rtol: Option<f64>,
    /// DOP853 absolute tolerance.
    pub atol: Option<f64>,
    /// Forcing periods integrated and discarded.
    pub transient: Option<u64>,
    /// Forcing periods recorded.
    pub periods: Option<u64>,
    /// Output folder.
    pub out: Option<PathBuf>,
    /// Replace `out` even when it is not a ridechaos output folder.
    pub force: bool,
    /// Start work past the estimate caps.
    pub yes: bool,
    /// JSON summary on stdout.
    pub json: bool,
    /// Worker threads.
    pub threads: Option<usize>,
    /// Road and tyre contact law.
    pub road: RoadOptions,
}

/// The `[integration]` table of a configuration file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct IntegrationTable {
    method: Option<String>,
    steps_per_period: Option<u32>,
    rtol: Option<f64>,
    atol: Option<f64>,
    transient: Option<u64>,
    periods: Option<u64>,
}

/// Everything a simulating command needs, validated.
#[derive(Debug, Clone)]
pub struct Setup {
    pub params: Params,
    pub seats: Seats,
    pub integrator: Integrator,
    pub transient: u64,
    pub periods: u64,
    pub threads: usize,
    pub json: bool,
    /// Start work past the estimate caps (`--yes`).
    pub yes: bool,
    /// Road and tyre contact law.
    pub road: RoadSetup,
    /// Which window settings the user gave (flags or `--config`) rather than left to the
    /// defaults, so that a command may choose defaults suited to its system.
    pub given: Given,
}

/// Window settings given by the user.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Given {
    pub transient: bool,
    pub periods: bool,
    pub steps_per_period: bool,
}

impl Setup {
    /// Read `--config`, apply `--set` and the flags, validate.
    pub fn from_options(args: &SimOptions) -> Result<Setup> {
        let mut params = Params::default();
        let mut table = IntegrationTable::default();
        let mut seats_text = None;
        let mut road_table = RoadTable::default();
        let mut tyre_contact = None;
        if let Some(path) = &args.config {
            let text = std::fs::read_to_string(path)
                .map_err(|e| bad_input(format!("cannot read --config {}: {e}", path.display())))?;
            let mut tables = ConfigTables {
                integration: &mut table,
                road: &mut road_table,
                seats: &mut seats_text,
                tyre_contact: &mut tyre_contact,
            };
            apply_config(&text, path, &mut params, &mut tables)?;
        }
        let road = RoadSetup::new(&args.road, &road_table, tyre_contact.as_deref())?;
        // On a road along the distance the time scale is 1 s: windows count seconds.
        let along = road.is_along_distance();
        for assignment in &args.set {
            let (name, value) = assignment
                .split_once('=')
                .ok_or_else(|| bad_input(format!("--set {assignment}: expected NAME=VALUE")))?;
            let value: f64 = value
                .trim()
                .parse()
                .map_err(|_| bad_input(format!("--set {assignment}: `{value}` is not a number")))?;
            params
                .set(name.trim(), value)
                .map_err(|e| bad_input(format!("--set {assignment}: {e}")))?;
        }
        params
            .validate()
            .map_err(|e| bad_input(format!("{e} (fix it with --set or in --config)")))?;
        let seats_text = args
            .seats
            .clone()
            .or(seats_text)
            .unwrap_or_else(|| "b,a,c,d".into());
        if seats_text.trim().is_empty() {
            return Err(bad_input(
                "--seats \"\": name the passengers present, e.g. b,a,c,d (11 DOF) or b (8 DOF), \
                 or `none` for the 7-DOF model",
            ));
        }
        let seats = Seats::parse(&seats_text).map_err(|e| bad_input(format!("--seats: {e}")))?;

        let method = match (args.integrator, table.method.as_deref()) {
            (Some(m), _) => m,
            (None, None) | (None, Some("rk4")) => Method::Rk4,
            (None, Some("dop853")) => Method::Dop853,
            (None, Some(other)) => {
                return Err(bad_input(format!(
                    "[integration] method = \"{other}\": use \"rk4\" or \"dop853\""
                )))
            }
        };
        let steps = args
            .steps_per_period
            .or(table.steps_per_period)
            .unwrap_or(if along {
                TRACK_STEPS_PER_SECOND
            } else {
                defaults::STEPS_PER_PERIOD
            });
        if steps == 0 {
            return Err(bad_input("--steps-per-period must be at least 1"));
        }
        let rtol = args.rtol.or(table.rtol).unwrap_or(defaults::RTOL);
        let atol = args.atol.or(table.atol).unwrap_or(defaults::ATOL);
        if !(rtol.is_finite() && (MIN_RTOL..1.0).contains(&rtol)) {
            return Err(bad_input(format!(
                "--rtol {}: must lie in [{MIN_RTOL:e}, 1) (below {MIN_RTOL:e} the rounding \
                 errors of 64-bit floats exceed the tolerance)",
                num(rtol)
            )));
        }
        if !(atol.is_finite() && atol >= 0.0) {
            return Err(bad_input(format!(
                "--atol {}: must be finite and not negative",
                num(atol)
            )));
        }
        let integrator = match method {
            Method::Rk4 => Integrator::Rk4 {
                steps_per_period: steps,
            },
            Method::Dop853 => Integrator::Dop853 { rtol, atol },
        };
        let threads = match args.threads {
            Some(0) => return Err(bad_input("--threads must be at least 1")),
            Some(n) => n,
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        let transient = args.transient.or(table.transient).unwrap_or(if along {
            0
        } else {
            defaults::TRANSIENT_PERIODS
        });
        let periods = if along {
            road.duration_or_default(args.periods.or(table.periods))
        } else {
            args.periods
                .or(table.periods)
                .unwrap_or(defaults::KEPT_PERIODS)
        };
        check_window_counts(transient, periods)?;
        Ok(Setup {
            params,
            seats,
            integrator,
            transient,
            periods,
            threads,
            json: args.json,
            yes: args.yes,
            road,
            given: Given {
                transient: args.transient.or(table.transient).is_some(),
                periods: args.periods.or(table.periods).is_some(),
                steps_per_period: args.steps_per_period.or(table.steps_per_period).is_some(),
            },
        })
    }

    /// The vehicle model on the paper's sinusoid, for the commands that need a periodic road.
    pub fn vehicle(&self) -> Result<Vehicle> {
        if self.road.is_along_distance() {
            return Err(bad_input(
                "this command needs the paper's periodic road; --road/--road-csv roads along the distance work with `simulate` and `ride`",
            ));
        }
        let mut vehicle = Vehicle::new(&self.params, self.seats)
            .map_err(|e| bad_input(e.to_string()))?
            .with_tyre_contact(self.road.tyre_contact);
        vehicle.tabulate_road_for(&self.integrator, f64::INFINITY);
        Ok(vehicle)
    }

    /// The vehicle for a sweep on the paper's road, under the chosen tyre law (the points
    /// build their own models with the same law).
    pub fn sweep_vehicle(&self) -> Result<Vehicle> {
        self.vehicle()
    }

    /// Adds `tyre_contact` to a sweep's identity (its manifest and resume key) when the law
    /// is not the paper's bilateral one, so that bilateral sweeps keep their bytes.
    pub fn note_tyre_contact(&self, identity: &mut Value) {
        if self.road.tyre_contact != ridechaos_models::vehicle::TyreContact::Bilateral {
            identity["tyre_contact"] = json!(self.road.tyre_contact);
        }
    }

    /// The vehicle model on the chosen road, for the whole window.
    pub fn vehicle_on_road(&self) -> Result<FullVehicle<AnyRoad>> {
        let seconds = if self.road.is_along_distance() {
            (self.transient + self.periods) as f64
        } else {
            0.0
        };
        let road = self.road.build(&self.params, seconds)?;
        let mut vehicle = FullVehicle::with_road(&self.params, self.seats, road, true)
            .map_err(|e| bad_input(e.to_string()))?
            .with_tyre_contact(self.road.tyre_contact);
        // Periodic roads only: a road along the distance keeps the direct evaluation.
        vehicle.tabulate_road_for(&self.integrator, f64::INFINITY);
        Ok(vehicle)
    }

    /// RK4 steps per period (the default sampling of time series).
    pub fn steps_per_period(&self) -> u64 {
        match self.integrator {
            Integrator::Rk4 { steps_per_period } => steps_per_period as u64,
            Integrator::Dop853 { .. } => defaults::STEPS_PER_PERIOD as u64,
        }
    }

    /// The simulation window with `samples_per_period` samples of the kept series.
    pub fn window(&self, samples_per_period: u64) -> Window {
        Window {
            transient_periods: self.transient,
            kept_periods: self.periods,
            samples_per_period,
            max_step: f64::INFINITY,
        }
    }

    /// The settings that size the work, for messages: `--transient 300 + --periods 200 at
    /// 200 RK4 steps per period`.
    pub fn describe_work(&self) -> String {
        let method = match self.integrator {
            Integrator::Rk4 { steps_per_period } => {
                format!("{steps_per_period} RK4 steps per period")
            }
            Integrator::Dop853 { rtol, .. } => format!("DOP853 at --rtol {}", num(rtol)),
        };
        format!(
            "--transient {} + --periods {} at {method}",
            self.transient, self.periods
        )
    }

    /// The work of one simulation of the window with forcing period `period` (s), holding
    /// `samples_per_period` samples per kept period of `values` numbers each in memory
    /// (0 for a streamed or unsampled series).
    pub fn work(&self, period: f64, samples_per_period: u64, values: usize) -> Work {
        let window = self.window(samples_per_period);
        let mut work = Work::simulation(&self.integrator, &window, period);
        work.memory_bytes = series_bytes(self.periods, samples_per_period, values);
        work
    }

    /// Parameters as JSON, for manifests.
    pub fn params_json(&self) -> Value {
        serde_json::to_value(self.params).expect("parameters serialise")
    }

    /// Integrator and window as JSON, for manifests.
    pub fn integration_json(&self) -> Value {
        json!({
            "integrator": self.integrator,
            "transient_periods": self.transient,
            "kept_periods": self.periods,
            "road": self.road.json(),
        })
    }

    /// How each point of a sweep is simulated: this setup's integrator and window, with a
    /// sweep's largest step (s), exponent choice and window minima (s).
    pub fn point_settings(
        &self,
        max_step: f64,
        lyapunov: bool,
        min_transient_s: f64,
        min_window_s: f64,
    ) -> PointSettings {
        PointSettings {
            integrator: self.integrator,
            transient: self.transient,
            periods: self.periods,
            min_transient_s,
            min_window_s,
            max_step,
            lyapunov,
        }
    }

    /// What a sweep's manifest records, from this setup.
    pub fn manifest_info(&self, settings: &PointSettings, sweep: &Value) -> ManifestInfo {
        ManifestInfo {
            parameters: self.params_json(),
            seats: self.seat_letters(),
            integrator: settings.json(),
            sweep: sweep.clone(),
            column_unit: crate::units::column_unit,
        }
    }

    /// Seat letters, for manifests.
    pub fn seat_letters(&self) -> Vec<String> {
        self.seats.iter().map(|s| s.letter().to_string()).collect()
    }
}

/// The non-parameter entries of a configuration file.
struct ConfigTables<'a> {
    integration: &'a mut IntegrationTable,
    road: &'a mut RoadTable,
    seats: &'a mut Option<String>,
    tyre_contact: &'a mut Option<String>,
}

fn apply_config(
    text: &str,
    path: &Path,
    params: &mut Params,
    tables: &mut ConfigTables<'_>,
) -> Result<()> {
    let where_ = || format!("--config {}", path.display());
    let doc: BTreeMap<String, toml::Value> =
        toml::from_str(text).map_err(|e| bad_input(format!("{}: {e}", where_())))?;
    for (key, value) in doc {
        match key.as_str() {
            "seats" => {
                let list = value.as_str().ok_or_else(|| {
                    bad_input(format!(
                        "{}: `seats` must be a string like \"b,a,c,d\"",
                        where_()
                    ))
                })?;
                *tables.seats = Some(list.to_string());
            }
            "tyre_contact" => {
                let law = value.as_str().ok_or_else(|| {
                    bad_input(format!(
                        "{}: `tyre_contact` must be \"bilateral\" or \"unilateral\"",
                        where_()
                    ))
                })?;
                *tables.tyre_contact = Some(law.to_string());
            }
            "integration" => {
                *tables.integration = value
                    .try_into()
                    .map_err(|e| bad_input(format!("{}: [integration]: {e}", where_())))?;
            }
            "road" => {
                *tables.road = value
                    .try_into()
                    .map_err(|e| bad_input(format!("{}: [road]: {e}", where_())))?;
            }
            name => {
                let number = value
                    .as_float()
                    .or_else(|| value.as_integer().map(|i| i as f64))
                    .ok_or_else(|| bad_input(format!("{}: `{name}` must be a number", where_())))?;
                params
                    .set(name, number)
                    .map_err(|e| bad_input(format!("{}: {e}", where_())))
                    .with_context(|| "unknown keys are errors")?;
            }
        }
    }
    Ok(())
}

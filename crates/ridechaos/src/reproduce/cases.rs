//! Single cases (one parameter set, one model) computed in parallel by the sweep engine:
//! each case is simulated once and classified for each of its observables.

use ridechaos_core::analysis::classify::{
    classify_trajectory, Classification, ClassifySettings, Indicators,
};
use ridechaos_core::analysis::lines::{find_lines, LineParams};
use ridechaos_core::analysis::lyapunov::{max_exponent, LyapunovExponents, LyapunovSettings};
use ridechaos_core::analysis::spectrum::{periodogram, PeriodogramParams, Spectrum};
use ridechaos_core::integrate::Integrator;
use ridechaos_core::simulation::{simulate, Trajectory, Window};
use ridechaos_core::sweep::{
    Collect, Direction, Grid, Parallelism, Point, PointTask, RunControl, Sweep, SweepMode,
};
use ridechaos_core::System;
use ridechaos_models::vehicle::{Params, Seats, Vehicle, VehicleState, STATE_LEN};

use crate::bad_input;

/// Samples per forcing period of the kept time series of a case.
pub const SAMPLES_PER_PERIOD: u64 = 64;

/// Least power of a reported spectral line, relative to the total (-60 dB), as in the
/// classification.
const LINE_POWER: f64 = ridechaos_core::analysis::classify::SIGNIFICANT_LINE_POWER;

/// One case to compute.
#[derive(Debug, Clone)]
pub struct Case {
    /// Parameters.
    pub params: Params,
    /// Occupied seats.
    pub seats: Seats,
    /// Observables (state names, e.g. `z_b`), each classified.
    pub coords: Vec<String>,
    /// Simulation window.
    pub window: Window,
    /// Least number of periods over which the classification measures the maximal
    /// exponent (from the end of the transient), whatever the kept window.
    pub exponent_periods: u64,
    /// Also measure the maximal exponent over this many periods after the window, keeping
    /// its running estimate.
    pub lyapunov_periods: Option<u64>,
}

/// A spectral line of an observable.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LineSummary {
    /// Frequency (Hz).
    pub freq_hz: f64,
    /// Power relative to the total (fraction).
    pub power_fraction: f64,
}

/// What one observable of a case shows.
#[derive(Debug, Clone)]
pub struct Observable {
    /// State name.
    pub name: String,
    /// State index of the coordinate.
    pub index: usize,
    /// State index of its velocity.
    pub rate: usize,
    /// The verdict with the 0-1 test and lines of this observable.
    pub classification: Classification,
    /// Power spectrum over the kept window.
    pub spectrum: Option<Spectrum>,
    /// Significant lines, strongest first.
    pub lines: Vec<LineSummary>,
}

/// What a case produced.
#[derive(Debug, Clone)]
pub struct CaseOutcome {
    /// The vehicle's state names.
    pub names: Vec<String>,
    /// Degrees of freedom.
    pub dof: usize,
    /// Forcing period (s).
    pub period: f64,
    /// The trajectory (none when diverged).
    pub trajectory: Option<Trajectory<VehicleState>>,
    /// One entry per observable.
    pub observables: Vec<Observable>,
    /// The long exponent run, when asked for.
    pub lyapunov: Option<LyapunovExponents>,
}

/// The computation of a list of cases, one grid point each.
pub struct CaseTask<'a> {
    cases: &'a [Case],
    integrator: Integrator,
}

/// Why a case could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// Invalid parameters.
    #[error("{0}")]
    Params(#[from] ridechaos_models::vehicle::ParamError),
    /// An observable the model does not have.
    #[error("the {dof}-DOF model has no coordinate {name}")]
    Coord { name: String, dof: usize },
}

impl PointTask<Point> for CaseTask<'_> {
    type State = ();
    type Output = CaseOutcome;
    type Error = CaseError;

    fn run(&self, point: &Point, _: &()) -> Result<(CaseOutcome, ()), CaseError> {
        Ok((compute(&self.cases[point.index], &self.integrator)?, ()))
    }
}

/// Compute every case, in parallel on `threads` workers; outcomes in the order of `cases`.
pub fn run_cases(
    cases: &[Case],
    integrator: Integrator,
    threads: usize,
) -> anyhow::Result<Vec<CaseOutcome>> {
    if cases.is_empty() {
        return Ok(Vec::new());
    }
    let grid = Grid::new(0.0, (cases.len() - 1) as f64, 1.0).map_err(anyhow::Error::from)?;
    let parallelism = Parallelism::new(threads).map_err(|e| bad_input(e.to_string()))?;
    let sweep =
        Sweep::new(grid, Direction::Up, SweepMode::Independent).with_parallelism(parallelism);
    let task = CaseTask { cases, integrator };
    let mut sink = Collect::new();
    sweep
        .run(&task, &(), &RunControl::new(), &mut sink, &mut ())
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(sink.records.into_iter().map(|r| r.output).collect())
}

fn compute(case: &Case, integrator: &Integrator) -> Result<CaseOutcome, CaseError> {
    let vehicle = Vehicle::new(&case.params, case.seats)?;
    let dof = vehicle.dof();
    let period = vehicle.forcing_period().unwrap_or(1.0);
    let indices: Vec<usize> = case
        .coords
        .iter()
        .map(|name| {
            vehicle
                .index_of(name)
                .filter(|&i| i < dof)
                .ok_or_else(|| CaseError::Coord {
                    name: name.clone(),
                    dof,
                })
        })
        .collect::<Result<_, _>>()?;
    let y0: VehicleState = [0.0; STATE_LEN];
    let trajectory = simulate(&vehicle, integrator, y0, &case.window);
    let mut observables = Vec::new();
    for (name, &index) in case.coords.iter().zip(&indices) {
        let settings = ClassifySettings {
            observable: index,
            observable_rate: Some(index + dof),
            min_exponent_periods: case.exponent_periods,
            ..ClassifySettings::default()
        };
        let indicators = Indicators {
            lyapunov: true,
            spectrum: true,
        };
        let (classification, spectrum, lines) = match &trajectory {
            Ok(tr) => {
                let c = classify_trajectory(
                    &vehicle,
                    integrator,
                    tr,
                    &case.window,
                    &settings,
                    indicators,
                );
                let (spectrum, lines) = spectrum_of(tr, index);
                (c, spectrum, lines)
            }
            Err(e) => (Classification::diverged(e), None, Vec::new()),
        };
        observables.push(Observable {
            name: name.clone(),
            index,
            rate: index + dof,
            classification,
            spectrum,
            lines,
        });
    }
    let lyapunov = match (&trajectory, case.lyapunov_periods) {
        (Ok(tr), Some(periods)) => {
            let settings = LyapunovSettings {
                integrator: *integrator,
                transient_periods: 0,
                periods,
                max_step: case.window.max_step,
                ..LyapunovSettings::default()
            };
            max_exponent(&vehicle, tr.final_state, &settings).ok()
        }
        _ => None,
    };
    Ok(CaseOutcome {
        names: vehicle.state_names(),
        dof,
        period,
        trajectory: trajectory.ok(),
        observables,
        lyapunov,
    })
}

/// The periodogram of state component `index` over the kept window and its significant
/// lines, strongest first.
fn spectrum_of(
    tr: &Trajectory<VehicleState>,
    index: usize,
) -> (Option<Spectrum>, Vec<LineSummary>) {
    if tr.times.len() < 16 {
        return (None, Vec::new());
    }
    let x: Vec<f64> = tr.states.iter().map(|y| y[index]).collect();
    let dt = tr.times[1] - tr.times[0];
    let Ok(spectrum) = periodogram(&x, dt, &PeriodogramParams::default()) else {
        return (None, Vec::new());
    };
    let mut lines: Vec<LineSummary> = match find_lines(&spectrum, &LineParams::default()) {
        Ok(found) => found
            .lines
            .iter()
            .filter(|l| l.power >= LINE_POWER * found.total_power)
            .map(|l| LineSummary {
                freq_hz: l.freq_hz,
                power_fraction: l.power / found.total_power,
            })
            .collect(),
        Err(_) => Vec::new(),
    };
    lines.sort_by(|a, b| b.power_fraction.total_cmp(&a.power_fraction));
    (Some(spectrum), lines)
}

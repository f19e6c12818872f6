//! Python bindings of ridechaos (`import ridechaos as rc`).
//!
//! Every call builds its setup with the same code as the command line (`Setup`, the system
//! registry, the sweep point task), so results equal the command's to the last bit. The work
//! runs on a separate thread with the GIL released; the calling thread checks for signals
//! every 50 ms, so Ctrl-C raises `KeyboardInterrupt` at once (a sweep then stops starting
//! points and its workers finish; a single simulation finishes in the background and its
//! result is dropped).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

use numpy::PyArray1;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use ridechaos::core::analysis::classify::{
    classify_trajectory, Classification, ClassifySettings, Indicators,
};
use ridechaos::core::analysis::lyapunov::{max_exponent, LyapunovSettings};
use ridechaos::core::analysis::spectrum::{periodogram, welch, PeriodogramParams, WelchParams};
use ridechaos::core::simulation::simulate as simulate_system;
use ridechaos::core::sweep::{Collect, Parallelism, Point, PointOutcome, RunControl, Sweep};
use ridechaos::core::Linearized;
use ridechaos::models::vehicle::{Params, VehicleTask, STATE_LEN};
use ridechaos::setup::{Method, SimOptions};
use ridechaos::sweep::{check_param, check_points, grid_of_values, parse_coords};
use ridechaos::system::{long_window, with_system, Analysis, Model, Rate, SystemName};
use serde_json::Value;

/// How often the calling thread looks for Ctrl-C while the work runs.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Samples per period of the series behind `classify` and `spectrum` (as the commands).
const ANALYSIS_SAMPLES_PER_PERIOD: u64 = 64;

/// An error as Python sees it: `ValueError` for input to fix, `RuntimeError` otherwise.
fn python_error(err: anyhow::Error) -> PyErr {
    let message = python_message(&format!("{err:#}"));
    if ridechaos::is_bad_input(&err) {
        PyValueError::new_err(message)
    } else {
        PyRuntimeError::new_err(message)
    }
}

/// Messages name command-line options (`--set k_b=-1`, `--periods`); name the keyword
/// arguments instead.
fn python_message(message: &str) -> String {
    let message = message
        .replace(" (fix it with --set or in --config)", "")
        .replace("--set ", "");
    let mut out = String::with_capacity(message.len());
    let mut rest = message.as_str();
    while let Some(i) = rest.find("--") {
        out.push_str(&rest[..i]);
        let option = &rest[i + 2..];
        let end = option
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
            .unwrap_or(option.len());
        out.push_str(&option[..end].replace('-', "_"));
        rest = &option[end..];
    }
    out.push_str(rest);
    out
}

/// Run `work` on its own thread with the GIL released, checking for signals meanwhile. On a
/// signal `cancel` (when given) is raised and the thread joined before the error returns.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    cancel: Option<Arc<AtomicBool>>,
    work: impl FnOnce() -> anyhow::Result<T> + Send + 'static,
) -> PyResult<T> {
    let (sender, receiver) = mpsc::channel();
    // `allow_threads` needs a `Sync` view of the receiver.
    let receiver = std::sync::Mutex::new(receiver);
    let handle = std::thread::spawn(move || {
        let _ = sender.send(work());
    });
    loop {
        match py.allow_threads(|| {
            receiver
                .lock()
                .map_or(Err(RecvTimeoutError::Disconnected), |r| {
                    r.recv_timeout(SIGNAL_POLL)
                })
        }) {
            Ok(result) => {
                let _ = handle.join();
                return result.map_err(python_error);
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err("the computation failed (panicked)"));
            }
            Err(RecvTimeoutError::Timeout) => {
                if let Err(signal) = py.check_signals() {
                    if let Some(flag) = &cancel {
                        flag.store(true, Ordering::SeqCst);
                        py.allow_threads(|| {
                            let _ = handle.join();
                        });
                    }
                    return Err(signal);
                }
            }
        }
    }
}

/// The options shared by every simulating call.
#[derive(Clone)]
struct Common {
    options: SimOptions,
    system: SystemName,
}

impl Common {
    #[allow(clippy::too_many_arguments)]
    fn new(
        system: &str,
        seats: Option<String>,
        transient: Option<u64>,
        periods: Option<u64>,
        integrator: Option<&str>,
        steps_per_period: Option<u32>,
        rtol: Option<f64>,
        atol: Option<f64>,
        threads: Option<usize>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Common> {
        let system = SystemName::from_name(system).ok_or_else(|| {
            let names: Vec<&str> = SystemName::ALL.iter().map(|s| s.as_str()).collect();
            PyValueError::new_err(format!(
                "system={system:?}: not a system; use one of {}",
                names.join(", ")
            ))
        })?;
        let integrator = match integrator {
            None => None,
            Some("rk4") => Some(Method::Rk4),
            Some("dop853") => Some(Method::Dop853),
            Some(other) => {
                return Err(PyValueError::new_err(format!(
                    "integrator={other:?}: use \"rk4\" or \"dop853\""
                )))
            }
        };
        let mut set = Vec::new();
        if let Some(params) = params {
            for (key, value) in params.iter() {
                let name: String = key.extract()?;
                let value: f64 = value
                    .extract()
                    .map_err(|_| PyValueError::new_err(format!("{name}: must be a number")))?;
                // `{}` prints the shortest text that parses back to the same float.
                set.push(format!("{name}={value}"));
            }
        }
        Ok(Common {
            options: SimOptions {
                set,
                seats,
                integrator,
                steps_per_period,
                rtol,
                atol,
                transient,
                periods,
                threads,
                ..SimOptions::default()
            },
            system,
        })
    }
}

/// A column of numbers, moved into a numpy array without copying.
fn array<'py>(py: Python<'py>, values: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, values)
}

/// A JSON value as the equivalent Python object.
fn json_to_python(py: Python<'_>, value: &Value) -> PyResult<PyObject> {
    Ok(match value {
        Value::Null => py.None(),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => u.into_pyobject(py)?.into_any().unbind(),
            (None, Some(i), _) => i.into_pyobject(py)?.into_any().unbind(),
            (_, _, Some(f)) => f.into_pyobject(py)?.into_any().unbind(),
            _ => py.None(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_python(py, item)?)?;
            }
            list.into_any().unbind()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, json_to_python(py, v)?)?;
            }
            dict.into_any().unbind()
        }
    })
}

/// Named columns, as Rust computes them.
type Columns = Vec<(String, Vec<f64>)>;

fn columns_to_dict<'py>(py: Python<'py>, columns: Columns) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (name, values) in columns {
        dict.set_item(name, array(py, values))?;
    }
    Ok(dict)
}

/// Every vehicle parameter: a list of dicts with `name`, `unit`, `default` and `doc`.
#[pyfunction]
fn params(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let list = PyList::empty(py);
    for info in Params::INFO {
        let d = PyDict::new(py);
        d.set_item("name", info.name)?;
        d.set_item("unit", info.unit)?;
        d.set_item("default", info.default)?;
        d.set_item("doc", info.meaning)?;
        list.append(d)?;
    }
    Ok(list)
}

/// The widest vector instructions the calls use: with `choice` (`"auto"`, `"avx512"`,
/// `"avx2"` or `"baseline"`, as the command line's `RIDECHAOS_ISA`), chooses them for the
/// calls from now on. Returns those in use (`"avx512"`, `"avx2"` or `"baseline"`). Every
/// choice gives the same results to the last bit; only the speed differs.
#[pyfunction]
#[pyo3(signature = (choice=None))]
fn instructions(choice: Option<&str>) -> PyResult<&'static str> {
    use ridechaos::core::isa::{choose, in_use};
    if let Some(choice) = choice {
        choose(choice).map_err(|e| PyValueError::new_err(format!("instructions: {e}")))?;
    }
    Ok(in_use().name())
}

/// The names of the systems every analysis runs on (`system=` of the calls).
#[pyfunction]
fn systems() -> Vec<&'static str> {
    SystemName::ALL.iter().map(|s| s.as_str()).collect()
}

struct SimulateTask {
    samples_per_period: Option<u64>,
    accelerations: bool,
}

impl Analysis for SimulateTask {
    type Output = Columns;

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> anyhow::Result<Columns> {
        let samples = self
            .samples_per_period
            .unwrap_or(model.setup.steps_per_period());
        if samples == 0 {
            return Err(ridechaos::bad_input(
                "--samples-per-period must be at least 1",
            ));
        }
        let trajectory = simulate_system(
            &model.system,
            &model.setup.integrator,
            model.y0,
            &model.window(samples),
        )?;
        let dim = model.dim();
        let mut columns: Columns = vec![("t".to_string(), trajectory.times.clone())];
        for (i, name) in model.names.iter().enumerate() {
            columns.push((
                name.clone(),
                trajectory.states.iter().map(|y| y[i]).collect(),
            ));
        }
        if self.accelerations {
            let vehicle = model.vehicle().ok_or_else(|| {
                ridechaos::bad_input("--accelerations: only the vehicle has accelerations")
            })?;
            let half = dim / 2;
            let mut acc: Vec<Vec<f64>> = vec![Vec::with_capacity(trajectory.times.len()); half];
            for (t, y) in trajectory.times.iter().zip(&trajectory.states) {
                let mut state = [0.0; STATE_LEN];
                state.copy_from_slice(&y[..STATE_LEN]);
                for (column, a) in acc.iter_mut().zip(vehicle.accelerations(*t, &state)) {
                    column.push(a);
                }
            }
            for (k, column) in acc.into_iter().enumerate() {
                columns.push((format!("{}_ddot", model.names[k]), column));
            }
        }
        Ok(columns)
    }
}

/// Integrate and return the kept time series: `t` and every coordinate and velocity by its
/// command-line name (plus `NAME_ddot` with `accelerations=True`), as numpy arrays.
#[pyfunction]
#[pyo3(signature = (*, system="vehicle", seats=None, transient=None, periods=None,
    samples_per_period=None, accelerations=false, integrator=None, steps_per_period=None,
    rtol=None, atol=None, **params))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    system: &str,
    seats: Option<String>,
    transient: Option<u64>,
    periods: Option<u64>,
    samples_per_period: Option<u64>,
    accelerations: bool,
    integrator: Option<&str>,
    steps_per_period: Option<u32>,
    rtol: Option<f64>,
    atol: Option<f64>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let common = Common::new(
        system,
        seats,
        transient,
        periods,
        integrator,
        steps_per_period,
        rtol,
        atol,
        None,
        params,
    )?;
    let columns = interruptible(py, None, move || {
        with_system(
            &common.options,
            common.system,
            SimulateTask {
                samples_per_period,
                accelerations,
            },
        )
    })?;
    columns_to_dict(py, columns)
}

struct ClassifyTask {
    coord: Option<String>,
    lyapunov: bool,
}

impl Analysis for ClassifyTask {
    type Output = Value;

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> anyhow::Result<Value> {
        let coord = model.coord(self.coord.as_deref())?;
        let settings = ClassifySettings {
            observable: coord,
            observable_rate: match model.rate(coord) {
                Rate::State(j) => Some(j),
                Rate::Derivative => None,
            },
            ..ClassifySettings::default()
        };
        let indicators = Indicators {
            lyapunov: self.lyapunov,
            spectrum: true,
        };
        let window = model.window(ANALYSIS_SAMPLES_PER_PERIOD);
        let (trajectory, contact) = model.simulate_with_contact(&window);
        let classification = match &trajectory {
            Ok(tr) => classify_trajectory(
                &model.system,
                &model.setup.integrator,
                tr,
                &window,
                &settings,
                indicators,
            ),
            Err(e) => Classification::diverged(e),
        };
        let mut summary = serde_json::to_value(&classification)?;
        model.note_contact(&mut summary, contact.as_ref());
        Ok(summary)
    }
}

/// The verdict on the motion with its evidence: a dict with the fields of
/// `ridechaos classify --json` (`verdict`, `period`, `mle_per_s`, `evidence`; for the
/// vehicle also `tyre_contact` and `contact`, per wheel fl, fr, rl, rr: `airborne_fraction`,
/// `tension_fraction`, `flights`, `longest_flight_s` over the kept window).
#[pyfunction]
#[pyo3(signature = (*, system="vehicle", coord=None, lyapunov=true, seats=None,
    transient=None, periods=None, integrator=None, steps_per_period=None, rtol=None,
    atol=None, **params))]
#[allow(clippy::too_many_arguments)]
fn classify<'py>(
    py: Python<'py>,
    system: &str,
    coord: Option<String>,
    lyapunov: bool,
    seats: Option<String>,
    transient: Option<u64>,
    periods: Option<u64>,
    integrator: Option<&str>,
    steps_per_period: Option<u32>,
    rtol: Option<f64>,
    atol: Option<f64>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<PyObject> {
    let common = Common::new(
        system,
        seats,
        transient,
        periods,
        integrator,
        steps_per_period,
        rtol,
        atol,
        None,
        params,
    )?;
    let value = interruptible(py, None, move || {
        with_system(
            &long_window(&common.options, common.system),
            common.system,
            ClassifyTask { coord, lyapunov },
        )
    })?;
    json_to_python(py, &value)
}

struct LyapunovTask {
    renormalise_every: u64,
    seed: u64,
}

/// The maximal exponent and its running estimate.
struct LyapunovResult {
    mle: f64,
    times: Vec<f64>,
    running: Vec<f64>,
    block_mean: f64,
    standard_error: f64,
    converged: bool,
}

impl Analysis for LyapunovTask {
    type Output = LyapunovResult;

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> anyhow::Result<LyapunovResult> {
        if self.renormalise_every == 0 {
            return Err(ridechaos::bad_input(
                "--renormalise-every must be at least 1",
            ));
        }
        if model.setup.periods < self.renormalise_every {
            return Err(ridechaos::bad_input(format!(
                "--periods {} is shorter than one renormalisation interval (--renormalise-every {})",
                model.setup.periods, self.renormalise_every
            )));
        }
        let settings = LyapunovSettings {
            integrator: model.setup.integrator,
            transient_periods: model.setup.transient,
            periods: model.setup.periods,
            renormalise_every: self.renormalise_every,
            max_step: f64::INFINITY,
            seed: self.seed,
        };
        let mut result = max_exponent(&model.system, model.y0, &settings)?;
        let c = &result.convergence;
        Ok(LyapunovResult {
            mle: result.maximal(),
            block_mean: c.block_mean,
            standard_error: c.standard_error,
            converged: c.converged,
            running: std::mem::take(&mut result.running[0]),
            times: std::mem::take(&mut result.times),
        })
    }
}

/// The maximal Lyapunov exponent (1/s) by the tangent method, with its running estimate
/// (`t`, seconds since the transient, and `running`, 1/s) and the block estimate of its
/// convergence, as `ridechaos lyapunov --json`.
#[pyfunction]
#[pyo3(signature = (*, system="vehicle",
    renormalise_every=ridechaos::defaults::LYAPUNOV_RENORMALISE_EVERY,
    seed=ridechaos::defaults::LYAPUNOV_SEED, seats=None,
    transient=None, periods=None, integrator=None, steps_per_period=None, rtol=None,
    atol=None, **params))]
#[allow(clippy::too_many_arguments)]
fn lyapunov<'py>(
    py: Python<'py>,
    system: &str,
    renormalise_every: u64,
    seed: u64,
    seats: Option<String>,
    transient: Option<u64>,
    periods: Option<u64>,
    integrator: Option<&str>,
    steps_per_period: Option<u32>,
    rtol: Option<f64>,
    atol: Option<f64>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let common = Common::new(
        system,
        seats,
        transient,
        periods,
        integrator,
        steps_per_period,
        rtol,
        atol,
        None,
        params,
    )?;
    let r = interruptible(py, None, move || {
        with_system(
            &long_window(&common.options, common.system),
            common.system,
            LyapunovTask {
                renormalise_every,
                seed,
            },
        )
    })?;
    let d = PyDict::new(py);
    d.set_item("mle_per_s", r.mle)?;
    d.set_item("converged", r.converged)?;
    d.set_item("block_mean_per_s", finite(r.block_mean))?;
    d.set_item("standard_error_per_s", finite(r.standard_error))?;
    d.set_item("t", array(py, r.times))?;
    d.set_item("running", array(py, r.running))?;
    Ok(d)
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

struct PoincareTask;

impl Analysis for PoincareTask {
    type Output = Columns;

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> anyhow::Result<Columns> {
        let t = simulate_system(
            &model.system,
            &model.setup.integrator,
            model.y0,
            &model.window(0),
        )?;
        let mut columns: Columns = vec![("t".to_string(), t.section_times.clone())];
        for (i, name) in model.names.iter().enumerate() {
            columns.push((name.clone(), t.section.iter().map(|y| y[i]).collect()));
        }
        Ok(columns)
    }
}

/// The stroboscopic Poincare section: the state at `t = n T` (T the forcing period) over the
/// kept window, as `t` and every state name (numpy arrays), as `ridechaos poincare`.
#[pyfunction]
#[pyo3(signature = (*, system="vehicle", seats=None, transient=None, periods=None,
    integrator=None, steps_per_period=None, rtol=None, atol=None, **params))]
#[allow(clippy::too_many_arguments)]
fn poincare<'py>(
    py: Python<'py>,
    system: &str,
    seats: Option<String>,
    transient: Option<u64>,
    periods: Option<u64>,
    integrator: Option<&str>,
    steps_per_period: Option<u32>,
    rtol: Option<f64>,
    atol: Option<f64>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let common = Common::new(
        system,
        seats,
        transient,
        periods,
        integrator,
        steps_per_period,
        rtol,
        atol,
        None,
        params,
    )?;
    let columns = interruptible(py, None, move || {
        with_system(&common.options, common.system, PoincareTask)
    })?;
    columns_to_dict(py, columns)
}

struct SpectrumTask {
    coord: Option<String>,
    welch_segment: Option<usize>,
}

impl Analysis for SpectrumTask {
    type Output = Columns;

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> anyhow::Result<Columns> {
        let coord = model.coord(self.coord.as_deref())?;
        let spp = ANALYSIS_SAMPLES_PER_PERIOD;
        let samples = (model.setup.periods * spp) as usize;
        let segment = self.welch_segment.map_or(samples, |s| s.min(samples));
        if segment < 16 {
            return Err(ridechaos::bad_input(format!(
                "the spectrum needs at least 16 samples (have {segment}): raise --periods or --segment"
            )));
        }
        let trajectory = simulate_system(
            &model.system,
            &model.setup.integrator,
            model.y0,
            &model.window(spp),
        )?;
        // The last sample repeats the phase of the first: a whole number of periods.
        let series: Vec<f64> = trajectory.states[..samples]
            .iter()
            .map(|y| y[coord])
            .collect();
        let dt = trajectory.period / spp as f64;
        let spectrum = match self.welch_segment {
            None => periodogram(&series, dt, &PeriodogramParams::default())?,
            Some(_) => welch(&series, dt, &WelchParams::new(segment))?,
        };
        let power_db = spectrum.psd_db();
        Ok(vec![
            ("freq_hz".to_string(), spectrum.freq_hz),
            ("psd".to_string(), spectrum.psd),
            ("power_db".to_string(), power_db),
        ])
    }
}

/// The one-sided power spectrum of `coord` (default `z_s`, or the first state): `freq_hz`,
/// `psd` (unit^2/Hz) and `power_db`, over the kept window sampled 64 times per period; a
/// Hann-windowed periodogram, or Welch's average with `segment=N` samples per segment.
#[pyfunction]
#[pyo3(signature = (*, system="vehicle", coord=None, segment=None, seats=None,
    transient=None, periods=None, integrator=None, steps_per_period=None, rtol=None,
    atol=None, **params))]
#[allow(clippy::too_many_arguments)]
fn spectrum<'py>(
    py: Python<'py>,
    system: &str,
    coord: Option<String>,
    segment: Option<usize>,
    seats: Option<String>,
    transient: Option<u64>,
    periods: Option<u64>,
    integrator: Option<&str>,
    steps_per_period: Option<u32>,
    rtol: Option<f64>,
    atol: Option<f64>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let common = Common::new(
        system,
        seats,
        transient,
        periods,
        integrator,
        steps_per_period,
        rtol,
        atol,
        None,
        params,
    )?;
    let columns = interruptible(py, None, move || {
        with_system(
            &common.options,
            common.system,
            SpectrumTask {
                coord,
                welch_segment: segment,
            },
        )
    })?;
    columns_to_dict(py, columns)
}

/// What a bifurcation sweep gives back.
struct BifurcationResult {
    coords: Vec<String>,
    records: Vec<(Point, PointOutcome)>,
}

/// A bifurcation diagram over `param` at `values`: any finite, ascending, evenly spaced
/// array (`numpy.linspace`, `numpy.arange`), the grid of `ridechaos bifurcation --from
/// values[0] --to values[-1] --step (values[1] - values[0])`. Returns per point
/// `param`, `verdict`, `period`, `mle_per_s`, `zero_one_k`, `distinct_points`, and
/// `samples`: per coordinate the section samples as arrays `param` and `value` (the rows
/// of `bifurcation.csv`).
#[pyfunction]
#[pyo3(signature = (*, param, values, coord=vec!["z_s".to_string()], mode="continuation",
    direction="up", lyapunov=false, max_step=None, threads=None, seats=None, transient=None,
    periods=None, integrator=None, steps_per_period=None, rtol=None, atol=None, **params))]
#[allow(clippy::too_many_arguments)]
fn bifurcation<'py>(
    py: Python<'py>,
    param: String,
    values: Vec<f64>,
    coord: Vec<String>,
    mode: &str,
    direction: &str,
    lyapunov: bool,
    max_step: Option<f64>,
    threads: Option<usize>,
    seats: Option<String>,
    transient: Option<u64>,
    periods: Option<u64>,
    integrator: Option<&str>,
    steps_per_period: Option<u32>,
    rtol: Option<f64>,
    atol: Option<f64>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    use ridechaos::core::sweep::{Direction, SweepMode};
    let common = Common::new(
        "vehicle",
        seats,
        transient,
        periods,
        integrator,
        steps_per_period,
        rtol,
        atol,
        threads,
        params,
    )?;
    let mode = match mode {
        "continuation" => SweepMode::Continuation,
        "independent" => SweepMode::Independent,
        other => {
            return Err(PyValueError::new_err(format!(
                "mode={other:?}: use \"continuation\" or \"independent\""
            )))
        }
    };
    let direction = match direction {
        "up" => Direction::Up,
        "down" => Direction::Down,
        other => {
            return Err(PyValueError::new_err(format!(
                "direction={other:?}: use \"up\" or \"down\""
            )))
        }
    };
    let max_step = match max_step {
        None => f64::INFINITY,
        Some(h) if h.is_finite() && h > 0.0 => h,
        Some(h) => {
            return Err(PyValueError::new_err(format!(
                "max_step={h}: must be a positive number of seconds"
            )))
        }
    };
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&cancel);
    let result = interruptible(py, Some(cancel), move || {
        let setup = ridechaos::setup::Setup::from_options(&common.options)?;
        check_param(&param, "--param")?;
        let vehicle = setup.vehicle()?;
        let coords = parse_coords(&coord, &vehicle)?;
        let grid = grid_of_values(&values)?;
        check_points(
            &setup.params,
            grid.values().map(|v| vec![(param.as_str(), v)]),
            "values",
        )?;
        let parallelism =
            Parallelism::new(setup.threads).map_err(|e| ridechaos::bad_input(e.to_string()))?;
        let sweep = Sweep::new(grid, direction, mode).with_parallelism(parallelism);
        let settings = setup.point_settings(max_step, lyapunov, 0.0, 0.0);
        let task = VehicleTask::new(
            setup.params,
            setup.seats,
            vec![param.clone()],
            coords.clone(),
            settings,
            vehicle.dof(),
        );
        let mut sink = Collect::new();
        let control = RunControl {
            resume: None,
            cancel: Some(&flag),
            max_points: None,
        };
        sweep
            .run(&task, &[0.0; STATE_LEN], &control, &mut sink, &mut ())
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        Ok(BifurcationResult {
            coords: coords.into_iter().map(|c| c.name).collect(),
            records: sink
                .records
                .into_iter()
                .map(|r| (r.point, r.output))
                .collect(),
        })
    })?;
    let d = PyDict::new(py);
    let records = &result.records;
    d.set_item(
        "index",
        records.iter().map(|(p, _)| p.index).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "param",
        array(py, records.iter().map(|(p, _)| p.value).collect()),
    )?;
    d.set_item(
        "verdict",
        records
            .iter()
            .map(|(_, o)| o.verdict.name())
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "period",
        records.iter().map(|(_, o)| o.period).collect::<Vec<_>>(),
    )?;
    let optional = |f: &dyn Fn(&PointOutcome) -> Option<f64>| -> Vec<f64> {
        records
            .iter()
            .map(|(_, o)| f(o).unwrap_or(f64::NAN))
            .collect()
    };
    d.set_item("mle_per_s", array(py, optional(&|o| o.mle_per_s)))?;
    d.set_item("zero_one_k", array(py, optional(&|o| o.zero_one_k)))?;
    d.set_item(
        "distinct_points",
        records
            .iter()
            .map(|(_, o)| o.distinct_points)
            .collect::<Vec<_>>(),
    )?;
    let samples = PyDict::new(py);
    for (k, name) in result.coords.iter().enumerate() {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for (p, o) in records {
            for &v in &o.section[k] {
                xs.push(p.value);
                ys.push(v);
            }
        }
        let pair = PyDict::new(py);
        pair.set_item("param", array(py, xs))?;
        pair.set_item("value", array(py, ys))?;
        samples.set_item(name, pair)?;
    }
    d.set_item("samples", samples)?;
    Ok(d)
}

/// The native part of the `ridechaos` package.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(params, m)?)?;
    m.add_function(wrap_pyfunction!(systems, m)?)?;
    m.add_function(wrap_pyfunction!(instructions, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(classify, m)?)?;
    m.add_function(wrap_pyfunction!(lyapunov, m)?)?;
    m.add_function(wrap_pyfunction!(poincare, m)?)?;
    m.add_function(wrap_pyfunction!(spectrum, m)?)?;
    m.add_function(wrap_pyfunction!(bifurcation, m)?)?;
    Ok(())
}

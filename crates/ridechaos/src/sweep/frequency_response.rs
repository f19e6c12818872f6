//! `frequency-response`: the amplitude (max |x| over the kept window) of some coordinates
//! against the forcing frequency, the state continued from step to step, with the jumps of
//! each sweep and the hysteresis bands where an up and a down sweep disagree.
//!
//! [`Response::plan`] validates a request, [`Response::run`] runs its sweeps (the up and the
//! down sweep side by side on two threads, with the bytes either gives alone) into the parts
//! of a staging folder, and [`write_summary`] finds the jumps and bands in the finished CSV
//! files. The files: `frequency_response.csv` (`freq_hz, direction, coord, amplitude`: the
//! up sweep first, each in visiting order, a point's coordinates in `--coord` order; the
//! amplitude is empty at a diverged point), `points.csv` (`index, freq_hz, direction,
//! verdict, period, mle_per_s, section_period`, and `settled_after` when settling, then under
//! the unilateral tyre law the task's contact columns), `jumps.csv`, `features.json` and
//! `frequency_response.png`.
//!
//! By default each frequency's transient ends once its section settles (see [`Settling`]):
//! the fixed window is then its cap, and a settled frequency keeps
//! [`SETTLED_KEPT_PERIODS`]. Once three frequencies in a row have ended settled along a
//! smooth branch, the next one starts from the state extrapolated along it rather than from the
//! last end state ([`PredictedChain`]). With [`ResponseRequest::settle_tolerance`] `None`,
//! or under unilateral tyre contact, every frequency gets the fixed window and starts where
//! the last one ended.
//!
//! By default no orbit is confirmed by Newton shooting (on the 11-DOF model 3-8 ms a point
//! above 0.5 Hz, up to 125 ms at 0.01 Hz: the 0.01-10 Hz grid up and down takes about 2.4
//! times as long with it, measured on a 2-core AMD EPYC): no point is then `periodic`, a
//! point whose section repeats is `undetermined` with its `section_period`, and the bands
//! that are not period-1 are read from the section period (`period_1_evidence: "section"`).
//! With [`ResponseRequest::confirm_orbits`] Newton runs from each frequency's settled state
//! and the bands are read from the confirmed orbits (`"newton"`).

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Result};
use ridechaos_core::sweep::jumps::{find_jumps, hysteresis_bands, Jump, Threshold};
use ridechaos_core::sweep::{
    Direction, GridOptions, Point, PointOutcome, PointSettings, Shard, Sweep, SweepMode,
    SweepOutcome, SweepReport,
};
use ridechaos_io::{CsvWriter, FileSpec, IoError, Part, PartSink, Rows, Staging, Val};
use ridechaos_models::vehicle::{
    ChainState, Coord, ParamError, PredictedChain, Settling, TyreContact, VehicleTask, CHAIN_START,
    CHAIN_STATE_LEN,
};
use ridechaos_plot::{Axes, Curve, FigureSpec, FrequencyResponse, Panel};
use serde_json::{json, Value};

use super::{
    build_grid, check_points, identity_coords, optional_column, parse_coords, period_val,
    read_table, ExtraColumns,
};
use crate::bad_input;
use crate::limits::check_sweep_work_each;
use crate::output::Figure;
use crate::setup::Setup;

/// Default forcing periods discarded per point.
pub const DEFAULT_TRANSIENT: u64 = 20;
/// Default forcing periods kept per point.
pub const DEFAULT_PERIODS: u64 = 10;
/// Default largest step: 20 steps per period of the tyre modes near 14 Hz.
pub const DEFAULT_MAX_STEP: f64 = 1.0 / (20.0 * 14.0);
/// Default settling tolerance: a tenth of the classifier's period-detection floor (`1e-5`
/// of the motion's range), so that the kept section of a settled frequency is period 1 to
/// the classifier as well (at `1e-5` a few settled points on the 0.01-10 Hz grid by 0.01 Hz
/// were still moving past that floor over the kept periods).
pub const DEFAULT_SETTLE_TOLERANCE: f64 = 1e-6;
/// Periods kept at a settled frequency: the amplitude needs one period, and the section
/// period test (period 1 at a settled point) sees the section return twice, over three
/// section points.
pub const SETTLED_KEPT_PERIODS: u64 = 2;

/// Columns of `frequency_response.csv`.
pub const RESPONSE_HEADER: [&str; 4] = ["freq_hz", "direction", "coord", "amplitude"];
/// Columns of `points.csv`.
pub const POINTS_HEADER: [&str; 7] = [
    "index",
    "freq_hz",
    "direction",
    "verdict",
    "period",
    "mle_per_s",
    "section_period",
];
/// The column `points.csv` adds when the transients settle: transient periods integrated.
pub const SETTLED_AFTER_COLUMN: &str = "settled_after";

/// What to sweep.
#[derive(Debug, Clone)]
pub struct ResponseRequest {
    /// Lowest forcing frequency (Hz).
    pub from: f64,
    /// Highest forcing frequency (Hz).
    pub to: f64,
    /// Frequency step (Hz): `f_i = from + i * step`.
    pub step: f64,
    /// The sweeps, in the order their points are counted (up first).
    pub directions: Vec<Direction>,
    /// Coordinates whose amplitude and section are recorded (state names).
    pub coords: Vec<String>,
    /// Relative change of amplitude between neighbouring steps that counts as a jump.
    pub jump_threshold: f64,
    /// Absolute floor of that change (m or rad).
    pub jump_floor: f64,
    /// Least transient per point (s).
    pub min_transient_s: f64,
    /// Least kept window per point (s).
    pub min_window_s: f64,
    /// Largest integration step (s).
    pub max_step: f64,
    /// End each frequency's transient once its section settles within this relative
    /// tolerance (see [`Settling`]); `None` for the fixed windows.
    pub settle_tolerance: Option<f64>,
    /// Measure the maximal exponent at every point (a confirmed periodic orbit's from its
    /// Floquet multipliers).
    pub lyapunov: bool,
    /// Confirm each frequency's orbit by Newton shooting from its settled state (else no
    /// point is called periodic).
    pub confirm_orbits: bool,
    /// The part of the grid this run computes.
    pub shard: Shard,
    /// The figure drawn from the finished data (a PNG by default, or none).
    pub figure: Figure,
}

type Outcome = SweepOutcome<ChainState, ParamError, IoError>;

/// A validated frequency response, ready to run.
pub struct Response {
    /// The common settings, with the response's default window where none was given.
    pub setup: Setup,
    /// The recorded coordinates.
    pub coords: Vec<Coord>,
    /// Degrees of freedom of the model.
    pub dof: usize,
    /// The sweeps, up first.
    pub sweeps: Vec<Sweep>,
    /// What each point computes.
    pub settings: PointSettings,
    /// What identifies the run (staging folder and manifest).
    pub identity: Value,
    /// How the transients end early, if they do.
    pub settling: Option<Settling>,
    /// The figure drawn from the finished data.
    pub figure: Figure,
    task: VehicleTask,
}

impl Response {
    /// Check `request` against `setup` (its window defaults to [`DEFAULT_TRANSIENT`] and
    /// [`DEFAULT_PERIODS`] where neither an option nor `--config` gives it) and size the work.
    pub fn plan(mut setup: Setup, request: &ResponseRequest) -> Result<Response> {
        if !setup.given.transient {
            setup.transient = DEFAULT_TRANSIENT;
        }
        if !setup.given.periods {
            setup.periods = DEFAULT_PERIODS;
        }
        for (value, option) in [
            (request.min_transient_s, "--min-transient-s"),
            (request.min_window_s, "--min-window-s"),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(bad_input(format!(
                    "{option} {value}: must be a number of seconds >= 0"
                )));
            }
        }
        if let Some(tolerance) = request.settle_tolerance {
            if !(tolerance.is_finite() && tolerance > 0.0) {
                return Err(bad_input(format!(
                    "--settle-tolerance {tolerance}: must be a number > 0"
                )));
            }
        }
        for (value, option) in [
            (request.jump_threshold, "--jump-threshold"),
            (request.jump_floor, "--jump-floor"),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(bad_input(format!("{option} {value}: must be >= 0")));
            }
        }
        let vehicle = setup.sweep_vehicle()?;
        let coords = parse_coords(&request.coords, &vehicle)?;
        let grid = build_grid(
            request.from,
            request.to,
            request.step,
            &GridOptions::DEFAULT,
        )?;
        check_points(
            &setup.params,
            grid.values().map(|v| vec![("freq", v)]),
            "--from/--to",
        )?;
        let sweeps = request
            .directions
            .iter()
            .map(|&d| {
                Sweep::new(grid, d, SweepMode::Continuation)
                    .with_shard(request.shard)
                    .map_err(|e| bad_input(e.to_string()))
            })
            .collect::<Result<Vec<_>>>()?;
        let settings = setup.point_settings(
            request.max_step,
            request.lyapunov,
            request.min_transient_s,
            request.min_window_s,
        );
        let periods: Vec<f64> = grid.values().map(|f| 1.0 / f).collect();
        check_sweep_work_each(&setup, &settings, &periods, request.directions.len())?;
        // The contact tally of the unilateral law is stated over the fixed window.
        let settling = request
            .settle_tolerance
            .filter(|_| setup.road.tyre_contact == TyreContact::Bilateral)
            .map(|tolerance| Settling {
                tolerance,
                kept_periods: SETTLED_KEPT_PERIODS,
            });
        let mut identity = json!({
            "command": "frequency-response",
            "param": "freq",
            "grid": {"from": grid.from(), "step": grid.step(), "count": grid.len()},
            "mode": SweepMode::Continuation,
            "directions": request.directions,
            "coords": coords.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
            "jump_threshold": {"relative": request.jump_threshold, "absolute": request.jump_floor},
            "parameters": setup.params_json(),
            "seats": setup.seat_letters(),
            "point": settings.json(),
            "confirm_orbits": request.confirm_orbits,
            "shard": request.shard.to_string(),
        });
        if let Some(s) = &settling {
            identity["settle"] = json!({"tolerance": s.tolerance, "kept_periods": s.kept_periods});
        }
        setup.note_tyre_contact(&mut identity);
        let mut task = VehicleTask::new(
            setup.params,
            setup.seats,
            vec!["freq".into()],
            coords.clone(),
            settings.clone(),
            vehicle.dof(),
        )
        .with_tyre_contact(setup.road.tyre_contact);
        if !request.confirm_orbits {
            task = task.without_orbit_confirmation();
        }
        if let Some(s) = settling {
            task = task.with_settling(s);
        }
        Ok(Response {
            setup,
            coords,
            dof: vehicle.dof(),
            sweeps,
            settings,
            identity,
            settling,
            figure: request.figure,
            task,
        })
    }

    /// Points over all sweeps, the whole grid once per direction.
    pub fn grid_points(&self) -> usize {
        self.sweeps.first().map_or(0, |s| s.grid().len()) * self.sweeps.len()
    }

    /// The files every sweep writes a part of (`points.csv` with [`SETTLED_AFTER_COLUMN`]
    /// when the transients settle, then the task's extra columns).
    pub fn files(&self) -> [FileSpec; 2] {
        let mut points = POINTS_HEADER.to_vec();
        if self.settling.is_some() {
            points.push(SETTLED_AFTER_COLUMN);
        }
        [
            FileSpec {
                name: "frequency_response.csv",
                header: RESPONSE_HEADER.iter().map(|s| s.to_string()).collect(),
            },
            FileSpec {
                name: "points.csv",
                header: ExtraColumns::of(&self.task).header(&points),
            },
        ]
    }

    /// One part of `staging` per sweep (what an earlier run left is kept, for `--resume`).
    pub fn open_parts(&self, staging: &Staging) -> Result<Vec<Part<CHAIN_STATE_LEN>>> {
        let files = self.files();
        Ok(self
            .sweeps
            .iter()
            .map(|s| staging.part(s.direction().name(), &files, true))
            .collect::<Result<Vec<_>, _>>()?)
    }

    /// Run the sweeps into `parts` (from [`Response::open_parts`]), at most `max_points`
    /// points over all sweeps (the up sweep first), calling `on_point` after each point.
    /// With two sweeps and `threads >= 2` they run side by side.
    pub fn run(
        &self,
        parts: &mut [Part<CHAIN_STATE_LEN>],
        max_points: Option<usize>,
        on_point: &(dyn Fn() + Sync),
    ) -> Result<Vec<SweepReport<ChainState>>> {
        let extra = ExtraColumns::of(&self.task);
        let mut budget = max_points;
        let limits: Vec<Option<usize>> = self
            .sweeps
            .iter()
            .zip(parts.iter())
            .map(|(s, p)| {
                budget.map(|b| {
                    let take = b.min(s.total() - p.done());
                    budget = Some(b - take);
                    take
                })
            })
            .collect();
        let run_one =
            |sweep: &Sweep, part: &mut Part<CHAIN_STATE_LEN>, limit: Option<usize>| -> Outcome {
                let direction = sweep.direction();
                let (coords, extra) = (&self.coords, &extra);
                let settling = self.settling.is_some();
                let format = move |p: &Point, o: &PointOutcome| {
                    point_rows(p, o, direction, coords, settling, extra)
                };
                let control = part.control(limit);
                let mut sink = PartSink::new(part, &format);
                sweep.run(
                    &PredictedChain(&self.task),
                    &CHAIN_START,
                    &control,
                    &mut sink,
                    &mut |_, _| on_point(),
                )
            };
        if parts.len() == 2 && self.setup.threads >= 2 {
            let (first, second) = parts.split_at_mut(1);
            let (up, down) = std::thread::scope(|scope| {
                let down = scope.spawn(|| run_one(&self.sweeps[1], &mut second[0], limits[1]));
                let up = run_one(&self.sweeps[0], &mut first[0], limits[0]);
                (up, down.join())
            });
            let down = down.map_err(|_| anyhow!("the down sweep panicked"))?;
            Ok(vec![
                up.map_err(|e| anyhow!("{e}"))?,
                down.map_err(|e| anyhow!("{e}"))?,
            ])
        } else {
            self.sweeps
                .iter()
                .zip(parts.iter_mut())
                .zip(&limits)
                .map(|((s, p), &l)| run_one(s, p, l).map_err(|e| anyhow!("{e}")))
                .collect()
        }
    }

    /// Assemble the finished parts of `staging` and write the summary files into it; returns
    /// the summary.
    pub fn finish(&self, staging: &Staging) -> Result<Value> {
        let names: Vec<&str> = self.sweeps.iter().map(|s| s.direction().name()).collect();
        for file in &self.files() {
            staging.assemble(file.name, &file.header, &names)?;
        }
        write_summary(staging.path(), &self.identity, self.figure)
    }
}

/// The rows of one point: one amplitude per coordinate, then its verdict (with the transient
/// periods it used when `settling`, then the task's extra columns).
fn point_rows(
    p: &Point,
    o: &PointOutcome,
    direction: Direction,
    coords: &[Coord],
    settling: bool,
    extra: &ExtraColumns,
) -> Vec<Rows> {
    let dir = || Val::Text(direction.name().to_string());
    let amplitudes = coords
        .iter()
        .zip(&o.amplitude)
        .map(|(c, &a)| {
            let a = if a.is_finite() {
                Val::Num(a)
            } else {
                Val::Empty
            };
            vec![Val::Num(p.value), dir(), Val::Text(c.name.clone()), a]
        })
        .collect();
    let mut verdict = vec![
        Val::Num(p.index as f64),
        Val::Num(p.value),
        dir(),
        Val::Text(o.verdict_name().to_string()),
        period_val(o),
        Val::opt(o.mle_per_s),
        Val::opt(o.section_period.map(|k| k as f64)),
    ];
    if settling {
        verdict.push(Val::opt(o.settled_after.map(|n| n as f64)));
    }
    extra.push_cells(&mut verdict, o);
    vec![amplitudes, vec![verdict]]
}

/// Columns of `jumps.csv`.
pub const JUMPS_HEADER: [&str; 6] = [
    "coord",
    "direction",
    "freq_before_hz",
    "freq_after_hz",
    "amplitude_before",
    "amplitude_after",
];

/// One sweep of one coordinate on the ascending grid.
struct Series {
    direction: Direction,
    freq: Vec<f64>,
    amplitude: Vec<f64>,
}

/// Find jumps and bands in the finished CSV files of `dir`, write `jumps.csv`,
/// `features.json` and, unless `figure` is none, `frequency_response.png` or `.svg`;
/// returns the summary.
pub fn write_summary(dir: &Path, identity: &Value, figure: Figure) -> Result<Value> {
    let threshold = Threshold {
        relative: identity["jump_threshold"]["relative"]
            .as_f64()
            .unwrap_or(0.1),
        absolute: identity["jump_threshold"]["absolute"]
            .as_f64()
            .unwrap_or(0.0),
    };
    let coords = identity_coords(identity);
    let table = read_table(dir, "frequency_response.csv")?;
    let freq = table.column_f64("freq_hz")?;
    let dirs = table.column_text("direction")?;
    let names = table.column_text("coord")?;
    let amps = optional_column(&table, "amplitude")?;
    let mut per_coord: Vec<Vec<Series>> = Vec::new();
    for coord in &coords {
        let mut list = Vec::new();
        for direction in [Direction::Up, Direction::Down] {
            let mut pairs: Vec<(f64, f64)> = (0..freq.len())
                .filter(|&r| names[r] == coord && dirs[r] == direction.name())
                .map(|r| (freq[r], amps[r].unwrap_or(f64::NAN)))
                .collect();
            if pairs.is_empty() {
                continue;
            }
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
            list.push(Series {
                direction,
                freq: pairs.iter().map(|p| p.0).collect(),
                amplitude: pairs.iter().map(|p| p.1).collect(),
            });
        }
        per_coord.push(list);
    }

    let mut jumps_csv = CsvWriter::create(dir.join("jumps.csv"), &JUMPS_HEADER)?;
    let mut all_jumps = Vec::new();
    let mut all_bands = Vec::new();
    let mut features = serde_json::Map::new();
    let mut plot_jumps: Vec<(Vec<ridechaos_plot::Jump>, Vec<ridechaos_plot::Jump>)> = Vec::new();
    for (coord, series) in coords.iter().zip(&per_coord) {
        let mut entry = serde_json::Map::new();
        let mut marks = (Vec::new(), Vec::new());
        for s in series {
            let jumps: Vec<Jump> = find_jumps(&s.freq, &s.amplitude, s.direction, &threshold)
                .map_err(|e| anyhow!("{e}"))?;
            for j in &jumps {
                jumps_csv.write_row(&[
                    coord.as_str().into(),
                    j.direction.name().into(),
                    j.frequency_before.into(),
                    j.frequency_after.into(),
                    j.amplitude_before.into(),
                    j.amplitude_after.into(),
                ])?;
                all_jumps.push(json!({
                    "coord": coord,
                    "direction": j.direction,
                    "freq_before_hz": j.frequency_before,
                    "freq_after_hz": j.frequency_after,
                    "amplitude_before": j.amplitude_before,
                    "amplitude_after": j.amplitude_after,
                }));
                let mark = ridechaos_plot::Jump {
                    x: j.frequency(),
                    from: j.amplitude_before,
                    to: j.amplitude_after,
                };
                match s.direction {
                    Direction::Up => marks.0.push(mark),
                    Direction::Down => marks.1.push(mark),
                }
            }
            entry.insert(format!("jumps_{}", s.direction.name()), json!(jumps));
        }
        if let [up, down] = &series[..] {
            let bands = hysteresis_bands(&up.freq, &up.amplitude, &down.amplitude, &threshold)
                .map_err(|e| anyhow!("{e}"))?;
            for b in &bands {
                all_bands.push(json!({
                    "coord": coord,
                    "freq_low_hz": b.frequency_low,
                    "freq_high_hz": b.frequency_high,
                    "max_difference": b.max_difference,
                }));
            }
            entry.insert("hysteresis_bands".into(), json!(bands));
        }
        features.insert(coord.clone(), Value::Object(entry));
        plot_jumps.push(marks);
    }
    jumps_csv.finish()?;
    let evidence = Period1Evidence::of(identity);
    let irregular = non_period_one_bands(dir, evidence)?;
    let summary = json!({
        "jumps": all_jumps,
        "hysteresis_bands": all_bands,
        "non_period_1_bands": irregular,
        "period_1_evidence": evidence.name(),
    });
    let file = json!({
        "threshold": threshold,
        "coords": features,
        "non_period_1_bands": irregular,
        "period_1_evidence": evidence.name(),
    });
    ridechaos_io::write_atomic(
        dir.join("features.json"),
        format!("{}\n", serde_json::to_string_pretty(&file)?).as_bytes(),
    )?;
    if let Some(path) = figure.in_folder(dir, "frequency_response") {
        draw(path, &coords, &per_coord, &plot_jumps)?;
    }
    Ok(summary)
}

/// What makes a point period-1 in the summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Period1Evidence {
    /// A period-1 orbit confirmed by Newton shooting (`periodic`, period 1).
    Newton,
    /// A section that repeats with period 1 (no orbit confirmed).
    Section,
}

impl Period1Evidence {
    /// The evidence of the run that `identity` describes.
    fn of(identity: &Value) -> Period1Evidence {
        if identity["confirm_orbits"].as_bool() == Some(true) {
            Period1Evidence::Newton
        } else {
            Period1Evidence::Section
        }
    }

    fn name(self) -> &'static str {
        match self {
            Period1Evidence::Newton => "newton",
            Period1Evidence::Section => "section",
        }
    }
}

/// Maximal runs of grid points, per direction, where the motion is not period-1 (by
/// `evidence`) nor an equilibrium.
fn non_period_one_bands(dir: &Path, evidence: Period1Evidence) -> Result<Vec<Value>> {
    let table = read_table(dir, "points.csv")?;
    let freq = table.column_f64("freq_hz")?;
    let dirs = table.column_text("direction")?;
    let verdicts = table.column_text("verdict")?;
    let periods = match evidence {
        Period1Evidence::Newton => optional_column(&table, "period")?,
        Period1Evidence::Section => optional_column(&table, "section_period")?,
    };
    let mut bands = Vec::new();
    for direction in ["up", "down"] {
        let mut rows: Vec<usize> = (0..freq.len()).filter(|&r| dirs[r] == direction).collect();
        rows.sort_by(|&a, &b| freq[a].total_cmp(&freq[b]));
        let mut start: Option<usize> = None;
        let mut last = 0;
        for &r in &rows {
            let period_1 = periods[r] == Some(1.0)
                && (evidence == Period1Evidence::Section || verdicts[r] == "periodic");
            let regular = period_1 || verdicts[r] == "equilibrium";
            if regular {
                if let Some(s) = start.take() {
                    bands.push(band(
                        direction, freq[s], freq[last], &verdicts, &rows, s, last,
                    ));
                }
            } else if start.is_none() {
                start = Some(r);
            }
            last = r;
        }
        if let Some(s) = start {
            bands.push(band(
                direction, freq[s], freq[last], &verdicts, &rows, s, last,
            ));
        }
    }
    Ok(bands)
}

fn band(
    direction: &str,
    low: f64,
    high: f64,
    verdicts: &[&str],
    rows: &[usize],
    first: usize,
    last: usize,
) -> Value {
    let from = rows.iter().position(|&r| r == first).unwrap_or(0);
    let to = rows.iter().position(|&r| r == last).unwrap_or(from);
    let mut kinds: Vec<&str> = rows[from..=to].iter().map(|&r| verdicts[r]).collect();
    kinds.sort_unstable();
    kinds.dedup();
    json!({"direction": direction, "freq_low_hz": low, "freq_high_hz": high, "verdicts": kinds})
}

fn draw(
    path: PathBuf,
    coords: &[String],
    per_coord: &[Vec<Series>],
    jumps: &[(Vec<ridechaos_plot::Jump>, Vec<ridechaos_plot::Jump>)],
) -> Result<()> {
    let labels: Vec<String> = coords
        .iter()
        .map(|c| format!("max |{c}| ({})", Coord::unit(c)))
        .collect();
    let mut panels = Vec::new();
    for ((coord, series), (marks, label)) in
        coords.iter().zip(per_coord).zip(jumps.iter().zip(&labels))
    {
        let curve = |d: Direction| {
            series
                .iter()
                .find(|s| s.direction == d && s.amplitude.iter().any(|a| a.is_finite()))
                .map(|s| Curve::new(d.name(), &s.freq, &s.amplitude))
        };
        let response = FrequencyResponse {
            up: curve(Direction::Up),
            down: curve(Direction::Down),
            up_jumps: &marks.0,
            down_jumps: &marks.1,
        };
        if response.up.is_none() && response.down.is_none() {
            continue;
        }
        panels.push(Panel::frequency_response(
            Axes::new(coord.as_str(), "f (Hz)", label.as_str()),
            &response,
        ));
    }
    if panels.is_empty() {
        return Ok(());
    }
    let columns = if panels.len() > 2 { 2 } else { 1 };
    let rows = panels.len().div_ceil(columns) as u32;
    let spec = FigureSpec::new(path, "Frequency response", "f (Hz)", "")
        .with_size(1000 * columns as u32, (350 * rows + 100).max(700));
    ridechaos_plot::multi_panel(&spec, columns, &panels)?;
    Ok(())
}

//! Branches of periodic orbits of the vehicle in one of its parameters: the start settled
//! from rest, pseudo-arclength continuation and the doubled branches at period doublings;
//! the `continuation` command (its branch file, figure and summary).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use ridechaos_core::integrate::{integrate, Integrator, Stepper};
use ridechaos_core::periodic::{
    continue_orbits, switch_at_period_doubling, Bifurcation, BifurcationKind, Branch,
    ContinuationError, ContinuationSettings, ShootingSettings,
};
use ridechaos_core::simulation::{simulate_from, time_scale, Window};
use ridechaos_core::Linearized;
use ridechaos_io::{Cell, CsvWriter};
use ridechaos_models::vehicle::{Params, Seats, Vehicle, VehicleState, STATE_LEN};
use ridechaos_plot::{branches, Curve, FigureSpec};
use serde_json::{json, Value};

use crate::bad_input;
use crate::limits::Work;
use crate::output::{Figure, Output};
use crate::setup::SimOptions;
use crate::sweep::{check_param, param_label};
use crate::system::{with_system, Analysis, Model, SystemName};

/// The vehicle at any value of one parameter.
pub struct Family {
    /// The other parameters.
    pub base: Params,
    /// Passengers present.
    pub seats: Seats,
    /// The parameter that varies.
    pub name: String,
    /// Lower end of the range (both ends validated by [`Family::check_range`]).
    pub lo: f64,
    /// Upper end of the range.
    pub hi: f64,
}

impl Family {
    /// The vehicle at `p`, or why it is not valid.
    pub fn at(&self, p: f64) -> Result<Vehicle> {
        let mut params = self.base;
        params
            .set(&self.name, p)
            .map_err(|e| bad_input(format!("--param {}: {e}", self.name)))?;
        Vehicle::new(&params, self.seats)
            .map_err(|e| bad_input(format!("--param {} = {p}: {e}", self.name)))
    }

    /// Both ends of the range give valid vehicles.
    pub fn check_range(&self) -> Result<()> {
        self.at(self.lo)?;
        self.at(self.hi)?;
        Ok(())
    }

    /// The vehicle at `p`; a value just outside the valid set (a predictor or a difference
    /// quotient overshooting an end of the range) uses the nearest end instead.
    pub fn vehicle(&self, p: f64) -> Vehicle {
        self.at(p)
            .or_else(|_| self.at(p.clamp(self.lo, self.hi)))
            .expect("both ends of the range were validated")
    }
}

/// The state reached after the window's transient from rest.
pub fn settled(
    vehicle: &Vehicle,
    integrator: &Integrator,
    window: &Window,
) -> Result<VehicleState> {
    let period = time_scale(vehicle);
    let mut stepper = integrator.stepper(0.0, [0.0; STATE_LEN], period, window.max_step);
    integrate(
        vehicle,
        &mut stepper,
        window.transient_periods as f64 * period,
        &mut (),
    )
    .map_err(|e| anyhow::anyhow!("the simulation to the start diverged: {e}"))?;
    Ok(*Stepper::<Vehicle>::y(&stepper))
}

/// The period-`k` branch from `from` to `to` (started from the state settled at `from`),
/// then, with `switch`, the doubled branch at each of its period doublings.
#[allow(clippy::too_many_arguments)]
pub fn vehicle_branches(
    family: &Family,
    from: f64,
    to: f64,
    step: f64,
    k: u64,
    integrator: Integrator,
    window: &Window,
    switch: bool,
) -> Result<(Vec<Branch>, ContinuationSettings)> {
    family.check_range()?;
    let start = settled(&family.vehicle(from), &integrator, window)?;
    let settings = ContinuationSettings {
        step,
        shooting: ShootingSettings {
            integrator,
            max_step: window.max_step,
            ..ShootingSettings::default()
        },
        ..ContinuationSettings::default()
    };
    let build = |p: f64| family.vehicle(p);
    let primary = match continue_orbits(&build, start, k, from, to, &settings) {
        Ok(b) => b,
        Err(ContinuationError::StartNotConverged { residual, failure }) => {
            return Err(bad_input(format!(
                "Newton did not converge on a period-{k} orbit at {} = {from} \
                 (residual {residual:.2e}, {failure:?}): try another --period, a longer \
                 --transient or another --from",
                family.name
            )))
        }
        Err(e @ ContinuationError::BadRange { .. }) => {
            return Err(bad_input(format!("--from, --to and --step: {e}")))
        }
    };
    let mut all = vec![primary];
    if switch {
        let doublings: Vec<Bifurcation> = all[0]
            .bifurcations
            .iter()
            .filter(|b| b.kind == BifurcationKind::PeriodDoubling)
            .cloned()
            .collect();
        for b in &doublings {
            if let Some(branch) = switch_at_period_doubling(&build, b, from, to, &settings) {
                all.push(branch);
            }
        }
    }
    Ok((all, settings))
}

/// What `continuation` follows: the period-`period` orbits in `param` from `from` to `to`
/// (either direction), steps at most `step` (default `|to - from| / 360`).
#[derive(Debug, Clone)]
pub struct ContinuationRequest {
    pub param: String,
    pub from: f64,
    pub to: f64,
    pub step: Option<f64>,
    pub period: u64,
    /// Coordinate drawn in the figure (default `z_s`).
    pub coord: Option<String>,
    /// Draw a brute-force bifurcation diagram of the same range under the branches.
    pub with_sweep: bool,
    /// Follow the doubled branches at period doublings.
    pub switch: bool,
    /// The figure written next to `branch.csv`.
    pub figure: Figure,
}

/// The branches followed and where they were written.
pub struct ContinuationRun {
    pub branches: Vec<Branch>,
    /// The JSON summary: points, bifurcations, branches and the forcing period.
    pub summary: Value,
    /// The folder written (`sim.out` given).
    pub out: Option<PathBuf>,
    /// Seconds taken.
    pub elapsed_s: f64,
}

/// Follows the branches of `request` on `system` (the vehicle); writes `branch.csv`, the
/// figure and a manifest into `sim.out` when given.
pub fn run(
    sim: &SimOptions,
    system: SystemName,
    request: &ContinuationRequest,
) -> Result<ContinuationRun> {
    let args = request;
    if args.period == 0 {
        return Err(bad_input("--period must be at least 1"));
    }
    if !(args.from.is_finite() && args.to.is_finite()) {
        return Err(bad_input("--from and --to must be finite numbers"));
    }
    if (args.to - args.from).abs() <= 0.0 {
        return Err(bad_input(format!(
            "--from {} --to {}: the range has zero length",
            args.from, args.to
        )));
    }
    let step = args
        .step
        .unwrap_or((args.to - args.from).abs() / crate::defaults::CONTINUATION_STEPS_PER_RANGE);
    if !(step.is_finite() && step > 0.0) {
        return Err(bad_input("--step must be a positive number"));
    }
    if step > (args.to - args.from).abs() {
        return Err(bad_input(format!(
            "--step {step} is longer than the range from {} to {}",
            args.from, args.to
        )));
    }
    check_param(&args.param, "--param")?;
    with_system(sim, system, Continue { sim, args, step })
}

struct Continue<'a> {
    sim: &'a SimOptions,
    args: &'a ContinuationRequest,
    step: f64,
}

impl Analysis for Continue<'_> {
    type Output = ContinuationRun;

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> Result<ContinuationRun> {
        let (args, step) = (self.args, self.step);
        if !model.is_vehicle() {
            return Err(bad_input(format!(
                "continuation follows the vehicle's parameters; --system {} is not supported",
                model.name.as_str()
            )));
        }
        let started = Instant::now();
        let coord = model.coord(args.coord.as_deref())?;
        let family = Family {
            base: model.setup.params,
            seats: model.setup.seats,
            name: args.param.clone(),
            lo: args.from.min(args.to),
            hi: args.from.max(args.to),
        };
        // The brute-force diagram under the branches is drawn only with the figure, in an
        // output folder. It simulates every value of the range in steps of `step`: its work
        // is known before any of it is done.
        let draws_sweep = args.with_sweep && self.sim.out.is_some() && args.figure.0.is_some();
        if draws_sweep {
            let values = brute_force_steps(args, step) + 1.0;
            let each = model.setup.work(model.period(), 0, 0);
            let work = Work {
                steps: values * each.steps,
                ..Work::default()
            };
            work.check(
                model.setup.yes,
                &format!(
                    "--with-sweep over {} values of {}, each {}",
                    crate::limits::num(values),
                    args.param,
                    model.setup.describe_work()
                ),
            )?;
        }
        let output = match &self.sim.out {
            Some(dir) => {
                family.check_range()?;
                Some(Output::begin(Some(dir), "continuation")?)
            }
            None => None,
        };
        let integrator = model.setup.integrator;
        let window = model.window(0);
        let (all, settings) = vehicle_branches(
            &family,
            args.from,
            args.to,
            step,
            args.period,
            integrator,
            &window,
            args.switch,
        )?;
        let forcing_period = time_scale(&model.system);
        let summary = summary_json(&all, &model.names, forcing_period);

        let mut path = None;
        if let Some(output) = output {
            write_branches(&output, &all, &model.names)?;
            let mut figure = None;
            if let Some(fig) = args.figure.path(&output, "continuation")? {
                let background = if draws_sweep {
                    Some(brute_force(
                        &family,
                        args,
                        step,
                        &integrator,
                        &window,
                        coord,
                    )?)
                } else {
                    None
                };
                draw(&fig, &all, coord, &model, args, background.as_ref())?;
                figure = args.figure.name("continuation");
            }
            path = Some(model.commit(
                output,
                json!({
                    "command": "continuation",
                    "param": args.param,
                    "from": args.from,
                    "to": args.to,
                    "step": step,
                    "period": args.period,
                    "switch_at_period_doubling": args.switch,
                    "with_sweep": args.with_sweep,
                    "continuation": settings,
                    "figure": figure,
                }),
            )?);
        }
        Ok(ContinuationRun {
            branches: all,
            summary,
            out: path,
            elapsed_s: started.elapsed().as_secs_f64(),
        })
    }
}

fn summary_json(all: &[Branch], names: &[String], forcing_period: f64) -> Value {
    let points: Vec<Value> = all
        .iter()
        .flat_map(|b| {
            b.points.iter().map(move |p| {
                json!({
                    "branch_period": b.period,
                    "param": p.param,
                    "stable": p.stable,
                    "max_abs_multiplier": p.max_abs_multiplier,
                })
            })
        })
        .collect();
    let bifurcations: Vec<Value> = all
        .iter()
        .flat_map(|b| b.bifurcations.iter())
        .map(|b| {
            let state: serde_json::Map<String, Value> = names
                .iter()
                .zip(&b.state)
                .map(|(n, v)| (n.clone(), json!(v)))
                .collect();
            json!({
                "kind": b.kind.name(),
                "param": b.param,
                "param_bracket": b.param_bracket,
                "period": b.period,
                "multipliers": b.multipliers,
                "secondary_frequency_hz": b.secondary_frequency_hz,
                "state": state,
            })
        })
        .collect();
    let branches: Vec<Value> = all
        .iter()
        .map(|b| json!({"period": b.period, "points": b.points.len(), "stop": b.stop}))
        .collect();
    json!({
        "forcing_period_s": forcing_period,
        "branches": branches,
        "points": points,
        "bifurcations": bifurcations,
    })
}

fn write_branches(output: &Output, all: &[Branch], names: &[String]) -> Result<()> {
    let dim = names.len();
    let mut header: Vec<String> = vec!["branch".into(), "period".into(), "param".into()];
    header.extend(names.iter().cloned());
    header.extend((1..=dim).map(|i| format!("mu_abs_{i}")));
    header.push("stable".into());
    let mut csv = CsvWriter::create(output.file("branch.csv")?, &header)?;
    for (i, b) in all.iter().enumerate() {
        for p in &b.points {
            let mut cells: Vec<Cell<'_>> =
                vec![(i as f64).into(), (b.period as f64).into(), p.param.into()];
            cells.extend(p.state.iter().map(|&v| Cell::from(v)));
            cells.extend(p.multipliers.iter().map(|m| Cell::from(m.abs)));
            cells.push(if p.stable { "true" } else { "false" }.into());
            csv.write_row(&cells)?;
        }
    }
    csv.finish()?;
    Ok(())
}

/// The section values of `coord` after the transient at each grid value, state continued.
/// Steps of `step` between the ends of the brute-force diagram (one value more than this is
/// simulated): the count its work estimate and its loop share.
fn brute_force_steps(args: &ContinuationRequest, step: f64) -> f64 {
    ((args.to - args.from).abs() / step).round()
}

fn brute_force(
    family: &Family,
    args: &ContinuationRequest,
    step: f64,
    integrator: &Integrator,
    window: &Window,
    coord: usize,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = brute_force_steps(args, step) as usize;
    let sign = (args.to - args.from).signum();
    let mut state = [0.0; 22];
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for i in 0..=n {
        let p = (args.from + sign * i as f64 * step).clamp(family.lo, family.hi);
        let vehicle = family.vehicle(p);
        match simulate_from(&vehicle, integrator, 0.0, state, window) {
            Ok(t) => {
                for y in t.section.iter().skip(1) {
                    xs.push(p);
                    ys.push(y[coord]);
                }
                state = t.final_state;
            }
            Err(_) => state = [0.0; 22],
        }
    }
    Ok((xs, ys))
}

fn draw<S: Linearized<N>, const N: usize>(
    path: &std::path::Path,
    all: &[Branch],
    coord: usize,
    model: &Model<S, N>,
    args: &ContinuationRequest,
    background: Option<&(Vec<f64>, Vec<f64>)>,
) -> Result<()> {
    // Each branch cut into runs of equal stability, each run one curve.
    let mut runs: Vec<(Vec<f64>, Vec<f64>, bool)> = Vec::new();
    for b in all {
        let mut current: Option<(Vec<f64>, Vec<f64>, bool)> = None;
        for p in &b.points {
            let y = p.state[coord];
            match &mut current {
                Some((xs, ys, stable)) if *stable == p.stable => {
                    xs.push(p.param);
                    ys.push(y);
                }
                _ => {
                    if let Some((mut xs, mut ys, s)) = current.take() {
                        // Join the runs at the change of stability.
                        xs.push(p.param);
                        ys.push(y);
                        runs.push((xs, ys, s));
                    }
                    current = Some((vec![p.param], vec![y], p.stable));
                }
            }
        }
        runs.extend(current);
    }
    let curves: Vec<Curve<'_>> = runs.iter().map(|(x, y, _)| Curve::new("", x, y)).collect();
    let dashed: Vec<bool> = runs.iter().map(|r| !r.2).collect();
    let markers: Vec<(f64, f64)> = all
        .iter()
        .flat_map(|b| b.bifurcations.iter())
        .map(|b| (b.param, b.state[coord]))
        .collect();
    let title = format!(
        "periodic orbits of --system {} in {} (stable solid, unstable dashed)",
        model.name.as_str(),
        args.param
    );
    let spec = FigureSpec::new(path, title, param_label(&args.param), model.label(coord))
        .with_size(1400, 800);
    branches(
        &spec,
        &curves,
        &dashed,
        background.map(|(x, y)| (x.as_slice(), y.as_slice())),
        &markers,
    )?;
    Ok(())
}

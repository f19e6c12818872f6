//! `ridechaos continuation`: a branch of periodic orbits followed in one parameter, with
//! its folds, period doublings and Neimark-Sacker bifurcations.

use std::time::Instant;

use anyhow::Result;
use clap::Args;
use ridechaos::continuation::{vehicle_branches, Family};
use ridechaos::output::Output;
use ridechaos::sweep::{check_param, param_label};
use ridechaos::system::{with_system, Analysis, Model};
use ridechaos_core::integrate::Integrator;
use ridechaos_core::periodic::Branch;
use ridechaos_core::simulation::{simulate_from, time_scale, Window};
use ridechaos_core::Linearized;
use ridechaos_io::{Cell, CsvWriter};
use ridechaos_plot::{branches, Curve, FigureSpec};
use serde_json::{json, Value};

use super::print_json;
use crate::args::{FigureArgs, SimArgs, SystemArgs};
use crate::bad_input;

/// Options of `continuation`.
///
/// Pseudo-arclength continuation of the period-K orbits of the vehicle in --param from
/// --from to --to (either direction), following unstable orbits and turning round folds.
/// The start is Newton on the orbit nearest the state reached after --transient periods
/// from rest at --from. Bifurcations are located by bisection to 0.001 of --step: `fold`
/// (a real multiplier crosses +1), `period-doubling` (-1) and `neimark-sacker` (a complex
/// pair crosses the unit circle; the torus's secondary frequency is angle / (2 pi K T)).
/// At each period doubling the doubled branch is followed too (one level). With --out the
/// folder holds `branch.csv` (branch, period, param, the section coordinates, the
/// multipliers' moduli `mu_abs_1..`, stable), `manifest.json` and a figure of --coord on
/// the branches (stable solid, unstable dashed; with --with-sweep over a brute-force
/// diagram of the same range, state continued from point to point).
#[derive(Debug, Args)]
pub struct ContinuationArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Parameter continued (any name of `ridechaos params`).
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// First parameter value.
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub from: f64,
    /// Last parameter value.
    #[arg(long, value_name = "B", allow_hyphen_values = true)]
    pub to: f64,
    /// Largest parameter step [default: |B - A| / 360].
    #[arg(long, value_name = "S")]
    pub step: Option<f64>,
    /// Period K of the orbits, in forcing periods.
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub period: u64,
    /// Coordinate drawn in the figure [default: z_s].
    #[arg(long, value_name = "NAME")]
    pub coord: Option<String>,
    /// Draw a brute-force bifurcation diagram of the same range under the branches.
    #[arg(long)]
    pub with_sweep: bool,
    /// Do not follow the doubled branches at period doublings.
    #[arg(long)]
    pub no_switch: bool,
    #[command(flatten)]
    pub figure: FigureArgs,
}

pub fn run(args: &ContinuationArgs) -> Result<()> {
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
    let step = args.step.unwrap_or((args.to - args.from).abs() / 360.0);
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
    with_system(
        &args.sim.options(),
        args.system.system,
        Continue { args, step },
    )
}

struct Continue<'a> {
    args: &'a ContinuationArgs,
    step: f64,
}

impl Analysis for Continue<'_> {
    type Output = ();

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> Result<()> {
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
        let output = match &args.sim.out {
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
            !args.no_switch,
        )?;
        let forcing_period = time_scale(&model.system);
        let summary = summary_json(&all, &model.names, forcing_period);

        let mut path = None;
        if let Some(output) = output {
            write_branches(&output, &all, &model.names)?;
            let mut figure = None;
            if let Some(fig) = args.figure.path(&output, "continuation")? {
                let background = if args.with_sweep {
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
                    "switch_at_period_doubling": !args.no_switch,
                    "with_sweep": args.with_sweep,
                    "continuation": settings,
                    "figure": figure,
                }),
            )?);
        }
        if model.setup.json {
            let mut summary = summary;
            if let Value::Object(map) = &mut summary {
                map.insert("elapsed_s".into(), json!(started.elapsed().as_secs_f64()));
                if let Some(p) = &path {
                    map.insert("out".into(), json!(p));
                }
            }
            print_json(&summary);
        } else {
            print_summary(&all, &args.param);
            if let Some(p) = &path {
                eprintln!("wrote {}", p.display());
            }
        }
        Ok(())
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
fn brute_force(
    family: &Family,
    args: &ContinuationArgs,
    step: f64,
    integrator: &Integrator,
    window: &Window,
    coord: usize,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = ((args.to - args.from).abs() / step).round() as usize;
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
    args: &ContinuationArgs,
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

fn print_summary(all: &[Branch], param: &str) {
    for b in all {
        println!(
            "period-{} branch: {} points, {} stable, stop {:?}",
            b.period,
            b.points.len(),
            b.points.iter().filter(|p| p.stable).count(),
            b.stop
        );
        for x in &b.bifurcations {
            let freq = x.secondary_frequency_hz.map_or(String::new(), |f| {
                format!(", secondary frequency {f:.4} Hz")
            });
            println!("  {} at {param} = {:.4}{freq}", x.kind.name(), x.param);
        }
    }
}

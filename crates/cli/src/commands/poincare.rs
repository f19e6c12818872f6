//! `ridechaos poincare`: the stroboscopic section, one sample per period.

use anyhow::Result;
use clap::Args;
use ridechaos_core::analysis::period::{detect_period, PeriodParams};
use ridechaos_core::integrate::integrate;
use ridechaos_core::observe::{Crossing, HyperplaneSection, SkipTransient};
use ridechaos_core::simulation::time_scale;
use ridechaos_core::Linearized;
use ridechaos_models::vehicle::{ContactStats, ContactTally};
use ridechaos_plot::{poincare_map, FigureSpec};
use serde_json::{json, Value};

use crate::args::SimArgs;
use crate::args::{FigureArgs, SystemArgs};
use ridechaos::limits::{check_kept, check_series_work, Need};
use ridechaos::output::Output;
use ridechaos::system::{with_system, Analysis, Model};

/// Options of `poincare`.
///
/// The section samples the whole state at `t = n T` after the transient, `T` the forcing
/// period; for an autonomous system (lorenz, rossler) `T` is 1 s, so the "section" is the
/// state sampled every second, not a crossing of a surface.
#[derive(Debug, Args)]
pub struct PoincareArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Coordinate plotted against its velocity (the next state component for a validation
    /// system) [default: z_s for the vehicle, the first state otherwise].
    #[arg(long, value_name = "NAME")]
    pub coord: Option<String>,
    /// A hyperplane section instead of the stroboscopic one: the crossings of
    /// `NAME = LEVEL` (e.g. `z_s=0`), located on the integrator's dense output.
    #[arg(long, value_name = "NAME=LEVEL")]
    pub plane: Option<String>,
    /// Which crossings of `--plane` count.
    #[arg(long, value_enum, default_value = "up")]
    pub crossing: CrossingArg,
    /// Section points shown in the JSON summary.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub show: usize,
    #[command(flatten)]
    pub figure: FigureArgs,
}

/// Direction of the crossings of a hyperplane section.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CrossingArg {
    /// Increasing through the level.
    Up,
    /// Decreasing through the level.
    Down,
    /// Either way.
    Both,
}

impl From<CrossingArg> for Crossing {
    fn from(c: CrossingArg) -> Self {
        match c {
            CrossingArg::Up => Crossing::Up,
            CrossingArg::Down => Crossing::Down,
            CrossingArg::Both => Crossing::Both,
        }
    }
}

/// Crossings of `y[index] = level` after the transient of `window`, and the vehicle's
/// contact statistics over the same steps.
#[allow(clippy::type_complexity)]
fn hyperplane_section<S: Linearized<N>, const N: usize>(
    model: &Model<S, N>,
    index: usize,
    level: f64,
    crossing: Crossing,
) -> Result<(Vec<f64>, Vec<[f64; N]>, f64, Option<ContactStats>)> {
    let window = model.window(0);
    let period = time_scale(&model.system);
    let t_start = window.transient_periods as f64 * period;
    let t_end = (window.transient_periods + window.kept_periods) as f64 * period;
    let mut stepper = model
        .setup
        .integrator
        .stepper(0.0, model.y0, period, window.max_step);
    let vehicle = model.vehicle();
    let mut observer = SkipTransient {
        t_start,
        inner: (
            HyperplaneSection::new(index, level, crossing),
            vehicle.as_ref().map(ContactTally::new),
        ),
    };
    integrate(&model.system, &mut stepper, t_end, &mut observer)?;
    let (section, tally) = observer.inner;
    Ok((
        section.times,
        section.states,
        period,
        tally.map(|t| t.stats()),
    ))
}

pub fn run(args: &PoincareArgs) -> Result<()> {
    with_system(&args.sim.options(), args.system.system, Poincare(args))
}

struct Poincare<'a>(&'a PoincareArgs);

impl Analysis for Poincare<'_> {
    type Output = ();

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> Result<()> {
        let args = self.0;
        let coord = model.coord(args.coord.as_deref())?;
        let plane = match &args.plane {
            Some(text) => {
                let (name, level) = text.split_once('=').ok_or_else(|| {
                    crate::bad_input(format!("--plane {text}: expected NAME=LEVEL, e.g. z_s=0"))
                })?;
                let level: f64 = level.trim().parse().map_err(|_| {
                    crate::bad_input(format!("--plane {text}: `{level}` is not a number"))
                })?;
                if !level.is_finite() {
                    return Err(crate::bad_input(format!(
                        "--plane {text}: the level must be finite"
                    )));
                }
                let index = model
                    .coord(Some(name.trim()))
                    .map_err(|e| crate::bad_input(format!("--plane {text}: {e}")))?;
                Some((index, level))
            }
            None => None,
        };
        check_kept(
            model.setup.periods,
            &[Need::one_period("a Poincare section")],
        )?;
        check_series_work(&model.setup, model.period(), 1, N, 1.0, "")?;
        let output = Output::begin_for(&args.sim.options(), "poincare")?;
        let (section_times, section, period, contact) = match plane {
            Some((index, level)) => hyperplane_section(&model, index, level, args.crossing.into())?,
            None => {
                let (t, contact) = model.simulate_with_contact(&model.window(0));
                let t = t?;
                (t.section_times, t.section, t.period, contact)
            }
        };
        if let (Some((index, level)), true) = (plane, section.is_empty()) {
            return Err(crate::bad_input(format!(
                "--plane {}={}: the motion never crossed this plane ({} crossings) in the \
                 {} kept periods; choose a level inside the range of {}, or raise --periods",
                model.names[index],
                ridechaos::limits::num(level),
                format!("{:?}", args.crossing).to_lowercase(),
                model.setup.periods,
                model.names[index]
            )));
        }
        let dim = model.dim();
        let header: Vec<String> = ["n", "t"]
            .iter()
            .map(|s| s.to_string())
            .chain(model.names.iter().cloned())
            .collect();
        let rows: Vec<Vec<f64>> = section_times
            .iter()
            .zip(&section)
            .enumerate()
            .map(|(n, (t, y))| {
                let index = if plane.is_some() {
                    n as f64
                } else {
                    (t / period).round()
                };
                [index, *t]
                    .into_iter()
                    .chain(y[..dim].iter().copied())
                    .collect()
            })
            .collect();
        output.write_csv("poincare.csv", &header, &rows)?;

        let points: Vec<&[f64]> = section.iter().map(|y| &y[..dim]).collect();
        let periodicity = detect_period(&points, &PeriodParams::default()).ok();
        let x: Vec<f64> = section.iter().map(|y| y[coord]).collect();
        let x_dot = model.rate_values(coord, &section_times, &section);
        if let Some(path) = args.figure.path(&output, "poincare")? {
            let title = format!(
                "Poincaré map of {} ({} points, T = {:.4} s)",
                model.names[coord],
                x.len(),
                period
            );
            let spec = FigureSpec::new(path, title, model.label(coord), model.rate_label(coord));
            poincare_map(&spec, &x, &x_dot)?;
        }

        let first: Vec<Value> = rows
            .iter()
            .take(args.show)
            .map(|row| {
                let mut point = serde_json::Map::new();
                for (name, v) in header.iter().zip(row) {
                    point.insert(name.clone(), json!(v));
                }
                Value::Object(point)
            })
            .collect();
        let (distinct, found) = match &periodicity {
            Some(p) => (Some(p.distinct_points), p.period),
            None => (None, None),
        };
        let elapsed = output.elapsed_s();
        let path = model.commit(
            output,
            json!({
                "command": "poincare",
                "columns": header,
                "coord": model.names[coord],
                "figure": args.figure.name("poincare"),
                "period_s": period,
                "plane": args.plane,
            }),
        )?;
        if model.setup.json {
            super::print_json_with_contact(
                &model,
                json!({
                    "points": rows.len(),
                    "distinct_points": distinct,
                    "period": found,
                    "first_points": first,
                    "out": path,
                    "elapsed_s": elapsed,
                }),
                contact.as_ref(),
            );
        } else {
            let verdict = match found {
                Some(k) => format!("period {k}"),
                None => "no period up to 16".to_string(),
            };
            eprintln!(
                "{} section points, {} distinct, {verdict}; wrote {}",
                rows.len(),
                distinct.map_or("?".into(), |d| d.to_string()),
                path.display()
            );
            super::print_contact(contact.as_ref());
        }
        Ok(())
    }
}

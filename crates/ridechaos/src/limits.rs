//! What a command may start: window lengths within range (so that no count overflows),
//! enough kept periods for each analysis asked for, and an estimate of the work (integration
//! steps, bytes written, bytes held in memory) checked against stated caps before anything
//! is computed. Past a cap a command refuses with the estimate unless `--yes` is given.
//!
//! Estimates are computed in `f64`, which saturates at infinity instead of wrapping, so an
//! absurd request gives an absurd estimate and a refusal, never a small wrapped count.

use anyhow::Result;
use ridechaos_core::analysis::lyapunov::CONVERGENCE_BLOCKS;
use ridechaos_core::analysis::period::PeriodParams;
use ridechaos_core::analysis::zero_one::MIN_SERIES_LEN;
use ridechaos_core::integrate::Integrator;
use ridechaos_core::simulation::Window;
use ridechaos_core::sweep::PointSettings;

use crate::bad_input;
use crate::setup::Setup;

/// Kept periods a sweep needs for its verdicts: a kept window for period detection, and the
/// block estimate with `--lyapunov`.
pub fn sweep_needs(lyapunov: bool) -> Vec<Need> {
    let mut needs = vec![Need::one_period("the verdict of each point")];
    if lyapunov {
        needs.push(Need::lyapunov_blocks(1));
    }
    needs
}

/// Refuses (unless `--yes`) a sweep of `points` points whose forcing periods range over
/// `periods_s` (s; the extremes are enough), recording `values_per_period` numbers per kept
/// period and point; also refuses windows that the minimum lengths in seconds of
/// `settings` stretch past [`MAX_PERIODS`].
pub fn check_sweep_work(
    setup: &Setup,
    settings: &PointSettings,
    periods_s: &[f64],
    points: usize,
    values_per_period: usize,
) -> Result<()> {
    check_kept(setup.periods, &sweep_needs(settings.lyapunov))?;
    let mut per_point = Work::default();
    for &period in periods_s {
        let work = point_work(settings, period, values_per_period)?;
        per_point.steps = per_point.steps.max(work.steps);
        per_point.output_bytes = per_point.output_bytes.max(work.output_bytes);
    }
    let n = points as f64;
    check_points_work(
        setup,
        settings,
        points,
        per_point.steps * n,
        per_point.output_bytes * n,
    )
}

/// As [`check_sweep_work`] for `sweeps` sweeps that each visit every period of `periods_s`
/// (s) once, recording nothing per kept period: the estimate sums each point's own window.
pub fn check_sweep_work_each(
    setup: &Setup,
    settings: &PointSettings,
    periods_s: &[f64],
    sweeps: usize,
) -> Result<()> {
    check_kept(setup.periods, &sweep_needs(settings.lyapunov))?;
    let mut total = Work::default();
    for &period in periods_s {
        let work = point_work(settings, period, 0)?;
        total.steps += work.steps;
        total.output_bytes += work.output_bytes;
    }
    let n = sweeps as f64;
    check_points_work(
        setup,
        settings,
        periods_s.len() * sweeps,
        total.steps * n,
        total.output_bytes * n,
    )
}

/// The work of one point at forcing period `period` (s; none when not a positive number);
/// refuses a window past [`MAX_PERIODS`].
fn point_work(settings: &PointSettings, period: f64, values_per_period: usize) -> Result<Work> {
    if !(period.is_finite() && period > 0.0) {
        return Ok(Work::default());
    }
    let window = settings.window(period);
    let total = window.transient_periods as f64 + window.kept_periods as f64;
    if total > MAX_PERIODS as f64 {
        return Err(bad_input(format!(
            "--min-transient-s {} / --min-window-s {}: at a forcing period of {} s they ask for {} periods per point, more than the limit of {}",
            num(settings.min_transient_s),
            num(settings.min_window_s),
            num(period),
            num(total),
            num(MAX_PERIODS as f64)
        )));
    }
    let mut work = Work::simulation(&settings.integrator, &window, period);
    if settings.lyapunov {
        work.steps += 3.0
            * window.kept_periods as f64
            * steps_per_period(&settings.integrator, period, window.max_step);
    }
    work.output_bytes =
        (window.kept_periods as f64 * values_per_period as f64 + 1.0) * BYTES_PER_ROW;
    Ok(work)
}

/// Refuses (unless `--yes`) `points` points that take `steps` steps and write
/// `output_bytes` in all.
fn check_points_work(
    setup: &Setup,
    settings: &PointSettings,
    points: usize,
    steps: f64,
    output_bytes: f64,
) -> Result<()> {
    let work = Work {
        steps,
        output_bytes,
        // The figure is drawn from the finished files, read back whole.
        memory_bytes: 2.0 * output_bytes,
    };
    let max_step = if settings.max_step.is_finite() {
        format!(" with --max-step {}", num(settings.max_step))
    } else {
        String::new()
    };
    work.check(
        setup.yes,
        &format!(
            "{points} point{}, each {}{max_step}",
            if points == 1 { "" } else { "s" },
            setup.describe_work()
        ),
    )
}

/// Bytes of one row of a sweep's files (parameter, coordinate name, value).
const BYTES_PER_ROW: f64 = 40.0;

/// Refuses (unless `--yes`) one simulation of `setup`'s window with forcing period `period`
/// (s) holding `samples_per_period` samples of `values` numbers per kept period in memory,
/// its steps multiplied by `cost` (1 for the state alone, more with tangent vectors).
pub fn check_series_work(
    setup: &Setup,
    period: f64,
    samples_per_period: u64,
    values: usize,
    cost: f64,
    what: &str,
) -> Result<()> {
    let mut work = setup.work(period, samples_per_period, values);
    work.steps *= cost;
    let settings = if what.is_empty() {
        setup.describe_work()
    } else {
        format!("{} and {what}", setup.describe_work())
    };
    work.check(setup.yes, &settings)
}

/// Most forcing periods (transient plus kept) of one simulation: every time and sample index
/// then stays exact in `f64` and far from `u64` overflow.
pub const MAX_PERIODS: u64 = 1_000_000_000;
/// Most samples per forcing period of a time series.
pub const MAX_SAMPLES_PER_PERIOD: u64 = 1_000_000;

/// Integration steps a command may take without `--yes` (about ten minutes of the 11-DOF
/// vehicle on one core at roughly 250 ns per RK4 step).
pub const MAX_STEPS: f64 = 2.5e9;
/// Bytes a command may write without `--yes`.
pub const MAX_OUTPUT_BYTES: f64 = 10e9;
/// Bytes a command may hold in memory for its series without `--yes`.
pub const MAX_MEMORY_BYTES: f64 = 1e9;

/// Rough time of one RK4 step of the 11-DOF vehicle (s), to state estimates as time.
const SECONDS_PER_STEP: f64 = 250e-9;
/// Rough DOP853 steps per forcing period at `rtol = 1e-10`; the count grows as
/// `rtol^(-1/8)` for an 8th-order method.
const DOP853_STEPS_PER_PERIOD: f64 = 100.0;

/// A number in a message: integers as such up to a million, otherwise three significant
/// digits (`1.84e19`), never hundreds of digits.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x.fract() == 0.0 && x.abs() < 1e6 {
        return format!("{x:.0}");
    }
    let a = x.abs();
    if (1e-3..1e6).contains(&a) {
        let digits = (2 - a.log10().floor() as i32).max(0) as usize;
        return format!("{x:.digits$}");
    }
    format!("{x:.2e}")
}

/// A byte count for messages: `3.7 TB`, `120 MB`.
pub fn bytes(b: f64) -> String {
    for (unit, scale) in [("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)] {
        if b >= scale {
            return format!("{} {unit}", num(b / scale));
        }
    }
    format!("{} B", num(b))
}

/// A duration for messages: `40 s`, `3.5 h`, `12 days`.
fn duration(s: f64) -> String {
    if s < 120.0 {
        format!("{} s", num(s))
    } else if s < 7200.0 {
        format!("{} min", num(s / 60.0))
    } else if s < 2.0 * 86400.0 {
        format!("{} h", num(s / 3600.0))
    } else {
        format!("{} days", num(s / 86400.0))
    }
}

/// Checks a window count option: `--transient` or `--periods` (or the matching
/// `[integration]` key), each at most [`MAX_PERIODS`] and together too.
pub fn check_window_counts(transient: u64, periods: u64) -> Result<()> {
    for (value, option) in [(transient, "--transient"), (periods, "--periods")] {
        if value > MAX_PERIODS {
            return Err(bad_input(format!(
                "{option} {value}: at most {} forcing periods",
                num(MAX_PERIODS as f64)
            )));
        }
    }
    if transient + periods > MAX_PERIODS {
        return Err(bad_input(format!(
            "--transient {transient} + --periods {periods}: together at most {} forcing periods",
            num(MAX_PERIODS as f64)
        )));
    }
    Ok(())
}

/// Checks `--samples-per-period` (at least `least`, at most [`MAX_SAMPLES_PER_PERIOD`]).
pub fn check_samples_per_period(samples: u64, least: u64) -> Result<()> {
    if samples < least || samples > MAX_SAMPLES_PER_PERIOD {
        return Err(bad_input(format!(
            "--samples-per-period {samples}: must lie between {least} and {}",
            num(MAX_SAMPLES_PER_PERIOD as f64)
        )));
    }
    Ok(())
}

/// Kept periods that an analysis needs to say anything.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Need {
    /// What needs them, e.g. "the 0-1 test".
    pub analysis: String,
    /// Least kept periods.
    pub kept_periods: u64,
    /// Why, e.g. "200 section points".
    pub because: String,
}

impl Need {
    /// Period detection up to period `k_max`: `2 k_max` section points (the kept window has
    /// one more section point than periods).
    pub fn period_detection(k_max: usize) -> Need {
        let points = 2 * k_max.max(1) as u64;
        Need {
            analysis: format!("period detection up to period {}", k_max.max(1)),
            kept_periods: points - 1,
            because: format!("{points} section points"),
        }
    }

    /// The classifier's period detection with its default largest period.
    pub fn classifier_periods() -> Need {
        Need::period_detection(PeriodParams::default().k_max)
    }

    /// The 0-1 test for chaos on the section series.
    pub fn zero_one_test() -> Need {
        let points = MIN_SERIES_LEN as u64;
        Need {
            analysis: "the 0-1 test".into(),
            kept_periods: points - 1,
            because: format!("{points} section points"),
        }
    }

    /// The block estimate of a Lyapunov exponent renormalised every `every` periods.
    pub fn lyapunov_blocks(every: u64) -> Need {
        let renormalisations = 2 * CONVERGENCE_BLOCKS as u64;
        Need {
            analysis: "the block estimate of the Lyapunov exponent".into(),
            kept_periods: renormalisations.saturating_mul(every.max(1)),
            because: format!(
                "{renormalisations} renormalisations of {} period{}",
                every.max(1),
                if every > 1 { "s" } else { "" }
            ),
        }
    }

    /// At least one kept period.
    pub fn one_period(analysis: &str) -> Need {
        Need {
            analysis: analysis.into(),
            kept_periods: 1,
            because: "a kept window".into(),
        }
    }
}

/// Refuses `--periods periods` when it is below any of `needs`, naming the first unmet one.
pub fn check_kept(periods: u64, needs: &[Need]) -> Result<()> {
    match needs
        .iter()
        .filter(|n| periods < n.kept_periods)
        .max_by_key(|n| n.kept_periods)
    {
        None => Ok(()),
        Some(n) => Err(bad_input(format!(
            "--periods {periods}: too few kept periods for {} (it needs {}: at least {} kept \
             period{}); use --periods {} or more",
            n.analysis,
            n.because,
            n.kept_periods,
            if n.kept_periods == 1 { "" } else { "s" },
            n.kept_periods
        ))),
    }
}

/// Estimated integration steps per forcing period of length `period` (s).
pub fn steps_per_period(integrator: &Integrator, period: f64, max_step: f64) -> f64 {
    let base = match *integrator {
        Integrator::Rk4 { steps_per_period } => steps_per_period as f64,
        Integrator::Dop853 { rtol, .. } => DOP853_STEPS_PER_PERIOD * (1e-10 / rtol).powf(0.125),
    };
    let by_max_step = if max_step.is_finite() && max_step > 0.0 {
        (period / max_step).ceil()
    } else {
        0.0
    };
    base.max(by_max_step).max(1.0)
}

/// Bytes of a series of `kept * samples_per_period + 1` samples of `values` numbers and
/// their times.
pub fn series_bytes(kept: u64, samples_per_period: u64, values: usize) -> f64 {
    if values == 0 || samples_per_period == 0 {
        return 0.0;
    }
    (kept as f64 * samples_per_period as f64 + 1.0) * (values as f64 + 1.0) * 8.0
}

/// The work a command is about to do.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Work {
    /// Integration steps (all trajectories, tangent ones included).
    pub steps: f64,
    /// Bytes written to the output folder.
    pub output_bytes: f64,
    /// Bytes held in memory for series and tables.
    pub memory_bytes: f64,
}

impl Work {
    /// The steps of one simulation over `window` (`transient + kept` periods of `period` s).
    pub fn simulation(integrator: &Integrator, window: &Window, period: f64) -> Work {
        let periods = window.transient_periods as f64 + window.kept_periods as f64;
        Work {
            steps: periods * steps_per_period(integrator, period, window.max_step),
            ..Work::default()
        }
    }

    /// Refuses the work past any cap unless `yes`; `what` names the settings that set it
    /// (e.g. "--transient 300 + --periods 200 at 200 steps per period").
    pub fn check(&self, yes: bool, what: &str) -> Result<()> {
        let mut past = Vec::new();
        // A NaN estimate is past every cap.
        let within = |value: f64, cap: f64| value <= cap;
        if !within(self.steps, MAX_STEPS) {
            past.push(format!(
                "about {} integration steps (some {} of computing), past the limit of {}",
                num(self.steps),
                duration(self.steps * SECONDS_PER_STEP),
                num(MAX_STEPS)
            ));
        }
        if !within(self.output_bytes, MAX_OUTPUT_BYTES) {
            past.push(format!(
                "about {} of output, past the limit of {}",
                bytes(self.output_bytes),
                bytes(MAX_OUTPUT_BYTES)
            ));
        }
        if !within(self.memory_bytes, MAX_MEMORY_BYTES) {
            past.push(format!(
                "about {} of memory, past the limit of {}",
                bytes(self.memory_bytes),
                bytes(MAX_MEMORY_BYTES)
            ));
        }
        if past.is_empty() || yes {
            return Ok(());
        }
        Err(bad_input(format!(
            "this run ({what}) would take {}; reduce those settings, or pass --yes to start it \
             anyway",
            past.join(" and ")
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(num(200.0), "200");
        assert_eq!(num(18446744073709551615.0), "1.84e19");
        assert_eq!(num(1e300), "1.00e300");
        assert_eq!(num(0.5), "0.500");
        assert_eq!(num(2.5e-7), "2.50e-7");
        assert_eq!(bytes(3.7e12), "3.70 TB");
        assert_eq!(bytes(512.0), "512 B");
    }

    #[test]
    fn work_past_a_cap_is_refused_unless_asked() {
        let big = Work {
            steps: 1e12,
            ..Work::default()
        };
        let msg = big.check(false, "--periods 1e10").unwrap_err().to_string();
        assert!(msg.contains("1.00e12 integration steps"), "{msg}");
        assert!(msg.contains("--yes"), "{msg}");
        assert!(big.check(true, "").is_ok());
        let nan = Work {
            steps: f64::NAN,
            ..Work::default()
        };
        assert!(
            nan.check(false, "").is_err(),
            "an estimate that is NaN is refused"
        );
        assert!(Work::default().check(false, "").is_ok());
    }

    #[test]
    fn kept_periods_name_the_unmet_need() {
        let needs = [Need::classifier_periods(), Need::zero_one_test()];
        let msg = check_kept(10, &needs).unwrap_err().to_string();
        assert!(msg.contains("the 0-1 test"), "{msg}");
        assert!(msg.contains("--periods 199 or more"), "{msg}");
        assert!(check_kept(199, &needs).is_ok());
        assert!(check_kept(0, &[Need::one_period("x")]).is_err());
    }

    #[test]
    fn window_counts_may_not_overflow() {
        assert!(check_window_counts(u64::MAX, 200).is_err());
        assert!(check_window_counts(MAX_PERIODS, 1).is_err());
        assert!(check_window_counts(300, 200).is_ok());
    }
}

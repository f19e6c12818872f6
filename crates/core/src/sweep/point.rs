//! What every sweep of a forced system computes at one point: how the point is simulated
//! ([`PointSettings`]) and what it produced ([`PointOutcome`]).

use serde_json::{json, Value};

use crate::analysis::classify::Verdict;
use crate::integrate::Integrator;
use crate::simulation::Window;

/// How each point is simulated and classified.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSettings {
    /// The integrator.
    pub integrator: Integrator,
    /// Forcing periods discarded.
    pub transient: u64,
    /// Forcing periods kept.
    pub periods: u64,
    /// Least transient in seconds (more periods are discarded if needed).
    pub min_transient_s: f64,
    /// Least kept window in seconds.
    pub min_window_s: f64,
    /// Largest step (s), `f64::INFINITY` for none.
    pub max_step: f64,
    /// Compute the maximal exponent.
    pub lyapunov: bool,
}

impl PointSettings {
    /// The window for forcing period `period` (s): at least the minimum lengths in seconds.
    /// No series is stored: the motion's range and amplitudes come from the componentwise
    /// extremes over every integration step of the kept window.
    pub fn window(&self, period: f64) -> Window {
        let periods_for = |seconds: f64| (seconds / period).ceil().max(0.0) as u64;
        Window {
            transient_periods: self.transient.max(periods_for(self.min_transient_s)),
            kept_periods: self.periods.max(periods_for(self.min_window_s)).max(1),
            samples_per_period: 0,
            max_step: self.max_step,
        }
    }

    /// For manifests and for comparing runs.
    pub fn json(&self) -> Value {
        json!({
            "integrator": self.integrator,
            "transient_periods": self.transient,
            "kept_periods": self.periods,
            "min_transient_s": self.min_transient_s,
            "min_window_s": self.min_window_s,
            "max_step_s": if self.max_step.is_finite() { json!(self.max_step) } else { Value::Null },
            "lyapunov": self.lyapunov,
        })
    }
}

/// What one point of a sweep produced.
#[derive(Debug, Clone, PartialEq)]
pub struct PointOutcome {
    /// The verdict (`Diverged` when the simulation left the divergence bound).
    pub verdict: Verdict,
    /// Period in forcing periods, for a periodic motion.
    pub period: Option<usize>,
    /// Maximal exponent (1/s), with `--lyapunov`.
    pub mle_per_s: Option<f64>,
    /// 0-1 statistic of the first coordinate's section, when the test ran.
    pub zero_one_k: Option<f64>,
    /// Distinct section points, when the period detection ran.
    pub distinct_points: Option<usize>,
    /// Period (forcing periods) with which the section repeats, whether or not Newton
    /// shooting confirmed an orbit (a candidate only, where confirmation is off).
    pub section_period: Option<usize>,
    /// Per coordinate: its section samples `t = nT` of the kept window (the first, at the
    /// end of the transient, left out). Empty when diverged.
    pub section: Vec<Vec<f64>>,
    /// Per coordinate: max |x| over the kept window (NaN when diverged).
    pub amplitude: Vec<f64>,
    /// The task's extra per-point values, in the order of the task's column names (e.g. the
    /// vehicle's contact statistics under the unilateral tyre law); empty when the task has
    /// none or the point diverged.
    pub extra: Vec<f64>,
    /// Transient periods actually integrated when the point settles its transient early
    /// (`None` with a fixed window, or when diverged).
    pub settled_after: Option<u64>,
}

impl PointOutcome {
    /// The verdict as written in a sweep's files: its name, or `undetermined` for an
    /// irregular motion that neither the maximal exponent (not asked for) nor the 0-1 test
    /// (too few kept periods to run) could tell quasi-periodic from chaotic. A guess between
    /// the two is never written.
    pub fn verdict_name(&self) -> &'static str {
        if self.verdict.is_irregular() && self.mle_per_s.is_none() && self.zero_one_k.is_none() {
            "undetermined"
        } else {
            self.verdict.name()
        }
    }

    /// The outcome of a diverged simulation recording `coords` coordinates.
    pub fn diverged(coords: usize) -> PointOutcome {
        PointOutcome {
            verdict: Verdict::Diverged,
            period: None,
            mle_per_s: None,
            zero_one_k: None,
            distinct_points: None,
            section_period: None,
            section: vec![Vec::new(); coords],
            amplitude: vec![f64::NAN; coords],
            extra: Vec::new(),
            settled_after: None,
        }
    }
}

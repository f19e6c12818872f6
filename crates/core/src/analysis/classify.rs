//! The verdict on a motion: equilibrium, periodic (period k), quasi-periodic, chaotic,
//! diverged or undetermined, with the evidence behind it.
//!
//! # Decision rules
//! No verdict is a fallback: each needs its own evidence, and a motion that has none is
//! **undetermined**, with the reason and what to change.
//! 1. An integration that leaves the divergence bound is **diverged**.
//! 2. If every coordinate stays within `equilibrium_tol` over the kept window (section and
//!    time series), the motion is an **equilibrium**.
//! 3. **periodic(k)** only when a periodic orbit is confirmed: the section suggests a
//!    candidate period (it repeats with a period `k <= max_period`, default 64, within a
//!    tolerance relative to the section's size and never below `motion_rel_tol` times the
//!    motion's range, [`detect_period`]), Newton shooting on `P^k` from the last section
//!    point converges (residual at most [`ShootingSettings::tolerance`]), the orbit's minimal
//!    period is `k` (a divisor is tried first), every Floquet multiplier lies inside the
//!    unit circle, and the orbit lies within `orbit_distance_rel` times the motion's range of
//!    the last section point (it is the attractor the trajectory is on). When the exponent
//!    is significantly negative but the section does not repeat, a period-1 orbit is tried
//!    as well (a slowly settling focus).
//! 4. **chaotic** only when the maximal exponent is significantly positive: its block
//!    estimate (over the last 90 % of the kept window, free of the `1/t` tail of the
//!    running estimate) exceeds three standard errors and the floor
//!    `lambda_floor_per_period / T`. The 0-1 test corroborates and never decides: a
//!    disagreement is recorded in the notes.
//! 5. **quasi-periodic** only when the exponent is consistent with zero, the interval
//!    `block estimate +- 3 SE` lying within `+- floor` (so that significant chaos is
//!    excluded too), and no periodic orbit is confirmed; the
//!    rotation number of the observable's section and the secondary frequency it implies
//!    are reported.
//! 6. Otherwise (no exponent computed, an exponent significantly negative without a
//!    confirmed orbit, or one between zero and significance) the motion is
//!    **undetermined**.
//!
//! The exponent is measured over the kept window from the state at the end of the
//! transient, exactly the run [`max_exponent`](super::lyapunov::max_exponent) makes after
//! integrating the same transient, so `classify` and `lyapunov` report the same number for
//! the same case and window. Sweeps
//! ([`ClassifySettings::floquet_exponent_at_orbits`]) take a confirmed periodic orbit's
//! exponent from its Floquet multipliers instead: `ln max|mu| / (k T)`, the limit of that
//! run.
//!
//! Spectral lines and the distinct section points are recorded as further evidence.

use serde::Serialize;

use super::lyapunov::{max_exponent_from, Convergence, LyapunovExponents, LyapunovSettings};
use super::period::{detect_period, PeriodParams, Periodicity};
use super::rotation::{rotation_number, RotationNumber};
use super::spectrum::{periodogram, PeriodogramParams};
use super::zero_one::{zero_one_test, ZeroOneParams};
use crate::analysis::lines::{find_lines, LineParams};
use crate::error::IntegrationError;
use crate::integrate::Integrator;
use crate::periodic::shooting::{find_periodic_orbit, PeriodicOrbit, ShootingSettings};
use crate::simulation::{simulate, Trajectory, Window};
use crate::system::Linearized;

/// The kind of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// At rest.
    Equilibrium,
    /// Periodic with the period given in [`Classification::period`].
    Periodic,
    /// Quasi-periodic (a torus).
    QuasiPeriodic,
    /// Chaotic.
    Chaotic,
    /// The simulation diverged.
    Diverged,
    /// The evidence supports no verdict; see [`Classification::reason`].
    Undetermined,
}

impl Verdict {
    /// The name used in files and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Equilibrium => "equilibrium",
            Verdict::Periodic => "periodic",
            Verdict::QuasiPeriodic => "quasi-periodic",
            Verdict::Chaotic => "chaotic",
            Verdict::Diverged => "diverged",
            Verdict::Undetermined => "undetermined",
        }
    }

    /// Whether the motion is irregular (quasi-periodic or chaotic).
    pub fn is_irregular(self) -> bool {
        matches!(self, Verdict::QuasiPeriodic | Verdict::Chaotic)
    }
}

/// Settings of the classifier.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClassifySettings {
    /// Period detection on the section (its `k_max` is raised to `max_period`).
    pub period: PeriodParams,
    /// Largest candidate period confirmed by Newton shooting.
    pub max_period: usize,
    /// Newton shooting (its integrator and largest step are the classification's).
    pub shooting: ShootingSettings,
    /// Confirm a candidate period by Newton shooting. Off, no motion is called periodic:
    /// a section that repeats is **undetermined**, its period kept in
    /// [`Evidence::section_period`] (for studies that read only the section's period and
    /// the amplitude, such as frequency responses of thousands of points, where Newton
    /// would more than double the work).
    pub confirm_orbits: bool,
    /// Largest distance (max-norm, relative to the motion's range) between the last section
    /// point and a confirmed orbit.
    pub orbit_distance_rel: f64,
    /// 0-1 test.
    pub zero_one: ZeroOneParams,
    /// `K` above which the 0-1 test says chaos (corroboration only).
    pub zero_one_threshold: f64,
    /// Largest coordinate range (state units) that still counts as rest.
    pub equilibrium_tol: f64,
    /// Floor of the period-detection tolerance relative to the motion's range over the kept
    /// window: a section that moves less than this fraction of the motion repeats.
    pub motion_rel_tol: f64,
    /// Least exponent, per forcing period, that counts as positive (`lambda T`); also the
    /// half-width of the band around zero that an exponent's 3-SE interval must lie in to
    /// count as zero.
    pub lambda_floor_per_period: f64,
    /// Compute the maximal exponent when no periodic orbit is confirmed, even if
    /// [`Indicators::lyapunov`] does not ask for it at every motion: without it no motion
    /// can be called chaotic or quasi-periodic.
    pub exponent_when_undecided: bool,
    /// Least number of periods over which the exponent is measured (from the end of the
    /// transient); a shorter kept window is extended for the exponent alone.
    pub min_exponent_periods: u64,
    /// With [`Indicators::lyapunov`], take a confirmed periodic orbit's maximal exponent
    /// from its Floquet multipliers, `ln max|mu| / (k T)` (exact for the orbit the
    /// trajectory is on; the tangent method's running estimate tends to it as `1/t`),
    /// instead of integrating the tangent dynamics over the kept window. For sweeps, where
    /// it spares the exponent's run at every periodic point; off by default, so that
    /// `classify` reports what `lyapunov` computes.
    pub floquet_exponent_at_orbits: bool,
    /// Index of the state component whose section series feeds the 0-1 test and the
    /// spectrum.
    pub observable: usize,
    /// Index of its velocity, for the rotation number of a quasi-periodic section.
    pub observable_rate: Option<usize>,
}

impl Default for ClassifySettings {
    fn default() -> Self {
        ClassifySettings {
            period: PeriodParams::default(),
            max_period: 64,
            shooting: ShootingSettings::default(),
            confirm_orbits: true,
            orbit_distance_rel: 0.05,
            zero_one: ZeroOneParams::default(),
            zero_one_threshold: 0.5,
            equilibrium_tol: 1e-9,
            motion_rel_tol: 1e-5,
            lambda_floor_per_period: 0.01,
            exponent_when_undecided: true,
            min_exponent_periods: 0,
            floquet_exponent_at_orbits: false,
            observable: 0,
            observable_rate: None,
        }
    }
}

/// What the maximal exponent says.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExponentEvidence {
    /// Final running estimate (1/s).
    pub running_estimate: f64,
    /// Block estimate over the last 90 % of the window (1/s).
    pub block_mean: f64,
    /// Its standard error (1/s).
    pub standard_error: f64,
    /// The floor (1/s): `lambda_floor_per_period / T`.
    pub floor: f64,
    /// Whether the running estimate has settled.
    pub converged: bool,
    /// Whether the exponent is significantly positive (see the module docs).
    pub positive: bool,
    /// Whether it is consistent with zero: the interval `mean +- 3 SE` lies within
    /// `+- floor` (zero is consistent and significant chaos is excluded).
    pub zero: bool,
    /// Whether it is significantly negative.
    pub negative: bool,
}

impl ExponentEvidence {
    /// The evidence of an exponent known exactly, `lambda` (1/s), with the floor `floor`
    /// (1/s): the leading Floquet exponent of a periodic orbit, as running and block
    /// estimate with no standard error.
    pub fn exact(lambda: f64, floor: f64) -> Self {
        Self::judged(lambda, lambda, 0.0, true, floor)
    }

    /// The evidence of a block-statistics summary with the floor `floor` (1/s).
    pub fn from_convergence(running_estimate: f64, c: &Convergence, floor: f64) -> Self {
        Self::judged(
            running_estimate,
            c.block_mean,
            c.standard_error,
            c.converged,
            floor,
        )
    }

    /// The module's significance rules applied to a block estimate `mean` with standard
    /// error `se` and the floor `floor` (all 1/s).
    fn judged(running_estimate: f64, mean: f64, se: f64, converged: bool, floor: f64) -> Self {
        let band = (3.0 * se).max(floor);
        ExponentEvidence {
            running_estimate,
            block_mean: mean,
            standard_error: se,
            floor,
            converged,
            positive: mean > 3.0 * se && mean > floor,
            zero: mean.abs() + 3.0 * se <= floor,
            negative: mean < -band,
        }
    }

    /// The block estimate in standard errors.
    pub fn standard_errors(&self) -> f64 {
        self.block_mean / self.standard_error
    }
}

/// The periodic orbit Newton found from the last section point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrbitEvidence {
    /// Period tried (forcing periods).
    pub candidate_period: u64,
    /// Whether Newton converged.
    pub converged: bool,
    /// Minimal period of the converged orbit.
    pub period: u64,
    /// `max |P^k(y) - y|` at the end of the solve (state units).
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Largest multiplier modulus.
    pub max_abs_multiplier: f64,
    /// Whether every multiplier lies inside the unit circle.
    pub stable: bool,
    /// Max-norm distance from the last section point (state units).
    pub distance: f64,
    /// Angle of the leading complex pair (turns per iterate), when there is one.
    pub complex_pair_angle_turns: Option<f64>,
}

/// The evidence behind a verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Evidence {
    /// Section points analysed.
    pub section_points: usize,
    /// Distinct section points (clusters within the period tolerance).
    pub distinct_section_points: Option<usize>,
    /// Period the section suggests (before Newton's confirmation).
    pub section_period: Option<usize>,
    /// Attractor size: the largest coordinate range over the section (state units).
    pub attractor_size: Option<f64>,
    /// Period-detection tolerance (state units).
    pub section_tolerance: Option<f64>,
    /// Largest range of any coordinate over the kept window (state units).
    pub motion_range: Option<f64>,
    /// The orbit Newton found, when a candidate period was tried.
    pub orbit: Option<OrbitEvidence>,
    /// 0-1 statistic `K` of the observable's section series.
    pub zero_one_k: Option<f64>,
    /// The maximal exponent, when computed.
    pub exponent: Option<ExponentEvidence>,
    /// Discrete lines in the observable's spectrum carrying at least
    /// [`SIGNIFICANT_LINE_POWER`] of its power.
    pub spectral_lines: Option<usize>,
    /// Fraction of the observable's spectral power outside the lines.
    pub broadband_fraction: Option<f64>,
    /// Rotation number of the observable's section (turns per period), when quasi-periodic.
    pub rotation_number: Option<f64>,
    /// Secondary frequency `rho / T` (Hz, modulo the forcing frequency), when
    /// quasi-periodic.
    pub secondary_frequency_hz: Option<f64>,
    /// Time (s) at which the simulation diverged.
    pub diverged_at: Option<f64>,
    /// Remarks: failed sub-analyses, disagreements between indicators.
    pub notes: Vec<String>,
}

/// A verdict with its evidence.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Classification {
    /// The kind of motion.
    pub verdict: Verdict,
    /// Period in forcing periods, for a periodic motion.
    pub period: Option<usize>,
    /// Maximal Lyapunov exponent (1/s, final running estimate), when computed.
    pub mle_per_s: Option<f64>,
    /// Why the motion is undetermined.
    pub reason: Option<String>,
    /// What to change to decide it.
    pub advice: Option<String>,
    /// Why.
    pub evidence: Evidence,
}

impl Classification {
    /// The verdict for a diverged simulation.
    pub fn diverged(error: &IntegrationError) -> Self {
        let t = match *error {
            IntegrationError::Diverged { t, .. }
            | IntegrationError::StepSizeTooSmall { t, .. }
            | IntegrationError::TooManySteps { t, .. } => t,
        };
        Classification {
            verdict: Verdict::Diverged,
            period: None,
            mle_per_s: None,
            reason: None,
            advice: None,
            evidence: Evidence {
                diverged_at: Some(t),
                notes: vec![error.to_string()],
                ..Evidence::default()
            },
        }
    }

    fn with(verdict: Verdict, period: Option<usize>, evidence: Evidence) -> Self {
        Classification {
            verdict,
            period,
            mle_per_s: evidence.exponent.map(|e| e.running_estimate),
            reason: None,
            advice: None,
            evidence,
        }
    }

    fn undetermined(evidence: Evidence, reason: String, advice: &str) -> Self {
        Classification {
            reason: Some(reason),
            advice: Some(advice.to_string()),
            ..Self::with(Verdict::Undetermined, None, evidence)
        }
    }
}

fn record_periodicity(evidence: &mut Evidence, p: &Periodicity) {
    evidence.distinct_section_points = Some(p.distinct_points);
    evidence.attractor_size = Some(p.size);
    evidence.section_tolerance = Some(p.tolerance);
    evidence.section_period = p.period;
}

/// Largest range of any coordinate over a set of points.
pub fn coordinate_range<P: AsRef<[f64]>>(points: &[P]) -> f64 {
    let Some(first) = points.first() else {
        return 0.0;
    };
    let dim = first.as_ref().len();
    (0..dim)
        .map(|j| {
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    let v = p.as_ref()[j];
                    (lo.min(v), hi.max(v))
                });
            hi - lo
        })
        .fold(0.0, f64::max)
}

/// Least power of a counted spectral line, relative to the total power (-60 dB).
pub const SIGNIFICANT_LINE_POWER: f64 = 1e-6;

/// What [`classify`] should compute besides the section and the periodic orbit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Indicators {
    /// Compute the maximal exponent over the kept window (tangent method) for every motion,
    /// a confirmed periodic orbit included (from its Floquet multipliers instead with
    /// [`ClassifySettings::floquet_exponent_at_orbits`]; see also
    /// [`ClassifySettings::exponent_when_undecided`]).
    pub lyapunov: bool,
    /// Count spectral lines of the observable over the kept window.
    pub spectrum: bool,
}

/// Simulate `system` over `window` from `y0` and classify the motion (see the module docs).
pub fn classify<S: Linearized<N>, const N: usize>(
    system: &S,
    integrator: &Integrator,
    y0: [f64; N],
    window: &Window,
    settings: &ClassifySettings,
    indicators: Indicators,
) -> Classification {
    match simulate(system, integrator, y0, window) {
        Ok(trajectory) => classify_trajectory(
            system,
            integrator,
            &trajectory,
            window,
            settings,
            indicators,
        ),
        Err(e) => Classification::diverged(&e),
    }
}

/// Classify a trajectory simulated over `window` (see [`classify`]).
pub fn classify_trajectory<S: Linearized<N>, const N: usize>(
    system: &S,
    integrator: &Integrator,
    trajectory: &Trajectory<[f64; N]>,
    window: &Window,
    settings: &ClassifySettings,
    indicators: Indicators,
) -> Classification {
    match classify_until_exponent(system, integrator, trajectory, window, settings, indicators) {
        Stage::Done(c) => c,
        Stage::NeedsExponent(pending) => {
            let request = exponent_request(integrator, trajectory, window, settings);
            let exponent = max_exponent_from(system, request.t1, request.start, &request.settings);
            finish_classification(
                system, integrator, trajectory, window, settings, pending, exponent,
            )
        }
    }
}

/// Where a classification stands before its maximal exponent: see
/// [`classify_until_exponent`].
pub enum Stage {
    /// Decided without the exponent.
    Done(Classification),
    /// Waiting for the exponent [`exponent_request`] describes.
    NeedsExponent(PendingClassification),
}

/// A classification waiting for its maximal exponent (see [`finish_classification`]).
#[derive(Debug, Clone)]
pub struct PendingClassification {
    evidence: Evidence,
    then: AfterExponent,
}

/// What the exponent completes.
#[derive(Debug, Clone, Copy)]
enum AfterExponent {
    /// The section repeats with this period, with orbit confirmation off: undetermined.
    Unconfirmed(usize),
    /// A confirmed periodic orbit of this period.
    Periodic(usize),
    /// No orbit confirmed: the exponent decides; what the 0-1 test said.
    Decide(Option<bool>),
}

/// The maximal exponent a classification needs: [`max_exponent_from`] of the system from
/// `start` at `t1` with `settings`.
#[derive(Debug, Clone, Copy)]
pub struct ExponentRequest<const N: usize> {
    /// Start of the measurement (s): the end of the transient.
    pub t1: f64,
    /// The state there: the first section point of the kept window.
    pub start: [f64; N],
    /// How the exponent is measured.
    pub settings: LyapunovSettings,
}

/// Classify a trajectory (see [`classify`]) as far as it can be decided without the maximal
/// exponent; a classification that needs it is finished by [`finish_classification`] with
/// the exponent of [`exponent_request`], which gives what [`classify_trajectory`] gives (so
/// that several points' exponents can be computed together, in SIMD lanes).
pub fn classify_until_exponent<S: Linearized<N>, const N: usize>(
    system: &S,
    integrator: &Integrator,
    trajectory: &Trajectory<[f64; N]>,
    window: &Window,
    settings: &ClassifySettings,
    indicators: Indicators,
) -> Stage {
    let dim = system.dim();
    let section: Vec<&[f64]> = trajectory.section.iter().map(|y| &y[..dim]).collect();
    let mut evidence = Evidence {
        section_points: section.len(),
        ..Evidence::default()
    };
    // The range over every integration step of the kept window.
    let range = trajectory.max_state[..dim]
        .iter()
        .zip(&trajectory.min_state[..dim])
        .map(|(hi, lo)| hi - lo)
        .fold(0.0, f64::max)
        .max(coordinate_range(&section));
    evidence.motion_range = Some(range);
    if range <= settings.equilibrium_tol {
        return Stage::Done(Classification::with(Verdict::Equilibrium, None, evidence));
    }
    if indicators.spectrum && trajectory.times.len() > 16 {
        record_spectrum(trajectory, settings, &mut evidence);
    }

    // The section's candidate period.
    let k_max = max_candidate_period(settings, section.len());
    let period_params = PeriodParams {
        k_max,
        abs_floor: settings
            .period
            .abs_floor
            .max(settings.motion_rel_tol * range),
        ..settings.period
    };
    match detect_period(&section, &period_params) {
        Ok(p) => record_periodicity(&mut evidence, &p),
        Err(e) => evidence.notes.push(format!("period detection: {e}")),
    }
    let pending = |evidence, then| Stage::NeedsExponent(PendingClassification { evidence, then });
    if !settings.confirm_orbits {
        if let Some(k) = evidence.section_period {
            if indicators.lyapunov {
                return pending(evidence, AfterExponent::Unconfirmed(k));
            }
            return Stage::Done(unconfirmed(evidence, k));
        }
    }
    if let Some(k) = evidence.section_period.filter(|_| settings.confirm_orbits) {
        if let Some(orbit) = confirm_orbit(
            system,
            integrator,
            trajectory,
            window,
            settings,
            k as u64,
            &mut evidence,
        ) {
            let period = orbit.period as usize;
            if indicators.lyapunov && settings.floquet_exponent_at_orbits {
                let lambda =
                    orbit.max_abs_multiplier().ln() / (orbit.period as f64 * orbit.forcing_period);
                let floor = settings.lambda_floor_per_period / trajectory.period;
                evidence.exponent = Some(ExponentEvidence::exact(lambda, floor));
            } else if indicators.lyapunov {
                return pending(evidence, AfterExponent::Periodic(period));
            }
            return Stage::Done(Classification::with(
                Verdict::Periodic,
                Some(period),
                evidence,
            ));
        }
    }

    // The 0-1 test corroborates.
    let series: Vec<f64> = section.iter().map(|p| p[settings.observable]).collect();
    let zero_one_says_chaos = match zero_one_test(&series, &settings.zero_one) {
        Ok(test) => {
            evidence.zero_one_k = Some(test.k);
            Some(test.k > settings.zero_one_threshold)
        }
        Err(e) => {
            evidence.notes.push(format!("0-1 test: {e}"));
            None
        }
    };

    if indicators.lyapunov || settings.exponent_when_undecided {
        return pending(evidence, AfterExponent::Decide(zero_one_says_chaos));
    }
    let reason = match &evidence.orbit {
        Some(o) => orbit_reason(o),
        None => "the section does not repeat within period ".to_string() + &k_max.to_string(),
    };
    Stage::Done(Classification::undetermined(
        evidence,
        format!("{reason}, and the maximal exponent was not computed"),
        "compute the maximal exponent (drop --no-lyapunov)",
    ))
}

/// Finish a classification with its maximal exponent, computed as [`exponent_request`]
/// describes (or the error it stopped with).
pub fn finish_classification<S: Linearized<N>, const N: usize>(
    system: &S,
    integrator: &Integrator,
    trajectory: &Trajectory<[f64; N]>,
    window: &Window,
    settings: &ClassifySettings,
    pending: PendingClassification,
    exponent: Result<LyapunovExponents, IntegrationError>,
) -> Classification {
    let PendingClassification { mut evidence, then } = pending;
    let exponent = match exponent {
        Ok(exp) => ExponentEvidence::from_convergence(
            exp.maximal(),
            &exp.convergence,
            settings.lambda_floor_per_period / trajectory.period,
        ),
        Err(e) => return Classification::diverged(&e),
    };
    evidence.exponent = Some(exponent);
    let zero_one_says_chaos = match then {
        AfterExponent::Unconfirmed(k) => return unconfirmed(evidence, k),
        AfterExponent::Periodic(period) => {
            return Classification::with(Verdict::Periodic, Some(period), evidence)
        }
        AfterExponent::Decide(zero_one) => zero_one,
    };
    let dim = system.dim();
    let k_max = max_candidate_period(settings, trajectory.section.len());

    if exponent.negative
        && settings.confirm_orbits
        && evidence
            .orbit
            .as_ref()
            .is_none_or(|o| o.candidate_period != 1)
    {
        // A stable orbit the section has not settled on yet: try the simplest.
        let previous = evidence.orbit.clone();
        if let Some(orbit) = confirm_orbit(
            system,
            integrator,
            trajectory,
            window,
            settings,
            1,
            &mut evidence,
        ) {
            evidence.notes.push(
                "the section had not settled; Newton from its last point converged to a stable period-1 orbit"
                    .into(),
            );
            return Classification::with(Verdict::Periodic, Some(orbit.period as usize), evidence);
        }
        if previous.is_some() {
            evidence.orbit = previous;
        }
    }

    if exponent.positive {
        if zero_one_says_chaos == Some(false) {
            evidence.notes.push(format!(
                "the 0-1 test (K = {:.3}) does not corroborate the positive exponent",
                evidence.zero_one_k.unwrap_or(f64::NAN)
            ));
        }
        return Classification::with(Verdict::Chaotic, None, evidence);
    }
    if exponent.zero {
        if zero_one_says_chaos == Some(true) {
            evidence.notes.push(format!(
                "the 0-1 test (K = {:.3}) says chaos but the exponent is consistent with zero",
                evidence.zero_one_k.unwrap_or(f64::NAN)
            ));
        }
        if let Some(rate) = settings.observable_rate {
            let series: Vec<f64> = trajectory
                .section
                .iter()
                .map(|p| p[..dim][settings.observable])
                .collect();
            let y: Vec<f64> = trajectory.section.iter().map(|p| p[..dim][rate]).collect();
            match rotation_number(&series, &y) {
                Ok(RotationNumber { rho, .. }) => {
                    evidence.rotation_number = Some(rho);
                    evidence.secondary_frequency_hz = Some(rho / trajectory.period);
                }
                Err(e) => evidence.notes.push(format!("rotation number: {e}")),
            }
        }
        return Classification::with(Verdict::QuasiPeriodic, None, evidence);
    }
    let orbit_part = match &evidence.orbit {
        Some(o) => format!("; {}", orbit_reason(o)),
        None => String::new(),
    };
    if exponent.negative {
        let reason = format!(
            "exponent {:.4} 1/s, {:.0} SE below zero, but no stable periodic orbit confirmed up to period {k_max}{orbit_part}: a slow transient, or a forcing that is not periodic with the stated period",
            exponent.block_mean,
            -exponent.standard_errors(),
        );
        return Classification::undetermined(
            evidence,
            reason,
            "lengthen the transient (--transient)",
        );
    }
    let reason = format!(
        "exponent {:.4} +- {:.4} 1/s: neither significantly positive (over 3 SE and the floor {:.4} 1/s) nor within the floor of zero by 3 SE{orbit_part}",
        exponent.block_mean, exponent.standard_error, exponent.floor,
    );
    Classification::undetermined(
        evidence,
        reason,
        "lengthen the kept window (--periods) to shrink the standard error",
    )
}

/// Largest candidate period tried on a section of `points` points.
fn max_candidate_period(settings: &ClassifySettings, points: usize) -> usize {
    settings.max_period.min(points / 2).max(1)
}

/// Undetermined: the section repeats with period `k`, but no orbit was confirmed.
fn unconfirmed(evidence: Evidence, k: usize) -> Classification {
    Classification::undetermined(
        evidence,
        format!(
            "the section repeats with period {k}, but orbit confirmation by Newton shooting is off"
        ),
        "classify the point with orbit confirmation on (classify, or a bifurcation sweep)",
    )
}

/// Newton shooting for a period-`k` orbit from the last section point, recorded in
/// `evidence`: the orbit when it converged, is stable and lies within
/// `orbit_distance_rel` times the motion's range of that point.
fn confirm_orbit<S: Linearized<N>, const N: usize>(
    system: &S,
    integrator: &Integrator,
    trajectory: &Trajectory<[f64; N]>,
    window: &Window,
    settings: &ClassifySettings,
    k: u64,
    evidence: &mut Evidence,
) -> Option<PeriodicOrbit> {
    let dim = system.dim();
    let range = evidence.motion_range.unwrap_or(f64::NAN);
    let last = trajectory
        .section
        .last()
        .copied()
        .unwrap_or(trajectory.final_state);
    let shooting = ShootingSettings {
        integrator: *integrator,
        max_step: window.max_step,
        ..settings.shooting
    };
    let orbit = find_periodic_orbit(system, last, k, &shooting);
    let mut y = [0.0; N];
    y[..dim].copy_from_slice(&orbit.state);
    let distance = y
        .iter()
        .zip(&last)
        .take(dim)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    evidence.orbit = Some(OrbitEvidence {
        candidate_period: k,
        converged: orbit.converged,
        period: orbit.period,
        residual: orbit.residual,
        iterations: orbit.iterations,
        max_abs_multiplier: orbit.max_abs_multiplier(),
        stable: orbit.stable,
        distance,
        complex_pair_angle_turns: orbit.complex_pair_angle_turns,
    });
    (orbit.converged && orbit.stable && distance <= settings.orbit_distance_rel * range)
        .then_some(orbit)
}

/// The maximal exponent a classification measures: over the kept window (at least
/// `min_exponent_periods`) from the first section point, as `lyapunov` measures it after
/// the same transient.
pub fn exponent_request<const N: usize>(
    integrator: &Integrator,
    trajectory: &Trajectory<[f64; N]>,
    window: &Window,
    settings: &ClassifySettings,
) -> ExponentRequest<N> {
    ExponentRequest {
        t1: window.transient_periods as f64 * trajectory.period,
        start: trajectory
            .section
            .first()
            .copied()
            .unwrap_or(trajectory.final_state),
        settings: LyapunovSettings {
            integrator: *integrator,
            transient_periods: 0,
            periods: window.kept_periods.max(settings.min_exponent_periods),
            max_step: window.max_step,
            ..LyapunovSettings::default()
        },
    }
}

fn orbit_reason(o: &OrbitEvidence) -> String {
    if !o.converged {
        format!(
            "Newton on period {} did not converge (residual {:.1e})",
            o.candidate_period, o.residual
        )
    } else if !o.stable {
        format!(
            "the period-{} orbit Newton found is unstable (largest multiplier modulus {:.4})",
            o.period, o.max_abs_multiplier
        )
    } else {
        format!(
            "the stable period-{} orbit Newton found lies {:.2e} from the section, not on it",
            o.period, o.distance
        )
    }
}

fn record_spectrum<const N: usize>(
    trajectory: &Trajectory<[f64; N]>,
    settings: &ClassifySettings,
    evidence: &mut Evidence,
) {
    let series: Vec<f64> = trajectory
        .states
        .iter()
        .map(|y| y[settings.observable])
        .collect();
    let dt = trajectory.times[1] - trajectory.times[0];
    match periodogram(&series, dt, &PeriodogramParams::default())
        .map_err(|e| e.to_string())
        .and_then(|s| find_lines(&s, &LineParams::default()).map_err(|e| e.to_string()))
    {
        Ok(lines) => {
            // Lines far below the main power are integration noise and window leakage
            // standing out of a numerically tiny floor: count those within 60 dB.
            let significant = lines
                .lines
                .iter()
                .filter(|l| l.power >= SIGNIFICANT_LINE_POWER * lines.total_power)
                .count();
            evidence.spectral_lines = Some(significant);
            evidence.broadband_fraction = Some(lines.broadband_fraction);
        }
        Err(e) => evidence.notes.push(format!("spectrum: {e}")),
    }
}

//! The vehicle computed at one point of a sweep: the base parameters with the swept ones
//! set, simulated from the start state and classified.

use ridechaos_core::analysis::classify::{
    classify_trajectory, Classification, ClassifySettings, Indicators, Verdict,
};
use ridechaos_core::simulation::simulate_from;
use ridechaos_core::sweep::{Cell as MapCell, Point, PointOutcome, PointSettings, PointTask};

use super::coords::Coord;
use super::{ParamError, Params, Seats, Vehicle, VehicleState, STATE_LEN};

/// The vehicle computed at one point: the base parameters with the swept ones set.
pub struct VehicleTask {
    base: Params,
    seats: Seats,
    names: Vec<String>,
    coords: Vec<Coord>,
    settings: PointSettings,
    classify: ClassifySettings,
}

impl VehicleTask {
    /// The task setting `names` (one per sweep dimension) at each point.
    pub fn new(
        base: Params,
        seats: Seats,
        names: Vec<String>,
        coords: Vec<Coord>,
        settings: PointSettings,
        dof: usize,
    ) -> VehicleTask {
        let first = coords[0].index;
        let classify = ClassifySettings {
            observable: first,
            observable_rate: (first < dof).then_some(first + dof),
            ..ClassifySettings::default()
        };
        VehicleTask {
            base,
            seats,
            names,
            coords,
            settings,
            classify,
        }
    }

    /// Simulate and classify at `values` (one per swept name) from `start`.
    pub fn compute(
        &self,
        values: &[f64],
        start: &VehicleState,
    ) -> Result<(PointOutcome, VehicleState), ParamError> {
        let mut params = self.base;
        for (name, &value) in self.names.iter().zip(values) {
            params.set(name, value)?;
        }
        let vehicle = Vehicle::new(&params, self.seats)?;
        let window = self.settings.window(1.0 / params.freq);
        let integrator = &self.settings.integrator;
        let diverged = || (PointOutcome::diverged(self.coords.len()), [0.0; STATE_LEN]);
        let trajectory = match simulate_from(&vehicle, integrator, 0.0, *start, &window) {
            Ok(t) => t,
            Err(_) => return Ok(diverged()),
        };
        let indicators = Indicators {
            lyapunov: self.settings.lyapunov,
            spectrum: false,
        };
        // Periods up to 16, or as many as the kept section can show twice.
        let mut settings = self.classify;
        let points = trajectory.section.len();
        settings.period.k_max = settings.period.k_max.min(points / 2).max(1);
        let c: Classification = classify_trajectory(
            &vehicle,
            integrator,
            &trajectory,
            &window,
            &settings,
            indicators,
        );
        if c.verdict == Verdict::Diverged {
            return Ok(diverged());
        }
        let section = self
            .coords
            .iter()
            .map(|k| {
                trajectory
                    .section
                    .iter()
                    .skip(1)
                    .map(|y| y[k.index])
                    .collect()
            })
            .collect();
        let amplitude = self
            .coords
            .iter()
            .map(|k| {
                trajectory.max_state[k.index]
                    .abs()
                    .max(trajectory.min_state[k.index].abs())
            })
            .collect();
        let outcome = PointOutcome {
            verdict: c.verdict,
            period: c.period,
            mle_per_s: c.mle_per_s,
            zero_one_k: c.evidence.zero_one_k,
            distinct_points: c.evidence.distinct_section_points,
            section,
            amplitude,
        };
        Ok((outcome, trajectory.final_state))
    }
}

impl PointTask<Point> for VehicleTask {
    type State = VehicleState;
    type Output = PointOutcome;
    type Error = ParamError;

    fn run(
        &self,
        point: &Point,
        start: &VehicleState,
    ) -> Result<(PointOutcome, VehicleState), ParamError> {
        self.compute(&[point.value], start)
    }
}

impl PointTask<MapCell> for VehicleTask {
    type State = VehicleState;
    type Output = PointOutcome;
    type Error = ParamError;

    fn run(
        &self,
        cell: &MapCell,
        start: &VehicleState,
    ) -> Result<(PointOutcome, VehicleState), ParamError> {
        self.compute(&[cell.row_value, cell.col_value], start)
    }
}

//! Ride metrics at one point of a sweep: the base parameters with the swept ones set, the
//! road built for that point (so that speed or roughness can be swept too), one run from the
//! start state, the named [`RideReport`] metrics.

use ridechaos_core::integrate::Integrator;
use ridechaos_core::simulation::{simulate_from, Window};
use ridechaos_core::sweep::{Cell as MapCell, Point, PointTask};

use super::{AnyRoad, FullVehicle, Params, RideReport, Seats, TyreContact, VehicleState};

/// Builds the road of a point from its parameters and the swept values that are not
/// parameters (`(name, value)`, e.g. `speed`).
pub type RoadBuilder<'a> = dyn Fn(&Params, &[(String, f64)]) -> Result<AnyRoad, String> + Sync + 'a;

/// The ride metrics of one point, `None` when the run diverged.
pub type RideOutcome = Option<Vec<f64>>;

/// Ride metrics per sweep point.
pub struct RideTask<'a> {
    /// Base parameters.
    pub base: Params,
    /// Occupied seats.
    pub seats: Seats,
    /// Swept names, one per sweep dimension: parameters, or road values the builder knows.
    pub names: Vec<String>,
    /// Metric names of [`RideReport::metric`].
    pub metrics: Vec<String>,
    /// The road of a point.
    pub road: &'a RoadBuilder<'a>,
    /// Tyre contact law.
    pub tyre_contact: TyreContact,
    /// Integrator.
    pub integrator: Integrator,
    /// Window in units of the road's time scale (its period, or 1 s), with one sample per
    /// step (`samples_per_period` = RK4 steps per period).
    pub window: Window,
}

impl RideTask<'_> {
    /// The metrics at `values` (one per swept name) from `start`.
    pub fn compute(
        &self,
        values: &[f64],
        start: &VehicleState,
    ) -> Result<(RideOutcome, VehicleState), String> {
        let mut params = self.base;
        let mut extra = Vec::new();
        for (name, &value) in self.names.iter().zip(values) {
            if params.set(name, value).is_err() {
                extra.push((name.clone(), value));
            }
        }
        let road = (self.road)(&params, &extra)?;
        let vehicle = FullVehicle::with_road(&params, self.seats, road, true)
            .map_err(|e| e.to_string())?
            .with_tyre_contact(self.tyre_contact);
        let trajectory = match simulate_from(&vehicle, &self.integrator, 0.0, *start, &self.window)
        {
            Ok(t) => t,
            Err(_) => return Ok((None, [0.0; 22])),
        };
        if trajectory
            .states
            .iter()
            .any(|y| y.iter().any(|v| !v.is_finite()))
        {
            return Ok((None, [0.0; 22]));
        }
        let dt = trajectory.period / self.window.samples_per_period.max(1) as f64;
        let report = RideReport::new(&vehicle, trajectory.times[0], dt, &trajectory.states);
        let metrics = self
            .metrics
            .iter()
            .map(|m| report.metric(m).unwrap_or(f64::NAN))
            .collect();
        Ok((Some(metrics), trajectory.final_state))
    }
}

impl PointTask<Point> for RideTask<'_> {
    type State = VehicleState;
    type Output = RideOutcome;
    type Error = String;

    fn run(
        &self,
        point: &Point,
        start: &VehicleState,
    ) -> Result<(RideOutcome, VehicleState), String> {
        self.compute(&[point.value], start)
    }
}

impl PointTask<MapCell> for RideTask<'_> {
    type State = VehicleState;
    type Output = RideOutcome;
    type Error = String;

    fn run(
        &self,
        cell: &MapCell,
        start: &VehicleState,
    ) -> Result<(RideOutcome, VehicleState), String> {
        self.compute(&[cell.row_value, cell.col_value], start)
    }
}

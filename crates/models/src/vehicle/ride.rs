//! Ride comfort and road holding of a simulated run: ISO 2631-1 values per seat and for the
//! body, dynamic tyre load, suspension travel and contact loss per corner.
//!
//! The seat acceleration is the vertical acceleration of the passenger mass (the model's
//! passenger and seat are one mass on one spring-damper), weighted by Wk; the body's is the
//! sprung mass's heave acceleration at the centre of gravity, also weighted by Wk.

use ridechaos_core::analysis::comfort::{comfort_reaction, vibration_values, Weighting};
use serde::Serialize;

use super::model::{FullVehicle, VehicleState};
use super::road::Road;

/// Names of the corners in state order.
pub const CORNER_NAMES: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// ISO 2631-1 values of one seat (or of the body).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeatRide {
    /// `a`..`d`, or `body`.
    pub seat: String,
    /// Wk-weighted r.m.s. acceleration (m/s^2).
    pub weighted_rms: f64,
    /// Vibration dose value (m/s^1.75).
    pub vdv: f64,
    /// Maximum transient vibration value, running r.m.s. with `tau = 1 s` (m/s^2).
    pub mtvv: f64,
    /// Peak weighted acceleration over its r.m.s.
    pub crest_factor: f64,
    /// Comfort reaction(s) of ISO 2631-1 Annex C.
    pub comfort: String,
    /// Unweighted r.m.s. acceleration (m/s^2).
    pub unweighted_rms: f64,
}

/// Road holding, travel and contact of one corner.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CornerRide {
    /// `fl`, `fr`, `rl`, `rr`.
    pub corner: String,
    /// r.m.s. of the tyre load less its static value, over the static load.
    pub dynamic_load_ratio: f64,
    /// r.m.s. suspension travel about the static deflection (m).
    pub travel_rms: f64,
    /// Largest `|travel|` (m).
    pub travel_peak: f64,
    /// Fraction of the samples with the tyre off the road (unilateral contact).
    pub airborne_fraction: f64,
    /// Longest run of airborne samples (s), counted in whole sample intervals.
    pub longest_flight_s: f64,
    /// Number of separate flights.
    pub flights: usize,
}

/// Ride values of a run, with the weighted seat accelerations for spectra.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RideReport {
    /// Sample interval (s).
    pub dt: f64,
    /// One entry per occupied seat, in state order.
    pub seats: Vec<SeatRide>,
    /// The body at the centre of gravity.
    pub body: SeatRide,
    /// Corners fl, fr, rl, rr.
    pub corners: Vec<CornerRide>,
    /// Wk-weighted acceleration of each seat (m/s^2), same order as `seats`.
    #[serde(skip)]
    pub weighted: Vec<Vec<f64>>,
}

impl RideReport {
    /// The values of the states `states` sampled every `dt` seconds from time `t0` (s).
    pub fn new<R: Road>(
        vehicle: &FullVehicle<R>,
        t0: f64,
        dt: f64,
        states: &[VehicleState],
    ) -> Self {
        let names = vehicle.coordinate_names();
        let seat_count = vehicle.seats().iter().count();
        let body_index = seat_count;
        let mut accelerations = vec![Vec::with_capacity(states.len()); seat_count + 1];
        let mut load_sq = [0.0; 4];
        let mut travel_sq = [0.0; 4];
        let mut travel_peak = [0.0f64; 4];
        let mut airborne = [0usize; 4];
        let mut run = [0usize; 4];
        let mut longest = [0usize; 4];
        let mut flights = [0usize; 4];
        let mut static_load = [0.0; 4];
        for (i, y) in states.iter().enumerate() {
            let t = t0 + i as f64 * dt;
            let a = vehicle.accelerations(t, y);
            for (series, value) in accelerations.iter_mut().zip(&a[..=body_index]) {
                series.push(*value);
            }
            for (j, r) in vehicle.corner_readings(t, y).iter().enumerate() {
                static_load[j] = r.static_tyre_load;
                load_sq[j] += (r.tyre_load - r.static_tyre_load).powi(2);
                travel_sq[j] += r.suspension_travel.powi(2);
                travel_peak[j] = travel_peak[j].max(r.suspension_travel.abs());
                if r.airborne {
                    airborne[j] += 1;
                    if run[j] == 0 {
                        flights[j] += 1;
                    }
                    run[j] += 1;
                    longest[j] = longest[j].max(run[j]);
                } else {
                    run[j] = 0;
                }
            }
        }
        let n = states.len().max(1) as f64;
        let evaluate = |name: &str, a: &[f64]| {
            let weighted = Weighting::Wk.apply(a, dt);
            let v = vibration_values(&weighted, dt);
            let unweighted_rms = (a.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
            (
                SeatRide {
                    seat: name.to_string(),
                    weighted_rms: v.weighted_rms,
                    vdv: v.vdv,
                    mtvv: v.mtvv,
                    crest_factor: v.crest_factor,
                    comfort: comfort_reaction(v.weighted_rms),
                    unweighted_rms,
                },
                weighted,
            )
        };
        let mut seats = Vec::new();
        let mut weighted = Vec::new();
        for (k, series) in accelerations[..seat_count].iter().enumerate() {
            let letter = names[k].trim_start_matches("z_");
            let (seat, w) = evaluate(letter, series);
            seats.push(seat);
            weighted.push(w);
        }
        let (body, _) = evaluate("body", &accelerations[body_index]);
        let corners = (0..4)
            .map(|j| CornerRide {
                corner: CORNER_NAMES[j].to_string(),
                dynamic_load_ratio: (load_sq[j] / n).sqrt() / static_load[j],
                travel_rms: (travel_sq[j] / n).sqrt(),
                travel_peak: travel_peak[j],
                airborne_fraction: airborne[j] as f64 / n,
                longest_flight_s: longest[j] as f64 * dt,
                flights: flights[j],
            })
            .collect();
        RideReport {
            dt,
            seats,
            body,
            corners,
            weighted,
        }
    }

    /// The named ride metric: `<seat>_<value>` for a seat (`b_weighted_rms`, `a_vdv`,
    /// `body_mtvv`...: values `weighted_rms`, `vdv`, `mtvv`, `crest_factor`) or
    /// `<corner>_<value>` for a corner (`fl_dynamic_load_ratio`, `rr_travel_rms`...: values
    /// `dynamic_load_ratio`, `travel_rms`, `travel_peak`, `airborne_fraction`,
    /// `longest_flight_s`).
    pub fn metric(&self, name: &str) -> Option<f64> {
        let (owner, value) = name.split_once('_')?;
        if let Some(seat) = self
            .seats
            .iter()
            .chain(std::iter::once(&self.body))
            .find(|s| s.seat == owner)
        {
            return match value {
                "weighted_rms" => Some(seat.weighted_rms),
                "vdv" => Some(seat.vdv),
                "mtvv" => Some(seat.mtvv),
                "crest_factor" => Some(seat.crest_factor),
                _ => None,
            };
        }
        let corner = self.corners.iter().find(|c| c.corner == owner)?;
        match value {
            "dynamic_load_ratio" => Some(corner.dynamic_load_ratio),
            "travel_rms" => Some(corner.travel_rms),
            "travel_peak" => Some(corner.travel_peak),
            "airborne_fraction" => Some(corner.airborne_fraction),
            "longest_flight_s" => Some(corner.longest_flight_s),
            _ => None,
        }
    }
}

/// Every metric name [`RideReport::metric`] knows for seats `letters` (`a`..`d`).
pub fn metric_names(letters: &[char]) -> Vec<String> {
    let seats = letters
        .iter()
        .map(|c| c.to_string())
        .chain(std::iter::once("body".to_string()));
    let mut names: Vec<String> = seats
        .flat_map(|s| ["weighted_rms", "vdv", "mtvv", "crest_factor"].map(|v| format!("{s}_{v}")))
        .collect();
    for c in CORNER_NAMES {
        for v in [
            "dynamic_load_ratio",
            "travel_rms",
            "travel_peak",
            "airborne_fraction",
            "longest_flight_s",
        ] {
            names.push(format!("{c}_{v}"));
        }
    }
    names
}

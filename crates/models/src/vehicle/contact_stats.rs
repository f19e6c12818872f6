//! Contact-loss statistics per wheel over a run: an integrator observer that counts every
//! accepted step it sees, weighted by its duration.

use ridechaos_core::integrate::Step;
use ridechaos_core::observe::{Control, Observer};
use ridechaos_core::State;
use serde::Serialize;

use super::contact::TyreContact;
use super::model::{FullVehicle, VehicleState};
use super::ride::CORNER_NAMES;
use super::road::Road;

/// Contact of one wheel over the observed steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WheelContact {
    /// Corner: fl, fr, rl or rr.
    pub corner: &'static str,
    /// Share of the time with the tyre off the road (unilateral law: no force transmitted).
    pub airborne_fraction: f64,
    /// Share of the time the tyre's spring-damper law pulls the wheel down: under the
    /// unilateral law the airborne time; under the bilateral law the time with a negative
    /// tyre load (the road holds down a wheel that would have left it).
    pub tension_fraction: f64,
    /// Number of flights (runs of consecutive airborne steps).
    pub flights: u64,
    /// Longest flight (s).
    pub longest_flight_s: f64,
}

/// Per wheel, in the order fl, fr, rl, rr.
pub type ContactStats = [WheelContact; 4];

/// Names of the per-point columns of a sweep under the unilateral law, in the order of
/// [`contact_columns`]: `airborne_fraction_fl..rr` (dimensionless), `longest_flight_s_fl..rr`
/// (s).
pub fn contact_column_names() -> Vec<String> {
    ["airborne_fraction", "longest_flight_s"]
        .iter()
        .flat_map(|name| CORNER_NAMES.iter().map(move |c| format!("{name}_{c}")))
        .collect()
}

/// The values of the columns named by [`contact_column_names`].
pub fn contact_columns(stats: &ContactStats) -> Vec<f64> {
    stats
        .iter()
        .map(|w| w.airborne_fraction)
        .chain(stats.iter().map(|w| w.longest_flight_s))
        .collect()
}

/// One line per wheel that flew or was held down by the road, for people.
pub fn contact_lines(stats: &ContactStats) -> Vec<String> {
    stats
        .iter()
        .filter(|w| w.flights > 0 || w.tension_fraction > 0.0)
        .map(|w| {
            if w.flights > 0 {
                format!(
                    "wheel {}: airborne {:.2} % of the time, {} flight(s), longest {:.3} s",
                    w.corner,
                    100.0 * w.airborne_fraction,
                    w.flights,
                    w.longest_flight_s
                )
            } else {
                format!(
                    "wheel {}: tyre in tension (held down by the road) {:.2} % of the time",
                    w.corner,
                    100.0 * w.tension_fraction
                )
            }
        })
        .collect()
}

/// Counts, per wheel, the time with the tyre off the road and in tension over the steps it
/// observes. Each accepted step counts with its duration `t - t_prev` (s) and the contact
/// state at its end `(t, y)`; a flight is a run of consecutive airborne steps. Hand it the
/// kept steps only (e.g. through `simulate_from_observed`). Observes the vehicle's state
/// (22 components, as the vehicle's `System` integrates).
#[derive(Debug, Clone)]
pub struct ContactTally<'a, R: Road> {
    vehicle: &'a FullVehicle<R>,
    observed_s: f64,
    airborne_s: [f64; 4],
    tension_s: [f64; 4],
    in_flight: [bool; 4],
    flight_s: [f64; 4],
    longest_s: [f64; 4],
    flights: [u64; 4],
}

impl<'a, R: Road> ContactTally<'a, R> {
    /// Nothing counted yet, for `vehicle`.
    pub fn new(vehicle: &'a FullVehicle<R>) -> Self {
        ContactTally {
            vehicle,
            observed_s: 0.0,
            airborne_s: [0.0; 4],
            tension_s: [0.0; 4],
            in_flight: [false; 4],
            flight_s: [0.0; 4],
            longest_s: [0.0; 4],
            flights: [0; 4],
        }
    }

    /// Counts a step of duration `h` (s) ending at `(t, y)`.
    pub fn count(&mut self, h: f64, t: f64, y: &VehicleState) {
        self.observed_s += h;
        // The signs of the tyre loads of `corner_readings`, without its other readings.
        let unilateral = self.vehicle.tyre_contact() == TyreContact::Unilateral;
        for (j, force) in self.vehicle.tyre_forces(t, y).into_iter().enumerate() {
            let airborne = unilateral && force >= 0.0;
            // A positive force is a negative tyre load: the tyre pulls.
            if airborne || force > 0.0 {
                self.tension_s[j] += h;
            }
            if airborne {
                self.airborne_s[j] += h;
                if !self.in_flight[j] {
                    self.in_flight[j] = true;
                    self.flights[j] += 1;
                    self.flight_s[j] = 0.0;
                }
                self.flight_s[j] += h;
                self.longest_s[j] = self.longest_s[j].max(self.flight_s[j]);
            } else {
                self.in_flight[j] = false;
            }
        }
    }

    /// The statistics of the steps counted so far (fractions 0 when none).
    pub fn stats(&self) -> ContactStats {
        let share = |s: f64| {
            if self.observed_s > 0.0 {
                s / self.observed_s
            } else {
                0.0
            }
        };
        std::array::from_fn(|j| WheelContact {
            corner: CORNER_NAMES[j],
            airborne_fraction: share(self.airborne_s[j]),
            tension_fraction: share(self.tension_s[j]),
            flights: self.flights[j],
            longest_flight_s: self.longest_s[j],
        })
    }
}

impl<X: State, R: Road> Observer<X> for ContactTally<'_, R> {
    #[inline]
    fn on_step(&mut self, step: &Step<'_, X>) -> Control {
        let y: &VehicleState = step
            .y
            .as_slice()
            .try_into()
            .expect("ContactTally observes the vehicle's 22-component state");
        self.count(step.t - step.t_prev, step.t, y);
        Control::Continue
    }
}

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

    /// Counts a step of duration `h` (s) ending at `(t, y)`. Inlined into the integration
    /// loop (compiled for the processor's vector instructions), and without branches under
    /// the bilateral law (adding `+0` to a sum of positive durations leaves its bits as
    /// skipping it does).
    #[inline(always)]
    pub fn count(&mut self, h: f64, t: f64, y: &VehicleState) {
        self.observed_s += h;
        // The signs of the tyre loads of `corner_readings`, without its other readings. Each
        // path hands its own numbers on, so that the common one keeps them in registers: an
        // array shared with the call went through memory, and the loop's four-wide read of
        // its four one-wide writes stalled every step (about 6 % of a trajectory).
        let (road, signs) = self.vehicle.tyre_force_shortcut(t, y);
        match signs {
            Some(signs) => self.count_signs(h, signs),
            None => {
                let forces = self.vehicle.tyre_forces_on(&road, y);
                self.count_signs(h, forces)
            }
        }
    }

    /// Counts a step of duration `h` (s) whose tyre forces have the signs of `forces`.
    #[inline(always)]
    fn count_signs(&mut self, h: f64, forces: [f64; 4]) {
        let law = self.vehicle.tyre_contact();
        if law == TyreContact::Bilateral {
            for (tension_s, force) in self.tension_s.iter_mut().zip(forces) {
                let (_, tension) = decisions(law, force);
                *tension_s += if tension { h } else { 0.0 };
            }
            return;
        }
        for (j, force) in forces.into_iter().enumerate() {
            let (airborne, tension) = decisions(law, force);
            if tension {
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

/// Whether a step whose tyre force (N, positive pulling the wheel down) is `force`, or a
/// number with its sign, counts as airborne and as in tension under `law`: the unilateral
/// tyre is off the road where it would pull or carry nothing; the bilateral one pulls where
/// its force is positive (a negative tyre load).
#[inline(always)]
fn decisions(law: TyreContact, force: f64) -> (bool, bool) {
    let airborne = law == TyreContact::Unilateral && force >= 0.0;
    (airborne, airborne || force > 0.0)
}

impl<X: State, R: Road> Observer<X> for ContactTally<'_, R> {
    /// Always inlined, so that [`Self::count`] is compiled into the integration loop for its
    /// instruction set (with `#[inline]` alone it stayed a baseline SSE2 call per step).
    #[inline(always)]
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::{Params, Seats, Vehicle, STATE_LEN};

    /// The shortcut of `tyre_force_signs` decides every contact as the tyre forces do, on random
    /// wheel states whose tyre extensions range from 1 nm to 10 cm and whose damping forces
    /// range from 1 mN to 100 N, either sign, under both contact laws and every seat set;
    /// and it does take the shortcut (and not) thousands of times.
    #[test]
    fn the_signs_of_the_tyre_forces_decide_as_the_forces_do() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut shortcut, mut full) = (0, 0);
        for seats in ["", "a", "a,b,c,d"] {
            let seats = Seats::parse(seats).unwrap();
            for law in [TyreContact::Bilateral, TyreContact::Unilateral] {
                let vehicle = Vehicle::new(&Params::default(), seats)
                    .unwrap()
                    .with_tyre_contact(law);
                let c = vehicle.coefficients();
                let (wheel, dof) = (c.seats + 3, c.seats + 7);
                for _ in 0..20_000 {
                    let t = uniform();
                    let road = vehicle.road_inputs(t);
                    let mut y = [0.0; STATE_LEN];
                    for j in 0..4 {
                        let sign = |u: f64| if u < 0.5 { -1.0 } else { 1.0 };
                        let extension = sign(uniform()) * 10f64.powf(-9.0 + 8.0 * uniform());
                        let rate = sign(uniform()) * 10f64.powf(-4.0 + 5.0 * uniform());
                        y[wheel + j] = road.height[j] + c.tyre_deflection[j] + extension;
                        y[dof + wheel + j] = road.rate[j] + rate;
                    }
                    let signs = vehicle.tyre_force_signs(t, &y);
                    let forces = vehicle.tyre_forces(t, &y);
                    for j in 0..4 {
                        assert_eq!(
                            decisions(law, signs[j]),
                            decisions(law, forces[j]),
                            "{law:?}, corner {j}: sign value {}, force {}",
                            signs[j],
                            forces[j]
                        );
                    }
                    if signs.map(f64::to_bits) == forces.map(f64::to_bits) {
                        full += 1;
                    } else {
                        shortcut += 1;
                    }
                }
            }
        }
        assert!(shortcut > 2_000 && full > 2_000, "{shortcut} / {full}");
    }
}

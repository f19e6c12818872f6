//! Discrete road events: bumps, potholes and steps at a given distance.

use std::f64::consts::PI;

use super::TrackPoint;

/// Which wheel tracks an event lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tracks {
    /// The left track only.
    Left,
    /// The right track only.
    Right,
    /// Both tracks (a transverse event).
    Both,
}

/// The shape of an event of height `H` and length `l` starting at distance `x0`, with
/// `s = (x - x0) / l` in `[0, 1]` over it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventShape {
    /// `H (1 - cos 2 pi s) / 2`: smooth (C1) bump, or pothole with `H < 0`.
    Cosine,
    /// `H sin(pi s)`: half-sine bump (the slope jumps at its ends).
    HalfSine,
    /// `H (1 - cos pi s) / 2` over the ramp, then `H` for good (a smoothed step).
    Step,
}

/// One event on the road.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Shape.
    pub shape: EventShape,
    /// Height (m): positive up; a pothole has a negative height.
    pub height: f64,
    /// Length along the road (m), > 0: the bump's base or the step's ramp.
    pub length: f64,
    /// Distance at which the event starts (m).
    pub start: f64,
    /// Tracks it lies on.
    pub tracks: Tracks,
}

impl Event {
    /// Distance at which the event ends (m).
    pub fn end(&self) -> f64 {
        self.start + self.length
    }

    /// Height and slope of one track at distance `x` (m).
    fn single(&self, x: f64) -> (f64, f64) {
        let s = (x - self.start) / self.length;
        let (h, l) = (self.height, self.length);
        if s <= 0.0 {
            return (0.0, 0.0);
        }
        if s >= 1.0 {
            return match self.shape {
                EventShape::Step => (h, 0.0),
                EventShape::Cosine | EventShape::HalfSine => (0.0, 0.0),
            };
        }
        match self.shape {
            EventShape::Cosine => {
                let (sin, cos) = (2.0 * PI * s).sin_cos();
                (0.5 * h * (1.0 - cos), h * PI * sin / l)
            }
            EventShape::HalfSine => {
                let (sin, cos) = (PI * s).sin_cos();
                (h * sin, h * PI * cos / l)
            }
            EventShape::Step => {
                let (sin, cos) = (PI * s).sin_cos();
                (0.5 * h * (1.0 - cos), 0.5 * h * PI * sin / l)
            }
        }
    }

    /// Height and slope of both tracks at distance `x` (m).
    pub fn at(&self, x: f64) -> TrackPoint {
        let (h, slope) = self.single(x);
        let (left, right) = match self.tracks {
            Tracks::Left => (1.0, 0.0),
            Tracks::Right => (0.0, 1.0),
            Tracks::Both => (1.0, 1.0),
        };
        TrackPoint {
            height: [left * h, right * h],
            slope: [left * slope, right * slope],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_have_their_heights_and_consistent_slopes() {
        for shape in [EventShape::Cosine, EventShape::HalfSine, EventShape::Step] {
            let e = Event {
                shape,
                height: 0.08,
                length: 0.5,
                start: 10.0,
                tracks: Tracks::Left,
            };
            assert!(e.at(9.0).height.iter().all(|h| h.abs() < 1e-300));
            let top = e.at(10.25).height[0];
            assert!(
                (top - if shape == EventShape::Step {
                    0.04
                } else {
                    0.08
                })
                .abs()
                    < 1e-12
            );
            assert!(e.at(10.25).height[1].abs() < 1e-300);
            let after = e.at(12.0).height[0];
            assert!((after - if shape == EventShape::Step { 0.08 } else { 0.0 }).abs() < 1e-15);
            // Slope is the derivative of the height (central difference).
            for x in [10.05, 10.2, 10.37, 10.49] {
                let d = 1e-6;
                let fd = (e.at(x + d).height[0] - e.at(x - d).height[0]) / (2.0 * d);
                assert!((fd - e.at(x).slope[0]).abs() < 1e-6, "{shape:?} at {x}");
            }
        }
    }
}

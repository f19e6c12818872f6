//! Roads given along the distance travelled, driven over at a constant speed: ISO 8608
//! random profiles, discrete events (bumps, potholes, steps) and measured profiles, summed.
//!
//! Distance `x` (m) is measured along the road from the front axle's start; at time `t` the
//! front wheels are at `x = v t` and the rear wheels at `x = v t - L`, `L = a + b` the
//! wheelbase, so the rear wheels see exactly what the front wheels saw `L / v` earlier. A
//! profile is level (height 0) before `x = 0` unless it says otherwise.

mod events;
mod iso8608;
mod measured;

pub use events::{Event, EventShape, Tracks};
pub use iso8608::{RandomProfile, RandomProfileSpec, ISO8608_BAND, ISO8608_N0};
pub use measured::{MeasuredProfile, ProfileError};

use super::road::{Road, SineRoad, WheelInputs};

/// Height (m) and slope (dh/dx) of the left and right tracks at one distance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackPoint {
    /// Heights of the left and right tracks (m).
    pub height: [f64; 2],
    /// Slopes of the left and right tracks (m/m).
    pub slope: [f64; 2],
}

impl TrackPoint {
    fn add(&mut self, other: TrackPoint) {
        for i in 0..2 {
            self.height[i] += other.height[i];
            self.slope[i] += other.slope[i];
        }
    }
}

/// A road surface along the distance: the sum of an optional random profile, an optional
/// measured profile and any number of discrete events.
#[derive(Debug, Clone, Default)]
pub struct Profile {
    /// ISO 8608 random profile.
    pub random: Option<RandomProfile>,
    /// Measured profile.
    pub measured: Option<MeasuredProfile>,
    /// Bumps, potholes and steps.
    pub events: Vec<Event>,
}

impl Profile {
    /// Height and slope of both tracks at distance `x` (m).
    pub fn at(&self, x: f64) -> TrackPoint {
        let mut point = TrackPoint::default();
        if let Some(random) = &self.random {
            point.add(random.at(x));
        }
        if let Some(measured) = &self.measured {
            point.add(measured.at(x));
        }
        for event in &self.events {
            point.add(event.at(x));
        }
        point
    }
}

/// A [`Profile`] driven over at constant speed: the front wheels at `x = v t`, the rear
/// wheels at `x = v t - wheelbase`. Not periodic.
#[derive(Debug, Clone)]
pub struct TrackRoad {
    profile: Profile,
    speed: f64,
    wheelbase: f64,
}

impl TrackRoad {
    /// `profile` at `speed` (m/s, > 0) for a car of wheelbase `wheelbase` (m).
    pub fn new(profile: Profile, speed: f64, wheelbase: f64) -> Self {
        TrackRoad {
            profile,
            speed,
            wheelbase,
        }
    }
    /// Vehicle speed (m/s).
    pub fn speed(&self) -> f64 {
        self.speed
    }
    /// Wheelbase (m): the rear wheels lag the front ones by `wheelbase / speed` seconds.
    pub fn wheelbase(&self) -> f64 {
        self.wheelbase
    }
    /// The profile.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }
}

impl Road for TrackRoad {
    fn inputs(&self, t: f64) -> WheelInputs {
        let front_x = self.speed * t;
        let front = self.profile.at(front_x);
        let rear = self.profile.at(front_x - self.wheelbase);
        let v = self.speed;
        WheelInputs {
            height: [
                front.height[0],
                front.height[1],
                rear.height[0],
                rear.height[1],
            ],
            rate: [
                v * front.slope[0],
                v * front.slope[1],
                v * rear.slope[0],
                v * rear.slope[1],
            ],
        }
    }

    fn period(&self) -> Option<f64> {
        None
    }
}

/// Any road the vehicle can drive on: the paper's periodic sinusoid or a road along the
/// distance.
#[derive(Debug, Clone)]
pub enum AnyRoad {
    /// The paper's phased sinusoid (periodic).
    Sine(SineRoad),
    /// A profile along the distance at constant speed (not periodic).
    Track(TrackRoad),
}

impl Road for AnyRoad {
    #[inline(always)]
    fn inputs(&self, t: f64) -> WheelInputs {
        match self {
            AnyRoad::Sine(road) => road.inputs(t),
            AnyRoad::Track(road) => road.inputs(t),
        }
    }

    fn period(&self) -> Option<f64> {
        match self {
            AnyRoad::Sine(road) => road.period(),
            AnyRoad::Track(road) => road.period(),
        }
    }
}

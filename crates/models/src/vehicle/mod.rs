//! The nonlinear full-vehicle ride model with passengers (Fakhraei et al., Scientia Iranica B
//! 24 (2017) 1051-1068): parameters, seats, road and equations of motion. The equations,
//! sign conventions and parameter table are stated in the repository's `docs/model.md`.

mod chain;
mod contact;
mod contact_stats;
mod coords;
mod ensemble;
mod equations;
mod exponent_pool;
mod isa;
mod model;
mod params;
mod ride;
mod ride_sweep;
mod road;
mod roads;
mod seats;
mod sweep;
mod tangent;
mod trig;

pub use chain::{
    last_end, next_chain, predicted_start, ChainState, PredictedChain, CHAIN_START,
    CHAIN_STATE_LEN, MAX_STEP_CHANGE,
};
pub use contact::TyreContact;
pub use contact_stats::{
    contact_column_names, contact_columns, contact_lines, ContactStats, ContactTally, WheelContact,
};
pub use coords::Coord;
pub use ensemble::{max_exponents, simulate_vehicles, LaneWidth, VehicleEnsemble};
pub use model::{
    CornerReading, CornerStatics, FullVehicle, Power, Scalar, Vehicle, VehicleState, STATE_LEN,
};
pub use params::{ParamError, ParamInfo, Params};
pub use ride::{metric_names, CornerRide, RideReport, SeatRide, CORNER_NAMES};
pub use ride_sweep::{RideOutcome, RideTask, RoadBuilder};
pub use road::{Road, RoadTable, SineRoad, WheelInputs};
pub use roads::{
    AnyRoad, Event, EventShape, MeasuredProfile, Profile, ProfileError, RandomProfile,
    RandomProfileSpec, TrackPoint, TrackRoad, Tracks, ISO8608_BAND, ISO8608_N0,
};
pub use seats::{Seat, Seats};
pub use sweep::{Settling, VehicleTask, REST_RANGE, SWEEP_EXPONENT_PERIODS};
pub use tangent::VehicleLinearization;

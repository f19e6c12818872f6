//! The nonlinear full-vehicle ride model with passengers (Fakhraei et al., Scientia Iranica B
//! 24 (2017) 1051-1068): parameters, seats, road and equations of motion.

mod coords;
mod lanes;
mod model;
mod params;
mod road;
mod seats;
mod sweep;
mod trig;

pub use coords::Coord;
pub use model::{CornerStatics, FullVehicle, Power, Scalar, Vehicle, VehicleState, STATE_LEN};
pub use params::{ParamError, ParamInfo, Params};
pub use road::{Road, SineRoad, WheelInputs};
pub use seats::{Seat, Seats};
pub use sweep::VehicleTask;

//! Parameter sweeps: a computation repeated over a grid of parameter values.
//!
//! The engine knows nothing of what a point computes or where its results go:
//! - a [`PointTask`] computes one point from a start state and returns its output and end
//!   state;
//! - a [`SweepSink`] receives every finished point, strictly in visiting order, whatever the
//!   thread count, so it can append a row to a file and flush it;
//! - a [`Progress`] is told after each recorded point.
//!
//! # Conventions
//! - Grids are index-based: `p_i = from + i * step` ([`Grid`]); an up sweep visits
//!   `i = 0 .. count`, a down sweep `count - 1 .. 0` ([`Direction`]).
//! - [`SweepMode::Continuation`] starts each point from the end state of the point visited
//!   before it (the first from the initial state) and is sequential, except for the work a
//!   task leaves after each end state ([`PointTask::advance`]), which the spare threads
//!   finish while the chain goes on;
//!   [`SweepMode::Independent`] starts every point from the initial state and runs points on
//!   a local pool of [`Parallelism::threads`] workers. Records never depend on the thread
//!   count: points finished ahead of an earlier unfinished one wait in memory until it is
//!   recorded.
//! - A run can stop early ([`RunControl`]: a cancellation flag or `max_points`); it then
//!   finishes the points in flight and reports the recorded prefix. Resuming with that
//!   prefix ([`Resume`]) computes only the rest, and the records of both runs together are
//!   those of one uninterrupted run.
//! - [`Shard`] `i/n` takes the `i`-th of `n` contiguous blocks of the visiting order; shards
//!   of a continuation sweep are refused (each point needs the previous one's state), but a
//!   [`MapSweep`] whose rows are continuation sweeps is split by rows. [`merge`] puts the
//!   shards back together and checks they cover the grid exactly once.
//! - A point whose simulation fails (diverges) is an output, not an error: see
//!   [`PointTask`].
//!
//! [`jumps`] reads jumps and hysteresis bands off an up and a down frequency sweep.
//!
//! # Example
//! ```
//! use ridechaos_core::sweep::{
//!     Collect, Direction, Grid, Point, PointTask, RunControl, Sweep, SweepMode,
//! };
//!
//! /// Output: the start state and the parameter; end state: the parameter.
//! struct Echo;
//! impl PointTask for Echo {
//!     type State = f64;
//!     type Output = (f64, f64);
//!     type Error = std::convert::Infallible;
//!     fn run(&self, p: &Point, start: &f64) -> Result<((f64, f64), f64), Self::Error> {
//!         Ok(((*start, p.value), p.value))
//!     }
//! }
//!
//! let grid = Grid::new(0.0, 1.0, 0.25)?;
//! let sweep = Sweep::new(grid, Direction::Down, SweepMode::Continuation);
//! let mut sink = Collect::new();
//! let report = sweep
//!     .run(&Echo, &-1.0, &RunControl::new(), &mut sink, &mut ())
//!     .unwrap();
//! assert!(report.is_finished());
//! let starts: Vec<f64> = sink.records.iter().map(|r| r.output.0).collect();
//! assert_eq!(starts, [-1.0, 1.0, 0.75, 0.5, 0.25]);
//! # Ok::<(), ridechaos_core::sweep::GridError>(())
//! ```

mod engine;
mod grid;
pub mod jumps;
mod merge;
mod plan;
mod point;
mod shard;

pub use engine::{
    Collect, Deferred, Indexed, PointTask, Progress, Record, Resume, RunControl, StopReason,
    SweepError, SweepOutcome, SweepReport, SweepSink,
};
pub use grid::{Direction, Grid, Grid2, GridError, GridOptions, END_POINT_TOLERANCE};
pub use jumps::{HysteresisBand, Jump, ResponseFeatures, Threshold};
pub use merge::{merge, MergeError};
pub use plan::{Cell, MapSweep, Parallelism, Point, Sweep, SweepMode, ThreadsError};
pub use point::{PointOutcome, PointSettings};
pub use shard::{Shard, ShardError};

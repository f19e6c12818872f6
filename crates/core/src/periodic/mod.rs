//! Periodic orbits of forced systems: the stroboscopic map and its monodromy matrix
//! ([`map`]), Newton shooting ([`shooting`]), Floquet multipliers ([`floquet`]) and
//! pseudo-arclength continuation with bifurcation detection ([`continuation`]).

pub mod continuation;
pub mod floquet;
pub mod map;
pub mod shooting;

pub use continuation::{
    continue_orbits, switch_at_period_doubling, Bifurcation, Branch, BranchPoint,
    ContinuationError, ContinuationSettings, Stop,
};
pub use floquet::{multipliers, BifurcationKind, Multiplier, Signature};
pub use map::StroboscopicMap;
pub use shooting::{find_periodic_orbit, Failure, PeriodicOrbit, ShootingSettings};

//! The tyre contact law: what force the road can transmit to a tyre.
//!
//! Sign convention of the model: the tyre force `F = Fus + Fuc` acts on the wheel as `-F`,
//! so `F < 0` is compression (the road pushes the wheel up; `F = -(static load)` at rest)
//! and `F > 0` is tension (the road would pull the wheel down).

use serde::Serialize;

use super::model::Scalar;

/// How a tyre meets the road.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TyreContact {
    /// The paper's law: the force law acts in tension too, so the tyre never leaves the road.
    #[default]
    Bilateral,
    /// Lift-off: the road only pushes; the force is exactly zero whenever the spring-damper
    /// law would pull (the wheel is airborne).
    Unilateral,
}

impl TyreContact {
    /// The name used by `tyre_contact = "..."` and `--tyre-contact`.
    pub fn as_str(self) -> &'static str {
        match self {
            TyreContact::Bilateral => "bilateral",
            TyreContact::Unilateral => "unilateral",
        }
    }

    /// Parse `bilateral` or `unilateral`.
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "bilateral" => Some(TyreContact::Bilateral),
            "unilateral" => Some(TyreContact::Unilateral),
            _ => None,
        }
    }

    /// CONTACT LAW: the transmitted tyre force for the spring-damper force `force` (N). In
    /// compression it is `force` itself, bit for bit, under both laws.
    #[inline(always)]
    pub fn transmitted<T: Scalar>(self, force: T) -> T {
        match self {
            TyreContact::Bilateral => force,
            TyreContact::Unilateral if force.re() < 0.0 => force,
            TyreContact::Unilateral => T::from(0.0),
        }
    }
}

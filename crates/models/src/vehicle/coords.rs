//! Coordinate metadata of the vehicle: which state component a name denotes, and its unit.

/// A recorded state coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct Coord {
    /// Its name, e.g. `z_s`.
    pub name: String,
    /// Index in the state.
    pub index: usize,
}

impl Coord {
    /// Unit of the coordinate: `m` or `rad`, with `/s` for a velocity.
    pub fn unit(name: &str) -> String {
        let (base, rate) = match name.strip_suffix("_dot") {
            Some(base) => (base, "/s"),
            None => (name, ""),
        };
        let unit = if base == "phi" || base == "theta" {
            "rad"
        } else {
            "m"
        };
        format!("{unit}{rate}")
    }

    /// Unit of a recorded column named after a coordinate of the vehicle (`z_s`, `phi`,
    /// `z_a`...), its velocity (`_dot`) or its acceleration (`_ddot`); `None` for any other
    /// name.
    pub fn column_unit(name: &str) -> Option<String> {
        let (base, order) = if let Some(base) = name.strip_suffix("_ddot") {
            (base, "/s^2")
        } else if let Some(base) = name.strip_suffix("_dot") {
            (base, "/s")
        } else {
            (name, "")
        };
        let seat = ["z_a", "z_b", "z_c", "z_d"].contains(&base);
        if !seat && !super::model::BODY_NAMES.contains(&base) {
            return None;
        }
        Some(format!("{}{order}", Coord::unit(base)))
    }
}

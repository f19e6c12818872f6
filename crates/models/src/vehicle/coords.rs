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
}

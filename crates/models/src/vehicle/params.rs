//! Parameters of the full-vehicle model (the paper's Table 1) with their names, units and
//! validation.
//!
//! Names are the symbols of the model specification in snake case; they are the names used
//! by `--set NAME=VALUE` and by TOML configuration files.

use ridechaos_core::error::short;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// An invalid parameter, or a parameter name that does not exist.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// No parameter of that name.
    #[error("unknown parameter `{name}` (run `ridechaos params` for the list)")]
    Unknown { name: String },
    /// The value breaks a rule.
    #[error("parameter `{name}` = {}: {rule}", short(*.value))]
    Invalid {
        name: &'static str,
        value: f64,
        rule: &'static str,
    },
    /// A seat list that cannot be parsed.
    #[error("invalid seat list `{list}`: {reason} (use letters a, b, c, d separated by commas, or `none`)")]
    Seats { list: String, reason: &'static str },
}

/// Description of one parameter, for listings and documentation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParamInfo {
    /// Name used by `--set` and TOML.
    pub name: &'static str,
    /// Unit of the value.
    pub unit: &'static str,
    /// The paper's default.
    pub default: f64,
    /// What it is.
    pub meaning: &'static str,
}

macro_rules! parameters {
    ($( $name:ident : $unit:literal, $default:expr, $meaning:literal; )*) => {
        /// Every parameter of the full-vehicle model and of its sinusoidal road, with the
        /// paper's values as defaults. Units are those of [`Params::INFO`].
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct Params {
            $( #[doc = concat!($meaning, " (", $unit, ")")] pub $name: f64, )*
        }

        impl Default for Params {
            fn default() -> Self {
                Params { $( $name: $default, )* }
            }
        }

        impl Params {
            /// Name, unit, default and meaning of every parameter, in listing order.
            pub const INFO: &'static [ParamInfo] = &[
                $( ParamInfo { name: stringify!($name), unit: $unit, default: $default, meaning: $meaning }, )*
            ];

            /// The value of the parameter called `name`.
            pub fn get(&self, name: &str) -> Result<f64, ParamError> {
                match name {
                    $( stringify!($name) => Ok(self.$name), )*
                    _ => Err(ParamError::Unknown { name: name.to_string() }),
                }
            }

            /// Set the parameter called `name` (not validated here: see [`Params::validate`]).
            pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
                match name {
                    $( stringify!($name) => { self.$name = value; Ok(()) } )*
                    _ => Err(ParamError::Unknown { name: name.to_string() }),
                }
            }
        }
    };
}

parameters! {
    m_s: "kg", 1500.0, "sprung mass";
    m_a: "kg", 90.0, "passenger + seat a (front right)";
    m_b: "kg", 90.0, "passenger + seat b (front left, driver)";
    m_c: "kg", 90.0, "passenger + seat c (rear left)";
    m_d: "kg", 90.0, "passenger + seat d (rear right)";
    i_phi: "kg m^2", 460.0, "roll moment of inertia of the sprung mass";
    i_theta: "kg m^2", 2160.0, "pitch moment of inertia of the sprung mass";
    m_uf: "kg", 59.0, "front unsprung mass (each wheel)";
    m_ur: "kg", 59.0, "rear unsprung mass (each wheel)";
    k_sf: "N/m", 35000.0, "front suspension stiffness coefficient";
    k_sr: "N/m", 38000.0, "rear suspension stiffness coefficient";
    k_a: "N/m", 10000.0, "seat a stiffness";
    k_b: "N/m", 10000.0, "seat b stiffness";
    k_c: "N/m", 10000.0, "seat c stiffness";
    k_d: "N/m", 10000.0, "seat d stiffness";
    n_sf: "-", 1.5, "front suspension spring exponent";
    n_sr: "-", 1.5, "rear suspension spring exponent";
    c_suf: "N s/m", 1000.0, "front damping in rebound (tension, extension rate >= 0)";
    c_sdf: "N s/m", 720.0, "front damping in compression";
    c_sur: "N s/m", 1000.0, "rear damping in rebound (tension, extension rate >= 0)";
    c_sdr: "N s/m", 720.0, "rear damping in compression";
    c_a: "N s/m", 150.0, "seat a damping";
    c_b: "N s/m", 150.0, "seat b damping";
    c_c: "N s/m", 150.0, "seat c damping";
    c_d: "N s/m", 150.0, "seat d damping";
    k_usf: "N/m", 190000.0, "front tyre stiffness coefficient";
    k_usr: "N/m", 190000.0, "rear tyre stiffness coefficient";
    c_usf: "N s/m", 10.0, "front tyre damping";
    c_usr: "N s/m", 10.0, "rear tyre damping";
    n_usf: "-", 1.25, "front tyre spring exponent";
    n_usr: "-", 1.25, "rear tyre spring exponent";
    a: "m", 1.4, "distance from the centre of gravity to the front axle";
    b: "m", 1.7, "distance from the centre of gravity to the rear axle";
    s: "m", 3.0, "track: lateral distance between left and right wheels";
    e: "m", 0.35, "front seats ahead of the centre of gravity";
    h: "m", 0.40, "rear seats behind the centre of gravity";
    f: "m", 0.37, "lateral offset of the seats from the centre line";
    g: "m/s^2", 9.81, "gravitational acceleration";
    amp: "m", 0.06, "road amplitude A";
    freq: "Hz", 3.2, "road forcing frequency";
    phase_lr: "deg", 9.0, "phase delay between left and right tyres";
    phase_fr: "deg", 35.0, "phase delay between front and rear tyres";
}

const POSITIVE: &[&str] = &[
    "m_s", "m_a", "m_b", "m_c", "m_d", "i_phi", "i_theta", "m_uf", "m_ur", "k_sf", "k_sr", "k_a",
    "k_b", "k_c", "k_d", "k_usf", "k_usr", "a", "b", "s", "g", "freq",
];
const NON_NEGATIVE: &[&str] = &[
    "c_suf", "c_sdf", "c_sur", "c_sdr", "c_a", "c_b", "c_c", "c_d", "c_usf", "c_usr", "e", "h",
    "f", "amp",
];
const EXPONENTS: &[&str] = &["n_sf", "n_sr", "n_usf", "n_usr"];

impl Params {
    /// Check every rule: all values finite; masses, inertias, stiffnesses, lengths, `g` and
    /// `freq` positive, and `1 / freq` (the forcing period, s) finite; dampings, seat
    /// offsets and `amp` non-negative; exponents >= 1; seats inside the wheelbase (`e < a`,
    /// `h < b`) and the track (`f < s/2`).
    pub fn validate(&self) -> Result<(), ParamError> {
        for info in Self::INFO {
            let value = self.get(info.name).expect("listed parameter");
            if !value.is_finite() {
                return Err(ParamError::Invalid {
                    name: info.name,
                    value,
                    rule: "must be a finite number",
                });
            }
        }
        let check = |names: &[&'static str], ok: fn(f64) -> bool, rule: &'static str| {
            for &name in names {
                let value = self.get(name).expect("listed parameter");
                if !ok(value) {
                    return Err(ParamError::Invalid { name, value, rule });
                }
            }
            Ok(())
        };
        check(POSITIVE, |v| v > 0.0, "must be positive")?;
        check(NON_NEGATIVE, |v| v >= 0.0, "must not be negative")?;
        check(EXPONENTS, |v| v >= 1.0, "exponent must be at least 1")?;
        check(
            &["freq"],
            |v| (1.0 / v).is_finite(),
            "must be at least 5.6e-309 Hz, for a finite forcing period 1/freq",
        )?;
        let inside = |name, value: f64, limit: f64, rule| {
            if value < limit {
                Ok(())
            } else {
                Err(ParamError::Invalid { name, value, rule })
            }
        };
        inside(
            "e",
            self.e,
            self.a,
            "front seats must lie behind the front axle (e < a)",
        )?;
        inside(
            "h",
            self.h,
            self.b,
            "rear seats must lie ahead of the rear axle (h < b)",
        )?;
        inside(
            "f",
            self.f,
            0.5 * self.s,
            "seats must lie inside the track (f < s/2)",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_listed_once() {
        let p = Params::default();
        p.validate().unwrap();
        let mut names: Vec<_> = Params::INFO.iter().map(|i| i.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Params::INFO.len());
        for info in Params::INFO {
            assert_eq!(p.get(info.name).unwrap().to_bits(), info.default.to_bits());
        }
    }

    #[test]
    fn set_and_get_by_name() {
        let mut p = Params::default();
        p.set("k_b", 25000.0).unwrap();
        assert!((p.k_b - 25000.0).abs() < 1e-12);
        assert!(matches!(p.set("k_x", 1.0), Err(ParamError::Unknown { .. })));
    }

    #[test]
    fn validation_names_the_parameter() {
        let p = Params {
            m_s: -1.0,
            ..Params::default()
        };
        let err = p.validate().unwrap_err().to_string();
        assert!(err.contains("m_s") && err.contains("positive"), "{err}");
        let p = Params {
            k_b: f64::NAN,
            ..Params::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("k_b"));
        // A positive frequency whose period 1/freq overflows: 5e-324 is the least positive
        // float, 5.5e-309 lies just under 1 / f64::MAX.
        for freq in [5e-324, 5.5e-309] {
            let p = Params {
                freq,
                ..Params::default()
            };
            let err = p.validate().unwrap_err().to_string();
            assert!(err.contains("freq") && err.contains("period"), "{err}");
        }
        let p = Params {
            freq: 5.6e-309,
            ..Params::default()
        };
        p.validate().unwrap();
        let p = Params {
            n_sf: 0.5,
            ..Params::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("n_sf"));
        let p = Params {
            e: 2.0,
            ..Params::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("e < a"));
        let p = Params {
            f: 1.6,
            ..Params::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("track"));
    }

    #[test]
    fn toml_rejects_unknown_keys_and_fills_defaults() {
        let p: Params = toml::from_str("k_b = 25000.0\nphase_fr = 66.0\n").unwrap();
        assert!((p.k_b - 25000.0).abs() < 1e-12 && (p.m_s - 1500.0).abs() < 1e-12);
        let err = toml::from_str::<Params>("k_bb = 1.0\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("k_bb"), "{err}");
    }
}

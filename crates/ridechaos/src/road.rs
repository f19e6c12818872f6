//! Road and tyre options: from `--road`/`--road-csv`/`--speed`/`--road-seed`/`--coherence`/
//! `--duration`/`--tyre-contact` and the `[road]` table to a validated road.

use std::path::PathBuf;

use anyhow::Result;
use ridechaos_models::vehicle::{
    AnyRoad, Event, EventShape, MeasuredProfile, Params, Profile, RandomProfile, RandomProfileSpec,
    SineRoad, TrackRoad, Tracks, TyreContact,
};
use serde::Deserialize;
use serde_json::{json, Value};

use crate::bad_input;

/// Road and tyre options of every command that simulates (`None`: the default or the
/// `[road]` table's value).
#[derive(Debug, Clone, Default)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct RoadOptions {
    /// Road (repeatable; the parts add up): `sine` (the paper's phased sinusoid, the
    /// default, set by amp, freq, phase_lr, phase_fr), `iso8608:C` (ISO 8608 class A-H) or
    /// `iso8608:gd=256e-6,w=2` (Gd(n0) in m^3 at n0 = 0.1 cycle/m, waviness),
    /// `bump:height=0.08,length=0.5,at=20[,track=both|left|right][,shape=cosine|half-sine]`,
    /// `pothole:depth=0.05,length=0.4,at=20[,track=...]`, `step:height=0.03,at=20[,length=0.1]`
    /// (heights and lengths in m, `at` = distance in m where the front wheels meet it).
    #[cfg_attr(feature = "clap", arg(long = "road", value_name = "SPEC"))]
    pub road: Vec<String>,
    /// Measured profile added to the road: CSV with columns distance,left,right (m).
    #[cfg_attr(feature = "clap", arg(long, value_name = "FILE"))]
    pub road_csv: Option<PathBuf>,
    /// Vehicle speed over roads along the distance (m/s) [default: 20].
    #[cfg_attr(
        feature = "clap",
        arg(long, value_name = "M/S", allow_negative_numbers = true)
    )]
    pub speed: Option<f64>,
    /// Seed of the ISO 8608 profile's phases and frequencies [default: 1].
    #[cfg_attr(feature = "clap", arg(long, value_name = "N"))]
    pub road_seed: Option<u64>,
    /// Left-right coherence factor c in [0, 1] of the ISO 8608 profile: right = c left +
    /// sqrt(1 - c^2) independent [default: 0, independent tracks].
    #[cfg_attr(
        feature = "clap",
        arg(long, value_name = "C", allow_negative_numbers = true)
    )]
    pub coherence: Option<f64>,
    /// Seconds recorded on a road along the distance (replaces --periods there; --transient
    /// and --steps-per-period then count seconds too) [default: 20].
    #[cfg_attr(feature = "clap", arg(long, value_name = "S"))]
    pub duration: Option<u64>,
    /// Tyre contact law: `bilateral` (the paper's: the tyre can pull) or `unilateral` (lift-off:
    /// no force in tension) [default: bilateral]. The vehicle's analyses report it in `--json`
    /// as `tyre_contact`, with `contact`: per wheel fl, fr, rl, rr over the kept window,
    /// `airborne_fraction`, `flights`, `longest_flight_s` (s) and `tension_fraction` (share
    /// of the time the law pulls the wheel down). Under `unilateral` the verdict sweeps'
    /// `points.csv` and `map.csv` add `airborne_fraction_fl..rr` and `longest_flight_s_fl..rr`.
    #[cfg_attr(feature = "clap", arg(long, value_name = "LAW"))]
    pub tyre_contact: Option<String>,
}

/// The `[road]` table of a configuration file.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadTable {
    profile: Option<ProfileList>,
    csv: Option<PathBuf>,
    speed: Option<f64>,
    seed: Option<u64>,
    coherence: Option<f64>,
    duration: Option<u64>,
}

/// One spec string or a list of them.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum ProfileList {
    One(String),
    Many(Vec<String>),
}

pub use crate::defaults::TRACK_STEPS_PER_SECOND;
use crate::defaults::{
    ROAD_DURATION_S as DEFAULT_DURATION, ROAD_SEED as DEFAULT_SEED, ROAD_SPEED as DEFAULT_SPEED,
};

/// One part of a road.
#[derive(Debug, Clone, PartialEq)]
enum Part {
    Random { gd_n0: f64, waviness: f64 },
    Event(Event),
}

/// The validated road description (built into a road once the run length is known).
#[derive(Debug, Clone)]
pub struct RoadSetup {
    /// Spec strings as given (empty: the paper's sinusoid).
    specs: Vec<String>,
    parts: Vec<Part>,
    csv: Option<(PathBuf, MeasuredProfile)>,
    /// Speed (m/s).
    pub speed: f64,
    seed: u64,
    coherence: f64,
    /// Recorded seconds given by the user.
    pub duration: Option<u64>,
    /// Tyre contact law.
    pub tyre_contact: TyreContact,
}

impl RoadSetup {
    /// Merge the flags over the `[road]` table and validate them.
    pub fn new(args: &RoadOptions, table: &RoadTable, contact: Option<&str>) -> Result<RoadSetup> {
        let specs: Vec<String> = if !args.road.is_empty() {
            args.road.clone()
        } else {
            match &table.profile {
                Some(ProfileList::One(s)) => vec![s.clone()],
                Some(ProfileList::Many(list)) => list.clone(),
                None => Vec::new(),
            }
        };
        let mut parts = Vec::new();
        let mut sine = false;
        for spec in &specs {
            match parse_part(spec)? {
                Some(part) => parts.push(part),
                None => sine = true,
            }
        }
        if parts
            .iter()
            .filter(|p| matches!(p, Part::Random { .. }))
            .count()
            > 1
        {
            return Err(bad_input("--road: give at most one iso8608 profile"));
        }
        let csv_path = args.road_csv.clone().or(table.csv.clone());
        let csv = match csv_path {
            Some(path) => {
                let text = std::fs::read_to_string(&path).map_err(|e| {
                    bad_input(format!("cannot read --road-csv {}: {e}", path.display()))
                })?;
                let profile = MeasuredProfile::from_csv(&text)
                    .map_err(|e| bad_input(format!("--road-csv {}: {e}", path.display())))?;
                Some((path, profile))
            }
            None => None,
        };
        let along = !parts.is_empty() || csv.is_some();
        if sine && along {
            return Err(bad_input(
                "--road sine cannot be combined with roads along the distance",
            ));
        }
        let speed = args.speed.or(table.speed);
        let seed = args.road_seed.or(table.seed);
        let coherence = args.coherence.or(table.coherence);
        let duration = args.duration.or(table.duration);
        if !along {
            for (given, name) in [
                (speed.is_some(), "--speed"),
                (seed.is_some(), "--road-seed"),
                (coherence.is_some(), "--coherence"),
                (duration.is_some(), "--duration"),
            ] {
                if given {
                    return Err(bad_input(format!(
                        "{name} applies to roads along the distance (--road iso8608:C, bump:..., --road-csv); the paper's sinusoid is set by amp, freq, phase_lr, phase_fr and runs for --periods"
                    )));
                }
            }
        }
        let speed = speed.unwrap_or(DEFAULT_SPEED);
        if !(speed.is_finite() && speed > 0.0) {
            return Err(bad_input(format!(
                "--speed {speed}: must be a positive number of m/s"
            )));
        }
        let coherence = coherence.unwrap_or(0.0);
        if !(0.0..=1.0).contains(&coherence) {
            return Err(bad_input(format!(
                "--coherence {coherence}: must lie in [0, 1]"
            )));
        }
        if duration == Some(0) {
            return Err(bad_input("--duration must be at least 1 s"));
        }
        let law = args.tyre_contact.as_deref().or(contact);
        let tyre_contact = match law {
            None => TyreContact::Bilateral,
            Some(text) => TyreContact::parse(text).ok_or_else(|| {
                bad_input(format!(
                    "tyre contact `{text}`: use `bilateral` or `unilateral`"
                ))
            })?,
        };
        Ok(RoadSetup {
            specs,
            parts,
            csv,
            speed,
            seed: seed.unwrap_or(DEFAULT_SEED),
            coherence,
            duration,
            tyre_contact,
        })
    }

    /// Whether the road runs along the distance (not periodic, time in seconds).
    pub fn is_along_distance(&self) -> bool {
        !self.parts.is_empty() || self.csv.is_some()
    }

    /// Recorded seconds on a road along the distance.
    pub fn duration_or_default(&self, periods: Option<u64>) -> u64 {
        self.duration.or(periods).unwrap_or(DEFAULT_DURATION)
    }

    /// The road for `params`, for a run of `seconds` s in all; every event must lie within
    /// the distance the front wheels travel.
    pub fn build(&self, params: &Params, seconds: f64) -> Result<AnyRoad> {
        if !self.is_along_distance() {
            return Ok(AnyRoad::Sine(SineRoad::new(
                params.amp,
                params.freq,
                params.phase_lr,
                params.phase_fr,
            )));
        }
        let travel = self.speed * seconds;
        let mut profile = Profile::default();
        for part in &self.parts {
            match part {
                Part::Random { gd_n0, waviness } => {
                    let spec = RandomProfileSpec {
                        gd_n0: *gd_n0,
                        waviness: *waviness,
                        seed: self.seed,
                        coherence: self.coherence,
                    };
                    profile.random = Some(RandomProfile::new(spec, travel + 1.0));
                }
                Part::Event(event) => {
                    if event.end() > travel {
                        return Err(bad_input(format!(
                            "--road: the event from {} m to {} m does not fit in the run: the front wheels travel {travel} m ({seconds} s at {} m/s); lengthen --duration, raise --speed or move the event",
                            event.start,
                            event.end(),
                            self.speed
                        )));
                    }
                    profile.events.push(*event);
                }
            }
        }
        if let Some((_, measured)) = &self.csv {
            profile.measured = Some(measured.clone());
        }
        Ok(AnyRoad::Track(TrackRoad::new(
            profile,
            self.speed,
            params.a + params.b,
        )))
    }

    /// Names a sweep may step besides the parameters: `speed` (m/s) on roads along the
    /// distance, and `road_gd` (Gd(n0) of the ISO 8608 profile, m^3) when there is one.
    pub fn sweepable(&self) -> Vec<&'static str> {
        let mut names = Vec::new();
        if self.is_along_distance() {
            names.push("speed");
        }
        if self.parts.iter().any(|p| matches!(p, Part::Random { .. })) {
            names.push("road_gd");
        }
        names
    }

    /// As [`RoadSetup::build`] with `speed` and `road_gd` taken from `swept` when there.
    pub fn build_swept(
        &self,
        params: &Params,
        swept: &[(String, f64)],
        seconds: f64,
    ) -> std::result::Result<AnyRoad, String> {
        let mut road = self.clone();
        for (name, value) in swept {
            match name.as_str() {
                "speed" if *value > 0.0 && value.is_finite() => road.speed = *value,
                "road_gd" if *value > 0.0 && value.is_finite() => {
                    for part in &mut road.parts {
                        if let Part::Random { gd_n0, .. } = part {
                            *gd_n0 = *value;
                        }
                    }
                }
                _ => return Err(format!("{name} = {value}: not a valid swept value")),
            }
        }
        road.build(params, seconds).map_err(|e| e.to_string())
    }

    /// The road options for manifests.
    pub fn json(&self) -> Value {
        if !self.is_along_distance() {
            return json!({"profile": ["sine"], "tyre_contact": self.tyre_contact});
        }
        json!({
            "profile": self.specs,
            "csv": self.csv.as_ref().map(|(p, _)| p.display().to_string()),
            "speed_m_s": self.speed,
            "seed": self.seed,
            "coherence": self.coherence,
            "tyre_contact": self.tyre_contact,
        })
    }
}

/// Parse one `--road` spec; `None` for `sine`.
fn parse_part(spec: &str) -> Result<Option<Part>> {
    let (kind, rest) = spec.split_once(':').unwrap_or((spec, ""));
    let kind = kind.trim();
    if kind == "sine" && rest.is_empty() {
        return Ok(None);
    }
    let fail = |why: String| bad_input(format!("--road {spec}: {why}"));
    if kind == "iso8608" {
        let rest = rest.trim();
        if rest.len() == 1 {
            let letter = rest.chars().next().expect("one character");
            let class = RandomProfileSpec::class(letter, 0, 0.0)
                .ok_or_else(|| fail(format!("unknown ISO 8608 class `{letter}`: use A to H")))?;
            return Ok(Some(Part::Random {
                gd_n0: class.gd_n0,
                waviness: class.waviness,
            }));
        }
        let fields = key_values(rest).map_err(&fail)?;
        let mut gd = None;
        let mut waviness = 2.0;
        for (key, value) in fields {
            match key.as_str() {
                "gd" => gd = Some(value),
                "w" => waviness = value,
                _ => {
                    return Err(fail(format!(
                        "unknown key `{key}`: use gd and w, or a class A-H"
                    )))
                }
            }
        }
        let gd = gd.ok_or_else(|| {
            fail("give a class A-H or gd=VALUE (Gd(n0) in m^3, e.g. gd=256e-6)".into())
        })?;
        if !(gd.is_finite() && gd > 0.0) {
            return Err(fail(format!("gd = {gd}: must be positive")));
        }
        if !(waviness.is_finite() && waviness > 0.0 && waviness < 5.0) {
            return Err(fail(format!("w = {waviness}: must lie in (0, 5)")));
        }
        return Ok(Some(Part::Random {
            gd_n0: gd,
            waviness,
        }));
    }
    let (shape, sign, height_key, default_length) = match kind {
        "bump" => (EventShape::Cosine, 1.0, "height", None),
        "pothole" => (EventShape::Cosine, -1.0, "depth", None),
        "step" => (EventShape::Step, 1.0, "height", Some(0.1)),
        other => {
            return Err(fail(format!(
                "unknown road `{other}`: use sine, iso8608, bump, pothole or step"
            )))
        }
    };
    let mut height = None;
    let mut length = default_length;
    let mut start = None;
    let mut tracks = Tracks::Both;
    let mut shape = shape;
    for item in rest.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (key, value) = item
            .split_once('=')
            .ok_or_else(|| fail(format!("`{item}`: expected KEY=VALUE")))?;
        match (key.trim(), value.trim()) {
            ("track", "both") => tracks = Tracks::Both,
            ("track", "left") => tracks = Tracks::Left,
            ("track", "right") => tracks = Tracks::Right,
            ("track", other) => {
                return Err(fail(format!("track `{other}`: use both, left or right")))
            }
            ("shape", "cosine") if kind != "step" => shape = EventShape::Cosine,
            ("shape", "half-sine") if kind != "step" => shape = EventShape::HalfSine,
            ("shape", other) => {
                return Err(fail(format!(
                    "shape `{other}`: use cosine or half-sine (bumps and potholes)"
                )))
            }
            (key, value) => {
                let number: f64 = value
                    .parse()
                    .map_err(|_| fail(format!("`{key}={value}`: not a number")))?;
                if !number.is_finite() {
                    return Err(fail(format!("`{key}={value}`: not a finite number")));
                }
                match key {
                    k if k == height_key => height = Some(number),
                    "length" => length = Some(number),
                    "at" => start = Some(number),
                    _ => {
                        return Err(fail(format!(
                            "unknown key `{key}`: use {height_key}, length, at, track{}",
                            if kind == "step" { "" } else { ", shape" }
                        )))
                    }
                }
            }
        }
    }
    let height = height.ok_or_else(|| fail(format!("give {height_key}=METRES")))?;
    let length = length.ok_or_else(|| fail("give length=METRES".into()))?;
    let start = start.ok_or_else(|| fail("give at=METRES (distance of the event)".into()))?;
    if kind == "pothole" && height < 0.0 {
        return Err(fail(
            "depth is positive (the pothole goes down by it)".into(),
        ));
    }
    if length <= 0.0 {
        return Err(fail(format!("length = {length}: must be positive")));
    }
    if start < 0.0 {
        return Err(fail(format!("at = {start}: must not be negative")));
    }
    Ok(Some(Part::Event(Event {
        shape,
        height: sign * height,
        length,
        start,
        tracks,
    })))
}

/// `key=value` pairs of numbers separated by commas.
fn key_values(text: &str) -> std::result::Result<Vec<(String, f64)>, String> {
    text.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|item| {
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| format!("`{item}`: expected KEY=VALUE"))?;
            let number: f64 = v
                .trim()
                .parse()
                .map_err(|_| format!("`{item}`: not a number"))?;
            Ok((k.trim().to_string(), number))
        })
        .collect()
}

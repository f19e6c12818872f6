//! The paper's figures 2-19 as data: what each one studies, at which parameters and
//! resolution, and what the paper claims about it.
//!
//! Every entry is run by the one driver ([`super::driver`]); adding a figure means adding a
//! row here, never a program. The claims are those listed in `docs/analyses.md`; a claim marked
//! *derived* follows from a listed claim (for instance, a case whose `phase_fr` lies in one
//! of the paper's irregular bands should be irregular) and says so in its text.

/// Parameter values set on top of Table 1 (and of `--set`), as `(name, value)`.
pub type Overrides = &'static [(&'static str, f64)];

/// One of the paper's figures.
#[derive(Debug, Clone, Copy)]
pub struct Study {
    /// Figure number in the paper.
    pub number: u32,
    /// Short title.
    pub title: &'static str,
    /// What the paper's figure shows.
    pub paper: &'static str,
    /// The computation behind it.
    pub kind: Kind,
    /// What the paper claims about it.
    pub claims: &'static [Claim],
}

/// The computation behind a figure.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    /// Poincare samples of `coords` against a parameter, state continued from point to point.
    Bifurcation(Bifurcation),
    /// Amplitude against forcing frequency, up and down, state continued.
    FrequencyResponse(Response),
    /// Poincare maps of `coords` for several model sizes.
    Sections {
        /// Coordinates shown (each against its velocity).
        coords: &'static [&'static str],
        /// Occupied seats of each model, in the paper's order (0 = 7 DOF ... 4 = 11 DOF).
        models: &'static [usize],
        /// Parameters of the case.
        overrides: Overrides,
        /// Kept periods at the paper's resolution and in `--quick`.
        periods: (u64, u64),
    },
    /// Time series, phase portrait, spectrum and Poincare map of each coordinate.
    FourPanel {
        /// Coordinates, one figure each.
        coords: &'static [&'static str],
        /// Parameters of the case.
        overrides: Overrides,
    },
    /// The running estimate of the maximal Lyapunov exponent.
    Lyapunov {
        /// Observable of the accompanying classification.
        coord: &'static str,
        /// Parameters of the case.
        overrides: Overrides,
        /// Measured periods at the paper's resolution and in `--quick`.
        periods: (u64, u64),
    },
    /// Autocorrelation functions of `coords`.
    Autocorrelation {
        /// Coordinates.
        coords: &'static [&'static str],
        /// Parameters of the case.
        overrides: Overrides,
        /// Largest lag, in forcing periods.
        max_lag_periods: u64,
    },
    /// Heave, pitch and roll of the body for several cases.
    Modes {
        /// The cases: a label and its parameters.
        cases: &'static [(&'static str, Overrides)],
    },
}

/// A bifurcation study.
#[derive(Debug, Clone, Copy)]
pub struct Bifurcation {
    /// The parameter stepped.
    pub param: &'static str,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Step at the paper's resolution.
    pub step: f64,
    /// Step in `--quick`.
    pub quick_step: f64,
    /// Coordinates sampled.
    pub coords: &'static [&'static str],
    /// Occupied seats in the paper's order (0 = 7 DOF, 4 = 11 DOF).
    pub seats: usize,
    /// Parameters fixed besides Table 1.
    pub overrides: Overrides,
}

/// A frequency-response study.
#[derive(Debug, Clone, Copy)]
pub struct Response {
    /// Lowest frequency (Hz).
    pub from: f64,
    /// Highest frequency (Hz).
    pub to: f64,
    /// Step at the paper's resolution (Hz).
    pub step: f64,
    /// Step in `--quick` (Hz).
    pub quick_step: f64,
    /// Coordinates whose amplitude is recorded.
    pub coords: &'static [&'static str],
    /// Periods discarded and kept at each frequency (the state is continued, so a short
    /// transient suffices); the kept window must hold at least 32 periods for the period
    /// detection. The transient is the cap of a settled one (as `frequency-response`
    /// settles it), and a settled frequency keeps, as there, 2 periods: its amplitude and
    /// the period-1 test over three section points.
    pub window: (u64, u64),
    /// Largest integration step (s), so that the fast wheel modes stay resolved at low
    /// forcing frequencies.
    pub max_step: f64,
    /// Least transient in seconds (more periods at high frequencies).
    pub min_transient_s: f64,
    /// Section points agree when within this fraction of the largest amplitude.
    pub period_tolerance: f64,
    /// Relative amplitude change between neighbouring frequencies that counts as a jump.
    pub jump_relative: f64,
    /// Absolute floor of a jump (m).
    pub jump_absolute: f64,
}

/// What the paper expects of a single case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Expect {
    /// Chaotic: positive maximal exponent.
    Chaotic,
    /// Irregular: quasi-periodic or chaotic.
    Irregular,
    /// Periodic with period 1.
    Period1,
}

impl Expect {
    /// How the expectation reads in the report.
    pub fn name(self) -> &'static str {
        match self {
            Expect::Chaotic => "chaotic",
            Expect::Irregular => "irregular (quasi-periodic or chaotic)",
            Expect::Period1 => "periodic with period 1",
        }
    }
}

/// A claim of the paper, in a form the results can be checked against.
#[derive(Debug, Clone, Copy)]
pub enum Claim {
    /// Irregular motion exactly in `bands` (inclusive, parameter units) of the swept range,
    /// period-1 elsewhere.
    IrregularBands {
        /// The bands.
        bands: &'static [(f64, f64)],
        /// The claim in words.
        text: &'static str,
    },
    /// The motion at one value of the swept parameter.
    MotionAt {
        /// The parameter value.
        value: f64,
        /// The expected motion.
        expect: Expect,
        /// The claim in words.
        text: &'static str,
    },
    /// Jumps of the up-sweep amplitude of `coords` near each of `at_hz`.
    Jumps {
        /// Coordinates concerned.
        coords: &'static [&'static str],
        /// Claimed jump frequencies (Hz).
        at_hz: &'static [f64],
        /// How far (Hz) a found jump may lie from a claimed one.
        tolerance_hz: f64,
        /// The claim in words.
        text: &'static str,
    },
    /// The motion of case `case` (index into the study's cases or models).
    Motion {
        /// The case.
        case: usize,
        /// The expected motion.
        expect: Expect,
        /// The claim in words.
        text: &'static str,
    },
    /// A positive maximal Lyapunov exponent.
    PositiveExponent {
        /// The claim in words.
        text: &'static str,
    },
    /// The autocorrelation decays to zero.
    Decays {
        /// The claim in words.
        text: &'static str,
    },
}

const NONE: Overrides = &[];
const PHASE_FR_58: Overrides = &[("phase_fr", 58.0)];
const PHASE_FR_66: Overrides = &[("phase_fr", 66.0)];
const STIFF_SEAT_AND_SUSPENSION: Overrides = &[("k_b", 25000.0), ("k_sf", 50000.0)];

const FIG6_BANDS: &str = "irregular motion for phase_fr in 0-25, 28-86 and 310-360 deg, \
                          period-1 elsewhere (the paper, Figure 6)";
const DEFAULT_CHAOTIC: &str = "the default case (phase_lr = 9, phase_fr = 35 deg) is chaotic \
                               (the paper)";

/// The paper's figures 2-19.
pub const STUDIES: &[Study] = &[
    Study {
        number: 2,
        title: "7-DOF model: bifurcation diagrams against phase_fr",
        paper: "Bifurcation diagrams of zs and zu_fl of the 7-DOF model (no passengers) \
                against phase_fr 0-360 deg, phase_lr = 9 deg.",
        kind: Kind::Bifurcation(Bifurcation {
            param: "phase_fr",
            from: 0.0,
            to: 360.0,
            step: 1.0,
            quick_step: 15.0,
            coords: &["z_s", "zu_fl"],
            seats: 0,
            overrides: NONE,
        }),
        claims: &[],
    },
    Study {
        number: 3,
        title: "7-DOF model: Poincare maps at phase_fr = 58 deg",
        paper: "Poincare maps of zs and zu_fl of the 7-DOF model at phase_fr = 58 deg.",
        kind: Kind::Sections {
            coords: &["z_s", "zu_fl"],
            models: &[0],
            overrides: PHASE_FR_58,
            periods: (1000, 200),
        },
        claims: &[],
    },
    Study {
        number: 4,
        title: "Poincare maps at phase_fr = 58 deg for the 7- to 11-DOF models",
        paper: "Poincare maps of zs and zu_fl at phase_fr = 58 deg for the 7, 8, 9, 10 and \
                11-DOF models (seats added in the order b, a, c, d).",
        kind: Kind::Sections {
            coords: &["z_s", "zu_fl"],
            models: &[0, 1, 2, 3, 4],
            overrides: PHASE_FR_58,
            periods: (1000, 200),
        },
        claims: &[Claim::Motion {
            case: 4,
            expect: Expect::Irregular,
            text: "derived: phase_fr = 58 deg lies in the paper's irregular band 28-86 deg of \
                   the 11-DOF model (Figure 6)",
        }],
    },
    Study {
        number: 5,
        title: "Frequency response",
        paper: "Amplitude (max |z|) of z_b, z_c, zs and zu_fl against the forcing frequency, \
                slowly increased from 0.01 to 10 Hz in steps of 0.001 Hz, state continued.",
        kind: Kind::FrequencyResponse(Response {
            from: 0.01,
            to: 10.0,
            step: 0.001,
            quick_step: 0.1,
            coords: &["z_b", "z_c", "z_s", "zu_fl"],
            window: (20, 40),
            max_step: 1.0 / 280.0,
            min_transient_s: 5.0,
            period_tolerance: 1e-3,
            jump_relative: 0.05,
            jump_absolute: 1e-3,
        }),
        claims: &[
            Claim::Jumps {
                coords: &["z_b", "z_c"],
                at_hz: &[1.4, 3.1, 4.0],
                tolerance_hz: 0.1,
                text: "for the seats, a large jump at 1.4 Hz, a slight one at 3.1 Hz and a \
                       smaller one at 4 Hz (the paper)",
            },
            Claim::Jumps {
                coords: &["z_s", "zu_fl"],
                at_hz: &[3.1, 4.0],
                tolerance_hz: 0.1,
                text: "for zs and zu_fl, a large jump at 3.1 Hz and a smaller one at 4 Hz \
                       (the paper)",
            },
        ],
    },
    Study {
        number: 6,
        title: "Bifurcation diagrams against phase_fr",
        paper: "Bifurcation diagrams of z_b, z_c, zs and zu_fl of the 11-DOF model against \
                phase_fr 0-360 deg, phase_lr = 9 deg.",
        kind: Kind::Bifurcation(Bifurcation {
            param: "phase_fr",
            from: 0.0,
            to: 360.0,
            step: 1.0,
            quick_step: 15.0,
            coords: &["z_b", "z_c", "z_s", "zu_fl"],
            seats: 4,
            overrides: NONE,
        }),
        claims: &[Claim::IrregularBands {
            bands: &[(0.0, 25.0), (28.0, 86.0), (310.0, 360.0)],
            text: FIG6_BANDS,
        }],
    },
    Study {
        number: 7,
        title: "Bifurcation diagrams against phase_fr, zoom 40-80 deg",
        paper: "The diagrams of Figure 6 zoomed to phase_fr 40-80 deg.",
        kind: Kind::Bifurcation(Bifurcation {
            param: "phase_fr",
            from: 40.0,
            to: 80.0,
            step: 0.1,
            quick_step: 5.0,
            coords: &["z_b", "z_c", "z_s", "zu_fl"],
            seats: 4,
            overrides: NONE,
        }),
        claims: &[Claim::IrregularBands {
            bands: &[(40.0, 80.0)],
            text: "derived: the whole zoom 40-80 deg lies in the paper's irregular band \
                   28-86 deg (Figure 6)",
        }],
    },
    Study {
        number: 8,
        title: "Bifurcation diagrams against phase_lr",
        paper: "Bifurcation diagrams of z_b, z_c, zs and zu_fl against phase_lr 0-360 deg, \
                phase_fr = 35 deg.",
        kind: Kind::Bifurcation(Bifurcation {
            param: "phase_lr",
            from: 0.0,
            to: 360.0,
            step: 1.0,
            quick_step: 15.0,
            coords: &["z_b", "z_c", "z_s", "zu_fl"],
            seats: 4,
            overrides: NONE,
        }),
        claims: &[Claim::MotionAt {
            value: 9.0,
            expect: Expect::Chaotic,
            text: "derived: at phase_lr = 9 deg the sweep passes through the default case, \
                   which the paper calls chaotic",
        }],
    },
    Study {
        number: 9,
        title: "z_b at the default case",
        paper: "Time series, phase portrait, power spectrum and Poincare map of z_b at the \
                default case (phase_fr = 35 deg).",
        kind: Kind::FourPanel {
            coords: &["z_b"],
            overrides: NONE,
        },
        claims: &[Claim::Motion {
            case: 0,
            expect: Expect::Chaotic,
            text: DEFAULT_CHAOTIC,
        }],
    },
    Study {
        number: 10,
        title: "zs at the default case",
        paper: "Time series, phase portrait, power spectrum and Poincare map of zs at the \
                default case.",
        kind: Kind::FourPanel {
            coords: &["z_s"],
            overrides: NONE,
        },
        claims: &[Claim::Motion {
            case: 0,
            expect: Expect::Chaotic,
            text: DEFAULT_CHAOTIC,
        }],
    },
    Study {
        number: 11,
        title: "z_b at phase_fr = 66 deg",
        paper: "Time series, phase portrait, power spectrum and Poincare map of z_b at \
                phase_fr = 66 deg.",
        kind: Kind::FourPanel {
            coords: &["z_b"],
            overrides: PHASE_FR_66,
        },
        claims: &[Claim::Motion {
            case: 0,
            expect: Expect::Irregular,
            text: "derived: phase_fr = 66 deg lies in the paper's irregular band 28-86 deg \
                   (Figure 6)",
        }],
    },
    Study {
        number: 12,
        title: "zs at phase_fr = 66 deg",
        paper: "Time series, phase portrait, power spectrum and Poincare map of zs at \
                phase_fr = 66 deg.",
        kind: Kind::FourPanel {
            coords: &["z_s"],
            overrides: PHASE_FR_66,
        },
        claims: &[Claim::Motion {
            case: 0,
            expect: Expect::Irregular,
            text: "derived: phase_fr = 66 deg lies in the paper's irregular band 28-86 deg \
                   (Figure 6)",
        }],
    },
    Study {
        number: 13,
        title: "Maximal Lyapunov exponent at the default case",
        paper: "Running estimate of the maximal Lyapunov exponent against time at the \
                default case (Wolf et al.'s algorithm).",
        kind: Kind::Lyapunov {
            coord: "z_s",
            overrides: NONE,
            periods: (2000, 200),
        },
        claims: &[Claim::PositiveExponent {
            text: "the default case has a positive maximal Lyapunov exponent (the paper)",
        }],
    },
    Study {
        number: 14,
        title: "Autocorrelation at the default case",
        paper: "Autocorrelation functions of z_b and zs at the default case.",
        kind: Kind::Autocorrelation {
            coords: &["z_b", "z_s"],
            overrides: NONE,
            max_lag_periods: 50,
        },
        claims: &[Claim::Decays {
            text: "the autocorrelation of the default case decays to zero (the paper)",
        }],
    },
    Study {
        number: 15,
        title: "Heave, pitch and roll at phase_fr = 35 and 27 deg",
        paper: "Time series of the body's heave, pitch and roll (the paper's \"nonlinear \
                normal modes\") at the default case and at phase_fr = 27 deg.",
        kind: Kind::Modes {
            cases: &[
                ("phase_fr = 35 deg", NONE),
                ("phase_fr = 27 deg", &[("phase_fr", 27.0)]),
            ],
        },
        claims: &[
            Claim::Motion {
                case: 0,
                expect: Expect::Chaotic,
                text: DEFAULT_CHAOTIC,
            },
            Claim::Motion {
                case: 1,
                expect: Expect::Period1,
                text: "derived: phase_fr = 27 deg lies in the gap 25-28 deg between the \
                       paper's irregular bands, where it reports period-1 motion (Figure 6)",
            },
        ],
    },
    Study {
        number: 16,
        title: "Bifurcation diagrams against the driver's seat stiffness k_b",
        paper: "Bifurcation diagrams of z_b and zs against k_b (Table 1: 10000 N/m).",
        kind: Kind::Bifurcation(Bifurcation {
            param: "k_b",
            from: 5000.0,
            to: 30000.0,
            step: 100.0,
            quick_step: 2500.0,
            coords: &["z_b", "z_s"],
            seats: 4,
            overrides: NONE,
        }),
        claims: &[Claim::MotionAt {
            value: 10000.0,
            expect: Expect::Chaotic,
            text: "derived: at the Table-1 value k_b = 10000 N/m the sweep passes through \
                   the default case, which the paper calls chaotic",
        }],
    },
    Study {
        number: 17,
        title: "Bifurcation diagrams against the driver's seat damping c_b",
        paper: "Bifurcation diagrams of z_b and zs against c_b (Table 1: 150 N s/m).",
        kind: Kind::Bifurcation(Bifurcation {
            param: "c_b",
            from: 0.0,
            to: 600.0,
            step: 2.0,
            quick_step: 50.0,
            coords: &["z_b", "z_s"],
            seats: 4,
            overrides: NONE,
        }),
        claims: &[Claim::MotionAt {
            value: 150.0,
            expect: Expect::Chaotic,
            text: "derived: at the Table-1 value c_b = 150 N s/m the sweep passes through \
                   the default case, which the paper calls chaotic",
        }],
    },
    Study {
        number: 18,
        title: "Bifurcation diagrams against the front suspension stiffness k_sf",
        paper: "Bifurcation diagrams of z_b and zs against k_sf (Table 1: 35000 N/m).",
        kind: Kind::Bifurcation(Bifurcation {
            param: "k_sf",
            from: 20000.0,
            to: 60000.0,
            step: 200.0,
            quick_step: 5000.0,
            coords: &["z_b", "z_s"],
            seats: 4,
            overrides: NONE,
        }),
        claims: &[Claim::MotionAt {
            value: 35000.0,
            expect: Expect::Chaotic,
            text: "derived: at the Table-1 value k_sf = 35000 N/m the sweep passes through \
                   the default case, which the paper calls chaotic",
        }],
    },
    Study {
        number: 19,
        title: "z_b and zs with k_b = 25000 N/m and k_sf = 50000 N/m",
        paper: "Phase portraits and power spectra of z_b and zs with the stiffer seat \
                (k_b = 25000 N/m) and front suspension (k_sf = 50000 N/m).",
        kind: Kind::FourPanel {
            coords: &["z_b", "z_s"],
            overrides: STIFF_SEAT_AND_SUSPENSION,
        },
        claims: &[],
    },
];

/// The study of figure `number`.
pub fn study(number: u32) -> Option<&'static Study> {
    STUDIES.iter().find(|s| s.number == number)
}

impl Kind {
    /// The kind's name in summaries.
    pub fn name(&self) -> &'static str {
        match self {
            Kind::Bifurcation(_) => "bifurcation",
            Kind::FrequencyResponse(_) => "frequency-response",
            Kind::Sections { .. } => "sections",
            Kind::FourPanel { .. } => "four-panel",
            Kind::Lyapunov { .. } => "lyapunov",
            Kind::Autocorrelation { .. } => "autocorrelation",
            Kind::Modes { .. } => "modes",
        }
    }

    /// A rough relative cost, to start the longest studies first.
    pub fn cost(&self, quick: bool) -> f64 {
        match self {
            Kind::Bifurcation(b) => {
                let step = if quick { b.quick_step } else { b.step };
                ((b.to - b.from) / step + 1.0) * (1.0 + 0.15 * b.seats as f64)
            }
            Kind::FrequencyResponse(r) => {
                let step = if quick { r.quick_step } else { r.step };
                2.0 * (r.to - r.from) / step
            }
            _ => 5.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_figure_from_2_to_19_once() {
        let numbers: Vec<u32> = STUDIES.iter().map(|s| s.number).collect();
        assert_eq!(numbers, (2..=19).collect::<Vec<_>>());
    }

    #[test]
    fn overrides_and_sweeps_name_parameters() {
        let p = ridechaos_models::vehicle::Params::default();
        for s in STUDIES {
            let overrides: Vec<&(&str, f64)> = match &s.kind {
                Kind::Bifurcation(b) => {
                    assert!(p.get(b.param).is_ok(), "figure {}", s.number);
                    b.overrides.iter().collect()
                }
                Kind::Sections { overrides, .. }
                | Kind::FourPanel { overrides, .. }
                | Kind::Lyapunov { overrides, .. }
                | Kind::Autocorrelation { overrides, .. } => overrides.iter().collect(),
                Kind::Modes { cases } => cases.iter().flat_map(|c| c.1.iter()).collect(),
                Kind::FrequencyResponse(_) => Vec::new(),
            };
            for (name, _) in overrides {
                assert!(p.get(name).is_ok(), "figure {}: {name}", s.number);
            }
        }
    }
}

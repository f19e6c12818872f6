//! Road inputs under the four tyres.

/// Road height and its rate under each tyre, in the order front-left, front-right,
/// rear-left, rear-right.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelInputs {
    /// Road heights (m).
    pub height: [f64; 4],
    /// Time derivatives of the heights (m/s).
    pub rate: [f64; 4],
}

/// A road profile as seen by the four tyres over time. New profiles (random roads, bumps)
/// implement this trait; the vehicle model does not change.
pub trait Road: Sync {
    /// Inputs at time `t` (s).
    fn inputs(&self, t: f64) -> WheelInputs;
    /// Period of the excitation (s), if it is periodic.
    fn period(&self) -> Option<f64>;
}

/// The paper's sinusoidal road with two phase delays (Eqs. 9-12):
/// `r_fr = A sin(wt)`, `r_fl = A sin(wt + phase_lr)`, `r_rr = A sin(wt + phase_fr)`,
/// `r_rl = A sin(wt + phase_lr + phase_fr)`, with `w = 2 pi freq`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineRoad {
    amp: f64,
    freq: f64,
    /// `(sin, cos)` of the phase of each wheel (fl, fr, rl, rr).
    phase: [(f64, f64); 4],
}

impl SineRoad {
    /// Amplitude `amp` (m), frequency `freq` (Hz), delays in degrees.
    pub fn new(amp: f64, freq: f64, phase_lr_deg: f64, phase_fr_deg: f64) -> Self {
        let lr = phase_lr_deg.to_radians();
        let fr = phase_fr_deg.to_radians();
        let phases = [lr, 0.0, lr + fr, fr];
        SineRoad {
            amp,
            freq,
            phase: phases.map(f64::sin_cos),
        }
    }

    /// Forcing frequency (Hz).
    pub fn freq(&self) -> f64 {
        self.freq
    }
}

impl Road for SineRoad {
    #[inline(always)]
    fn inputs(&self, t: f64) -> WheelInputs {
        // The phase is reduced in cycles first, so long runs keep full precision.
        let (s, c) = super::trig::sin_cos_cycles(self.freq * t);
        let w = std::f64::consts::TAU * self.freq;
        let mut out = WheelInputs {
            height: [0.0; 4],
            rate: [0.0; 4],
        };
        for (i, &(sp, cp)) in self.phase.iter().enumerate() {
            out.height[i] = self.amp * (s * cp + c * sp);
            out.rate[i] = self.amp * w * (c * cp - s * sp);
        }
        out
    }

    fn period(&self) -> Option<f64> {
        Some(1.0 / self.freq)
    }
}

/// The inputs of a periodic road at equally spaced times of its period, computed once: with
/// a fixed step that divides the period, every stage of every step lands on one of them, so
/// the trigonometry leaves the hot path. Times off the grid are not in the table.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadTable {
    /// Table entries per second (`stages / period`).
    rate: f64,
    /// `2^64 / stages` rounded up, modulo 2^64 (for the remainder in [`Self::index`]).
    magic: u64,
    /// Inputs at `t = k period / stages`, `k = 0..stages`.
    inputs: Vec<WheelInputs>,
}

impl RoadTable {
    /// The inputs of `road` at `stages` equally spaced times of its period; `None` for a
    /// road that is not periodic (or no stages, or 2^32 stages or more).
    pub fn new<R: Road + ?Sized>(road: &R, stages: usize) -> Option<RoadTable> {
        let period = road.period()?;
        if stages == 0 || stages as u64 >= 1 << 32 || !(period.is_finite() && period > 0.0) {
            return None;
        }
        let inputs = (0..stages)
            .map(|k| road.inputs(k as f64 * period / stages as f64))
            .collect();
        Some(RoadTable {
            rate: stages as f64 / period,
            magic: (u64::MAX / stages as u64).wrapping_add(1),
            inputs,
        })
    }

    /// The tabulated inputs at `t` (s) when `t` lies on the table's time grid (to a
    /// millionth of its spacing), `None` otherwise.
    #[inline(always)]
    pub fn inputs(&self, t: f64) -> Option<&WheelInputs> {
        self.index(t).map(|k| &self.inputs[k])
    }

    /// The entry holding time `t` (s), when `t` lies on the time grid.
    ///
    /// Every stage of the integration waits for this index before it reads the road, so the
    /// float work stops at one rounding: the stage number comes out of the rounded double's
    /// bits and the remainder is an integer multiply (Lemire's), not a chain of roundings.
    #[inline(always)]
    pub fn index(&self, t: f64) -> Option<usize> {
        let u = t * self.rate;
        // Nearest integer by adding and removing 1.5 * 2^52 (no library call); |u| < 2^51.
        const SHIFT: f64 = 6_755_399_441_055_744.0;
        let shifted = u + SHIFT;
        // Off the grid, out of range or NaN (every comparison with NaN is false).
        let on_grid = (u - (shifted - SHIFT)).abs() <= 1e-6 && u.abs() < 2f64.powi(51);
        if !on_grid {
            return None;
        }
        // Between 2^52 and 2^53 the doubles are the integers, one apart, so the stage number
        // is the distance of the bit patterns.
        let stage = shifted.to_bits() as i64 - SHIFT.to_bits() as i64;
        let len = self.inputs.len() as u64;
        let entry = if (0..1 << 32).contains(&stage) {
            // `stage mod len` for a stage and a length below 2^32: the fraction
            // `stage / len` in 64 bits (`magic = 2^64 / len`, rounded up), times `len`.
            let fraction = self.magic.wrapping_mul(stage as u64);
            ((fraction as u128 * len as u128) >> 64) as u64
        } else {
            stage.rem_euclid(len as i64) as u64
        };
        Some(entry as usize)
    }

    /// Every entry, in time order.
    pub fn entries(&self) -> &[WheelInputs] {
        &self.inputs
    }

    /// Whether `other` has the same time grid.
    pub fn same_grid(&self, other: &RoadTable) -> bool {
        self.rate.to_bits() == other.rate.to_bits() && self.inputs.len() == other.inputs.len()
    }
}

/// A flat road (for tests) that calls itself periodic with the given period (s), or
/// aperiodic.
#[cfg(test)]
pub(crate) struct FlatRoad(pub Option<f64>);

#[cfg(test)]
impl Road for FlatRoad {
    fn inputs(&self, _t: f64) -> WheelInputs {
        WheelInputs {
            height: [0.0; 4],
            rate: [0.0; 4],
        }
    }
    fn period(&self) -> Option<f64> {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_index_is_the_stage_number_modulo_the_table_length() {
        // Against the integer remainder, for table lengths whose reciprocal rounds up or
        // down, stages either side of every multiple, negative times, stages either side of
        // 2^32 and the largest stage numbers the grid accepts (beyond 2^51, none).
        for stages in [1usize, 2, 3, 7, 200, 400, 999, 1 << 20] {
            let table = RoadTable::new(&SineRoad::new(0.05, 2.5, 9.0, 35.0), stages).unwrap();
            let len = stages as i64;
            let mut ks: Vec<i64> = vec![0, 1, -1, (1 << 51) - 1, -(1 << 51) + 1];
            // Multiples either side of 2^32, where the remainder leaves the integer multiply
            // for the division.
            let around_2_32 = [(1i64 << 32) / len, (1i64 << 32) / len + 1];
            for m in [1i64, 2, 1_000, 123_456_789, (1 << 51) / len - 1]
                .into_iter()
                .chain(around_2_32)
            {
                for d in [-1, 0, 1] {
                    ks.push(m * len + d);
                    ks.push(-(m * len + d));
                }
            }
            let mut checked = 0;
            for &k in &ks {
                let t = k as f64 / table.rate;
                // Only times that land back on their stage (the grid's own test).
                if (t * table.rate).to_bits() != (k as f64).to_bits() {
                    continue;
                }
                let expect = (k.abs() < 1 << 51).then(|| k.rem_euclid(len) as usize);
                assert_eq!(table.index(t), expect, "stage {k} of {stages}");
                checked += 1;
            }
            assert!(
                checked > ks.len() / 2,
                "{checked} of {} stages checked",
                ks.len()
            );
        }
    }

    #[test]
    fn table_holds_the_direct_values_and_only_on_its_grid() {
        let road = SineRoad::new(0.05, 2.5, 9.0, 35.0);
        let table = RoadTable::new(&road, 400).unwrap();
        let dt = 0.4 / 400.0;
        for &k in &[0u64, 1, 199, 399, 400, 12_345, 4_000_001] {
            let t = k as f64 * dt;
            let tab = table.inputs(t).expect("on the grid");
            let direct = road.inputs((k % 400) as f64 * 0.4 / 400.0);
            assert_eq!(tab, &direct, "stage {k}");
            // Direct evaluation far from t = 0 carries the rounding of the phase freq * t
            // (up to 1e4 cycles here, an ulp of 2e-12 cycles: 1e-12 of amp * 2 pi).
            let far = road.inputs(t);
            for i in 0..4 {
                assert!((tab.height[i] - far.height[i]).abs() < 2e-12);
                assert!((tab.rate[i] - far.rate[i]).abs() < 2e-11);
            }
        }
        assert!(table.inputs(0.3 * dt).is_none());
        assert!(table.inputs(1e6 + 0.5 * dt).is_none());
        assert!(table.inputs(f64::NAN).is_none());
        // Beyond 2^51 stages (where every double is a whole stage) and at infinity: off.
        assert!(table.inputs(2f64.powi(52) * dt).is_none());
        assert!(table.inputs(f64::INFINITY).is_none());
        assert!(table.inputs(f64::NEG_INFINITY).is_none());
        assert!(RoadTable::new(&FlatRoad(None), 400).is_none());
    }

    #[test]
    fn matches_the_direct_formulas() {
        let road = SineRoad::new(0.06, 3.2, 9.0, 35.0);
        let w = std::f64::consts::TAU * 3.2;
        for &t in &[0.0, 0.0137, 1.234, 250.77] {
            let r = road.inputs(t);
            let lr = 9f64.to_radians();
            let fr = 35f64.to_radians();
            let expect = [
                0.06 * (w * t + lr).sin(),
                0.06 * (w * t).sin(),
                0.06 * (w * t + lr + fr).sin(),
                0.06 * (w * t + fr).sin(),
            ];
            let rate = [
                0.06 * w * (w * t + lr).cos(),
                0.06 * w * (w * t).cos(),
                0.06 * w * (w * t + lr + fr).cos(),
                0.06 * w * (w * t + fr).cos(),
            ];
            for i in 0..4 {
                assert!((r.height[i] - expect[i]).abs() < 1e-12, "height {i} at {t}");
                assert!((r.rate[i] - rate[i]).abs() < 1e-10, "rate {i} at {t}");
            }
        }
    }
}

//! Several vehicles advanced in lock-step, one per SIMD lane: the ordinary integrators on a
//! [`Bundle`] of states, with the right-hand side of `equations.rs` evaluated on
//! [`Pack`]s. Each lane computes exactly what the vehicle computes alone (same operations,
//! same order), so the results do not depend on the lane width or on the instruction set.

use ridechaos_core::integrate::Integrator;
use ridechaos_core::lanes::{Bundle, Lane, Pack};
use ridechaos_core::simulation::{simulate_from, simulate_lanes, time_scale, Trajectory, Window};
use ridechaos_core::{IntegrationError, System};

use super::equations::Coefficients;
use super::model::{FullVehicle, VehicleState, STATE_LEN};
use super::road::{Road, RoadTable};

/// How many vehicles share one evaluation of the right-hand side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LaneWidth {
    /// One vehicle at a time.
    One,
    /// Four lanes.
    Four,
    /// Eight lanes.
    Eight,
}

impl LaneWidth {
    /// The width sweeps use: four lanes. Measured on a 2-core AVX-512 Xeon, eight lanes
    /// (AVX-512) were no faster than four (AVX2), and one vehicle at a time was slowest.
    pub fn native() -> LaneWidth {
        LaneWidth::Four
    }

    /// Lanes per evaluation.
    pub fn lanes(self) -> usize {
        match self {
            LaneWidth::One => 1,
            LaneWidth::Four => 4,
            LaneWidth::Eight => 8,
        }
    }
}

/// The vector instructions the right-hand side is compiled for, chosen at run time. The
/// operations are exactly rounded, so every choice gives the same bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Isa {
    Baseline,
    Avx2,
    Avx512,
}

impl Isa {
    fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Isa::Avx2;
            }
        }
        Isa::Baseline
    }
}

/// `L` vehicles sharing seats, spring laws and forcing period, as one system on a
/// [`Bundle`] of their states.
pub struct VehicleEnsemble<'a, R: Road, const L: usize> {
    vehicles: Vec<&'a FullVehicle<R>>,
    coefficients: Coefficients<Pack<L>>,
    /// The vehicles' road tables side by side (heights then rates), when every vehicle has
    /// one on the same time grid.
    road_table: Option<(&'a RoadTable, Vec<[[Pack<L>; 4]; 2]>)>,
    period: Option<f64>,
    dim: usize,
    isa: Isa,
}

impl<'a, R: Road, const L: usize> VehicleEnsemble<'a, R, L> {
    /// The ensemble of `vehicles` (1 to `L`; the remaining lanes repeat the last one), or
    /// `None` when they cannot share lanes: different seats, spring laws or forcing periods.
    pub fn new(vehicles: &[&'a FullVehicle<R>]) -> Option<Self> {
        let first = vehicles.first()?;
        let period = first.forcing_period();
        let shares = |v: &&FullVehicle<R>| {
            v.coefficients().lanes_with(first.coefficients())
                && v.forcing_period().map(f64::to_bits) == period.map(f64::to_bits)
        };
        if vehicles.len() > L || !vehicles.iter().all(shares) {
            return None;
        }
        let coefficients: Vec<&Coefficients<f64>> =
            vehicles.iter().map(|v| v.coefficients()).collect();
        let last = vehicles[vehicles.len() - 1];
        let vehicles: Vec<&FullVehicle<R>> =
            (0..L).map(|k| *vehicles.get(k).unwrap_or(&last)).collect();
        let tables: Option<Vec<&RoadTable>> = vehicles.iter().map(|v| v.road_table()).collect();
        let road_table = tables
            .filter(|t| t.iter().all(|x| x.same_grid(t[0])))
            .map(|tables| {
                let entries = (0..tables[0].entries().len())
                    .map(|i| {
                        let lane = |k: usize| &tables[k].entries()[i];
                        [
                            std::array::from_fn(|j| Pack::from_lanes(|k| lane(k).height[j])),
                            std::array::from_fn(|j| Pack::from_lanes(|k| lane(k).rate[j])),
                        ]
                    })
                    .collect();
                (tables[0], entries)
            });
        Some(VehicleEnsemble {
            vehicles,
            coefficients: Coefficients::pack(&coefficients),
            road_table,
            period,
            dim: first.dim(),
            // 512-bit registers only for 8 lanes; 4 lanes fit 256-bit ones.
            isa: match Isa::detect() {
                Isa::Avx512 if L < 8 => Isa::Avx2,
                isa => isa,
            },
        })
    }

    #[inline(always)]
    fn evaluate(
        &self,
        height: &[Pack<L>; 4],
        rate: &[Pack<L>; 4],
        y: &[Pack<L>; STATE_LEN],
        out: &mut [Pack<L>; STATE_LEN],
    ) {
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: the instruction set was detected on this processor.
            match self.isa {
                Isa::Avx512 => unsafe {
                    return derivative_avx512(&self.coefficients, height, rate, y, out);
                },
                Isa::Avx2 => unsafe {
                    return derivative_avx2(&self.coefficients, height, rate, y, out);
                },
                Isa::Baseline => {}
            }
        }
        self.coefficients.derivative_into(height, rate, y, out)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline(never)]
unsafe fn derivative_avx512<const L: usize>(
    c: &Coefficients<Pack<L>>,
    height: &[Pack<L>; 4],
    rate: &[Pack<L>; 4],
    y: &[Pack<L>; STATE_LEN],
    out: &mut [Pack<L>; STATE_LEN],
) {
    c.derivative_into(height, rate, y, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn derivative_avx2<const L: usize>(
    c: &Coefficients<Pack<L>>,
    height: &[Pack<L>; 4],
    rate: &[Pack<L>; 4],
    y: &[Pack<L>; STATE_LEN],
    out: &mut [Pack<L>; STATE_LEN],
) {
    c.derivative_into(height, rate, y, out)
}

impl<R: Road, const L: usize> System for VehicleEnsemble<'_, R, L> {
    type State = Bundle<STATE_LEN, L>;

    #[inline]
    fn rhs(&self, t: f64, y: &Self::State) -> Self::State {
        let mut out = Bundle([Pack::splat(0.0); STATE_LEN]);
        self.rhs_into(t, y, &mut out);
        out
    }

    #[inline]
    fn rhs_into(&self, t: f64, y: &Self::State, out: &mut Self::State) {
        let tabulated = self
            .road_table
            .as_ref()
            .and_then(|(grid, entries)| grid.index(t).map(|i| &entries[i]));
        if let Some([height, rate]) = tabulated {
            return self.evaluate(height, rate, &y.0, &mut out.0);
        }
        let mut height = [Pack::splat(0.0); 4];
        let mut rate = [Pack::splat(0.0); 4];
        for (k, vehicle) in self.vehicles.iter().enumerate() {
            let road = vehicle.road_inputs(t);
            for (lanes, value) in height.iter_mut().zip(road.height) {
                lanes.0[k] = value;
            }
            for (lanes, value) in rate.iter_mut().zip(road.rate) {
                lanes.0[k] = value;
            }
        }
        self.evaluate(&height, &rate, &y.0, &mut out.0)
    }

    fn dim(&self) -> usize {
        self.dim
    }

    fn forcing_period(&self) -> Option<f64> {
        self.period
    }
}

/// Simulate every vehicle from its start over `window`, as [`simulate_from`] from `t = 0`
/// would one by one, `width` at a time in lanes where consecutive vehicles can share them
/// (same seats, spring laws and forcing period). The results are the same bytes for every
/// width.
pub fn simulate_vehicles<R: Road>(
    vehicles: &[FullVehicle<R>],
    integrator: &Integrator,
    starts: &[VehicleState],
    window: &Window,
    width: LaneWidth,
) -> Vec<Result<Trajectory<VehicleState>, IntegrationError>> {
    let mut results = Vec::with_capacity(vehicles.len());
    let mut next = 0;
    while next < vehicles.len() {
        let mut end = next + 1;
        let lanes = width.lanes();
        while end < vehicles.len() && end - next < lanes {
            let (a, b) = (&vehicles[next], &vehicles[end]);
            let same_period = time_scale(a).to_bits() == time_scale(b).to_bits();
            if !(same_period && a.coefficients().lanes_with(b.coefficients())) {
                break;
            }
            end += 1;
        }
        let group: Vec<&FullVehicle<R>> = vehicles[next..end].iter().collect();
        let starts = &starts[next..end];
        match width {
            LaneWidth::Eight if group.len() > 1 => {
                results.extend(in_lanes::<R, 8>(&group, integrator, starts, window))
            }
            LaneWidth::Four | LaneWidth::Eight if group.len() > 1 => {
                results.extend(in_lanes::<R, 4>(&group, integrator, starts, window))
            }
            _ => results.extend(
                group
                    .iter()
                    .zip(starts)
                    .map(|(v, y0)| simulate_from(*v, integrator, 0.0, *y0, window)),
            ),
        }
        next = end;
    }
    results
}

fn in_lanes<R: Road, const L: usize>(
    group: &[&FullVehicle<R>],
    integrator: &Integrator,
    starts: &[VehicleState],
    window: &Window,
) -> Vec<Result<Trajectory<VehicleState>, IntegrationError>> {
    let ensemble = VehicleEnsemble::<R, L>::new(group).expect("vehicles that share lanes");
    let y0 = Bundle::from_lanes(starts);
    ensemble.simulate(integrator, y0, window, group.len())
}

impl<R: Road, const L: usize> VehicleEnsemble<'_, R, L> {
    /// [`simulate_lanes`] from `t = 0`, its loop (stages, bounds, observers) compiled for
    /// AVX2 where the processor has it.
    fn simulate(
        &self,
        integrator: &Integrator,
        y0: Bundle<STATE_LEN, L>,
        window: &Window,
        lanes: usize,
    ) -> Vec<Result<Trajectory<VehicleState>, IntegrationError>> {
        #[cfg(target_arch = "x86_64")]
        if matches!(self.isa, Isa::Avx2 | Isa::Avx512) {
            // SAFETY: the instruction set was detected on this processor.
            return unsafe { simulate_lanes_avx2(self, integrator, y0, window, lanes) };
        }
        simulate_lanes(self, integrator, 0.0, y0, window, lanes)
    }
}

/// [`simulate_lanes`] compiled for AVX2: the integration loop, the stepper and the observers
/// are `#[inline(always)]` so that they are compiled into this copy; the right-hand side stays
/// a call (`derivative_avx2` or `derivative_avx512`), whose inlined copies would multiply.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn simulate_lanes_avx2<R: Road, const L: usize>(
    ensemble: &VehicleEnsemble<'_, R, L>,
    integrator: &Integrator,
    y0: Bundle<STATE_LEN, L>,
    window: &Window,
    lanes: usize,
) -> Vec<Result<Trajectory<VehicleState>, IntegrationError>> {
    simulate_lanes(ensemble, integrator, 0.0, y0, window, lanes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::{Params, Seats, Vehicle};

    /// The baseline and the detected instruction sets give the same bytes, lane by lane, for
    /// four and eight lanes (on a processor without AVX2 both are the baseline).
    #[test]
    fn every_instruction_set_gives_the_same_bytes() {
        let vehicles: Vec<Vehicle> = (0..8)
            .map(|i| {
                let params = Params {
                    phase_fr: 45.0 * i as f64,
                    ..Params::default()
                };
                let mut v = Vehicle::new(&params, Seats::all()).unwrap();
                v.tabulate_road(64);
                v
            })
            .collect();
        let integrator = Integrator::Rk4 {
            steps_per_period: 64,
        };
        let window = Window {
            transient_periods: 3,
            kept_periods: 4,
            samples_per_period: 4,
            max_step: f64::INFINITY,
        };
        let group: Vec<&Vehicle> = vehicles.iter().collect();
        let starts = vec![[0.0; STATE_LEN]; 8];
        let bits = |runs: Vec<Result<Trajectory<VehicleState>, IntegrationError>>| {
            runs.into_iter()
                .flat_map(|r| {
                    let t = r.unwrap();
                    let mut all: Vec<u64> =
                        t.states.iter().flatten().map(|x| x.to_bits()).collect();
                    all.extend(t.section.iter().flatten().map(|x| x.to_bits()));
                    all.extend(
                        [t.min_state, t.max_state]
                            .iter()
                            .flatten()
                            .map(|x| x.to_bits()),
                    );
                    all
                })
                .collect::<Vec<u64>>()
        };
        fn run<const L: usize>(
            group: &[&Vehicle],
            isa: Option<Isa>,
            integrator: &Integrator,
            starts: &[VehicleState],
            window: &Window,
        ) -> Vec<Result<Trajectory<VehicleState>, IntegrationError>> {
            let mut ensemble = VehicleEnsemble::<_, L>::new(group).unwrap();
            if let Some(isa) = isa {
                ensemble.isa = isa;
            }
            let y0 = Bundle::from_lanes(starts);
            ensemble.simulate(integrator, y0, window, group.len())
        }
        // Four lanes in two batches, then eight in one.
        let four = |isa| -> Vec<u64> {
            group
                .chunks(4)
                .flat_map(|g| bits(run::<4>(g, isa, &integrator, &starts[..4], &window)))
                .collect()
        };
        let eight = |isa| bits(run::<8>(&group, isa, &integrator, &starts, &window));
        let (baseline4, detected4) = (four(Some(Isa::Baseline)), four(None));
        let (baseline8, detected8) = (eight(Some(Isa::Baseline)), eight(None));
        assert!(baseline4.len() > 8 * 2 * 22);
        assert!(baseline4 == detected4, "four lanes");
        assert!(baseline8 == detected8, "eight lanes");
        assert!(baseline4 == baseline8, "four and eight lanes");
    }
}

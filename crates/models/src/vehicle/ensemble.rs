//! Several vehicles advanced in lock-step, one per SIMD lane: the ordinary integrators on a
//! [`Bundle`] of states, with the right-hand side of `equations.rs` evaluated on
//! [`Pack`]s. Each lane computes exactly what the vehicle computes alone (same operations,
//! same order), so the results do not depend on the lane width or on the instruction set.

use std::borrow::Borrow;

use ridechaos_core::analysis::lyapunov::{
    max_exponent_from, max_exponents_in_lanes, LyapunovExponents, LyapunovSettings,
};
use ridechaos_core::integrate::Integrator;
use ridechaos_core::lanes::{Bundle, Lane, Pack, TangentLanes};
use ridechaos_core::simulation::{simulate_from, simulate_lanes, Trajectory, Window};
use ridechaos_core::{IntegrationError, State, System};

use super::equations::Coefficients;
use super::isa::{Isa, Kernels, TangentKernels};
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
    /// The width sweeps simulate their points at: eight lanes where AVX-512 is used
    /// ([`ridechaos_core::isa::avx512`]: AMD processors that have it), else four. Measured
    /// (121 points x 500 periods, 2 threads): on a 2-core AMD EPYC with AVX-512 (Zen 5),
    /// eight lanes took 0.28 s against 0.39 s for four; on a 2-core AVX-512 Xeon eight were
    /// no faster than four; on an AVX2 AMD EPYC (Zen 3), eight lanes (two 256-bit halves)
    /// took as long as four.
    pub fn for_trajectories() -> LaneWidth {
        if ridechaos_core::isa::avx512() {
            LaneWidth::Eight
        } else {
            LaneWidth::Four
        }
    }

    /// The width maximal exponents are computed at: four lanes (the tangent path uses
    /// 256-bit registers at most; on the AVX-512 AMD EPYC above, 16 exponents of 1000
    /// periods took 0.38 s in fours and 0.44 s in eights).
    pub fn for_exponents() -> LaneWidth {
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
        if vehicles.len() > L || !vehicles.iter().all(|v| share_lanes(first, v)) {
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
            isa: Isa::detect(),
        })
    }

    /// `then(heights, rates)` of the road under every lane's tyres at `t` (s): from the
    /// lanes' road tables on their grid, else from each vehicle's road.
    #[inline(always)]
    fn with_road_inputs(&self, t: f64, then: impl FnOnce(&[Pack<L>; 4], &[Pack<L>; 4])) {
        let tabulated = self
            .road_table
            .as_ref()
            .and_then(|(grid, entries)| grid.index(t).map(|i| &entries[i]));
        if let Some([height, rate]) = tabulated {
            return then(height, rate);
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
        then(&height, &rate)
    }
}

impl<R: Road, const L: usize> System for VehicleEnsemble<'_, R, L>
where
    Pack<L>: Kernels,
{
    type State = Bundle<STATE_LEN, L>;

    #[inline]
    fn rhs(&self, t: f64, y: &Self::State) -> Self::State {
        let mut out = Bundle([Pack::splat(0.0); STATE_LEN]);
        self.rhs_into(t, y, &mut out);
        out
    }

    #[inline(always)]
    fn rhs_into(&self, t: f64, y: &Self::State, out: &mut Self::State) {
        self.with_road_inputs(t, |height, rate| {
            self.isa
                .derivative_into(&self.coefficients, height, rate, &y.0, &mut out.0)
        })
    }

    fn dim(&self) -> usize {
        self.dim
    }

    fn forcing_period(&self) -> Option<f64> {
        self.period
    }
}

/// The variational system of an ensemble: lane by lane, the vehicle's state and one tangent
/// vector carried by its linearised flow, as [`Variational`](ridechaos_core::Variational)
/// carries one for a vehicle alone (the same bits).
struct TangentEnsemble<'e, 'a, R: Road, const L: usize>(&'e VehicleEnsemble<'a, R, L>);

impl<R: Road, const L: usize> System for TangentEnsemble<'_, '_, R, L>
where
    Pack<L>: TangentKernels,
{
    type State = TangentLanes<STATE_LEN, L>;

    #[inline]
    fn rhs(&self, t: f64, y: &Self::State) -> Self::State {
        let mut out = TangentLanes::zero();
        self.rhs_into(t, y, &mut out);
        out
    }

    #[inline]
    fn rhs_into(&self, t: f64, y: &Self::State, out: &mut Self::State) {
        let ensemble = self.0;
        let [f_out, jv_out] = &mut out.0;
        ensemble.with_road_inputs(t, |height, rate| {
            let c = &ensemble.coefficients;
            ensemble
                .isa
                .tangent_into(c, height, rate, &y.0[0], &y.0[1], f_out, jv_out)
        })
    }

    fn dim(&self) -> usize {
        2 * self.0.dim
    }

    fn forcing_period(&self) -> Option<f64> {
        self.0.period
    }
}

/// The maximal exponent of every vehicle, each measured from its state `starts[k]` at `t1`
/// (a multiple of its forcing period) as [`max_exponent_from`] measures it alone, `width` at
/// a time in SIMD lanes where consecutive vehicles can share them (same seats, spring laws
/// and forcing period) and the integrator has a fixed step. The results are the same bits
/// for every width.
pub fn max_exponents<R: Road>(
    vehicles: &[&FullVehicle<R>],
    t1: f64,
    starts: &[VehicleState],
    settings: &LyapunovSettings,
    width: LaneWidth,
) -> Vec<Result<LyapunovExponents, IntegrationError>> {
    let mut results = Vec::with_capacity(vehicles.len());
    let mut next = 0;
    while next < vehicles.len() {
        let end = next + lane_group_len(&vehicles[next..], width.lanes());
        let (group, starts) = (&vehicles[next..end], &starts[next..end]);
        let in_lanes = match width {
            LaneWidth::Eight if group.len() > 1 => {
                exponents_in_lanes::<R, 8>(group, t1, starts, settings)
            }
            LaneWidth::Four | LaneWidth::Eight if group.len() > 1 => {
                exponents_in_lanes::<R, 4>(group, t1, starts, settings)
            }
            _ => None,
        };
        match in_lanes {
            Some(lanes) => results.extend(lanes),
            None => results.extend(
                group
                    .iter()
                    .zip(starts)
                    .map(|(v, y)| max_exponent_from(*v, t1, *y, settings)),
            ),
        }
        next = end;
    }
    results
}

/// How many vehicles from the first of `vehicles` (at most `lanes`) can share lanes: the
/// same forcing period, seats and spring laws.
fn lane_group_len<R: Road, V: Borrow<FullVehicle<R>>>(vehicles: &[V], lanes: usize) -> usize {
    let first = vehicles[0].borrow();
    let mut end = 1;
    while end < vehicles.len() && end < lanes && share_lanes(first, vehicles[end].borrow()) {
        end += 1;
    }
    end
}

/// Whether `a` and `b` can share lanes: the same forcing period, to the bit, or none for
/// both (hence the same time scale and step), the same seats and spring laws. What
/// [`VehicleEnsemble::new`] requires, so that every group [`lane_group_len`] forms has an
/// ensemble.
pub(super) fn share_lanes<R: Road>(a: &FullVehicle<R>, b: &FullVehicle<R>) -> bool {
    a.forcing_period().map(f64::to_bits) == b.forcing_period().map(f64::to_bits)
        && a.coefficients().lanes_with(b.coefficients())
}

fn exponents_in_lanes<R: Road, const L: usize>(
    group: &[&FullVehicle<R>],
    t1: f64,
    starts: &[VehicleState],
    settings: &LyapunovSettings,
) -> Option<Vec<Result<LyapunovExponents, IntegrationError>>>
where
    Pack<L>: TangentKernels,
{
    let ensemble = VehicleEnsemble::<R, L>::new(group)?;
    let dim = ensemble.dim;
    max_exponents_in_lanes(&TangentEnsemble(&ensemble), dim, t1, starts, settings)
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
        let end = next + lane_group_len(&vehicles[next..], width.lanes());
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
) -> Vec<Result<Trajectory<VehicleState>, IntegrationError>>
where
    Pack<L>: Kernels,
{
    let ensemble = VehicleEnsemble::<R, L>::new(group).expect("vehicles that share lanes");
    let y0 = Bundle::from_lanes(starts);
    simulate_lanes(&ensemble, integrator, 0.0, y0, window, group.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::road::FlatRoad;
    use crate::vehicle::{Params, Seats};

    /// An aperiodic road and a road of period 1 s have the same time scale (1 s) but not
    /// the same forcing period: they do not share lanes, so a sweep over both integrates
    /// them apart (before, the sweep grouped them and found no ensemble for the group).
    #[test]
    fn roads_with_the_same_time_scale_but_not_the_same_period_do_not_share_lanes() {
        let vehicle = |period| {
            FullVehicle::with_road(
                &Params::default(),
                Seats::parse("a").unwrap(),
                FlatRoad(period),
                true,
            )
            .unwrap()
        };
        let vehicles = [vehicle(None), vehicle(Some(1.0)), vehicle(None)];
        assert!(!share_lanes(&vehicles[0], &vehicles[1]));
        assert!(share_lanes(&vehicles[0], &vehicles[2]));
        assert!(VehicleEnsemble::<_, 4>::new(&[&vehicles[0], &vehicles[1]]).is_none());
        assert!(VehicleEnsemble::<_, 4>::new(&[&vehicles[0], &vehicles[2]]).is_some());
        assert_eq!(lane_group_len(&vehicles, 4), 1);

        let integrator = Integrator::Rk4 {
            steps_per_period: 50,
        };
        let mut start = [0.0; STATE_LEN];
        start[vehicles[0].dim() / 2 + 1] = 0.1;
        let starts = [start; 3];
        let window = Window {
            transient_periods: 1,
            kept_periods: 2,
            samples_per_period: 5,
            max_step: f64::INFINITY,
        };
        let in_lanes = simulate_vehicles(&vehicles, &integrator, &starts, &window, LaneWidth::Four);
        for ((v, y0), lane) in vehicles.iter().zip(&starts).zip(&in_lanes) {
            let alone = simulate_from(v, &integrator, 0.0, *y0, &window).unwrap();
            let lane = lane.as_ref().unwrap();
            let bits = |states: &[VehicleState]| -> Vec<u64> {
                states.iter().flatten().map(|x| x.to_bits()).collect()
            };
            assert_eq!(bits(&lane.states), bits(&alone.states));
            assert_eq!(bits(&lane.section), bits(&alone.section));
        }
    }
}

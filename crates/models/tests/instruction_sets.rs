//! The baseline instruction set, AVX2 and the processor's widest give the same bytes: one vehicle
//! alone (fixed and adaptive steps, with the contact tally), vehicles in four and eight SIMD
//! lanes, and the maximal Lyapunov exponent by the tangent-linear model, alone and in lanes.
//! The choice is global: while the narrower runs go, the other tests of this program run on
//! the narrower instructions too, which changes none of their results (the claim checked
//! here).

use crate::common::bits;
use ridechaos_core::analysis::lyapunov::{max_exponent, LyapunovSettings};
use ridechaos_core::integrate::Integrator;
use ridechaos_core::isa::{set_widest, Widest};
use ridechaos_core::simulation::{simulate_from, simulate_from_observed, Window};
use ridechaos_models::vehicle::{
    max_exponents, simulate_vehicles, ContactTally, LaneWidth, Params, Seats, TyreContact, Vehicle,
    STATE_LEN,
};

/// Everything the runs below compute, with vehicles built under the current choice.
fn all_results() -> Vec<Vec<u64>> {
    let window = Window {
        transient_periods: 3,
        kept_periods: 4,
        samples_per_period: 8,
        max_step: f64::INFINITY,
    };
    let rk4 = Integrator::Rk4 {
        steps_per_period: 64,
    };
    let dop853 = Integrator::Dop853 {
        rtol: 1e-9,
        atol: 1e-12,
    };
    let mut results = Vec::new();
    for seats in [Seats::all(), Seats::parse("b").unwrap()] {
        // Phases around the circle, a rough road that lifts wheels, and one point that
        // diverges from its start.
        let mut vehicles = Vec::new();
        let mut starts = Vec::new();
        for i in 0..10 {
            let params = Params {
                phase_fr: 36.0 * i as f64,
                amp: if i == 3 { 0.2 } else { 0.05 },
                ..Params::default()
            };
            let mut vehicle = Vehicle::new(&params, seats)
                .unwrap()
                .with_tyre_contact(TyreContact::Unilateral);
            vehicle.tabulate_road(64);
            let mut start = [0.0; STATE_LEN];
            if i == 7 {
                start[seats.dof()] = 1e9;
            }
            vehicles.push(vehicle);
            starts.push(start);
        }
        for width in [LaneWidth::Four, LaneWidth::Eight] {
            let lanes = simulate_vehicles(&vehicles, &rk4, &starts, &window, width);
            results.extend(lanes.iter().map(bits));
        }
        // The tangent-linear model: the maximal exponent's running estimates (vehicles
        // with a tabulated road and the direct one).
        let settings = LyapunovSettings {
            integrator: rk4,
            transient_periods: 5,
            periods: 20,
            ..LyapunovSettings::default()
        };
        let direct = Vehicle::new(&Params::default(), seats).unwrap();
        for vehicle in [&vehicles[0], &direct] {
            let exponent = max_exponent(vehicle, [0.0; STATE_LEN], &settings).unwrap();
            results.push(
                exponent
                    .running
                    .iter()
                    .flatten()
                    .map(|x| x.to_bits())
                    .collect(),
            );
        }
        // The tangent dynamics in four and eight lanes (unilateral tyres, the diverging
        // point among them), from a state after a short run.
        let refs: Vec<&Vehicle> = vehicles.iter().collect();
        let t1 = 7.0 / Params::default().freq;
        let later: Vec<_> = simulate_vehicles(&vehicles, &rk4, &starts, &window, LaneWidth::One)
            .iter()
            .zip(&starts)
            .map(|(t, y0)| t.as_ref().map_or(*y0, |t| t.final_state))
            .collect();
        for width in [LaneWidth::Four, LaneWidth::Eight] {
            let lanes = max_exponents(&refs, t1, &later, &settings, width);
            results.extend(
                lanes
                    .iter()
                    .map(|e| format!("{e:?}").bytes().map(u64::from).collect()),
            );
        }
        for (vehicle, start) in vehicles.iter().zip(&starts).take(4) {
            results.push(bits(&simulate_from(vehicle, &dop853, 0.0, *start, &window)));
            let mut tally = ContactTally::new(vehicle);
            let alone = simulate_from_observed(vehicle, &rk4, 0.0, *start, &window, &mut tally);
            results.push(bits(&alone));
            let stats = tally.stats();
            results.push(
                stats
                    .iter()
                    .flat_map(|w| [w.airborne_fraction, w.tension_fraction, w.longest_flight_s])
                    .map(f64::to_bits)
                    .chain(stats.iter().map(|w| w.flights))
                    .collect(),
            );
        }
    }
    results
}

#[test]
fn every_instruction_set_gives_the_same_bytes() {
    // The baseline, AVX2 with four vehicles per lane group (Intel's choice), and the
    // processor's own choice (AVX-512 with eight on an AMD processor that has it).
    set_widest(Widest::Baseline);
    let baseline = all_results();
    set_widest(Widest::Avx2);
    let avx2 = all_results();
    set_widest(Widest::Auto);
    let widest = all_results();
    for other in [&avx2, &widest] {
        assert_eq!(baseline.len(), other.len());
        for (i, (b, w)) in baseline.iter().zip(other).enumerate() {
            assert!(b == w, "result {i} differs between instruction sets");
        }
    }
    // The runs are not trivial: one diverged lane per width and seat set, flights counted.
    let diverged = baseline
        .iter()
        .filter(|b| b.first() == Some(&u64::MAX))
        .count();
    assert_eq!(diverged, 2 * 2);
    // The tallies are the results of 16 values, their last four the flight counts.
    let flew = baseline
        .iter()
        .filter(|b| b.len() == 16 && b[12..].iter().any(|&n| n > 0))
        .count();
    assert!(flew > 0, "no wheel left the road");
}

//! Speed of the 11-DOF model: one right-hand side, one Jacobian-vector product, one RK4 step.
//!
//! Run with `cargo bench -p ridechaos-models --bench vehicle`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use ridechaos_core::analysis::lyapunov::{max_exponent, LyapunovSettings};
use ridechaos_core::integrate::Integrator;
use ridechaos_core::integrate::{Rk4, Stepper};
use ridechaos_core::lanes::Bundle;
use ridechaos_core::simulation::Window;
use ridechaos_core::{Linearized, System};
use ridechaos_models::vehicle::{
    simulate_vehicles, AnyRoad, FullVehicle, LaneWidth, Params, Profile, RandomProfile,
    RandomProfileSpec, Seats, TrackRoad, TyreContact, Vehicle, VehicleEnsemble, STATE_LEN,
};

fn moving_state(vehicle: &Vehicle) -> [f64; STATE_LEN] {
    let mut y = [0.0; STATE_LEN];
    for (i, v) in y.iter_mut().enumerate().take(2 * vehicle.dof()) {
        *v = 0.01 * ((i as f64) * 0.7).sin();
    }
    y
}

fn bench(c: &mut Criterion) {
    let params = Params::default();
    let vehicle = Vehicle::new(&params, Seats::all()).unwrap();
    let general = Vehicle::with_general_powers(&params, Seats::all()).unwrap();
    let y = moving_state(&vehicle);
    let v = moving_state(&vehicle);
    c.bench_function("rhs 11-DOF", |b| {
        b.iter(|| vehicle.rhs(black_box(0.123), black_box(&y)))
    });
    c.bench_function("rhs 11-DOF general powf", |b| {
        b.iter(|| general.rhs(black_box(0.123), black_box(&y)))
    });
    let unilateral = Vehicle::new(&params, Seats::all())
        .unwrap()
        .with_tyre_contact(TyreContact::Unilateral);
    c.bench_function("rhs 11-DOF unilateral tyres", |b| {
        b.iter(|| unilateral.rhs(black_box(0.123), black_box(&y)))
    });
    let profile = Profile {
        random: Some(RandomProfile::new(
            RandomProfileSpec::class('C', 1, 0.0).unwrap(),
            1300.0,
        )),
        ..Profile::default()
    };
    let road = AnyRoad::Track(TrackRoad::new(profile, 20.0, params.a + params.b));
    let on_road = FullVehicle::with_road(&params, Seats::all(), road, true).unwrap();
    c.bench_function("rhs 11-DOF ISO 8608 class C road at 20 m/s", |b| {
        b.iter(|| on_road.rhs(black_box(12.345), black_box(&y)))
    });
    c.bench_function("rhs + jvp 11-DOF (dual numbers)", |b| {
        b.iter(|| vehicle.jvp(black_box(0.123), black_box(&y), black_box(&v)))
    });
    let h = 1.0 / (params.freq * 200.0);
    let mut rk4 = Rk4::new(0.0, y, h);
    c.bench_function("rk4 step 11-DOF", |b| {
        b.iter(|| {
            rk4.step(black_box(&vehicle), f64::INFINITY).unwrap();
        })
    });
}

/// The maximal exponent of the 11-DOF model at the paper's default case: 300 transient and
/// 1000 measured periods, RK4 with 200 steps per period, renormalised every period.
fn bench_lyapunov(c: &mut Criterion) {
    let vehicle = Vehicle::new(&Params::default(), Seats::all()).unwrap();
    let settings = LyapunovSettings::default();
    let mut group = c.benchmark_group("lyapunov");
    group.sample_size(10);
    group.bench_function("max exponent 11-DOF 300+1000 periods", |b| {
        b.iter(|| max_exponent(&vehicle, [0.0; STATE_LEN], black_box(&settings)).unwrap())
    });
    group.finish();
}

/// One right-hand side per lane, and a 16-point phase sweep (20 + 30 periods, tabulated road)
/// one vehicle at a time and in lanes of 4 and 8.
fn bench_lanes(c: &mut Criterion) {
    let vehicles: Vec<Vehicle> = (0..16)
        .map(|i| {
            let params = Params {
                phase_fr: 22.5 * i as f64,
                ..Params::default()
            };
            let mut v = Vehicle::new(&params, Seats::all()).unwrap();
            v.tabulate_road(200);
            v
        })
        .collect();
    let eight: Vec<&Vehicle> = vehicles.iter().take(8).collect();
    let ensemble = VehicleEnsemble::<_, 8>::new(&eight).unwrap();
    let y = Bundle::<STATE_LEN, 8>::from_lanes(&[moving_state(&vehicles[0])]);
    c.bench_function("rhs 11-DOF, 8 vehicles in lanes (per call)", |b| {
        b.iter(|| ensemble.rhs(black_box(0.123), black_box(&y)))
    });
    let integrator = Integrator::default();
    let window = Window {
        transient_periods: 20,
        kept_periods: 30,
        samples_per_period: 0,
        max_step: f64::INFINITY,
    };
    let starts = vec![[0.0; STATE_LEN]; vehicles.len()];
    let mut group = c.benchmark_group("sweep 16 points x 50 periods");
    group.sample_size(10);
    for width in [LaneWidth::One, LaneWidth::Four, LaneWidth::Eight] {
        group.bench_function(format!("{width:?}"), |b| {
            b.iter(|| simulate_vehicles(&vehicles, &integrator, &starts, &window, width))
        });
    }
    group.finish();
}

criterion_group!(benches, bench, bench_lyapunov, bench_lanes);
criterion_main!(benches);

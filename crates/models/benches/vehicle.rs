//! Speed of the 11-DOF model: one right-hand side, Jacobian-vector products (the tangent
//! model, and dual numbers for comparison), one RK4 step, the maximal exponent and Newton on
//! a periodic orbit.
//!
//! Run with `cargo bench -p ridechaos-models --features bench --bench vehicle`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use ridechaos_core::analysis::lyapunov::{max_exponent, LyapunovSettings};
use ridechaos_core::integrate::{integrate, Integrator, Rk4, Stepper};
use ridechaos_core::lanes::Bundle;
use ridechaos_core::periodic::{find_periodic_orbit, ShootingSettings};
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
    c.bench_function("rhs + jvp 11-DOF (tangent model)", |b| {
        b.iter(|| {
            vehicle
                .linearize(black_box(0.123), black_box(&y))
                .1
                .jvp(black_box(&v))
        })
    });
    c.bench_function("rhs + jvp 11-DOF (dual numbers, the reference)", |b| {
        b.iter(|| vehicle.dual_rhs(black_box(0.123), black_box(&y), black_box(&v)))
    });
    // The variational system of the spectrum and of Newton's monodromy: 22 tangent vectors.
    let basis: Vec<[f64; STATE_LEN]> = (0..STATE_LEN)
        .map(|k| std::array::from_fn(|i| if i == k { 1.0 } else { 0.0 }))
        .collect();
    let mut columns = vec![[0.0; STATE_LEN]; STATE_LEN];
    c.bench_function("rhs + 22 jvps 11-DOF (tangent model)", |b| {
        b.iter(|| vehicle.rhs_and_jvps(black_box(0.123), black_box(&y), &basis, &mut columns))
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

/// Newton shooting on the default case's period-1 orbit of the 11-DOF model, from the state
/// reached after 300 periods from rest (4 iterations; the monodromy matrix from 22 tangent
/// vectors over one period per iteration).
fn bench_newton(c: &mut Criterion) {
    let vehicle = Vehicle::new(&Params::default(), Seats::all()).unwrap();
    let settings = ShootingSettings::default();
    let t = vehicle.forcing_period().unwrap();
    let mut stepper = settings
        .integrator
        .stepper(0.0, [0.0; STATE_LEN], t, f64::INFINITY);
    integrate(&vehicle, &mut stepper, 300.0 * t, &mut ()).unwrap();
    let start = *Stepper::<Vehicle>::y(&stepper);
    let orbit = find_periodic_orbit(&vehicle, start, 1, &settings);
    assert!(orbit.converged);
    println!(
        "Newton: {} iterations, residual {:.1e}",
        orbit.iterations, orbit.residual
    );
    let mut group = c.benchmark_group("periodic orbit");
    group.sample_size(10);
    group.bench_function("Newton period-1 orbit 11-DOF", |b| {
        b.iter(|| find_periodic_orbit(&vehicle, black_box(start), 1, &settings))
    });
    group.finish();
}

criterion_group!(benches, bench, bench_lyapunov, bench_lanes, bench_newton);
criterion_main!(benches);

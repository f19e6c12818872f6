//! Roads along the distance and the tyre contact laws, checked against the standards and
//! against the linearised model.

use std::f64::consts::TAU;

use nalgebra::{Complex, DMatrix, DVector};
use ridechaos_core::analysis::spectrum::{welch, WelchParams};
use ridechaos_core::integrate::{integrate, Rk4};
use ridechaos_core::observe::Recorder;
use ridechaos_core::{Linearized, System};
use ridechaos_models::vehicle::{
    AnyRoad, ContactTally, Event, EventShape, FullVehicle, Params, Profile, RandomProfile,
    RandomProfileSpec, Road, Seats, SineRoad, TrackRoad, Tracks, TyreContact, WheelInputs,
    STATE_LEN,
};

const WHEELBASE: f64 = 3.1;

fn random(spec: RandomProfileSpec, length: f64) -> Profile {
    Profile {
        random: Some(RandomProfile::new(spec, length)),
        ..Profile::default()
    }
}

#[test]
fn generated_profiles_have_the_standard_psd_in_every_octave_of_the_band() {
    // Spatial Welch PSD of 10 km sampled every 5 cm (segments of 819 m, Hann, 50 %
    // overlap): the power in each octave band 0.022-2.8 cycle/m is within 10 % (0.4 dB) of
    // the integral of Gd over that band, for both tracks; classes are a factor 4 apart.
    for (class, seed) in [('C', 11), ('E', 12)] {
        let spec = RandomProfileSpec::class(class, seed, 0.0).unwrap();
        let profile = random(spec, 10_020.0);
        let dx = 0.05;
        let n = 200_000;
        for track in 0..2 {
            let h: Vec<f64> = (0..n)
                .map(|i| profile.at(20.0 + i as f64 * dx).height[track])
                .collect();
            let psd = welch(&h, dx, &WelchParams::new(16_384)).unwrap();
            for k in 0..7 {
                let (lo, hi) = (0.022 * 2f64.powi(k), 0.044 * 2f64.powi(k));
                let ratio = psd.band_power(lo, hi) / spec.band_power(lo, hi);
                assert!(
                    (ratio - 1.0).abs() < 0.10,
                    "class {class} track {track} band {lo}-{hi}: ratio {ratio}"
                );
            }
        }
    }
}

#[test]
fn coherence_one_gives_identical_tracks_and_zero_uncorrelated_ones() {
    let same = random(RandomProfileSpec::class('C', 3, 1.0).unwrap(), 2000.0);
    let apart = random(RandomProfileSpec::class('C', 3, 0.0).unwrap(), 2000.0);
    let (mut ll, mut rr, mut lr) = (0.0, 0.0, 0.0);
    for i in 0..40_000 {
        let x = 10.0 + 0.05 * i as f64;
        let p = same.at(x);
        assert_eq!(p.height[0].to_bits(), p.height[1].to_bits());
        let q = apart.at(x);
        ll += q.height[0] * q.height[0];
        rr += q.height[1] * q.height[1];
        lr += q.height[0] * q.height[1];
        // The left track does not depend on the coherence.
        assert_eq!(p.height[0].to_bits(), q.height[0].to_bits());
    }
    let correlation = lr / (ll * rr).sqrt();
    assert!(correlation.abs() < 0.2, "correlation {correlation}");
}

#[test]
fn rear_wheels_see_the_front_track_delayed_by_wheelbase_over_speed() {
    let mut profile = random(RandomProfileSpec::class('D', 5, 0.3).unwrap(), 500.0);
    profile.events.push(Event {
        shape: EventShape::Cosine,
        height: 0.08,
        length: 0.5,
        start: 40.0,
        tracks: Tracks::Left,
    });
    let speed = 17.0;
    let road = TrackRoad::new(profile, speed, WHEELBASE);
    let delay = WHEELBASE / speed;
    let mut largest: f64 = 0.0;
    for i in 0..2000 {
        let t = 0.0123 * i as f64;
        let (front, rear) = (road.inputs(t), road.inputs(t + delay));
        for (f, r) in [(0, 2), (1, 3)] {
            largest = largest.max(front.height[f].abs());
            assert!(
                (front.height[f] - rear.height[r]).abs() < 1e-12,
                "height at {t}"
            );
            assert!((front.rate[f] - rear.rate[r]).abs() < 1e-9, "rate at {t}");
        }
    }
    assert!(largest > 0.05, "the bump was crossed");
}

#[test]
fn the_same_seed_gives_the_same_bytes_and_another_seed_another_road() {
    let make = |seed| random(RandomProfileSpec::class('C', seed, 0.5).unwrap(), 300.0);
    let (a, b, c) = (make(42), make(42), make(43));
    let mut differs = false;
    for i in 0..5000 {
        let x = 0.061 * i as f64 + 0.001;
        let (pa, pb, pc) = (a.at(x), b.at(x), c.at(x));
        for k in 0..2 {
            assert_eq!(pa.height[k].to_bits(), pb.height[k].to_bits());
            assert_eq!(pa.slope[k].to_bits(), pb.slope[k].to_bits());
        }
        differs |= pa.height[0].to_bits() != pc.height[0].to_bits();
    }
    assert!(differs);
}

/// The vehicle on `road` under `law`.
fn vehicle<R: Road>(params: &Params, road: R, law: TyreContact) -> FullVehicle<R> {
    FullVehicle::with_road(params, Seats::all(), road, true)
        .unwrap()
        .with_tyre_contact(law)
}

fn bump_road(height: f64, speed: f64) -> TrackRoad {
    let profile = Profile {
        events: vec![Event {
            shape: EventShape::Cosine,
            height,
            length: 0.5,
            start: 5.0,
            tracks: Tracks::Both,
        }],
        ..Profile::default()
    };
    TrackRoad::new(profile, speed, WHEELBASE)
}

fn run<R: Road>(v: &FullVehicle<R>, dt: f64, t_end: f64) -> Recorder<[f64; STATE_LEN]> {
    let mut rk4 = Rk4::new(0.0, [0.0; STATE_LEN], dt);
    let mut recorder = Recorder::new();
    integrate(v, &mut rk4, t_end, &mut recorder).unwrap();
    recorder
}

/// Over an 8 cm bump at 10 m/s sampled every `dt`: airborne samples, the largest tyre load
/// at the first sample of contact after a flight relative to the static load, and whether
/// the bilateral law pulled a wheel down at any sample.
fn bump_crossing(dt: f64) -> (usize, f64, bool) {
    let params = Params::default();
    let unilateral = vehicle(&params, bump_road(0.08, 10.0), TyreContact::Unilateral);
    let bilateral = vehicle(&params, bump_road(0.08, 10.0), TyreContact::Bilateral);
    let up = run(&unilateral, dt, 3.0);
    let bi = run(&bilateral, dt, 3.0);
    let mut flights = 0;
    let mut touchdown: f64 = 0.0;
    let mut touchdowns = 0;
    let mut pulled = false;
    let mut was_airborne = [false; 4];
    for ((t, y), yb) in up.times.iter().zip(&up.states).zip(&bi.states) {
        for (j, r) in unilateral.corner_readings(*t, y).iter().enumerate() {
            if r.airborne {
                flights += 1;
                // Exactly no force while airborne.
                assert_eq!(r.tyre_load.abs().to_bits(), 0, "load while airborne");
            } else {
                assert!(r.tyre_load > 0.0);
                if was_airborne[j] {
                    touchdowns += 1;
                    touchdown = touchdown.max(r.tyre_load / r.static_tyre_load);
                }
            }
            was_airborne[j] = r.airborne;
        }
        for r in bilateral.corner_readings(*t, yb) {
            assert!(!r.airborne);
            pulled |= r.tyre_load < 0.0;
        }
    }
    assert!(
        touchdowns >= 2,
        "every flight ends: {touchdowns} touchdowns"
    );
    (flights, touchdown, pulled)
}

#[test]
fn a_large_bump_lifts_a_wheel_off_under_the_unilateral_law_only() {
    let (flights, coarse, pulled) = bump_crossing(5e-4);
    assert!(
        flights > 20,
        "some wheel must fly: {flights} airborne samples"
    );
    assert!(
        pulled,
        "under the bilateral law the road pulls the wheel instead"
    );
    // Continuity at touchdown: the load at the first sample in contact shrinks with the
    // sample interval (spring ~ dt^1.25, damper ~ dt); a jump would not.
    let (_, fine, _) = bump_crossing(1.25e-4);
    assert!(
        fine < coarse / 3.0 && fine < 0.01,
        "touchdown load {coarse} -> {fine} of static"
    );
}

#[test]
fn the_contact_tally_equals_a_recount_from_the_recorded_tyre_loads() {
    // 8 cm bump at 10 m/s, RK4 steps of 0.5 ms over 3 s: every step counts with its duration
    // and the tyre load at its end. Airborne: load exactly zero; tension: the law would pull
    // (a negative load under the bilateral law; the airborne time under the unilateral law,
    // which then transmits nothing).
    let params = Params::default();
    for law in [TyreContact::Unilateral, TyreContact::Bilateral] {
        let v = vehicle(&params, bump_road(0.08, 10.0), law);
        let mut rk4 = Rk4::new(0.0, [0.0; STATE_LEN], 5e-4);
        let mut observers = (Recorder::new(), ContactTally::new(&v));
        integrate(&v, &mut rk4, 3.0, &mut observers).unwrap();
        let (recorded, tally) = observers;
        let stats = tally.stats();
        let mut total = 0.0;
        let mut airborne = [0.0; 4];
        let mut tension = [0.0; 4];
        let mut flights = [0u64; 4];
        let mut run = [0.0; 4];
        let mut longest: [f64; 4] = [0.0; 4];
        for i in 1..recorded.times.len() {
            let h = recorded.times[i] - recorded.times[i - 1];
            total += h;
            let readings = v.corner_readings(recorded.times[i], &recorded.states[i]);
            for (j, r) in readings.iter().enumerate() {
                let off = r.tyre_load == 0.0;
                let pulled = match law {
                    TyreContact::Unilateral => off,
                    TyreContact::Bilateral => r.tyre_load < 0.0,
                };
                if pulled {
                    tension[j] += h;
                }
                if off {
                    if run[j] == 0.0 {
                        flights[j] += 1;
                    }
                    airborne[j] += h;
                    run[j] += h;
                    longest[j] = longest[j].max(run[j]);
                } else {
                    run[j] = 0.0;
                }
            }
        }
        for (j, w) in stats.iter().enumerate() {
            assert_eq!(
                w.airborne_fraction.to_bits(),
                (airborne[j] / total).to_bits(),
                "{law:?} {j}"
            );
            assert_eq!(
                w.tension_fraction.to_bits(),
                (tension[j] / total).to_bits(),
                "{law:?} {j}"
            );
            assert_eq!(w.flights, flights[j], "{law:?} {j}");
            assert_eq!(
                w.longest_flight_s.to_bits(),
                longest[j].to_bits(),
                "{law:?} {j}"
            );
            match law {
                TyreContact::Unilateral => {
                    assert!(w.flights >= 1, "wheel {j} flies over the bump");
                    assert_eq!(w.tension_fraction.to_bits(), w.airborne_fraction.to_bits());
                }
                TyreContact::Bilateral => {
                    assert_eq!(w.flights, 0);
                    assert!(w.tension_fraction > 0.0, "the road holds wheel {j} down");
                }
            }
        }
    }
}

#[test]
fn small_inputs_give_the_same_bytes_under_both_laws() {
    // The paper's sinusoid at 5 mm and a 1 cm bump: no tyre ever unloads.
    let params = Params {
        amp: 0.005,
        ..Params::default()
    };
    let sine = || SineRoad::new(params.amp, params.freq, params.phase_lr, params.phase_fr);
    for general in [false, true] {
        let make = |law| {
            FullVehicle::with_road(&params, Seats::all(), AnyRoad::Sine(sine()), !general)
                .unwrap()
                .with_tyre_contact(law)
        };
        let (a, b) = (make(TyreContact::Bilateral), make(TyreContact::Unilateral));
        let (ra, rb) = (run(&a, 1.0 / 640.0, 20.0), run(&b, 1.0 / 640.0, 20.0));
        for (ya, yb) in ra.states.iter().zip(&rb.states) {
            assert!(ya.iter().zip(yb).all(|(p, q)| p.to_bits() == q.to_bits()));
        }
        assert!(ra.states.len() > 12_000);
    }
    let a = vehicle(&params, bump_road(0.01, 10.0), TyreContact::Bilateral);
    let b = vehicle(&params, bump_road(0.01, 10.0), TyreContact::Unilateral);
    let (ra, rb) = (run(&a, 1e-3, 3.0), run(&b, 1e-3, 3.0));
    for (ya, yb) in ra.states.iter().zip(&rb.states) {
        assert!(ya.iter().zip(yb).all(|(p, q)| p.to_bits() == q.to_bits()));
    }
}

#[test]
fn equilibrium_and_energy_hold_under_the_unilateral_law() {
    let mut params = Params {
        amp: 0.0,
        ..Params::default()
    };
    let flat = || SineRoad::new(0.0, 3.2, 0.0, 0.0);
    let v = vehicle(&params, flat(), TyreContact::Unilateral);
    let f = v.rhs(0.3, &[0.0; STATE_LEN]);
    assert!(f.iter().all(|x| x.abs() < 1e-9));
    for name in [
        "c_suf", "c_sdf", "c_sur", "c_sdr", "c_a", "c_b", "c_c", "c_d", "c_usf", "c_usr",
    ] {
        params.set(name, 0.0).unwrap();
    }
    let v = vehicle(&params, flat(), TyreContact::Unilateral);
    // Throw the front-left wheel up hard enough to leave the road.
    let mut y0 = [0.0; STATE_LEN];
    y0[v.index_of("zu_fl_dot").unwrap()] = 1.5;
    y0[v.index_of("z_s").unwrap()] = 0.02;
    let rest = v.energy(0.0, &[0.0; STATE_LEN]);
    let e0 = v.energy(0.0, &y0) - rest;
    let mut rk4 = Rk4::new(0.0, y0, 1e-4);
    let mut recorder = Recorder::new();
    integrate(&v, &mut rk4, 5.0, &mut recorder).unwrap();
    let mut airborne = 0;
    let mut worst: f64 = 0.0;
    for (t, y) in recorder.times.iter().zip(&recorder.states) {
        airborne += v.corner_readings(*t, y)[0].airborne as usize;
        worst = worst.max(((v.energy(*t, y) - rest - e0) / e0).abs());
    }
    assert!(airborne > 100, "the wheel flew for {airborne} steps");
    assert!(worst < 1e-5, "relative energy drift {worst}");
}

/// A level road with fixed heights and rates under the four wheels.
struct FixedRoad(WheelInputs);
impl Road for FixedRoad {
    fn inputs(&self, _t: f64) -> WheelInputs {
        self.0
    }
    fn period(&self) -> Option<f64> {
        None
    }
}

#[test]
fn small_random_road_seat_acceleration_matches_the_linearised_prediction() {
    // Symmetric dampers make the model smooth at rest; a road 60 dB below class A keeps it
    // linear. Prediction: sigma^2 = integral over the band of (|H_L|^2 + |H_R|^2) Gd(f),
    // Gd(f) = Gd(n = f / v) / v, H_L = H_fl + H_rl exp(-j w L / v) the transfer from a track
    // to the driver's seat acceleration, H from the Jacobian at rest: (jw - J) X = B(w).
    let params = Params {
        c_sdf: 1000.0,
        c_sdr: 1000.0,
        ..Params::default()
    };
    let speed = 20.0;
    let spec = RandomProfileSpec {
        gd_n0: 16e-12,
        waviness: 2.0,
        seed: 2024,
        coherence: 0.0,
    };
    let (transient, kept) = (10.0, 200.0);
    let road = TrackRoad::new(
        random(spec, speed * (transient + kept) + 10.0),
        speed,
        WHEELBASE,
    );
    let v = vehicle(&params, road, TyreContact::Bilateral);
    let seat = v.index_of("z_b").unwrap();
    let dt = 1e-3;
    let recorder = run(&v, dt, transient + kept);
    let acc: Vec<f64> = recorder
        .times
        .iter()
        .zip(&recorder.states)
        .filter(|(t, _)| **t >= transient)
        .map(|(t, y)| v.accelerations(*t, y)[seat])
        .collect();
    let simulated = (acc.iter().map(|a| a * a).sum::<f64>() / acc.len() as f64).sqrt();

    let n = 2 * v.dof();
    let mut jacobian = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        let mut e = [0.0; STATE_LEN];
        e[j] = 1.0;
        let column = v.jvp(0.0, &[0.0; STATE_LEN], &e);
        for i in 0..n {
            jacobian[(i, j)] = column[i];
        }
    }
    // Input columns: d f / d (road height, road rate) of each wheel, central differences.
    let input_column = |wheel: usize, rate: bool| {
        let delta = 1e-7;
        let at = |s: f64| {
            let mut inputs = WheelInputs {
                height: [0.0; 4],
                rate: [0.0; 4],
            };
            if rate {
                inputs.rate[wheel] = s;
            } else {
                inputs.height[wheel] = s;
            }
            vehicle(&params, FixedRoad(inputs), TyreContact::Bilateral).rhs(0.0, &[0.0; STATE_LEN])
        };
        let (plus, minus) = (at(delta), at(-delta));
        DVector::from_iterator(n, (0..n).map(|i| (plus[i] - minus[i]) / (2.0 * delta)))
    };
    let heights: Vec<_> = (0..4).map(|w| input_column(w, false)).collect();
    let rates: Vec<_> = (0..4).map(|w| input_column(w, true)).collect();
    let complex = jacobian.map(|x| Complex::new(x, 0.0));
    let seat_transfer = |f: f64, wheel: usize| {
        let w = TAU * f;
        let jw = Complex::new(0.0, w);
        let a = DMatrix::<Complex<f64>>::identity(n, n) * jw - &complex;
        let b = heights[wheel].map(|x| Complex::new(x, 0.0)) + rates[wheel].map(|x| jw * x);
        let x = a.lu().solve(&b).unwrap();
        x[seat] * (-w * w)
    };
    let (lo, hi) = (0.011 * speed, 2.83 * speed);
    let points = 6000;
    let mut variance = 0.0;
    let ratio = (hi / lo).powf(1.0 / points as f64);
    for i in 0..points {
        let f = lo * ratio.powf(i as f64 + 0.5);
        let df = lo * ratio.powi(i) * (ratio - 1.0);
        let delay = Complex::new(0.0, -TAU * f * WHEELBASE / speed).exp();
        let left = seat_transfer(f, 0) + seat_transfer(f, 2) * delay;
        let right = seat_transfer(f, 1) + seat_transfer(f, 3) * delay;
        let psd = spec.psd(f / speed) / speed;
        variance += (left.norm_sqr() + right.norm_sqr()) * psd * df;
    }
    let predicted = variance.sqrt();
    assert!(
        (simulated / predicted - 1.0).abs() < 0.04,
        "seat b r.m.s. {simulated:.4e} vs linearised {predicted:.4e} m/s^2"
    );
}

#[test]
fn the_paper_road_through_any_road_gives_the_paper_bytes() {
    let params = Params::default();
    let paper = ridechaos_models::vehicle::Vehicle::new(&params, Seats::all()).unwrap();
    let sine = SineRoad::new(params.amp, params.freq, params.phase_lr, params.phase_fr);
    let any = vehicle(&params, AnyRoad::Sine(sine), TyreContact::Bilateral);
    let (a, b) = (run(&paper, 1.0 / 640.0, 10.0), run(&any, 1.0 / 640.0, 10.0));
    for (ya, yb) in a.states.iter().zip(&b.states) {
        assert!(ya.iter().zip(yb).all(|(p, q)| p.to_bits() == q.to_bits()));
    }
}

#[test]
fn the_jacobian_follows_the_unilateral_law_in_and_out_of_contact() {
    // A state with the front-left wheel 5 cm up (airborne: its tyre is stretched past the
    // static deflection of about 2.4 cm) and the others in contact: the dual-number
    // Jacobian-vector products match central differences of the lane-parallel right-hand
    // side, and the airborne wheel's column has no tyre stiffness in it.
    let params = Params::default();
    let flat = SineRoad::new(0.0, 3.2, 0.0, 0.0);
    let v = vehicle(&params, flat, TyreContact::Unilateral);
    let mut y = [0.0; STATE_LEN];
    let zu_fl = v.index_of("zu_fl").unwrap();
    y[zu_fl] = 0.05;
    y[v.index_of("z_s").unwrap()] = 0.004;
    // Every suspension moving, away from the damper's switch at zero rate.
    for (name, rate) in [
        ("zu_fl_dot", -0.2),
        ("zu_fr_dot", 0.15),
        ("zu_rl_dot", -0.12),
        ("zu_rr_dot", 0.1),
    ] {
        y[v.index_of(name).unwrap()] = rate;
    }
    assert!(v.corner_readings(0.0, &y)[0].airborne);
    assert!(!v.corner_readings(0.0, &y)[3].airborne);
    let n = 2 * v.dof();
    for j in 0..n {
        let mut e = [0.0; STATE_LEN];
        e[j] = 1.0;
        let jv = v.jvp(0.0, &y, &e);
        let h = 1e-7;
        let (mut plus, mut minus) = (y, y);
        plus[j] += h;
        minus[j] -= h;
        let (fp, fm) = (v.rhs(0.0, &plus), v.rhs(0.0, &minus));
        for i in 0..n {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            let scale = 1.0 + fd.abs();
            assert!(
                (jv[i] - fd).abs() < 1e-4 * scale,
                "d f{i}/d y{j}: {} vs {fd}",
                jv[i]
            );
        }
    }
    // The airborne wheel feels no tyre: against the bilateral law at the same state,
    // d(zu_fl'')/d(zu_fl) lacks exactly the tyre's tangent stiffness over the unsprung mass,
    // n K (u - u0)^(n - 1) with K = 100^(n-1) k_usf.
    let bilateral = vehicle(
        &params,
        SineRoad::new(0.0, 3.2, 0.0, 0.0),
        TyreContact::Bilateral,
    );
    let mut e = [0.0; STATE_LEN];
    e[zu_fl] = 1.0;
    let row = v.dof() + zu_fl;
    let missing = (v.jvp(0.0, &y, &e)[row] - bilateral.jvp(0.0, &y, &e)[row]) * params.m_uf;
    let stretch = 0.05 - v.statics()[0].tyre_deflection;
    let tangent = params.n_usf
        * 100f64.powf(params.n_usf - 1.0)
        * params.k_usf
        * stretch.powf(params.n_usf - 1.0);
    assert!(
        (missing / tangent - 1.0).abs() < 1e-9,
        "{missing} vs {tangent} N/m"
    );
}

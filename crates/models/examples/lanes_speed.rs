//! Wall time of one 1000-period trajectory, of a 121-point phase sweep (500 periods) and of
//! 16 points' maximal exponents (1000 periods, one thread) on this machine, one vehicle at a
//! time and in lanes. `cargo run --release -p ridechaos-models --features examples --example lanes_speed`
//! (argument `1`, `4` or `8`: that sweep width alone, once; `exponent`: the exponents alone;
//! `trajectory`: the trajectories alone, best of 3, as `scripts/bench.sh` reads them).
//! `RIDECHAOS_ISA` chooses the instructions, as for the command line.

use std::time::Instant;

use ridechaos_core::analysis::lyapunov::LyapunovSettings;
use ridechaos_core::integrate::Integrator;
use ridechaos_core::simulation::{simulate, Window};
use ridechaos_models::vehicle::{
    max_exponents, simulate_vehicles, LaneWidth, Params, Seats, Vehicle, STATE_LEN,
};

fn best(f: &mut dyn FnMut()) -> f64 {
    (0..3)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    if let Ok(name) = std::env::var("RIDECHAOS_ISA") {
        ridechaos_core::isa::choose(&name).unwrap();
    }
    println!("instructions: {}", ridechaos_core::isa::in_use());
    let only = std::env::args().nth(1);
    let integrator = Integrator::default();
    let long = Window {
        transient_periods: 0,
        kept_periods: 1000,
        samples_per_period: 0,
        max_step: f64::INFINITY,
    };
    let trajectories_only = only.as_deref() == Some("trajectory");
    for tabulated in [false, true] {
        if only.is_some() && !trajectories_only {
            break;
        }
        let mut vehicle = Vehicle::new(&Params::default(), Seats::all()).unwrap();
        if tabulated {
            vehicle.tabulate_road(200);
        }
        let s = best(&mut || {
            simulate(&vehicle, &integrator, [0.0; STATE_LEN], &long).unwrap();
        });
        println!("trajectory 1000 T, table {tabulated}: {s:.4} s");
    }
    if trajectories_only {
        return;
    }
    let sweep = Window {
        transient_periods: 300,
        kept_periods: 200,
        samples_per_period: 0,
        max_step: f64::INFINITY,
    };
    let vehicles: Vec<Vehicle> = (0..121)
        .map(|i| {
            let params = Params {
                phase_fr: 3.0 * i as f64,
                ..Params::default()
            };
            let mut v = Vehicle::new(&params, Seats::all()).unwrap();
            v.tabulate_road(200);
            v
        })
        .collect();
    let starts = vec![[0.0; STATE_LEN]; vehicles.len()];
    for width in [LaneWidth::One, LaneWidth::Four, LaneWidth::Eight] {
        if only.as_deref() == Some("exponent") {
            break;
        }
        if let Some(w) = &only {
            if *w != width.lanes().to_string() {
                continue;
            }
            // One thread, once: for instruction and cycle counts.
            let t = Instant::now();
            let n: usize = std::env::var("POINTS").map_or(24, |s| s.parse().unwrap());
            simulate_vehicles(&vehicles[..n], &integrator, &starts[..n], &sweep, width);
            println!(
                "24 points x 500 T, one thread, {width:?}: {:.3} s",
                t.elapsed().as_secs_f64()
            );
            continue;
        }
        let s = best(&mut || {
            let n = vehicles.len() / 2;
            std::thread::scope(|scope| {
                let a = scope.spawn(|| {
                    simulate_vehicles(&vehicles[..n], &integrator, &starts[..n], &sweep, width)
                });
                simulate_vehicles(&vehicles[n..], &integrator, &starts[n..], &sweep, width);
                a.join().unwrap();
            });
        });
        println!("sweep 121 x 500 T, 2 threads, {width:?}: {s:.3} s");
    }
    // Exponents from the end of a 300-period transient (one thread).
    let settings = LyapunovSettings {
        transient_periods: 0,
        ..LyapunovSettings::default()
    };
    let transient = Window {
        kept_periods: 0,
        ..sweep
    };
    let points: Vec<&Vehicle> = vehicles.iter().step_by(7).take(16).collect();
    let settled: Vec<_> = points
        .iter()
        .map(|v| {
            simulate(*v, &integrator, [0.0; STATE_LEN], &transient)
                .unwrap()
                .final_state
        })
        .collect();
    let t1 = 300.0 / Params::default().freq;
    for width in [LaneWidth::One, LaneWidth::Four, LaneWidth::Eight] {
        if only.as_deref().is_some_and(|w| w != "exponent") {
            break;
        }
        let s = best(&mut || {
            max_exponents(&points, t1, &settled, &settings, width);
        });
        println!("maximal exponent, 16 points x 1000 T, one thread, {width:?}: {s:.3} s");
    }
}

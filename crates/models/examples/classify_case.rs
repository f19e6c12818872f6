//! Classify the paper's default case (or `phase_fr` given as the first argument, RK4 steps
//! per period as the second, the seats as the third: `all`, `none` or a list such as `a,d`)
//! and print the verdict with its evidence.
//!
//! `cargo run --release -p ridechaos-models --features examples --example classify_case -- 51 200 none`

use ridechaos_core::analysis::classify::{classify, ClassifySettings, Indicators};
use ridechaos_core::integrate::Integrator;
use ridechaos_core::simulation::Window;
use ridechaos_models::vehicle::{Params, Seats, Vehicle};

fn main() {
    let mut params = Params::default();
    let mut args = std::env::args().skip(1);
    if let Some(phase) = args.next() {
        params.phase_fr = phase.parse().expect("phase_fr in degrees");
    }
    let steps: u32 = args
        .next()
        .map_or(200, |s| s.parse().expect("steps per period"));
    let seats = args
        .next()
        .map_or(Seats::all(), |s| Seats::parse(&s).expect("seats"));
    let vehicle = Vehicle::new(&params, seats).expect("valid parameters");
    let window = Window {
        transient_periods: 300,
        kept_periods: 1000,
        samples_per_period: 32,
        max_step: f64::INFINITY,
    };
    let settings = ClassifySettings {
        observable: vehicle.index_of("z_s").unwrap(),
        observable_rate: vehicle.index_of("z_s_dot"),
        ..ClassifySettings::default()
    };
    let start = std::time::Instant::now();
    let c = classify(
        &vehicle,
        &Integrator::Rk4 {
            steps_per_period: steps,
        },
        [0.0; 22],
        &window,
        &settings,
        Indicators {
            lyapunov: true,
            spectrum: true,
        },
    );
    println!(
        "{:?} period {:?} mle {:?} ({:.2} s)",
        c.verdict,
        c.period,
        c.mle_per_s,
        start.elapsed().as_secs_f64()
    );
    if let Some(r) = &c.reason {
        println!("reason: {r}");
    }
    println!("{:?}", c.evidence);
}

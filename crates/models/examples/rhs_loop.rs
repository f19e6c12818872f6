//! A tight loop of right-hand-side evaluations of the 11-DOF model, for instruction counts
//! (`valgrind --tool=callgrind`) and profiles: `rhs_loop MODE [CALLS]` with MODE one of
//! `rhs` (one vehicle), `jvp` (f and one Jacobian-vector product), `tangent` (f and 22
//! Jacobian-vector products, as the variational system of the spectrum and of Newton's
//! monodromy evaluates them), `lanes4`, `lanes8` (vehicles in lanes, per call), `rk4`,
//! `euler` (each call's output feeds the next state: the latency of one evaluation) and
//! `indep` (four independent states in turn: its throughput).
//! The road is tabulated and every call is at one of its stage times, as in RK4 sweeps.
use ridechaos_core::lanes::Bundle;
use ridechaos_core::{Linearized, System};
use ridechaos_models::vehicle::{Params, Seats, SineRoad, Vehicle, VehicleEnsemble, STATE_LEN};

fn main() {
    let mut v = Vehicle::new(&Params::default(), Seats::all()).unwrap();
    v.tabulate_road(200);
    let period = v.forcing_period().unwrap();
    let stage_time = |i: u64| (i % 400) as f64 * period / 400.0;
    let mut y = [0.0; STATE_LEN];
    for (i, x) in y.iter_mut().enumerate() {
        *x = 0.01 * ((i as f64) * 0.7).sin();
    }
    let mode = std::env::args().nth(1).unwrap_or_default();
    let n: u64 = std::env::args()
        .nth(2)
        .map_or(1_000_000, |s| s.parse().unwrap());
    let t0 = std::time::Instant::now();
    let mut acc = 0.0;
    match mode.as_str() {
        "rk4" => {
            use ridechaos_core::integrate::{integrate, Rk4};
            let h = 1.0 / (3.2 * 200.0);
            let mut rk4 = Rk4::new(0.0, [0.0; STATE_LEN], h);
            integrate(&v, &mut rk4, n as f64 * h, &mut ()).unwrap();
        }
        "euler" => {
            let mut f = [0.0; STATE_LEN];
            for i in 0..n {
                v.rhs_into(stage_time(i), &y, &mut f);
                for (y, f) in y.iter_mut().zip(&f) {
                    *y += 1e-9 * f;
                }
            }
            acc = y[4];
        }
        "indep" => {
            let mut ys = [y; 4];
            let mut fs = [[0.0; STATE_LEN]; 4];
            for i in 0..n / 4 {
                for (y, f) in ys.iter().zip(&mut fs) {
                    v.rhs_into(stage_time(i), y, f);
                }
                for (j, y) in ys.iter_mut().enumerate() {
                    y[3] += 1e-12 * fs[(j + 1) % 4][3];
                }
            }
            acc = ys[0][4];
        }
        "lanes4" => acc = lanes::<4>(&v, &y, n, stage_time),
        "lanes8" => acc = lanes::<8>(&v, &y, n, stage_time),
        _ => {
            let vectors: Vec<[f64; STATE_LEN]> = (0..22)
                .map(|k| std::array::from_fn(|i| if i == k { 1.0 } else { 0.0 }))
                .collect();
            let mut jvs = vec![[0.0; STATE_LEN]; vectors.len()];
            for i in 0..n {
                let t = stage_time(i);
                let f = match mode.as_str() {
                    "jvp" => v.jvp(t, &y, &y),
                    "tangent" => v.rhs_and_jvps(t, &y, &vectors, &mut jvs),
                    _ => v.rhs(t, &y),
                };
                acc += f[15] + jvs[3][15];
                y[3] += 1e-12 * f[3];
            }
        }
    }
    println!(
        "{mode}: {:.1} ns per call ({acc})",
        t0.elapsed().as_secs_f64() / n as f64 * 1e9
    );
}

/// `n` evaluations of `L` vehicles in lanes.
fn lanes<const L: usize>(
    vehicle: &Vehicle,
    y: &[f64; STATE_LEN],
    n: u64,
    stage_time: impl Fn(u64) -> f64,
) -> f64
where
    for<'a> VehicleEnsemble<'a, SineRoad, L>: System<State = Bundle<STATE_LEN, L>>,
{
    let vehicles = vec![vehicle; L];
    let ensemble = VehicleEnsemble::<_, L>::new(&vehicles).unwrap();
    let mut y = Bundle::<STATE_LEN, L>::from_lanes(&[*y]);
    let mut acc = 0.0;
    for i in 0..n {
        let f = ensemble.rhs(stage_time(i), &y);
        acc += f.0[15].0[L - 1];
        y.0[3].0[0] += 1e-12 * f.0[3].0[0];
    }
    acc
}

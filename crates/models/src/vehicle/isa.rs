//! The vector instructions the right-hand side is compiled for, chosen at run time (as
//! [`ridechaos_core::isa`] allows). Each choice is a copy of the same code (`equations.rs`)
//! compiled with more registers and instructions; every operation is exactly rounded and none
//! is fused, so every choice gives the same bits.
//!
//! Every copy is an ordinary function of this crate for one lane type (`f64`, `Pack<4>`,
//! `Pack<8>`), compiled here once. Programs that use the model call it; a copy generic over
//! the lane type would be compiled again in each crate that uses it, and its inlined
//! baseline in each of their code-generation units (four times the build time of the
//! workspace's tests, measured).

use ridechaos_core::isa;
use ridechaos_core::lanes::{Lane, Pack};

use super::equations::Coefficients;
use super::model::{VehicleState, STATE_LEN};
use super::tangent::{jvp_into, jvps_into, Factors};

/// An instruction set of the processor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Isa {
    /// What every x86-64 (or other) processor has: SSE2 on x86-64.
    Baseline,
    /// 256-bit registers.
    Avx2,
    /// 512-bit registers.
    Avx512,
}

impl Isa {
    /// The widest set in use on this processor: AVX-512 (F and VL) where
    /// [`isa::avx512`] allows it (AMD processors that have it), else AVX2.
    /// AVX-512 serves eight vehicles side by side with 512-bit registers, and four vehicles
    /// with its 32 vector registers. One vehicle's right-hand side (its four corners side by
    /// side) takes the AVX2 copy even there: with its RK4 stages formed inside it, one
    /// trajectory of 1000 periods from the command line took 0.0394-0.0404 s against
    /// 0.0432-0.0441 s with the AVX-512 copy (best of 31 alternated runs, twice, on a Zen 5
    /// AMD EPYC; the integration loop in AVX-512 both times).
    pub fn detect() -> Isa {
        if isa::avx512() {
            Isa::Avx512
        } else if isa::avx2() {
            Isa::Avx2
        } else {
            Isa::Baseline
        }
    }

    /// Whether 256-bit (or wider) registers are in use.
    #[cfg(target_arch = "x86_64")]
    pub fn is_wide(self) -> bool {
        self != Isa::Baseline
    }

    /// [`Coefficients::derivative_into`] compiled for this instruction set.
    #[inline(always)]
    pub fn derivative_into<T: Kernels>(
        self,
        c: &Coefficients<T>,
        height: &[T; 4],
        rate: &[T; 4],
        y: &[T; STATE_LEN],
        out: &mut [T; STATE_LEN],
    ) {
        T::derivative_into(self, c, height, rate, y, out)
    }

    /// [`Coefficients::derivative_at_stage_into`] of one vehicle compiled for this
    /// instruction set.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn derivative_at_stage_into(
        self,
        c: &Coefficients<f64>,
        height: &[f64; 4],
        rate: &[f64; 4],
        y: &[f64; STATE_LEN],
        a: f64,
        k: &[f64; STATE_LEN],
        out: &mut [f64; STATE_LEN],
    ) {
        #[cfg(target_arch = "x86_64")]
        if self.is_wide() {
            // SAFETY: the instruction set was detected on this processor (AVX-512 implies
            // AVX2).
            return unsafe { one_vehicle::derivative_at_stage_avx2(c, height, rate, y, a, k, out) };
        }
        one_vehicle::derivative_at_stage(c, height, rate, y, a, k, out)
    }

    /// [`tangent_into`] compiled for this instruction set.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn tangent_into<T: TangentKernels>(
        self,
        c: &Coefficients<T>,
        height: &[T; 4],
        rate: &[T; 4],
        y: &[T; STATE_LEN],
        v: &[T; STATE_LEN],
        f_out: &mut [T; STATE_LEN],
        jv_out: &mut [T; STATE_LEN],
    ) {
        T::tangent_into(self, c, height, rate, y, v, f_out, jv_out)
    }

    /// [`Coefficients::tyre_forces`] of one vehicle compiled for this instruction set
    /// (256-bit registers at most: the four corners side by side).
    #[inline(always)]
    pub fn tyre_forces(
        self,
        c: &Coefficients<f64>,
        height: &[f64; 4],
        rate: &[f64; 4],
        y: &[f64; STATE_LEN],
    ) -> [f64; 4] {
        #[cfg(target_arch = "x86_64")]
        if self.is_wide() {
            // SAFETY: the instruction set was detected on this processor.
            return unsafe { one_vehicle::tyre_forces_avx2(c, height, rate, y) };
        }
        one_vehicle::tyre_forces(c, height, rate, y)
    }

    /// [`Coefficients::linearize_into`] of one vehicle compiled for this instruction set
    /// (256-bit registers at most: the tangent path serves one vehicle at a time).
    #[inline(always)]
    pub fn linearize_into(
        self,
        c: &Coefficients<f64>,
        height: &[f64; 4],
        rate: &[f64; 4],
        y: &[f64; STATE_LEN],
        out: &mut [f64; STATE_LEN],
        factors: &mut Factors,
    ) {
        #[cfg(target_arch = "x86_64")]
        if self.is_wide() {
            // SAFETY: the instruction set was detected on this processor (AVX-512 implies
            // AVX2).
            return unsafe { one_vehicle::linearize_avx2(c, height, rate, y, out, factors) };
        }
        one_vehicle::linearize(c, height, rate, y, out, factors)
    }

    /// [`jvps_into`] compiled for this instruction set (256-bit registers at most: one
    /// vehicle's four corners side by side).
    #[inline(always)]
    pub fn jvps_into(
        self,
        c: &Coefficients<f64>,
        f: &Factors,
        vs: &[VehicleState],
        out: &mut [VehicleState],
    ) {
        #[cfg(target_arch = "x86_64")]
        if self.is_wide() {
            // SAFETY: the instruction set was detected on this processor (AVX-512 implies
            // AVX2).
            return unsafe { one_vehicle::jvps_avx2(c, f, vs, out) };
        }
        one_vehicle::jvps(c, f, vs, out)
    }
}

/// `f(y)` into `f_out` and `J v` into `jv_out` from one linearisation (lanes of
/// vehicles, for the tangent dynamics in lanes); the bits of
/// [`Isa::linearize_into`] followed by the vehicle's own `J v`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn tangent_into<T: Lane>(
    c: &Coefficients<T>,
    height: &[T; 4],
    rate: &[T; 4],
    y: &[T; STATE_LEN],
    v: &[T; STATE_LEN],
    f_out: &mut [T; STATE_LEN],
    jv_out: &mut [T; STATE_LEN],
) {
    let mut factors = Factors::zero();
    c.linearize_into(height, rate, y, f_out, &mut factors);
    jvp_into(c, &factors, v, jv_out);
}

/// The lane types of the model's right-hand side: one vehicle (`f64`), and four or eight
/// vehicles side by side (`Pack`). For each, the right-hand side's copies for every
/// instruction set are ordinary functions of this crate, compiled here once: programs that
/// use the model call them instead of compiling them again for themselves, as they would
/// functions generic over the lane type.
pub(super) trait Kernels: Lane {
    /// [`Coefficients::derivative_into`] compiled for `isa`.
    fn derivative_into(
        isa: Isa,
        c: &Coefficients<Self>,
        height: &[Self; 4],
        rate: &[Self; 4],
        y: &[Self; STATE_LEN],
        out: &mut [Self; STATE_LEN],
    );
}

/// One vehicle: the AVX2 copy wherever 256-bit registers are in use ([`Isa::detect`]).
impl Kernels for f64 {
    #[inline(always)]
    fn derivative_into(
        isa: Isa,
        c: &Coefficients<f64>,
        height: &[f64; 4],
        rate: &[f64; 4],
        y: &[f64; STATE_LEN],
        out: &mut [f64; STATE_LEN],
    ) {
        #[cfg(target_arch = "x86_64")]
        if isa.is_wide() {
            // SAFETY: the instruction set was detected on this processor (AVX-512 implies
            // AVX2).
            return unsafe { one_vehicle::derivative_avx2(c, height, rate, y, out) };
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = isa;
        one_vehicle::derivative(c, height, rate, y, out)
    }
}

/// The lane types of the tangent dynamics in lanes (four or eight vehicles side by side),
/// compiled here once as [`Kernels`] are.
pub(super) trait TangentKernels: Kernels {
    /// [`tangent_into`] compiled for `isa`.
    #[allow(clippy::too_many_arguments)]
    fn tangent_into(
        isa: Isa,
        c: &Coefficients<Self>,
        height: &[Self; 4],
        rate: &[Self; 4],
        y: &[Self; STATE_LEN],
        v: &[Self; STATE_LEN],
        f_out: &mut [Self; STATE_LEN],
        jv_out: &mut [Self; STATE_LEN],
    );
}

/// Copies of one function for instruction sets, never inlined (the callers above choose one
/// at run time): for each `name: baseline`, a plain `fn name`; for each `name: "features"`,
/// an `unsafe fn name` compiled with those target features, whose caller must make sure the
/// processor has them. The signature and body are in braces.
macro_rules! compiled_for {
    ([$($name:ident: $features:tt),+ $(,)?] $function:tt) => {
        $(compiled_for!(@one $name, $features, $function);)+
    };
    (@one $name:ident, baseline, { $(#[$attr:meta])* fn $($signature:tt)* }) => {
        $(#[$attr])*
        #[inline(never)]
        pub(super) fn $name $($signature)*
    };
    (@one $name:ident, $features:literal, { $(#[$attr:meta])* fn $($signature:tt)* }) => {
        $(#[$attr])*
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        #[inline(never)]
        pub(super) unsafe fn $name $($signature)*
    };
}

/// `$body` (of the arguments `$arg: $ty`, where `L` is the lane type) for every instruction
/// set and each `$lane`, in module `$module`: `baseline`, `avx512` and `avx2` copies, and the
/// method `$method` of `$trait` for `$lane` choosing one of them.
macro_rules! kernels {
    ($trait:ident::$method:ident for [$($lane:ty => $module:ident),+ $(,)?]
        $args:tt => $body:expr) => {
        $(kernels!(@one $trait, $method, $lane, $module, $args, $body);)+
    };
    (@one $trait:ident, $method:ident, $lane:ty, $module:ident,
        ($($arg:ident: $ty:ty),+ $(,)?), $body:expr) => {
        mod $module {
            use super::*;

            /// The lane type of this module's copies.
            type L = $lane;

            compiled_for!([baseline: baseline, avx512: "avx512f,avx512vl", avx2: "avx2"] {
                #[allow(clippy::too_many_arguments)]
                fn ($($arg: $ty),+) {
                    $body
                }
            });

            impl $trait for L {
                #[inline(always)]
                fn $method(isa: Isa, $($arg: $ty),+) {
                    // Elsewhere every choice is the baseline.
                    #[cfg(not(target_arch = "x86_64"))]
                    let _ = isa;
                    #[cfg(target_arch = "x86_64")]
                    {
                        // SAFETY: the instruction set was detected on this processor.
                        match isa {
                            Isa::Avx512 => unsafe { return avx512($($arg),+) },
                            Isa::Avx2 => unsafe { return avx2($($arg),+) },
                            Isa::Baseline => {}
                        }
                    }
                    baseline($($arg),+)
                }
            }
        }
    };
}

kernels!(Kernels::derivative_into for [
    Pack<4> => four_vehicles,
    Pack<8> => eight_vehicles,
] (
    c: &Coefficients<L>,
    height: &[L; 4],
    rate: &[L; 4],
    y: &[L; STATE_LEN],
    out: &mut [L; STATE_LEN],
) => c.derivative_into(height, rate, y, out));

kernels!(TangentKernels::tangent_into for [
    Pack<4> => four_vehicles_tangent,
    Pack<8> => eight_vehicles_tangent,
] (
    c: &Coefficients<L>,
    height: &[L; 4],
    rate: &[L; 4],
    y: &[L; STATE_LEN],
    v: &[L; STATE_LEN],
    f_out: &mut [L; STATE_LEN],
    jv_out: &mut [L; STATE_LEN],
) => tangent_into(c, height, rate, y, v, f_out, jv_out));

/// One vehicle's right-hand side (at a state or a stage), tyre forces, linearisation and
/// `J v`: the baseline and AVX2 copies.
mod one_vehicle {
    use super::*;

    compiled_for!([derivative: baseline, derivative_avx2: "avx2"] {
        fn (
            c: &Coefficients<f64>,
            height: &[f64; 4],
            rate: &[f64; 4],
            y: &[f64; STATE_LEN],
            out: &mut [f64; STATE_LEN],
        ) {
            c.derivative_into(height, rate, y, out)
        }
    });

    compiled_for!([derivative_at_stage: baseline, derivative_at_stage_avx2: "avx2"] {
        #[allow(clippy::too_many_arguments)]
        fn (
            c: &Coefficients<f64>,
            height: &[f64; 4],
            rate: &[f64; 4],
            y: &[f64; STATE_LEN],
            a: f64,
            k: &[f64; STATE_LEN],
            out: &mut [f64; STATE_LEN],
        ) {
            c.derivative_at_stage_into(height, rate, y, a, k, out)
        }
    });

    compiled_for!([tyre_forces: baseline, tyre_forces_avx2: "avx2"] {
        fn (
            c: &Coefficients<f64>,
            height: &[f64; 4],
            rate: &[f64; 4],
            y: &[f64; STATE_LEN],
        ) -> [f64; 4] {
            c.tyre_forces(height, rate, y)
        }
    });

    compiled_for!([linearize: baseline, linearize_avx2: "avx2"] {
        fn (
            c: &Coefficients<f64>,
            height: &[f64; 4],
            rate: &[f64; 4],
            y: &[f64; STATE_LEN],
            out: &mut [f64; STATE_LEN],
            factors: &mut Factors,
        ) {
            c.linearize_into(height, rate, y, out, factors)
        }
    });

    compiled_for!([jvps: baseline, jvps_avx2: "avx2"] {
        fn (c: &Coefficients<f64>, f: &Factors, vs: &[VehicleState], out: &mut [VehicleState]) {
            jvps_into(c, f, vs, out)
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::{Params, Seats, TyreContact, Vehicle};

    /// The flags that choose the paper's spring-law copy follow the exponents, corner by
    /// corner (a wrong flag would evaluate other laws as the paper's).
    #[test]
    fn the_paper_law_flags_follow_the_exponents() {
        let flags = |params: Params| {
            let vehicle = Vehicle::new(&params, Seats::all()).unwrap();
            let c = vehicle.coefficients();
            (c.paper_suspensions, c.paper_tyres)
        };
        assert_eq!(flags(Params::default()), (true, true));
        let suspension = Params {
            n_sr: 1.4,
            ..Params::default()
        };
        assert_eq!(flags(suspension), (false, true));
        let tyre = Params {
            n_usf: 1.0,
            ..Params::default()
        };
        assert_eq!(flags(tyre), (true, false));
    }

    /// One vehicle's right-hand side, linearisation and `J v`: the baseline and the detected
    /// instruction sets give the same bits (on a processor without AVX2 both are the
    /// baseline), for every seat count, both spring-law copies and both contact laws, on
    /// states large enough to put tyres in tension and angles past the series limit.
    #[test]
    fn one_vehicle_gets_the_same_bits_from_every_instruction_set() {
        let general = Params {
            n_sf: 1.37,
            n_usr: 1.83,
            ..Params::default()
        };
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut compared = 0;
        for seats in ["", "a", "a,b", "a,b,c", "a,b,c,d"] {
            let seats = Seats::parse(seats).unwrap();
            for params in [Params::default(), general] {
                for law in [TyreContact::Bilateral, TyreContact::Unilateral] {
                    let vehicle = Vehicle::new(&params, seats).unwrap().with_tyre_contact(law);
                    let c = vehicle.coefficients();
                    for scale in [0.01, 0.5] {
                        let mut y = [0.0; STATE_LEN];
                        for v in y.iter_mut().take(2 * seats.dof()) {
                            *v = scale * uniform();
                        }
                        let height: [f64; 4] = std::array::from_fn(|_| 0.06 * uniform());
                        let rate: [f64; 4] = std::array::from_fn(|_| 1.2 * uniform());
                        // Tangent vectors for J v: random in the active components.
                        let vs: Vec<[f64; STATE_LEN]> = (0..3)
                            .map(|_| {
                                let mut v = [0.0; STATE_LEN];
                                for x in v.iter_mut().take(2 * seats.dof()) {
                                    *x = uniform();
                                }
                                v
                            })
                            .collect();
                        // A Runge-Kutta stage `y + a k` of that state.
                        let k: [f64; STATE_LEN] = std::array::from_fn(|i| {
                            if i < 2 * seats.dof() {
                                40.0 * uniform()
                            } else {
                                0.0
                            }
                        });
                        let a = 0.5 * 0.0016;
                        let stage: [f64; STATE_LEN] = std::array::from_fn(|i| y[i] + a * k[i]);
                        let run = |isa: Isa| {
                            let (mut f, mut g) = ([0.0; STATE_LEN], [0.0; STATE_LEN]);
                            let mut factors = Factors::default();
                            isa.derivative_into(c, &height, &rate, &y, &mut f);
                            let (mut at_stage, mut of_stage) = ([0.0; STATE_LEN], [0.0; STATE_LEN]);
                            isa.derivative_at_stage_into(
                                c,
                                &height,
                                &rate,
                                &y,
                                a,
                                &k,
                                &mut at_stage,
                            );
                            isa.derivative_into(c, &height, &rate, &stage, &mut of_stage);
                            assert_eq!(
                                at_stage.map(f64::to_bits),
                                of_stage.map(f64::to_bits),
                                "{seats} {isa:?}: the stage formed as it is read"
                            );
                            assert_ne!(
                                at_stage.map(f64::to_bits),
                                f.map(f64::to_bits),
                                "{seats}: the stage moved the state"
                            );
                            let mut baseline_stage = [0.0; STATE_LEN];
                            Isa::Baseline.derivative_at_stage_into(
                                c,
                                &height,
                                &rate,
                                &y,
                                a,
                                &k,
                                &mut baseline_stage,
                            );
                            assert_eq!(
                                at_stage.map(f64::to_bits),
                                baseline_stage.map(f64::to_bits),
                                "{seats} {isa:?}: the stage against the baseline's"
                            );
                            isa.linearize_into(c, &height, &rate, &y, &mut g, &mut factors);
                            let tyres = isa.tyre_forces(c, &height, &rate, &y);
                            let mut jv = vec![[0.0; STATE_LEN]; vs.len()];
                            isa.jvps_into(c, &factors, &vs, &mut jv);
                            let jv: Vec<[u64; STATE_LEN]> =
                                jv.iter().map(|o| o.map(f64::to_bits)).collect();
                            (f.map(f64::to_bits), g.map(f64::to_bits), factors, tyres, jv)
                        };
                        let (baseline, detected) = (run(Isa::Baseline), run(Isa::detect()));
                        assert_eq!(baseline.4, detected.4, "{seats}: J v");
                        assert_eq!(baseline.0, detected.0, "{seats}: f");
                        assert_eq!(baseline.1, detected.1, "{seats}: f of the linearisation");
                        assert_eq!(baseline.0, baseline.1, "{seats}: both paths' f");
                        assert!(baseline.2 == detected.2, "{seats}: factors");
                        let tyres =
                            |r: &([u64; STATE_LEN], _, _, [f64; 4], _)| r.3.map(f64::to_bits);
                        assert_eq!(tyres(&baseline), tyres(&detected), "{seats}: tyre forces");
                        compared += 1;
                    }
                }
            }
        }
        assert_eq!(compared, 5 * 2 * 2 * 2);
    }
}

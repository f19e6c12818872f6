//! The right-hand side for real states, written once for any [`Lane`] type: `f64` for one
//! vehicle, [`Pack`](ridechaos_core::lanes::Pack) for several vehicles advanced in
//! lock-step, one per lane. The operations and their order are those of the generic scalar
//! reference in `model.rs` (whose dual numbers check the tangent model), so the lanes
//! reproduce one vehicle's bytes and the fast path reproduces the reference's. Evaluated
//! with [`Factors`], it also records the derivatives of its nonlinear terms for the
//! hand-written tangent-linear model of `tangent.rs`.

use ridechaos_core::lanes::Lane;

use super::contact::TyreContact;
use super::model::{Power, STATE_LEN};
use super::tangent::Factors;
use super::trig;

/// The root a force law and its slope share: `sqrt|x|` for the 1.5 law, `sqrt(sqrt|x|)` for
/// the 1.25 law (`|x|^(n-1)` both), computed once so that the linearisation does not take
/// it twice; `x` itself (unused) for the other laws.
#[inline(always)]
fn law_root<T: Lane>(power: Power, x: T) -> T {
    match power {
        Power::OneAndHalf => x.abs().sqrt(),
        Power::OneAndQuarter => x.abs().sqrt().sqrt(),
        Power::Linear | Power::General(_) => x,
    }
}

/// `sgn(x) |x|^n` lane by lane, as [`Power::signed_pow`] computes it, given
/// `root = law_root(power, x)`.
#[inline(always)]
fn signed_pow<T: Lane>(power: Power, x: T, root: T) -> T {
    match power {
        Power::Linear => x,
        Power::OneAndHalf | Power::OneAndQuarter => x.zero_where_below(f64::MIN_POSITIVE, x * root),
        Power::General(n) => x.map(|v| Power::General(n).signed_pow(v)),
    }
}

/// The derivative of [`signed_pow`]: `n |x|^(n-1)`, zero where `signed_pow` is zero (as
/// the dual numbers of [`Power::signed_pow`] give it), given `root = law_root(power, x)`.
#[inline(always)]
fn signed_pow_slope<T: Lane>(power: Power, x: T, root: T) -> T {
    let slope = match power {
        Power::Linear => return T::splat(1.0),
        Power::OneAndHalf => T::splat(1.5) * root,
        Power::OneAndQuarter => T::splat(1.25) * root,
        Power::General(n) => x.map(|v| n * v.abs().powf(n - 1.0)),
    };
    x.zero_where_below(f64::MIN_POSITIVE, slope)
}

/// As [`TyreContact::transmitted`] for the tyre force `spring_damper`: `value` (the force
/// or one of its derivatives) where the tyre transmits, zero where a unilateral tyre would
/// pull.
#[inline(always)]
fn transmitted<T: Lane>(law: TyreContact, spring_damper: T, value: T) -> T {
    match law {
        TyreContact::Bilateral => value,
        TyreContact::Unilateral => spring_damper.select_negative(value, T::splat(0.0)),
    }
}

/// A state as the right-hand side reads it: `y` itself, or a Runge-Kutta stage `y + a k`
/// formed component by component as it is read.
#[derive(Clone, Copy)]
enum StateRead<'a, T> {
    Plain(&'a [T; STATE_LEN]),
    Stage {
        y: &'a [T; STATE_LEN],
        a: f64,
        k: &'a [T; STATE_LEN],
    },
}

/// A state's components as the right-hand side reads them: seat displacements and
/// velocities (one per occupied seat), then body and wheel displacements and velocities
/// (`z_s, phi, theta` and the four wheels).
#[derive(Clone, Copy)]
struct Components<'a, T> {
    seat_q: &'a [T],
    seat_v: &'a [T],
    q: &'a [T],
    v: &'a [T],
}

/// The spring laws of the four corners as the right-hand side reads them: corner by corner,
/// so that constant laws fold their dispatch even where the corner loop does not unroll.
trait SpringLaws: Copy {
    /// The suspension law of corner `j`.
    fn suspension(self, j: usize) -> Power;
    /// The tyre law of corner `j`.
    fn tyre(self, j: usize) -> Power;
}

/// The paper's spring laws, as constants: x sqrt|x| suspensions, x sqrt(sqrt|x|) tyres.
#[derive(Clone, Copy)]
pub(super) struct PaperLaws;

impl PaperLaws {
    pub(super) const SUSPENSION: [Power; 4] = [Power::OneAndHalf; 4];
    pub(super) const TYRE: [Power; 4] = [Power::OneAndQuarter; 4];
}

impl SpringLaws for PaperLaws {
    #[inline(always)]
    fn suspension(self, _: usize) -> Power {
        Power::OneAndHalf
    }
    #[inline(always)]
    fn tyre(self, _: usize) -> Power {
        Power::OneAndQuarter
    }
}

/// Any spring laws, read from the coefficients.
#[derive(Clone, Copy)]
struct GivenLaws<'a> {
    suspension: &'a [Power; 4],
    tyre: &'a [Power; 4],
}

impl SpringLaws for GivenLaws<'_> {
    #[inline(always)]
    fn suspension(self, j: usize) -> Power {
        self.suspension[j]
    }
    #[inline(always)]
    fn tyre(self, j: usize) -> Power {
        self.tyre[j]
    }
}

/// The model's constants, one lane per vehicle: seats (occupied first, zero-padded) and
/// corners (fl, fr, rl, rr). Spring laws are shared by the lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Coefficients<T> {
    pub seats: usize,
    pub tyre_contact: TyreContact,
    pub seat_x: [T; 4],
    pub seat_y: [T; 4],
    pub seat_stiffness: [T; 4],
    pub seat_damping: [T; 4],
    pub seat_inv_mass: [T; 4],
    pub seat_weight: [T; 4],
    pub corner_x: [T; 4],
    pub corner_y: [T; 4],
    pub suspension_coefficient: [T; 4],
    pub suspension_deflection: [T; 4],
    pub suspension_power: [Power; 4],
    pub damping_rebound: [T; 4],
    pub damping_compression: [T; 4],
    pub tyre_coefficient: [T; 4],
    pub tyre_deflection: [T; 4],
    pub tyre_power: [Power; 4],
    pub tyre_damping: [T; 4],
    /// Whether `suspension_power` is the paper's ([`PaperLaws::SUSPENSION`]), set with the
    /// laws: each evaluation tests this flag instead of comparing the arrays.
    pub paper_suspensions: bool,
    /// Whether `tyre_power` is the paper's ([`PaperLaws::TYRE`]), likewise.
    pub paper_tyres: bool,
    pub inv_unsprung_mass: [T; 4],
    pub inv_m_s: T,
    pub inv_i_phi: T,
    pub inv_i_theta: T,
    pub g: T,
}

impl Coefficients<f64> {
    /// Whether `other` can share lanes with `self`: same seats and spring laws.
    pub fn lanes_with(&self, other: &Self) -> bool {
        self.seats == other.seats
            && self.tyre_contact == other.tyre_contact
            && self.suspension_power == other.suspension_power
            && self.tyre_power == other.tyre_power
    }

    /// The lanes of `vehicles` (which must all share lanes with the first; lanes beyond
    /// `vehicles.len()` repeat the last).
    pub fn pack<T: Lane>(vehicles: &[&Coefficients<f64>]) -> Coefficients<T> {
        let last = vehicles.len() - 1;
        let of = |k: usize| vehicles[k.min(last)];
        let one = |f: &dyn Fn(&Coefficients<f64>) -> f64| T::from_lanes(|k| f(of(k)));
        let four = |f: &dyn Fn(&Coefficients<f64>) -> [f64; 4]| {
            std::array::from_fn(|j| T::from_lanes(|k| f(of(k))[j]))
        };
        let c = vehicles[0];
        Coefficients {
            seats: c.seats,
            tyre_contact: c.tyre_contact,
            seat_x: four(&|c| c.seat_x),
            seat_y: four(&|c| c.seat_y),
            seat_stiffness: four(&|c| c.seat_stiffness),
            seat_damping: four(&|c| c.seat_damping),
            seat_inv_mass: four(&|c| c.seat_inv_mass),
            seat_weight: four(&|c| c.seat_weight),
            corner_x: four(&|c| c.corner_x),
            corner_y: four(&|c| c.corner_y),
            suspension_coefficient: four(&|c| c.suspension_coefficient),
            suspension_deflection: four(&|c| c.suspension_deflection),
            suspension_power: c.suspension_power,
            damping_rebound: four(&|c| c.damping_rebound),
            damping_compression: four(&|c| c.damping_compression),
            tyre_coefficient: four(&|c| c.tyre_coefficient),
            tyre_deflection: four(&|c| c.tyre_deflection),
            tyre_power: c.tyre_power,
            tyre_damping: four(&|c| c.tyre_damping),
            paper_suspensions: c.paper_suspensions,
            paper_tyres: c.paper_tyres,
            inv_unsprung_mass: four(&|c| c.inv_unsprung_mass),
            inv_m_s: one(&|c| c.inv_m_s),
            inv_i_phi: one(&|c| c.inv_i_phi),
            inv_i_theta: one(&|c| c.inv_i_theta),
            g: one(&|c| c.g),
        }
    }

    /// Numbers with the signs, zeros included, of the forces [`Self::tyre_forces`] gives
    /// (the tyre extensions), where the extensions decide those signs without the force law;
    /// `None` elsewhere.
    ///
    /// Under the paper's tyre law the spring force `k sgn(e) |e|^(5/4)` of an extension `e`
    /// exceeds `k |e| E^(1/4)` wherever `|e| >= E`; where that bound exceeds twice the damping
    /// force `|c (v - r)|`, the computed force (rounding errors of a few ulps, far below the
    /// margins) is nonzero with the sign of `e`, and its two square roots are not needed.
    #[inline(always)]
    pub fn tyre_force_signs(
        &self,
        road_height: &[f64; 4],
        road_rate: &[f64; 4],
        y: &[f64; STATE_LEN],
    ) -> Option<[f64; 4]> {
        /// `E` (m), and a constant below `E^(1/4)` = 0.031623.
        const DECISIVE_EXTENSION: f64 = 1e-6;
        const QUARTER_POWER_BELOW: f64 = 0.0316;
        if !self.paper_tyres {
            return None;
        }
        let wheel = self.seats + 3;
        let dof = self.seats + 7;
        // One bounds check per block of four, and `&` rather than `&&`: no branch per wheel.
        let wheels = &y[wheel..wheel + 4];
        let rates = &y[dof + wheel..dof + wheel + 4];
        let mut extensions = [0.0; 4];
        let mut decided = true;
        for (j, e) in extensions.iter_mut().enumerate() {
            let (extension, damping) = self.tyre_extension_and_damping(
                j,
                wheels[j],
                rates[j],
                road_height[j],
                road_rate[j],
            );
            let spring_bound = self.tyre_coefficient[j] * extension.abs() * QUARTER_POWER_BELOW;
            decided &=
                (extension.abs() >= DECISIVE_EXTENSION) & (spring_bound > 2.0 * damping.abs());
            *e = extension;
        }
        decided.then_some(extensions)
    }
}

impl<T: Lane> Coefficients<T> {
    /// `f(t, y)` given the road heights and rates under the tyres at `t`, written into
    /// `out` (every slot: those beyond `2 dof` are zero).
    #[inline(always)]
    pub fn derivative_into(
        &self,
        road_height: &[T; 4],
        road_rate: &[T; 4],
        y: &[T; STATE_LEN],
        out: &mut [T; STATE_LEN],
    ) {
        self.evaluate(road_height, road_rate, StateRead::Plain(y), out, None)
    }

    /// `f(t, y + a k)`: [`Self::derivative_into`] at a Runge-Kutta stage, whose state is
    /// formed as it is read (the operations of `State::add_scaled_into`, the same bits),
    /// instead of being written to memory and read back.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn derivative_at_stage_into(
        &self,
        road_height: &[T; 4],
        road_rate: &[T; 4],
        y: &[T; STATE_LEN],
        a: f64,
        k: &[T; STATE_LEN],
        out: &mut [T; STATE_LEN],
    ) {
        self.evaluate(
            road_height,
            road_rate,
            StateRead::Stage { y, a, k },
            out,
            None,
        )
    }

    /// [`Self::derivative_into`], recording into `factors` the derivatives of the nonlinear
    /// terms that the tangent-linear model (`tangent.rs`) needs; `out` has the same bits.
    #[inline(always)]
    pub fn linearize_into(
        &self,
        road_height: &[T; 4],
        road_rate: &[T; 4],
        y: &[T; STATE_LEN],
        out: &mut [T; STATE_LEN],
        factors: &mut Factors<T>,
    ) {
        self.evaluate(
            road_height,
            road_rate,
            StateRead::Plain(y),
            out,
            Some(factors),
        )
    }

    #[inline(always)]
    fn evaluate(
        &self,
        road_height: &[T; 4],
        road_rate: &[T; 4],
        y: StateRead<'_, T>,
        out: &mut [T; STATE_LEN],
        factors: Option<&mut Factors<T>>,
    ) {
        // One copy per seat count, and one for the paper's spring laws (no dispatch per
        // corner).
        if self.has_paper_laws() {
            self.evaluate_with_laws(PaperLaws, road_height, road_rate, y, out, factors)
        } else {
            let laws = self.given_laws();
            self.evaluate_with_laws(laws, road_height, road_rate, y, out, factors)
        }
    }

    /// Whether every corner has the paper's spring laws.
    #[inline(always)]
    fn has_paper_laws(&self) -> bool {
        self.paper_suspensions && self.paper_tyres
    }

    /// The spring laws of the coefficients, read corner by corner.
    #[inline(always)]
    fn given_laws(&self) -> GivenLaws<'_> {
        GivenLaws {
            suspension: &self.suspension_power,
            tyre: &self.tyre_power,
        }
    }

    /// The force (N, positive pulling the wheel down) each tyre transmits, fl, fr, rl, rr,
    /// as the right-hand side computes it, given the road under the tyres.
    #[inline(always)]
    pub fn tyre_forces(
        &self,
        road_height: &[T; 4],
        road_rate: &[T; 4],
        y: &[T; STATE_LEN],
    ) -> [T; 4] {
        // The paper's law as a constant (no dispatch per corner), as in `evaluate`.
        if self.paper_tyres {
            self.tyre_forces_with(PaperLaws, road_height, road_rate, y)
        } else {
            self.tyre_forces_with(self.given_laws(), road_height, road_rate, y)
        }
    }

    /// [`Self::tyre_forces`] with these tyre laws (a plain loop: the corners vectorise).
    #[inline(always)]
    fn tyre_forces_with(
        &self,
        laws: impl SpringLaws,
        road_height: &[T; 4],
        road_rate: &[T; 4],
        y: &[T; STATE_LEN],
    ) -> [T; 4] {
        let wheel = self.seats + 3;
        let dof = self.seats + 7;
        let mut forces = [T::splat(0.0); 4];
        for (j, force) in forces.iter_mut().enumerate() {
            let (q, v) = (y[wheel + j], y[dof + wheel + j]);
            let (_, _, spring_damper) =
                self.tyre_law(laws.tyre(j), j, q, v, road_height[j], road_rate[j]);
            *force = transmitted(self.tyre_contact, spring_damper, spring_damper);
        }
        forces
    }

    /// The extension (m) of the tyre of corner `j`, its [`law_root`], and its spring-damper
    /// force (N, positive pulling the wheel down) before the contact law, for the wheel at
    /// displacement `q` (m) and velocity `v` (m/s) over a road of height `height` (m) rising
    /// at `rate` (m/s).
    #[inline(always)]
    fn tyre_law(&self, power: Power, j: usize, q: T, v: T, height: T, rate: T) -> (T, T, T) {
        let (extension, damping) = self.tyre_extension_and_damping(j, q, v, height, rate);
        let root = law_root(power, extension);
        let spring_damper = signed_pow(power, extension, root) * self.tyre_coefficient[j] + damping;
        (extension, root, spring_damper)
    }

    /// The extension (m) of the tyre of corner `j` and its damping force (N, positive
    /// pulling the wheel down), arguments as for [`Self::tyre_law`].
    #[inline(always)]
    fn tyre_extension_and_damping(&self, j: usize, q: T, v: T, height: T, rate: T) -> (T, T) {
        (
            q - height - self.tyre_deflection[j],
            (v - rate) * self.tyre_damping[j],
        )
    }

    /// The right-hand side with these spring laws, one copy per seat count.
    #[inline(always)]
    fn evaluate_with_laws(
        &self,
        laws: impl SpringLaws,
        road_height: &[T; 4],
        road_rate: &[T; 4],
        y: StateRead<'_, T>,
        out: &mut [T; STATE_LEN],
        factors: Option<&mut Factors<T>>,
    ) {
        match self.seats {
            0 => self.evaluate_with_seats::<0>(laws, road_height, road_rate, y, out, factors),
            1 => self.evaluate_with_seats::<1>(laws, road_height, road_rate, y, out, factors),
            2 => self.evaluate_with_seats::<2>(laws, road_height, road_rate, y, out, factors),
            3 => self.evaluate_with_seats::<3>(laws, road_height, road_rate, y, out, factors),
            _ => self.evaluate_with_seats::<4>(laws, road_height, road_rate, y, out, factors),
        }
    }

    /// The right-hand side for `NP` occupied seats, recording into `factors` if given.
    #[inline(always)]
    fn evaluate_with_seats<const NP: usize>(
        &self,
        laws: impl SpringLaws,
        road_height: &[T; 4],
        road_rate: &[T; 4],
        y: StateRead<'_, T>,
        out: &mut [T; STATE_LEN],
        factors: Option<&mut Factors<T>>,
    ) {
        let dof = 7 + NP;
        match y {
            // Read in place (the lanes' wide values then feed the arithmetic straight from
            // memory; copies would spill).
            StateRead::Plain(y) => {
                let state = Components {
                    seat_q: &y[..NP],
                    seat_v: &y[dof..dof + NP],
                    q: &y[NP..NP + 7],
                    v: &y[dof + NP..dof + NP + 7],
                };
                self.evaluate_components::<NP>(laws, road_height, road_rate, state, out, factors)
            }
            // Formed here (the loops unroll: constant indices, values in registers).
            StateRead::Stage { y, a, k } => {
                let a = T::splat(a);
                let at = |i: usize| y[i] + a * k[i];
                let seat_q: [T; NP] = std::array::from_fn(&at);
                let seat_v: [T; NP] = std::array::from_fn(|s| at(dof + s));
                let q: [T; 7] = std::array::from_fn(|i| at(NP + i));
                let v: [T; 7] = std::array::from_fn(|i| at(dof + NP + i));
                let state = Components {
                    seat_q: &seat_q,
                    seat_v: &seat_v,
                    q: &q,
                    v: &v,
                };
                self.evaluate_components::<NP>(laws, road_height, road_rate, state, out, factors)
            }
        }
    }

    /// The right-hand side for `NP` occupied seats from the state's components.
    ///
    /// One vehicle's derivative is computed into a local array and stored whole at the
    /// end: with no store to `out` between its computations, LLVM vectorises them across
    /// the corners (AVX2: 273 instructions per evaluation at a stage instead of 333, 238 at
    /// a state instead of 278; about 10 % off a trajectory). Lanes write `out` as they go:
    /// a local array of wide values spills (a sweep in eight lanes took 20-90 % longer under
    /// AVX-512, 24 points in four lanes 8 % longer under AVX2).
    #[inline(always)]
    fn evaluate_components<const NP: usize>(
        &self,
        laws: impl SpringLaws,
        road_height: &[T; 4],
        road_rate: &[T; 4],
        state: Components<'_, T>,
        out: &mut [T; STATE_LEN],
        factors: Option<&mut Factors<T>>,
    ) {
        if T::LANES == 1 {
            let mut local = [T::splat(0.0); STATE_LEN];
            self.derivative_of_components::<NP>(
                laws,
                road_height,
                road_rate,
                state,
                &mut local,
                factors,
            );
            *out = local;
        } else {
            self.derivative_of_components::<NP>(laws, road_height, road_rate, state, out, factors);
        }
    }

    /// The body of [`Self::evaluate_components`], writing each slot of `out` where its
    /// value is computed.
    #[inline(always)]
    fn derivative_of_components<const NP: usize>(
        &self,
        laws: impl SpringLaws,
        road_height: &[T; 4],
        road_rate: &[T; 4],
        state: Components<'_, T>,
        out: &mut [T; STATE_LEN],
        mut factors: Option<&mut Factors<T>>,
    ) {
        let np = NP;
        let dof = 7 + np;
        let zero = T::splat(0.0);
        let Components {
            seat_q,
            seat_v,
            q,
            v,
        } = state;
        let ((sin_phi, cos_phi), (sin_theta, cos_theta)) = trig::sin_cos_two_lanes(q[1], q[2]);
        let roll_rate = cos_phi * v[1];
        let pitch_rate = cos_theta * v[2];
        // Vertical displacement and velocity of the body point (x, y) (a macro: a closure is
        // not always inlined into the wider lanes).
        macro_rules! point {
            ($x:expr, $y:expr) => {
                (
                    q[0] + sin_phi * $y - sin_theta * $x,
                    v[0] + roll_rate * $y - pitch_rate * $x,
                )
            };
        }
        // Generalised forces on the body: heave, sum F y (roll), sum -F x (pitch).
        let mut heave = zero;
        let mut roll = zero;
        let mut pitch = zero;
        // Each slot of `out` is written once, where its value is computed (the loops over
        // seats and corners unroll, so every index is a constant): velocities, seat, body
        // and wheel accelerations, zeros from 2 dof on.
        for slot in &mut out[2 * dof..] {
            *slot = zero;
        }
        for (i, slot) in out[np..np + 3].iter_mut().enumerate() {
            *slot = v[i];
        }
        for s in 0..np {
            out[s] = seat_v[s];
            let (disp, vel) = point!(self.seat_x[s], self.seat_y[s]);
            let elastic = (seat_q[s] - disp) * self.seat_stiffness[s]
                + (seat_v[s] - vel) * self.seat_damping[s];
            out[dof + s] = -elastic * self.seat_inv_mass[s];
            let on_body = elastic - self.seat_weight[s];
            heave = heave + on_body;
            roll = roll + on_body * self.seat_y[s];
            pitch = pitch - on_body * self.seat_x[s];
        }
        for j in 0..4 {
            out[np + 3 + j] = v[3 + j];
            let (disp, vel) = point!(self.corner_x[j], self.corner_y[j]);
            let extension_rate = vel - v[3 + j];
            let damping = extension_rate
                .select_nonnegative(self.damping_rebound[j], self.damping_compression[j]);
            let extension = disp - q[3 + j] - self.suspension_deflection[j];
            let suspension_power = laws.suspension(j);
            let suspension_root = law_root(suspension_power, extension);
            let suspension = signed_pow(suspension_power, extension, suspension_root)
                * self.suspension_coefficient[j]
                + extension_rate * damping;
            heave = heave - suspension;
            roll = roll - suspension * self.corner_y[j];
            pitch = pitch + suspension * self.corner_x[j];
            let tyre_power = laws.tyre(j);
            let (tyre_extension, tyre_root, spring_damper) = self.tyre_law(
                tyre_power,
                j,
                q[3 + j],
                v[3 + j],
                road_height[j],
                road_rate[j],
            );
            let tyre = transmitted(self.tyre_contact, spring_damper, spring_damper);
            out[dof + np + 3 + j] = (suspension - tyre) * self.inv_unsprung_mass[j] - self.g;
            if let Some(f) = factors.as_deref_mut() {
                f.suspension_stiffness[j] =
                    signed_pow_slope(suspension_power, extension, suspension_root)
                        * self.suspension_coefficient[j];
                f.suspension_damping[j] = damping;
                let law = self.tyre_contact;
                f.tyre_stiffness[j] = transmitted(
                    law,
                    spring_damper,
                    signed_pow_slope(tyre_power, tyre_extension, tyre_root)
                        * self.tyre_coefficient[j],
                );
                f.tyre_damping[j] = transmitted(law, spring_damper, self.tyre_damping[j]);
            }
        }
        if let Some(f) = factors {
            f.cos_phi = cos_phi;
            f.cos_theta = cos_theta;
            f.roll_rate_by_roll = -(sin_phi * v[1]);
            f.pitch_rate_by_pitch = -(sin_theta * v[2]);
            f.roll_moment_by_roll = -(roll * sin_phi);
            f.pitch_moment_by_pitch = -(pitch * sin_theta);
        }
        out[dof + np] = heave * self.inv_m_s - self.g;
        out[dof + np + 1] = roll * cos_phi * self.inv_i_phi;
        out[dof + np + 2] = pitch * cos_theta * self.inv_i_theta;
    }
}

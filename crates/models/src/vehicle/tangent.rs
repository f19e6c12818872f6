//! The vehicle's tangent-linear model, written by hand: the right-hand side records the
//! derivatives of its nonlinear terms ([`Factors`]) in the pass that computes `f`, and every
//! tangent vector `v` then costs only the linear combination `J v` of those factors.
//!
//! Conventions are the right-hand side's (`equations.rs`): each damper's coefficient is the
//! one its branch takes (the switch itself has no derivative), `sgn(u)|u|^n` has derivative
//! `n |u|^(n-1)` (zero where the force law is zero), and a unilateral tyre off the road
//! transmits nothing, so its row has no tyre terms.

use ridechaos_core::lanes::Lane;

use super::equations::Coefficients;
use super::isa::Isa;
use super::model::{VehicleState, STATE_LEN};

/// The derivatives of the right-hand side's nonlinear terms at one state (one lane per
/// vehicle), per corner fl, fr, rl, rr where indexed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Factors<T = f64> {
    pub cos_phi: T,
    pub cos_theta: T,
    /// `d(cos(phi) phi')/d phi = -sin(phi) phi'` (1/s).
    pub roll_rate_by_roll: T,
    /// `-sin(theta) theta'` (1/s).
    pub pitch_rate_by_pitch: T,
    /// `d(M_roll cos(phi))/d phi` through the cosine: `-M_roll sin(phi)` (N m).
    pub roll_moment_by_roll: T,
    /// `-M_pitch sin(theta)` (N m).
    pub pitch_moment_by_pitch: T,
    /// Suspension force per unit extension (N/m).
    pub suspension_stiffness: [T; 4],
    /// Damper coefficient of the branch taken (N s/m).
    pub suspension_damping: [T; 4],
    /// Tyre force per unit wheel displacement (N/m), zero while the tyre transmits nothing.
    pub tyre_stiffness: [T; 4],
    /// Tyre force per unit wheel velocity (N s/m), zero while the tyre transmits nothing.
    pub tyre_damping: [T; 4],
}

/// The Jacobian `J(t, y) = df/dy` of the vehicle at one `(t, y)`, from
/// [`FullVehicle::linearize`](super::FullVehicle::linearize): apply it to tangent vectors
/// with [`VehicleLinearization::jvp`].
#[derive(Debug, Clone, Copy)]
pub struct VehicleLinearization<'a> {
    coefficients: &'a Coefficients<f64>,
    factors: Factors,
    /// The instruction set `J v` is compiled for (the same bits on every one).
    isa: Isa,
}

impl<'a> VehicleLinearization<'a> {
    pub(super) fn new(coefficients: &'a Coefficients<f64>, factors: Factors, isa: Isa) -> Self {
        VehicleLinearization {
            coefficients,
            factors,
            isa,
        }
    }

    /// `J v`; components from `2 dof` on are zero.
    pub fn jvp(&self, v: &VehicleState) -> VehicleState {
        let mut out = [0.0; STATE_LEN];
        self.jvps(std::slice::from_ref(v), std::slice::from_mut(&mut out));
        out
    }

    /// `out[i] = J vs[i]` for every `i` (as many as the shorter slice holds).
    pub fn jvps(&self, vs: &[VehicleState], out: &mut [VehicleState]) {
        self.isa
            .jvps_into(self.coefficients, &self.factors, vs, out)
    }
}

/// `out[i] = J vs[i]` for the Jacobian whose nonlinear terms are `f`, one vehicle, every `i`
/// (as many as the shorter slice holds).
#[inline(always)]
pub(super) fn jvps_into(
    c: &Coefficients<f64>,
    f: &Factors,
    vs: &[VehicleState],
    out: &mut [VehicleState],
) {
    for (v, o) in vs.iter().zip(out) {
        jvp_into(c, f, v, o);
    }
}

impl<T: Lane> Factors<T> {
    /// Every factor zero (to be written by a linearisation).
    pub fn zero() -> Self {
        let zero = T::splat(0.0);
        Factors {
            cos_phi: zero,
            cos_theta: zero,
            roll_rate_by_roll: zero,
            pitch_rate_by_pitch: zero,
            roll_moment_by_roll: zero,
            pitch_moment_by_pitch: zero,
            suspension_stiffness: [zero; 4],
            suspension_damping: [zero; 4],
            tyre_stiffness: [zero; 4],
            tyre_damping: [zero; 4],
        }
    }
}

/// `out = J d` for the Jacobian whose nonlinear terms are `f` (one lane per vehicle, any
/// lane type): what [`VehicleLinearization::jvp`] computes for each lane.
#[inline(always)]
pub(super) fn jvp_into<T: Lane>(
    c: &Coefficients<T>,
    f: &Factors<T>,
    d: &[T; STATE_LEN],
    out: &mut [T; STATE_LEN],
) {
    // One copy per seat count, as for the right-hand side.
    match c.seats {
        0 => jvp_with_seats::<T, 0>(c, f, d, out),
        1 => jvp_with_seats::<T, 1>(c, f, d, out),
        2 => jvp_with_seats::<T, 2>(c, f, d, out),
        3 => jvp_with_seats::<T, 3>(c, f, d, out),
        _ => jvp_with_seats::<T, 4>(c, f, d, out),
    }
}

/// The derivative of the right-hand side in `equations.rs` along `d`, term by term,
/// written into `out` (every slot).
#[inline(always)]
fn jvp_with_seats<T: Lane, const NP: usize>(
    c: &Coefficients<T>,
    f: &Factors<T>,
    d: &[T; STATE_LEN],
    out: &mut [T; STATE_LEN],
) {
    let dof = 7 + NP;
    let dq: [T; 7] = std::array::from_fn(|i| d[NP + i]);
    let dv: [T; 7] = std::array::from_fn(|i| d[dof + NP + i]);
    let d_sin_phi = f.cos_phi * dq[1];
    let d_sin_theta = f.cos_theta * dq[2];
    let d_roll_rate = f.cos_phi * dv[1] + f.roll_rate_by_roll * dq[1];
    let d_pitch_rate = f.cos_theta * dv[2] + f.pitch_rate_by_pitch * dq[2];
    let point = |x: T, y: T| {
        (
            dq[0] + d_sin_phi * y - d_sin_theta * x,
            dv[0] + d_roll_rate * y - d_pitch_rate * x,
        )
    };
    let zero = T::splat(0.0);
    *out = [zero; STATE_LEN];
    let (mut heave, mut roll, mut pitch) = (zero, zero, zero);
    for s in 0..NP {
        let (disp, vel) = point(c.seat_x[s], c.seat_y[s]);
        let elastic = (d[s] - disp) * c.seat_stiffness[s] + (d[dof + s] - vel) * c.seat_damping[s];
        out[dof + s] = -elastic * c.seat_inv_mass[s];
        heave = heave + elastic;
        roll = roll + elastic * c.seat_y[s];
        pitch = pitch - elastic * c.seat_x[s];
    }
    for j in 0..4 {
        let (disp, vel) = point(c.corner_x[j], c.corner_y[j]);
        let suspension = (disp - dq[3 + j]) * f.suspension_stiffness[j]
            + (vel - dv[3 + j]) * f.suspension_damping[j];
        heave = heave - suspension;
        roll = roll - suspension * c.corner_y[j];
        pitch = pitch + suspension * c.corner_x[j];
        let tyre = dq[3 + j] * f.tyre_stiffness[j] + dv[3 + j] * f.tyre_damping[j];
        out[dof + NP + 3 + j] = (suspension - tyre) * c.inv_unsprung_mass[j];
    }
    out[..dof].copy_from_slice(&d[dof..2 * dof]);
    out[dof + NP] = heave * c.inv_m_s;
    out[dof + NP + 1] = (roll * f.cos_phi + f.roll_moment_by_roll * dq[1]) * c.inv_i_phi;
    out[dof + NP + 2] = (pitch * f.cos_theta + f.pitch_moment_by_pitch * dq[2]) * c.inv_i_theta;
}

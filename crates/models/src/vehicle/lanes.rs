//! The right-hand side for real states with the four corners (and the four seats) computed
//! side by side in SIMD lanes. Used when front and rear share their spring exponents
//! (always the case for the paper's parameters); the generic scalar path in `model.rs` is
//! the reference, and tests check that both agree.

use wide::{f64x4, CmpGe};

use super::contact::TyreContact;
use super::model::{Power, VehicleState};
use super::road::WheelInputs;
use super::trig;

/// `sgn(x) |x|^n` lane by lane, for the specialised exponents (`General` takes `powf` per
/// lane).
#[inline(always)]
fn signed_pow(x: f64x4, power: Power) -> f64x4 {
    match power {
        Power::Linear => x,
        Power::OneAndHalf => x * x.abs().sqrt(),
        Power::OneAndQuarter => x * x.abs().sqrt().sqrt(),
        Power::General(n) => f64x4::new(x.to_array().map(|v| v.signum() * v.abs().powf(n))),
    }
}

/// Corner data (fl, fr, rl, rr) and seat data (occupied seats first, zero-padded), one lane
/// each.
#[derive(Debug, Clone, Copy)]
pub(super) struct Lanes {
    pub corner_x: f64x4,
    pub corner_y: f64x4,
    pub suspension_coefficient: f64x4,
    pub suspension_deflection: f64x4,
    pub suspension_power: Power,
    pub damping_rebound: f64x4,
    pub damping_compression: f64x4,
    pub tyre_coefficient: f64x4,
    pub tyre_deflection: f64x4,
    pub tyre_power: Power,
    pub tyre_damping: f64x4,
    pub tyre_contact: TyreContact,
    pub inv_unsprung_mass: f64x4,
    pub seat_x: f64x4,
    pub seat_y: f64x4,
    pub seat_stiffness: f64x4,
    pub seat_damping: f64x4,
    pub seat_inv_mass: f64x4,
    pub seat_weight: f64x4,
    pub seats: usize,
    pub inv_m_s: f64,
    pub inv_i_phi: f64,
    pub inv_i_theta: f64,
    pub g: f64,
}

impl Lanes {
    /// `f(t, y)` given the road inputs at `t`, written into `out` (whose slots beyond the
    /// active ones must already be zero, as they stay).
    #[inline(always)]
    pub fn derivative_into(&self, road: &WheelInputs, y: &VehicleState, out: &mut VehicleState) {
        let np = self.seats;
        let dof = 7 + np;
        let q = |i: usize| y[np + i];
        let v = |i: usize| y[dof + np + i];
        let (sin_phi, cos_phi) = trig::sin_cos(q(1));
        let (sin_theta, cos_theta) = trig::sin_cos(q(2));
        let splat = |x: f64| f64x4::new([x; 4]);
        let (z_s, sp, st) = (splat(q(0)), splat(sin_phi), splat(sin_theta));
        let (v_s, rr, pr) = (splat(v(0)), splat(cos_phi * v(1)), splat(cos_theta * v(2)));

        // Seats: lanes beyond the occupied ones have zero stiffness, damping and weight, so
        // whatever (finite) values they read contributes nothing. Fixed-length copies only:
        // they compile to register moves.
        let seat_q: [f64; 4] = y[..4].try_into().expect("4 slots");
        let seat_v: [f64; 4] = y[dof..dof + 4].try_into().expect("4 slots");
        let seat_disp = z_s + sp * self.seat_y - st * self.seat_x;
        let seat_vel = v_s + rr * self.seat_y - pr * self.seat_x;
        let elastic = (f64x4::new(seat_q) - seat_disp) * self.seat_stiffness
            + (f64x4::new(seat_v) - seat_vel) * self.seat_damping;
        let seat_acc = (f64x4::ZERO - elastic) * self.seat_inv_mass;
        let on_body = elastic - self.seat_weight;

        // Suspensions and tyres.
        let zu = f64x4::new([q(3), q(4), q(5), q(6)]);
        let zu_dot = f64x4::new([v(3), v(4), v(5), v(6)]);
        let disp = z_s + sp * self.corner_y - st * self.corner_x;
        let vel = v_s + rr * self.corner_y - pr * self.corner_x;
        let extension_rate = vel - zu_dot;
        let damping = extension_rate
            .cmp_ge(f64x4::ZERO)
            .blend(self.damping_rebound, self.damping_compression);
        let suspension = signed_pow(
            disp - zu - self.suspension_deflection,
            self.suspension_power,
        ) * self.suspension_coefficient
            + extension_rate * damping;
        let tyre = signed_pow(
            zu - f64x4::new(road.height) - self.tyre_deflection,
            self.tyre_power,
        ) * self.tyre_coefficient
            + (zu_dot - f64x4::new(road.rate)) * self.tyre_damping;
        let tyre = self.tyre_contact.transmitted_lanes(tyre);
        let wheel_acc = (suspension - tyre) * self.inv_unsprung_mass - splat(self.g);

        let body_force = on_body - suspension;
        let heave = body_force.reduce_add();
        let roll = (on_body * self.seat_y - suspension * self.corner_y).reduce_add();
        let pitch = (suspension * self.corner_x - on_body * self.seat_x).reduce_add();

        // Written in order, each fixed-length block overwriting the tail of the previous one:
        // velocities (slots dof..11 of the first block read inactive, zero slots), seat
        // accelerations (padding lanes are zero), body and wheel accelerations.
        out[..11].copy_from_slice(&y[dof..dof + 11]);
        out[dof..dof + 4].copy_from_slice(&seat_acc.to_array());
        out[dof + np] = heave * self.inv_m_s - self.g;
        out[dof + np + 1] = roll * cos_phi * self.inv_i_phi;
        out[dof + np + 2] = pitch * cos_theta * self.inv_i_theta;
        out[dof + np + 3..dof + np + 7].copy_from_slice(&wheel_acc.to_array());
    }
}

//! The nonlinear full-vehicle model with up to four passengers (7 to 11 DOF).
//!
//! # State layout
//! The state has [`STATE_LEN`] = 22 slots. With `p` occupied seats the model has
//! `dof = 7 + p` degrees of freedom; positions occupy slots `0..dof`, velocities
//! `dof..2 dof`, and the remaining slots stay zero. Positions are, in order: the occupied
//! seats' heaves in canonical order `z_a, z_b, z_c, z_d` (m), then `z_s` (m), `phi` (roll,
//! rad, positive lifts the left side), `theta` (pitch, rad, positive lowers the front),
//! `zu_fl, zu_fr, zu_rl, zu_rr` (m). Every coordinate is a deviation from the static
//! equilibrium. Use [`FullVehicle::index_of`] rather than literal indices.

use num_dual::{Dual64, DualNum};
use ridechaos_core::integrate::Integrator;
use ridechaos_core::{Linearized, System};

use super::contact::TyreContact;
use super::equations::{Coefficients, PaperLaws};
use super::isa::Isa;
use super::params::{ParamError, Params};
use super::road::{Road, RoadTable, SineRoad, WheelInputs};
use super::seats::{Seat, Seats};
use super::tangent::{Factors, VehicleLinearization};
use super::trig;

/// Number of `f64` slots in a vehicle state (positions and velocities of 11 DOF).
pub const STATE_LEN: usize = 22;

/// A vehicle state: see the module documentation for the layout.
pub type VehicleState = [f64; STATE_LEN];

/// Names of the body and wheel coordinates, in state order after the seats.
pub(crate) const BODY_NAMES: [&str; 7] =
    ["z_s", "phi", "theta", "zu_fl", "zu_fr", "zu_rl", "zu_rr"];

/// A real scalar or a dual number: the reference right-hand side is written once for both,
/// so its dual numbers give an exact Jacobian-vector product of the same force laws, the
/// independent check of the hand-written tangent model.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// How `sgn(x) |x|^n` is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Power {
    /// `n = 1`.
    Linear,
    /// `n = 1.5`: `x sqrt|x|`.
    OneAndHalf,
    /// `n = 1.25`: `x sqrt(sqrt|x|)`.
    OneAndQuarter,
    /// Any other `n >= 1`: `sgn(x) |x|^n` with `powf`.
    General(f64),
}

impl Power {
    /// The specialised form for `n` when there is one.
    pub fn specialised(n: f64) -> Power {
        if (n - 1.0).abs() < 1e-15 {
            Power::Linear
        } else if (n - 1.5).abs() < 1e-15 {
            Power::OneAndHalf
        } else if (n - 1.25).abs() < 1e-15 {
            Power::OneAndQuarter
        } else {
            Power::General(n)
        }
    }

    /// `sgn(x) |x|^n`, with derivative `n |x|^(n-1)` (0 at `x = 0` for `n > 1`).
    #[inline(always)]
    pub fn signed_pow<T: Scalar>(self, x: T) -> T {
        match self {
            Power::Linear => x,
            _ if x.re().abs() < f64::MIN_POSITIVE => T::from(0.0),
            Power::OneAndHalf => x * x.abs().sqrt(),
            Power::OneAndQuarter => x * x.abs().sqrt().sqrt(),
            Power::General(n) => x.signum() * x.abs().powf(n),
        }
    }
}

/// A nonlinear spring `F = K sgn(u - u0) |u - u0|^n` with `K = 100^(n-1) k` (the paper's
/// cm-based law in SI units) and `u0` the static deflection.
#[derive(Debug, Clone, Copy)]
struct Spring {
    coefficient: f64,
    exponent: f64,
    power: Power,
    static_deflection: f64,
}

impl Spring {
    /// A spring of stiffness `k` (N/m) and exponent `n` carrying `load` (N) at rest.
    fn new(k: f64, n: f64, load: f64, power: Power) -> Self {
        let coefficient = 100f64.powf(n - 1.0) * k;
        Spring {
            coefficient,
            exponent: n,
            power,
            static_deflection: (load / coefficient).powf(1.0 / n),
        }
    }

    /// Force (N) at extension `u` (m) measured from the unloaded-equilibrium zero state.
    #[inline(always)]
    fn force<T: Scalar>(&self, u: T) -> T {
        self.power.signed_pow(u - self.static_deflection) * self.coefficient
    }

    /// Potential energy (J) at extension `u` (m).
    fn energy(&self, u: f64) -> f64 {
        let x = (u - self.static_deflection).abs();
        self.coefficient * x.powf(self.exponent + 1.0) / (self.exponent + 1.0)
    }
}

#[derive(Debug, Clone, Copy)]
struct Passenger {
    seat: Seat,
    x: f64,
    y: f64,
    mass: f64,
    stiffness: f64,
    damping: f64,
}

#[derive(Debug, Clone, Copy)]
struct Corner {
    x: f64,
    y: f64,
    suspension: Spring,
    damping_rebound: f64,
    damping_compression: f64,
    tyre: Spring,
    tyre_damping: f64,
    unsprung_mass: f64,
}

/// Static loads and deflections of one corner, for checks and reports.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CornerStatics {
    /// Load carried by the suspension (N).
    pub suspension_load: f64,
    /// Static suspension deflection (m).
    pub suspension_deflection: f64,
    /// Static tyre deflection (m).
    pub tyre_deflection: f64,
}

/// What one corner carries at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct CornerReading {
    /// Force the road exerts on the tyre (N), positive pushing up (compression).
    pub tyre_load: f64,
    /// Its static value (N).
    pub static_tyre_load: f64,
    /// Suspension extension about the static deflection (m), positive when extended.
    pub suspension_travel: f64,
    /// Whether the tyre is off the road (unilateral contact transmitting no force).
    pub airborne: bool,
}

/// The full-vehicle model of the specification, for a road `R`.
#[derive(Debug, Clone)]
pub struct FullVehicle<R: Road = SineRoad> {
    params: Params,
    seats: Seats,
    road: R,
    dof: usize,
    passengers: Vec<Passenger>,
    corners: [Corner; 4],
    tyre_contact: TyreContact,
    coefficients: Coefficients<f64>,
    road_table: Option<RoadTable>,
    /// The instruction set of the right-hand side (the four corners side by side).
    isa: Isa,
}

/// The paper's model: the full vehicle on the sinusoidal road.
pub type Vehicle = FullVehicle<SineRoad>;

impl Vehicle {
    /// The model for validated `params` with the occupied `seats` on the paper's road.
    pub fn new(params: &Params, seats: Seats) -> Result<Self, ParamError> {
        let road = SineRoad::new(params.amp, params.freq, params.phase_lr, params.phase_fr);
        FullVehicle::with_road(params, seats, road, true)
    }

    /// As [`Vehicle::new`] but always with the general `powf` force law (no exponent
    /// specialisation); for checking the specialised forms.
    pub fn with_general_powers(params: &Params, seats: Seats) -> Result<Self, ParamError> {
        let road = SineRoad::new(params.amp, params.freq, params.phase_lr, params.phase_fr);
        FullVehicle::with_road(params, seats, road, false)
    }
}

impl<R: Road> FullVehicle<R> {
    /// The model on any road. `specialise` picks the fast forms for exponents 1, 1.5, 1.25.
    pub fn with_road(
        params: &Params,
        seats: Seats,
        road: R,
        specialise: bool,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        let p = params;
        let wheelbase = p.a + p.b;
        let half_track = 0.5 * p.s;
        let passengers: Vec<Passenger> = seats
            .iter()
            .map(|seat| {
                let (x, y, mass, stiffness, damping) = match seat {
                    Seat::A => (p.e, -p.f, p.m_a, p.k_a, p.c_a),
                    Seat::B => (p.e, p.f, p.m_b, p.k_b, p.c_b),
                    Seat::C => (-p.h, p.f, p.m_c, p.k_c, p.c_c),
                    Seat::D => (-p.h, -p.f, p.m_d, p.k_d, p.c_d),
                };
                Passenger {
                    seat,
                    x,
                    y,
                    mass,
                    stiffness,
                    damping,
                }
            })
            .collect();
        // Corners fl, fr, rl, rr: position, front/rear data.
        let corner_geometry = [
            (p.a, half_track, true),
            (p.a, -half_track, true),
            (-p.b, half_track, false),
            (-p.b, -half_track, false),
        ];
        let power = |n: f64| {
            if specialise {
                Power::specialised(n)
            } else {
                Power::General(n)
            }
        };
        let corners = corner_geometry.map(|(x, y, front)| {
            // Body weight split by the lever rule, plus each passenger's bilinear share.
            let body_share = if front { p.b } else { p.a } / (2.0 * wheelbase);
            let mut load = p.m_s * p.g * body_share;
            for q in &passengers {
                let longitudinal = if front {
                    (p.b + q.x) / wheelbase
                } else {
                    (p.a - q.x) / wheelbase
                };
                let lateral = if y > 0.0 {
                    (half_track + q.y) / p.s
                } else {
                    (half_track - q.y) / p.s
                };
                load += q.mass * p.g * longitudinal * lateral;
            }
            let (k, n, c_up, c_down, k_t, n_t, c_t, m_u) = if front {
                (
                    p.k_sf, p.n_sf, p.c_suf, p.c_sdf, p.k_usf, p.n_usf, p.c_usf, p.m_uf,
                )
            } else {
                (
                    p.k_sr, p.n_sr, p.c_sur, p.c_sdr, p.k_usr, p.n_usr, p.c_usr, p.m_ur,
                )
            };
            Corner {
                x,
                y,
                suspension: Spring::new(k, n, load, power(n)),
                damping_rebound: c_up,
                damping_compression: c_down,
                tyre: Spring::new(k_t, n_t, load + m_u * p.g, power(n_t)),
                tyre_damping: c_t,
                unsprung_mass: m_u,
            }
        });
        let coefficients = coefficients(params, &passengers, &corners);
        Ok(FullVehicle {
            params: *params,
            seats,
            road,
            dof: seats.dof(),
            passengers,
            corners,
            tyre_contact: TyreContact::Bilateral,
            coefficients,
            road_table: None,
            isa: Isa::detect(),
        })
    }

    /// The same model under the tyre contact law `law` (bilateral by default).
    pub fn with_tyre_contact(mut self, law: TyreContact) -> Self {
        self.tyre_contact = law;
        self.coefficients.tyre_contact = law;
        self
    }

    /// The tyre contact law.
    pub fn tyre_contact(&self) -> TyreContact {
        self.tyre_contact
    }

    /// The parameters the model was built from.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// The occupied seats.
    pub fn seats(&self) -> Seats {
        self.seats
    }
    /// The road.
    pub fn road(&self) -> &R {
        &self.road
    }
    /// Degrees of freedom (7 to 11).
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Static loads and deflections of the corners fl, fr, rl, rr.
    pub fn statics(&self) -> [CornerStatics; 4] {
        self.corners.map(|c| CornerStatics {
            suspension_load: c.suspension.coefficient
                * c.suspension.static_deflection.powf(c.suspension.exponent),
            suspension_deflection: c.suspension.static_deflection,
            tyre_deflection: c.tyre.static_deflection,
        })
    }

    /// Names of the position coordinates in state order (`dof` names).
    pub fn coordinate_names(&self) -> Vec<String> {
        self.passengers
            .iter()
            .map(|q| format!("z_{}", q.seat.letter()))
            .chain(BODY_NAMES.iter().map(|s| s.to_string()))
            .collect()
    }

    /// Names of every state slot in use: positions, then velocities with `_dot`.
    pub fn state_names(&self) -> Vec<String> {
        let positions = self.coordinate_names();
        let velocities: Vec<String> = positions.iter().map(|n| format!("{n}_dot")).collect();
        positions.into_iter().chain(velocities).collect()
    }

    /// State index of a coordinate (`z_s`) or velocity (`z_s_dot`), if the model has it.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        let (base, offset) = match name.strip_suffix("_dot") {
            Some(base) => (base, self.dof),
            None => (name, 0),
        };
        self.coordinate_names()
            .iter()
            .position(|n| n == base)
            .map(|i| i + offset)
    }

    /// Tabulate the road's inputs at the stage times of RK4 with `steps_per_period` steps
    /// per forcing period (step ends and midpoints), when the road is periodic; returns
    /// whether it did (not beyond 2^18 stages). Every other time still evaluates the road
    /// directly.
    pub fn tabulate_road(&mut self, steps_per_period: u64) -> bool {
        // A table larger than this would cost more memory than it saves time (and could not
        // be allocated for absurd step counts): the road is then evaluated directly, which
        // gives the same values.
        const MAX_STAGES: u64 = 1 << 18;
        let stages = steps_per_period.saturating_mul(2);
        if stages > MAX_STAGES {
            self.road_table = None;
            return false;
        }
        let stages = usize::try_from(stages).unwrap_or(0);
        self.road_table = RoadTable::new(&self.road, stages);
        self.road_table.is_some()
    }

    /// Tabulate the road for `integrator` when it steps with a fixed step that divides the
    /// forcing period (RK4, with its steps refined to at most `max_step` s); adaptive
    /// steps keep the direct evaluation. Returns whether the road is tabulated.
    pub fn tabulate_road_for(&mut self, integrator: &Integrator, max_step: f64) -> bool {
        match (*integrator, self.road.period()) {
            (Integrator::Rk4 { steps_per_period }, Some(period)) => {
                self.tabulate_road(Integrator::rk4_steps(steps_per_period, period, max_step))
            }
            _ => {
                self.road_table = None;
                false
            }
        }
    }

    /// Whether the road's inputs come from a table on the stage times.
    pub fn road_is_tabulated(&self) -> bool {
        self.road_table.is_some()
    }

    /// The road inputs at `t`: tabulated when `t` is a tabulated stage time.
    #[inline(always)]
    pub fn road_inputs(&self, t: f64) -> WheelInputs {
        self.with_road_inputs(t, |inputs| *inputs)
    }

    /// `then` of the road inputs at `t`, read in place where they are tabulated (the
    /// right-hand side at every stage takes them this way: no copy).
    #[inline(always)]
    fn with_road_inputs<T>(&self, t: f64, then: impl FnOnce(&WheelInputs) -> T) -> T {
        match self.road_table.as_ref().and_then(|table| table.inputs(t)) {
            Some(inputs) => then(inputs),
            None => then(&self.road.inputs(t)),
        }
    }

    /// The road table, when tabulated.
    pub(super) fn road_table(&self) -> Option<&RoadTable> {
        self.road_table.as_ref()
    }

    /// The constants of the real right-hand side.
    pub(super) fn coefficients(&self) -> &Coefficients<f64> {
        &self.coefficients
    }

    /// The right-hand side for a real or dual state.
    #[inline(always)]
    fn derivative<T: Scalar>(&self, t: f64, y: &[T; STATE_LEN]) -> [T; STATE_LEN] {
        let p = &self.params;
        let np = self.passengers.len();
        let dof = self.dof;
        let road = self.road_inputs(t);
        let zero = T::from(0.0);
        // Fixed-size views of the body and wheel coordinates: constant indices from here on.
        let (positions, velocities) = y.split_at(dof);
        let seat_q = &positions[..np];
        let seat_v = &velocities[..np];
        let q: &[T; 7] = positions[np..].try_into().expect("7 body coordinates");
        let v: &[T; 7] = velocities[np..np + 7]
            .try_into()
            .expect("7 body velocities");
        let (sin_phi, cos_phi) = trig::sin_cos(q[1]);
        let (sin_theta, cos_theta) = trig::sin_cos(q[2]);
        let roll_rate = cos_phi * v[1];
        let pitch_rate = cos_theta * v[2];
        // Vertical displacement and velocity of the body point (x, y).
        let point = |x: f64, yy: f64| {
            (
                q[0] + sin_phi * yy - sin_theta * x,
                v[0] + roll_rate * yy - pitch_rate * x,
            )
        };
        // Generalised forces on the body: heave, sum F y (roll), sum -F x (pitch).
        let mut heave = zero;
        let mut roll = zero;
        let mut pitch = zero;
        let mut seat_acc = [zero; 4];
        for (((acc, q_p), v_p), seat) in seat_acc
            .iter_mut()
            .zip(seat_q)
            .zip(seat_v)
            .zip(&self.passengers)
        {
            let (disp, vel) = point(seat.x, seat.y);
            // k (du - m g / k) + c du' + m g: the spring-damper force less the static preload.
            let elastic = (*q_p - disp) * seat.stiffness + (*v_p - vel) * seat.damping;
            *acc = -elastic * (1.0 / seat.mass);
            let on_body = elastic - seat.mass * p.g;
            heave += on_body;
            roll += on_body * seat.y;
            pitch -= on_body * seat.x;
        }
        let mut wheel_acc = [zero; 4];
        for (j, (c, acc)) in self.corners.iter().zip(wheel_acc.iter_mut()).enumerate() {
            let (disp, vel) = point(c.x, c.y);
            let extension_rate = vel - v[3 + j];
            let damping = if extension_rate.re() >= 0.0 {
                c.damping_rebound
            } else {
                c.damping_compression
            };
            let suspension = c.suspension.force(disp - q[3 + j]) + extension_rate * damping;
            heave -= suspension;
            roll -= suspension * c.y;
            pitch += suspension * c.x;
            let tyre = self.tyre_contact.transmitted(
                c.tyre.force(q[3 + j] - road.height[j])
                    + (v[3 + j] - road.rate[j]) * c.tyre_damping,
            );
            *acc = (suspension - tyre) * (1.0 / c.unsprung_mass) - p.g;
        }
        let mut out = [zero; STATE_LEN];
        out[..dof].copy_from_slice(&velocities[..dof]);
        let (_, accelerations) = out.split_at_mut(dof);
        accelerations[..np].copy_from_slice(&seat_acc[..np]);
        let body: &mut [T; 7] = (&mut accelerations[np..np + 7])
            .try_into()
            .expect("7 body accelerations");
        body[0] = heave * (1.0 / p.m_s) - p.g;
        body[1] = roll * cos_phi * (1.0 / p.i_phi);
        body[2] = pitch * cos_theta * (1.0 / p.i_theta);
        body[3..].copy_from_slice(&wheel_acc);
        out
    }

    /// `f(t, y)` by the generic scalar reference path (the one [`Self::dual_rhs`] uses); the fast
    /// path of [`System::rhs`] gives the same bits.
    pub fn rhs_reference(&self, t: f64, y: &VehicleState) -> VehicleState {
        self.derivative(t, y)
    }

    /// Accelerations (m/s^2, rad/s^2) of the `dof` coordinates at `(t, y)`.
    pub fn accelerations(&self, t: f64, y: &VehicleState) -> Vec<f64> {
        self.derivative(t, y)[self.dof..2 * self.dof].to_vec()
    }

    /// Tyre load, static tyre load and suspension travel of the corners fl, fr, rl, rr at
    /// `(t, y)`, by the same force laws as the right-hand side.
    pub fn corner_readings(&self, t: f64, y: &VehicleState) -> [CornerReading; 4] {
        let np = self.passengers.len();
        let (z_s, phi, theta) = (y[np], y[np + 1], y[np + 2]);
        let tyres = self.tyre_forces(t, y);
        std::array::from_fn(|j| {
            let c = &self.corners[j];
            CornerReading {
                tyre_load: -tyres[j],
                static_tyre_load: c.tyre.coefficient
                    * c.tyre.static_deflection.powf(c.tyre.exponent),
                suspension_travel: z_s + phi.sin() * c.y - theta.sin() * c.x - y[np + 3 + j],
                airborne: self.tyre_contact == TyreContact::Unilateral && tyres[j] >= 0.0,
            }
        })
    }

    /// The force (N, positive pulling the wheel down) each tyre transmits at `(t, y)`, fl,
    /// fr, rl, rr: the tyre loads of [`Self::corner_readings`] with their sign reversed. The
    /// road is read as the right-hand side reads it (from its table on the stage times).
    #[inline]
    pub(super) fn tyre_forces(&self, t: f64, y: &VehicleState) -> [f64; 4] {
        self.tyre_forces_on(&self.road_inputs(t), y)
    }

    /// [`Self::tyre_forces`] given the road inputs under the tyres.
    pub(super) fn tyre_forces_on(&self, road: &WheelInputs, y: &VehicleState) -> [f64; 4] {
        self.isa
            .tyre_forces(&self.coefficients, &road.height, &road.rate, y)
    }

    /// Numbers with the signs, zeros included, of [`Self::tyre_forces`] at `(t, y)`: the
    /// tyre extensions where they decide those signs
    /// ([`Coefficients::tyre_force_signs`]), the forces themselves elsewhere. (The tally
    /// takes the two paths apart: [`Self::tyre_force_shortcut`].)
    #[cfg(test)]
    pub(super) fn tyre_force_signs(&self, t: f64, y: &VehicleState) -> [f64; 4] {
        let (road, signs) = self.tyre_force_shortcut(t, y);
        signs.unwrap_or_else(|| self.tyre_forces_on(&road, y))
    }

    /// The road inputs under the tyres at `t` and the tyre extensions where they decide the
    /// signs of the tyre forces at `(t, y)` ([`Coefficients::tyre_force_signs`]; `None`
    /// where the forces must be computed).
    #[inline(always)]
    pub(super) fn tyre_force_shortcut(
        &self,
        t: f64,
        y: &VehicleState,
    ) -> (WheelInputs, Option<[f64; 4]>) {
        let road = self.road_inputs(t);
        let signs = self
            .coefficients
            .tyre_force_signs(&road.height, &road.rate, y);
        (road, signs)
    }

    /// Total mechanical energy (J): kinetic energy plus the potentials of every spring
    /// (measured from the road at time `t`) and of gravity. Conserved when every damper is
    /// zero and the road is flat.
    pub fn energy(&self, t: f64, y: &VehicleState) -> f64 {
        let p = &self.params;
        let np = self.passengers.len();
        let dof = self.dof;
        let road = self.road.inputs(t);
        let (z_s, phi, theta) = (y[np], y[np + 1], y[np + 2]);
        let point = |x: f64, yy: f64| z_s + phi.sin() * yy - theta.sin() * x;
        let mut kinetic = 0.5
            * (p.m_s * y[dof + np].powi(2)
                + p.i_phi * y[dof + np + 1].powi(2)
                + p.i_theta * y[dof + np + 2].powi(2));
        let mut potential = p.m_s * p.g * z_s;
        for (i, q) in self.passengers.iter().enumerate() {
            kinetic += 0.5 * q.mass * y[dof + i].powi(2);
            let stretch = y[i] - point(q.x, q.y) - q.mass * p.g / q.stiffness;
            potential += 0.5 * q.stiffness * stretch * stretch + q.mass * p.g * y[i];
        }
        for (j, c) in self.corners.iter().enumerate() {
            let iu = np + 3 + j;
            kinetic += 0.5 * c.unsprung_mass * y[dof + iu].powi(2);
            let tyre_extension = y[iu] - road.height[j];
            let lifted = self.tyre_contact == TyreContact::Unilateral
                && tyre_extension > c.tyre.static_deflection;
            let tyre_energy = if lifted {
                0.0
            } else {
                c.tyre.energy(tyre_extension)
            };
            potential += c.suspension.energy(point(c.x, c.y) - y[iu])
                + tyre_energy
                + c.unsprung_mass * p.g * y[iu];
        }
        kinetic + potential
    }
}

/// The constants of the real right-hand side.
fn coefficients(
    params: &Params,
    passengers: &[Passenger],
    corners: &[Corner; 4],
) -> Coefficients<f64> {
    let corner = |f: &dyn Fn(&Corner) -> f64| corners.map(|c| f(&c));
    let seat = |f: &dyn Fn(&Passenger) -> f64| {
        let mut lanes = [0.0; 4];
        for (lane, p) in lanes.iter_mut().zip(passengers) {
            *lane = f(p);
        }
        lanes
    };
    let suspension_power = corners.map(|c| c.suspension.power);
    let tyre_power = corners.map(|c| c.tyre.power);
    Coefficients {
        seats: passengers.len(),
        tyre_contact: TyreContact::Bilateral,
        seat_x: seat(&|p| p.x),
        seat_y: seat(&|p| p.y),
        seat_stiffness: seat(&|p| p.stiffness),
        seat_damping: seat(&|p| p.damping),
        seat_inv_mass: seat(&|p| 1.0 / p.mass),
        seat_weight: seat(&|p| p.mass * params.g),
        corner_x: corner(&|c| c.x),
        corner_y: corner(&|c| c.y),
        suspension_coefficient: corner(&|c| c.suspension.coefficient),
        suspension_deflection: corner(&|c| c.suspension.static_deflection),
        suspension_power,
        damping_rebound: corner(&|c| c.damping_rebound),
        damping_compression: corner(&|c| c.damping_compression),
        tyre_coefficient: corner(&|c| c.tyre.coefficient),
        tyre_deflection: corner(&|c| c.tyre.static_deflection),
        tyre_power,
        tyre_damping: corner(&|c| c.tyre_damping),
        paper_suspensions: suspension_power == PaperLaws::SUSPENSION,
        paper_tyres: tyre_power == PaperLaws::TYRE,
        inv_unsprung_mass: corner(&|c| 1.0 / c.unsprung_mass),
        inv_m_s: 1.0 / params.m_s,
        inv_i_phi: 1.0 / params.i_phi,
        inv_i_theta: 1.0 / params.i_theta,
        g: params.g,
    }
}

impl<R: Road> System for FullVehicle<R> {
    type State = VehicleState;

    #[inline(always)]
    fn rhs(&self, t: f64, y: &VehicleState) -> VehicleState {
        let mut out = [0.0; STATE_LEN];
        self.rhs_into(t, y, &mut out);
        out
    }

    #[inline(always)]
    fn rhs_into(&self, t: f64, y: &VehicleState, out: &mut VehicleState) {
        self.with_road_inputs(t, |road| {
            self.isa
                .derivative_into(&self.coefficients, &road.height, &road.rate, y, out)
        })
    }

    #[inline(always)]
    fn rhs_at_stage_into(
        &self,
        t: f64,
        y: &VehicleState,
        a: f64,
        k: &VehicleState,
        _probe: &mut VehicleState,
        out: &mut VehicleState,
    ) {
        self.with_road_inputs(t, |road| {
            self.isa.derivative_at_stage_into(
                &self.coefficients,
                &road.height,
                &road.rate,
                y,
                a,
                k,
                out,
            )
        })
    }

    fn dim(&self) -> usize {
        2 * self.dof
    }

    fn forcing_period(&self) -> Option<f64> {
        self.road.period()
    }
}

impl<R: Road> Linearized<STATE_LEN> for FullVehicle<R> {
    #[inline]
    fn jvp(&self, t: f64, y: &VehicleState, v: &VehicleState) -> VehicleState {
        self.linearize(t, y).1.jvp(v)
    }

    /// `f` is [`System::rhs`]'s, bit for bit; the tangent vectors share one linearisation.
    #[inline]
    fn rhs_and_jvps(
        &self,
        t: f64,
        y: &VehicleState,
        vs: &[VehicleState],
        out: &mut [VehicleState],
    ) -> VehicleState {
        let mut f = [0.0; STATE_LEN];
        self.rhs_and_jvps_into(t, y, vs, &mut f, out);
        f
    }

    #[inline]
    fn rhs_and_jvps_into(
        &self,
        t: f64,
        y: &VehicleState,
        vs: &[VehicleState],
        f_out: &mut VehicleState,
        out: &mut [VehicleState],
    ) {
        if vs.is_empty() {
            return self.rhs_into(t, y, f_out);
        }
        let road = self.road_inputs(t);
        let mut factors = Factors::default();
        let c = &self.coefficients;
        self.isa
            .linearize_into(c, &road.height, &road.rate, y, f_out, &mut factors);
        VehicleLinearization::new(&self.coefficients, factors, self.isa).jvps(vs, out);
    }
}

impl<R: Road> FullVehicle<R> {
    /// `f(t, y)` (the bits of [`System::rhs`]) and the Jacobian at `(t, y)`, from one
    /// evaluation of the right-hand side.
    #[inline]
    pub fn linearize(&self, t: f64, y: &VehicleState) -> (VehicleState, VehicleLinearization<'_>) {
        let road = self.road_inputs(t);
        let mut f = [0.0; STATE_LEN];
        let mut factors = Factors::default();
        let c = &self.coefficients;
        self.isa
            .linearize_into(c, &road.height, &road.rate, y, &mut f, &mut factors);
        (
            f,
            VehicleLinearization::new(&self.coefficients, factors, self.isa),
        )
    }

    /// `f(t, y)` and `J(t, y) v` by dual numbers through the generic scalar reference: the
    /// independent check of [`FullVehicle::linearize`].
    pub fn dual_rhs(
        &self,
        t: f64,
        y: &VehicleState,
        v: &VehicleState,
    ) -> (VehicleState, VehicleState) {
        let mut dual = [Dual64::new(0.0, 0.0); STATE_LEN];
        for ((d, &yi), &vi) in dual.iter_mut().zip(y).zip(v) {
            *d = Dual64::new(yi, vi);
        }
        let out = self.derivative(t, &dual);
        (out.map(|d| d.re), out.map(|d| d.eps))
    }
}

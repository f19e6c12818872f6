//! The classical fourth-order Runge-Kutta method with a fixed step.

use super::{DenseOutput, StepStats, Stepper};
use crate::error::IntegrationError;
use crate::state::{Line, State};
use crate::system::System;

/// Fixed-step classical Runge-Kutta (order 4).
///
/// Times lie on the grid `t = origin + n h` (computed from the step index, never by
/// accumulation), so a forcing period divided into an integer number of steps puts every
/// stroboscopic sample exactly on a step. A step that would pass the requested end is
/// shortened. Dense output is the cubic Hermite interpolant of the step's end values and
/// slopes (the slope at the end is the next step's first stage, so it costs nothing extra).
///
/// The current and previous states and slopes live in two buffers whose roles swap at each
/// step, so a step copies no state.
#[derive(Debug, Clone)]
pub struct Rk4<X: State> {
    h: f64,
    origin: f64,
    n: u64,
    t: f64,
    t_prev: f64,
    /// States: `y[current]` at `t`, `y[1 - current]` at `t_prev`.
    y: [Line<X>; 2],
    /// Slopes at the same points; `f[current]` is valid only when `slope_known`.
    f: [Line<X>; 2],
    /// Slopes at the three inner stages, and the state at which the next is evaluated,
    /// kept between steps so that large states (lanes of several copies) are neither
    /// cleared nor copied at every step.
    stages: [Line<X>; 3],
    probe: Line<X>,
    current: usize,
    slope_known: bool,
    stats: StepStats,
}

impl<X: State> Rk4<X> {
    /// Start at `(t0, y0)` with step `h` (s).
    pub fn new(t0: f64, y0: X, h: f64) -> Self {
        Rk4 {
            h,
            origin: t0,
            n: 0,
            t: t0,
            t_prev: t0,
            y: [Line(y0), Line(y0)],
            f: [Line(X::zero()), Line(X::zero())],
            stages: [Line(X::zero()); 3],
            probe: Line(y0),
            current: 0,
            slope_known: false,
            stats: StepStats::default(),
        }
    }
}

impl<S: System> Stepper<S> for Rk4<S::State> {
    fn t(&self) -> f64 {
        self.t
    }
    fn y(&self) -> &S::State {
        &self.y[self.current].0
    }
    fn t_prev(&self) -> f64 {
        self.t_prev
    }
    fn y_prev(&self) -> &S::State {
        &self.y[1 - self.current].0
    }
    fn step_size(&self) -> f64 {
        self.h
    }

    #[inline(always)]
    fn step(&mut self, system: &S, t_limit: f64) -> Result<(), IntegrationError> {
        let t = self.t;
        let (now, next) = (self.current, 1 - self.current);
        if !self.slope_known {
            self.f[now].0 = system.rhs(t, &self.y[now].0);
            self.stats.evaluations += 1;
        }
        let full = t + self.h <= t_limit + 1e-9 * self.h;
        let h = if full { self.h } else { t_limit - t };
        let (y, k1) = (&self.y[now].0, &self.f[now].0);
        let [Line(k2), Line(k3), Line(k4)] = &mut self.stages;
        let probe = &mut self.probe.0;
        // Stages `y + a k`, formed by the system (in `probe`, or as its right-hand side reads
        // them).
        system.rhs_at_stage_into(t + 0.5 * h, y, 0.5 * h, k1, probe, k2);
        system.rhs_at_stage_into(t + 0.5 * h, y, 0.5 * h, k2, probe, k3);
        system.rhs_at_stage_into(t + h, y, h, k3, probe, k4);
        let c = h / 6.0;
        let [Line(y0), Line(y1)] = &mut self.y;
        let (y, y_new) = if now == 0 { (&*y0, y1) } else { (&*y1, y0) };
        let (y, a, b, c3, d) = (
            y.as_slice(),
            k1.as_slice(),
            k2.as_slice(),
            k3.as_slice(),
            k4.as_slice(),
        );
        let slopes = a.iter().zip(b).zip(c3.iter().zip(d));
        for ((yn, y), ((a, b), (c3, d))) in y_new.as_mut_slice().iter_mut().zip(y).zip(slopes) {
            *yn = y + c * (a + 2.0 * (b + c3) + d);
        }
        let t_new = if full {
            self.n += 1;
            self.origin + self.n as f64 * self.h
        } else {
            self.origin = t_limit;
            self.n = 0;
            t_limit
        };
        let [Line(f0), Line(f1)] = &mut self.f;
        let f_next = if next == 0 { f0 } else { f1 };
        system.rhs_into(t_new, &self.y[next].0, f_next);
        self.stats.evaluations += 4;
        self.stats.accepted += 1;
        self.t_prev = t;
        self.t = t_new;
        self.current = next;
        self.slope_known = true;
        Ok(())
    }

    fn reset(&mut self, t: f64, y: S::State) {
        if (t - self.t).abs() > 1e-9 * self.h {
            self.origin = t;
            self.n = 0;
        }
        self.t = t;
        self.y[self.current].0 = y;
        self.slope_known = false;
    }

    fn stats(&self) -> StepStats {
        self.stats
    }
}

impl<X: State> DenseOutput<X> for Rk4<X> {
    fn at(&self, t: f64) -> X {
        let (now, prev) = (self.current, 1 - self.current);
        let h = self.t - self.t_prev;
        let s = (t - self.t_prev) / h;
        let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
        let h10 = s * (1.0 - s) * (1.0 - s);
        let h01 = s * s * (3.0 - 2.0 * s);
        let h11 = s * s * (s - 1.0);
        let mut out = X::zero();
        for ((((o, y0), y1), d0), d1) in out
            .as_mut_slice()
            .iter_mut()
            .zip(self.y[prev].0.as_slice())
            .zip(self.y[now].0.as_slice())
            .zip(self.f[prev].0.as_slice())
            .zip(self.f[now].0.as_slice())
        {
            *o = h00 * y0 + h * h10 * d0 + h01 * y1 + h * h11 * d1;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_state_and_slope_starts_on_a_cache_line() {
        let rk4 = Rk4::new(0.0, [1.0f64; 22], 0.01);
        let lines = [&rk4.y[0], &rk4.y[1], &rk4.f[0], &rk4.f[1], &rk4.probe]
            .into_iter()
            .chain(&rk4.stages);
        for line in lines {
            assert_eq!(line as *const Line<[f64; 22]> as usize % 64, 0);
        }
        // On the heap too.
        let boxed = Box::new(Rk4::new(0.0, [0.0f64; 3], 0.01));
        assert_eq!(&boxed.y[1] as *const Line<[f64; 3]> as usize % 64, 0);
    }
}

//! Linear systems `y' = A y`, whose flow is the matrix exponential.

use crate::system::{Linearized, System};

/// `y' = A y` with a constant `N x N` matrix `A` (row-major: `a[i][j]` multiplies `y_j` in
/// `y_i'`).
///
/// Known answers: `y(t) = exp(A t) y(0)` ([`LinearSystem::exact`], through
/// [`LinearSystem::matrix_exp`]); the Lyapunov exponents are the real parts of the
/// eigenvalues of `A` (for a triangular `A`, its diagonal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearSystem<const N: usize> {
    /// The matrix `A` (1/s), row-major.
    pub a: [[f64; N]; N],
}

impl<const N: usize> LinearSystem<N> {
    /// The system `y' = a y`.
    pub fn new(a: [[f64; N]; N]) -> Self {
        LinearSystem { a }
    }

    /// `exp(A t)`, by scaling and squaring of a Taylor polynomial.
    ///
    /// `A t` is scaled by `2^-s` until its infinity norm is at most 1/2, the exponential of
    /// the scaled matrix is summed to degree 20 (truncation below `0.5^21 / 21! ~ 1e-26`
    /// relative), and the result is squared `s` times. For matrices of moderate norm and
    /// condition the result is accurate to a few units of `1e-15` times `exp(|A| t)`.
    pub fn matrix_exp(&self, t: f64) -> [[f64; N]; N] {
        let mut m = self.a;
        for row in &mut m {
            for x in row.iter_mut() {
                *x *= t;
            }
        }
        let norm = m
            .iter()
            .map(|row| row.iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let mut squarings = 0u32;
        let mut scale = 1.0;
        while norm * scale > 0.5 {
            scale *= 0.5;
            squarings += 1;
        }
        for row in &mut m {
            for x in row.iter_mut() {
                *x *= scale;
            }
        }
        // exp(M) = I + M (I + M/2 (I + M/3 (...))), evaluated from the innermost term.
        let mut e = identity::<N>();
        for k in (1..=20).rev() {
            let mut p = mat_mul(&m, &e);
            for (i, row) in p.iter_mut().enumerate() {
                for x in row.iter_mut() {
                    *x /= k as f64;
                }
                row[i] += 1.0;
            }
            e = p;
        }
        for _ in 0..squarings {
            e = mat_mul(&e, &e);
        }
        e
    }

    /// The exact state at time `t` (s) of the solution that starts from `y0` at time 0.
    pub fn exact(&self, t: f64, y0: &[f64; N]) -> [f64; N] {
        mat_vec(&self.matrix_exp(t), y0)
    }
}

fn identity<const N: usize>() -> [[f64; N]; N] {
    let mut e = [[0.0; N]; N];
    for (i, row) in e.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    e
}

fn mat_mul<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut c = [[0.0; N]; N];
    for (ci, ai) in c.iter_mut().zip(a) {
        for (aik, bk) in ai.iter().zip(b) {
            for (cij, bkj) in ci.iter_mut().zip(bk) {
                *cij += aik * bkj;
            }
        }
    }
    c
}

#[inline]
fn mat_vec<const N: usize>(a: &[[f64; N]; N], v: &[f64; N]) -> [f64; N] {
    let mut out = [0.0; N];
    for (o, row) in out.iter_mut().zip(a) {
        *o = row.iter().zip(v).map(|(x, y)| x * y).sum();
    }
    out
}

impl<const N: usize> System for LinearSystem<N> {
    const WIDE_INSTRUCTIONS: bool = false;
    type State = [f64; N];

    #[inline]
    fn rhs(&self, _t: f64, y: &[f64; N]) -> [f64; N] {
        mat_vec(&self.a, y)
    }
}

impl<const N: usize> Linearized<N> for LinearSystem<N> {
    #[inline]
    fn jvp(&self, _t: f64, _y: &[f64; N], v: &[f64; N]) -> [f64; N] {
        mat_vec(&self.a, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_of_a_rotation_generator_is_a_rotation() {
        let w = 3.0;
        let sys = LinearSystem::new([[0.0, w], [-w, 0.0]]);
        let t = 2.7;
        let e = sys.matrix_exp(t);
        let (s, c) = (w * t).sin_cos();
        let expected = [[c, s], [-s, c]];
        for (row, erow) in e.iter().zip(&expected) {
            for (x, y) in row.iter().zip(erow) {
                assert!((x - y).abs() < 1e-13, "{x} vs {y}");
            }
        }
    }

    #[test]
    fn exponential_of_an_upper_triangular_matrix_matches_closed_form() {
        // A = [[l1, 1], [0, l2]]: exp(A t) = [[e1, (e1 - e2) / (l1 - l2)], [0, e2]].
        let (l1, l2) = (-0.5, -2.0);
        let sys = LinearSystem::new([[l1, 1.0], [0.0, l2]]);
        let t = 3.0;
        let e = sys.matrix_exp(t);
        let (e1, e2) = ((l1 * t).exp(), (l2 * t).exp());
        let expected = [[e1, (e1 - e2) / (l1 - l2)], [0.0, e2]];
        for (row, erow) in e.iter().zip(&expected) {
            for (x, y) in row.iter().zip(erow) {
                assert!((x - y).abs() < 1e-14, "{x} vs {y}");
            }
        }
    }
}

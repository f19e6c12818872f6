//! Errors of the numerical core.

use thiserror::Error;

/// Why an integration stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum IntegrationError {
    /// The state became non-finite or left the divergence bound.
    #[error(
        "the simulation diverged at t = {} s (a state component is non-finite or exceeds {})",
        short(*.t),
        short(*.bound)
    )]
    Diverged { t: f64, bound: f64 },
    /// The adaptive step size fell below what floating point can resolve.
    #[error(
        "the step size {} s became too small at t = {} s",
        short(*.h),
        short(*.t)
    )]
    StepSizeTooSmall { t: f64, h: f64 },
    /// The adaptive integrator took more steps than allowed.
    #[error("more than {max_steps} steps were needed (reached t = {} s)", short(*.t))]
    TooManySteps { t: f64, max_steps: u64 },
}

/// A number for a message: up to 10 significant digits, in scientific notation when very
/// large or small, never hundreds of digits.
pub fn short(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&a) {
        // At most 10 significant digits, trailing zeros dropped.
        let text = format!(
            "{:.*}",
            (9 - a.log10().floor().clamp(-4.0, 9.0) as i32).max(0) as usize,
            x
        );
        let text = if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        };
        if x == 0.0 || !x.is_finite() {
            return format!("{x}");
        }
        return text;
    }
    format!("{x:.4e}")
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn short_numbers() {
        assert_eq!(short(4999999.999999999), "5000000");
        assert_eq!(short(0.234375), "0.234375");
        assert_eq!(short(1e10), "1.0000e10");
        assert_eq!(short(5e299), "5.0000e299");
        assert_eq!(short(1e-300), "1.0000e-300");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(f64::INFINITY), "inf");
        assert_eq!(short(12.5), "12.5");
    }
}

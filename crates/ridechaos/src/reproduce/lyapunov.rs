//! Running maximal Lyapunov exponents of single cases.

use anyhow::Result;
use ridechaos_io::CsvWriter;
use ridechaos_models::vehicle::Seats;
use ridechaos_plot::{Curve, FigureSpec};
use serde_json::json;

use super::cases::run_cases;
use super::figures::{Claim, Overrides, Study};
use super::summary::{finite, observable_json, Agreement, ClaimCheck};
use crate::output::Output;

use super::driver::{case, case_settings, Context, Outcome};
use super::four_panel::overrides_text;

pub(super) fn lyapunov(
    study: &Study,
    coord: &str,
    overrides: Overrides,
    periods: (u64, u64),
    ctx: &Context,
    output: &Output,
) -> Result<Outcome> {
    let kept = ctx.periods();
    let measured = ctx.periods_of(periods);
    let mut c = case(ctx, overrides, Seats::all(), &[coord], kept)?;
    c.lyapunov_periods = Some(measured);
    let outcomes = run_cases(std::slice::from_ref(&c), ctx.integrator(), ctx.threads)?;
    let o = &outcomes[0];
    let label = overrides_text(overrides);
    let mut result = json!({"cases": [observable_json(&label, &o.observables[0])]});
    let mut checks = Vec::new();
    let mut figures = Vec::new();
    if let Some(exp) = &o.lyapunov {
        let mut csv = CsvWriter::create(output.file("lyapunov.csv")?, &["t", "mle_per_s"])?;
        for (t, l) in exp.times.iter().zip(&exp.running[0]) {
            csv.write_numbers(&[*t, *l])?;
        }
        csv.finish()?;
        let conv = &exp.convergence;
        let floor = 0.01 / o.period;
        let positive = conv.block_mean > floor && conv.block_mean > 3.0 * conv.standard_error;
        let spec = FigureSpec::new(
            output.file("lyapunov.png")?,
            format!(
                "Figure {}: running λ1, block estimate {:.4} ± {:.4} 1/s",
                study.number, conv.block_mean, conv.standard_error
            ),
            "t since the transient (s)",
            "running estimate λ1 (1/s)",
        );
        ridechaos_plot::lyapunov(
            &spec,
            &[Curve::new("λ1 (tangent)", &exp.times, &exp.running[0])],
        )?;
        figures.push(("lyapunov.png".to_string(), spec.size));
        result["long_run"] = json!({
            "periods": measured,
            "seconds": measured as f64 * o.period,
            "final_running_estimate_per_s": finite(exp.maximal()),
            "block_mean_per_s": finite(conv.block_mean),
            "standard_error_per_s": finite(conv.standard_error),
            "drift_per_s": finite(conv.drift),
            "converged": conv.converged,
            "positive": positive,
            "floor_per_s": floor,
        });
        for claim in study.claims {
            if let Claim::PositiveExponent { text } = *claim {
                checks.push(ClaimCheck {
                    claim: text.to_string(),
                    finding: format!(
                        "over {measured} periods ({:.0} s) the running estimate ends at {:.4} \
                         1/s; the block estimate over the second half is {:.4} +- {:.4} 1/s \
                         ({}converged), {} (positive needs more than 3 standard errors and \
                         {:.4} 1/s)",
                        measured as f64 * o.period,
                        exp.maximal(),
                        conv.block_mean,
                        conv.standard_error,
                        if conv.converged { "" } else { "not " },
                        if positive {
                            "positive"
                        } else {
                            "not distinguishable from zero"
                        },
                        floor
                    ),
                    agreement: if positive {
                        Agreement::Agrees
                    } else {
                        Agreement::Disagrees
                    },
                });
            }
        }
    }
    Ok(Outcome {
        params: c.params,
        seats: c.seats,
        settings: json!({
            "window": case_settings(ctx, kept),
            "lyapunov_periods": measured,
            "renormalise_every_periods": 1,
            "method": "tangent dynamics with renormalisation every period (Benettin / Wolf)",
        }),
        result,
        checks,
        figures,
    })
}

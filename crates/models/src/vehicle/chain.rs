//! The continuation of a frequency response whose transients settle: each point starts
//! from the state extrapolated along the branch of the points before it (a secant
//! predictor), so that a settled orbit followed from one frequency to the next starts
//! close to its next orbit and settles in a few periods. A point counts as settled here
//! when it ended on a settled orbit: its transient settled, or its kept window ended
//! settled ([`VehicleTask::advance_settling`]).

use ridechaos_core::sweep::{Deferred, Point, PointOutcome, PointTask};

use super::sweep::{largest_magnitude, VehicleTask};
use super::{ParamError, VehicleState, STATE_LEN};

/// Length of a [`ChainState`].
pub const CHAIN_STATE_LEN: usize = 3 * STATE_LEN + 1;

/// What a settling continuation carries from one point to the next, as one array (the
/// form a sweep's journal keeps for `--resume`): `[last | before | earlier step | settled]`,
/// where `last` is the end state of the last point, `before` the end state of the point
/// before it, `earlier step` the step from its predecessor's end state to `before`, and
/// `settled` how many points in a row up to the last one ended settled (at most 3). All
/// zero at the start of a chain.
pub type ChainState = [f64; CHAIN_STATE_LEN];

/// Start of the end state before the last one in a [`ChainState`].
const BEFORE: usize = STATE_LEN;
/// Start of the earlier step in a [`ChainState`].
const EARLIER_STEP: usize = 2 * STATE_LEN;
/// Index of the settled-run count in a [`ChainState`].
const SETTLED: usize = 3 * STATE_LEN;

/// The chain at its start: from rest, with nothing to extrapolate from.
pub const CHAIN_START: ChainState = [0.0; CHAIN_STATE_LEN];

/// Largest change between the last two steps along the branch, relative to the last
/// step's length (both in the settling test's norm: the largest of any state component),
/// for which the branch is extrapolated. The extrapolation is off by about that change, the
/// plain continuation by about the last step, so the extrapolation is used only where it
/// is expected to start at most half as far from the next orbit; a jump between coexisting
/// orbits, a step too coarse for the branch's curvature, or end states whose residual
/// transients are as large as their steps fail it, and the next point starts where the
/// last one ended.
pub const MAX_STEP_CHANGE: f64 = 0.5;

/// The end state of the last point of `chain`.
pub fn last_end(chain: &ChainState) -> VehicleState {
    let mut end = [0.0; STATE_LEN];
    end.copy_from_slice(&chain[..BEFORE]);
    end
}

/// The step from `a` to `b`, component by component.
fn step(a: &[f64], b: &[f64]) -> VehicleState {
    std::array::from_fn(|j| b[j] - a[j])
}

/// Largest magnitude of any component (the settling test's norm).
fn length(v: &[f64]) -> f64 {
    largest_magnitude(v.iter().copied())
}

/// Where the next point of `chain` starts. When the last three points ended settled and
/// the last two steps along the branch differ by at most [`MAX_STEP_CHANGE`] times the
/// last one's length, the secant through the last two end states extrapolated by one step,
/// `last + (last - before)` component by component; otherwise the last end state, as a
/// plain continuation does. On a uniform grid the extrapolation's error is of second order
/// in the step where the plain continuation's is of first order.
pub fn predicted_start(chain: &ChainState) -> VehicleState {
    let last = last_end(chain);
    let last_step = step(&chain[BEFORE..EARLIER_STEP], &last);
    let change = step(&chain[EARLIER_STEP..SETTLED], &last_step);
    let smooth = chain[SETTLED] >= 3.0
        && length(&last_step) > 0.0
        && length(&change) <= MAX_STEP_CHANGE * length(&last_step);
    if !smooth {
        return last;
    }
    std::array::from_fn(|j| last[j] + last_step[j])
}

/// The chain after a point that ended at `end`, on a settled orbit or not.
pub fn next_chain(chain: &ChainState, end: &VehicleState, settled: bool) -> ChainState {
    let mut next = [0.0; CHAIN_STATE_LEN];
    next[..BEFORE].copy_from_slice(end);
    next[BEFORE..EARLIER_STEP].copy_from_slice(&chain[..BEFORE]);
    next[EARLIER_STEP..SETTLED]
        .copy_from_slice(&step(&chain[BEFORE..EARLIER_STEP], &chain[..BEFORE]));
    next[SETTLED] = if settled {
        (chain[SETTLED] + 1.0).min(3.0)
    } else {
        0.0
    };
    next
}

/// A [`VehicleTask`] with settling run as a continuation whose points start from
/// [`predicted_start`]: the sweep of `frequency-response` and of the reproduction's
/// Figure 5. Without settling (or under the unilateral law) no point settles, so every
/// point starts where the last one ended, as [`VehicleTask`] alone computes it.
pub struct PredictedChain<'a>(pub &'a VehicleTask);

impl PointTask<Point> for PredictedChain<'_> {
    type State = ChainState;
    type Output = PointOutcome;
    type Error = ParamError;

    fn run(
        &self,
        point: &Point,
        start: &ChainState,
    ) -> Result<(PointOutcome, ChainState), ParamError> {
        let (rest, end) = self.advance(point, start)?;
        Ok((rest(), end))
    }

    fn advance<'a>(
        &'a self,
        point: &Point,
        start: &ChainState,
    ) -> Result<(Deferred<'a, PointOutcome>, ChainState), ParamError>
    where
        PointOutcome: 'a,
    {
        let from = predicted_start(start);
        let (rest, end, settled) = self.0.advance_settling(&[point.value], &from)?;
        Ok((rest, next_chain(start, &end, settled)))
    }

    fn defers(&self) -> bool {
        PointTask::<Point>::defers(self.0)
    }

    fn deferred_batch(&self) -> usize {
        PointTask::<Point>::deferred_batch(self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The end states `x(k) = a + b k + c k^2` of settled points along a smooth branch.
    fn branch(k: f64) -> VehicleState {
        std::array::from_fn(|j| 0.1 * j as f64 + 0.01 * k + 1e-5 * (j as f64) * k * k)
    }

    fn bits(x: &VehicleState) -> Vec<u64> {
        x.iter().map(|v| v.to_bits()).collect()
    }

    fn chain_after(ends: &[(VehicleState, bool)]) -> ChainState {
        ends.iter().fold(CHAIN_START, |c, (end, settled)| {
            next_chain(&c, end, *settled)
        })
    }

    #[test]
    fn a_smooth_settled_branch_is_extrapolated_to_second_order() {
        let chain = chain_after(&[
            (branch(0.0), true),
            (branch(1.0), true),
            (branch(2.0), true),
        ]);
        let start = predicted_start(&chain);
        let exact = branch(3.0);
        for j in 0..STATE_LEN {
            // x(3) - (2 x(2) - x(1)) = 2 c exactly for a quadratic branch.
            let c = 1e-5 * j as f64;
            assert!(
                (exact[j] - start[j] - 2.0 * c).abs() < 1e-14,
                "component {j}"
            );
        }
        // The plain continuation's start is off by the first-order step.
        assert_eq!(bits(&last_end(&chain)), bits(&branch(2.0)));
    }

    #[test]
    fn no_extrapolation_before_three_settled_points_in_a_row() {
        for settled in [
            [true, true, false],
            [false, true, true],
            [true, false, true],
        ] {
            let ends: Vec<(VehicleState, bool)> =
                (0..3).map(|k| (branch(k as f64), settled[k])).collect();
            let chain = chain_after(&ends);
            assert_eq!(
                bits(&predicted_start(&chain)),
                bits(&branch(2.0)),
                "{settled:?}"
            );
        }
        let two = chain_after(&[(branch(0.0), true), (branch(1.0), true)]);
        assert_eq!(bits(&predicted_start(&two)), bits(&branch(1.0)));
        assert_eq!(
            bits(&predicted_start(&CHAIN_START)),
            bits(&[0.0; STATE_LEN])
        );
    }

    #[test]
    fn a_branch_too_curved_for_its_step_is_not_extrapolated() {
        let at = |v: f64| -> VehicleState { [v; STATE_LEN] };
        // Steps 1 then 3: they differ by 2, more than half the last one.
        let chain = chain_after(&[(at(0.0), true), (at(1.0), true), (at(4.0), true)]);
        assert_eq!(bits(&predicted_start(&chain)), bits(&at(4.0)));
        // Steps 1 then 1.5: they differ by 0.5, a third of the last one: one more step.
        let chain = chain_after(&[(at(0.0), true), (at(1.0), true), (at(2.5), true)]);
        assert_eq!(bits(&predicted_start(&chain)), bits(&at(4.0)));
    }

    #[test]
    fn a_jump_between_settled_points_is_not_extrapolated() {
        let mut jumped = branch(2.0);
        jumped[3] += 0.5;
        let chain = chain_after(&[(branch(0.0), true), (branch(1.0), true), (jumped, true)]);
        assert_eq!(bits(&predicted_start(&chain)), bits(&jumped));
        // Nor the step after it, whose predecessor step was the jump.
        let mut after = branch(3.0);
        after[3] += 0.5;
        let chain = next_chain(&chain, &after, true);
        assert_eq!(bits(&predicted_start(&chain)), bits(&after));
        // Two smooth steps after the jump, the branch is extrapolated again.
        let mut again = branch(4.0);
        again[3] += 0.5;
        let chain = next_chain(&chain, &again, true);
        assert_ne!(bits(&predicted_start(&chain)), bits(&again));
    }
}

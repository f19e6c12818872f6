//! The continuation of a frequency response whose transients settle: each point starts
//! from the state extrapolated along the branch of the points before it (a secant
//! predictor), so that a settled orbit followed from one frequency to the next starts
//! close to its next orbit and settles in a few periods.

use ridechaos_core::sweep::{Deferred, Point, PointOutcome, PointTask};

use super::sweep::VehicleTask;
use super::{ParamError, VehicleState, STATE_LEN};

/// Length of a [`ChainState`].
pub const CHAIN_STATE_LEN: usize = 2 * STATE_LEN + 2;

/// What a settling continuation carries from one point to the next, as one array (the
/// form a sweep's journal keeps for `--resume`): `[last | before | settled | step]`, where
/// `last` is the end state of the last point, `before` the end state of the point before
/// it, `settled` how many points in a row up to the last one settled their transient
/// (at most 3), and `step` the length of the step from `before`'s own predecessor to
/// `before` (meaningful once `settled` is 3). All zero at the start of a chain.
pub type ChainState = [f64; CHAIN_STATE_LEN];

/// Index of the settled-run count in a [`ChainState`].
const SETTLED: usize = 2 * STATE_LEN;
/// Index of the earlier step's length in a [`ChainState`].
const STEP: usize = 2 * STATE_LEN + 1;

/// The chain at its start: from rest, with nothing to extrapolate from.
pub const CHAIN_START: ChainState = [0.0; CHAIN_STATE_LEN];

/// Largest ratio between the lengths of the last two steps along the branch (in the
/// settling test's norm: the largest change of any state component) for which the
/// branch counts as smooth and is extrapolated. Past it (a jump between coexisting orbits
/// between two settled points, say) the next point starts where the last one ended.
pub const SMOOTH_STEP_RATIO: f64 = 2.0;

/// The end state of the last point of `chain`.
pub fn last_end(chain: &ChainState) -> VehicleState {
    let mut end = [0.0; STATE_LEN];
    end.copy_from_slice(&chain[..STATE_LEN]);
    end
}

/// Largest change of any component from `a` to `b`.
fn step_length(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((y - x).abs()))
}

/// Where the next point of `chain` starts. When the last three points settled and their
/// two steps along the branch differ in length by at most [`SMOOTH_STEP_RATIO`] (neither
/// zero), the secant through the last two end states extrapolated by one step,
/// `last + (last - before)` component by component; otherwise the last end state, as a
/// plain continuation does. On a uniform grid the extrapolation's error is of second order
/// in the step where the plain continuation's is of first order.
pub fn predicted_start(chain: &ChainState) -> VehicleState {
    let last = last_end(chain);
    let before = &chain[STATE_LEN..SETTLED];
    let step = step_length(before, &last);
    let earlier = chain[STEP];
    let smooth = chain[SETTLED] >= 3.0
        && step > 0.0
        && earlier > 0.0
        && step <= SMOOTH_STEP_RATIO * earlier
        && earlier <= SMOOTH_STEP_RATIO * step;
    if !smooth {
        return last;
    }
    let mut start = last;
    for (x, b) in start.iter_mut().zip(before) {
        *x += *x - b;
    }
    start
}

/// The chain after a point that ended at `end` and settled its transient or not.
pub fn next_chain(chain: &ChainState, end: &VehicleState, settled: bool) -> ChainState {
    let mut next = [0.0; CHAIN_STATE_LEN];
    next[..STATE_LEN].copy_from_slice(end);
    next[STATE_LEN..SETTLED].copy_from_slice(&chain[..STATE_LEN]);
    next[SETTLED] = if settled {
        (chain[SETTLED] + 1.0).min(3.0)
    } else {
        0.0
    };
    next[STEP] = step_length(&chain[STATE_LEN..SETTLED], &chain[..STATE_LEN]);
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
        true
    }

    fn deferred_batch(&self) -> usize {
        self.0.exponent_lanes()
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

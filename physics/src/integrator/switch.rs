//! The switch inside a step: whether a step crosses it, where on its dense
//! output it lies, the step to it, and whether that step ended there.

use super::exponential::Started;
use super::path::Path;
use super::segment::Segment;
use super::step_control::{
    judge, passes, shrink_factor, trial_step, Accepted, Settings, StepBounds, Work,
};
use super::system::{Branch, PathOde};
use super::trial::crosses;
use crate::roots;
use std::convert::Infallible;

/// Takes the accepted trial `a` as the step after the end of `p`, made from
/// `started`. A trial that does not cross the switch is taken whole. One
/// that does is cut where the switch lies on its dense output, and the step
/// to the switch is made exactly, so that the kink of the right-hand side
/// falls on a step boundary; the integration then goes on from the far side.
#[inline(always)]
pub(super) fn take_trial<O: PathOde>(
    ode: &O,
    p: &mut Path,
    set: &Settings,
    bounds: StepBounds,
    started: &Started,
    a: Accepted,
    work: &mut Work,
) {
    let Accepted {
        trial,
        from,
        h,
        grow,
        probe,
    } = a;
    let next_step = (h.abs() * grow).min(bounds.max);
    let seg = trial.seg;
    // Earliest event inside the step, as a fraction of it.
    let g1 = trial.g1;
    // The quartic of the pair (its correction is meaningless with the
    // kink inside); the Hermite interpolant of the exponential scheme.
    let q = if trial.hermite() {
        seg.q.unwrap_or(0.0)
    } else {
        0.0
    };
    let switch_at = crosses(p.above, g1)
        .then(|| locate_switch(ode, &seg, q, p.above, g1, &mut work.evaluations));
    let Some(theta) = switch_at else {
        debug_assert!(!probe, "a probe crosses the switch");
        p.seg = seg;
        p.series = None;
        if (g1 > 0.0) != p.above {
            // On the switch to the last bit (g1 = 0): the next step
            // starts as after a located switch, whose linearization is
            // not kept (and a restored path's is not either).
            p.seg.end = None;
        }
        p.step = next_step;
        work.flagged |= trial.flagged;
        work.idle_flips = 0;
        return;
    };
    if work.idle_flips >= 2 {
        // Rounding dither around g = 0: take the step, trust its end sign.
        debug_assert!(!probe, "no probe after an idle flip");
        work.flagged |= trial.flagged;
        p.seg = seg;
        p.series = None;
        p.step = next_step;
        p.above = g1 > 0.0;
        work.idle_flips = 0;
        return;
    }
    step_to_switch(
        ode,
        p,
        set,
        bounds,
        started,
        (from, theta * h, next_step),
        work,
    );
}

/// The step from `from` of `h_event` to a switch located inside an accepted
/// trial, taken if it passes (else the move goes on from the same point with
/// a shorter step); after it the integration goes on from the switch's far
/// side with a step of `next_step`.
#[inline(always)]
fn step_to_switch<O: PathOde>(
    ode: &O,
    p: &mut Path,
    set: &Settings,
    bounds: StepBounds,
    started: &Started,
    (from, h_event, next_step): ((f64, f64, f64), f64, f64),
    work: &mut Work,
) {
    if h_event.abs() > bounds.min {
        // Step exactly to the event so its kink lies on a step boundary,
        // on the branch of the side it starts on: its end, on the switch,
        // is then linearized on the branch the step was made on (the
        // Hermite interpolant is made with it; the other side's
        // curvature would bend it).
        let to_side = if started.linearized() && started.own.is_none() {
            Branch::Side(p.above)
        } else {
            started.branch
        };
        let (mut to_event, cost) = trial_step(ode, from, started.at.as_ref(), h_event, to_side);
        work.evaluations = work.evaluations.saturating_add(cost);
        let err = judge(ode, &mut to_event, set.atol, true, &mut work.evaluations);
        if !passes(&to_event, err) {
            // The step to the switch is judged like any other: it fails
            // where the switch was located on a poor interpolant and its
            // kink is inside, or where the far side is stiff and its
            // stages land there. Nothing is taken: the move goes on from
            // the same point with a shorter step, which finds the switch
            // again.
            p.step = h_event.abs() * shrink_factor(err);
            return;
        }
        work.flagged |= to_event.flagged;
        p.seg = to_event.seg;
        p.series = None;
        work.idle_flips = 0;
        if started.linearized()
            && !at_switch(ode, &to_event.seg, set.atol, p.above, &mut work.evaluations)
        {
            // Short of the switch by more than the tolerance (located on
            // an interpolant with the kink inside): still on this side,
            // which the integration goes on from; the next step finds the
            // switch again, closer.
            p.step = next_step;
            return;
        }
    } else {
        work.idle_flips += 1;
    }
    p.step = next_step;
    p.above = !p.above;
    // The step to the switch ended on the branch it was made on: the
    // next starts from a linearization on the new side's.
    p.seg.end = None;
    // The target may lie before the event point: the move's next round
    // reads it off.
}

/// Where in a step `seg` that [`crosses`] the switch it lies, as a fraction
/// of the step, on the interpolant with `q` (see the caller).
pub(super) fn locate_switch<O: PathOde>(
    ode: &O,
    seg: &Segment,
    q: f64,
    above: bool,
    g1: f64,
    evaluations: &mut u32,
) -> f64 {
    let (x, h) = (seg.x0, seg.x1 - seg.x0);
    let g0 = ode.switch(x, seg.r[0]);
    *evaluations = evaluations.saturating_add(1);
    let g0 = if (g0 > 0.0) == above { g0 } else { 0.0 };
    root_in_unit(
        |t| {
            *evaluations = evaluations.saturating_add(1);
            ode.switch(x + t * h, seg.at_theta(t, q))
        },
        g0,
        g1,
    )
}

/// The end of `seg`, a step to a located switch, is at the switch within the
/// tolerance: on the far side of it from `above`, or `y` moved by `atol`
/// either way is. Closer than that the side is a matter of the step's
/// error (where the motion slides along the switch, of its rounding), and
/// the integration goes on from the far side.
pub(super) fn at_switch<O: PathOde>(
    ode: &O,
    seg: &Segment,
    atol: f64,
    above: bool,
    evaluations: &mut u32,
) -> bool {
    let (x, y) = (seg.x1, seg.y1());
    [0.0, -atol, atol].into_iter().any(|dy| {
        *evaluations = evaluations.saturating_add(1);
        (ode.switch(x, y + dy) > 0.0) != above
    })
}

/// The root in `(0, 1]` of `g(theta)` with `g(0)` and `g(1)` of opposite signs
/// (or `g(0) == 0`).
fn root_in_unit(mut g: impl FnMut(f64) -> f64, g0: f64, g1: f64) -> f64 {
    if g0 == 0.0 {
        return 0.0;
    }
    let found: Result<f64, Infallible> = roots::illinois(
        |t| Ok(g(t)),
        (0.0, g0),
        (1.0, g1),
        |_, _, a, b| (b - a).abs() <= 1e-14,
        100,
    );
    found.unwrap_or_else(|never| match never {})
}

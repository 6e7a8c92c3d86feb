//! Step control: a trial step by the system's scheme, its error relative to
//! the tolerance (at its end and inside it, where results are read), the
//! step size after a rejection or an acceptance, and the loop of trials
//! that ends on an accepted one.

use super::dormand_prince::{dp_step, EVALUATIONS_PER_STEP};
use super::exponential::{exponential_step, Started, EXPONENTIAL_EVALUATIONS_PER_STEP};
use super::path::Path;
use super::system::{Branch, Linear, PathOde};
use super::trial::{crosses, Trial};
use std::fmt;

/// `max |theta^2 (1-theta)^2 (2 theta - 1)|` over `[0, 1]` (at
/// `theta = 1/2 +- 1/sqrt(20)`): the largest change the midpoint correction
/// `q` makes to the interpolant is this times `|q|`.
const CORRECTION_PEAK: f64 = 0.017_888_543_819_998_32;

/// Why a path could not be integrated.
#[derive(Debug, Clone, PartialEq)]
pub enum PathError {
    /// The requested end of the path is NaN or infinite.
    NonFinite(f64),
    /// The step size fell below the resolution of the independent variable.
    StepUnderflow { at: f64 },
    /// More steps than [`MAX_STEPS`] for one move.
    TooManySteps { at: f64 },
}

impl fmt::Display for PathError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PathError::NonFinite(x) => write!(f, "path end {x} is not finite"),
            PathError::StepUnderflow { at } => write!(f, "integration step underflow at {at}"),
            PathError::TooManySteps { at } => {
                write!(
                    f,
                    "more than {MAX_STEPS} integration steps in one move, stopped at {at}"
                )
            }
        }
    }
}

impl std::error::Error for PathError {}

/// Bound on the work of one move, so that no input can hang the caller.
pub const MAX_STEPS: usize = 1_000_000;

/// Accuracy and shape of one integration.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// Absolute tolerance on the local error of `y` per step.
    pub atol: f64,
    /// The scale of the problem's steps: near the origin no step is longer;
    /// further out a step may be as long as a quarter of the distance from
    /// the origin (so that far fields are reached in O(log) steps), and the
    /// smallest step is relative to this scale or that distance.
    pub step_scale: f64,
}

/// What a move has done so far.
pub(super) struct Work {
    /// Evaluations of `f` and of the switching function.
    pub(super) evaluations: u32,
    /// An accepted step ended at a point the system flagged.
    pub(super) flagged: bool,
    /// Events found at the very start of a step flip the side without
    /// moving; more than two in a row would be an oscillation of rounding,
    /// not a switch.
    pub(super) idle_flips: u32,
}

/// How long the next step from `x` in direction `s` may be.
#[derive(Debug, Clone, Copy)]
pub(super) struct StepBounds {
    pub(super) min: f64,
    pub(super) max: f64,
}

impl StepBounds {
    #[inline(always)]
    pub(super) fn at(x: f64, s: f64, set: &Settings) -> StepBounds {
        // Far out (deep saturation) steps may grow with the distance from the
        // origin, so that any finite target is reached in O(log) steps. A
        // quarter of it: longer steps there cross the pinning switch too often
        // and leave M measurably above Ms.
        let max = set.step_scale.max(0.25 * x.abs());
        // Outward, the step's end must stay finite (a target or limit near
        // the largest f64 is reached exactly, not overflowed).
        let max = if s * x > 0.0 {
            max.min(f64::MAX - x.abs())
        } else {
            max
        };
        StepBounds {
            min: 1e-13 * x.abs().max(set.step_scale * 1e-3),
            max,
        }
    }
}

/// The accepted trial of a step ([`accept_trial`]), from `from`, of length
/// `h` (signed), with the growth of the step after it; `probe`: made on the
/// starting side's branch past the switch, to locate it (never taken as
/// the solution beyond it).
pub(super) struct Accepted {
    pub(super) trial: Trial,
    pub(super) from: (f64, f64, f64),
    pub(super) h: f64,
    pub(super) grow: f64,
    pub(super) probe: bool,
}

/// Trials of the exponential scheme (where `started` has a linearization)
/// or the pair from the end of `p` until one is accepted, shrinking by the
/// controller's rule. A step with the switch inside is judged without its
/// interpolant (it is cut at the switch, and the step to the switch judged
/// with it: see [`super::switch`]).
#[inline(always)]
pub(super) fn accept_trial<O: PathOde>(
    ode: &O,
    p: &Path,
    set: &Settings,
    bounds: StepBounds,
    started: &mut Started,
    work: &mut Work,
) -> Result<Accepted, PathError> {
    let s = p.dir.sign();
    let from = (p.seg.x1, p.seg.y1(), p.seg.f1);
    // A stretch starts with a step of the problem's scale, which far out
    // (a reversal beyond ~4e14 A/m) is below what the position resolves:
    // start from the smallest step it does.
    let mut h = s * p.step.max(4.0 * bounds.min).min(bounds.max);
    loop {
        if h.abs() < bounds.min {
            return Err(PathError::StepUnderflow { at: from.0 });
        }
        let (mut t, cost) = trial_step(ode, from, started.at.as_ref(), h, started.branch);
        work.evaluations = work.evaluations.saturating_add(cost);
        // A step with the switch inside is cut there, and the step to
        // the switch is judged with its interpolant.
        let crossing = crosses(p.above, t.g1);
        if crossing && started.branch != Branch::Own {
            // The side's branch leads straight back across the switch:
            // the motion slides along it, which the points' own branches
            // follow (crossing it to rounding inside the step) and no one
            // side's does. The step is made on them.
            started.branch = Branch::Own;
            started.at = started.own;
            continue;
        }
        let err = judge(ode, &mut t, set.atol, !crossing, &mut work.evaluations);
        if passes(&t, err) {
            let grow = growth(&t, set.atol);
            return Ok(Accepted {
                trial: t,
                from,
                h,
                grow,
                probe: false,
            });
        }
        if crossing && work.idle_flips == 0 && started.own.is_none() && started.linearized() {
            // Rejected across the switch, most often by the kink inside
            // (the error of a kink falls as h^2, not h^5, so shrinking
            // by the controller's rule takes many trials to step over
            // it): redone on the starting side's branch, smooth across
            // the switch, the step locates it on its interpolant. That
            // probe is never taken as the solution, only the step to the
            // switch (on the same branch, which is the solution's up to
            // the switch). Not where the motion slides (above): the
            // switch is at its start there.
            let (mut probe, cost) =
                trial_step(ode, from, started.at.as_ref(), h, Branch::Side(p.above));
            work.evaluations = work.evaluations.saturating_add(cost);
            let inside = probe.hermite();
            let probe_err = judge(ode, &mut probe, set.atol, inside, &mut work.evaluations);
            if crosses(p.above, probe.g1) {
                if passes(&probe, probe_err) {
                    let grow = growth(&probe, set.atol);
                    return Ok(Accepted {
                        trial: probe,
                        from,
                        h,
                        grow,
                        probe: true,
                    });
                }
                // Too long even without the kink: its own error sizes it.
                h *= shrink_factor(probe_err);
                continue;
            }
        }
        h *= shrink_factor(err);
    }
}

/// A trial step by the system's scheme on `branch`; returns it with its
/// evaluations.
#[inline]
pub(super) fn trial_step<O: PathOde>(
    ode: &O,
    (x, y, f0): (f64, f64, f64),
    at: Option<&Linear>,
    h: f64,
    branch: Branch,
) -> (Trial, u32) {
    match at {
        Some(at) => (
            exponential_step(ode, x, y, at, h, branch),
            EXPONENTIAL_EVALUATIONS_PER_STEP,
        ),
        None => (dp_step(ode, x, y, f0, h, branch), EVALUATIONS_PER_STEP),
    }
}

/// A trial step's error relative to `atol` (accepted when <= 1 and its end
/// is finite): the end point's estimate and, where the end point passes and
/// `with_interpolant`, the interpolant's. The step must be good inside, where
/// it is read, not only at its end. The pair's quartic: the largest effect of
/// its midpoint correction (one evaluation); at the stability limit a
/// correction would measure the stiffness (f evaluated off the solution), not
/// the interpolant: there the quartic is read and the end point decides. The
/// exponential scheme's Hermite interpolant: its distance from the scheme's
/// midpoint output ([`Trial::mid`], no evaluation).
pub(super) fn judge<O: PathOde>(
    ode: &O,
    t: &mut Trial,
    atol: f64,
    with_interpolant: bool,
    evaluations: &mut u32,
) -> f64 {
    let err = t.err / atol;
    if t.hermite() {
        if !(err <= 1.0 && with_interpolant) {
            return err;
        }
        // A step whose ends differ by at most the tolerance is read as the
        // line between them where that fits the midpoint better: a monotone
        // solution (dy/dx >= 0 for either operator) lies between its ends.
        // That is deep saturation, where M sits at Ms to rounding and the
        // slopes are the rounding noise of Man - M: the quintic's curvatures,
        // h^2 (df/dx + df/dy f), would bend it by far more than the tolerance
        // on the long steps there (h df/dy ~ -1e6).
        let seg = &mut t.seg;
        let mut interior = (seg.at_theta(0.5, seg.q.unwrap_or(0.0)) - t.mid).abs();
        if (seg.y1() - seg.r[0]).abs() <= atol {
            let line = (seg.r[0] + 0.5 * seg.r[1] - t.mid).abs();
            if line < interior {
                seg.r[2] = 0.0;
                seg.r[3] = 0.0;
                seg.r[4] = 0.0;
                seg.q = Some(0.0);
                interior = line;
            }
        }
        err.max(interior / atol)
    } else if t.stiff {
        t.seg.q = Some(0.0);
        err
    } else if err <= 1.0 && with_interpolant {
        err.max(CORRECTION_PEAK * t.seg.correction(ode, evaluations).abs() / atol)
    } else {
        err
    }
}

/// How much a rejected step with error `err` (relative) shrinks.
pub(super) fn shrink_factor(err: f64) -> f64 {
    if err.is_finite() {
        (0.9 * inverse_fifth_root(err)).clamp(0.1, 0.9)
    } else {
        0.1
    }
}

/// A trial with relative error `err` is accepted.
#[inline]
pub(super) fn passes(t: &Trial, err: f64) -> bool {
    err <= 1.0 && t.seg.y1().is_finite() && t.seg.f1.is_finite()
}

/// How much the step after an accepted trial grows: by the end point's
/// estimate only. The interpolant's estimate is a difference of two close
/// values (the pair's: f at a rounded midpoint, times h*df/dy), so its last
/// bits follow the platform's libm; in the step size they would make every
/// later step (and the results, below the tolerance) differ between
/// platforms.
#[inline]
pub(super) fn growth(t: &Trial, atol: f64) -> f64 {
    let end_err = t.err / atol;
    if end_err == 0.0 {
        5.0
    } else {
        (0.9 * inverse_fifth_root(end_err)).clamp(0.2, 5.0)
    }
}

/// `x^(-1/5)` for finite `x > 0`, to about 1e-11 relative, in basic arithmetic
/// only: the step-size factor, which must not carry a platform's `powf` last
/// bits into the step sequence (and costs a fraction of it). Exponent by bits,
/// the mantissa's root by a linear guess and three Newton steps.
pub(super) fn inverse_fifth_root(x: f64) -> f64 {
    // 2^(-r/5), r = 0..4.
    const TWO_TO_MINUS_FIFTHS: [f64; 5] = [
        1.0,
        0.870_550_563_296_124_2,
        0.757_858_283_255_198_9,
        0.659_753_955_386_447_1,
        0.574_349_177_498_517_3,
    ];
    if !(x >= f64::MIN_POSITIVE && x.is_finite()) {
        // Zero or subnormal: as large as any caller can use; else no growth.
        return if x >= 0.0 { 1e60 } else { 1.0 };
    }
    let bits = x.to_bits();
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    // m in [1, 2): m^(-1/5) in (0.8706, 1]; Newton on y^-5 = m.
    let mut y = 1.129_449_436_703_875_8 - 0.129_449_436_703_875_8 * m;
    for _ in 0..3 {
        let y2 = y * y;
        y *= (6.0 - m * y2 * y2 * y) * 0.2;
    }
    // x = m 2^e with e = biased - 1023 = 5 q + r, r in 0..5. Offset by
    // 1025 = 5 * 205 the exponent is positive (a normal x has biased >= 1),
    // so q and r come from an unsigned division by a constant: 2^-q is
    // 2^(1228 - (biased + 2) / 5 - 1023).
    let offset = ((bits >> 52) & 0x7ff) + 2;
    let (q_offset, r) = (offset / 5, offset % 5);
    let scale = f64::from_bits((1228 - q_offset) << 52);
    y * TWO_TO_MINUS_FIFTHS[r as usize] * scale
}

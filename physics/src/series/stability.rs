//! How long a series step may be and still damp a perturbation of M: the
//! plain series' stable reach in relaxation lengths, and on the
//! irreversible branch the longer reach of the polynomial with its last two
//! terms damped.

use crate::polynomial::{SERIES_DEGREE, SERIES_TERMS};

/// The largest `|h dF/dM|` a step takes. A perturbation of M at a step's
/// start reaches its end multiplied by the series of `exp(h dF/dM)` cut at
/// the degree, which damps it only on a bounded interval: 0.049 at -4.5 (the
/// exponential 0.011), 0.15 at -5, but 1.46 at -6, where errors would grow
/// from step to step and only the last terms' growth would stop them. Within
/// it the steps are as long as their terms allow.
pub const STABLE_REACH: f64 = 4.5;

/// The largest `|h dF/dM|` a step on the irreversible branch takes, where
/// its last two terms are multiplied by `DAMPING`: the step's factor on a
/// perturbation is then `R(x) = sum_{n<=10} (-x)^n/n! + 0.8154 (-x)^11/11! +
/// 0.3366 x^12/12!` at `x = h|dF/dM|`: within 0.3 of 0 for x in [2, 9.6]
/// and below 1 up to 9.7, where the plain series' is 25 at 7.5 (the margin
/// past the reach is the plain series', below 1 up to 5.8). In saturation,
/// where the relaxation is the pinning's and the terms allow several stable
/// steps, the steps are 1.67x as long.
pub const DAMPED_REACH: f64 = 7.5;

/// The factors on terms 11 and 12 of a step longer than [`STABLE_REACH`]
/// (see [`DAMPED_REACH`]): the pair that keeps `|R(x)|` smallest over
/// `[2, 9.6]`. They change the step's polynomial by at most `0.19` and `0.67`
/// of those terms, each within `atol` times [`STEP_SAFETY`]'s power (0.086,
/// 0.069): 0.06 of the tolerance, where the step is limited by its terms,
/// and less where by its stability.
pub(super) const DAMPING: [f64; 2] = [0.815_407_49, 0.336_637_89];

/// The damped polynomial's factor on a perturbation ([`DAMPED_REACH`]) holds
/// for a rate that stays near the start's along the step: for one that
/// changes linearly by -15% or +50% it is 0.27 or -0.47 at 7.5, but 0.98 at
/// -25% (the plain series' at 4.5 reaches 1 at -32%). A damped step is
/// taken only where the rate at its end is within this range of the
/// start's (materials whose relaxation is the anhysteretic's curvature more
/// than the pinning's, c near 1: one evaluation of the curve per step).
pub(super) const DAMPED_RATE_RANGE: [f64; 2] = [0.85, 1.5];

/// See [`step_length`]: the paper's stable steps are 0.12-0.19 a, a fifth of its
/// pinning's 0.02-0.04 a.
pub(super) const MIN_STABLE_STEP: f64 = 0.05;

/// The stable step at the relaxation rate `relaxation` is at least
/// [`MIN_STABLE_STEP`] of `a` (false for a rate that is not finite).
#[inline]
pub(super) fn stable_enough(relaxation: f64, a: f64) -> bool {
    STABLE_REACH / relaxation >= MIN_STABLE_STEP * a
}

/// The polynomial of a step of length `len`: the series' own, or, past the
/// plain series' stable step `stable`, with its last two terms damped
/// ([`DAMPED_REACH`]).
pub fn damp(mut y: [f64; SERIES_TERMS], len: f64, stable: f64) -> [f64; SERIES_TERMS] {
    if len > stable {
        y[SERIES_DEGREE - 1] *= DAMPING[0];
        y[SERIES_DEGREE] *= DAMPING[1];
    }
    y
}

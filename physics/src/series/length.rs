//! How long a series step may be: its last terms within the tolerance,
//! within the stability bound ([`super::stability`]), in basic arithmetic so
//! that step lengths do not follow a platform's last bits.

use super::expansion::Expansion;
use super::stability::{stable_enough, DAMPED_REACH, STABLE_REACH};
use crate::polynomial::{SERIES_DEGREE, SERIES_TERMS};

/// Fraction of the step the last two terms allow that is taken: with it the
/// errors on the paper's and the fitted materials' loops are 0.03 to 0.1 of
/// the tolerance (docs/performance.md).
pub(super) const STEP_SAFETY: f64 = 0.8;

/// See [`step_length`]: on the paper's loop the Ising curve's terms allow at
/// most 2.6x the stable step (median 1.4 at 1e-8); the Langevin curve's,
/// flatter, more, where the series still costs less than the exponential
/// scheme (measured against a bound of 3: docs/performance.md); with a fifth
/// of the pinning (k = 1000 A/m) 4.4x in the median, where
/// [`MIN_STABLE_STEP`](super::stability::MIN_STABLE_STEP) refuses it.
const STIFF_RATIO: f64 = 6.0;

/// `2^x` for `|x| <= 1000`, in basic arithmetic (no libm: step lengths must
/// not follow a platform's last bits): the integer part by bits, the
/// fraction by its Taylor series (within 1e-9 relative).
pub(super) fn exp2(x: f64) -> f64 {
    let x = x.clamp(-1000.0, 1000.0);
    let whole = x.floor();
    let u = (x - whole) * std::f64::consts::LN_2;
    // e^u, u in [0, ln 2): Horner on 1/n! to degree 10.
    let frac = (1..=10).rev().fold(1.0, |acc, n| 1.0 + acc * u / n as f64);
    // 2^whole as two factors, each a normal number.
    let half = (whole * 0.5).floor();
    let factor = |e: f64| f64::from_bits(((e as i64 + 1023) as u64) << 52);
    frac * factor(half) * factor(whole - half)
}

/// `log2 x` for finite `x > 0` of normal size, in basic arithmetic (see
/// [`exp2`]): the exponent by bits, the mantissa's by the series of
/// `atanh((m - 1)/(m + 1))` (within 2e-6).
pub(super) fn log2(x: f64) -> f64 {
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as f64 - 1023.0;
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    let u = (m - 1.0) / (m + 1.0);
    let u2 = u * u;
    let atanh = u * (1.0 + u2 * (1.0 / 3.0 + u2 * (1.0 / 5.0 + u2 * (1.0 / 7.0 + u2 / 9.0))));
    exponent + 2.0 * std::f64::consts::LOG2_E * atanh
}

/// The longest step (magnitude, in the field) on which the last two terms
/// of `c` each stay within `atol`, times the safety factor: infinite when
/// both vanish.
pub(super) fn reach(c: &[f64; SERIES_TERMS], atol: f64) -> f64 {
    let log_atol = log2(atol);
    let mut reach_log = f64::INFINITY;
    for n in [SERIES_DEGREE - 1, SERIES_DEGREE] {
        let size = c[n].abs();
        if size >= f64::MIN_POSITIVE {
            reach_log = reach_log.min((log_atol - log2(size)) / n as f64);
        }
    }
    if reach_log.is_finite() {
        STEP_SAFETY * exp2(reach_log)
    } else {
        f64::INFINITY
    }
}

/// The step the expansion allows: the solution's last terms within `atol`,
/// and on the reversible branch the offset's terms too (its root is where
/// the branch ends), within the stability bound (on the irreversible branch
/// [`DAMPED_REACH`], the polynomial of a step past [`STABLE_REACH`] then
/// [`damp`](super::damp)ed; on the reversible one [`STABLE_REACH`]) and the series' own
/// reach ([`Expansion::reach`]). `None` where the plain stability bound would cut the
/// step to less than a sixth of what the terms allow (`STIFF_RATIO`), or
/// to less than a twentieth of the anhysteretic width `a`: a stiff stretch (a pinning
/// small against `a`), which the exponential scheme integrates with the
/// relaxation exact in steps of the curve's scale, where the series' would
/// be of the pinning's (on the paper's curve with k = 100 A/m, 7x the
/// evaluations).
pub fn step_length(e: &Expansion, irreversible: bool, atol: f64, a: f64) -> Option<StepLength> {
    if !stable_enough(e.relaxation, a) {
        return None;
    }
    let stable = STABLE_REACH / e.relaxation;
    let bound = if irreversible {
        DAMPED_REACH / e.relaxation
    } else {
        stable
    };
    let longest = bound.min(e.reach);
    let within =
        |len: f64| allows(&e.y, atol, len) && (irreversible || allows(&e.offset, atol, len));
    let len = if within(longest) {
        // The common step in saturation, limited by its stability: the
        // terms' own reach is not needed, only whether it is stiff.
        if within(STIFF_RATIO * stable) {
            return None;
        }
        longest
    } else {
        let of_y = reach(&e.y, atol);
        let terms = if irreversible {
            of_y
        } else {
            of_y.min(reach(&e.offset, atol))
        };
        if terms > STIFF_RATIO * stable {
            return None;
        }
        terms.min(longest)
    };
    Some(StepLength { len, stable })
}

/// Whether the last two terms of `c` stay within `atol` on a step of `len`
/// ([`reach`] at least `len`, up to its logarithms' rounding), by
/// multiplications.
#[inline]
pub(super) fn allows(c: &[f64; SERIES_TERMS], atol: f64, len: f64) -> bool {
    let x = len / STEP_SAFETY;
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    c[SERIES_DEGREE - 1].abs() * (x8 * x2 * x) <= atol && c[SERIES_DEGREE].abs() * (x8 * x4) <= atol
}

/// What [`step_length`] allows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepLength {
    pub len: f64,
    /// The longest step the plain series is stable for: a longer one (on the
    /// irreversible branch) takes the damped polynomial ([`damp`](super::damp)).
    pub stable: f64,
}

//! The Dormand-Prince 5(4) pair with Shampine's continuous extension, for a
//! system without the partial derivatives the exponential scheme needs (the
//! anisotropic curve): a trial step with its error estimate, its end's
//! stiffness test, and the quartic dense output that the [`Segment`] corrects
//! at its midpoint.

use super::segment::Segment;
use super::system::{Branch, PathOde};
use super::trial::Trial;

/// Evaluations of `f` per trial step (stages 2 to 6 and the end point); a
/// trial within the end point's tolerance makes one more, for the
/// interpolant's midpoint correction.
pub(super) const EVALUATIONS_PER_STEP: u32 = 6;

/// `|h*df/dy|` beyond which a step is taken as limited by stability (the
/// edge of the pair's stability region on the negative axis is ~3.3).
const STIFF_LIMIT: f64 = 3.25;

/// Differences of stage values below this fraction of the values are taken
/// as rounding (about 4500 ulps).
const STAGE_NOISE: f64 = 1e-12;

// Dormand-Prince 5(4) tableau (the sensitivities of the field path are
// integrated with it too, crate::adaptive::sensitivity).
pub(crate) const C2: f64 = 1.0 / 5.0;
pub(crate) const C3: f64 = 3.0 / 10.0;
pub(crate) const C4: f64 = 4.0 / 5.0;
pub(crate) const C5: f64 = 8.0 / 9.0;
pub(crate) const A21: f64 = 1.0 / 5.0;
pub(crate) const A31: f64 = 3.0 / 40.0;
pub(crate) const A32: f64 = 9.0 / 40.0;
pub(crate) const A41: f64 = 44.0 / 45.0;
pub(crate) const A42: f64 = -56.0 / 15.0;
pub(crate) const A43: f64 = 32.0 / 9.0;
pub(crate) const A51: f64 = 19372.0 / 6561.0;
pub(crate) const A52: f64 = -25360.0 / 2187.0;
pub(crate) const A53: f64 = 64448.0 / 6561.0;
pub(crate) const A54: f64 = -212.0 / 729.0;
pub(crate) const A61: f64 = 9017.0 / 3168.0;
pub(crate) const A62: f64 = -355.0 / 33.0;
pub(crate) const A63: f64 = 46732.0 / 5247.0;
pub(crate) const A64: f64 = 49.0 / 176.0;
pub(crate) const A65: f64 = -5103.0 / 18656.0;
pub(crate) const B1: f64 = 35.0 / 384.0;
pub(crate) const B3: f64 = 500.0 / 1113.0;
pub(crate) const B4: f64 = 125.0 / 192.0;
pub(crate) const B5: f64 = -2187.0 / 6784.0;
pub(crate) const B6: f64 = 11.0 / 84.0;
// Difference of the 5th- and 4th-order weights: the local error estimate.
pub(crate) const E1: f64 = 71.0 / 57600.0;
pub(crate) const E3: f64 = -71.0 / 16695.0;
pub(crate) const E4: f64 = 71.0 / 1920.0;
pub(crate) const E5: f64 = -17253.0 / 339200.0;
pub(crate) const E6: f64 = 22.0 / 525.0;
pub(crate) const E7: f64 = -1.0 / 40.0;
// Shampine's 4th-order continuous extension.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

#[inline]
pub(super) fn dp_step<O: PathOde>(
    ode: &O,
    x: f64,
    y: f64,
    k1: f64,
    h: f64,
    branch: Branch,
) -> Trial {
    let f = |x, y| ode.rhs_on(x, y, branch);
    let k2 = f(x + C2 * h, y + h * (A21 * k1));
    let k3 = f(x + C3 * h, y + h * (A31 * k1 + A32 * k2));
    let k4 = f(x + C4 * h, y + h * (A41 * k1 + A42 * k2 + A43 * k3));
    let k5 = f(
        x + C5 * h,
        y + h * (A51 * k1 + A52 * k2 + A53 * k3 + A54 * k4),
    );
    let x1 = x + h;
    let y6 = y + h * (A61 * k1 + A62 * k2 + A63 * k3 + A64 * k4 + A65 * k5);
    let k6 = f(x1, y6);
    let dy = h * (B1 * k1 + B3 * k3 + B4 * k4 + B5 * k5 + B6 * k6);
    let y1 = y + dy;
    let end = ode.end_point(x1, y1, branch);
    let k7 = end.rhs;
    let err = h * (E1 * k1 + E3 * k3 + E4 * k4 + E5 * k5 + E6 * k6 + E7 * k7);
    let r3 = h * k1 - dy;
    let r4 = dy - h * k7 - r3;
    let r5 = h * (D1 * k1 + D3 * k3 + D4 * k4 + D5 * k5 + D6 * k6 + D7 * k7);
    Trial {
        seg: Segment {
            x0: x,
            x1,
            r: [y, dy, r3, r4, r5],
            f1: k7,
            q: None,
            end: None,
        },
        err: err.abs(),
        mid: 0.0,
        // h*df/dy from the two stages at the end point (Hairer's stiffness
        // test for this pair): past 3.25 the step is limited by stability.
        // Only where the two stages differ by more than rounding: else the
        // quotient is noise, and a decision on noise would make the step
        // sequence depend on the platform's last bits.
        stiff: (y1 - y6).abs() > STAGE_NOISE * (y.abs() + dy.abs())
            && (h * (k7 - k6)).abs() > STIFF_LIMIT * (y1 - y6).abs(),
        g1: end.switch,
        flagged: end.flagged,
    }
}

//! The dense output of an accepted step: a [`Segment`] (the pair's quartic
//! with its midpoint correction, or the exponential scheme's quintic
//! Hermite interpolant, in one basis) or a series step's polynomial over
//! the segment's interval.

use super::system::PathOde;
use crate::polynomial::{self, SERIES_TERMS};

/// One accepted step with its dense output
/// `y(theta) = r1 + theta*(r2 + (1-theta)*(r3 + theta*(r4 + (1-theta)*r5)))`
/// (Shampine's, of 4th order) plus the midpoint correction
/// `q*theta^2*(1-theta)^2*(2*theta-1)`, `theta = (x - x0)/(x1 - x0)`.
///
/// The pair's own estimate bounds the error at a step's end, not inside it,
/// and on a curved stretch (after a reversal) the 4th-order interpolant can
/// be an order of magnitude worse than the end point. The correction makes the
/// interpolant's slope at the midpoint equal to `f` there (one evaluation),
/// which removes the antisymmetric part of its error, and its size is the
/// estimate of that error that the step control bounds (see [`advance`](super::advance)).
///
/// A step of the exponential scheme holds its quintic Hermite interpolant in
/// the same basis, `q` being part of it (from the curvature at both ends).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub x0: f64,
    pub x1: f64,
    pub(super) r: [f64; 5],
    /// `f(x1, y1)`: the first stage of the next step (FSAL).
    pub(super) f1: f64,
    /// The midpoint correction (or the Hermite interpolant's last
    /// coefficient, from its step), once computed: part of the memory, so a
    /// restored segment reads as it did without recomputing it (the
    /// Hermite's from the step's linearizations, which its ends alone do not
    /// give where the step ends at the switch: on which side is a matter of
    /// rounding).
    pub(super) q: Option<f64>,
    /// The exponential scheme's `(df/dy, df/dx)` at `(x1, y1)` (with `f1`, the
    /// linearization the next step starts from): kept, not part of the memory
    /// (recomputed exactly). Only these two: a segment a few bytes larger is
    /// copied by a `memcpy` call instead of inline moves.
    pub(super) end: Option<[f64; 2]>,
}

impl Segment {
    /// A segment of zero length at one point.
    pub(super) fn point(x: f64, y: f64, f: f64) -> Segment {
        Segment {
            x0: x,
            x1: x,
            r: [y, 0.0, 0.0, 0.0, 0.0],
            f1: f,
            q: Some(0.0),
            end: None,
        }
    }

    /// The ends of a series step from `x0` to `x1` with the polynomial
    /// `sum b[n] theta^n` (which [`Path::series`] keeps): the segment's own
    /// dense output is not read.
    pub(super) fn ends_of_series(x0: f64, x1: f64, b: &[f64; SERIES_TERMS]) -> Segment {
        let y0 = b[0];
        let (y1, slope) = polynomial::eval_with_slope(b, 1.0);
        Segment {
            x0,
            x1,
            r: [y0, y1 - y0, 0.0, 0.0, 0.0],
            f1: slope / (x1 - x0),
            q: Some(0.0),
            end: None,
        }
    }

    pub fn y1(&self) -> f64 {
        self.r[0] + self.r[1]
    }

    #[inline(always)]
    pub(super) fn at_theta(&self, t: f64, q: f64) -> f64 {
        let [r1, r2, r3, r4, r5] = self.r;
        let u = 1.0 - t;
        r1 + t * (r2 + u * (r3 + t * (r4 + u * (r5 + q * (t - u)))))
    }

    /// The midpoint correction `q` (see the type): `8*(h*f_mid - y'(1/2))`
    /// with the quartic's `y'(1/2) = r2 + r4/4` (in theta) and `f_mid` taken
    /// at the quartic's midpoint value. Counts its evaluation.
    pub(super) fn correction<O: PathOde>(&mut self, ode: &O, evaluations: &mut u32) -> f64 {
        if let Some(q) = self.q {
            return q;
        }
        let h = self.x1 - self.x0;
        let [_, r2, _, r4, _] = self.r;
        let f_mid = ode.rhs(self.x0 + 0.5 * h, self.at_theta(0.5, 0.0));
        *evaluations = evaluations.saturating_add(1);
        let q = 8.0 * (h * f_mid - r2 - 0.25 * r4);
        // A non-finite slope inside the step (a capped pole) leaves the quartic.
        let q = if q.is_finite() { q } else { 0.0 };
        self.q = Some(q);
        q
    }

    /// Dense output at `x` (which should lie in `[x0, x1]`) if the interpolant
    /// is complete (`q` computed, or not needed there).
    #[inline]
    pub(super) fn read(&self, x: f64) -> Option<f64> {
        if x == self.x1 {
            return Some(self.y1());
        }
        let span = self.x1 - self.x0;
        if span == 0.0 {
            return Some(self.r[0]);
        }
        Some(self.at_theta((x - self.x0) / span, self.q?))
    }

    /// Dense output at `x` (which should lie in `[x0, x1]`), computing the
    /// midpoint correction first if it is not yet.
    #[inline]
    pub(super) fn value<O: PathOde>(&mut self, ode: &O, x: f64, evaluations: &mut u32) -> f64 {
        if let Some(y) = self.read(x) {
            return y;
        }
        let q = self.correction(ode, evaluations);
        self.at_theta((x - self.x0) / (self.x1 - self.x0), q)
    }

    /// [`Segment::at_theta`] with its derivative in `theta`.
    #[inline(always)]
    pub(super) fn at_theta_with_slope(&self, t: f64, q: f64) -> (f64, f64) {
        let [r1, r2, r3, r4, r5] = self.r;
        let u = 1.0 - t;
        let d = r5 + q * (t - u);
        let c = r4 + u * d;
        let b = r3 + t * c;
        let a = r2 + u * b;
        let dc = 2.0 * q * u - d;
        let db = c + t * dc;
        let da = u * db - b;
        (r1 + t * a, a + t * da)
    }

    /// A move in direction `s` to the first point where `y` reaches
    /// `level`, within `|x| <= limit`: covered by this step if its end
    /// reaches either.
    #[inline]
    pub(super) fn covers_level(&self, s: f64, level: f64, limit: f64) -> bool {
        s * (self.y1() - level) >= 0.0 || s * self.x1 >= limit
    }
}

/// `y(x)` on a series step (`x` in its interval), as [`Segment::read`].
#[inline]
pub(super) fn read_series(seg: &Segment, b: &[f64; SERIES_TERMS], x: f64) -> f64 {
    if x == seg.x1 {
        return seg.y1();
    }
    let span = seg.x1 - seg.x0;
    if span == 0.0 {
        return seg.r[0];
    }
    polynomial::eval(b, (x - seg.x0) / span)
}

/// A bound on `|y''|` in `theta` over `[0, 1]` of the dense output with
/// coefficients `r` and last coefficient `q`: the second derivatives of its
/// basis terms (`t u`, `t^2 u`, `t^2 u^2` and `t^2 u^2 (2t - 1)`, `u = 1 - t`)
/// are at most 2, 4, 2 and 2 in magnitude there.
#[inline]
pub(super) fn curvature_bound(r: &[f64; 5], q: f64) -> f64 {
    2.0 * (r[2].abs() + 2.0 * r[3].abs() + r[4].abs() + q.abs())
}

//! The polynomials of the Taylor series steps: degree [`SERIES_DEGREE`] in
//! the distance moved or in a step's fraction, with their evaluation,
//! derivative, scaling, curvature bound, first sign change, and the
//! convolution of the series recurrences.

use crate::roots;

/// Degree of the series.
pub const SERIES_DEGREE: usize = 12;

/// Coefficients of a series: orders 0 to [`SERIES_DEGREE`].
pub const SERIES_TERMS: usize = SERIES_DEGREE + 1;

/// `sum x[j] y[n - j]` over `j` in `0..x.len()`, with `y_end` the slice of
/// `y` that ends at `y[n]` (`y_end` reversed against `x`).
#[inline(always)]
pub(crate) fn convolve(x: &[f64], y_end: &[f64]) -> f64 {
    x.iter()
        .zip(y_end.iter().rev())
        .fold(0.0, |sum, (a, b)| sum + a * b)
}

/// `sum c[n] s^n`.
#[inline]
pub fn eval(c: &[f64; SERIES_TERMS], s: f64) -> f64 {
    estrin(c, s)
}

/// A polynomial of degree 12 by Estrin's scheme: pairs, then pairs of pairs
/// with `s^2`, `s^4`, `s^8`. Its longest chain of dependent operations is
/// seven long where Horner's rule's is twenty-four, and a sample read off a
/// step (or a Newton step of a level search) is mostly that chain; the terms
/// of a step's series fall off fast enough that the rounding of either is
/// far below the tolerance.
#[inline(always)]
fn estrin(c: &[f64; SERIES_TERMS], s: f64) -> f64 {
    let [c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, c12] = *c;
    let s2 = s * s;
    let s4 = s2 * s2;
    let s8 = s4 * s4;
    let low = ((c0 + c1 * s) + s2 * (c2 + c3 * s)) + s4 * ((c4 + c5 * s) + s2 * (c6 + c7 * s));
    let high = ((c8 + c9 * s) + s2 * (c10 + c11 * s)) + s4 * c12;
    low + s8 * high
}

/// `sum c[n] s^n` and its derivative in `s`.
#[inline]
pub fn eval_with_slope(c: &[f64; SERIES_TERMS], s: f64) -> (f64, f64) {
    (estrin(c, s), estrin(&derivative(c), s))
}

/// The derivative's coefficients: `n c[n]` at `n - 1` (degree 11: the last 0).
#[inline]
pub fn derivative(c: &[f64; SERIES_TERMS]) -> [f64; SERIES_TERMS] {
    let mut d = [0.0; SERIES_TERMS];
    for n in 1..SERIES_TERMS {
        d[n - 1] = n as f64 * c[n];
    }
    d
}

/// The series in `theta = s/span`: `b[n] = c[n] span^n`.
pub fn scaled(c: &[f64; SERIES_TERMS], span: f64) -> [f64; SERIES_TERMS] {
    let mut b = *c;
    let mut power = 1.0;
    for bn in &mut b {
        *bn *= power;
        power *= span;
    }
    b
}

/// A bound on the second derivative of `sum b[n] theta^n` over `[0, 1]`:
/// `sum n (n - 1) |b[n]|`.
pub fn curvature_bound(b: &[f64; SERIES_TERMS]) -> f64 {
    b.iter()
        .enumerate()
        .skip(2)
        .map(|(n, bn)| (n * (n - 1)) as f64 * bn.abs())
        .sum()
}

/// The first distance `d` in `[0, len]` at which `g(d) = sum g[n] d^n`
/// turns positive: `Some(0)` if it is at the start, `None` if it does not
/// within `len`.
pub fn first_rise(g: &[f64; SERIES_TERMS], len: f64) -> Option<f64> {
    let at = |d: f64| eval(g, d);
    let g0 = g[0];
    if g0 > 0.0 {
        return Some(0.0);
    }
    // The first sign change on a grid of quarters (a polynomial this close to
    // the solution's switching function turns at most once on a step), then
    // regula falsi to the last bits.
    const PIECES: usize = 4;
    let (mut lo, mut g_lo) = (0.0, g0);
    for i in 1..=PIECES {
        let hi = len * i as f64 / PIECES as f64;
        let g_hi = at(hi);
        if g_hi > 0.0 {
            if g_lo == 0.0 {
                return Some(lo);
            }
            let found: Result<f64, std::convert::Infallible> = roots::illinois(
                |d| Ok(at(d)),
                (lo, g_lo),
                (hi, g_hi),
                |_, _, a, b| (b - a).abs() <= 1e-15 * len,
                100,
            );
            let root = found.unwrap_or_else(|never| match never {});
            return Some(root);
        }
        (lo, g_lo) = (hi, g_hi);
    }
    None
}

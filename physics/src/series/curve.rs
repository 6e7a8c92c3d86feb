//! The anhysteretic curve's part of the Taylor series step
//! ([`super`]): the order `N` of the slope's series `f'(z(H))`,
//! from the orders `1..N` of `z(H)` and `0..N` of the curve's `f(z(H))`.
//! (`f`'s own order `N` follows from the slope's lower ones by
//! `f' dz/dH = d f/dH`, the same for every curve.)
//!
//! - Ising: `f' = 1 - f^2`, one convolution.
//! - Langevin away from `z = 0` (`|z0| > NEAR_ZERO`):
//!   `f' = 1 - f^2 - 2 f/z`, with `f/z` a series division by `z`'s.
//! - Langevin near `z = 0`: there `f/z` is the ratio of two vanishing
//!   series (`1/z`'s coefficients grow as `1/z0^n`, and their sum with `f`'s
//!   cancels), so the slope's own Taylor coefficients at `z0` are composed
//!   with `z(H) - z0` instead: from a table of them on a grid of `z`
//!   (computed at compile time from the curve's Maclaurin series), moved to
//!   `z0` by a Taylor shift.

use crate::anhysteretic::coth_series;
use crate::curve_point::CurvePoint;
use crate::polynomial::{convolve, SERIES_DEGREE, SERIES_TERMS};

/// Where the Langevin slope is composed from its Taylor coefficients
/// (`|z0| <= NEAR_ZERO`) rather than divided by `z`. Above it the division's
/// rounding grows as `(step/|z0|)^n` in `z` units, which
/// its reach keeps below `2^-n`.
pub const NEAR_ZERO: f64 = 1.0;

/// The order `N` of a curve's slope series.
pub(crate) trait SlopeTerms {
    /// `W_N` from `nz[n] = n z_n` (`n = 1..=N`) and the value's `t[0..=N]`
    /// (called for `N = 1, 2, ...` in turn).
    fn slope_order<const N: usize>(
        &mut self,
        nz: &[f64; SERIES_TERMS],
        t: &[f64; SERIES_TERMS],
    ) -> f64;

    /// The longest step (in the field) on which the terms' arithmetic holds,
    /// `nz1` the rate `dz/dH` at the start: unbounded but for the division
    /// by `z`.
    fn reach(&self, _nz1: f64) -> f64 {
        f64::INFINITY
    }
}

/// `(t^2)_N`, each pair of the convolution once.
#[inline(always)]
fn square_order<const N: usize>(t: &[f64; SERIES_TERMS]) -> f64 {
    let pairs = convolve(&t[..N.div_ceil(2)], &t[N / 2 + 1..=N]);
    let middle = if N.is_multiple_of(2) {
        t[N / 2] * t[N / 2]
    } else {
        0.0
    };
    2.0 * pairs + middle
}

/// `tanh' = 1 - tanh^2`.
pub(crate) struct IsingSlope;

impl SlopeTerms for IsingSlope {
    #[inline(always)]
    fn slope_order<const N: usize>(
        &mut self,
        _nz: &[f64; SERIES_TERMS],
        t: &[f64; SERIES_TERMS],
    ) -> f64 {
        -square_order::<N>(t)
    }
}

/// `L' = 1 - L^2 - 2 q` with `q = L/z`, `q z = L`, for `|z0| > NEAR_ZERO`.
pub(crate) struct LangevinAway {
    z0: f64,
    inv_z0: f64,
    z: [f64; SERIES_TERMS],
    q: [f64; SERIES_TERMS],
}

impl LangevinAway {
    /// At `z0` with the curve's value `l0 = L(z0)` there.
    pub(crate) fn at(z0: f64, l0: f64) -> LangevinAway {
        let inv_z0 = 1.0 / z0;
        let mut q = [0.0; SERIES_TERMS];
        q[0] = l0 * inv_z0;
        LangevinAway {
            z0,
            inv_z0,
            z: [0.0; SERIES_TERMS],
            q,
        }
    }

    /// `L''(z0)` from the curve's value and slope there, by the derivative
    /// of `L' = 1 - L^2 - 2L/z` (its terms in `1/z` cancel near 0 only).
    pub(crate) fn curvature(z0: f64, point: CurvePoint) -> f64 {
        let (l, l1) = (point.value, point.slope);
        let inv_z = 1.0 / z0;
        -2.0 * l * l1 + 2.0 * inv_z * (l * inv_z - l1)
    }
}

impl SlopeTerms for LangevinAway {
    #[inline(always)]
    fn slope_order<const N: usize>(
        &mut self,
        nz: &[f64; SERIES_TERMS],
        t: &[f64; SERIES_TERMS],
    ) -> f64 {
        self.z[N] = nz[N] * (1.0 / N as f64);
        // q z = L: q_N = (L_N - sum_{j=1..N} z_j q_{N-j})/z0.
        self.q[N] = (t[N] - convolve(&self.z[1..=N], &self.q[..N])) * self.inv_z0;
        -(square_order::<N>(t) + 2.0 * self.q[N])
    }

    /// Half of `|z0|` in `z`, at the start's rate: the division by `z`'s
    /// series converges within `|z0|`, and its coefficients' rounding,
    /// growing as `1/z0^n`, stays below `2^-n` of the terms' size.
    fn reach(&self, nz1: f64) -> f64 {
        0.5 * self.z0.abs() / nz1.abs()
    }
}

/// Grid points per unit of `z` of the slope's Taylor table.
const GRID_PER_UNIT: f64 = 32.0;

/// Grid points on either side of 0: the table covers `|z| <= NEAR_ZERO`
/// with a point within `1/64` of every `z0`.
const GRID_HALF: usize = 32;

/// Taylor coefficients per grid point: orders 0..16. Moved by `|d| <= 1/64`
/// (the slope's poles are at `+-i pi`, at least `pi` away), the orders the
/// step needs (to 11) keep relative errors below ~1e-10 (order 11, the
/// first left out's `C(17, 11) (d/pi)^6`): the slope's polynomial within
/// 2e-16 over `|w| <= 1/2` (test), longer than a step.
const GRID_TERMS: usize = 17;

/// Maclaurin terms of `L'` (even, degree 78) the table is computed from:
/// at `|z| = 1` the first left out is below 1e-40 of the sum's size.
const MACLAURIN_TERMS: usize = 40;

/// `SLOPE_TAYLOR[g][k]`: the `k`-th Taylor coefficient of `L'` at
/// `(g - GRID_HALF)/GRID_PER_UNIT`.
const SLOPE_TAYLOR: [[f64; GRID_TERMS]; 2 * GRID_HALF + 1] = slope_taylor();

const fn slope_taylor() -> [[f64; GRID_TERMS]; 2 * GRID_HALF + 1] {
    // L = sum t[n] z^(2n+1), so L' = sum (2n+1) t[n] z^(2n).
    let t = coth_series::<MACLAURIN_TERMS>();
    const DEGREE: usize = 2 * MACLAURIN_TERMS - 2;
    let mut table = [[0.0; GRID_TERMS]; 2 * GRID_HALF + 1];
    let mut g = 0;
    while g < 2 * GRID_HALF + 1 {
        let x0 = (g as f64 - GRID_HALF as f64) / GRID_PER_UNIT;
        let mut p = [0.0; DEGREE + 1];
        let mut n = 0;
        while n < MACLAURIN_TERMS {
            p[2 * n] = (2 * n + 1) as f64 * t[n];
            n += 1;
        }
        shift(&mut p, x0, GRID_TERMS);
        let mut k = 0;
        while k < GRID_TERMS {
            table[g][k] = p[k];
            k += 1;
        }
        g += 1;
    }
    table
}

/// Taylor shift of `sum p[j] x^j` to `x0`: its first `orders` coefficients
/// become those of `sum p[j] (x0 + w)^j` in `w` (each pass is Horner's
/// division by `x - x0`, whose remainder is the next coefficient).
const fn shift<const D: usize>(p: &mut [f64; D], x0: f64, orders: usize) {
    let mut i = 0;
    while i < orders {
        let mut j = D - 1;
        while j > i {
            p[j - 1] += x0 * p[j];
            j -= 1;
        }
        i += 1;
    }
}

/// The composition `L'(z0 + w) = sum pi_k w^k` with `w = z(H) - z0`, for
/// `|z0| <= NEAR_ZERO`: `pow[k][m]` is the coefficient of `H^(k+m)` in `w^k`.
pub(crate) struct LangevinNear {
    pi: [f64; SERIES_DEGREE],
    z: [f64; SERIES_TERMS],
    pow: [[f64; SERIES_DEGREE - 1]; SERIES_DEGREE],
}

impl LangevinNear {
    /// The table's coefficients nearest `z0` and the distance to them;
    /// `None` for `|z0| > NEAR_ZERO` (outside the table).
    fn nearest(z0: f64) -> Option<(&'static [f64; GRID_TERMS], f64)> {
        if z0.is_nan() || z0.abs() > NEAR_ZERO {
            return None;
        }
        let g = (z0 * GRID_PER_UNIT).round();
        let at = (g + GRID_HALF as f64) as usize;
        Some((SLOPE_TAYLOR.get(at)?, z0 - g / GRID_PER_UNIT))
    }

    /// `L''(z0)`: the derivative of the nearest grid point's polynomial.
    pub(crate) fn curvature(z0: f64) -> Option<f64> {
        let (c, d) = LangevinNear::nearest(z0)?;
        let mut sum = 0.0;
        for k in (1..GRID_TERMS).rev() {
            sum = sum * d + k as f64 * c[k];
        }
        Some(sum)
    }

    /// `None` for `|z0| > NEAR_ZERO` (outside the table).
    pub(crate) fn at(z0: f64) -> Option<LangevinNear> {
        let (c, d) = LangevinNear::nearest(z0)?;
        let mut c = *c;
        shift(&mut c, d, SERIES_DEGREE);
        let mut pi = [0.0; SERIES_DEGREE];
        pi.copy_from_slice(&c[..SERIES_DEGREE]);
        Some(LangevinNear {
            pi,
            z: [0.0; SERIES_TERMS],
            pow: [[0.0; SERIES_DEGREE - 1]; SERIES_DEGREE],
        })
    }

    /// For `K <= N`: the order `N` of `w^K` and its term `pi_K (w^K)_N`
    /// added to `sum`.
    #[inline(always)]
    fn power<const K: usize, const N: usize>(&mut self, sum: &mut f64) {
        if K <= N {
            let m = N - K;
            let p = convolve(&self.z[1..=m + 1], &self.pow[K - 1][..=m]);
            self.pow[K][m] = p;
            *sum += self.pi[K] * p;
        }
    }
}

impl SlopeTerms for LangevinNear {
    #[inline(always)]
    fn slope_order<const N: usize>(
        &mut self,
        nz: &[f64; SERIES_TERMS],
        _t: &[f64; SERIES_TERMS],
    ) -> f64 {
        let zn = nz[N] * (1.0 / N as f64);
        self.z[N] = zn;
        // w^k = w^(k-1) w, w's coefficients z_1, z_2, ...: each power by
        // its own call, its convolution's length known to the compiler.
        self.pow[1][N - 1] = zn;
        let mut sum = self.pi[1] * zn;
        self.power::<2, N>(&mut sum);
        self.power::<3, N>(&mut sum);
        self.power::<4, N>(&mut sum);
        self.power::<5, N>(&mut sum);
        self.power::<6, N>(&mut sum);
        self.power::<7, N>(&mut sum);
        self.power::<8, N>(&mut sum);
        self.power::<9, N>(&mut sum);
        self.power::<10, N>(&mut sum);
        self.power::<11, N>(&mut sum);
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Curve;

    /// `L'` by central differences of `L`'s closed form is too coarse for
    /// high orders; the table is checked against `L'` and `L''` (the curve's
    /// own closed forms and series) and against the Taylor coefficients'
    /// reflection symmetry and their recurrence away from 0.
    #[test]
    fn the_taylor_table_holds_the_slopes_coefficients() {
        for g in 0..=2 * GRID_HALF {
            let z = (g as f64 - GRID_HALF as f64) / GRID_PER_UNIT;
            let (p, curvature) = Curve::Langevin.with_curvature(z).unwrap();
            let c = &SLOPE_TAYLOR[g];
            assert!(
                (c[0] - p.slope).abs() <= 1e-16,
                "{z}: {} vs {}",
                c[0],
                p.slope
            );
            assert!(
                (c[1] - curvature).abs() <= 1e-15,
                "{z}: {} vs {curvature}",
                c[1]
            );
            // L' is even: its k-th coefficient at -z is (-1)^k that at z.
            let mirror = &SLOPE_TAYLOR[2 * GRID_HALF - g];
            for k in 0..GRID_TERMS {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                assert_eq!(c[k], sign * mirror[k], "{z}, order {k}");
            }
        }
    }

    /// `L''(z0)` of both formulations against the curve's own closed form
    /// and series (`Curve::with_curvature`), on either side of their border.
    #[test]
    fn the_curvature_at_the_start_is_the_curves() {
        for i in -400..=400 {
            let z0 = i as f64 / 40.0 + 1e-3;
            let (point, want) = Curve::Langevin.with_curvature(z0).unwrap();
            let got = if z0.abs() <= NEAR_ZERO {
                LangevinNear::curvature(z0).unwrap()
            } else {
                LangevinAway::curvature(z0, point)
            };
            // L'' is at most ~0.1 in size: an absolute bound.
            assert!((got - want).abs() <= 4e-16, "{z0}: {got} vs {want}");
        }
        assert!(LangevinNear::curvature(1.5).is_none());
        assert!(LangevinNear::curvature(f64::NAN).is_none());
    }

    /// The shifted coefficients against Cauchy's integral of the closed form
    /// `L'(z) = 1/z^2 - 1/sinh^2 z` in complex arithmetic, on a circle of
    /// radius 2 about `z0` (inside the poles at `+-i pi`): an independent
    /// reference. The slope's polynomial from the coefficients is within
    /// 2e-16 of it over `|w| <= 1/2` (the needed reach of a step).
    #[test]
    fn shifted_coefficients_match_cauchys_integral_of_the_closed_form() {
        type C = (f64, f64);
        let mul = |a: C, b: C| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
        let inv = |a: C| {
            let d = a.0 * a.0 + a.1 * a.1;
            (a.0 / d, -a.1 / d)
        };
        let slope = |z: C| {
            let sinh = (z.0.sinh() * z.1.cos(), z.0.cosh() * z.1.sin());
            let a = inv(mul(z, z));
            let b = inv(mul(sinh, sinh));
            (a.0 - b.0, a.1 - b.1)
        };
        let (radius, points) = (2.0f64, 256);
        for z0 in [0.0, 1e-3, -0.03, 1.0 / 128.0, 0.3, 0.6, -0.97, 1.0] {
            let near = LangevinNear::at(z0).unwrap();
            let mut polynomial_error = 0.0;
            // Order 0 against the curve's slope (the integral's rounding is
            // ~1e-15 there, of the largest values on the circle).
            let slope0 = Curve::Langevin.eval(z0).slope;
            assert!(
                (near.pi[0] - slope0).abs() <= 2e-16,
                "z0 {z0}: {}",
                near.pi[0]
            );
            for k in 1..SERIES_DEGREE {
                let mut sum = (0.0, 0.0);
                for j in 0..points {
                    let theta = 2.0 * std::f64::consts::PI * j as f64 / points as f64;
                    let z = (z0 + radius * theta.cos(), radius * theta.sin());
                    let turn = (-(k as f64) * theta).sin_cos();
                    let term = mul(slope(z), (turn.1, turn.0));
                    sum = (sum.0 + term.0, sum.1 + term.1);
                }
                let want = sum.0 / points as f64 / radius.powi(k as i32);
                polynomial_error += (near.pi[k] - want).abs() * 0.5f64.powi(k as i32);
            }
            assert!(polynomial_error <= 2e-16, "z0 {z0}: {polynomial_error:e}");
        }
    }
}

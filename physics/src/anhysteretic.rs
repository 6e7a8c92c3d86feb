//! Anhysteretic magnetization curves, normalized: `Man = Ms * f(z)`, `z = He / a`.

pub use crate::curve_point::CurvePoint;

use crate::anisotropic::anisotropic;

/// Which anhysteretic function the model uses.
///
/// A curve is a function of `z = He/a` alone: the anisotropic one carries its
/// shape in dimensionless form, `beta = K_an*cos(2 psi)/(mu0*Ms*a)`, the only
/// combination of K_an and psi it depends on (docs/anisotropic.md); build it
/// from the physical parameters with [`crate::Anisotropy::curve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Curve {
    /// Ising spin relation, `f(z) = tanh(z)` (paper eq. 2).
    Ising,
    /// Langevin function, `f(z) = coth(z) - 1/z` (paper eq. 1).
    Langevin,
    /// The anisotropic energy average of Ramesh, Jiles and Bi mixed with the
    /// Langevin function: `f = t*f_an(z; beta) + (1 - t)*L(z)`, `0 <= t <= 1`
    /// (t = 1 the pure anisotropic form). beta = 0 is the Langevin curve exactly.
    Anisotropic { beta: f64, t: f64 },
}

/// `f = value/den`, `f' = slope/den^2`, `den > 0`. Lets the susceptibility
/// combine everything into one division.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveFraction {
    pub value: f64,
    pub slope: f64,
    pub den: f64,
}

impl Curve {
    /// `f(z)` and `f'(z)` as [`CurveFraction`]: the same function as
    /// [`Curve::eval`] without its divisions (rounding may differ in the last
    /// bits). `den` lies in [0.86, 2].
    #[inline(always)]
    pub fn fraction(self, z: f64) -> CurveFraction {
        match self {
            Curve::Ising => ising_fraction(z),
            // The anisotropic curve without anisotropy is the Langevin
            // function bit for bit, as in `eval`.
            Curve::Langevin
            | Curve::Anisotropic { beta: 0.0, .. }
            | Curve::Anisotropic { t: 0.0, .. }
                if z.abs() >= LANGEVIN_SERIES_BELOW =>
            {
                langevin_closed_fraction(z)
            }
            _ => {
                let p = self.eval(z);
                CurveFraction {
                    value: p.value,
                    slope: p.slope,
                    den: 1.0,
                }
            }
        }
    }

    /// The curve's name, as the FMU's enumeration items and the parameter
    /// file spell it ("Mixed" is the anisotropic curve with t < 1).
    /// `f(z)`, `f'(z)` and `f''(z)` where the curve has its second derivative
    /// in closed form (Ising and Langevin; `None` for the anisotropic curve,
    /// which the integrator then steps without it).
    #[inline]
    pub fn with_curvature(self, z: f64) -> Option<(CurvePoint, f64)> {
        match self {
            Curve::Ising => {
                let p = ising(z);
                // (tanh)'' = -2 tanh sech^2.
                Some((p, -2.0 * p.value * p.slope))
            }
            Curve::Langevin => Some((langevin(z), langevin_curvature(z))),
            // Without anisotropy the curve is the Langevin function bit for
            // bit (as in `eval`), and so is its integration.
            Curve::Anisotropic { beta, t } if beta == 0.0 || t == 0.0 => {
                Some((langevin(z), langevin_curvature(z)))
            }
            Curve::Anisotropic { .. } => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Curve::Ising => "Ising",
            Curve::Langevin => "Langevin",
            Curve::Anisotropic { t, .. } if t < 1.0 => "Mixed",
            Curve::Anisotropic { .. } => "Anisotropic",
        }
    }

    /// `f(z)` and `f'(z)`; finite and accurate for every finite `z`.
    #[inline]
    pub fn eval(self, z: f64) -> CurvePoint {
        match self {
            Curve::Ising => ising(z),
            Curve::Langevin => langevin(z),
            Curve::Anisotropic { beta, t } => mixed(z, beta, t),
        }
    }

    /// `sup f'`, reached at z = 0: it bounds the slope of the anhysteretic curve.
    pub fn max_slope(self) -> f64 {
        match self {
            Curve::Ising => 1.0,
            Curve::Langevin => 1.0 / 3.0,
            // Var(x) is largest at z = 0 for every beta (docs/anisotropic.md).
            Curve::Anisotropic { .. } => self.eval(0.0).slope,
        }
    }

    /// The `z` with `f(z) = y`, for `|y| < 1` (saturates to a large finite `z`
    /// as |y| approaches 1).
    pub fn inverse(self, y: f64) -> f64 {
        let y = y.clamp(-1.0 + f64::EPSILON, 1.0 - f64::EPSILON);
        match self {
            Curve::Ising => y.atanh(),
            Curve::Langevin => langevin_inverse(y),
            Curve::Anisotropic { .. } => monotone_inverse(self, y),
        }
    }
}

/// The mixed anisotropic curve; the pure Langevin function where it reduces
/// to it (beta = 0 or t = 0), bit for bit.
#[inline]
fn mixed(z: f64, beta: f64, t: f64) -> CurvePoint {
    if beta == 0.0 || t == 0.0 {
        return langevin(z);
    }
    let an = anisotropic(z, beta);
    if t == 1.0 {
        return an;
    }
    let iso = langevin(z);
    CurvePoint {
        value: t * an.value + (1.0 - t) * iso.value,
        slope: t * an.slope + (1.0 - t) * iso.slope,
    }
}

/// Solves `f(z) = y` for an odd, increasing `f` by Newton's method kept inside
/// a bracket (bisection where Newton would leave it); returns the iterate
/// with the smallest miss.
fn monotone_inverse(curve: Curve, y: f64) -> f64 {
    if y == 0.0 {
        return 0.0;
    }
    let target = y.abs();
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while curve.eval(hi).value < target && hi < 1e300 {
        lo = hi;
        hi *= 2.0;
    }
    let mut z = 0.5 * (lo + hi);
    let mut best = (f64::INFINITY, z);
    for _ in 0..200 {
        let p = curve.eval(z);
        let miss = p.value - target;
        if miss.abs() < best.0 {
            best = (miss.abs(), z);
        }
        if miss == 0.0 {
            break;
        }
        if miss > 0.0 {
            hi = z;
        } else {
            lo = z;
        }
        let newton = z - miss / p.slope;
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if next == z || hi - lo <= f64::EPSILON * hi {
            break;
        }
        z = next;
    }
    best.1.copysign(y)
}

/// `(e, 1 - e)` with `e = exp(-2|z|)`, each to full relative precision, from
/// one transcendental call: expm1 where `1 - e` would cancel (small |z|), exp
/// where `e` itself is tiny (saturation).
#[inline]
fn decay(x: f64) -> (f64, f64) {
    if x < 0.5 {
        let t = (-2.0 * x).exp_m1();
        (1.0 + t, -t)
    } else {
        let e = (-2.0 * x).exp();
        (e, 1.0 - e)
    }
}

#[inline]
fn ising(z: f64) -> CurvePoint {
    // tanh|z| = (1-e)/(1+e) and sech^2 z = 4e/(1+e)^2 with e = exp(-2|z|):
    // both from one exponential; in saturation e underflows to 0 cleanly.
    let (e, one_minus_e) = decay(z.abs());
    let d = 1.0 + e;
    CurvePoint {
        value: (one_minus_e / d).copysign(z),
        slope: 4.0 * e / (d * d),
    }
}

#[inline]
fn ising_fraction(z: f64) -> CurveFraction {
    let (e, one_minus_e) = decay(z.abs());
    CurveFraction {
        value: one_minus_e.copysign(z),
        slope: 4.0 * e,
        den: 1.0 + e,
    }
}

#[inline]
fn langevin_closed_fraction(z: f64) -> CurveFraction {
    // coth x = (1+e)/(1-e) and csch^2 x = 4e/(1-e)^2 over den = 1-e >= 0.86
    // (a larger denominator, x(1-e), would save the division by x but cost
    // the precision of Man - M in saturation, where the pinning switch lives).
    let x = z.abs();
    let (e, one_minus_e) = decay(x);
    let inv_x = 1.0 / x;
    let r = one_minus_e * inv_x;
    CurveFraction {
        value: (1.0 + e - r).copysign(z),
        slope: r * r - 4.0 * e,
        den: one_minus_e,
    }
}

/// Below this |z| the Langevin function is summed from its series: the closed
/// forms lose about `3*eps/z^2` relative precision to cancellation, which at
/// |z| = 1 is ~1e-15, the size of the series' own rounding.
pub const LANGEVIN_SERIES_BELOW: f64 = 1.0;

/// Series terms: the last one at |z| = 1 is below 1e-19 of the value.
const SERIES_TERMS: usize = 20;

/// `t[n]` with `coth z = 1/z + sum_{n>=1} t[n-1] z^(2n-1)`, so
/// `L(z) = sum t[n-1] z^(2n-1)`. From `coth' = 1 - coth^2`:
/// `t_1 = 1/3`, `(2m+1) t_m = -sum_{i=1}^{m-1} t_i t_{m-i}`.
const COTH_SERIES: [f64; SERIES_TERMS] = coth_series();

/// The first `N` of those `t[n]` (the Taylor series step's table of the
/// Langevin slope takes more than the curve's own evaluation).
pub(crate) const fn coth_series<const N: usize>() -> [f64; N] {
    let mut t = [0.0; N];
    t[0] = 1.0 / 3.0;
    let mut m = 2;
    while m <= N {
        let mut sum = 0.0;
        let mut i = 1;
        while i < m {
            sum += t[i - 1] * t[m - i - 1];
            i += 1;
        }
        t[m - 1] = -sum / (2 * m + 1) as f64;
        m += 1;
    }
    t
}

/// The series' coefficients of the slope: `(2n - 1) t[n-1]`.
const SLOPE_SERIES: [f64; SERIES_TERMS] = slope_series();

const fn slope_series() -> [f64; SERIES_TERMS] {
    let mut s = COTH_SERIES;
    let mut n = 0;
    while n < SERIES_TERMS {
        s[n] *= (2 * n + 1) as f64;
        n += 1;
    }
    s
}

/// `sum c[i] w^i` by Estrin's scheme: pairs of terms, then pairs of pairs, so
/// that the chain of dependent operations is ~log2 of the terms long.
#[inline]
fn estrin(c: &[f64; SERIES_TERMS], w: f64) -> f64 {
    let w2 = w * w;
    let w4 = w2 * w2;
    let w8 = w4 * w4;
    let w16 = w8 * w8;
    let p = |i: usize| c[i] + w * c[i + 1];
    let q = |i: usize| p(i) + w2 * p(i + 2);
    let r = |i: usize| q(i) + w4 * q(i + 4);
    let low = r(0) + w8 * r(8);
    low + w16 * q(16)
}

/// The series' coefficients of the curvature over z: `L'' = z sum c[m] w^m`
/// with `c[m] = 2(m+1) s[m+1]` (`s` the slope's).
const CURVATURE_SERIES: [f64; SERIES_TERMS] = curvature_series();

const fn curvature_series() -> [f64; SERIES_TERMS] {
    let mut c = [0.0; SERIES_TERMS];
    let mut m = 0;
    while m + 1 < SERIES_TERMS {
        c[m] = 2.0 * (m + 1) as f64 * SLOPE_SERIES[m + 1];
        m += 1;
    }
    c
}

/// `L''(z)`: the series below [`LANGEVIN_SERIES_BELOW`], else
/// `-2/z^3 + 2 coth z csch^2 z` (odd), with `e = exp(-2|z|)` as the curve.
#[inline]
fn langevin_curvature(z: f64) -> f64 {
    if z.abs() < LANGEVIN_SERIES_BELOW {
        return z * estrin(&CURVATURE_SERIES, z * z);
    }
    let x = z.abs();
    let (e, one_minus_e) = decay(x);
    let inv_x = 1.0 / x;
    let c = 8.0 * e * (1.0 + e) / (one_minus_e * one_minus_e * one_minus_e);
    let at_x = c - 2.0 * inv_x * inv_x * inv_x;
    if z < 0.0 {
        -at_x
    } else {
        at_x
    }
}

#[inline]
fn langevin_series(z: f64) -> CurvePoint {
    let w = z * z;
    CurvePoint {
        value: estrin(&COTH_SERIES, w) * z,
        slope: estrin(&SLOPE_SERIES, w),
    }
}

#[inline]
fn langevin_closed(z: f64) -> CurvePoint {
    // coth|z| = (1+e)/(1-e) and csch^2 z = 4e/(1-e)^2 with e = exp(-2|z|);
    // used for |z| >= 1, where 1-e >= 0.86: nothing cancels, nothing overflows.
    let x = z.abs();
    let (e, one_minus_e) = decay(x);
    let inv_x = 1.0 / x;
    CurvePoint {
        value: ((1.0 + e) / one_minus_e - inv_x).copysign(z),
        slope: inv_x * inv_x - 4.0 * e / (one_minus_e * one_minus_e),
    }
}

#[inline]
fn langevin(z: f64) -> CurvePoint {
    if z.abs() < LANGEVIN_SERIES_BELOW {
        langevin_series(z)
    } else {
        langevin_closed(z)
    }
}

/// Solves `L(z) = y` by Newton's method from a bracketing-safe start; L is odd,
/// increasing and concave for z > 0, so Newton from above converges monotonically.
fn langevin_inverse(y: f64) -> f64 {
    if y == 0.0 {
        return 0.0;
    }
    let s = y.signum();
    let y = y.abs();
    // 1/(1-y) >= L^{-1}(y) for all y in (0,1) (since L(z) > 1 - 1/z), and 3y
    // is an upper bound too (L(z) < z/3); take the tighter.
    let mut z = (3.0 * y).min(1.0 / (1.0 - y));
    for _ in 0..100 {
        let p = langevin(z);
        let dz = (p.value - y) / p.slope;
        z -= dz;
        if dz.abs() <= 1e-15 * z.abs() {
            break;
        }
    }
    s * z
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_coefficients_match_bernoulli_closed_forms() {
        // 2^(2n) B_2n / (2n)!: 1/3, -1/45, 2/945, -1/4725, 2/93555.
        let known = [
            1.0 / 3.0,
            -1.0 / 45.0,
            2.0 / 945.0,
            -1.0 / 4725.0,
            2.0 / 93555.0,
        ];
        for (t, k) in COTH_SERIES.iter().zip(known) {
            assert!((t - k).abs() <= 4e-16 * k.abs(), "{t} vs {k}");
        }
        // And the asymptotic size |t_n| ~ 2 / pi^(2n).
        let n = SERIES_TERMS as i32;
        let asym = 2.0 / std::f64::consts::PI.powi(2 * n);
        let last = COTH_SERIES[SERIES_TERMS - 1].abs();
        assert!((last / asym - 1.0).abs() < 1e-6, "{last} vs {asym}");
    }

    #[test]
    fn ising_matches_libm_tanh_and_cosh() {
        for i in -400..=400 {
            let z = i as f64 * 0.05 + 1e-3;
            let p = ising(z);
            let sech = 1.0 / z.cosh();
            assert!(
                (p.value - z.tanh()).abs() <= 4e-16 * z.tanh().abs(),
                "z={z}"
            );
            assert!(
                (p.slope - sech * sech).abs() <= 1e-14 * sech * sech,
                "z={z}"
            );
        }
        assert_eq!(ising(0.0).value, 0.0);
        assert_eq!(ising(0.0).slope, 1.0);
        assert_eq!(ising(-1e-300).value, -1e-300);
    }

    #[test]
    fn langevin_branches_agree_at_the_switch() {
        for z in [LANGEVIN_SERIES_BELOW, -LANGEVIN_SERIES_BELOW] {
            let s = langevin_series(z);
            let c = langevin_closed(z);
            let rv = ((s.value - c.value) / c.value).abs();
            let rs = ((s.slope - c.slope) / c.slope).abs();
            assert!(rv < 3e-15, "value mismatch {rv:e}");
            assert!(rs < 3e-15, "slope mismatch {rs:e}");
        }
    }

    #[test]
    fn langevin_near_zero_matches_leading_terms() {
        for z in [1e-300, 1e-12, 1e-6, 1e-3] {
            let p = langevin(z);
            let w = z * z;
            let v = z * (1.0 / 3.0 - w / 45.0 + 2.0 * w * w / 945.0);
            let d = 1.0 / 3.0 - w / 15.0 + 2.0 * w * w / 189.0;
            assert!(((p.value - v) / v).abs() < 1e-15);
            assert!(((p.slope - d) / d).abs() < 1e-15);
        }
        let p = langevin(0.0);
        assert_eq!(p.value, 0.0);
        assert_eq!(p.slope, 1.0 / 3.0);
    }

    #[test]
    fn curvatures_match_finite_differences_and_agree_across_the_switch() {
        for curve in [Curve::Ising, Curve::Langevin] {
            let mut z = -12.0;
            while z <= 12.0 {
                let (_, c) = curve.with_curvature(z).unwrap();
                let e = 1e-5;
                let fd = (curve.eval(z + e).slope - curve.eval(z - e).slope) / (2.0 * e);
                assert!(
                    (c - fd).abs() <= 1e-8 * (1.0 + c.abs()),
                    "{curve:?} {z}: {c} vs {fd}"
                );
                z += 0.0371;
            }
        }
        // The Langevin curvature's two forms at the switch point.
        let below = langevin_curvature(LANGEVIN_SERIES_BELOW * (1.0 - 1e-15));
        let above = langevin_curvature(LANGEVIN_SERIES_BELOW);
        assert!(
            (below - above).abs() <= 1e-13 * above.abs(),
            "{below} vs {above}"
        );
        // Odd, -2z/15 near 0, -2/z^3 far out.
        assert_eq!(langevin_curvature(-0.3), -langevin_curvature(0.3));
        assert!((langevin_curvature(1e-6) / 1e-6 + 2.0 / 15.0).abs() < 1e-12);
        assert!((langevin_curvature(800.0) * 800f64.powi(3) + 2.0).abs() < 1e-12);
        assert!(Curve::Anisotropic { beta: 1.0, t: 1.0 }
            .with_curvature(0.5)
            .is_none());
    }

    #[test]
    fn slopes_match_finite_differences() {
        for curve in [Curve::Ising, Curve::Langevin] {
            for &z in &[
                -30.0f64, -5.0, -1.0001, -0.9999, -0.3, 0.01, 0.5, 0.99, 1.01, 2.0, 8.0,
            ] {
                let h = 1e-5 * (1.0f64).max(z.abs());
                let fd = (curve.eval(z + h).value - curve.eval(z - h).value) / (2.0 * h);
                let s = curve.eval(z).slope;
                // Truncation ~h^2 plus rounding of the two values ~eps/h.
                let tol = 1e-8 * s.abs() + 4.0 * f64::EPSILON / h;
                assert!((fd - s).abs() <= tol, "{curve:?} z={z}: {fd} vs {s}");
            }
        }
    }

    #[test]
    fn fractions_are_the_curves() {
        let curves = [
            Curve::Ising,
            Curve::Langevin,
            Curve::Anisotropic { beta: 3.0, t: 0.5 },
        ];
        for z in [-3.0, -0.5, 0.2, 1.0, 7.0] {
            let l = Curve::Langevin.fraction(z);
            for curve in [
                Curve::Anisotropic { beta: 0.0, t: 0.7 },
                Curve::Anisotropic { beta: 2.0, t: 0.0 },
            ] {
                assert_eq!(curve.fraction(z), l, "{curve:?} {z}");
            }
        }
        for curve in curves {
            for i in -400..=400 {
                let z = i as f64 * 0.037 + 1e-4;
                for z in [z, z * 1e3, z * 1e9] {
                    let p = curve.eval(z);
                    let q = curve.fraction(z);
                    assert!((0.86..=2.0).contains(&q.den), "{curve:?} z={z}");
                    let v = q.value / q.den;
                    let s = q.slope / (q.den * q.den);
                    assert!(
                        (v - p.value).abs() <= 2e-15 * p.value.abs(),
                        "{curve:?} z={z}"
                    );
                    assert!(
                        (s - p.slope).abs() <= 1e-13 * p.slope.abs() + 1e-300,
                        "{curve:?} z={z}: {s} vs {}",
                        p.slope
                    );
                }
            }
        }
    }

    #[test]
    fn estrin_sums_the_series_as_horner_does() {
        for i in 0..=100 {
            let z = i as f64 / 100.0;
            let w = z * z;
            let horner = COTH_SERIES.iter().rev().fold(0.0, |acc, t| acc * w + t);
            assert!((estrin(&COTH_SERIES, w) - horner).abs() <= 4e-16 * horner.abs());
        }
    }

    #[test]
    fn large_arguments_saturate_without_overflow() {
        for curve in [Curve::Ising, Curve::Langevin] {
            for z in [50.0, 400.0, 800.0, 1e10, 1e300, f64::MAX] {
                for s in [1.0, -1.0] {
                    let p = curve.eval(s * z);
                    assert!(p.value.is_finite() && p.slope.is_finite(), "{curve:?} {z}");
                    assert!(p.value.abs() <= 1.0 && p.slope >= 0.0);
                }
            }
        }
        // Langevin approaches 1 - 1/z.
        let p = langevin(1e6);
        assert!((p.value - (1.0 - 1e-6)).abs() < 1e-15);
        assert!((p.slope - 1e-12).abs() < 1e-24);
    }

    #[test]
    fn inverse_undoes_the_curve() {
        for curve in [Curve::Ising, Curve::Langevin] {
            for &z in &[-20.0, -3.0, -0.7, -1e-9, 0.0, 1e-6, 0.4, 1.0, 2.5, 9.0] {
                let y = curve.eval(z).value;
                let back = curve.inverse(y);
                assert!(
                    (curve.eval(back).value - y).abs() < 4e-16,
                    "{curve:?} z={z} back={back}"
                );
            }
        }
    }
}

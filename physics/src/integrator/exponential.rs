//! The exponential Rosenbrock step exprb54s4 (Luan & Ostermann 2014: order 5
//! with an embedded solution of order 4) for `dy/dx = f(x, y)` where `f` has
//! its partial derivatives: the linear part `J = df/dy` (the pinning's
//! relaxation, ~ -1/k along an irreversible branch) is integrated exactly, so
//! the step is limited by how the curve changes over it, not by `h*J`
//! (docs/performance.md). Stages at c = 1/4, 1/2, 9/10; with
//! `v = df/dx` the non-autonomous terms `(c h)^2 phi2(c z) v`, `z = h J`.
//!
//! A trial step of the scheme on a path (`exponential_step`) holds its
//! quintic Hermite interpolant, from the linearizations at both ends, and
//! keeps the end's for the next step (`Started`).

use super::path::Path;
use super::segment::Segment;
use super::system::{Branch, Linear, Linearized, PathOde};
use super::trial::Trial;

/// `phi_k` of the stage arguments: `z/4` (k = 1, 2), `z/2` (1..4: the
/// fourth for the midpoint output), `9z/10` (1..3), `z` (1..4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Phis {
    pub quarter: [f64; 2],
    pub half: [f64; 4],
    pub nine_tenths: [f64; 3],
    pub whole: [f64; 4],
}

/// Terms of the series below [`SERIES_BELOW`].
const SERIES_TERMS: usize = 13;

/// Below this |z| the phi functions are summed from their series (the
/// closed forms lose digits to cancellation there); the 13 terms are
/// within ~1e-15 relative of the sum at |z| = 0.7.
const SERIES_BELOW: f64 = 0.7;

const fn factorial(n: usize) -> f64 {
    let mut f = 1.0;
    let mut i = 2;
    while i <= n {
        f *= i as f64;
        i += 1;
    }
    f
}

/// Taylor coefficients in z of `phi_k(c z)`: `c^n/(n + k)!`.
const fn series(k: usize, c: f64) -> [f64; SERIES_TERMS] {
    let mut out = [0.0; SERIES_TERMS];
    let mut cn = 1.0;
    let mut n = 0;
    while n < SERIES_TERMS {
        out[n] = cn / factorial(n + k);
        cn *= c;
        n += 1;
    }
    out
}

const QUARTER_2: [f64; SERIES_TERMS] = series(2, 0.25);
const HALF_4: [f64; SERIES_TERMS] = series(4, 0.5);
const NINE_TENTHS_3: [f64; SERIES_TERMS] = series(3, 0.9);
const WHOLE_4: [f64; SERIES_TERMS] = series(4, 1.0);

fn horner(c: &[f64; SERIES_TERMS], z: f64) -> f64 {
    c.iter().rev().fold(0.0, |s, &ci| s * z + ci)
}

/// `phi_1..phi_4` of `x` from `e^x - 1` and `1/x` (the upward recurrence
/// `phi_{k+1} = (phi_k - 1/k!)/x`).
fn upward(em1: f64, inv_x: f64) -> [f64; 4] {
    let p1 = em1 * inv_x;
    let p2 = (p1 - 1.0) * inv_x;
    let p3 = (p2 - 0.5) * inv_x;
    let p4 = (p3 - 1.0 / 6.0) * inv_x;
    [p1, p2, p3, p4]
}

/// `phi_1..phi_4` of `z`: from their series where `|z| < SERIES_BELOW`, else
/// by the upward recurrence from `e^z - 1`.
pub fn phi_1_to_4(z: f64) -> [f64; 4] {
    if z.abs() < SERIES_BELOW {
        let p4 = horner(&WHOLE_4, z);
        let p3 = z * p4 + 1.0 / 6.0;
        let p2 = z * p3 + 0.5;
        [z * p2 + 1.0, p2, p3, p4]
    } else {
        upward(z.exp_m1(), 1.0 / z)
    }
}

/// Every phi value of a step: from the series, or from one exponential,
/// `w = e^(z/20)` raised to the powers the arguments are multiples of.
pub(super) fn phis(z: f64) -> Phis {
    if z.abs() < SERIES_BELOW {
        // The highest of each argument by Horner, the rest downward:
        // phi_{k-1}(x) = x phi_k(x) + 1/(k-1)!.
        let q2 = horner(&QUARTER_2, z);
        let h4 = horner(&HALF_4, z);
        let n3 = horner(&NINE_TENTHS_3, z);
        let w4 = horner(&WHOLE_4, z);
        let (xq, xh, xn) = (0.25 * z, 0.5 * z, 0.9 * z);
        let h3 = xh * h4 + 1.0 / 6.0;
        let h2 = xh * h3 + 0.5;
        let n2 = xn * n3 + 0.5;
        let w3 = z * w4 + 1.0 / 6.0;
        let w2 = z * w3 + 0.5;
        return Phis {
            quarter: [xq * q2 + 1.0, q2],
            half: [xh * h2 + 1.0, h2, h3, h4],
            nine_tenths: [xn * n2 + 1.0, n2, n3],
            whole: [z * w2 + 1.0, w2, w3, w4],
        };
    }
    let w = (z * 0.05).exp();
    let w2 = w * w;
    let w4 = w2 * w2;
    let e_quarter = w4 * w;
    let e_half = e_quarter * e_quarter;
    let e_whole = e_half * e_half;
    let w8 = w4 * w4;
    let e_nine_tenths = w8 * w8 * w2;
    let inv_z = 1.0 / z;
    let q = upward(e_quarter - 1.0, 4.0 * inv_z);
    let h = upward(e_half - 1.0, 2.0 * inv_z);
    let n = upward(e_nine_tenths - 1.0, inv_z / 0.9);
    Phis {
        quarter: [q[0], q[1]],
        half: h,
        nine_tenths: [n[0], n[1], n[2]],
        whole: upward(e_whole - 1.0, inv_z),
    }
}

/// What [`exprb54s4`] returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Step {
    /// The step's end (order 5).
    pub y1: f64,
    /// The embedded error estimate of the end, `|y1 - y1(order 4)|`.
    pub err: f64,
    /// The scheme's continuous output at the step's midpoint (order 4): an
    /// independent value for judging an interpolant there, at no evaluation.
    pub mid: f64,
}

/// One step of size `h` from `(x, y)` with `f` linearized there: the step's
/// end, its embedded error estimate and its midpoint output, from three
/// evaluations of `f` at the stages.
///
/// The midpoint output is the scheme's formula at `theta h`, `theta = 1/2`,
/// with `theta`-dependent weights on the stages' remainders `d3`, `d4`
/// (`d2` not used, as in the fifth-order end): `y + t phi1 f0 + t^2 phi2 v +
/// t (b3 d3 + b4 d4)`, `t = h/2`, `phi_k = phi_k(z/2)`, the weights solving
/// the stiff order conditions of orders 3 and 4 at `theta`:
/// `sum b_i c_i^2 = 2 theta^2 phi3`, `sum b_i c_i^3 = 6 theta^3 phi4`
/// (`c3 = 1/2`, `c4 = 9/10`), so `b3 = 9/2 phi3 - 15/2 phi4`,
/// `b4 = 125/162 (3 phi4 - phi3)`.
pub(super) fn exprb54s4(
    mut f: impl FnMut(f64, f64) -> f64,
    x: f64,
    y: f64,
    at: &Linear,
    h: f64,
) -> Step {
    let (f0, j, v) = (at.f, at.dy, at.dx);
    let p = phis(h * j);
    // The nonlinear remainder of f at a stage, relative to the linearization.
    let remainder = |fx: f64, dx: f64, u: f64| fx - f0 - j * (u - y) - v * dx;
    let h2 = 0.25 * h;
    // Products h*(h*(phi*v)), not h*h*...: far out in saturation h^2
    // overflows where v has underflowed to 0.
    let u2 = y + h2 * p.quarter[0] * f0 + h2 * (h2 * (p.quarter[1] * v));
    let d2 = remainder(f(x + h2, u2), h2, u2);
    let h3 = 0.5 * h;
    let linear_mid = y + h3 * p.half[0] * f0 + h3 * (h3 * (p.half[1] * v));
    let u3 = linear_mid + h * (4.0 * p.half[2] * d2);
    let d3 = remainder(f(x + h3, u3), h3, u3);
    let h4 = 0.9 * h;
    let u4 = y
        + h4 * p.nine_tenths[0] * f0
        + h4 * (h4 * (p.nine_tenths[1] * v))
        + h * (729.0 / 125.0 * p.nine_tenths[2] * d3);
    let d4 = remainder(f(x + h4, u4), h4, u4);
    let [p1, p2, p3, p4] = p.whole;
    let base = y + h * p1 * f0 + h * (h * (p2 * v));
    let fifth =
        base + h * ((18.0 * p3 - 60.0 * p4) * d3 + (-250.0 / 81.0 * p3 + 500.0 / 27.0 * p4) * d4);
    let fourth = base
        + h * ((64.0 * p3 - 60.0 * p4) * d2
            + (-8.0 * p3 - 285.0 / 8.0 * p4) * d3
            + (125.0 / 8.0 * p4) * d4);
    let [_, _, m3, m4] = p.half;
    let mid =
        linear_mid + h3 * ((4.5 * m3 - 7.5 * m4) * d3 + (125.0 / 162.0 * (3.0 * m4 - m3)) * d4);
    Step {
        y1: fifth,
        err: (fifth - fourth).abs(),
        mid,
    }
}

/// The quintic Hermite interpolant of a step from the values, slopes and
/// curvatures at its ends, in the [`Segment`]'s basis
/// `r1 + t r2 + t(1-t) r3 + t^2(1-t) r4 + t^2(1-t)^2 r5 + t^2(1-t)^2(2t-1) q`:
/// returns `(r, q)`.
pub(super) fn hermite(y0: f64, y1: f64, h: f64, at0: &Linear, at1: &Linear) -> ([f64; 5], f64) {
    let (c0, c1) = (h * (h * at0.curvature()), h * (h * at1.curvature()));
    let r2 = y1 - y0;
    let r3 = h * at0.f - r2;
    let r4 = r2 - r3 - h * at1.f;
    let r5 = 0.25 * (c0 + c1 + 4.0 * r3 + 2.0 * r4);
    let q = 0.25 * (c1 - c0 + 6.0 * r4);
    ([y0, r2, r3, r4, r5], q)
}

/// Evaluations per trial step of the exponential scheme: three stages and
/// the end point's linearization (each about one evaluation of the curve);
/// a step makes one more, the linearization at its start.
pub(super) const EXPONENTIAL_EVALUATIONS_PER_STEP: u32 = 4;

/// A step of the exponential scheme from `(x, y)`, linearized there.
#[inline]
pub(super) fn exponential_step<O: PathOde>(
    ode: &O,
    x: f64,
    y: f64,
    at: &Linear,
    h: f64,
    branch: Branch,
) -> Trial {
    let Step { y1, err, mid } = exprb54s4(|x, y| ode.rhs_on(x, y, branch), x, y, at, h);
    let x1 = x + h;
    // The segment's end as it reads it back (y0 + dy), and its span as a
    // restored segment computes it: so a restored path recomputes q exactly.
    let dy = y1 - y;
    let y1 = y + dy;
    let end = ode.linearize(x1, y1, branch).unwrap_or_else(|| {
        let e = ode.end_point(x1, y1, branch);
        Linearized {
            lin: Linear {
                f: e.rhs,
                dy: 0.0,
                dx: 0.0,
            },
            switch: e.switch,
            flagged: e.flagged,
        }
    });
    let (r, q) = hermite(y, y1, x1 - x, at, &end.lin);
    let seg = Segment {
        x0: x,
        x1,
        r,
        f1: end.lin.f,
        q: Some(q),
        end: Some([end.lin.dy, end.lin.dx]),
    };
    Trial {
        mid,
        seg,
        err,
        stiff: false,
        g1: end.switch,
        flagged: end.flagged,
    }
}

/// What a step from the end of a path starts from: the linearization the
/// exponential scheme starts from (`None`: the system has none, and the pair
/// steps), the branch it is made on, and the point's own linearization where
/// that differs ([`Started::at_end_of`]).
pub(super) struct Started {
    pub(super) at: Option<Linear>,
    pub(super) branch: Branch,
    pub(super) own: Option<Linear>,
    /// The step is the exponential scheme's: a linearization was there at
    /// the start (`at` may change to `own` on the way).
    linearized: bool,
}

impl Started {
    /// The linearization an exponential step starts from at the end of `p`'s
    /// segment (`f0` its `f`), the branch it is made on and the point's own
    /// linearization where that differs. The branch: the point's own, except
    /// where the point's side is not the integration's (at a located switch,
    /// where it is a matter of rounding): there the step starts into the side
    /// the integration went on to, on its branch, so that its linearization and
    /// its stages agree (a linearization of one branch with stages on the other
    /// is an explicit scheme on a stiff problem). The point's own linearization
    /// is then kept, for a step that slides along the switch.
    pub(super) fn at_end_of<O: PathOde>(
        ode: &O,
        p: &Path,
        f0: f64,
        evaluations: &mut u32,
    ) -> Started {
        let (x, y) = (p.seg.x1, p.seg.y1());
        let (at, branch, own) = match p.seg.end {
            Some([dy, dx]) => (Some(Linear { f: f0, dy, dx }), Branch::Own, None),
            None => match ode.linearize(x, y, Branch::Own) {
                Some(point) if (point.switch > 0.0) == p.above => {
                    *evaluations = evaluations.saturating_add(1);
                    (Some(point.lin), Branch::Own, None)
                }
                Some(point) => {
                    *evaluations = evaluations.saturating_add(2);
                    let side = Branch::Side(p.above);
                    (
                        ode.linearize(x, y, side).map(|a| a.lin),
                        side,
                        Some(point.lin),
                    )
                }
                None => (None, Branch::Own, None),
            },
        };
        Started {
            at,
            branch,
            own,
            linearized: at.is_some(),
        }
    }

    /// The step is the exponential scheme's.
    #[inline(always)]
    pub(super) fn linearized(&self) -> bool {
        self.linearized
    }

    /// `|df/dy|` at the start, where the linearization gives it.
    #[inline(always)]
    pub(super) fn rate(&self) -> Option<f64> {
        self.at.map(|lin| lin.dy.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// phi_k(x) = sum x^n/(n+k)! by a long series in extended care (terms
    /// summed smallest first): the reference for both branches.
    fn phi(k: usize, x: f64) -> f64 {
        if x.abs() < 2.0 {
            let terms: Vec<f64> = (0..60)
                .map(|n| x.powi(n as i32) / factorial(n + k))
                .collect();
            terms.iter().rev().sum()
        } else {
            // Closed form by the recurrence from phi_0 = e^x.
            let mut p = x.exp();
            for j in 1..=k {
                p = (p - 1.0 / factorial(j - 1)) / x;
            }
            p
        }
    }

    #[test]
    fn phi_functions_match_their_definition_on_both_branches() {
        let mut z = -6.0;
        while z <= 6.0 {
            let p = phis(z);
            let want = [
                (p.quarter[0], phi(1, 0.25 * z)),
                (p.quarter[1], phi(2, 0.25 * z)),
                (p.half[2], phi(3, 0.5 * z)),
                (p.nine_tenths[2], phi(3, 0.9 * z)),
                (p.whole[3], phi(4, z)),
                (p.whole[0], phi(1, z)),
            ];
            for (got, want) in want {
                assert!((got / want - 1.0).abs() < 1e-12, "z = {z}: {got} vs {want}");
            }
            // phi4(z/2) by the recurrence just above the series' range loses
            // more (~2e-12 at z = 0.73): it weighs remainders in an error
            // estimate only.
            let (got, want) = (p.half[3], phi(4, 0.5 * z));
            assert!((got / want - 1.0).abs() < 1e-11, "z = {z}: {got} vs {want}");
            z += 0.0173;
        }
    }

    #[test]
    fn linear_problems_with_polynomial_forcing_are_exact() {
        // y' = j y + a + b x + c x^2: the scheme integrates the linear part
        // exactly and the remainder is a polynomial of low degree.
        let (j, a, b, c) = (-3.0, 0.7, -1.3, 0.4);
        let f = |x: f64, y: f64| j * y + a + b * x + c * x * x;
        // Closed form: y = K e^(jx) + p(x) with p the particular quadratic.
        let p2 = -c / j;
        let p1 = (2.0 * p2 - b) / j;
        let p0 = (p1 - a) / j;
        let exact = |x: f64, y0: f64| (y0 - p0) * (j * x).exp() + p0 + p1 * x + p2 * x * x;
        for h in [0.01, 0.3, 2.0] {
            let at = Linear {
                f: f(0.0, 1.0),
                dy: j,
                dx: b,
            };
            let Step { y1, err, mid } = exprb54s4(f, 0.0, 1.0, &at, h);
            assert!(
                (mid - exact(0.5 * h, 1.0)).abs() < 1e-12,
                "h = {h}: midpoint {mid} vs {}",
                exact(0.5 * h, 1.0)
            );
            assert!(
                (y1 - exact(h, 1.0)).abs() < 1e-12,
                "h = {h}: {y1} vs {}",
                exact(h, 1.0)
            );
            assert!(err < 1e-11, "h = {h}: {err}");
        }
    }

    /// y' = -y^2 + sin(x) y (no closed form needed) with its linearization.
    fn nonlinear(x: f64, y: f64) -> f64 {
        -y * y + x.sin() * y
    }

    fn nonlinear_at(x: f64, y: f64) -> Linear {
        Linear {
            f: nonlinear(x, y),
            dy: -2.0 * y + x.sin(),
            dx: x.cos() * y,
        }
    }

    /// `nonlinear` from (0, 1) to `h` in 2000 small steps: the reference.
    fn nonlinear_fine(h: f64) -> f64 {
        let (mut x, mut y) = (0.0, 1.0);
        let n = 2000;
        for _ in 0..n {
            y = exprb54s4(nonlinear, x, y, &nonlinear_at(x, y), h / n as f64).y1;
            x += h / n as f64;
        }
        y
    }

    #[test]
    fn the_step_has_fifth_order_on_a_nonlinear_problem() {
        // The local error falls as h^6.
        let local = |h: f64| {
            (exprb54s4(nonlinear, 0.0, 1.0, &nonlinear_at(0.0, 1.0), h).y1 - nonlinear_fine(h))
                .abs()
        };
        let ratio = local(0.2) / local(0.1);
        assert!((45.0..90.0).contains(&ratio), "{ratio}");
    }

    #[test]
    fn the_midpoint_output_has_fourth_order_on_a_nonlinear_problem() {
        // The midpoint's local error falls as h^5, and it is an independent
        // value: not the Hermite interpolant's at the midpoint.
        let local = |h: f64| {
            let mid = exprb54s4(nonlinear, 0.0, 1.0, &nonlinear_at(0.0, 1.0), h).mid;
            (mid - nonlinear_fine(0.5 * h)).abs()
        };
        // Halving the step: 27.8 and 29.8 here, tending to 32.
        for h in [0.1, 0.05] {
            let ratio = local(h) / local(0.5 * h);
            assert!((26.0..36.0).contains(&ratio), "h = {h}: {ratio}");
        }
    }

    #[test]
    fn hermite_reproduces_a_quintic() {
        let c = [0.3, -1.2, 0.7, 2.1, -0.4, 0.9];
        let y = |t: f64| c.iter().rev().fold(0.0, |s, &ci| s * t + ci);
        let d1 = |t: f64| {
            (1..6)
                .map(|i| i as f64 * c[i] * t.powi(i as i32 - 1))
                .sum::<f64>()
        };
        let d2 = |t: f64| {
            (2..6)
                .map(|i| (i * (i - 1)) as f64 * c[i] * t.powi(i as i32 - 2))
                .sum::<f64>()
        };
        // On [0, h] with h = 2: the basis is in theta = x/h.
        let h = 2.0;
        let at = |x: f64| Linear {
            f: d1(x),
            dy: 0.0,
            dx: d2(x),
        };
        let (r, q) = hermite(y(0.0), y(h), h, &at(0.0), &at(h));
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            let u = 1.0 - t;
            let got = r[0] + t * (r[1] + u * (r[2] + t * (r[3] + u * (r[4] + q * (t - u)))));
            assert!((got - y(t * h)).abs() < 1e-12, "{t}: {got} vs {}", y(t * h));
        }
    }
}

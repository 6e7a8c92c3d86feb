//! The anisotropic anhysteretic function of docs/anisotropic.md:
//!
//! `f(z; beta) = <x>` and `f'(z; beta) = Var(x)` for `x = cos(theta)` in
//! [-1, 1] under the weight `exp(phi(x))`, `phi(x) = z*x + beta*x^2`.
//!
//! The weight is a Gaussian in x (beta < 0, hard axis) or an inverted one
//! (beta > 0, easy axis), cut to [-1, 1]; with `e^-45` far below double
//! precision, only where `phi >= max(phi) - 45` matters. For small |z| and
//! |beta| (where the operators spend most of their time with moderate
//! anisotropy) a **power series in z** needs no exponential at all (see
//! `series`); otherwise every case is reduced to one of four evaluations,
//! chosen by where that significant set lies:
//!
//! * **symmetric Gauss-Legendre** when it is all of [-1, 1] (and, for beta > 0,
//!   the two end peaks while z < 1): nodes in +-x pairs, so the odd moment is a
//!   sum of `sinh(z*x)` and stays relatively exact as z -> 0;
//! * **endpoint rays** when it is a thin layer at an end (saturation, or both
//!   ends for a strong easy axis): along a ray from the end the exponent drop
//!   `s` is the integration variable, `dx = ds/sqrt(q^2 - 4*beta*s)`, so
//!   Gauss-Laguerre takes the `e^-s` exactly and needs no exponential at all;
//! * **the Gaussian** when a hard-axis peak lies deep inside: mean `z/(2|beta|)`,
//!   variance `1/(2|beta|)`, less a ray for a tail beyond +1 if it is close;
//! * **Gauss-Legendre on the significant interval(s)** otherwise, with as many
//!   nodes as the exponent's variation over each interval needs.
//!
//! All exponents are taken relative to the maximum, so nothing overflows for
//! any finite z or beta.

use crate::curve_point::CurvePoint;
use crate::gauss::{self, Rule};

/// Exponent drop below the maximum beyond which the weight is neglected:
/// `e^-45 = 2.9e-20`. Far below double precision in the mass, because a
/// neglected sliver at distance ~2 from a narrow peak weighs in the variance
/// with its distance squared over the variance (up to ~2000 near the switch
/// to the boundary layer).
const TRUNCATION: f64 = 45.0;

/// Smallest drop from an end to the nearest singularity of its ray integrand
/// (the vertex of phi, or for beta < 0 the branch point behind the end) at which
/// the 12-point Laguerre rule is exact to ~1e-14: the singularity sits at
/// `s = -d` (beta < 0) or `s = +d` (beta > 0, and must lie beyond the last
/// node, 37.1).
const RAY_MIN_DROP_HARD: f64 = 20.0;
const RAY_MIN_DROP_EASY: f64 = 80.0;

/// Below this |z| the two end peaks of an easy axis are summed in +-x pairs:
/// their difference, the odd moment, is O(z).
const SMALL_FIELD: f64 = 1.0;

/// A part of the weight: its integral `w` (on a scale common to the parts
/// being combined), and the mean and variance of x under it.
#[derive(Debug, Clone, Copy)]
struct Part {
    w: f64,
    mean: f64,
    var: f64,
}

impl Part {
    /// The union of two disjoint parts (or, with `sign = -1`, `self` less a
    /// part of it); the variance by the parallel-axis rule, so that no large
    /// second moments cancel.
    fn combine(self, o: Part, sign: f64) -> Part {
        let w = self.w + sign * o.w;
        let mean = (self.w * self.mean + sign * o.w * o.mean) / w;
        let (d1, d2) = (self.mean - mean, o.mean - mean);
        let var = (self.w * (self.var + d1 * d1) + sign * o.w * (o.var + d2 * d2)) / w;
        Part { w, mean, var }
    }
    fn scaled(self, k: f64) -> Part {
        Part {
            w: k * self.w,
            ..self
        }
    }
    fn mean_var(self) -> (f64, f64) {
        (self.mean, self.var)
    }
}

/// `f(z; beta)` and its slope, for `beta != 0` (beta = 0 is the Langevin
/// function, which the caller evaluates in closed form).
pub fn anisotropic(z: f64, beta: f64) -> CurvePoint {
    let x = z.abs();
    let (mean, var) = if x.is_infinite() {
        (1.0, 0.0)
    } else if series_applies(x, beta) {
        series(x, beta)
    } else if beta < 0.0 {
        hard_axis(x, -beta)
    } else {
        easy_axis(x, beta)
    };
    CurvePoint {
        value: mean.copysign(z),
        slope: var.max(0.0),
    }
}

/// The region of `series`: |beta| up to `SERIES_MAX_ANISOTROPY` and |z| up
/// to `SERIES_MAX_FIELD_HARD` (beta < 0) or `SERIES_MAX_FIELD_EASY` (beta > 0).
/// The field bounds keep `<x>^2/Var(x)`, by which the variance's subtraction
/// amplifies rounding, below 37 (it grows with z, and faster for beta > 0);
/// they cover the operators' fields at |beta| = 3 on the bench's loops.
pub const SERIES_MAX_ANISOTROPY: f64 = 4.0;
pub const SERIES_MAX_FIELD_HARD: f64 = 7.0;
pub const SERIES_MAX_FIELD_EASY: f64 = 3.5;

/// Whether [`anisotropic`] evaluates `(|z|, beta)` by the power series.
pub fn series_applies(z: f64, beta: f64) -> bool {
    let bound = if beta < 0.0 {
        SERIES_MAX_FIELD_HARD
    } else {
        SERIES_MAX_FIELD_EASY
    };
    z.abs() <= bound && beta.abs() <= SERIES_MAX_ANISOTROPY
}

/// Most terms of the power series in z: `z^(2K)/(2K)!` at z = 7 is 3e-21.
const SERIES_TERMS: usize = 26;

/// The series stops at the first `z^(2k)/(2k)!` below this: that term is at
/// most this fraction of D (each `M_(k+1) <= M_0 <= D`), and the rest falls
/// off geometrically, by `z^2/((2k+1)(2k+2)) < 0.05` per term by then.
const SERIES_NEGLIGIBLE: f64 = 1e-19;

/// Where the backward recurrence for the moments starts: its start value's
/// error is damped by `2|beta|/(2k - 1)` per step, below 1e-18 in total by
/// the time it reaches the moments the series uses.
const RECURRENCE_START: usize = 40;

/// `1/(2k - 1)` for k = 1..=RECURRENCE_START, the recurrence's divisors.
const ODD_RECIPROCALS: [f64; RECURRENCE_START] = odd_reciprocals();

const fn odd_reciprocals() -> [f64; RECURRENCE_START] {
    let mut r = [0.0; RECURRENCE_START];
    let mut k = 0;
    while k < RECURRENCE_START {
        r[k] = 1.0 / (2 * k + 1) as f64;
        k += 1;
    }
    r
}

/// `1/((2k - 1)*2k)` and `1/(2k + 1)` for k = 1..=SERIES_TERMS: the steps
/// from `z^(2k-2)/(2k-2)!` to `z^(2k)/(2k)!` and on to `z^(2k+1)/(2k+1)!`.
const FACTORIAL_STEPS: [(f64, f64); SERIES_TERMS] = factorial_steps();

const fn factorial_steps() -> [(f64, f64); SERIES_TERMS] {
    let mut r = [(0.0, 0.0); SERIES_TERMS];
    let mut k = 1;
    while k <= SERIES_TERMS {
        r[k - 1] = (1.0 / ((2 * k - 1) * 2 * k) as f64, 1.0 / (2 * k + 1) as f64);
        k += 1;
    }
    r
}

/// `<x>` and `Var(x)` for small |z| and |beta| from the power series in z,
/// without any exponential: with the even moments `M_k = integral x^(2k)
/// e^(beta x^2) dx` over [-1, 1], the weight's integral and its first two
/// moments are
///
/// `D = sum z^(2k)/(2k)! M_k`, `N = sum z^(2k+1)/(2k+1)! M_(k+1)`,
/// `S = sum z^(2k)/(2k)! M_(k+1)`,
///
/// all of positive terms (z >= 0), and `<x> = N/D`, `Var = S/D - <x>^2`.
/// Integrating `d(x^(2k-1) e^(beta x^2))/dx` gives `(2k-1) M_(k-1) + 2 beta
/// M_k = 2 e^beta`, so `m_k = M_k/(2 e^beta)` (the common factor cancels in
/// the ratios) follows from `m_(k-1) = (1 - 2 beta m_k)/(2k - 1)`, run
/// downwards, where it is stable: it damps its errors for k > |beta|, and for
/// beta < 0 every term is positive; for beta > 0 the few steps with
/// k < beta amplify rounding by `2 beta/(2k - 1)` each, which is why |beta|
/// is kept small. The odd moment is relatively exact as z -> 0 (its first
/// term is `z M_1`). The variance's subtraction amplifies rounding by
/// `<x>^2/Var(x)`, at most 37 in the region of [`series_applies`].
fn series(z: f64, beta: f64) -> (f64, f64) {
    let mut moments = [0.0f64; SERIES_TERMS + 2];
    // Start from the beta = 0 value 1/(2K + 1); the error is damped away.
    // Each step is `m = r + (-2 beta r) m`, one multiply and one add on the
    // chain that runs through all the steps (its latency is the cost).
    let mut m = ODD_RECIPROCALS[RECURRENCE_START - 1];
    let step = |m: f64, r: f64| r + (-2.0 * beta * r) * m;
    // m_(k-1) = step(m_k, 1/(2k - 1)), from m_K down to the last one kept...
    let last = moments.len() - 1;
    for &r in ODD_RECIPROCALS[last..].iter().rev() {
        m = step(m, r);
    }
    moments[last] = m;
    // ...and on down to m_0, keeping them.
    for k in (1..=last).rev() {
        m = step(m, ODD_RECIPROCALS[k - 1]);
        moments[k - 1] = m;
    }
    let w = z * z;
    let (mut even_term, mut d, mut n, mut s) = (1.0, moments[0], z * moments[1], moments[1]);
    for (k, &(step, odd_step)) in FACTORIAL_STEPS.iter().enumerate() {
        even_term *= w * step;
        if even_term < SERIES_NEGLIGIBLE {
            break;
        }
        let odd_term = even_term * z * odd_step;
        d += even_term * moments[k + 1];
        n += odd_term * moments[k + 2];
        s += even_term * moments[k + 2];
    }
    let mean = n / d;
    (mean, s / d - mean * mean)
}

/// beta = -b < 0: phi is concave with its vertex at `z/(2b)` (z >= 0).
fn hard_axis(z: f64, b: f64) -> (f64, f64) {
    let vertex = z / (2.0 * b);
    if vertex < 1.0 {
        let drop_hi = b * (1.0 - vertex) * (1.0 - vertex);
        let drop_lo = b * (1.0 + vertex) * (1.0 + vertex);
        if drop_hi >= TRUNCATION {
            return (vertex, 0.5 / b);
        }
        if vertex < 1e-3 {
            // Near zero field the odd part, O(z), is what must be kept: the
            // symmetric rule sums it exactly, where the tails below or a cut
            // at the truncation on one side only would leave their rounding.
            return symmetric(z, -b);
        }
        if drop_hi >= RAY_MIN_DROP_HARD {
            // The Gaussian over the whole line less its tails beyond +-1, on
            // the scale exp(phi(vertex)); both tails, however small the lower
            // one, since their difference is what is odd in z.
            let whole = Part {
                w: (std::f64::consts::PI / b).sqrt(),
                mean: vertex,
                var: 0.5 / b,
            };
            let q = 2.0 * b * (1.0 - vertex);
            let upper = ray(q, -b, 1.0, 1.0).scaled((-drop_hi).exp());
            let q_lo = 2.0 * b * (1.0 + vertex);
            let lower = ray(q_lo, -b, -1.0, -1.0).scaled((-drop_lo).exp());
            return whole.combine(upper, -1.0).combine(lower, -1.0).mean_var();
        }
    } else {
        let slope_at_end = z - 2.0 * b;
        if 2.0 * z >= TRUNCATION && slope_at_end * slope_at_end >= 4.0 * b * RAY_MIN_DROP_HARD {
            return end_layer(slope_at_end, -b);
        }
    }
    legendre_on_significant_set(z, -b)
}

/// beta > 0: phi is convex, largest at +1 (z >= 0), vertex at `-z/(2 beta)`.
fn easy_axis(z: f64, beta: f64) -> (f64, f64) {
    let slope_hi = z + 2.0 * beta;
    if z >= SMALL_FIELD && slope_hi * slope_hi >= 4.0 * beta * RAY_MIN_DROP_EASY {
        let slope_lo = 2.0 * beta - z;
        if slope_lo > 0.0 && slope_lo * slope_lo >= 4.0 * beta * RAY_MIN_DROP_EASY {
            // Two end peaks, the one at -1 exp(-2z) lower. It is kept however
            // far below it is: at distance 2 from a peak of variance ~1/beta^2
            // its weight in the variance is ~beta^2 times its mass.
            let right = ray(slope_hi, beta, 1.0, -1.0);
            let left = ray(slope_lo, beta, -1.0, 1.0).scaled((-2.0 * z).exp());
            return right.combine(left, 1.0).mean_var();
        }
        if 2.0 * z >= TRUNCATION {
            return end_layer(slope_hi, beta);
        }
    }
    legendre_on_significant_set(z, beta)
}

/// The weight along a ray from the end `end` of [-1, 1] into the direction
/// `dir` (+1 or -1) where phi falls with slope `q > 0`, on the scale
/// `exp(phi(end))`.
///
/// With the drop `s = q*v - beta*v^2` at distance v, `v = 2s/(q + r)` and
/// `dv = ds/r`, `r = sqrt(q^2 - 4*beta*s)`; Gauss-Laguerre integrates `e^-s`.
fn ray(q: f64, beta: f64, end: f64, dir: f64) -> Part {
    let (w, m1, m2) = ray_scaled(q, beta);
    let mean_v = m1 / w;
    Part {
        w: w / q,
        mean: end + dir * mean_v / q,
        var: (m2 / w - mean_v * mean_v) / (q * q),
    }
}

/// As [`ray`] with the powers of q factored out: `(q*W, q^2*S1, q^3*S2)`.
fn ray_scaled(q: f64, beta: f64) -> (f64, f64, f64) {
    let rule = gauss::laguerre_rule_12();
    let eps = 4.0 * beta / (q * q);
    let (mut w, mut m1, mut m2) = (0.0, 0.0, 0.0);
    for (&s, &weight) in rule.nodes.iter().zip(&rule.weights) {
        let rho = (1.0 - eps * s).sqrt();
        let g = weight / rho;
        let v = 2.0 * s / (1.0 + rho);
        w += g;
        m1 += g * v;
        m2 += g * v * v;
    }
    (w, m1, m2)
}

/// A single boundary layer at +1 (everything else below the truncation):
/// mean `1 - <v>`, variance `Var(v)`, with the scale `1/q` kept apart so that
/// no power of a large q over- or underflows.
fn end_layer(q: f64, beta: f64) -> (f64, f64) {
    let (w, m1, m2) = ray_scaled(q, beta);
    let mean_v = m1 / w;
    let var_v = m2 / w - mean_v * mean_v;
    (1.0 - mean_v / q, var_v / (q * q))
}

/// The index into [`gauss::LEGENDRE_SIZES`] for an interval of half-length h
/// around m: from the linear and quadratic variation of the exponent across it,
/// `c1 = |phi'(m)|*h` and `c2 = |beta|*h^2` (thresholds measured against an
/// adaptive quadrature: each rule is exact to ~1e-14 up to its bound).
fn legendre_size_index(c1: f64, c2: f64) -> usize {
    let r = 0.5 * c1 + c2;
    const BOUNDS: [f64; 8] = [0.25, 0.8, 1.6, 3.0, 5.0, 8.0, 11.0, 18.0];
    BOUNDS.iter().position(|&b| r <= b).unwrap_or(BOUNDS.len())
}

/// Gauss-Legendre over [-1, 1] in +-x pairs, on the scale `exp(phi(0)) = 1`
/// (used only where the whole interval is within the truncation, so no
/// exponent exceeds it). The odd part is `2 e^(beta x^2) sinh(z x)`, from one
/// expm1: relatively exact however small z is.
fn symmetric(z: f64, beta: f64) -> (f64, f64) {
    let rule = gauss::legendre_by_index(legendre_size_index(z, beta.abs()));
    pairs(z, beta, rule, 0.0, 1.0, 0.0)
}

/// Sums the pairs `x, -x` for the nodes of `rule` mapped to `[lo, hi]` (only
/// the positive ones of a rule on [-1, 1] when `lo = 0`, `hi = 1`), with the
/// even factor `exp(beta*(x^2 - 1) - shift)`. The variance is the central
/// moment of a second pass over the stored weights.
fn pairs(z: f64, beta: f64, rule: &Rule, lo: f64, hi: f64, shift: f64) -> (f64, f64) {
    let whole = lo == 0.0 && hi == 1.0;
    let mut nodes = [(0.0f64, 0.0f64, 0.0f64); MAX_NODES];
    let mut n = 0;
    let (mut w, mut odd) = (0.0, 0.0);
    for (&node, &weight) in rule.nodes.iter().zip(&rule.weights) {
        let x = if whole {
            if node <= 0.0 {
                continue;
            }
            node
        } else {
            lo + (hi - lo) * 0.5 * (1.0 + node)
        };
        let even = weight * (beta * (x * x - 1.0) - shift).exp();
        let em = (z * x).exp_m1();
        let up = 1.0 + em;
        let (plus, minus) = (even * up, even / up);
        w += plus + minus;
        odd += even * x * em * (2.0 + em) / up;
        if let Some(slot) = nodes.get_mut(n) {
            *slot = (x, plus, minus);
            n += 1;
        }
    }
    let mean = odd / w;
    let second: f64 = nodes[..n]
        .iter()
        .map(|&(x, plus, minus)| plus * (x - mean) * (x - mean) + minus * (x + mean) * (x + mean))
        .sum();
    (mean, second / w)
}

/// Largest Gauss-Legendre rule, which bounds the per-node storage.
const MAX_NODES: usize = 48;

/// Gauss-Legendre on `[lo, hi]`, on the scale `exp(phi(c))`, with
/// `phi(x) - phi(c) = (x - c)*(z + beta*(x + c))` (no large terms cancel).
fn interval(z: f64, beta: f64, lo: f64, hi: f64, c: f64) -> Part {
    let h = 0.5 * (hi - lo);
    let m = 0.5 * (hi + lo);
    let c1 = (z + 2.0 * beta * m).abs() * h;
    let rule = gauss::legendre_by_index(legendre_size_index(c1, beta.abs() * h * h));
    let mut nodes = [(0.0f64, 0.0f64); MAX_NODES];
    let mut n = 0;
    let (mut w, mut s1) = (0.0, 0.0);
    for (&node, &weight) in rule.nodes.iter().zip(&rule.weights) {
        let d = m + h * node - c;
        let e = weight * (d * (z + beta * (d + 2.0 * c))).exp();
        w += e;
        s1 += e * d;
        if let Some(slot) = nodes.get_mut(n) {
            *slot = (d, e);
            n += 1;
        }
    }
    let offset = s1 / w;
    let second: f64 = nodes[..n]
        .iter()
        .map(|&(d, e)| e * (d - offset) * (d - offset))
        .sum();
    Part {
        w: w * h,
        mean: c + offset,
        var: second / w,
    }
}

/// The significant set `{phi >= max phi - TRUNCATION}` of [-1, 1], integrated
/// by Gauss-Legendre (z >= 0). Its ends are found as distances from the end
/// or peak they belong to, in forms that neither cancel nor overflow for any
/// beta: a drop `T` at slope p and curvature beta is reached at
/// `v = 2T/(p + sqrt(p^2 - 4*beta*T))`.
fn legendre_on_significant_set(z: f64, beta: f64) -> (f64, f64) {
    let reach = |drop: f64, p: f64| -> Option<f64> {
        let disc = 1.0 - 4.0 * beta * drop / (p * p);
        (disc > 0.0).then(|| 2.0 * drop / (p * (1.0 + disc.sqrt())))
    };
    if beta < 0.0 {
        let b = -beta;
        let vertex = z / (2.0 * b);
        let (lo, hi, peak) = if vertex < 1.0 {
            let r = (TRUNCATION / b).sqrt();
            ((vertex - r).max(-1.0), (vertex + r).min(1.0), vertex)
        } else {
            // Rising to +1: the drop T is reached at distance v below it.
            let v = reach(TRUNCATION, z - 2.0 * b).unwrap_or(f64::INFINITY);
            ((1.0 - v).max(-1.0), 1.0, 1.0)
        };
        if lo <= -1.0 && hi >= 1.0 {
            return symmetric(z, beta);
        }
        return interval(z, beta, lo, hi, peak).mean_var();
    }
    // Convex: a layer below +1 and, while -1 lies less than T below +1, one
    // above -1; no root means the vertex itself is within T of the top.
    let Some(v) = reach(TRUNCATION, z + 2.0 * beta) else {
        return symmetric(z, beta);
    };
    let right_lo = 1.0 - v;
    if right_lo <= -1.0 {
        return symmetric(z, beta);
    }
    if 2.0 * z >= TRUNCATION {
        return interval(z, beta, right_lo, 1.0, 1.0).mean_var();
    }
    let Some(u) = reach(TRUNCATION - 2.0 * z, 2.0 * beta - z) else {
        return symmetric(z, beta);
    };
    let left_hi = -1.0 + u;
    if left_hi >= right_lo {
        return symmetric(z, beta);
    }
    if z < SMALL_FIELD {
        // Cover both layers by one symmetric pair of intervals.
        let lo = right_lo.min(-left_hi).max(0.0);
        let h = 0.5 * (1.0 - lo);
        let c1 = (z + beta * (1.0 + lo)).abs() * h;
        let rule = gauss::legendre_by_index(legendre_size_index(c1, beta * h * h));
        return pairs(z, beta, rule, lo, 1.0, z);
    }
    let right = interval(z, beta, right_lo, 1.0, 1.0);
    let left = interval(z, beta, -1.0, left_hi, 1.0);
    right.combine(left, 1.0).mean_var()
}

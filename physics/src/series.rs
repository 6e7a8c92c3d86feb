//! The Taylor series step of the Ising and Langevin curves: the solution of
//! `dM/dH = F` through a point, on one branch of the pinning switch, as its
//! Taylor polynomial of degree [`SERIES_DEGREE`] in the field, with the
//! offset `D = Man - M` (whose sign is the switch) alongside.
//!
//! The coefficients come from the equations by the recurrences of automatic
//! differentiation, one order at a time: `z = (H + alpha M)/a`, the curve's
//! value `T = f(z)` with `T' = W z'` and its slope `W = f'(z)` from the
//! curve's own terms ([`crate::curve_series`]: `1 - T^2` for tanh; for the
//! Langevin function `1 - T^2 - 2T/z`, or near `z = 0` its Taylor
//! coefficients composed with `z(H)`), `Man = Ms T`, `Man' = (Ms/a) W`, the
//! pinning term `D/(k delta - alphat D)` and the quotient by
//! `1 - c alpha Man'` each a series division, and `M' = F` closing the loop.
//! One curve evaluation at the start and ~300 (Ising) to ~550 (Langevin near
//! `z = 0`) multiply-adds give all thirteen coefficients, and the step they
//! allow is several times longer than the exponential scheme's at the same
//! tolerance (docs/performance.md). Where the pinning's relaxation bounds the
//! step rather than its terms (saturation), the last two terms are damped so
//! that the step may be longer and still damp perturbations ([`DAMPED_REACH`]).
//!
//! Where the series is not used, the integrator takes the exponential step:
//! the anisotropic curve, far out in saturation (`|z| > SERIES_Z_MAX`, where
//! the pinning's relaxation limits a polynomial's reach and the exponential
//! scheme takes steps growing with the distance), and near the pole, where
//! the pole rule changes the formula.

use super::anhysteretic::{Curve, CurvePoint};
use super::curve_series::{IsingSlope, LangevinAway, LangevinNear, SlopeTerms, NEAR_ZERO};
use super::integrator::{SeriesStep, StepStart};
use super::susceptibility::{Direction, Model};

/// Degree of the series.
pub const SERIES_DEGREE: usize = 12;

/// Coefficients of a series: orders 0 to [`SERIES_DEGREE`].
pub const SERIES_TERMS: usize = SERIES_DEGREE + 1;

/// Beyond this `|z|` (tanh is 1 - 4e-9 there) the series is not used.
pub const SERIES_Z_MAX: f64 = 10.0;

/// The series is used only where the pinning `k - alphat*delta*D` is at least
/// this fraction of `k` at the step's start and end: the pole rule acts below
/// 1% of it, and a pole of the pinning term near the step would make the
/// series converge slowly.
const PINNING_MARGIN: f64 = 0.5;

/// The largest error of a series step on the irreversible branch, as a
/// fraction of the distance `k/|alphat|` in D from the switch to the
/// pinning term's pole (see [`field_step`]).
const POLE_DISTANCE_ERROR: f64 = 0.1;

/// Fraction of the step the last two terms allow that is taken: with it the
/// errors on the paper's and the fitted materials' loops are 0.03 to 0.1 of
/// the tolerance (docs/performance.md).
const STEP_SAFETY: f64 = 0.8;

/// The solution through `(H0, M0)` as `M(H0 + s) = sum y[n] s^n`, and the
/// offset `D(H0 + s) = sum offset[n] s^n` on the same branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Expansion {
    pub y: [f64; SERIES_TERMS],
    pub offset: [f64; SERIES_TERMS],
    /// `|dF/dM|` at the start: the rate at which a perturbation of M
    /// relaxes, which bounds the step (see [`STABLE_REACH`]).
    pub relaxation: f64,
    /// The longest step the series' arithmetic supports (see
    /// [`SlopeTerms::reach`]).
    pub reach: f64,
}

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
const DAMPING: [f64; 2] = [0.815_407_49, 0.336_637_89];

/// The damped polynomial's factor on a perturbation ([`DAMPED_REACH`]) holds
/// for a rate that stays near the start's along the step: for one that
/// changes linearly by -15% or +50% it is 0.27 or -0.47 at 7.5, but 0.98 at
/// -25% (the plain series' at 4.5 reaches 1 at -32%). A damped step is
/// taken only where the rate at its end is within this range of the
/// start's (materials whose relaxation is the anhysteretic's curvature more
/// than the pinning's, c near 1: one evaluation of the curve per step).
const DAMPED_RATE_RANGE: [f64; 2] = [0.85, 1.5];

/// See [`step_length`]: on the paper's loop the Ising curve's terms allow at
/// most 2.6x the stable step (median 1.4 at 1e-8); the Langevin curve's,
/// flatter, more, where the series still costs less than the exponential
/// scheme (instructions per sample with this bound and with 3: forward 356
/// and 402 at 1e-8, compensator 795 and 884); with a fifth of the pinning
/// (k = 1000 A/m) 4.4x in the median, where [`MIN_STABLE_STEP`] refuses it.
const STIFF_RATIO: f64 = 6.0;

/// See [`step_length`]: the paper's stable steps are 0.12-0.19 a, a fifth of its
/// pinning's 0.02-0.04 a.
const MIN_STABLE_STEP: f64 = 0.05;

/// The coefficients scale as `Ms/a^n` and a step's polynomial in its
/// fraction as `(step/a)^n` with steps up to `2a`: both must stay normal
/// numbers (the last terms set the step; an underflowed one would read as
/// zero, an unbounded step), which holds for every material with `a` within
/// 1e-20..1e20 A/m and `Ms/a^12` at least 1e-250. Other models take the
/// exponential scheme.
fn well_scaled(ms: f64, a: f64) -> bool {
    // a^12 by multiplications (a division per order would be a chain of
    // twelve on every step); within the range of a it is a normal number.
    let a4 = (a * a) * (a * a);
    (1e-20..=1e20).contains(&a) && ms / (a4 * a4 * a4) >= 1e-250 && ms <= 1e250
}

/// `sum x[j] y[n - j]` over `j` in `0..x.len()`, with `y_end` the slice of
/// `y` that ends at `y[n]` (`y_end` reversed against `x`).
#[inline(always)]
pub(crate) fn convolve(x: &[f64], y_end: &[f64]) -> f64 {
    x.iter()
        .zip(y_end.iter().rev())
        .fold(0.0, |sum, (a, b)| sum + a * b)
}

/// Which curves have a series step: Ising and Langevin (and the
/// anisotropic curve where it is the Langevin function, bit for bit).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesCurve {
    Ising,
    Langevin,
}

impl SeriesCurve {
    #[inline]
    pub fn of(curve: Curve) -> Option<SeriesCurve> {
        match curve {
            Curve::Ising => Some(SeriesCurve::Ising),
            Curve::Langevin
            | Curve::Anisotropic { beta: 0.0, .. }
            | Curve::Anisotropic { t: 0.0, .. } => Some(SeriesCurve::Langevin),
            Curve::Anisotropic { .. } => None,
        }
    }

    /// The loosest tolerance (of Ms) at which the series steps: its steps
    /// are mostly set by the stability bound, which the tolerance does not
    /// move, where the exponential scheme's grow as tolerance^(1/5). On the
    /// paper's material (a +-2a loop with minor loops, instructions per
    /// sample, series against exponential) the Ising forward operator 595 /
    /// 440 at 1e-4, 597 / 561 at 1e-5, 621 / 784 at 1e-6; the Langevin
    /// forward 772 / 570 at 1e-6, 801 / 772 at 1e-7, 853 / 1 087 at 1e-8,
    /// its compensator 1 109 / 978 at 1e-7.
    pub fn loosest_tolerance(self) -> f64 {
        match self {
            SeriesCurve::Ising => 3e-6,
            SeriesCurve::Langevin => 3e-8,
        }
    }
}

/// The expansion of the solution through `(h0, m0)` moving in `dir`, on the
/// irreversible branch (dtilde = 1) or the reversible one; `None` where the
/// series is not used (see the module).
pub fn expand(
    model: &Model,
    h0: f64,
    m0: f64,
    dir: Direction,
    irreversible: bool,
) -> Option<Expansion> {
    let kind = SeriesCurve::of(model.curve)?;
    let p = &model.params;
    if !well_scaled(p.ms(), p.a()) {
        return None;
    }
    let z0 = start_z(model, h0, m0)?;
    let start = Start {
        model,
        m0,
        dir,
        irreversible,
    };
    let (point, curvature) = curve_point(model, kind, z0)?;
    match kind {
        SeriesCurve::Ising => start.recur(point, curvature, || Some(IsingSlope)),
        SeriesCurve::Langevin if z0.abs() <= NEAR_ZERO => {
            start.recur(point, curvature, || LangevinNear::at(z0))
        }
        SeriesCurve::Langevin => {
            start.recur(point, curvature, || Some(LangevinAway::at(z0, point.value)))
        }
    }
}

/// `z = (H + alpha M)/a` at `(h, m)` where an expansion may start there:
/// within [`SERIES_Z_MAX`], with M finite.
#[inline(always)]
fn start_z(model: &Model, h: f64, m: f64) -> Option<f64> {
    let p = &model.params;
    let z = (h + p.alpha() * m) * (1.0 / p.a());
    (z.abs() <= SERIES_Z_MAX && m.is_finite()).then_some(z)
}

/// The curve's value and slope at `z` and `dMan'/dHe = (Ms/a^2) f''(z)`.
#[inline(always)]
fn curve_point(model: &Model, kind: SeriesCurve, z: f64) -> Option<(CurvePoint, f64)> {
    let p = &model.params;
    let inv_a = 1.0 / p.a();
    let scale = p.ms() * inv_a * inv_a;
    let point = model.curve.eval(z);
    let curvature = match kind {
        // (tanh)'' = -2 tanh sech^2.
        SeriesCurve::Ising => -2.0 * scale * point.value * point.slope,
        SeriesCurve::Langevin if z.abs() <= NEAR_ZERO => scale * LangevinNear::curvature(z)?,
        SeriesCurve::Langevin => scale * LangevinAway::curvature(z, point),
    };
    Some((point, curvature))
}

/// F and its relaxation rate `|dF/dM|` at a point on one branch, from the
/// curve there ([`curve_point`]), with the terms the recurrence starts from.
struct OrderZero {
    slope0: f64,
    offset0: f64,
    inv_pinning_den: f64,
    inv_den: f64,
    pin0: f64,
    f0: f64,
    relaxation: f64,
}

/// [`OrderZero`] at `m0` on the curve's `point` with `curvature`; `None` on
/// the irreversible branch where the pinning is below its margin.
#[inline(always)]
fn order_zero(
    model: &Model,
    (point, curvature): (CurvePoint, f64),
    m0: f64,
    dir: Direction,
    irreversible: bool,
) -> Option<OrderZero> {
    let p = &model.params;
    let (ms, alpha, k, c) = (p.ms(), p.alpha(), p.k(), p.c());
    let delta = dir.sign();
    // The slope from the curve, not from the value (1 - tanh^2 cancels
    // towards saturation); by 1/a as the recurrence's orders scale.
    let slope0 = ms * (1.0 / p.a()) * point.slope;
    let offset0 = ms * point.value - m0;
    let pinning = k - alphat(model) * delta * offset0;
    if irreversible && pinning < PINNING_MARGIN * k {
        return None;
    }
    let inv_pinning_den = 1.0 / (delta * pinning);
    let ca = c * alpha;
    let inv_den = 1.0 / (1.0 - ca * slope0);
    let pin0 = if irreversible {
        offset0 * inv_pinning_den
    } else {
        0.0
    };
    let f0 = (pin0 + c * slope0) * inv_den;
    // dF/dM = (dN/dM - F dQ/dM)/Q with N = pin + c Man', Q = 1 - c alpha Man',
    // d/dM = alpha d/dHe on the curve, dD/dM = alpha Man' - 1, and
    // d pin/dD = k delta/(k delta - alphat D)^2.
    let dpin = if irreversible {
        k * delta * inv_pinning_den * inv_pinning_den * (alpha * slope0 - 1.0)
    } else {
        0.0
    };
    let relaxation = ((dpin + c * alpha * curvature + f0 * ca * alpha * curvature) * inv_den).abs();
    Some(OrderZero {
        slope0,
        offset0,
        inv_pinning_den,
        inv_den,
        pin0,
        f0,
        relaxation,
    })
}

/// The relaxation rate `|dF/dM|` at `(h, m)` on one branch of the curve
/// `kind`, as an expansion from there would find it (`None` where none
/// would be made).
fn relaxation_at(
    model: &Model,
    kind: SeriesCurve,
    (h, m): (f64, f64),
    dir: Direction,
    irreversible: bool,
) -> Option<f64> {
    let at = curve_point(model, kind, start_z(model, h, m)?)?;
    order_zero(model, at, m, dir, irreversible).map(|o| o.relaxation)
}

/// Where an expansion starts: the point, the direction and the branch.
struct Start<'a> {
    model: &'a Model,
    m0: f64,
    dir: Direction,
    irreversible: bool,
}

impl Start<'_> {
    /// The recurrences with the curve's slope terms (made by `curve` once
    /// the point's stable step is known to be long enough), from the curve's
    /// value and slope at `z0` (`point`) and `dMan'/dHe` there.
    /// One function per curve's terms: inlined into one `expand`, the three
    /// would exceed what the compiler unrolls and inlines in one body.
    #[inline(never)]
    fn recur<C: SlopeTerms>(
        self,
        point: CurvePoint,
        curvature: f64,
        curve: impl FnOnce() -> Option<C>,
    ) -> Option<Expansion> {
        let Start {
            model,
            m0,
            dir,
            irreversible,
        } = self;
        let p = &model.params;
        let (ms, a, alpha, c) = (p.ms(), p.a(), p.alpha(), p.c());
        let alphat = alphat(model);
        let inv_a = 1.0 / a;
        let ca = c * alpha;
        // Order 0: the point's F and its relaxation rate.
        let OrderZero {
            slope0,
            offset0,
            inv_pinning_den,
            inv_den,
            pin0,
            f0,
            relaxation,
        } = order_zero(model, (point, curvature), m0, dir, irreversible)?;
        // A stable step too short for the series ([`step_length`]) is known
        // here: on a stiff stretch, where that is every step, none of the
        // orders is computed.
        if !stable_enough(relaxation, a) {
            return None;
        }
        let mut r = Recurrence {
            y: [0.0; SERIES_TERMS],
            offset: [0.0; SERIES_TERMS],
            nz: [0.0; SERIES_TERMS],
            t: [0.0; SERIES_TERMS],
            w: [0.0; SERIES_TERMS],
            slope: [0.0; SERIES_TERMS],
            pin: [0.0; SERIES_TERMS],
            f: [0.0; SERIES_TERMS],
            alpha,
            inv_a,
            ms,
            ms_over_a: ms * inv_a,
            alphat_over_pinning: alphat * inv_pinning_den,
            inv_pinning_den,
            c,
            ca_over_den: ca * inv_den,
            inv_den,
            irreversible,
            curve: curve()?,
        };
        r.y[0] = m0;
        r.t[0] = point.value;
        r.w[0] = point.slope;
        r.slope[0] = slope0;
        r.offset[0] = offset0;
        r.pin[0] = pin0;
        r.f[0] = f0;
        r.y[1] = f0;
        // Each order with its length known to the compiler: the convolutions
        // unrolled (a loop over n costs twice the arithmetic in its bookkeeping).
        r.order::<1>();
        r.order::<2>();
        r.order::<3>();
        r.order::<4>();
        r.order::<5>();
        r.order::<6>();
        r.order::<7>();
        r.order::<8>();
        r.order::<9>();
        r.order::<10>();
        r.order::<11>();
        r.last::<SERIES_DEGREE>();
        let reach = r.curve.reach(r.nz[1]);
        let Recurrence { y, offset, .. } = r;
        let all_finite = y.iter().chain(&offset).all(|x| x.is_finite());
        (all_finite && relaxation.is_finite()).then_some(Expansion {
            y,
            offset,
            relaxation,
            reach,
        })
    }
}

/// The series of [`expand`] as they are built, order by order, with the
/// constants of the recurrences: `n z_n`, the curve's value `T_n` and slope
/// `W_n` (in `z`), `Man'_n`, the pinning term's and F's; the curve's own
/// terms in `curve`.
struct Recurrence<C> {
    y: [f64; SERIES_TERMS],
    offset: [f64; SERIES_TERMS],
    nz: [f64; SERIES_TERMS],
    t: [f64; SERIES_TERMS],
    w: [f64; SERIES_TERMS],
    slope: [f64; SERIES_TERMS],
    pin: [f64; SERIES_TERMS],
    f: [f64; SERIES_TERMS],
    alpha: f64,
    inv_a: f64,
    ms: f64,
    ms_over_a: f64,
    alphat_over_pinning: f64,
    inv_pinning_den: f64,
    c: f64,
    ca_over_den: f64,
    inv_den: f64,
    irreversible: bool,
    curve: C,
}

impl<C: SlopeTerms> Recurrence<C> {
    /// `T_N` (from `z_1..z_N`, which `y_N` completes) and the offset's `D_N`.
    #[inline(always)]
    fn value_order<const N: usize>(&mut self) {
        // z_n = (H's + alpha M's)/a: H = H0 + s contributes to z_1 only.
        let h = if N == 1 { 1.0 } else { 0.0 };
        self.nz[N] = N as f64 * ((h + self.alpha * self.y[N]) * self.inv_a);
        // T' = W z': n T_n = sum_{j=1..n} j z_j W_{n-j}.
        self.t[N] = convolve(&self.nz[1..=N], &self.w[..N]) * (1.0 / N as f64);
        self.offset[N] = self.ms * self.t[N] - self.y[N];
    }

    /// Order `N < SERIES_DEGREE`: `T_N`, `D_N`, then `W_N`, `Man'_N`, the
    /// pinning term's, `F_N` and `y_{N+1} = F_N/(N + 1)`.
    #[inline(always)]
    fn order<const N: usize>(&mut self) {
        self.value_order::<N>();
        self.w[N] = self.curve.slope_order::<N>(&self.nz, &self.t);
        self.slope[N] = self.ms_over_a * self.w[N];
        if self.irreversible {
            // pin * (k delta - alphat D) = D.
            self.pin[N] = self.offset[N] * self.inv_pinning_den
                + self.alphat_over_pinning * convolve(&self.pin[..N], &self.offset[1..=N]);
        }
        // F * (1 - c alpha Man') = pin + c Man'.
        self.f[N] = (self.pin[N] + self.c * self.slope[N]) * self.inv_den
            + self.ca_over_den * convolve(&self.f[..N], &self.slope[1..=N]);
        self.y[N + 1] = self.f[N] * (1.0 / (N + 1) as f64);
    }

    /// The last order: only `T_N` and `D_N` (`y_N` is the series' last).
    #[inline(always)]
    fn last<const N: usize>(&mut self) {
        self.value_order::<N>();
    }
}

/// `2^x` for `|x| <= 1000`, in basic arithmetic (no libm: step lengths must
/// not follow a platform's last bits): the integer part by bits, the
/// fraction by its Taylor series (within 1e-9 relative).
fn exp2(x: f64) -> f64 {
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
fn log2(x: f64) -> f64 {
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
fn reach(c: &[f64; SERIES_TERMS], atol: f64) -> f64 {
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

/// The stable step at the relaxation rate `relaxation` is at least
/// [`MIN_STABLE_STEP`] of `a` (false for a rate that is not finite).
#[inline]
fn stable_enough(relaxation: f64, a: f64) -> bool {
    STABLE_REACH / relaxation >= MIN_STABLE_STEP * a
}

/// The step the expansion allows: the solution's last terms within `atol`,
/// and on the reversible branch the offset's terms too (its root is where
/// the branch ends), within the stability bound (on the irreversible branch
/// [`DAMPED_REACH`], the polynomial of a step past [`STABLE_REACH`] then
/// [`damp`]ed; on the reversible one [`STABLE_REACH`]) and the series' own
/// reach ([`Expansion::reach`]). `None` where the plain stability bound would cut the
/// step to less than a sixth of what the terms allow ([`STIFF_RATIO`]), or
/// to less than a twentieth of the anhysteretic width `a`: a stiff stretch (a pinning
/// small against `a`), which the exponential scheme integrates with the
/// relaxation exact in steps of the curve's scale, where the series' would
/// be of the pinning's (k = 100 A/m on the paper's curve: 1 006 evaluations
/// for 0 -> 3e5 A/m by the exponential scheme, 7 426 by the series).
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
fn allows(c: &[f64; SERIES_TERMS], atol: f64, len: f64) -> bool {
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
    /// irreversible branch) takes the damped polynomial ([`damp`]).
    pub stable: f64,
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
            let found: Result<f64, std::convert::Infallible> = super::roots::illinois(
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

/// The step of the field path `dM/dH = F` from `(h0, m0)` in `dir` on the
/// irreversible branch or the reversible one, within `atol` and `max_len`,
/// `after_series` if the step before was one, `rate` the relaxation rate
/// `|dF/dM|` there if known ([`StepStart`]): `None` where the series is not
/// used (see the module). On the
/// irreversible branch the pinning must keep its margin at the step's end
/// (the step is halved up to four times for it).
pub fn field_step(
    model: &Model,
    (h0, m0): (f64, f64),
    dir: Direction,
    irreversible: bool,
    atol: f64,
    max_len: f64,
    StepStart { after_series, rate }: StepStart,
) -> Option<SeriesStep> {
    // A tolerance the exponential scheme's steps outgrow, or a relaxation
    // rate known at the point that makes the stable step too short: the
    // series is not expanded ([`step_length`] would refuse the latter).
    let p = &model.params;
    let kind = SeriesCurve::of(model.curve)?;
    if atol > kind.loosest_tolerance() * p.ms() || rate.is_some_and(|r| !stable_enough(r, p.a())) {
        return None;
    }
    let e = expand(model, h0, m0, dir, irreversible)?;
    let delta = dir.sign();
    // On the irreversible branch the pinning term's pole lies k/|alphat|
    // from the switch in D (past it for a negative alphat, where a
    // tolerance's error in M puts it): the series keeps its error a tenth
    // of that, so that the margin below is not crossed by the errors it
    // allows (alpha = -2.9, c = 0.99 at tolerance 1e-4: the pole 17 A/m
    // away, the tolerance 77 A/m; nearly every step halved, 20x the work of
    // tolerance 1e-5).
    let atol = if irreversible {
        atol.min(POLE_DISTANCE_ERROR * p.k() / alphat(model).abs())
    } else {
        atol
    };
    // Where the exponential scheme has the stretch, it keeps it on the
    // reversible branch within the tolerance of the switch: there the motion
    // may slide along it (M held at Man by a stiff pinning, the steps' errors
    // crossing it either way), which its switch handling follows. After a
    // series step the series finds the switch itself.
    if !irreversible && !after_series && delta * e.offset[0] > -atol {
        return None;
    }
    let allowed = step_length(&e, irreversible, atol, model.params.a())?;
    let mut len = allowed.len.min(max_len);
    // A damped step only where the relaxation rate at its end is near its
    // start's ([`DAMPED_RATE_RANGE`]); else the plain series' stable step.
    if len > allowed.stable && !damped_rate_holds(model, kind, &e, (h0, dir), len) {
        len = allowed.stable;
    }
    if irreversible {
        // The irreversible branch moves away from the switch (delta*D grows
        // from 0), but a step's error can put M past Man: by more than the
        // tolerance there (at a located switch it is a matter of rounding),
        // or if the step would end so, the exponential scheme's switch
        // handling takes over.
        if delta * e.offset[0] < -atol {
            return None;
        }
        let mut tries = 0;
        while !(pinning_holds(model, &e.offset, delta, len)
            && delta * eval(&e.offset, delta * len) >= -atol)
        {
            tries += 1;
            if tries > 4 {
                return None;
            }
            len *= 0.5;
        }
    }
    // The switching function delta*D in the distance d moved (s = delta*d).
    let watch = (!irreversible).then(|| {
        let mut g = e.offset;
        let mut sign = delta;
        for gn in &mut g {
            *gn *= sign;
            sign *= delta;
        }
        g
    });
    // The step's polynomial in its fraction has the terms y[n] len^n.
    let mut power = 1.0f64;
    for _ in 0..SERIES_DEGREE {
        power *= len;
    }
    (len > 0.0 && power.is_finite()).then(|| SeriesStep {
        y: damp(e.y, len, allowed.stable),
        len,
        watch,
    })
}

/// Whether the relaxation rate at the end of a damped step of `len` from
/// `h0` in `dir` is within [`DAMPED_RATE_RANGE`] of the expansion's at its
/// start (the end's M from the undamped series: the two differ by a
/// fraction of the tolerance).
fn damped_rate_holds(
    model: &Model,
    kind: SeriesCurve,
    e: &Expansion,
    (h0, dir): (f64, Direction),
    len: f64,
) -> bool {
    let d = dir.sign() * len;
    let end = (h0 + d, eval(&e.y, d));
    relaxation_at(model, kind, end, dir, true).is_some_and(|rate| {
        let [low, high] = DAMPED_RATE_RANGE;
        rate >= low * e.relaxation && rate <= high * e.relaxation
    })
}

/// `alphat = alpha/(1 - c)`, the coupling of the pinning term's denominator.
#[inline]
fn alphat(model: &Model) -> f64 {
    let p = &model.params;
    p.alpha() / (1.0 - p.c())
}

/// The pinning `k - alphat*delta*D` at distance `d` along the step is at
/// least the margin: the series may be taken that far on the irreversible
/// branch.
pub fn pinning_holds(model: &Model, offset: &[f64; SERIES_TERMS], delta: f64, d: f64) -> bool {
    let p = &model.params;
    let pinning = p.k() - alphat(model) * delta * eval(offset, delta * d);
    pinning >= PINNING_MARGIN * p.k()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Direction, Model, RawParams, PAPER};

    fn paper() -> Model {
        Model::new(PAPER, Curve::Ising).unwrap()
    }

    /// The solution through a point on one branch by a fine integration of
    /// MODEL.md's F (classic RK4, 4096 steps): the reference the series must
    /// follow.
    fn reference_solution(
        model: &Model,
        h0: f64,
        m0: f64,
        dir: Direction,
        irr: bool,
        s: f64,
    ) -> f64 {
        let f = |h: f64, m: f64| {
            let frac = model.fraction_on(h, m, dir, Some(irr));
            frac.num / frac.den
        };
        let n = 4096;
        let step = s / n as f64;
        let (mut h, mut m) = (h0, m0);
        for _ in 0..n {
            let k1 = f(h, m);
            let k2 = f(h + 0.5 * step, m + 0.5 * step * k1);
            let k3 = f(h + 0.5 * step, m + 0.5 * step * k2);
            let k4 = f(h + step, m + step * k3);
            m += step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            h += step;
        }
        m
    }

    /// Within the step the series allows at a tolerance, it is that close to
    /// the solution (the reference is ~1e-12 Ms close), and its offset's
    /// series is Man - M along it. Returns how many points had a series
    /// step at 1e-8 (where the stable step is short against `a` or the
    /// terms', the exponential scheme takes the stretch), and how many steps
    /// at any of the tolerances were damped ([`DAMPED_REACH`]).
    fn follows_the_solution(
        model: &Model,
        points: &[(f64, f64, Direction, bool)],
    ) -> (usize, usize) {
        let (mut stepped, mut damped) = (0, 0);
        for &(h0, m0, dir, irr) in points {
            // None where the stable step is short against a.
            let Some(e) = expand(model, h0, m0, dir, irr) else {
                continue;
            };
            for tol in [1e-6, 1e-8, 1e-10] {
                let Some(allowed) = step_length(&e, irr, tol * PAPER.ms, PAPER.a) else {
                    continue;
                };
                let (len, y) = (allowed.len, damp(e.y, allowed.len, allowed.stable));
                stepped += usize::from(tol == 1e-8);
                damped += usize::from(allowed.len > allowed.stable);
                assert!(len > 1e3, "({h0}, {m0}): {len}");
                for s in [0.25 * len, 0.5 * len, len] {
                    let got = eval(&y, dir.sign() * s);
                    let want = reference_solution(model, h0, m0, dir, irr, dir.sign() * s);
                    assert!(
                        (got - want).abs() <= tol * PAPER.ms,
                        "{:?} ({h0}, {m0}) {dir:?} irreversible {irr}, tol {tol}, s {s}: {got} vs {want}",
                        model.curve
                    );
                }
            }
            if let Some(allowed) = step_length(&e, irr, 1e-8 * PAPER.ms, PAPER.a) {
                let s = dir.sign() * allowed.len;
                let m = eval(&e.y, s);
                let want = model.offset(h0 + s, m);
                let got = eval(&e.offset, s);
                assert!((got - want).abs() <= 1e-8 * PAPER.ms, "{got} vs {want}");
            }
        }
        (stepped, damped)
    }

    #[test]
    fn the_series_follows_the_solution_on_both_branches() {
        // Points on either side, in either direction, near and away from z = 0.
        let points = 5;
        let (stepped, _) = follows_the_solution(
            &paper(),
            &[
                (0.0, 0.0, Direction::Up, true),
                // On the paper's major loop, ascending and descending.
                (-2.5838e4, -1.78025e5, Direction::Up, true),
                (1.46584e5, 6.22099e5, Direction::Down, true),
                (3e5, 7.4e5, Direction::Down, false),
                (-1e5, 1e5, Direction::Up, false),
            ],
        );
        assert_eq!(stepped, points);
    }

    #[test]
    fn the_langevin_series_follows_the_solution_near_and_away_from_zero() {
        // Points of the paper's loop (|z| <= ~2.1: both sides of the
        // composition's |z0| <= 1 and of z = 0), on the branch they are on,
        // and beyond it into saturation.
        let model = Model::new(PAPER, Curve::Langevin).unwrap();
        let mut fwd = crate::Forward::new(model, 1e-10);
        let mut points = Vec::new();
        let loop_and_beyond = crate::sampling::piecewise(&[0.0, 3e5, -3e5, 3e5, 1.2e6], 600);
        for (i, &h) in loop_and_beyond.iter().enumerate() {
            let m = fwd.step(h).unwrap();
            // Every 37th sample and the first after each reversal.
            if (i % 37 == 0 && i > 0) || i % 600 == 1 {
                let dir = fwd.direction();
                let irreversible = dir.sign() * model.offset(h, m) > 0.0;
                points.push((h, m, dir, irreversible));
            }
        }
        assert!(points.iter().any(|p| p.3) && points.iter().any(|p| !p.3));
        let (stepped, damped) = follows_the_solution(&model, &points);
        assert!(
            4 * stepped >= 3 * points.len(),
            "{stepped} of {}",
            points.len()
        );
        // In saturation the steps are the damped polynomial's.
        assert!(damped >= 5, "{damped} damped steps");
    }

    /// `R(x)` of the module's polynomials: the factor a step of `x` relaxation
    /// lengths puts on a perturbation, from the exponential's Taylor terms
    /// with the last two multiplied by `last`.
    fn perturbation_factor(x: f64, last: [f64; 2]) -> f64 {
        let mut term = 1.0;
        let mut sum = 1.0;
        for n in 1..=SERIES_DEGREE {
            term *= -x / n as f64;
            sum += term
                * match n {
                    11 => last[0],
                    12 => last[1],
                    _ => 1.0,
                };
        }
        sum
    }

    #[test]
    fn the_damped_polynomial_damps_perturbations_to_its_reach_and_beyond() {
        let plain = |x| perturbation_factor(x, [1.0, 1.0]);
        let damped = |x| perturbation_factor(x, DAMPING);
        for i in 0..=960 {
            let x = 0.01 * i as f64;
            assert!(damped(x).abs() <= 1.0, "{x}: {}", damped(x));
            if x >= 2.0 {
                assert!(damped(x).abs() <= 0.3, "{x}: {}", damped(x));
            }
            if x <= STABLE_REACH {
                assert!(plain(x).abs() <= 1.0, "{x}: {}", plain(x));
            }
        }
        // A margin of 28% against a relaxation that grows along the step, as
        // the plain series' 5.8 against its 4.5.
        assert!(damped(1.28 * DAMPED_REACH).abs() < 1.0);
        assert!(plain(1.28 * STABLE_REACH).abs() < 1.0);
        assert!(plain(DAMPED_REACH).abs() > 20.0);
    }

    #[test]
    fn a_damped_step_is_not_taken_where_the_rate_falls_along_it() {
        // A relaxation that is mostly the anhysteretic's curvature (c near
        // 1, negative alpha): it falls by a quarter over a step of 7.5 of its
        // start's lengths, where the damped polynomial multiplies a
        // perturbation by 10. Every step the path takes is measured.
        let (ms, a) = (7.65e5, 1.5e5);
        let raw = RawParams {
            ms,
            a,
            alpha: -5.0 * a / ms,
            k: 1000.0,
            c: 0.999,
        };
        let model = Model::new(raw, Curve::Ising).unwrap();
        let mut fwd = crate::Forward::new(model, 1e-12);
        let mut m = 0.0;
        for h in crate::sampling::piecewise(&[0.0, -12.0 * a, -4.0 * a], 200) {
            m = fwd.step(h).unwrap();
        }
        let (mut h, dir, atol) = (-4.0 * a, Direction::Up, 1e-8 * ms);
        let start = StepStart {
            after_series: true,
            rate: None,
        };
        let (mut damped, mut refused, mut worst) = (0, 0, 0.0f64);
        while h < 4.0 * a {
            let irr = model.offset(h, m) > 0.0;
            let Some(st) = field_step(&model, (h, m), dir, irr, atol, 1e9, start) else {
                break;
            };
            let e = expand(&model, h, m, dir, irr).unwrap();
            let stable = STABLE_REACH / e.relaxation;
            if irr && st.len >= stable {
                let allowed = step_length(&e, irr, atol, a).unwrap();
                refused += usize::from(allowed.len > st.len && st.len == stable);
                let eps = 1e-5 * atol;
                let moved = expand(&model, h, m + eps, dir, irr).unwrap();
                let factor =
                    (eval(&damp(moved.y, st.len, stable), st.len) - eval(&st.y, st.len)) / eps;
                worst = worst.max(factor.abs());
                damped += usize::from(st.len > stable);
            }
            if st.watch.is_some_and(|g| first_rise(&g, st.len).is_some()) {
                break;
            }
            m = eval(&st.y, st.len);
            h += st.len;
        }
        assert!(worst < 1.0, "a step multiplies a perturbation by {worst}");
        // Damped where the rate holds, the plain stable step where not.
        assert!(
            damped > 0 && refused > 0,
            "{damped} damped, {refused} refused"
        );
    }

    #[test]
    fn a_perturbation_of_m_shrinks_across_a_damped_step_as_across_the_exact_one() {
        // Deep in the Langevin curve's saturation, on the irreversible
        // branch: two starts 1e-6 Ms apart, stepped by the series and by the
        // fine reference over the damped reach.
        let model = Model::new(PAPER, Curve::Langevin).unwrap();
        let (h0, dir) = (5e5, Direction::Up);
        let mut fwd = crate::Forward::new(model, 1e-10);
        let mut m0 = 0.0;
        for h in crate::sampling::piecewise(&[0.0, h0], 100) {
            m0 = fwd.step(h).unwrap();
        }
        let e = expand(&model, h0, m0, dir, true).unwrap();
        let len = DAMPED_REACH / e.relaxation;
        let allowed = step_length(&e, true, 1e-8 * PAPER.ms, PAPER.a).unwrap();
        assert!(allowed.len > allowed.stable, "{allowed:?}");
        let eps = 1e-6 * PAPER.ms;
        // The step's polynomial, damped (past the plain stable step) or not.
        let end = |m: f64, damped: bool| {
            let y = expand(&model, h0, m, dir, true).unwrap().y;
            let y = if damped {
                damp(y, len, allowed.stable)
            } else {
                y
            };
            eval(&y, len)
        };
        let exact = reference_solution(&model, h0, m0 + eps, dir, true, len)
            - reference_solution(&model, h0, m0, dir, true, len);
        let damped = end(m0 + eps, true) - end(m0, true);
        let plain = end(m0 + eps, false) - end(m0, false);
        assert!(exact.abs() < 0.01 * eps, "{exact}");
        assert!(damped.abs() < 0.3 * eps, "{damped}");
        assert!(plain.abs() > 10.0 * eps, "{plain}");
    }

    #[test]
    fn the_first_coefficients_are_the_models_slope_and_curvature() {
        let model = paper();
        let (h0, m0, dir) = (5e4, 2.4e5, Direction::Up);
        let e = expand(&model, h0, m0, dir, true).unwrap();
        let lin = model.linearization_on(h0, m0, dir, Some(true)).unwrap();
        assert!((e.y[1] / lin.f - 1.0).abs() < 1e-14);
        // y'' = dF/dH + dF/dM F.
        let curvature = lin.df_dh + lin.df_dm * lin.f;
        assert!(
            (2.0 * e.y[2] / curvature - 1.0).abs() < 1e-12,
            "{} vs {curvature}",
            2.0 * e.y[2]
        );
        // The relaxation rate is |dF/dM| on either branch.
        for irr in [true, false] {
            let e = expand(&model, h0, m0, dir, irr).unwrap();
            let lin = model.linearization_on(h0, m0, dir, Some(irr)).unwrap();
            assert!(
                (e.relaxation / lin.df_dm.abs() - 1.0).abs() < 1e-12,
                "{irr}: {} vs {}",
                e.relaxation,
                lin.df_dm
            );
        }
    }

    #[test]
    fn the_series_is_not_used_where_it_does_not_apply() {
        let model = paper();
        // Far out in saturation, near the pole, and for the anisotropic curve.
        assert!(expand(&model, 1e7, 7.65e5, Direction::Up, true).is_none());
        let near_pole = RawParams {
            alpha: 0.1,
            k: 1000.0,
            ..PAPER
        };
        let m = Model::new(near_pole, Curve::Ising).unwrap();
        // delta*D = 2e4 A/m: alphat*|D| = 2.4e3 > k/2.
        assert!(expand(&m, 0.0, -2e4, Direction::Up, true).is_none());
        assert!(expand(&m, 0.0, -2e4, Direction::Up, false).is_some());
        let anisotropic = Curve::Anisotropic { beta: 3.0, t: 1.0 };
        let anisotropic = Model::new(PAPER, anisotropic).unwrap();
        assert!(expand(&anisotropic, 0.0, 0.0, Direction::Up, true).is_none());
        // Without anisotropy it is the Langevin curve, series and all.
        let plain = Curve::Anisotropic { beta: 0.0, t: 1.0 };
        let plain = Model::new(PAPER, plain).unwrap();
        let langevin = Model::new(PAPER, Curve::Langevin).unwrap();
        assert_eq!(
            expand(&plain, 1e5, 2e5, Direction::Up, true),
            expand(&langevin, 1e5, 2e5, Direction::Up, true)
        );
    }

    #[test]
    fn step_lengths_are_in_basic_arithmetic_and_close_to_the_root() {
        for x in [1e-300, 3.7e-20, 0.5, 1.0, 1.9, 2.0, 1e10, 1e300] {
            assert!((log2(x) - x.log2()).abs() < 3e-6, "{x}");
        }
        for x in [-999.5, -30.25, -1.0, -0.3, 0.0, 0.7, 12.9, 999.9] {
            assert!((exp2(x) / x.exp2() - 1.0).abs() < 1e-7, "{x}");
        }
        let mut c = [0.0; SERIES_TERMS];
        c[SERIES_DEGREE] = 1e-60;
        c[SERIES_DEGREE - 1] = 1e-50;
        let want = STEP_SAFETY
            * (1e-8f64 / 1e-50)
                .powf(1.0 / 11.0)
                .min((1e-8f64 / 1e-60).powf(1.0 / 12.0));
        assert!((reach(&c, 1e-8) / want - 1.0).abs() < 1e-5);
        assert_eq!(reach(&[0.0; SERIES_TERMS], 1e-8), f64::INFINITY);
        // Without the logarithms: whether a step is within the reach.
        for (c11, c12) in [(1e-50, 1e-60), (1e-60, 1e-50), (0.0, 3e-40), (2e-45, 0.0)] {
            c[SERIES_DEGREE - 1] = c11;
            c[SERIES_DEGREE] = c12;
            let r = reach(&c, 1e-8);
            assert!(allows(&c, 1e-8, (1.0 - 1e-5) * r));
            assert!(!allows(&c, 1e-8, (1.0 + 1e-5) * r));
        }
        assert!(allows(&[0.0; SERIES_TERMS], 1e-8, 1e20));
    }

    #[test]
    fn the_switch_is_found_on_the_offsets_series() {
        let model = paper();
        // After a reversal at the top of the paper's loop: reversible until
        // Man meets M again. Step on, each step as long as it may be, until
        // the switch is inside one.
        let (mut h, mut m, dir) = (3e5, 7.43e5, Direction::Down);
        let mut found = None;
        for _ in 0..200 {
            let st = field_step(
                &model,
                (h, m),
                dir,
                false,
                1e-8 * PAPER.ms,
                1e9,
                StepStart {
                    after_series: true,
                    rate: None,
                },
            )
            .unwrap();
            assert!(st.len > 0.0);
            if let Some(d) = first_rise(&st.watch.unwrap(), st.len) {
                found = Some((h - d, eval(&st.y, -d)));
                break;
            }
            m = eval(&st.y, -st.len);
            h -= st.len;
        }
        let (hs, ms) = found.expect("the switch is reached");
        assert!(
            model.offset(hs, ms).abs() < 1e-6 * PAPER.ms,
            "{}",
            model.offset(hs, ms)
        );
    }
}

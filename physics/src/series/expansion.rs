//! The expansion of the solution of `dM/dH = F` through a point: the
//! recurrences of automatic differentiation that give its Taylor
//! coefficients and the offset's, one order at a time, from one evaluation
//! of the curve.

use super::curve::{IsingSlope, LangevinAway, LangevinNear, SlopeTerms, NEAR_ZERO};
use super::stability::stable_enough;
use super::{alphat, SeriesCurve, PINNING_MARGIN, SERIES_Z_MAX};
use crate::curve_point::CurvePoint;
use crate::direction::Direction;
use crate::polynomial::{convolve, SERIES_DEGREE, SERIES_TERMS};
use crate::susceptibility::Model;

/// The solution through `(H0, M0)` as `M(H0 + s) = sum y[n] s^n`, and the
/// offset `D(H0 + s) = sum offset[n] s^n` on the same branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Expansion {
    pub y: [f64; SERIES_TERMS],
    pub offset: [f64; SERIES_TERMS],
    /// `|dF/dM|` at the start: the rate at which a perturbation of M
    /// relaxes, which bounds the step (see [`STABLE_REACH`](super::STABLE_REACH)).
    pub relaxation: f64,
    /// The longest step the series' arithmetic supports (see
    /// the curve terms' `reach`).
    pub reach: f64,
}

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
pub(super) fn start_z(model: &Model, h: f64, m: f64) -> Option<f64> {
    let p = &model.params;
    let z = (h + p.alpha() * m) * (1.0 / p.a());
    (z.abs() <= SERIES_Z_MAX && m.is_finite()).then_some(z)
}

/// The curve's value and slope at `z` and `dMan'/dHe = (Ms/a^2) f''(z)`.
#[inline(always)]
pub(super) fn curve_point(model: &Model, kind: SeriesCurve, z: f64) -> Option<(CurvePoint, f64)> {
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
pub(super) fn relaxation_at(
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

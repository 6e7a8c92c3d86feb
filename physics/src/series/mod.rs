//! The Taylor series step of the Ising and Langevin curves: the solution of
//! `dM/dH = F` through a point, on one branch of the pinning switch, as its
//! Taylor polynomial of degree [`SERIES_DEGREE`] in the field, with the
//! offset `D = Man - M` (whose sign is the switch) alongside.
//!
//! The coefficients come from the equations by the recurrences of automatic
//! differentiation, one order at a time: `z = (H + alpha M)/a`, the curve's
//! value `T = f(z)` with `T' = W z'` and its slope `W = f'(z)` from the
//! curve's own terms ([`curve`]: `1 - T^2` for tanh; for the
//! Langevin function `1 - T^2 - 2T/z`, or near `z = 0` its Taylor
//! coefficients composed with `z(H)`), `Man = Ms T`, `Man' = (Ms/a) W`, the
//! pinning term `D/(k delta - alphat D)` and the quotient by
//! `1 - c alpha Man'` each a series division, and `M' = F` closing the loop.
//! One curve evaluation at the start and a few hundred multiply-adds give
//! all thirteen coefficients ([`expansion`]), and the step they
//! allow is several times longer than the exponential scheme's at the same
//! tolerance (docs/performance.md). Where the pinning's relaxation bounds the
//! step rather than its terms (saturation), the last two terms are damped so
//! that the step may be longer and still damp perturbations
//! ([`step_length`]).
//!
//! Where the series is not used, the integrator takes the exponential step:
//! the anisotropic curve, far out in saturation (`|z| > SERIES_Z_MAX`, where
//! the pinning's relaxation limits a polynomial's reach and the exponential
//! scheme takes steps growing with the distance), and near the pole, where
//! the pole rule changes the formula.

pub mod curve;
pub mod expansion;
pub mod length;
pub mod stability;
#[cfg(test)]
mod tests;

pub use crate::polynomial::{SERIES_DEGREE, SERIES_TERMS};
pub use expansion::{expand, Expansion};
pub use length::{step_length, StepLength};
pub use stability::{damp, DAMPED_REACH, STABLE_REACH};

use crate::anhysteretic::Curve;
use crate::direction::Direction;
use crate::integrator::{SeriesStep, StepStart};
use crate::polynomial::eval;
use crate::susceptibility::Model;
use expansion::relaxation_at;
use stability::{stable_enough, DAMPED_RATE_RANGE};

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
    /// move, where the exponential scheme's grow as tolerance^(1/5). Each
    /// curve's is where the two schemes cost the same on the paper's
    /// material (docs/performance.md).
    pub fn loosest_tolerance(self) -> f64 {
        match self {
            SeriesCurve::Ising => 3e-6,
            SeriesCurve::Langevin => 3e-8,
        }
    }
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
pub(super) fn alphat(model: &Model) -> f64 {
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

//! Simulating a measured loop with the real forward operator, and the fit's
//! coordinates.
//!
//! **Simulation protocol.** Each measured loop is a closed path that starts at
//! its positive tip. The model starts demagnetized (H = 0, M = 0), follows the
//! virgin curve to the first sample, runs the measured path once (the first
//! pass, which leaves the virgin curve and settles on the loop), returns to the
//! first sample, and runs the path a second time. Only the second pass is
//! compared with the data: a measurement of a steady loop (as these are, taken
//! after cycling) has no memory of a virgin curve, and in the JA model the first
//! cycle after the virgin curve is visibly not closed while the second one is
//! closed to a small fraction of the fit error.

use crate::data::Loop;
use ja_physics::{Curve, Forward, Model, PathError, RawParams};

/// Integrator tolerance used while searching (relative to Ms): looser than
/// [`ja_physics::DEFAULT_TOLERANCE`] for speed; the reported errors are
/// recomputed at the default.
pub const FIT_TOLERANCE: f64 = 1e-6;

/// The model's magnetization on the second pass of the loop's field path.
pub fn simulate_loop(model: Model, tol: f64, h: &[f64]) -> Result<Vec<f64>, PathError> {
    let mut out = Vec::with_capacity(h.len());
    simulate_into(model, tol, h, &mut out)?;
    Ok(out)
}

/// As [`simulate_loop`], appending to `out`.
pub fn simulate_into(
    model: Model,
    tol: f64,
    h: &[f64],
    out: &mut Vec<f64>,
) -> Result<(), PathError> {
    let mut fwd = Forward::new(model, tol);
    for &x in h {
        fwd.step(x)?;
    }
    for &x in h {
        out.push(fwd.step(x)?);
    }
    Ok(())
}

/// Normalized RMS error of a simulated loop: RMS of `M_fit - M_data` over max|M_data|.
pub fn nrms(data: &Loop, fit: &[f64]) -> f64 {
    let n = data.m.len().min(fit.len()).max(1) as f64;
    let ss: f64 = data.m.iter().zip(fit).map(|(d, f)| (f - d) * (f - d)).sum();
    (ss / n).sqrt() / data.m_scale()
}

/// The fit's unconstrained coordinates `x` and their map to the parameters:
///
/// * `Ms = exp(x)` (absent when Ms is fixed), `a = exp(x)`, `k = exp(x)`;
/// * `alpha = f * a / (Ms * s)` with `f = logistic(x)` in (0, 1) the fraction of
///   the single-valuedness bound (`s` the largest slope of the curve: 1 Ising,
///   1/3 Langevin, `t*f_an'(0) + (1-t)/3` anisotropic);
/// * `c = logistic(x)` in (0, 1);
/// * for the anisotropic curve, `beta = sinh(x)` (linear near the isotropic
///   beta = 0, logarithmic for strong anisotropy), and for the mixed one also
///   `t = logistic(x)`.
///
/// Every `x` maps to a valid parameter set, so the bounds hold without a
/// constrained optimizer, and relative changes of the positive parameters are
/// on one scale.
///
/// `curve` names the family: `Ising`, `Langevin`, or `Anisotropic` with
/// `t = 1` (pure, t not fitted) or `t < 1` (mixed, t fitted); the `beta` and
/// `t` values it carries are only the defaults of [`Coordinates::from_raw`]
/// (see [`anisotropic_family`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coordinates {
    pub curve: Curve,
    pub fixed_ms: Option<f64>,
}

/// The anisotropic family for [`Coordinates`] and `FitOptions`: pure
/// (`mixed = false`, t = 1) or mixed with the Langevin curve (t fitted).
pub fn anisotropic_family(mixed: bool) -> Curve {
    Curve::Anisotropic {
        beta: 0.0,
        t: if mixed { 0.5 } else { 1.0 },
    }
}

/// Keeps logistic values off 0 and 1 so the parameters stay strictly valid.
pub(crate) const EDGE: f64 = 1e-9;

pub(crate) fn logistic(x: f64) -> f64 {
    (1.0 / (1.0 + (-x).exp())).clamp(EDGE, 1.0 - EDGE)
}

pub(crate) fn logit(p: f64) -> f64 {
    let p = p.clamp(EDGE, 1.0 - EDGE);
    (p / (1.0 - p)).ln()
}

/// `exp` on a clamped argument: keeps parameters finite and positive.
pub(crate) fn exp_clamped(x: f64) -> f64 {
    x.clamp(-60.0, 60.0).exp()
}

/// Largest |beta| the search evaluates: beyond it the curve is its Ising
/// (beta -> +inf) or linear (beta -> -inf) limit to far below any fit error.
pub(crate) const BETA_MAX: f64 = 1e6;

impl Coordinates {
    /// Coordinates of the five parameters: 5, or 4 with Ms fixed.
    fn base_dim(&self) -> usize {
        if self.fixed_ms.is_some() {
            4
        } else {
            5
        }
    }

    /// Whether the anisotropic fraction t is fitted.
    fn mixed(&self) -> bool {
        matches!(self.curve, Curve::Anisotropic { t, .. } if t < 1.0)
    }

    /// Number of fitted coordinates: the five parameters (4 with Ms fixed),
    /// plus beta for the anisotropic curve and t for the mixed one.
    pub fn dim(&self) -> usize {
        match self.curve {
            Curve::Anisotropic { .. } => self.base_dim() + 1 + usize::from(self.mixed()),
            _ => self.base_dim(),
        }
    }

    /// The curve of a coordinate vector (the family itself if isotropic).
    pub fn curve_at(&self, x: &[f64]) -> Curve {
        match self.curve {
            Curve::Anisotropic { .. } => {
                let i = self.base_dim();
                let beta = x
                    .get(i)
                    .map_or(0.0, |v| v.sinh().clamp(-BETA_MAX, BETA_MAX));
                let t = if self.mixed() {
                    x.get(i + 1).map_or(0.5, |&v| logistic(v))
                } else {
                    1.0
                };
                Curve::Anisotropic { beta, t }
            }
            other => other,
        }
    }

    /// Parameters of a coordinate vector of length [`Coordinates::dim`].
    pub fn to_raw(&self, x: &[f64]) -> RawParams {
        let (ms, rest) = match self.fixed_ms {
            Some(ms) => (ms, x),
            None => (exp_clamped(x[0]), &x[1..]),
        };
        let a = exp_clamped(rest[0]);
        let frac = logistic(rest[1]);
        let k = exp_clamped(rest[2]);
        let c = logistic(rest[3]);
        RawParams {
            ms,
            a,
            alpha: frac * a / (ms * self.curve_at(x).max_slope()),
            k,
            c,
        }
    }

    /// Coordinates of a parameter set with the family's default curve (alpha
    /// <= 0 and c = 0 map near the edge).
    pub fn from_raw(&self, p: &RawParams) -> Vec<f64> {
        self.from_start(p, self.curve)
    }

    /// Coordinates of a parameter set together with a curve of the family.
    pub fn from_start(&self, p: &RawParams, curve: Curve) -> Vec<f64> {
        let ms = self.fixed_ms.unwrap_or(p.ms);
        let frac = p.alpha * ms * curve.max_slope() / p.a;
        let mut x = Vec::with_capacity(self.dim());
        if self.fixed_ms.is_none() {
            x.push(ms.ln());
        }
        x.extend([p.a.ln(), logit(frac), p.k.ln(), logit(p.c)]);
        if let (Curve::Anisotropic { .. }, Curve::Anisotropic { beta, t }) = (self.curve, curve) {
            x.push(beta.asinh());
            if self.mixed() {
                x.push(logit(t));
            }
        }
        x
    }

    /// The model of a coordinate vector; `None` if it is not valid (cannot
    /// happen for finite coordinates, but rounding is not trusted).
    pub fn model(&self, x: &[f64]) -> Option<Model> {
        Model::new(self.to_raw(x), self.curve_at(x)).ok()
    }
}

/// Smallest pinning `k` the search evaluates, as a fraction of the largest
/// max|H| of the loops. Below it the loop width (about 2k) is far under any
/// measurable coercivity, while the pinning term D/k makes the equation so
/// stiff that one simulation costs hundreds of times more: a Levenberg-Marquardt
/// trial step that lands there (seen: k = 2e-8 A/m on an 80 A/m loop) is
/// rejected like a point that cannot be simulated.
pub const K_MIN_FRACTION: f64 = 1e-4;

/// The fit target: loops with their weights, and the residual function.
///
/// Residual `i` of loop `l` is `(M_fit - M_data) / (max|M_data,l| * sqrt(n_l))`,
/// so the cost (sum of squares) is the sum over loops of their squared
/// normalized RMS errors: every loop counts the same whatever its amplitude
/// and number of samples.
#[derive(Debug, Clone)]
pub struct Target<'a> {
    pub loops: &'a [Loop],
    pub coords: Coordinates,
    pub tol: f64,
    /// Trial points with `k` below this (A/m) are rejected; see [`K_MIN_FRACTION`].
    pub k_min: f64,
    weights: Vec<f64>,
    len: usize,
}

impl<'a> Target<'a> {
    pub fn new(loops: &'a [Loop], coords: Coordinates, tol: f64) -> Target<'a> {
        let weights = loops
            .iter()
            .map(|l| 1.0 / (l.m_scale() * (l.m.len() as f64).sqrt()))
            .collect();
        let h_max = loops.iter().fold(0.0f64, |s, l| s.max(l.h_scale()));
        Target {
            loops,
            coords,
            tol,
            k_min: K_MIN_FRACTION * h_max,
            weights,
            len: loops.iter().map(|l| l.m.len()).sum(),
        }
    }

    /// Number of residuals.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Residuals at `x`; `None` when the model cannot be simulated there or
    /// `k` is below [`Target::k_min`].
    pub fn residuals(&self, x: &[f64]) -> Option<Vec<f64>> {
        let model = self.coords.model(x)?;
        if model.params.k() < self.k_min {
            return None;
        }
        let mut out = Vec::with_capacity(self.len);
        for (l, w) in self.loops.iter().zip(&self.weights) {
            let start = out.len();
            simulate_into(model, self.tol, &l.h, &mut out).ok()?;
            for (r, d) in out[start..].iter_mut().zip(&l.m) {
                *r = (*r - d) * w;
            }
        }
        if out.iter().all(|r| r.is_finite()) {
            Some(out)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinates_round_trip() {
        for curve in [Curve::Ising, Curve::Langevin] {
            for fixed_ms in [None, Some(3e5)] {
                let coords = Coordinates { curve, fixed_ms };
                let p = RawParams {
                    ms: 3e5,
                    a: 25.0,
                    alpha: 0.5 * 25.0 / (3e5 * curve.max_slope()),
                    k: 12.0,
                    c: 0.3,
                };
                let q = coords.to_raw(&coords.from_raw(&p));
                for (u, v) in [
                    (p.ms, q.ms),
                    (p.a, q.a),
                    (p.alpha, q.alpha),
                    (p.k, q.k),
                    (p.c, q.c),
                ] {
                    assert!((u - v).abs() <= 1e-12 * u.abs(), "{u} {v}");
                }
            }
        }
    }

    #[test]
    fn pinning_below_the_floor_is_rejected() {
        let h: Vec<f64> = (0..40)
            .map(|j| 80.0 * (std::f64::consts::TAU * j as f64 / 40.0).cos())
            .collect();
        let m = h.iter().map(|v| 3e3 * v).collect();
        let loops = [Loop::new("1", h, m)];
        let coords = Coordinates {
            curve: Curve::Ising,
            fixed_ms: None,
        };
        let target = Target::new(&loops, coords, FIT_TOLERANCE);
        assert_eq!(target.k_min, K_MIN_FRACTION * 80.0);
        let mut p = RawParams {
            ms: 3e5,
            a: 30.0,
            alpha: 0.5 * 30.0 / 3e5,
            k: 12.0,
            c: 0.3,
        };
        assert!(target.residuals(&coords.from_raw(&p)).is_some());
        p.k = 0.5 * target.k_min;
        assert!(target.residuals(&coords.from_raw(&p)).is_none());
    }

    #[test]
    fn extreme_coordinates_stay_valid() {
        let coords = Coordinates {
            curve: Curve::Ising,
            fixed_ms: None,
        };
        for x in [[1e3; 5], [-1e3; 5], [0.0, 1e3, -1e3, 1e3, 1e3]] {
            assert!(coords.model(&x).is_some(), "{x:?}");
        }
    }
}

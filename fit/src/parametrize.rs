//! The coordinates of a dynamic, temperature-dependent fit.
//!
//! **Local coordinates** are those of the model at one temperature, one per
//! [`Slot`]: `ln Ms, ln a, logit f` (alpha the fraction `f` of its bound
//! `a/(Ms s)`), `ln k, logit c`, for the anisotropic curve `asinh beta`
//! (and `logit t` mixed); the dynamic field's coefficients `k_e, k_x, k_2`
//! in units of their own scale (linear: a term starts from zero, and a
//! negative value is refused like a point that cannot be simulated) and
//! `ln tau`. `alpha`'s fraction and `c` take a logit softly limited to +-8.
//!
//! **Fitted coordinates** give each slot one value (constant in
//! temperature), two (its local coordinate at the lowest and at the highest
//! temperature of the data, [`Mode::Temperature`]) or none (fixed). Between
//! and beyond the two temperatures the parameters follow the FMU's law,
//! linear in the parameters themselves, `p(T) = p (1 + p_T (T - T_ref))`
//! ([`Law::Linear`], what [`Parametrization::material`] writes), or, for
//! comparison only, a law linear in the local coordinates
//! ([`Law::Transformed`]: `ln Ms` linear in T, etc.), which the FMU does not
//! compute. Anchoring the law at the data's extreme temperatures keeps the
//! parameters valid across them: positive and `c < 1` wherever the law
//! interpolates.

use crate::material::{CurveSpec, Material};
use crate::predict::Local;
use crate::simulate::{exp_clamped, logistic, logit, BETA_MAX};
use ja_physics::dynamic::{DynamicParams, EddyGeometry, Losses};
use ja_physics::temperature::{TemperatureCoefficients, TemperatureLaw};
use ja_physics::{Anisotropy, Curve, Model, RawParams, MU0};

/// A local coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Slot {
    Ms,
    A,
    /// alpha as the fraction of its bound.
    Coupling,
    K,
    C,
    /// The anisotropic curve's beta.
    Beta,
    /// The mixed curve's anisotropic fraction t.
    Fraction,
    /// `k_e`, A s/(m T).
    Eddy,
    /// `k_x`, A/m per (T/s)^(1/2).
    Excess,
    /// `k_2`, A s^2/(m T).
    Second,
    /// The relaxation time, s.
    Tau,
}

impl Slot {
    /// The static slots of a curve family (Ising, Langevin, anisotropic
    /// with t = 1, or mixed with t < 1).
    pub fn statics(family: Curve) -> Vec<Slot> {
        let mut s = vec![Slot::Ms, Slot::A, Slot::Coupling, Slot::K, Slot::C];
        if let Curve::Anisotropic { t, .. } = family {
            s.push(Slot::Beta);
            if t < 1.0 {
                s.push(Slot::Fraction);
            }
        }
        s
    }

    /// Simulating again is needed when this slot changes (the static model),
    /// or not (the dynamic field of a flux-driven loop).
    pub fn is_static(self) -> bool {
        !matches!(self, Slot::Eddy | Slot::Excess | Slot::Second | Slot::Tau)
    }

    pub fn name(self) -> &'static str {
        match self {
            Slot::Ms => "Ms",
            Slot::A => "a",
            Slot::Coupling => "alpha",
            Slot::K => "k",
            Slot::C => "c",
            Slot::Beta => "beta",
            Slot::Fraction => "t",
            Slot::Eddy => "k_e",
            Slot::Excess => "k_exc",
            Slot::Second => "k_2",
            Slot::Tau => "tau",
        }
    }

    /// Whether the FMU's temperature law covers the slot's parameter.
    pub fn has_temperature_law(self) -> bool {
        !matches!(self, Slot::Beta | Slot::Fraction | Slot::Second | Slot::Tau)
    }
}

/// How a slot is fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// Not fitted: this local coordinate.
    Fixed(f64),
    /// One value at every temperature.
    Constant,
    /// Its values at the lowest and the highest temperature.
    Temperature,
}

/// How the parameters depend on temperature between the anchors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    /// The FMU's: linear in the parameters.
    Linear,
    /// Linear in the local coordinates (not what the FMU computes; only for
    /// comparison).
    Transformed,
}

/// The coordinates of one fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Parametrization {
    /// The curve family (see [`crate::simulate::Coordinates`]).
    pub family: Curve,
    pub slots: Vec<(Slot, Mode)>,
    pub law: Law,
    /// The lowest and highest temperature of the data, K.
    pub range: Option<(f64, f64)>,
    /// The eddy currents' size and geometry the coefficients are written with.
    pub eddy_size: f64,
    pub geometry: EddyGeometry,
    /// The units of the dynamic coefficients' coordinates (k_e, k_x, k_2):
    /// `k = unit softplus(v)`, positive for every coordinate (the model
    /// refuses negative coefficients), linear in `v` above the unit and
    /// exponential towards zero, so that a coefficient the data do not want
    /// can shrink without bound and still keep a derivative.
    pub scales: Vec<(Slot, f64)>,
}

/// Which of the coordinates a slot's values are in `x`.
#[derive(Debug, Clone, Copy)]
enum Place {
    Fixed(f64),
    One(usize),
    Two(usize),
}

impl Parametrization {
    /// Checks the layout: slots once each, the curve's slots, temperature
    /// modes only with a range of temperatures and (linear law) only where
    /// the FMU has a coefficient.
    pub fn check(&self) -> Result<(), String> {
        for (i, (s, _)) in self.slots.iter().enumerate() {
            if self.slots[..i].iter().any(|(q, _)| q == s) {
                return Err(format!("{} appears twice", s.name()));
            }
        }
        for s in Slot::statics(self.family) {
            if self.index(s).is_none() {
                return Err(format!("the curve needs {}", s.name()));
            }
        }
        if self.index(Slot::Second).is_some() != self.index(Slot::Tau).is_some() {
            return Err("k_2 and tau go together (the relaxation)".into());
        }
        for (s, m) in &self.slots {
            if *m == Mode::Temperature {
                match self.range {
                    Some((lo, hi)) if hi > lo => {}
                    _ => {
                        return Err(format!(
                            "{} cannot depend on temperature: the loops are not at two temperatures or more",
                            s.name()
                        ))
                    }
                }
                if self.law == Law::Linear && !s.has_temperature_law() {
                    return Err(format!(
                        "{} has no temperature coefficient in the FMU",
                        s.name()
                    ));
                }
            }
        }
        Ok(())
    }

    fn index(&self, s: Slot) -> Option<usize> {
        self.slots.iter().position(|(q, _)| *q == s)
    }

    pub fn has(&self, s: Slot) -> bool {
        self.index(s).is_some()
    }

    fn places(&self) -> Vec<Place> {
        let mut next = 0;
        self.slots
            .iter()
            .map(|(_, m)| match m {
                Mode::Fixed(v) => Place::Fixed(*v),
                Mode::Constant => {
                    next += 1;
                    Place::One(next - 1)
                }
                Mode::Temperature => {
                    next += 2;
                    Place::Two(next - 2)
                }
            })
            .collect()
    }

    /// Number of fitted coordinates.
    pub fn dim(&self) -> usize {
        self.slots
            .iter()
            .map(|(_, m)| match m {
                Mode::Fixed(_) => 0,
                Mode::Constant => 1,
                Mode::Temperature => 2,
            })
            .sum()
    }

    /// Names of the fitted coordinates (`Ms@lo`, `Ms@hi` for the anchors).
    pub fn names(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (s, m) in &self.slots {
            match m {
                Mode::Fixed(_) => {}
                Mode::Constant => out.push(s.name().to_string()),
                Mode::Temperature => {
                    out.push(format!("{}@lo", s.name()));
                    out.push(format!("{}@hi", s.name()));
                }
            }
        }
        out
    }

    /// The local coordinates at the lowest and at the highest temperature.
    fn anchors(&self, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let places = self.places();
        let lo = places
            .iter()
            .map(|p| match *p {
                Place::Fixed(v) => v,
                Place::One(i) | Place::Two(i) => x[i],
            })
            .collect();
        let hi = places
            .iter()
            .map(|p| match *p {
                Place::Fixed(v) => v,
                Place::One(i) => x[i],
                Place::Two(i) => x[i + 1],
            })
            .collect();
        (lo, hi)
    }

    /// Where `t` lies between the anchors (0.5 without temperatures).
    fn weight(&self, t: Option<f64>) -> f64 {
        match (self.range, t) {
            (Some((lo, hi)), Some(t)) if hi > lo => (t - lo) / (hi - lo),
            _ => 0.5,
        }
    }

    /// The value of slot `s` in local coordinates `theta` (of this layout).
    fn get(&self, theta: &[f64], s: Slot) -> Option<f64> {
        self.index(s).map(|i| theta[i])
    }

    /// The curve of local coordinates at saturation `ms` and shape `a`.
    fn curve_of(&self, theta: &[f64]) -> Curve {
        match self.family {
            Curve::Anisotropic { .. } => {
                let beta = self
                    .get(theta, Slot::Beta)
                    .map_or(0.0, |v| v.sinh().clamp(-BETA_MAX, BETA_MAX));
                let t = self.get(theta, Slot::Fraction).map_or(1.0, logistic);
                Curve::Anisotropic { beta, t }
            }
            other => other,
        }
    }

    /// The raw parameters and curve of local coordinates.
    fn raw_of(&self, theta: &[f64]) -> (RawParams, Curve) {
        let curve = self.curve_of(theta);
        let g = |s| self.get(theta, s).unwrap_or(0.0);
        let (ms, a) = (exp_clamped(g(Slot::Ms)), exp_clamped(g(Slot::A)));
        let raw = RawParams {
            ms,
            a,
            alpha: coupling(g(Slot::Coupling)) * a / (ms * curve.max_slope()),
            k: exp_clamped(g(Slot::K)),
            c: bounded(g(Slot::C)),
        };
        (raw, curve)
    }

    /// The unit of a dynamic coefficient's coordinate (1 where not set).
    pub fn scale(&self, s: Slot) -> f64 {
        self.scales
            .iter()
            .find(|(q, _)| *q == s)
            .map_or(1.0, |x| x.1)
    }

    /// The dynamic coefficients `(k_e, k_x, k_2, tau)` of local coordinates.
    fn coefficients_of(&self, theta: &[f64]) -> (f64, f64, f64, f64) {
        let g = |s| {
            self.get(theta, s)
                .map_or(0.0, |v| softplus(v) * self.scale(s))
        };
        (
            g(Slot::Eddy),
            g(Slot::Excess),
            g(Slot::Second),
            self.get(theta, Slot::Tau).map_or(0.0, exp_clamped),
        )
    }

    /// The model and dynamic field of local coordinates.
    pub fn from_theta(&self, theta: &[f64]) -> Result<Local, String> {
        let (raw, curve) = self.raw_of(theta);
        let model = Model::new(raw, curve).map_err(|e| e.to_string())?;
        let (ke, kx, k2, tau) = self.coefficients_of(theta);
        let losses = Losses::with_relaxation(ke, kx, k2, tau).map_err(|e| e.to_string())?;
        Ok((model, losses))
    }

    /// The local coordinates of a model and dynamic field (`None` for a
    /// dynamic coefficient that is zero).
    pub fn theta_of(&self, local: &Local) -> Vec<Option<f64>> {
        let (model, losses) = local;
        let p = model.params;
        self.slots
            .iter()
            .map(|(s, _)| match s {
                Slot::Ms => Some(p.ms().ln()),
                Slot::A => Some(p.a().ln()),
                Slot::Coupling => Some(coupling_coordinate(
                    p.alpha() * p.ms() * model.curve.max_slope() / p.a(),
                )),
                Slot::K => Some(p.k().ln()),
                Slot::C => Some(bounded_coordinate(p.c())),
                Slot::Beta => match model.curve {
                    Curve::Anisotropic { beta, .. } => Some(beta.asinh()),
                    _ => Some(0.0),
                },
                Slot::Fraction => match model.curve {
                    Curve::Anisotropic { t, .. } => Some(logit(t)),
                    _ => Some(logit(1.0)),
                },
                Slot::Eddy => coefficient_coordinate(losses.eddy() / self.scale(Slot::Eddy)),
                Slot::Excess => coefficient_coordinate(losses.excess() / self.scale(Slot::Excess)),
                Slot::Second => coefficient_coordinate(losses.second() / self.scale(Slot::Second)),
                Slot::Tau => positive_ln(losses.tau()),
            })
            .collect()
    }

    /// The local coordinates at the temperature `t` (`None`: no temperature).
    pub fn theta_at(&self, x: &[f64], t: Option<f64>) -> Result<Vec<f64>, String> {
        match self.law {
            Law::Transformed => {
                let (lo, hi) = self.anchors(x);
                let w = self.weight(t);
                Ok(lo.iter().zip(&hi).map(|(a, b)| a + (b - a) * w).collect())
            }
            Law::Linear => {
                let local = self.local(x, t)?;
                Ok(self
                    .theta_of(&local)
                    .into_iter()
                    .map(|v| v.unwrap_or(f64::NEG_INFINITY))
                    .collect())
            }
        }
    }

    /// The model and the dynamic field at the temperature `t`.
    pub fn local(&self, x: &[f64], t: Option<f64>) -> Result<Local, String> {
        match self.law {
            Law::Linear => self.material(x)?.at(t),
            Law::Transformed => self.from_theta(&self.theta_at(x, t)?),
        }
    }

    /// The reference temperature the law is written about: the middle of
    /// the data's temperatures.
    pub fn reference_temperature(&self) -> Option<f64> {
        self.range.map(|(lo, hi)| 0.5 * (lo + hi))
    }

    /// The material of fitted coordinates under the linear law: the
    /// parameters at the reference temperature and the coefficients of the
    /// lines through the anchors.
    pub fn material(&self, x: &[f64]) -> Result<Material, String> {
        if self.law != Law::Linear {
            return Err(
                "parameters of a law linear in the transformed coordinates cannot be written: the FMU's law is linear in the parameters".into(),
            );
        }
        let (lo, hi) = self.anchors(x);
        let (raw_lo, _) = self.raw_of(&lo);
        let (raw_hi, _) = self.raw_of(&hi);
        let mid = |a: f64, b: f64| 0.5 * (a + b);
        let (ms, a) = (mid(raw_lo.ms, raw_hi.ms), mid(raw_lo.a, raw_hi.a));
        // The curve's anisotropy from beta at the reference; at the anchors
        // beta follows from it with Ms and a there, and with it alpha's bound.
        let spec = match self.curve_of(&lo) {
            Curve::Ising => CurveSpec::Ising,
            Curve::Langevin => CurveSpec::Langevin,
            Curve::Anisotropic { beta, t } => CurveSpec::Anisotropic(Anisotropy {
                k_an: beta.abs() * MU0 * ms * a,
                psi: if beta >= 0.0 {
                    0.0
                } else {
                    std::f64::consts::FRAC_PI_2
                },
                t,
            }),
        };
        let alpha_at = |theta: &[f64], raw: &RawParams| -> Result<f64, String> {
            let curve = spec.curve(raw.ms, raw.a)?;
            let frac = coupling(self.get(theta, Slot::Coupling).unwrap_or(0.0));
            Ok(frac * raw.a / (raw.ms * curve.max_slope()))
        };
        let (alpha_lo, alpha_hi) = (alpha_at(&lo, &raw_lo)?, alpha_at(&hi, &raw_hi)?);
        let params = RawParams {
            ms,
            a,
            alpha: mid(alpha_lo, alpha_hi),
            k: mid(raw_lo.k, raw_hi.k),
            c: mid(raw_lo.c, raw_hi.c),
        };
        let (ke_lo, kx_lo, k2, tau) = self.coefficients_of(&lo);
        let (ke_hi, kx_hi, _, _) = self.coefficients_of(&hi);
        let unit = self.geometry.coefficient(1.0, self.eddy_size);
        let (ke, kx) = (mid(ke_lo, ke_hi), mid(kx_lo, kx_hi));
        let dynamic = DynamicParams {
            sigma: ke / unit,
            d: self.eddy_size,
            geometry: self.geometry,
            k_exc: kx,
            epsilon: k2 / unit,
            tau,
        };
        let law = match self.range {
            Some((t_lo, t_hi)) if t_hi > t_lo => {
                let slope = |p_lo: f64, p_hi: f64, p: f64| {
                    if p_hi == p_lo || p == 0.0 {
                        0.0
                    } else {
                        (p_hi - p_lo) / ((t_hi - t_lo) * p)
                    }
                };
                TemperatureLaw {
                    t_ref: mid(t_lo, t_hi),
                    coefficients: TemperatureCoefficients {
                        ms: slope(raw_lo.ms, raw_hi.ms, ms),
                        a: slope(raw_lo.a, raw_hi.a, a),
                        alpha: slope(alpha_lo, alpha_hi, params.alpha),
                        k: slope(raw_lo.k, raw_hi.k, params.k),
                        c: slope(raw_lo.c, raw_hi.c, params.c),
                        sigma: slope(ke_lo, ke_hi, ke),
                        k_exc: slope(kx_lo, kx_hi, kx),
                    },
                }
            }
            Some((t, _)) => TemperatureLaw {
                t_ref: t,
                ..TemperatureLaw::NONE
            },
            None => TemperatureLaw::NONE,
        };
        Ok(Material {
            params,
            curve: spec,
            dynamic,
            law,
        })
    }

    /// Brings coordinates where the maps have a slope: a fraction's to within
    /// its soft limits, a dynamic coefficient's above its floor. A search
    /// may leave them far out on a flat tail (where the objective no longer
    /// changes); a search started there has a vanishing column in its
    /// difference Jacobian, along which its scaled steps run away.
    pub fn sanitize(&self, x: &mut [f64]) {
        let mut i = 0;
        for (slot, mode) in &self.slots {
            let width = match mode {
                Mode::Fixed(_) => 0,
                Mode::Constant => 1,
                Mode::Temperature => 2,
            };
            for v in &mut x[i..i + width] {
                match slot {
                    Slot::Coupling | Slot::C => {
                        *v = v.clamp(-BOUNDED_COORDINATE, BOUNDED_COORDINATE)
                    }
                    Slot::Eddy | Slot::Excess | Slot::Second => *v = v.max(SOFTPLUS_FLOOR),
                    _ => {}
                }
            }
            i += width;
        }
    }

    /// Fitted coordinates that start from the model `previous(T)` gives at
    /// the anchors (and the middle, for constant slots); a slot that it
    /// leaves at zero (a dynamic term it does not have) takes its value from
    /// `defaults`, else `ln` of a tiny coefficient.
    pub fn start(
        &self,
        previous: &dyn Fn(Option<f64>) -> Result<Local, String>,
        defaults: &[(Slot, f64)],
    ) -> Result<Vec<f64>, String> {
        let (t_lo, t_mid, t_hi) = match self.range {
            Some((lo, hi)) => (Some(lo), Some(0.5 * (lo + hi)), Some(hi)),
            None => (None, None, None),
        };
        let at = |t| previous(t).map(|l| self.theta_of(&l));
        let (lo, hi) = (at(t_lo)?, at(t_hi)?);
        // Between the data's temperatures the previous law may leave the
        // model's valid region (the bound of alpha is not linear in the
        // parameters); the middle of the anchors' coordinates then.
        let mid = at(t_mid).unwrap_or_else(|_| {
            lo.iter()
                .zip(&hi)
                .map(|(a, b)| match (a, b) {
                    (Some(a), Some(b)) => Some(0.5 * (a + b)),
                    _ => a.or(*b),
                })
                .collect()
        });
        let mut x = Vec::with_capacity(self.dim());
        for (i, (s, m)) in self.slots.iter().enumerate() {
            let fallback = defaults.iter().find(|(q, _)| q == s).map_or(-40.0, |d| d.1);
            let pick = |v: Option<f64>| v.filter(|v| v.is_finite()).unwrap_or(fallback);
            match m {
                Mode::Fixed(_) => {}
                Mode::Constant => x.push(pick(mid[i])),
                Mode::Temperature => {
                    x.push(pick(lo[i]));
                    x.push(pick(hi[i]));
                }
            }
        }
        Ok(x)
    }
}

/// Bound of the logit of [`bounded`].
const LOGIT_BOUND: f64 = 8.0;

/// A fraction in (0, 1) from an unbounded coordinate: the logistic of
/// `8 tanh(x/8)`, the logit itself near 0 and softly limited to +-8
/// (fractions from 3.4e-4 to 1 - 3.4e-4), so that a fit whose optimum lies
/// at an end keeps a derivative, and no step of the search, however long,
/// jumps from one end to the other.
fn bounded(x: f64) -> f64 {
    logistic(LOGIT_BOUND * (x / LOGIT_BOUND).tanh())
}

/// The largest |coordinate| of a fraction a stage starts from:
/// [`bounded_coordinate`]'s at the soft limit.
const BOUNDED_COORDINATE: f64 = 15.9;

/// Largest |tanh| of the coordinates [`bounded_coordinate`] gives: a
/// fraction at its soft limit maps to a coordinate of +-16, where the map
/// still has a slope (7% of its largest), not to the far end of the flat
/// tail (where a search's difference Jacobian has a column of zeros and
/// its steps along it run away).
const BOUNDED_TANH: f64 = 0.964;

fn bounded_coordinate(p: f64) -> f64 {
    let l = (logit(p) / LOGIT_BOUND).clamp(-BOUNDED_TANH, BOUNDED_TANH);
    LOGIT_BOUND * l.atanh()
}

/// alpha's fraction of its bound, in (0, 1).
fn coupling(x: f64) -> f64 {
    bounded(x)
}

fn coupling_coordinate(frac: f64) -> f64 {
    bounded_coordinate(frac)
}

/// The lowest coordinate of a dynamic coefficient a stage starts from (4.5e-5
/// of its unit).
const SOFTPLUS_FLOOR: f64 = -10.0;

/// `ln(1 + e^v)`: positive, `v` itself for large `v`.
pub fn softplus(v: f64) -> f64 {
    if v > 30.0 {
        v
    } else {
        v.exp().ln_1p()
    }
}

/// The coordinate `v` of a dynamic coefficient `y` in its unit
/// (`softplus(v) = y`); `None` for zero (no such coordinate).
pub fn coefficient_coordinate(y: f64) -> Option<f64> {
    if y > 30.0 {
        Some(y)
    } else {
        (y > 0.0).then(|| y.exp_m1().ln().max(SOFTPLUS_FLOOR))
    }
}

fn positive_ln(v: f64) -> Option<f64> {
    (v > 0.0).then(|| v.ln())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(law: Law) -> Parametrization {
        let mut slots: Vec<(Slot, Mode)> = Slot::statics(Curve::Ising)
            .into_iter()
            .map(|s| (s, Mode::Temperature))
            .collect();
        slots.extend([
            (Slot::Eddy, Mode::Temperature),
            (Slot::Excess, Mode::Constant),
            (Slot::Second, Mode::Constant),
            (Slot::Tau, Mode::Constant),
        ]);
        Parametrization {
            family: Curve::Ising,
            slots,
            law,
            range: Some((300.0, 360.0)),
            eddy_size: 1e-3,
            geometry: EddyGeometry::Lamination,
            scales: vec![
                (Slot::Eddy, 1e-4),
                (Slot::Excess, 1e-2),
                (Slot::Second, 1e-10),
            ],
        }
    }

    #[test]
    fn the_linear_law_passes_through_the_anchors() {
        let p = layout(Law::Linear);
        p.check().unwrap();
        let x = vec![
            12.6, 12.5, 3.0, 3.2, 1.0, 1.5, 2.3, 2.0, 0.4, -0.2, 2.0, 1.5, 4.0, 3.0, -14.5,
        ];
        assert_eq!(x.len(), p.dim());
        let (lo, hi) = p.anchors(&x);
        for (t, want) in [(300.0, &lo), (360.0, &hi)] {
            let got = p.theta_at(&x, Some(t)).unwrap();
            for (s, (g, w)) in p.slots.iter().zip(got.iter().zip(want.iter())) {
                assert!((g - w).abs() < 1e-9, "{:?} at {t}: {g} vs {w}", s.0);
            }
        }
        // In between: linear in the parameters, not in their logarithms.
        let m = p.material(&x).unwrap();
        assert_eq!(m.law.t_ref, 330.0);
        let (model, _) = m.at(Some(315.0)).unwrap();
        let want = 0.75 * 12.6f64.exp() + 0.25 * 12.5f64.exp();
        assert!((model.params.ms() / want - 1.0).abs() < 1e-12);
        // The FMU's parameters: sigma from k_e and d.
        // The coordinates 2.0 and 1.5 of k_e in its unit 1e-4: ln(1 + e^v).
        let k_e = |v: f64| 1e-4 * (1.0 + v.exp()).ln();
        let mid = 0.5 * (k_e(2.0) + k_e(1.5));
        assert!((m.dynamic.sigma * 1e-6 / 12.0 / mid - 1.0).abs() < 1e-12);
    }

    #[test]
    fn start_reproduces_a_material() {
        let p = layout(Law::Linear);
        let x = vec![
            12.6, 12.5, 3.0, 3.2, 1.0, 1.5, 2.3, 2.0, 0.4, -0.2, 2.0, 1.5, 4.0, 3.0, -14.5,
        ];
        let m = p.material(&x).unwrap();
        let y = p.start(&|t| m.at(t), &[]).unwrap();
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).abs() < 1e-9, "{x:?}\n{y:?}");
        }
    }
}

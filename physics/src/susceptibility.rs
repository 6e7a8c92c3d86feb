//! The differential susceptibility `F(H, M; delta)` of MODEL.md (paper eq. 7,
//! with eq. 8's sign misprint corrected).

use super::anhysteretic::Curve;
use super::params::{ParamError, Params, RawParams};
use serde::{Deserialize, Serialize};

/// Sign of the field change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Direction {
    Up,
    Down,
}

impl Direction {
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            Direction::Up => 1.0,
            Direction::Down => -1.0,
        }
    }
    /// The direction from `from` to `to`; `None` when they are equal.
    pub fn between(from: f64, to: f64) -> Option<Direction> {
        if to > from {
            Some(Direction::Up)
        } else if to < from {
            Some(Direction::Down)
        } else {
            None
        }
    }
}

/// The pole rule. With dtilde = 1 the pinning denominator is `k - alphat*|D|`;
/// it is floored at `POLE_FLOOR * k`, i.e. the effective pinning never drops
/// below 1% of k. The rule is continuous in (H, M), keeps F finite and
/// non-negative, and equals the plain formula wherever `alphat*|D| <= 0.99 k`.
pub const POLE_FLOOR: f64 = 0.01;

/// A parameter set together with its anhysteretic curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Model {
    pub params: Params,
    pub curve: Curve,
}

/// `F` at one point, with whether the pole rule was applied there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Susceptibility {
    pub value: f64,
    pub pole: bool,
}

impl Model {
    pub fn new(raw: RawParams, curve: Curve) -> Result<Model, ParamError> {
        Ok(Model {
            params: Params::new(raw, curve)?,
            curve,
        })
    }

    /// `Man(He)` and `dMan/dHe`, A/m and dimensionless.
    #[inline]
    pub fn anhysteretic(&self, he: f64) -> (f64, f64) {
        let p = &self.params;
        let q = self.curve.eval(he / p.a());
        (p.ms() * q.value, p.ms() / p.a() * q.slope)
    }

    /// `D = Man(H + alpha*M) - M`: its sign against the direction is the dtilde switch.
    #[inline]
    pub fn offset(&self, h: f64, m: f64) -> f64 {
        self.anhysteretic(h + self.params.alpha() * m).0 - m
    }

    /// `F(H, M; delta)`.
    #[inline]
    pub fn susceptibility(&self, h: f64, m: f64, dir: Direction) -> Susceptibility {
        self.susceptibility_and_offset(h, m, dir).0
    }

    /// `F(H, M; delta)` and `D = Man - M` from one evaluation of the curve.
    #[inline]
    pub fn susceptibility_and_offset(
        &self,
        h: f64,
        m: f64,
        dir: Direction,
    ) -> (Susceptibility, f64) {
        let p = &self.params;
        let (man, dman) = self.anhysteretic(h + p.alpha() * m);
        // delta*D > 0 is dtilde = 1. There D/(k*delta - alphat*D) equals
        // s/(k - alphat*s) with s = delta*D > 0; for s <= 0 the term is 0.
        let s = dir.sign() * (man - m);
        let (irreversible, pole) = if s > 0.0 {
            let alphat = p.alpha() / (1.0 - p.c());
            let pinning = p.k() - alphat * s;
            let floor = POLE_FLOOR * p.k();
            if pinning < floor {
                (s / floor, true)
            } else {
                (s / pinning, false)
            }
        } else {
            (0.0, false)
        };
        let c = p.c();
        // 1 - c*alpha*Man' > 1 - alpha*Ms*max_slope/a > 0 for valid parameters.
        let value = (irreversible + c * dman) / (1.0 - c * p.alpha() * dman);
        (Susceptibility { value, pole }, man - m)
    }

    /// Upper bound of the anhysteretic differential susceptibility dMan/dH
    /// (at He = 0): the scale that converts field errors to magnetization errors.
    pub fn anhysteretic_susceptibility_max(&self) -> f64 {
        let p = &self.params;
        let s = p.ms() / p.a() * self.curve.max_slope();
        s / (1.0 - p.alpha() * s)
    }
}

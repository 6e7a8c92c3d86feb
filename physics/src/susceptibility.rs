//! The differential susceptibility `F(H, M; delta)` of docs/model.md (paper eq. 7,
//! with eq. 8's sign misprint corrected).

pub use crate::direction::Direction;

use crate::anhysteretic::Curve;
use crate::params::{ParamError, Params, RawParams};

/// The pole rule. With dtilde = 1 the pinning denominator is `k - alphat*|D|`;
/// it is floored at `POLE_FLOOR * k`, i.e. the effective pinning never drops
/// below 1% of k. The rule is continuous in (H, M), keeps F finite and
/// non-negative, and equals the plain formula wherever `alphat*|D| <= 0.99 k`.
pub const POLE_FLOOR: f64 = 0.01;

/// `F = num/den` at one point, both >= 0 and `den > 0`, with the pinning
/// switch: `switch = delta*D*curve_den` has the sign of `delta*D` (dtilde = 1
/// where it is > 0) and vanishes where D does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SusceptibilityFraction {
    pub num: f64,
    pub den: f64,
    pub switch: f64,
    pub curve_den: f64,
    /// The pole rule was applied.
    pub pole: bool,
}

/// A parameter set together with its anhysteretic curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    pub params: Params,
    pub curve: Curve,
}

/// `F` and its partial derivatives at one point, on the branch (dtilde and
/// pole rule) that point is on: what an exponential integrator linearizes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearization {
    pub f: f64,
    /// `dF/dM` at fixed H.
    pub df_dm: f64,
    /// `dF/dH` at fixed M.
    pub df_dh: f64,
    /// The pinning switch's value there (as [`Model::switch`]'s sign).
    pub switch: f64,
    pub pole: bool,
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

    /// A positive multiple of `delta*D` (the switch of [`Model::fraction`]):
    /// the dtilde switch without a division.
    #[inline]
    pub fn switch(&self, h: f64, m: f64, dir: Direction) -> f64 {
        let p = &self.params;
        let q = self.curve.fraction((h + p.alpha() * m) * (1.0 / p.a()));
        dir.sign() * (p.ms() * q.value - m * q.den)
    }

    /// `F(H, M; delta)`.
    #[inline]
    pub fn susceptibility(&self, h: f64, m: f64, dir: Direction) -> Susceptibility {
        let f = self.fraction(h, m, dir);
        Susceptibility {
            value: f.num / f.den,
            pole: f.pole,
        }
    }

    /// `F(H, M; delta)` and `D = Man - M` from one evaluation of the curve.
    #[inline]
    pub fn susceptibility_and_offset(
        &self,
        h: f64,
        m: f64,
        dir: Direction,
    ) -> (Susceptibility, f64) {
        let f = self.fraction(h, m, dir);
        (
            Susceptibility {
                value: f.num / f.den,
                pole: f.pole,
            },
            dir.sign() * f.switch / f.curve_den,
        )
    }

    /// `F(H, M; delta)` as a fraction, with the pinning switch.
    ///
    /// With the curve as fractions `Man = Ms*v/d`, `Man' = (Ms/a)*w/d^2`
    /// ([`crate::anhysteretic::CurveFraction`]), `S = delta*(Ms*v - M*d)`
    /// (= `delta*D*d`), `P = k*d - alphat*S` (the pinning times d) and
    /// `Q = d^2 - c*alpha*(Ms/a)*w` (the denominator times d^2),
    /// `F = (S*d^2 + c*(Ms/a)*w*P)/(P*Q)` where dtilde = 1, and `c*(Ms/a)*w/Q`
    /// where dtilde = 0: one division instead of four. The pole rule floors P
    /// at `POLE_FLOOR*k*d`.
    #[inline]
    pub fn fraction(&self, h: f64, m: f64, dir: Direction) -> SusceptibilityFraction {
        self.fraction_on(h, m, dir, None)
    }

    /// [`Model::fraction`] on the branch `irreversible` (dtilde = 1 if true)
    /// when given, else on the point's own (`S > 0`): a branch continued past
    /// the switch, on which the integrator locates a switch without a kink
    /// inside the step it locates it on. `switch` is the point's `S` either way.
    #[inline(always)]
    pub fn fraction_on(
        &self,
        h: f64,
        m: f64,
        dir: Direction,
        irreversible: Option<bool>,
    ) -> SusceptibilityFraction {
        let p = &self.params;
        let (ms, a, alpha, k, c) = (p.ms(), p.a(), p.alpha(), p.k(), p.c());
        let q = self.curve.fraction((h + alpha * m) * (1.0 / a));
        let d = q.den;
        let s = dir.sign() * (ms * q.value - m * d);
        let sigma = ms / a * q.slope;
        let d2 = d * d;
        let reversible = d2 - c * alpha * sigma;
        let (irreversible, pinning, pole) = if irreversible.unwrap_or(s > 0.0) {
            let alphat = alpha / (1.0 - c);
            let pinning = k * d - alphat * s;
            let floor = POLE_FLOOR * k * d;
            if pinning < floor {
                (s * d2, floor, true)
            } else {
                (s * d2, pinning, false)
            }
        } else {
            (0.0, 1.0, false)
        };
        SusceptibilityFraction {
            num: irreversible + c * sigma * pinning,
            den: pinning * reversible,
            switch: s,
            curve_den: d,
            pole,
        }
    }

    /// `F(H, M; delta)` with its partial derivatives, for curves with a
    /// second derivative in closed form ([`Curve::with_curvature`]); `None`
    /// for the others. The formula of docs/model.md differentiated term by term:
    /// `F = N/Q`, `N = s/P + c*Man'` (`s/P` only where dtilde = 1),
    /// `Q = 1 - c*alpha*Man'`, `s = delta*(Man - M)`, `P = k - alphat*s`
    /// floored at `POLE_FLOOR*k` (where the floor acts, `P` is constant).
    #[inline]
    pub fn linearization(&self, h: f64, m: f64, dir: Direction) -> Option<Linearization> {
        self.linearization_on(h, m, dir, None)
    }

    /// [`Model::linearization`] on the branch `irreversible` when given, as
    /// [`Model::fraction_on`].
    #[inline]
    pub fn linearization_on(
        &self,
        h: f64,
        m: f64,
        dir: Direction,
        irreversible: Option<bool>,
    ) -> Option<Linearization> {
        let p = &self.params;
        let (ms, a, alpha, k, c) = (p.ms(), p.a(), p.alpha(), p.k(), p.c());
        let (q, curvature) = self.curve.with_curvature((h + alpha * m) * (1.0 / a))?;
        let delta = dir.sign();
        let man = ms * q.value;
        let man1 = ms / a * q.slope;
        let man2 = ms / (a * a) * curvature;
        // Derivatives with respect to He: d/dH = d/dHe, d/dM = alpha d/dHe - (M's own).
        let s = delta * (man - m);
        let (s_h, s_m) = (delta * man1, delta * (alpha * man1 - 1.0));
        let (irr, irr_h, irr_m, pole) = if irreversible.unwrap_or(s > 0.0) {
            let alphat = alpha / (1.0 - c);
            let pinning = k - alphat * s;
            let floor = POLE_FLOOR * k;
            let (pin, pin_h, pin_m, pole) = if pinning < floor {
                (floor, 0.0, 0.0, true)
            } else {
                (pinning, -alphat * s_h, -alphat * s_m, false)
            };
            let inv = 1.0 / pin;
            let irr = s * inv;
            (
                irr,
                (s_h - irr * pin_h) * inv,
                (s_m - irr * pin_m) * inv,
                pole,
            )
        } else {
            (0.0, 0.0, 0.0, false)
        };
        let num = irr + c * man1;
        let den = 1.0 - c * alpha * man1;
        let (num_h, num_m) = (irr_h + c * man2, irr_m + c * alpha * man2);
        let (den_h, den_m) = (-c * alpha * man2, -c * alpha * alpha * man2);
        let f = num / den;
        Some(Linearization {
            f,
            df_dh: (num_h - f * den_h) / den,
            df_dm: (num_m - f * den_m) / den,
            switch: s,
            pole,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PAPER;

    /// The formula of docs/model.md term by term, with the pole rule.
    fn textbook(model: &Model, h: f64, m: f64, dir: Direction) -> f64 {
        textbook_on(model, h, m, dir, None)
    }

    /// The same with dtilde fixed (`Some`) instead of by the sign of
    /// `delta*(Man - M)`.
    fn textbook_on(model: &Model, h: f64, m: f64, dir: Direction, dtilde: Option<bool>) -> f64 {
        let p = &model.params;
        let (man, dman) = model.anhysteretic(h + p.alpha() * m);
        let s = dir.sign() * (man - m);
        let irreversible = if dtilde.unwrap_or(s > 0.0) {
            let pinning = p.k() - p.alpha() / (1.0 - p.c()) * s;
            s / pinning.max(POLE_FLOOR * p.k())
        } else {
            0.0
        };
        (irreversible + p.c() * dman) / (1.0 - p.c() * p.alpha() * dman)
    }

    #[test]
    fn a_sides_branch_is_the_formula_with_dtilde_fixed() {
        for curve in [Curve::Ising, Curve::Langevin] {
            let model = Model::new(PAPER, curve).unwrap();
            for i in -30..=30 {
                let h = i as f64 * 1e4 + 1234.5;
                for j in -20..=20 {
                    let m = model.anhysteretic(h).0 + j as f64 * 1e4 + 17.0;
                    for dir in [Direction::Up, Direction::Down] {
                        let own = model.fraction(h, m, dir);
                        for dtilde in [false, true] {
                            let f = model.fraction_on(h, m, dir, Some(dtilde));
                            let l = model.linearization_on(h, m, dir, Some(dtilde)).unwrap();
                            let t = textbook_on(&model, h, m, dir, Some(dtilde));
                            // Past the switch the irreversible term is negative
                            // and cancels the reversible one in part: the
                            // rounding is of the terms (and of Man - M, of M),
                            // not of their sum.
                            let reversible = textbook_on(&model, h, m, dir, Some(false));
                            let bound = 1e-13 * (t.abs() + 2.0 * reversible.abs())
                                + 1e-15 * m.abs() / PAPER.k;
                            assert!((f.num / f.den - t).abs() <= bound, "{h} {m} {dtilde}: {t}");
                            assert!((l.f - t).abs() <= bound, "{h} {m} {dtilde}: {t}");
                            // The switch is the point's either way; on the
                            // point's own side, the branch is the point's.
                            assert_eq!(f.switch, own.switch);
                            if dtilde == (own.switch > 0.0) {
                                assert_eq!(f, own);
                                assert_eq!(Some(l), model.linearization(h, m, dir));
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn linearization_is_the_formula_and_its_derivatives() {
        for curve in [Curve::Ising, Curve::Langevin] {
            let model = Model::new(PAPER, curve).unwrap();
            let mut checked = 0;
            for i in -30..=30 {
                let h = i as f64 * 1e4 + 1234.5;
                for j in -20..=20 {
                    // Both branches and past the pole, as above.
                    let m = model.anhysteretic(h).0 + j as f64 * 1e4 + 17.0;
                    for dir in [Direction::Up, Direction::Down] {
                        let l = model.linearization(h, m, dir).unwrap();
                        let t = textbook(&model, h, m, dir);
                        assert!((l.f - t).abs() <= 1e-13 * t.abs(), "{h} {m}: {} {t}", l.f);
                        // Central differences of the textbook formula, away from
                        // its kinks (the switch and the pole floor).
                        let (eh, em) = (1e-3, 1e-3);
                        let dh = (textbook(&model, h + eh, m, dir)
                            - textbook(&model, h - eh, m, dir))
                            / (2.0 * eh);
                        let dm = (textbook(&model, h, m + em, dir)
                            - textbook(&model, h, m - em, dir))
                            / (2.0 * em);
                        let near_kink = |x: f64, y: f64| {
                            let l2 = model.linearization(x, y, dir).unwrap();
                            (l2.switch > 0.0) != (l.switch > 0.0) || l2.pole != l.pole
                        };
                        if near_kink(h + eh, m)
                            || near_kink(h - eh, m)
                            || near_kink(h, m + em)
                            || near_kink(h, m - em)
                        {
                            continue;
                        }
                        // The differences' rounding is ~1e-13 |F|/eps.
                        let bound = 1e-6 * l.df_dh.abs().max(l.df_dm.abs()) + 1e-10 * l.f.abs();
                        assert!((l.df_dh - dh).abs() <= bound, "{h} {m}: {} {dh}", l.df_dh);
                        assert!((l.df_dm - dm).abs() <= bound, "{h} {m}: {} {dm}", l.df_dm);
                        checked += 1;
                    }
                }
            }
            assert!(checked > 4000, "{curve:?}: {checked}");
        }
        let curve = Curve::Anisotropic { beta: 1.0, t: 1.0 };
        let model = Model::new(PAPER, curve).unwrap();
        assert!(model.linearization(1e4, 0.0, Direction::Up).is_none());
        // Without anisotropy: the Langevin model's, bit for bit.
        let langevin = Model::new(PAPER, Curve::Langevin).unwrap();
        for curve in [
            Curve::Anisotropic { beta: 0.0, t: 1.0 },
            Curve::Anisotropic { beta: 2.0, t: 0.0 },
        ] {
            let model = Model::new(PAPER, curve).unwrap();
            let (a, b) = (
                model.linearization(3e4, 1e5, Direction::Up),
                langevin.linearization(3e4, 1e5, Direction::Up),
            );
            assert!(a.is_some() && a == b, "{curve:?}");
        }
    }

    #[test]
    fn one_division_is_the_formula() {
        for curve in [Curve::Ising, Curve::Langevin] {
            let model = Model::new(PAPER, curve).unwrap();
            for i in -30..=30 {
                let h = i as f64 * 1e4;
                for j in -20..=20 {
                    // Reaches past the pole (|D| > k/alphat ~ 1.3e5 A/m).
                    let m = model.anhysteretic(h).0 + j as f64 * 1e4;
                    for dir in [Direction::Up, Direction::Down] {
                        let f = model.susceptibility(h, m, dir).value;
                        let t = textbook(&model, h, m, dir);
                        assert!(
                            (f - t).abs() <= 1e-13 * t.abs(),
                            "{curve:?} {h} {m}: {f} {t}"
                        );
                        let (_, d) = model.susceptibility_and_offset(h, m, dir);
                        let offset = model.offset(h, m);
                        assert!((d - offset).abs() <= 1e-9 * (1.0 + offset.abs()));
                        let g = model.switch(h, m, dir);
                        assert!(g == 0.0 || (g > 0.0) == (dir.sign() * offset > 0.0));
                    }
                }
            }
        }
    }
}

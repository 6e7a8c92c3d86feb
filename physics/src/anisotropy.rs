//! The physical parameters of the anisotropic curve and their reduction to
//! the dimensionless [`Curve::Anisotropic`] (docs/anisotropic.md).

use crate::anhysteretic::Curve;
use crate::params::{ParamError, ParamName};

/// Vacuum permeability, H/m (the value that relates B and M in the measured data).
pub const MU0: f64 = 4e-7 * std::f64::consts::PI;

/// Anisotropy of the anhysteretic curve, in SI units, as a user gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anisotropy {
    /// Anisotropy energy density K_an, J/m^3, >= 0.
    pub k_an: f64,
    /// Angle psi between the easy axis and the field, rad, in [0, pi/2].
    pub psi: f64,
    /// Fraction t of the anisotropic phase, in [0, 1]; the rest is isotropic
    /// (Langevin).
    pub t: f64,
}

impl Anisotropy {
    /// `beta = K_an*cos(2 psi)/(mu0*Ms*a)`: the anisotropy energy over the
    /// thermal-like energy `mu0*Ms*a` of the curve, projected on the field.
    pub fn beta(&self, ms: f64, a: f64) -> f64 {
        self.k_an * (2.0 * self.psi).cos() / (MU0 * ms * a)
    }

    /// The curve for saturation `ms` and shape `a` (A/m); each parameter out
    /// of its range is refused by name.
    pub fn curve(&self, ms: f64, a: f64) -> Result<Curve, ParamError> {
        let err = |name, value, condition| {
            Err(ParamError {
                name,
                value,
                condition,
            })
        };
        if !(self.k_an.is_finite() && self.k_an >= 0.0) {
            return err(ParamName::KAn, self.k_an, "finite and K_an >= 0");
        }
        if !(self.psi.is_finite() && (0.0..=std::f64::consts::FRAC_PI_2).contains(&self.psi)) {
            return err(ParamName::Psi, self.psi, "0 <= psi <= pi/2");
        }
        if !(self.t.is_finite() && (0.0..=1.0).contains(&self.t)) {
            return err(ParamName::T, self.t, "0 <= t <= 1");
        }
        if !(ms.is_finite() && ms > 0.0) {
            return err(ParamName::Ms, ms, "finite and Ms > 0");
        }
        if !(a.is_finite() && a > 0.0) {
            return err(ParamName::A, a, "finite and a > 0");
        }
        let beta = self.beta(ms, a);
        if !beta.is_finite() {
            return err(ParamName::KAn, self.k_an, "K_an/(mu0*Ms*a) finite");
        }
        Ok(Curve::Anisotropic { beta, t: self.t })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: Anisotropy = Anisotropy {
        k_an: 200.0,
        psi: 1.0,
        t: 0.7,
    };

    #[test]
    fn each_range_is_refused_with_its_name() {
        let cases = [
            (Anisotropy { k_an: -1.0, ..GOOD }, 1.0, 1.0, ParamName::KAn),
            (
                Anisotropy {
                    k_an: f64::NAN,
                    ..GOOD
                },
                1.0,
                1.0,
                ParamName::KAn,
            ),
            (Anisotropy { psi: -0.1, ..GOOD }, 1.0, 1.0, ParamName::Psi),
            (Anisotropy { psi: 1.6, ..GOOD }, 1.0, 1.0, ParamName::Psi),
            (Anisotropy { t: 1.01, ..GOOD }, 1.0, 1.0, ParamName::T),
            (Anisotropy { t: -0.0001, ..GOOD }, 1.0, 1.0, ParamName::T),
            (GOOD, 0.0, 1.0, ParamName::Ms),
            (GOOD, 1.0, f64::INFINITY, ParamName::A),
            (
                Anisotropy {
                    k_an: 1e300,
                    ..GOOD
                },
                1e-10,
                1e-10,
                ParamName::KAn,
            ),
        ];
        for (an, ms, a, name) in cases {
            let e = an.curve(ms, a).unwrap_err();
            assert_eq!(e.name, name, "{e}");
            assert!(e.to_string().contains(name.as_str()), "{e}");
        }
    }

    #[test]
    fn beta_is_the_energy_ratio_along_the_field() {
        // psi = 0: easy axis along the field, beta = K_an/(mu0 Ms a) > 0;
        // psi = pi/2: across it, the same magnitude with the opposite sign.
        let (ms, a) = (1.0e6, 20.0);
        let ratio = 200.0 / (4e-7 * std::f64::consts::PI * ms * a);
        let along = Anisotropy { psi: 0.0, ..GOOD }.curve(ms, a).unwrap();
        let across = Anisotropy {
            psi: std::f64::consts::FRAC_PI_2,
            ..GOOD
        }
        .curve(ms, a)
        .unwrap();
        assert_eq!(
            along,
            Curve::Anisotropic {
                beta: ratio,
                t: 0.7
            }
        );
        match across {
            Curve::Anisotropic { beta, .. } => assert!((beta + ratio).abs() < 1e-15 * ratio),
            other => panic!("{other:?}"),
        }
    }
}

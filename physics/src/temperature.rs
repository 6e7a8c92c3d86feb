//! The parameters at a temperature (docs/model.md, "Temperature"): each
//! parameter with a temperature coefficient `p_T` takes the value
//! `p(T) = p * (1 + p_T * (T - T_ref))` at the temperature T, `p` its value
//! at the reference temperature `T_ref`. All coefficients zero (the
//! default): the parameters do not depend on T.

use crate::dynamic::DynamicParams;
use crate::params::{ParamError, ParamName, RawParams};

/// The temperature coefficients, 1/K.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TemperatureCoefficients {
    pub ms: f64,
    pub a: f64,
    pub alpha: f64,
    pub k: f64,
    pub c: f64,
    pub sigma: f64,
    pub k_exc: f64,
}

impl TemperatureCoefficients {
    /// Each coefficient with the name of its FMU parameter.
    pub fn named(&self) -> [(&'static str, f64); 7] {
        [
            ("Ms_T", self.ms),
            ("a_T", self.a),
            ("alpha_T", self.alpha),
            ("k_T", self.k),
            ("c_T", self.c),
            ("sigma_T", self.sigma),
            ("k_exc_T", self.k_exc),
        ]
    }

    pub fn is_zero(&self) -> bool {
        self.named().iter().all(|&(_, x)| x == 0.0)
    }
}

/// The temperature law of a parameter set: its reference temperature and
/// coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TemperatureLaw {
    /// K.
    pub t_ref: f64,
    pub coefficients: TemperatureCoefficients,
}

impl TemperatureLaw {
    /// The reference temperature (20 C) with no dependence.
    pub const NONE: TemperatureLaw = TemperatureLaw {
        t_ref: 293.15,
        coefficients: TemperatureCoefficients {
            ms: 0.0,
            a: 0.0,
            alpha: 0.0,
            k: 0.0,
            c: 0.0,
            sigma: 0.0,
            k_exc: 0.0,
        },
    };

    /// `T_ref` finite and > 0, every coefficient finite.
    pub fn check(&self) -> Result<(), ParamError> {
        if !(self.t_ref.is_finite() && self.t_ref > 0.0) {
            return Err(ParamError {
                name: ParamName::TRef,
                value: self.t_ref,
                condition: "finite and T_ref > 0",
            });
        }
        for (name, x) in self.coefficients.named() {
            if !x.is_finite() {
                return Err(ParamError {
                    name: ParamName::TemperatureCoefficient(name),
                    value: x,
                    condition: "finite",
                });
            }
        }
        Ok(())
    }

    /// The temperature `t` (K) as a value the law takes: finite and > 0.
    pub fn check_temperature(t: f64) -> Result<f64, ParamError> {
        if t.is_finite() && t > 0.0 {
            Ok(t)
        } else {
            Err(ParamError {
                name: ParamName::Temperature,
                value: t,
                condition: "finite and T > 0 (K)",
            })
        }
    }

    #[inline]
    fn at(&self, p: f64, coefficient: f64, t: f64) -> f64 {
        if coefficient == 0.0 {
            p
        } else {
            p * (1.0 + coefficient * (t - self.t_ref))
        }
    }

    /// The material's parameters at `t` (unchecked: the model checks them).
    pub fn params_at(&self, raw: RawParams, t: f64) -> RawParams {
        let c = &self.coefficients;
        RawParams {
            ms: self.at(raw.ms, c.ms, t),
            a: self.at(raw.a, c.a, t),
            alpha: self.at(raw.alpha, c.alpha, t),
            k: self.at(raw.k, c.k, t),
            c: self.at(raw.c, c.c, t),
        }
    }

    /// The dynamic parameters at `t` (unchecked).
    pub fn dynamic_at(&self, d: DynamicParams, t: f64) -> DynamicParams {
        let c = &self.coefficients;
        DynamicParams {
            sigma: self.at(d.sigma, c.sigma, t),
            k_exc: self.at(d.k_exc, c.k_exc, t),
            ..d
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PAPER;

    #[test]
    fn parameters_scale_linearly_about_the_reference() {
        let law = TemperatureLaw {
            t_ref: 300.0,
            coefficients: TemperatureCoefficients {
                ms: -2e-3,
                k: 1e-2,
                ..Default::default()
            },
        };
        law.check().unwrap();
        let at = law.params_at(PAPER, 350.0);
        assert_eq!(at.ms, PAPER.ms * 0.9);
        assert_eq!(at.k, PAPER.k * 1.5);
        assert_eq!((at.a, at.alpha, at.c), (PAPER.a, PAPER.alpha, PAPER.c));
        // At the reference, and with no coefficients, bit for bit.
        assert_eq!(law.params_at(PAPER, 300.0), PAPER);
        assert_eq!(TemperatureLaw::NONE.params_at(PAPER, 77.0), PAPER);
    }

    #[test]
    fn invalid_laws_and_temperatures_are_refused_with_their_names() {
        let mut law = TemperatureLaw::NONE;
        law.coefficients.c = f64::NAN;
        assert!(law.check().unwrap_err().to_string().contains("c_T"));
        law = TemperatureLaw {
            t_ref: -1.0,
            ..TemperatureLaw::NONE
        };
        assert!(law.check().unwrap_err().to_string().contains("T_ref"));
        let e = TemperatureLaw::check_temperature(f64::INFINITY).unwrap_err();
        assert!(e.to_string().contains("invalid parameter T = inf"), "{e}");
    }
}

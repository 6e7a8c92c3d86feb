//! The five Jiles-Atherton parameters, validated as one value.

use crate::anhysteretic::Curve;
use std::fmt;

/// Parameters of the model, in SI units (A/m for fields and magnetizations).
///
/// A `Params` can only be built through [`Params::new`], so every value of this
/// type satisfies the ranges of docs/model.md for the curve it was checked against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    ms: f64,
    a: f64,
    alpha: f64,
    k: f64,
    c: f64,
}

/// The paper's parameters for its Terfenol-D transducer.
pub const PAPER: RawParams = RawParams {
    ms: 7.65e5,
    a: 1.5e5,
    alpha: 0.032,
    k: 5000.0,
    c: 0.18,
};

/// Unchecked parameter values, as a user or a file gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RawParams {
    pub ms: f64,
    pub a: f64,
    pub alpha: f64,
    pub k: f64,
    pub c: f64,
}

/// Which parameter a [`ParamError`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamName {
    Ms,
    A,
    Alpha,
    K,
    C,
    /// The compensator's field limit.
    FieldLimit,
    /// The path integrator's relative tolerance.
    Tolerance,
    /// Anisotropy energy density of the anisotropic curve.
    KAn,
    /// Easy-axis angle of the anisotropic curve.
    Psi,
    /// Anisotropic fraction of the mixed curve.
    T,
    /// Electrical conductivity of the eddy-current term.
    Sigma,
    /// Lamination thickness (or rod radius) of the eddy-current term.
    Thickness,
    /// Excess-loss coefficient.
    Excess,
    /// Permittivity of the second-order term.
    Epsilon,
    /// Relaxation time of the linear dynamic field.
    Tau,
    /// The reference temperature of the temperature coefficients.
    TRef,
    /// A temperature coefficient (of the parameter named).
    TemperatureCoefficient(&'static str),
    /// The temperature the parameters are taken at.
    Temperature,
}

impl ParamName {
    pub fn as_str(self) -> &'static str {
        match self {
            ParamName::Ms => "Ms",
            ParamName::A => "a",
            ParamName::Alpha => "alpha",
            ParamName::K => "k",
            ParamName::C => "c",
            ParamName::FieldLimit => "v_max",
            ParamName::Tolerance => "tolerance",
            ParamName::KAn => "K_an",
            ParamName::Psi => "psi",
            ParamName::T => "t",
            ParamName::Sigma => "sigma",
            ParamName::Thickness => "d",
            ParamName::Excess => "k_exc",
            ParamName::Epsilon => "epsilon",
            ParamName::Tau => "tau",
            ParamName::TRef => "T_ref",
            ParamName::TemperatureCoefficient(name) => name,
            ParamName::Temperature => "T",
        }
    }
}

/// A parameter value outside its valid range: names the parameter, its value and
/// the condition it violates.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    pub name: ParamName,
    pub value: f64,
    pub condition: &'static str,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid parameter {} = ", self.name.as_str())?;
        // Plain decimals, but no hundreds of zeros for tiny or huge values.
        let x = self.value;
        if x != 0.0 && x.is_finite() && !(1e-4..1e16).contains(&x.abs()) {
            write!(f, "{x:e}")?;
        } else {
            write!(f, "{x}")?;
        }
        write!(f, ": must satisfy {}", self.condition)
    }
}

impl std::error::Error for ParamError {}

impl Params {
    /// Checks every range of docs/model.md (and docs/anisotropic.md). `alpha` is
    /// checked against the curve because the single-valuedness bound depends on it.
    pub fn new(raw: RawParams, curve: Curve) -> Result<Params, ParamError> {
        let err = |name, value, condition| {
            Err(ParamError {
                name,
                value,
                condition,
            })
        };
        if !(raw.ms.is_finite() && raw.ms > 0.0) {
            return err(ParamName::Ms, raw.ms, "finite and Ms > 0");
        }
        if !(raw.a.is_finite() && raw.a > 0.0) {
            return err(ParamName::A, raw.a, "finite and a > 0");
        }
        if !(raw.k.is_finite() && raw.k > 0.0) {
            return err(ParamName::K, raw.k, "finite and k > 0");
        }
        if !(raw.c.is_finite() && (0.0..1.0).contains(&raw.c)) {
            return err(ParamName::C, raw.c, "0 <= c < 1");
        }
        if !raw.alpha.is_finite() {
            return err(ParamName::Alpha, raw.alpha, "alpha finite");
        }
        if let Curve::Anisotropic { beta, t } = curve {
            if !beta.is_finite() {
                return err(
                    ParamName::KAn,
                    beta,
                    "beta = K_an*cos(2 psi)/(mu0*Ms*a) finite",
                );
            }
            if !(t.is_finite() && (0.0..=1.0).contains(&t)) {
                return err(ParamName::T, t, "0 <= t <= 1");
            }
        }
        // Single-valued anhysteretic: alpha * max slope of Man(He) < 1.
        if raw.alpha * raw.ms * curve.max_slope() / raw.a >= 1.0 {
            let condition = match curve {
                Curve::Ising => "alpha*Ms/a < 1 (Ising)",
                Curve::Langevin => "alpha*Ms/(3a) < 1 (Langevin)",
                Curve::Anisotropic { .. } => "alpha*Ms*(t*f_an'(0) + (1-t)/3)/a < 1 (anisotropic)",
            };
            return err(ParamName::Alpha, raw.alpha, condition);
        }
        Ok(Params {
            ms: raw.ms,
            a: raw.a,
            alpha: raw.alpha,
            k: raw.k,
            c: raw.c,
        })
    }

    pub fn raw(&self) -> RawParams {
        RawParams {
            ms: self.ms,
            a: self.a,
            alpha: self.alpha,
            k: self.k,
            c: self.c,
        }
    }
    pub fn ms(&self) -> f64 {
        self.ms
    }
    pub fn a(&self) -> f64 {
        self.a
    }
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    pub fn k(&self) -> f64 {
        self.k
    }
    pub fn c(&self) -> f64 {
        self.c
    }
}

/// Default relative tolerance (of Ms) of the path integrator: keeps the error on
/// the paper's loops below 1e-7*Ms (measured by the tests against an independent
/// reference).
pub const DEFAULT_TOLERANCE: f64 = 1e-8;

/// Tolerances outside this range are clamped into it: tighter than 1e-14 is
/// below double rounding; looser than 1e-3 is no longer a hysteresis model.
pub const TOLERANCE_RANGE: (f64, f64) = (1e-14, 1e-3);

/// A tolerance as a parameter: within [`TOLERANCE_RANGE`], not clamped.
pub fn check_tolerance(tol: f64) -> Result<f64, ParamError> {
    if tol >= TOLERANCE_RANGE.0 && tol <= TOLERANCE_RANGE.1 {
        Ok(tol)
    } else {
        Err(ParamError {
            name: ParamName::Tolerance,
            value: tol,
            condition: "1e-14 <= tolerance <= 1e-3",
        })
    }
}

/// Clamps a requested tolerance into [`TOLERANCE_RANGE`]; NaN gives the default.
pub fn clamp_tolerance(tol: f64) -> f64 {
    if tol.is_nan() {
        DEFAULT_TOLERANCE
    } else {
        tol.clamp(TOLERANCE_RANGE.0, TOLERANCE_RANGE.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(f: impl FnOnce(&mut RawParams)) -> RawParams {
        let mut p = PAPER;
        f(&mut p);
        p
    }

    #[test]
    fn paper_parameters_are_valid_for_both_curves() {
        assert!(Params::new(PAPER, Curve::Ising).is_ok());
        assert!(Params::new(PAPER, Curve::Langevin).is_ok());
    }

    #[test]
    fn each_range_is_refused_with_its_name() {
        let cases = [
            (with(|p| p.ms = 0.0), ParamName::Ms),
            (with(|p| p.ms = f64::NAN), ParamName::Ms),
            (with(|p| p.a = -1.0), ParamName::A),
            (with(|p| p.a = f64::INFINITY), ParamName::A),
            (with(|p| p.k = 0.0), ParamName::K),
            (with(|p| p.c = 1.0), ParamName::C),
            (with(|p| p.c = -0.01), ParamName::C),
            (with(|p| p.alpha = f64::NEG_INFINITY), ParamName::Alpha),
        ];
        for (raw, name) in cases {
            let e = Params::new(raw, Curve::Ising).unwrap_err();
            assert_eq!(e.name, name, "{e}");
            assert!(e.to_string().contains(name.as_str()));
        }
    }

    #[test]
    fn alpha_bound_depends_on_curve() {
        // alpha*Ms/a = 1.5: not single-valued for Ising, fine for Langevin (0.5 < 1).
        let raw = with(|p| p.alpha = 1.5 * p.a / p.ms);
        let e = Params::new(raw, Curve::Ising).unwrap_err();
        assert_eq!(e.name, ParamName::Alpha);
        assert!(e.condition.contains("Ising"));
        assert!(Params::new(raw, Curve::Langevin).is_ok());
        let raw = with(|p| p.alpha = 3.0 * p.a / p.ms);
        assert!(Params::new(raw, Curve::Langevin).is_err());
    }
}

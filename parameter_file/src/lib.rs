//! The parameter file of an identified actuator: the five parameters and the
//! curve, with how they were obtained. `ja-fit` writes it; the FMU's packager
//! reads it to set the start values. One type for both, so that the file
//! cannot mean one thing to the writer and another to the reader. The
//! serialization is this crate's concern: the model (`ja-physics`) only sees
//! the values, through [`ParameterFile::new`], [`ParameterFile::raw`],
//! [`ParameterFile::anisotropy`] and [`ParameterFile::model`].
//!
//! JSON keys: `Ms`, `a`, `alpha`, `k`, `c` (numbers), `anhysteretic`
//! (optional: `"Ising"`, `"Langevin"`, `"Anisotropic"` or `"Mixed"`), for the
//! last two `K_an` (J/m^3), `psi` (rad) and `t` (`beta`, their dimensionless
//! combination, informative), and `errors` and `fit` (optional, written by
//! ja-fit, informative). Unknown keys are refused, so that a misspelt
//! parameter is not silently left at its default.
//!
//! Every key but the five parameters is optional: absent, it reads as `None`,
//! and `None` is not written. So a key added to the format is one `Option`
//! field with `#[serde(default, skip_serializing_if = "Option::is_none")]`
//! (`None` in [`ParameterFile::new`]) and its check in the accessor that
//! hands it to the model, and every file written without it reads as before.

use ja_physics::{Anisotropy, Curve, Model, ParamError, RawParams};
use serde::{Deserialize, Serialize};

/// The curve as the file names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CurveName {
    Ising,
    Langevin,
    /// The anisotropic energy average (t = 1).
    Anisotropic,
    /// The anisotropic curve mixed with the Langevin one (t < 1).
    Mixed,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterFile {
    #[serde(rename = "Ms")]
    pub ms: f64,
    pub a: f64,
    pub alpha: f64,
    pub k: f64,
    pub c: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anhysteretic: Option<CurveName>,
    /// Anisotropy energy density, J/m^3 (anisotropic and mixed curves).
    #[serde(rename = "K_an", default, skip_serializing_if = "Option::is_none")]
    pub k_an: Option<f64>,
    /// Easy-axis angle to the field, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub psi: Option<f64>,
    /// Anisotropic fraction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,
    /// `K_an*cos(2 psi)/(mu0*Ms*a)`, informative (the curve is rebuilt from
    /// K_an, psi and t).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub errors: Option<FitErrors>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit: Option<FitRecord>,
}

/// How well the parameters reproduce the measured loops.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitErrors {
    /// What the numbers are.
    pub definition: String,
    pub loops: Vec<LoopError>,
    /// Over all samples of all loops.
    pub overall: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopError {
    /// The loop's name in the data (its split or column).
    #[serde(rename = "loop")]
    pub id: String,
    pub points: usize,
    pub nrms: f64,
}

/// How the parameters were obtained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitRecord {
    /// The measured data.
    pub input: Option<String>,
    /// Ms was given, not fitted.
    pub ms_fixed: bool,
    /// Loop simulations the fit took.
    pub evaluations: usize,
    pub seconds: f64,
}

impl ParameterFile {
    /// Reads a file's text; the message says what is wrong with it (a key
    /// missing, unknown or of the wrong type, a curve that is not known).
    pub fn from_json(json: &str) -> Result<ParameterFile, String> {
        serde_json::from_str(json).map_err(|e| format!("not a parameter file: {e}"))
    }

    /// The file's text: indented, keys in the order of the fields.
    pub fn to_json(&self) -> Result<String, String> {
        serde_json::to_string_pretty(self).map_err(|e| e.to_string())
    }

    /// Just the parameters, with no record of a fit; an anisotropic curve
    /// with its `anisotropy` (whose K_an and psi only matter through beta).
    pub fn new(
        raw: RawParams,
        curve: Option<Curve>,
        anisotropy: Option<Anisotropy>,
    ) -> ParameterFile {
        let name = curve.map(|c| match c {
            Curve::Ising => CurveName::Ising,
            Curve::Langevin => CurveName::Langevin,
            Curve::Anisotropic { t, .. } if t < 1.0 => CurveName::Mixed,
            Curve::Anisotropic { .. } => CurveName::Anisotropic,
        });
        let beta = match curve {
            Some(Curve::Anisotropic { beta, .. }) => Some(beta),
            _ => None,
        };
        ParameterFile {
            ms: raw.ms,
            a: raw.a,
            alpha: raw.alpha,
            k: raw.k,
            c: raw.c,
            anhysteretic: name,
            k_an: anisotropy.map(|x| x.k_an),
            psi: anisotropy.map(|x| x.psi),
            t: anisotropy.map(|x| x.t),
            beta,
            errors: None,
            fit: None,
        }
    }

    /// The anisotropy the file gives: required for the anisotropic and mixed
    /// curves (`t` defaults to 1 for Anisotropic), refused for the others.
    pub fn anisotropy(&self) -> Result<Option<Anisotropy>, String> {
        let given = [self.k_an, self.psi, self.t].iter().any(Option::is_some);
        match self.anhysteretic {
            Some(CurveName::Anisotropic) | Some(CurveName::Mixed) => {
                let need = |x: Option<f64>, key: &str| {
                    x.ok_or_else(|| format!("\"{key}\" is missing (the curve is anisotropic)"))
                };
                let t = match self.anhysteretic {
                    Some(CurveName::Anisotropic) => self.t.unwrap_or(1.0),
                    _ => need(self.t, "t")?,
                };
                Ok(Some(Anisotropy {
                    k_an: need(self.k_an, "K_an")?,
                    psi: need(self.psi, "psi")?,
                    t,
                }))
            }
            _ if given => Err(
                "\"K_an\", \"psi\" and \"t\" belong to the Anisotropic and Mixed \
                               curves only"
                    .into(),
            ),
            _ => Ok(None),
        }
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

    /// The model the file describes, checked; a file without a curve is
    /// checked against `default_curve`.
    pub fn model(&self, default_curve: Curve) -> Result<Model, String> {
        let curve = match (self.anhysteretic, self.anisotropy()?) {
            (None, _) => default_curve,
            (Some(CurveName::Ising), _) => Curve::Ising,
            (Some(CurveName::Langevin), _) => Curve::Langevin,
            (Some(_), Some(anisotropy)) => anisotropy
                .curve(self.ms, self.a)
                .map_err(|e: ParamError| e.to_string())?,
            (Some(_), None) => return Err("the anisotropic curve needs K_an, psi and t".into()),
        };
        Model::new(self.raw(), curve).map_err(|e| e.to_string())
    }
}

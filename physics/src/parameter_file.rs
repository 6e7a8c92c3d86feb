//! The parameter file of an identified actuator: the five parameters and the
//! curve, with how they were obtained. `ja-fit` writes it; the FMU's packager
//! reads it to set the start values. One type for both, so that the file
//! cannot mean one thing to the writer and another to the reader.
//!
//! JSON keys: `Ms`, `a`, `alpha`, `k`, `c` (numbers), `anhysteretic`
//! (optional: `"Ising"` or `"Langevin"`, the names of the FMU's enumeration
//! items), `errors` and `fit` (optional, written by ja-fit, informative).
//! Unknown keys are refused, so that a misspelt parameter is not silently
//! left at its default.

use crate::{Curve, Model, ParamError, RawParams};
use serde::{Deserialize, Serialize};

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
    pub anhysteretic: Option<Curve>,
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
    /// Just the parameters, with no record of a fit.
    pub fn new(raw: RawParams, curve: Option<Curve>) -> ParameterFile {
        ParameterFile {
            ms: raw.ms,
            a: raw.a,
            alpha: raw.alpha,
            k: raw.k,
            c: raw.c,
            anhysteretic: curve,
            errors: None,
            fit: None,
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
    pub fn model(&self, default_curve: Curve) -> Result<Model, ParamError> {
        Model::new(self.raw(), self.anhysteretic.unwrap_or(default_curve))
    }
}

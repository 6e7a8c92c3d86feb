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
//! The dynamic field and the temperature law, with the FMU's names (optional;
//! written by ja-fit when it fitted them): `drive` (`"field"` or `"flux"`:
//! what drove the fit), `sigma` (S/m), `d` (m), `geometry` (`"lamination"` or
//! `"rod"`), `k_exc`, `epsilon` (F/m), `tau` (s), `T_ref` (K) and the
//! temperature coefficients `Ms_T`, `a_T`, `alpha_T`, `k_T`, `c_T`,
//! `sigma_T`, `k_exc_T` (1/K), handed to the model through
//! [`ParameterFile::dynamic`] and [`ParameterFile::temperature_law`].
//!
//! Every key but the five parameters is optional: absent, it reads as `None`,
//! and `None` is not written. So a key added to the format is one `Option`
//! field with `#[serde(default, skip_serializing_if = "Option::is_none")]`
//! (`None` in [`ParameterFile::new`]) and its check in the accessor that
//! hands it to the model, and every file written without it reads as before.

use ja_physics::dynamic::{DynamicParams, EddyGeometry};
use ja_physics::temperature::{TemperatureCoefficients, TemperatureLaw};
use ja_physics::{Anisotropy, Curve, Model, ParamError, RawParams};
use serde::{Deserialize, Serialize};

/// What drove the model in the fit, as the file (and the FMU's `drive`)
/// names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DriveName {
    /// The field H.
    Field,
    /// The flux density B.
    Flux,
}

/// The eddy currents' cross-section, as the file (and the FMU's
/// `geometry`) names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GeometryName {
    Lamination,
    Rod,
}

impl GeometryName {
    pub fn of(g: EddyGeometry) -> GeometryName {
        match g {
            EddyGeometry::Lamination => GeometryName::Lamination,
            EddyGeometry::Rod => GeometryName::Rod,
        }
    }

    pub fn geometry(self) -> EddyGeometry {
        match self {
            GeometryName::Lamination => EddyGeometry::Lamination,
            GeometryName::Rod => EddyGeometry::Rod,
        }
    }
}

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
    /// What drove the model in the fit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive: Option<DriveName>,
    /// Conductivity of the eddy-current field, S/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// Lamination thickness (or rod radius), m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geometry: Option<GeometryName>,
    /// Excess-loss coefficient, A/m per (T/s)^(1/2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_exc: Option<f64>,
    /// Permittivity of the dynamic field's second-order term, F/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epsilon: Option<f64>,
    /// Relaxation time of the linear dynamic field, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau: Option<f64>,
    /// Reference temperature of the parameters, K.
    #[serde(rename = "T_ref", default, skip_serializing_if = "Option::is_none")]
    pub t_ref: Option<f64>,
    /// Temperature coefficients, 1/K: `p(T) = p (1 + p_T (T - T_ref))`.
    #[serde(rename = "Ms_T", default, skip_serializing_if = "Option::is_none")]
    pub ms_t: Option<f64>,
    #[serde(rename = "a_T", default, skip_serializing_if = "Option::is_none")]
    pub a_t: Option<f64>,
    #[serde(rename = "alpha_T", default, skip_serializing_if = "Option::is_none")]
    pub alpha_t: Option<f64>,
    #[serde(rename = "k_T", default, skip_serializing_if = "Option::is_none")]
    pub k_t: Option<f64>,
    #[serde(rename = "c_T", default, skip_serializing_if = "Option::is_none")]
    pub c_t: Option<f64>,
    #[serde(rename = "sigma_T", default, skip_serializing_if = "Option::is_none")]
    pub sigma_t: Option<f64>,
    #[serde(rename = "k_exc_T", default, skip_serializing_if = "Option::is_none")]
    pub k_exc_t: Option<f64>,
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
            drive: None,
            sigma: None,
            d: None,
            geometry: None,
            k_exc: None,
            epsilon: None,
            tau: None,
            t_ref: None,
            ms_t: None,
            a_t: None,
            alpha_t: None,
            k_t: None,
            c_t: None,
            sigma_t: None,
            k_exc_t: None,
            errors: None,
            fit: None,
        }
    }

    /// Sets the dynamic field's keys from `p` (`epsilon` and `tau` only
    /// where the relaxation is present, so that a file without it stays
    /// readable by an FMU without those parameters).
    pub fn set_dynamic(&mut self, p: &DynamicParams) {
        self.sigma = Some(p.sigma);
        self.d = Some(p.d);
        self.geometry = Some(GeometryName::of(p.geometry));
        self.k_exc = Some(p.k_exc);
        let relaxes = p.epsilon != 0.0 || p.tau != 0.0;
        self.epsilon = relaxes.then_some(p.epsilon);
        self.tau = relaxes.then_some(p.tau);
    }

    /// Sets `T_ref` and the coefficients that are not zero.
    pub fn set_temperature_law(&mut self, law: &TemperatureLaw) {
        let c = &law.coefficients;
        let nonzero = |x: f64| (x != 0.0).then_some(x);
        self.t_ref = Some(law.t_ref);
        self.ms_t = nonzero(c.ms);
        self.a_t = nonzero(c.a);
        self.alpha_t = nonzero(c.alpha);
        self.k_t = nonzero(c.k);
        self.c_t = nonzero(c.c);
        self.sigma_t = nonzero(c.sigma);
        self.k_exc_t = nonzero(c.k_exc);
    }

    /// The dynamic field the file gives (any of its keys; the others at the
    /// FMU's defaults), checked; `None` without any.
    pub fn dynamic(&self) -> Result<Option<DynamicParams>, String> {
        let given = [self.sigma, self.d, self.k_exc, self.epsilon, self.tau]
            .iter()
            .any(Option::is_some)
            || self.geometry.is_some();
        if !given {
            return Ok(None);
        }
        let none = DynamicParams::NONE;
        let p = DynamicParams {
            sigma: self.sigma.unwrap_or(none.sigma),
            d: self.d.unwrap_or(none.d),
            geometry: self.geometry.map_or(none.geometry, GeometryName::geometry),
            k_exc: self.k_exc.unwrap_or(none.k_exc),
            epsilon: self.epsilon.unwrap_or(none.epsilon),
            tau: self.tau.unwrap_or(none.tau),
        };
        p.losses().map_err(|e| e.to_string())?;
        Ok(Some(p))
    }

    /// The temperature law the file gives (`T_ref` and any coefficients;
    /// the others 0), checked; `None` without any of its keys.
    pub fn temperature_law(&self) -> Result<Option<TemperatureLaw>, String> {
        let coefficients = [
            self.ms_t,
            self.a_t,
            self.alpha_t,
            self.k_t,
            self.c_t,
            self.sigma_t,
            self.k_exc_t,
        ];
        if self.t_ref.is_none() && coefficients.iter().all(Option::is_none) {
            return Ok(None);
        }
        let v = |x: Option<f64>| x.unwrap_or(0.0);
        let law = TemperatureLaw {
            t_ref: self.t_ref.unwrap_or(TemperatureLaw::NONE.t_ref),
            coefficients: TemperatureCoefficients {
                ms: v(self.ms_t),
                a: v(self.a_t),
                alpha: v(self.alpha_t),
                k: v(self.k_t),
                c: v(self.c_t),
                sigma: v(self.sigma_t),
                k_exc: v(self.k_exc_t),
            },
        };
        law.check().map_err(|e| e.to_string())?;
        Ok(Some(law))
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

//! The parameters of an instance, checked as a whole: the material (Ms, a,
//! alpha, k, c) with its anhysteretic curve, the compensator's field limit
//! `v_max`, series mode, what drives the actuator, the dynamic field's
//! parameters, the temperature law, and the integration tolerance with the
//! importer's.
//! A change is made on [`ParameterValues`] and becomes the parameters only if
//! all of them are valid together ([`Parameters::with`]), so that parameters
//! that depend on each other (alpha, Ms, a) can change in one call.
//!
//! Its section of the serialized state ([`super::state_format`]):
//!
//! | field | encoding |
//! |---|---|
//! | Ms, a, alpha, k, c and the curve | model |
//! | anhysteretic, K_an, psi, t | u8 (1, 2, 3), f64, f64, f64 |
//! | v_max, series, the parameter tolerance | f64, bool, f64 |
//! | the importer's tolerance | optional f64 |
//! | drive | u8 (1 field, 2 flux) |
//! | sigma, d, geometry, k_exc, epsilon, tau | f64, f64, u8 (1 lamination, 2 rod), f64, f64, f64 |
//! | T_ref and the temperature coefficients of Ms, a, alpha, k, c, sigma, k_exc | f64 each |

use super::codec::{Reader, Section, Writer};
use super::interface::{
    items, start, BooleanParameter, Enumeration, EnumerationParameter, RealParameter,
};
use ja_physics::dynamic::{DynamicParams, EddyGeometry, Losses};
use ja_physics::temperature::{TemperatureCoefficients, TemperatureLaw};
use ja_physics::{
    check_field_limit, check_tolerance, clamp_tolerance, Anisotropy, Curve, Model, RawParams,
};

#[derive(Debug, Clone)]
pub struct Parameters {
    /// The material and the curve; the curve follows from `curve_choice`
    /// and, for the anisotropic one, `anisotropy` with Ms and a.
    model: Model,
    /// The parameter `anhysteretic`.
    curve_choice: CurveChoice,
    /// The parameters K_an, psi and t, kept as given: the anisotropic curve
    /// holds only their combination beta.
    anisotropy: Anisotropy,
    v_max: f64,
    series: bool,
    /// The parameter `tolerance`: the integrator's tolerance unless the
    /// importer asks for a tighter one.
    tolerance: f64,
    /// The importer's tolerance from the setup, clamped into the integrator's
    /// range; it can only tighten the integration.
    importer_tolerance: Option<f64>,
    drive: Drive,
    dynamic: DynamicParams,
    /// The dynamic field's coefficients of `dynamic`, checked.
    losses: Losses,
    law: TemperatureLaw,
}

/// The values of the parameters that variables set, before they are checked
/// together: a change to [`Parameters`] in the making.
#[derive(Debug, Clone, Copy)]
pub struct ParameterValues {
    raw: RawParams,
    curve_choice: CurveChoice,
    anisotropy: Anisotropy,
    v_max: f64,
    series: bool,
    tolerance: f64,
    drive: Drive,
    dynamic: DynamicParams,
    law: TemperatureLaw,
}

/// The items of the parameter `drive`: what drives the actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    /// The field: the input H, or in series the compensator's command.
    Field,
    /// The flux density: the input B.
    Flux,
}

impl Drive {
    pub fn of_item(item: i32) -> Option<Drive> {
        match item {
            items::DRIVE_FIELD => Some(Drive::Field),
            items::DRIVE_FLUX => Some(Drive::Flux),
            _ => None,
        }
    }

    pub fn item(self) -> i32 {
        match self {
            Drive::Field => items::DRIVE_FIELD,
            Drive::Flux => items::DRIVE_FLUX,
        }
    }
}

fn geometry_of_item(item: i32) -> Option<EddyGeometry> {
    match item {
        items::EDDYGEOMETRY_LAMINATION => Some(EddyGeometry::Lamination),
        items::EDDYGEOMETRY_ROD => Some(EddyGeometry::Rod),
        _ => None,
    }
}

fn geometry_item(g: EddyGeometry) -> i32 {
    match g {
        EddyGeometry::Lamination => items::EDDYGEOMETRY_LAMINATION,
        EddyGeometry::Rod => items::EDDYGEOMETRY_ROD,
    }
}

/// The items of the parameter `anhysteretic`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveChoice {
    Ising,
    Langevin,
    /// The anisotropic curve, mixed with Langevin's by 1 - t.
    Anisotropic,
}

/// What the setup says of the importer's tolerance.
#[derive(Debug, Clone, PartialEq)]
pub enum ToleranceNote {
    /// Below what double precision resolves: clamped (a warning).
    Clamped(String),
    /// Looser than the parameter, which applies (an event).
    Looser(String),
}

impl CurveChoice {
    pub fn of_item(item: i32) -> Option<CurveChoice> {
        match item {
            items::ANHYSTERETIC_ISING => Some(CurveChoice::Ising),
            items::ANHYSTERETIC_LANGEVIN => Some(CurveChoice::Langevin),
            items::ANHYSTERETIC_ANISOTROPIC => Some(CurveChoice::Anisotropic),
            _ => None,
        }
    }

    pub fn item(self) -> i32 {
        match self {
            CurveChoice::Ising => items::ANHYSTERETIC_ISING,
            CurveChoice::Langevin => items::ANHYSTERETIC_LANGEVIN,
            CurveChoice::Anisotropic => items::ANHYSTERETIC_ANISOTROPIC,
        }
    }
}

/// The model of the raw parameters with the chosen curve, checked. The
/// anisotropy is checked whatever the curve (its values are parameters of
/// the FMU), and it shapes the curve for Ms and a.
fn model_of(raw: RawParams, choice: CurveChoice, anisotropy: Anisotropy) -> Result<Model, String> {
    let anisotropic = anisotropy.curve(raw.ms, raw.a).map_err(|e| e.to_string())?;
    let curve = match choice {
        CurveChoice::Ising => Curve::Ising,
        CurveChoice::Langevin => Curve::Langevin,
        CurveChoice::Anisotropic => anisotropic,
    };
    Model::new(raw, curve).map_err(|e| e.to_string())
}

/// Checks a model as its constructor would (`what` names it in the message):
/// a deserialized one bypassed the constructor.
pub(super) fn check_model(model: &Model, what: &str) -> Result<(), String> {
    Model::new(model.params.raw(), model.curve)
        .map(|_| ())
        .map_err(|e| format!("{what}: {e}"))
}

/// Whether a stored tolerance is one the constructors and the setup could
/// have stored: they clamp every tolerance into the integrator's range.
pub(super) fn tolerance_in_range(tolerance: f64) -> bool {
    clamp_tolerance(tolerance) == tolerance
}

impl Parameters {
    /// The start values of the model description.
    pub(super) fn start() -> Result<Parameters, String> {
        let curve_choice = CurveChoice::of_item(start::ANHYSTERETIC).ok_or_else(|| {
            format!(
                "start value of anhysteretic {} is no item",
                start::ANHYSTERETIC
            )
        })?;
        let values = ParameterValues {
            raw: RawParams {
                ms: start::MS,
                a: start::A,
                alpha: start::ALPHA,
                k: start::K,
                c: start::C,
            },
            curve_choice,
            anisotropy: Anisotropy {
                k_an: start::K_AN,
                psi: start::PSI,
                t: start::T_PARAMETER,
            },
            v_max: start::V_MAX,
            series: start::SERIES,
            tolerance: start::TOLERANCE,
            drive: Drive::of_item(start::DRIVE)
                .ok_or_else(|| format!("start value of drive {} is no item", start::DRIVE))?,
            dynamic: DynamicParams {
                sigma: start::SIGMA,
                d: start::D,
                geometry: geometry_of_item(start::GEOMETRY).ok_or_else(|| {
                    format!("start value of geometry {} is no item", start::GEOMETRY)
                })?,
                k_exc: start::K_EXC,
                epsilon: start::EPSILON,
                tau: start::TAU,
            },
            law: TemperatureLaw {
                t_ref: start::T_REF,
                coefficients: TemperatureCoefficients {
                    ms: start::MS_T,
                    a: start::A_T,
                    alpha: start::ALPHA_T,
                    k: start::K_T,
                    c: start::C_T,
                    sigma: start::SIGMA_T,
                    k_exc: start::K_EXC_T,
                },
            },
        };
        Parameters::checked(values, None).map_err(|e| format!("start values: {e}"))
    }

    /// The parameters of `values` and the importer's tolerance, if they are
    /// valid together.
    fn checked(
        values: ParameterValues,
        importer_tolerance: Option<f64>,
    ) -> Result<Parameters, String> {
        let model = model_of(values.raw, values.curve_choice, values.anisotropy)?;
        check_field_limit(values.v_max).map_err(|e| e.to_string())?;
        check_tolerance(values.tolerance).map_err(|e| e.to_string())?;
        let losses = values.dynamic.losses().map_err(|e| e.to_string())?;
        values.law.check().map_err(|e| e.to_string())?;
        if values.drive == Drive::Field && !losses.can_be_driven_by_field() {
            return Err(
                "a relaxing eddy field (tau > 0) without epsilon or k_exc cannot be driven by \
                 the field: set epsilon > 0 or k_exc > 0, or drive = flux"
                    .into(),
            );
        }
        if values.series && values.drive == Drive::Flux {
            return Err(
                "series = true drives the actuator by the compensator's field: it needs drive = field"
                    .into(),
            );
        }
        Ok(Parameters {
            model,
            curve_choice: values.curve_choice,
            anisotropy: values.anisotropy,
            v_max: values.v_max,
            series: values.series,
            tolerance: values.tolerance,
            importer_tolerance,
            drive: values.drive,
            dynamic: values.dynamic,
            losses,
            law: values.law,
        })
    }

    /// These parameters' values, to change.
    pub(super) fn values(&self) -> ParameterValues {
        ParameterValues {
            raw: self.model.params.raw(),
            curve_choice: self.curve_choice,
            anisotropy: self.anisotropy,
            v_max: self.v_max,
            series: self.series,
            tolerance: self.tolerance,
            drive: self.drive,
            dynamic: self.dynamic,
            law: self.law,
        }
    }

    /// The parameters of `values`, checked as a whole; the importer's
    /// tolerance carries over.
    pub(super) fn with(&self, values: ParameterValues) -> Result<Parameters, String> {
        Parameters::checked(values, self.importer_tolerance)
    }

    /// Takes the importer's tolerance from the experiment's setup (`None`:
    /// it gave none) and says what the host should hear of it. Nothing
    /// changes when it is refused.
    pub(super) fn set_importer_tolerance(
        &mut self,
        tolerance: Option<f64>,
    ) -> Result<Option<ToleranceNote>, String> {
        let Some(tol) = tolerance else {
            self.importer_tolerance = None;
            return Ok(None);
        };
        if !(tol.is_finite() && tol > 0.0) {
            return Err(format!("tolerance = {tol}: must be finite and > 0"));
        }
        // Only a tighter tolerance than the parameter's changes anything; one
        // below what double precision can resolve is clamped.
        let clamped = clamp_tolerance(tol);
        self.importer_tolerance = Some(clamped);
        Ok(if clamped > tol {
            Some(ToleranceNote::Clamped(format!(
                "tolerance {tol:e} is below the integrator's range; using {clamped:e}"
            )))
        } else if clamped > self.tolerance {
            Some(ToleranceNote::Looser(format!(
                "tolerance {tol:e} is looser than the FMU's parameter tolerance = {:e}, which \
                 applies (set the parameter to integrate more loosely)",
                self.tolerance
            )))
        } else {
            None
        })
    }

    pub(super) fn drive(&self) -> Drive {
        self.drive
    }

    /// The parameters depend on the temperature.
    #[inline(always)]
    pub(super) fn thermal(&self) -> bool {
        !self.law.coefficients.is_zero()
    }

    /// The model and the dynamic field at the temperature `t` (K): the
    /// parameters themselves where none has a temperature coefficient.
    pub(super) fn at_temperature(&self, t: f64) -> Result<(Model, Losses), String> {
        if !self.thermal() {
            return Ok((self.model, self.losses));
        }
        let at = |e: String| format!("at T = {t} K: {e}");
        TemperatureLaw::check_temperature(t).map_err(|e| at(e.to_string()))?;
        let raw = self.law.params_at(self.model.params.raw(), t);
        let model = model_of(raw, self.curve_choice, self.anisotropy).map_err(at)?;
        let losses = self
            .law
            .dynamic_at(self.dynamic, t)
            .losses()
            .map_err(|e| at(e.to_string()))?;
        Ok((model, losses))
    }

    /// The actuator is driven by the compensator's command (else by H).
    #[inline(always)]
    pub(super) fn series(&self) -> bool {
        self.series
    }

    pub(super) fn v_max(&self) -> f64 {
        self.v_max
    }

    /// The tolerance the operators integrate with: the parameter, or the
    /// importer's when that is tighter. Importers pass their own solvers'
    /// defaults (1e-4 is common); those must not loosen an exact model.
    pub(super) fn integration_tolerance(&self) -> f64 {
        match self.importer_tolerance {
            Some(t) => t.min(self.tolerance),
            None => self.tolerance,
        }
    }

    pub(super) fn real(&self, p: RealParameter) -> f64 {
        let m = &self.model.params;
        match p {
            RealParameter::Ms => m.ms(),
            RealParameter::A => m.a(),
            RealParameter::Alpha => m.alpha(),
            RealParameter::K => m.k(),
            RealParameter::C => m.c(),
            RealParameter::VMax => self.v_max,
            RealParameter::Tolerance => self.tolerance,
            RealParameter::KAn => self.anisotropy.k_an,
            RealParameter::Psi => self.anisotropy.psi,
            RealParameter::T => self.anisotropy.t,
            RealParameter::Sigma => self.dynamic.sigma,
            RealParameter::D => self.dynamic.d,
            RealParameter::KExc => self.dynamic.k_exc,
            RealParameter::TRef => self.law.t_ref,
            RealParameter::MsT => self.law.coefficients.ms,
            RealParameter::AT => self.law.coefficients.a,
            RealParameter::AlphaT => self.law.coefficients.alpha,
            RealParameter::KT => self.law.coefficients.k,
            RealParameter::CT => self.law.coefficients.c,
            RealParameter::SigmaT => self.law.coefficients.sigma,
            RealParameter::KExcT => self.law.coefficients.k_exc,
            RealParameter::Epsilon => self.dynamic.epsilon,
            RealParameter::Tau => self.dynamic.tau,
        }
    }

    pub(super) fn enumeration(&self, p: EnumerationParameter) -> i32 {
        match p {
            EnumerationParameter::Anhysteretic => self.curve_choice.item(),
            EnumerationParameter::Drive => self.drive.item(),
            EnumerationParameter::Geometry => geometry_item(self.dynamic.geometry),
        }
    }

    pub(super) fn boolean(&self, p: BooleanParameter) -> bool {
        match p {
            BooleanParameter::Series => self.series,
        }
    }
}

impl ParameterValues {
    pub(super) fn set_real(&mut self, p: RealParameter, x: f64) {
        match p {
            RealParameter::Ms => self.raw.ms = x,
            RealParameter::A => self.raw.a = x,
            RealParameter::Alpha => self.raw.alpha = x,
            RealParameter::K => self.raw.k = x,
            RealParameter::C => self.raw.c = x,
            RealParameter::VMax => self.v_max = x,
            RealParameter::Tolerance => self.tolerance = x,
            RealParameter::KAn => self.anisotropy.k_an = x,
            RealParameter::Psi => self.anisotropy.psi = x,
            RealParameter::T => self.anisotropy.t = x,
            RealParameter::Sigma => self.dynamic.sigma = x,
            RealParameter::D => self.dynamic.d = x,
            RealParameter::KExc => self.dynamic.k_exc = x,
            RealParameter::TRef => self.law.t_ref = x,
            RealParameter::MsT => self.law.coefficients.ms = x,
            RealParameter::AT => self.law.coefficients.a = x,
            RealParameter::AlphaT => self.law.coefficients.alpha = x,
            RealParameter::KT => self.law.coefficients.k = x,
            RealParameter::CT => self.law.coefficients.c = x,
            RealParameter::SigmaT => self.law.coefficients.sigma = x,
            RealParameter::KExcT => self.law.coefficients.k_exc = x,
            RealParameter::Epsilon => self.dynamic.epsilon = x,
            RealParameter::Tau => self.dynamic.tau = x,
        }
    }

    /// Refuses a value that is none of the enumeration's items.
    pub(super) fn set_enumeration(
        &mut self,
        p: EnumerationParameter,
        x: i64,
    ) -> Result<(), String> {
        match p {
            EnumerationParameter::Anhysteretic => {
                self.curve_choice = i32::try_from(x)
                    .ok()
                    .and_then(CurveChoice::of_item)
                    .ok_or_else(|| {
                        format!(
                            "{} = {x}: must be {} (Ising), {} (Langevin) or {} (Anisotropic)",
                            Enumeration::Parameter(p).name(),
                            items::ANHYSTERETIC_ISING,
                            items::ANHYSTERETIC_LANGEVIN,
                            items::ANHYSTERETIC_ANISOTROPIC
                        )
                    })?;
            }
            EnumerationParameter::Drive => {
                self.drive = i32::try_from(x)
                    .ok()
                    .and_then(Drive::of_item)
                    .ok_or_else(|| {
                        format!(
                            "{} = {x}: must be {} (field) or {} (flux)",
                            Enumeration::Parameter(p).name(),
                            items::DRIVE_FIELD,
                            items::DRIVE_FLUX
                        )
                    })?;
            }
            EnumerationParameter::Geometry => {
                self.dynamic.geometry = i32::try_from(x)
                    .ok()
                    .and_then(geometry_of_item)
                    .ok_or_else(|| {
                        format!(
                            "{} = {x}: must be {} (lamination) or {} (rod)",
                            Enumeration::Parameter(p).name(),
                            items::EDDYGEOMETRY_LAMINATION,
                            items::EDDYGEOMETRY_ROD
                        )
                    })?;
            }
        }
        Ok(())
    }

    pub(super) fn set_boolean(&mut self, p: BooleanParameter, x: bool) {
        match p {
            BooleanParameter::Series => self.series = x,
        }
    }

    pub(super) fn curve_choice(&self) -> CurveChoice {
        self.curve_choice
    }
}

impl Section for Parameters {
    fn write(&self, w: &mut Writer) {
        w.model(&self.model);
        w.u8(self.curve_choice.item() as u8);
        for x in [self.anisotropy.k_an, self.anisotropy.psi, self.anisotropy.t] {
            w.f64(x);
        }
        w.f64(self.v_max);
        w.bool(self.series);
        w.f64(self.tolerance);
        w.optional_f64(self.importer_tolerance);
        w.u8(self.drive.item() as u8);
        w.f64(self.dynamic.sigma);
        w.f64(self.dynamic.d);
        w.u8(geometry_item(self.dynamic.geometry) as u8);
        w.f64(self.dynamic.k_exc);
        w.f64(self.dynamic.epsilon);
        w.f64(self.dynamic.tau);
        w.f64(self.law.t_ref);
        for (_, x) in self.law.coefficients.named() {
            w.f64(x);
        }
    }

    fn read(r: &mut Reader) -> Result<Parameters, String> {
        let model = r.model("the parameters")?;
        let item = r.u8("anhysteretic")?;
        let curve_choice = CurveChoice::of_item(i32::from(item))
            .ok_or_else(|| format!("anhysteretic {item} is no item (1, 2, 3)"))?;
        let anisotropy = Anisotropy {
            k_an: r.f64("K_an")?,
            psi: r.f64("psi")?,
            t: r.f64("t")?,
        };
        let v_max = r.f64("v_max")?;
        let series = r.bool("series")?;
        let tolerance = r.f64("the tolerance")?;
        let importer_tolerance = r.optional_f64("the importer's tolerance")?;
        let item = r.u8("drive")?;
        let drive = Drive::of_item(i32::from(item))
            .ok_or_else(|| format!("drive {item} is no item (1 field, 2 flux)"))?;
        let sigma = r.f64("sigma")?;
        let d = r.f64("d")?;
        let item = r.u8("geometry")?;
        let geometry = geometry_of_item(i32::from(item))
            .ok_or_else(|| format!("geometry {item} is no item (1 lamination, 2 rod)"))?;
        let k_exc = r.f64("k_exc")?;
        let epsilon = r.f64("epsilon")?;
        let tau = r.f64("tau")?;
        let dynamic = DynamicParams {
            sigma,
            d,
            geometry,
            k_exc,
            epsilon,
            tau,
        };
        let t_ref = r.f64("T_ref")?;
        let mut c = [0.0; 7];
        for x in &mut c {
            *x = r.f64("a temperature coefficient")?;
        }
        let law = TemperatureLaw {
            t_ref,
            coefficients: TemperatureCoefficients {
                ms: c[0],
                a: c[1],
                alpha: c[2],
                k: c[3],
                c: c[4],
                sigma: c[5],
                k_exc: c[6],
            },
        };
        // Checked in validate, as the other values are.
        let losses = dynamic.losses().unwrap_or(Losses::NONE);
        Ok(Parameters {
            model,
            curve_choice,
            anisotropy,
            v_max,
            series,
            tolerance,
            importer_tolerance,
            drive,
            dynamic,
            losses,
            law,
        })
    }

    fn validate(&self) -> Result<(), String> {
        check_model(&self.model, "parameters")?;
        let expected = model_of(self.model.params.raw(), self.curve_choice, self.anisotropy)
            .map_err(|e| format!("parameters: {e}"))?;
        if expected != self.model {
            return Err(
                "the curve does not follow from anhysteretic, K_an, psi, t, Ms and a".into(),
            );
        }
        check_field_limit(self.v_max).map_err(|e| e.to_string())?;
        check_tolerance(self.tolerance).map_err(|e| e.to_string())?;
        if !self.importer_tolerance.is_none_or(tolerance_in_range) {
            return Err("a tolerance is out of range".into());
        }
        let losses = self.dynamic.losses().map_err(|e| e.to_string())?;
        if losses != self.losses {
            return Err("the dynamic field does not follow from its parameters".into());
        }
        self.law.check().map_err(|e| e.to_string())?;
        if self.series && self.drive == Drive::Flux {
            return Err("series with drive = flux".into());
        }
        Ok(())
    }
}

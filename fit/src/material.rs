//! A fitted material as the FMU sees it: the five parameters at the
//! reference temperature, the curve (with its anisotropy), the dynamic
//! field's parameters, and the temperature law. [`Material::at`] computes
//! the model and the dynamic field at a temperature exactly as the FMU does
//! (`physics::temperature`: `p(T) = p (1 + p_T (T - T_ref))`, the curve
//! rebuilt from K_an, psi and t for Ms(T) and a(T), the dynamic field's
//! coefficients from sigma, epsilon and d), so that what is fitted is what
//! the packaged FMU computes.

use ja_physics::dynamic::{DynamicParams, EddyGeometry, Losses};
use ja_physics::temperature::TemperatureLaw;
use ja_physics::{Anisotropy, Curve, Model, RawParams};

/// Which quantity drives the model in a fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    /// The field H: the model predicts M (the FMU's `drive` = field).
    Field,
    /// The flux density B: the model predicts H (`drive` = flux).
    Flux,
}

impl Drive {
    pub fn name(self) -> &'static str {
        match self {
            Drive::Field => "field",
            Drive::Flux => "flux",
        }
    }
}

/// The curve as the FMU takes it: its kind, and for the anisotropic one
/// the physical anisotropy (K_an, psi, t), which shapes the curve with Ms and a.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CurveSpec {
    Ising,
    Langevin,
    Anisotropic(Anisotropy),
}

impl CurveSpec {
    /// The curve at saturation `ms` and shape `a`.
    pub fn curve(&self, ms: f64, a: f64) -> Result<Curve, String> {
        match self {
            CurveSpec::Ising => Ok(Curve::Ising),
            CurveSpec::Langevin => Ok(Curve::Langevin),
            CurveSpec::Anisotropic(x) => x.curve(ms, a).map_err(|e| e.to_string()),
        }
    }

    /// The spec of a curve at `ms`, `a`: the anisotropy on an axis (psi = 0
    /// for beta >= 0, pi/2 below), `K_an = |beta| mu0 Ms a`.
    pub fn of(curve: Curve, ms: f64, a: f64) -> CurveSpec {
        match curve {
            Curve::Ising => CurveSpec::Ising,
            Curve::Langevin => CurveSpec::Langevin,
            Curve::Anisotropic { .. } => match crate::report::anisotropy_of(curve, ms, a) {
                Some(x) => CurveSpec::Anisotropic(x),
                None => CurveSpec::Langevin,
            },
        }
    }
}

/// A material: every parameter the FMU takes from a fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// The five parameters at `law.t_ref`.
    pub params: RawParams,
    pub curve: CurveSpec,
    /// The dynamic field (conductivity, size, geometry, excess, epsilon, tau).
    pub dynamic: DynamicParams,
    pub law: TemperatureLaw,
}

impl Material {
    /// A static material without temperature dependence.
    pub fn stat(params: RawParams, curve: CurveSpec) -> Material {
        Material {
            params,
            curve,
            dynamic: DynamicParams::NONE,
            law: TemperatureLaw::NONE,
        }
    }

    /// The model and the dynamic field at the temperature `t` (K; `None`:
    /// at the reference), as the FMU computes them.
    pub fn at(&self, t: Option<f64>) -> Result<(Model, Losses), String> {
        let (raw, dynamic) = match t {
            Some(t) if !self.law.coefficients.is_zero() => {
                TemperatureLaw::check_temperature(t).map_err(|e| e.to_string())?;
                (
                    self.law.params_at(self.params, t),
                    self.law.dynamic_at(self.dynamic, t),
                )
            }
            _ => (self.params, self.dynamic),
        };
        let curve = self.curve.curve(raw.ms, raw.a)?;
        let model = Model::new(raw, curve).map_err(|e| e.to_string())?;
        let losses = dynamic.losses().map_err(|e| e.to_string())?;
        Ok((model, losses))
    }

    /// The conductivity and permittivity that give the coefficients `k_e`
    /// and `k_2` with this material's size and geometry.
    pub fn set_coefficients(&mut self, k_e: f64, k_x: f64, k_2: f64, tau: f64) {
        let unit = self.dynamic.geometry.coefficient(1.0, self.dynamic.d);
        self.dynamic.sigma = k_e / unit;
        self.dynamic.epsilon = k_2 / unit;
        self.dynamic.k_exc = k_x;
        self.dynamic.tau = tau;
    }

    /// Whether the dynamic field is present.
    pub fn is_dynamic(&self) -> bool {
        let d = &self.dynamic;
        d.sigma != 0.0 || d.k_exc != 0.0 || d.epsilon != 0.0
    }
}

/// The default size of the eddy currents' cross-section, m: the FMU's.
pub const DEFAULT_EDDY_SIZE: f64 = 1e-3;

/// The default geometry: laminations.
pub const DEFAULT_GEOMETRY: EddyGeometry = EddyGeometry::Lamination;

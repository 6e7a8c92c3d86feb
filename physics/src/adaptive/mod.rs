//! Adaptive compensation: the compensator estimates the parameters of the
//! actuator it drives from the actuator's measured magnetization, and
//! compensates with the estimates (docs/adaptive.md).
//!
//! From the ground up:
//! * [`parameters`]: which parameters are estimated, and the coordinates
//!   the estimator moves them in.
//! * [`gradient`]: `F` with its partial derivatives in M and in the
//!   parameters.
//! * [`sensitivity`]: the sensitivities `dM/dp` along a monotone stretch
//!   of the field path, integrated with M at the model's tolerance.
//! * [`symmetric`]: small symmetric matrices (solve, eigen-decomposition).
//! * [`settings`]: the adaptation's settings, validated.
//! * [`estimator`]: the recursive estimator.
//! * [`compensator`]: the adaptive compensator ([`Adaptive`]) and its
//!   memory as plain data.

pub mod compensator;
pub mod estimator;
pub mod gradient;
pub mod parameters;
pub mod sensitivity;
pub mod settings;
pub mod symmetric;

pub use compensator::{Adaptive, AdaptiveEval, AdaptiveMemory};
pub use estimator::{Estimator, EstimatorMemory, Update, MEASUREMENT_LIMIT};
pub use parameters::{Estimated, ParameterSet, PARAMETER_COUNT};
pub use sensitivity::PathSensitivity;
pub use settings::{AdaptSettings, SettingError};

use crate::integrator::PathError;
use crate::params::ParamError;
use std::fmt;

/// Why the adaptive compensator refused a call; nothing of it changed.
#[derive(Debug, Clone, PartialEq)]
pub enum AdaptError {
    /// A setting outside its range.
    Setting(SettingError),
    /// New settings under which the present estimates are not valid.
    Settings(String),
    /// A parameter of the compensator outside its range.
    Parameter(ParamError),
    /// Adaptation on a curve without a closed-form second derivative.
    Curve(&'static str),
    /// The measurement is NaN or infinite.
    NonFinite(f64),
    /// The measurement's magnitude exceeds `limit` (A/m).
    BeyondSaturation { measurement: f64, limit: f64 },
    /// The measurement differs from the prediction by `residual` (A/m),
    /// more than `limit` times its predicted standard deviation `spread`.
    Outlier {
        residual: f64,
        spread: f64,
        limit: f64,
    },
    /// The time since the last measurement is not finite and > 0.
    TimeStep(f64),
    /// The compensator's move or the sensitivities' integration failed.
    Path(PathError),
}

impl fmt::Display for AdaptError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AdaptError::Setting(e) => e.fmt(f),
            AdaptError::Settings(e) => f.write_str(e),
            AdaptError::Parameter(e) => e.fmt(f),
            AdaptError::Curve(name) => write!(
                f,
                "adaptation needs the Ising or Langevin curve (the {name} curve has no \
                 closed-form second derivative for the sensitivities)"
            ),
            AdaptError::NonFinite(x) => {
                write!(f, "M_meas = {x} is not finite; the measurement is refused")
            }
            AdaptError::BeyondSaturation { measurement, limit } => write!(
                f,
                "M_meas = {measurement:e} A/m lies beyond {MEASUREMENT_LIMIT}*Ms_est = \
                 {limit:e} A/m; the measurement is refused"
            ),
            AdaptError::Outlier {
                residual,
                spread,
                limit,
            } => write!(
                f,
                "M_meas differs from the prediction by {residual:.3e} A/m, {:.1} times its \
                 predicted standard deviation {spread:.3e} A/m (at most {limit}); the \
                 measurement is refused",
                residual.abs() / spread
            ),
            AdaptError::TimeStep(dt) => write!(
                f,
                "the time since the last measurement, {dt}, must be finite and > 0"
            ),
            AdaptError::Path(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for AdaptError {}

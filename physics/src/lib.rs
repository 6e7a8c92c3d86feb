//! The hysteresis model: pure, safe Rust with no knowledge of FMI.
//!
//! * [`anhysteretic`]: the Ising, Langevin and anisotropic curves.
//! * [`anisotropic`]: the anisotropic energy average and its quadrature;
//!   [`anisotropy`]: its physical parameters K_an, psi, t.
//! * [`gauss`]: the Gauss-Legendre and Gauss-Laguerre rules it uses.
//! * [`params`]: the five parameters, validated.
//! * [`susceptibility`]: `F(H, M; delta)` of MODEL.md, with the pole rule.
//! * [`integrator`]: the adaptive path integrator with switch location;
//!   [`exponential`]: its exponential Rosenbrock step.
//! * [`forward`] / [`inverse`]: the actuator `N` and the compensator `N^-1`.
//! * [`roots`]: the bracketed root finder both of them use.
//! * [`memory`]: the operators' memory as plain data, to store and restore.
//! * [`sampling`]: sampled input paths.

pub mod anhysteretic;
pub mod anisotropic;
pub mod anisotropy;
pub mod curve_series;
pub mod exponential;
pub mod forward;
pub mod gauss;
pub mod integrator;
pub mod inverse;
pub mod memory;
pub mod params;
pub mod roots;
pub mod sampling;
pub mod series;
pub mod susceptibility;

pub use anhysteretic::{Curve, CurveFraction};
pub use anisotropy::{Anisotropy, MU0};
pub use forward::{Forward, ForwardEval};
pub use integrator::PathError;
pub use inverse::{check_field_limit, Inverse, InverseEval};
pub use memory::{ForwardMemory, InverseMemory, MemoryError, PathMemory};
pub use params::{ParamError, ParamName, Params, RawParams, PAPER};
pub use susceptibility::{Direction, Model, Susceptibility, SusceptibilityFraction, POLE_FLOOR};

/// Default relative tolerance (of Ms) of the path integrator: keeps the error on
/// the paper's loops below 1e-7*Ms (measured by the tests against an independent
/// reference).
pub const DEFAULT_TOLERANCE: f64 = 1e-8;

/// Tolerances outside this range are clamped into it: tighter than 1e-14 is
/// below double rounding; looser than 1e-3 is no longer a hysteresis model.
pub const TOLERANCE_RANGE: (f64, f64) = (1e-14, 1e-3);

/// Default compensator field limit `v_max`, A/m.
pub const DEFAULT_FIELD_LIMIT: f64 = 1e6;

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

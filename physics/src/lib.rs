//! The hysteresis model: pure, safe Rust with no knowledge of FMI. The model
//! and its semantics are specified in docs/model.md.
//!
//! From the ground up:
//! * [`roots`], [`gauss`], [`polynomial`]: a bracketed root finder, the
//!   Gauss-Legendre and Gauss-Laguerre rules, and the polynomials of the
//!   series steps.
//! * [`direction`]: the direction of motion along a path.
//! * [`integrator`]: the adaptive path integrator for a scalar ODE along a
//!   monotone path, with dense output, switch location and the move to a
//!   level; it knows nothing of a particular model.
//! * [`curve_point`], [`anisotropic`], [`anhysteretic`]: the Ising,
//!   Langevin and anisotropic curves; [`anisotropy`]: the anisotropic
//!   curve's physical parameters K_an, psi, t.
//! * [`params`]: the five parameters and the integrator's tolerance,
//!   validated.
//! * [`susceptibility`]: `F(H, M; delta)` with the pole rule.
//! * [`series`]: the Taylor series step of the field path on the Ising and
//!   Langevin curves.
//! * [`field`]: the field path `dM/dH = F` as the integrator's system.
//! * [`forward`] / [`inverse`]: the actuator `N` and the compensator `N^-1`;
//!   [`memory`]: their memory as plain data, to store and restore.
//! * [`adaptive`]: the compensator that estimates its parameters from the
//!   actuator's measured magnetization.
//! * [`dynamic`]: the dynamic field of eddy-current and excess losses on
//!   top of the static model, and the operators with it.
//! * [`temperature`]: the parameters at a temperature.
//! * [`sampling`]: sampled input paths.

pub mod adaptive;
pub mod anhysteretic;
pub mod anisotropic;
pub mod anisotropy;
pub mod curve_point;
pub mod direction;
pub mod dynamic;
pub mod field;
pub mod forward;
pub mod gauss;
pub mod integrator;
pub mod inverse;
pub mod memory;
pub mod params;
pub mod polynomial;
pub mod roots;
pub mod sampling;
pub mod series;
pub mod susceptibility;
pub mod temperature;

pub use anhysteretic::{Curve, CurveFraction};
pub use anisotropy::{Anisotropy, MU0};
pub use direction::Direction;
pub use forward::{Forward, ForwardEval};
pub use integrator::PathError;
pub use inverse::{
    check_field_limit, FluxDriven, Inverse, InverseEval, LevelOperator, DEFAULT_FIELD_LIMIT,
};
pub use memory::{ForwardMemory, InverseMemory, MemoryError, PathMemory};
pub use params::{
    check_tolerance, clamp_tolerance, ParamError, ParamName, Params, RawParams, DEFAULT_TOLERANCE,
    PAPER, TOLERANCE_RANGE,
};
pub use susceptibility::{Model, Susceptibility, SusceptibilityFraction, POLE_FLOOR};

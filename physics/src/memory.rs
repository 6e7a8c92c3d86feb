//! The memory of the operators as plain data: everything a [`Forward`] or
//! [`Inverse`] carries from one evaluation to the next, with public fields, so
//! that a caller can store it in a format of its own (the FMU's states) and
//! rebuild the operator from it. Rebuilding checks what the constructors
//! would have guaranteed.
//!
//! [`Forward`]: crate::Forward
//! [`Inverse`]: crate::Inverse

pub(crate) use crate::integrator::memory::check_finite;
pub use crate::integrator::{MemoryError, PathMemory};

use crate::direction::Direction;
use crate::params::clamp_tolerance;
use crate::susceptibility::Model;

/// The state of the actuator `N`: the committed (H, M) and how it got there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardMemory {
    pub model: Model,
    pub tolerance: f64,
    pub h: f64,
    pub m: f64,
    pub dir: Direction,
    pub path: Option<PathMemory>,
}

/// The state of the compensator `N^-1`: the committed (v, M), its limit and
/// how it got there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseMemory {
    pub model: Model,
    pub tolerance: f64,
    pub v_max: f64,
    pub v: f64,
    pub m: f64,
    pub dir: Direction,
    pub saturated: bool,
    pub path: Option<PathMemory>,
}

/// A stored tolerance: one the integrator would have taken as it is.
pub(crate) fn stored_tolerance(tol: f64) -> Result<f64, MemoryError> {
    if clamp_tolerance(tol) == tol {
        Ok(tol)
    } else {
        Err(MemoryError(format!(
            "tolerance {tol:e} is outside the integrator's range"
        )))
    }
}

//! The memory of the operators as plain data: everything a [`Forward`] or
//! [`Inverse`] carries from one evaluation to the next, with public fields, so
//! that a caller can store it in a format of its own (the FMU's states) and
//! rebuild the operator from it. Rebuilding checks what the constructors
//! would have guaranteed.
//!
//! [`Forward`]: crate::Forward
//! [`Inverse`]: crate::Inverse

use crate::{Direction, Model};

/// The integrator's last accepted step and what the next one starts from
/// (the path cache that makes results independent of the sampling).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathMemory {
    /// The step's interval of the independent variable.
    pub x0: f64,
    pub x1: f64,
    /// Coefficients of its dense output.
    pub dense: [f64; 5],
    /// The dense output's last coefficient, once computed: the exponential
    /// scheme's Hermite interpolant has it from its step, the pair's quartic
    /// computes its midpoint correction when first read inside (`None`: not
    /// yet; for a step of the exponential scheme that would read it as the
    /// pair's quartic).
    pub interpolant: Option<f64>,
    /// The right-hand side at its end (the first stage of the next step).
    pub f1: f64,
    pub dir: Direction,
    /// Size of the next step to try.
    pub step: f64,
    /// The side of the pinning switch the integration is on.
    pub above: bool,
    /// A step of the Taylor series: its polynomial in the step's fraction
    /// (then the dense output; `dense` holds its ends).
    pub series: Option<[f64; crate::series::SERIES_TERMS]>,
}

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

/// Why a memory does not make an operator.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryError(pub String);

impl std::fmt::Display for MemoryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

pub(crate) fn check_tolerance(tol: f64) -> Result<f64, MemoryError> {
    if crate::clamp_tolerance(tol) == tol {
        Ok(tol)
    } else {
        Err(MemoryError(format!(
            "tolerance {tol:e} is outside the integrator's range"
        )))
    }
}

pub(crate) fn check_finite(values: &[f64], what: &str) -> Result<(), MemoryError> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(MemoryError(format!("{what} is not finite")))
    }
}

impl PathMemory {
    pub(crate) fn check(&self) -> Result<(), MemoryError> {
        let mut all = vec![self.x0, self.x1, self.f1, self.step];
        all.extend(self.dense);
        all.extend(self.interpolant);
        all.extend(self.series.iter().flatten());
        check_finite(&all, "the integrator's cached step")?;
        if self.step > 0.0 {
            Ok(())
        } else {
            Err(MemoryError(format!(
                "the integrator's next step {} is not > 0",
                self.step
            )))
        }
    }
}

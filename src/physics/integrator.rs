//! Adaptive path integrator (stub; being implemented).
use std::fmt;

/// Why a path could not be integrated.
#[derive(Debug, Clone, PartialEq)]
pub enum PathError {
    /// The requested end of the path is NaN or infinite.
    NonFinite(f64),
    /// The step size fell below the resolution of the independent variable.
    StepUnderflow { at: f64 },
}

impl fmt::Display for PathError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PathError::NonFinite(x) => write!(f, "path end {x} is not finite"),
            PathError::StepUnderflow { at } => write!(f, "integration step underflow at {at}"),
        }
    }
}
impl std::error::Error for PathError {}

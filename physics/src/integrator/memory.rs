//! The integrator's state as plain data: a [`PathMemory`] holds everything
//! a [`Path`] carries from one move to the next, with public fields, so that
//! a caller can store it in a format of its own and rebuild the path from
//! it, checked.

use super::path::Path;
use super::segment::Segment;
use crate::direction::Direction;
use crate::polynomial::SERIES_TERMS;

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
    pub series: Option<[f64; SERIES_TERMS]>,
}

/// Why a memory does not make an operator.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryError(pub String);

impl std::fmt::Display for MemoryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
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

impl Path {
    pub fn memory(&self) -> PathMemory {
        PathMemory {
            x0: self.seg.x0,
            x1: self.seg.x1,
            dense: self.seg.r,
            interpolant: self.seg.q,
            f1: self.seg.f1,
            dir: self.dir,
            step: self.step,
            above: self.above,
            series: self.series,
        }
    }

    pub fn from_memory(m: &PathMemory) -> Result<Path, MemoryError> {
        m.check()?;
        Ok(Path {
            seg: Segment {
                x0: m.x0,
                x1: m.x1,
                r: m.dense,
                f1: m.f1,
                q: m.interpolant,
                end: None,
            },
            dir: m.dir,
            step: m.step,
            above: m.above,
            series: m.series,
        })
    }
}

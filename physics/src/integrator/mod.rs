//! Adaptive path integrator for one scalar ODE `dy/dx = f(x, y)` along a
//! monotone path in `x`. It knows nothing of a particular model: the system
//! is a [`PathOde`].
//!
//! Three schemes, by what the system offers. Where it has the solution's
//! Taylor series ([`PathOde::series_step`]), a step of that series
//! ([`taylor`]), its length set by its last terms (no trial, no rejection)
//! and its polynomial the dense output: several times longer steps than the
//! next scheme's at the same tolerance. Else, where `f` has its partial
//! derivatives ([`PathOde::linearize`]), the exponential Rosenbrock step
//! exprb54s4 ([`exponential`]) with its quintic Hermite interpolant, which
//! integrates the linear part (the pinning's fast relaxation) exactly and so
//! takes longer steps than an explicit pair, its interpolant judged against
//! the scheme's own midpoint output; else the Dormand-Prince 5(4) pair with
//! Shampine's dense output, corrected at the midpoint ([`dormand_prince`],
//! [`Segment`]). Every scheme's error control covers the inside of a step as
//! well as its end (the series' truncation error grows along the step to its
//! end, where its last terms bound it): results are read anywhere inside
//! steps, so an interpolant worse than the end point would be the error the
//! user sees ([`step_control`]).
//!
//! It integrates *ahead*: the last accepted step is kept in the [`Path`],
//! and a later target that falls inside it is read off the dense output
//! without a new evaluation. The step sequence therefore depends only on the
//! path's reversal points, never on how densely the path is sampled, which is
//! what makes the operators rate-independent.
//!
//! The sign change of a switching function `g(x, y)` (for the field path, the
//! pinning switch dtilde of docs/model.md) stops a step where it occurs
//! instead of being stepped across: it is located by root-finding on the
//! dense output and then stepped to exactly, so that the kink of the
//! right-hand side falls on a step boundary ([`switch`]).
//!
//! A move ([`moves`]) goes to a value of `x` (the actuator: a field) or to
//! where `y` reaches a level (the compensator: the field at which M reaches
//! the demand, within a limit of `x`; [`level`]), read off the dense output
//! either way: targets never cut steps (see [`Target`]). [`memory`] holds the
//! path as plain data, to store and restore.

pub mod dormand_prince;
pub mod exponential;
pub mod level;
pub mod memory;
pub mod moves;
pub mod path;
pub mod segment;
pub mod step_control;
pub mod switch;
pub mod system;
pub mod taylor;
#[cfg(test)]
mod tests;
pub mod trial;

pub use level::{advance_to_level, LevelGuess};
pub use memory::{MemoryError, PathMemory};
pub use moves::{advance, Advance, Target};
pub use path::Path;
pub use segment::Segment;
pub use step_control::{PathError, Settings, MAX_STEPS};
pub use system::{Branch, EndPoint, Linear, Linearized, PathOde, SeriesStep, StepStart};

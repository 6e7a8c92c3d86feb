//! The FMU, whatever the ABI: one instance of the actuator and compensator
//! with the semantics both FMI 2.0 and FMI 3.0 share. The ABIs (`crate::fmi2`,
//! `crate::fmi3`) are shells over it: their types, their call tables and
//! their exported functions.
//!
//! * [`interface`]: value references, start values, capabilities and the
//!   variable enums generated from `modelDescription.xml`.
//! * [`lifecycle`]: the states, and which variables may be set in which.
//! * [`log`]: log categories and the sink each ABI provides.
//! * [`instance`]: one method per operation of the standards.
//! * [`simulation`]: parameters, inputs, operators and their evaluation;
//!   [`variables`], [`stepping`], [`derivatives`]: the jobs on it.
//! * [`state_format`]: FMU states and their serialized format.

pub mod derivatives;
pub mod instance;
pub mod interface;
pub mod lifecycle;
pub mod log;
pub mod simulation;
pub mod state_format;
pub mod stepping;
pub mod variables;

pub use instance::{Instance, Outcome, Status, StepReport};
pub use lifecycle::State;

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
//! * [`simulation`]: what an instance simulates, in parts with one job each:
//!   [`parameters`], [`experiment`], [`inputs`], [`memory`] (the committed
//!   hysteresis memory) and [`scratch`] (what is kept only to save work);
//!   [`operators`], the compensator and the actuator as a pair; [`notices`],
//!   what a commit reports.
//! * [`variables`], [`stepping`], [`derivatives`]: the jobs on the simulation
//!   that need several of its parts.
//! * [`state_format`]: FMU states and their serialized format, composed of
//!   the parts' sections, in the encoding of [`codec`].

pub mod codec;
pub mod derivatives;
pub mod experiment;
pub mod inputs;
pub mod instance;
pub mod interface;
pub mod lifecycle;
pub mod log;
pub mod memory;
pub mod notices;
pub mod operators;
pub mod parameters;
pub mod scratch;
pub mod simulation;
pub mod state_format;
pub mod stepping;
pub mod variables;

pub use instance::{Instance, Outcome, Status, StepReport};
pub use lifecycle::State;

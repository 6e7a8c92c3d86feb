//! The FMI 2.0 co-simulation layer: a thin C ABI over [`ja_physics`].
//!
//! * [`types`]: the C types of the standard.
//! * [`model_description`]: value references and start values generated from
//!   `modelDescription.xml`.
//! * [`state_machine`]: the table of legal calls per state.
//! * [`logger`]: the host's logger and the log categories.
//! * [`simulation`]: inputs, parameters, operators and the time semantics.
//! * [`snapshot`]: FMU states and their serialized format.
//! * [`instance`]: one method per `fmi2*` function.
//! * [`boundary`] / [`exports`]: panic catching, pointer and state checks, and
//!   the exported functions.

pub mod boundary;
pub mod exports;
pub mod instance;
pub mod logger;
pub mod model_description;
pub mod simulation;
pub mod snapshot;
pub mod state_machine;
pub mod types;

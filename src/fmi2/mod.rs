//! The FMI 2.0 co-simulation ABI over the core ([`crate::fmu`]).
//!
//! * [`types`]: the C types, from the bindings of the standard's headers.
//! * [`calls`]: the call table of FMI 2.0's state machine.
//! * [`logger`]: the host's logger as the core's log sink.
//! * [`status`]: the status queries, which only FMI 2.0 has.
//! * [`exports`]: the exported functions, each a guarded call of one core method.
//! * [`unsupported`]: the exported Model Exchange functions, which refuse with
//!   a message.

pub mod calls;
pub mod exports;
pub mod logger;
pub mod status;
pub mod types;
pub mod unsupported;

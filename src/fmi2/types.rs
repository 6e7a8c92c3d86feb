//! The FMI 2.0 C types, from the bindings that `fmi-sys` generates from the
//! standard's headers (fmi2TypesPlatform.h, fmi2FunctionTypes.h) for the
//! target being built.
//!
//! What the bindings cannot express is added here: the enumerators under their
//! names in the standard (bindgen prefixes them with the enum's name) and the
//! `fmi2True`/`fmi2False` macros with the type `fmi2Boolean` they stand for.
//! The enumerations stay integer aliases, as bindgen gives them: a host may
//! pass any integer, and an out-of-range value in a Rust enum would be
//! undefined behaviour. Their width and signedness follow the target's C ABI
//! (unsigned on Linux, signed on Windows), so code compares and converts them
//! only through these names.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use fmi_sys::fmi2 as c;
pub use fmi_sys::fmi2::{
    fmi2Boolean, fmi2Byte, fmi2CallbackAllocateMemory, fmi2CallbackFreeMemory,
    fmi2CallbackFunctions, fmi2CallbackLogger, fmi2Char, fmi2Component, fmi2ComponentEnvironment,
    fmi2EventInfo, fmi2FMUstate, fmi2Integer, fmi2Real, fmi2Status, fmi2StatusKind,
    fmi2StepFinished, fmi2String, fmi2Type, fmi2ValueReference,
};

pub const fmi2True: fmi2Boolean = c::fmi2True as fmi2Boolean;
pub const fmi2False: fmi2Boolean = c::fmi2False as fmi2Boolean;

pub const fmi2OK: fmi2Status = c::fmi2Status_fmi2OK;
pub const fmi2Warning: fmi2Status = c::fmi2Status_fmi2Warning;
pub const fmi2Discard: fmi2Status = c::fmi2Status_fmi2Discard;
pub const fmi2Error: fmi2Status = c::fmi2Status_fmi2Error;
pub const fmi2Fatal: fmi2Status = c::fmi2Status_fmi2Fatal;
pub const fmi2Pending: fmi2Status = c::fmi2Status_fmi2Pending;

pub const fmi2ModelExchange: fmi2Type = c::fmi2Type_fmi2ModelExchange;
pub const fmi2CoSimulation: fmi2Type = c::fmi2Type_fmi2CoSimulation;

pub const fmi2DoStepStatus: fmi2StatusKind = c::fmi2StatusKind_fmi2DoStepStatus;
pub const fmi2PendingStatus: fmi2StatusKind = c::fmi2StatusKind_fmi2PendingStatus;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = c::fmi2StatusKind_fmi2LastSuccessfulTime;
pub const fmi2Terminated: fmi2StatusKind = c::fmi2StatusKind_fmi2Terminated;

//! The FMI 3.0 C types, from the bindings that `fmi-sys` generates from the
//! standard's headers (fmi3PlatformTypes.h, fmi3FunctionTypes.h) for the
//! target being built; here only the enumerators under their names in the
//! standard (bindgen prefixes them with the enum's name).
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use fmi_sys::fmi3 as c;
pub use fmi_sys::fmi3::{
    fmi3Binary, fmi3Boolean, fmi3Byte, fmi3Char, fmi3Clock, fmi3ClockUpdateCallback,
    fmi3DependencyKind, fmi3FMUState, fmi3Float32, fmi3Float64, fmi3Instance,
    fmi3InstanceEnvironment, fmi3Int16, fmi3Int32, fmi3Int64, fmi3Int8,
    fmi3IntermediateUpdateCallback, fmi3IntervalQualifier, fmi3LockPreemptionCallback,
    fmi3LogMessageCallback, fmi3Status, fmi3String, fmi3UInt16, fmi3UInt32, fmi3UInt64, fmi3UInt8,
    fmi3UnlockPreemptionCallback, fmi3ValueReference,
};

pub const fmi3OK: fmi3Status = c::fmi3Status_fmi3OK;
pub const fmi3Warning: fmi3Status = c::fmi3Status_fmi3Warning;
pub const fmi3Discard: fmi3Status = c::fmi3Status_fmi3Discard;
pub const fmi3Error: fmi3Status = c::fmi3Status_fmi3Error;
pub const fmi3Fatal: fmi3Status = c::fmi3Status_fmi3Fatal;

pub const fmi3Independent: fmi3DependencyKind = c::fmi3DependencyKind_fmi3Independent;
pub const fmi3Constant: fmi3DependencyKind = c::fmi3DependencyKind_fmi3Constant;
pub const fmi3Fixed: fmi3DependencyKind = c::fmi3DependencyKind_fmi3Fixed;
pub const fmi3Tunable: fmi3DependencyKind = c::fmi3DependencyKind_fmi3Tunable;
pub const fmi3Discrete: fmi3DependencyKind = c::fmi3DependencyKind_fmi3Discrete;
pub const fmi3Dependent: fmi3DependencyKind = c::fmi3DependencyKind_fmi3Dependent;

//! The exported FMI 2.0 functions. Each one only converts its C arguments and
//! calls one method of the core's [`Instance`] through [`run`], which catches
//! panics and checks the pointer and the call state.
#![allow(non_snake_case)]

use super::calls::{allowed, Call};
use super::logger::Logger;
use super::status;
use super::types::*;
use super::unsupported::*;
use crate::fmu::log::Log;
use crate::fmu::Instance;
use crate::guard::{out, panic_text, run, slice, slice_mut, text, texts};
use std::ffi::CString;
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// FMI 2.0's Boolean as the core's.
fn boolean(b: fmi2Boolean) -> bool {
    b != fmi2False
}

fn fmi2_boolean(b: bool) -> fmi2Boolean {
    if b {
        fmi2True
    } else {
        fmi2False
    }
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// Returns NULL when `functions` is NULL (there is nobody to tell why), when
/// the instance name is NULL or empty, for Model Exchange, and for a GUID that
/// is not this binary's; all but the first are logged if there is a logger.
/// A NULL logger is allowed: the instance then works silently. The memory
/// callbacks are never used (canNotUseMemoryManagementFunctions).
///
/// # Safety
/// Pointers are NULL or valid as the standard describes.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    _fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    const FUNCTION: &str = "fmi2Instantiate";
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or a valid struct, by the caller's promise.
        let Some(functions) = (unsafe { functions.as_ref() }) else {
            return std::ptr::null_mut();
        };
        // SAFETY: as for every string argument.
        let name = unsafe { text(instanceName, "instanceName") };
        let name_c = name
            .as_ref()
            .ok()
            .and_then(|n| CString::new(*n).ok())
            .unwrap_or_default();
        let sink = Logger::new(functions.logger, functions.componentEnvironment, name_c);
        let log = Log::new(Box::new(sink), boolean(loggingOn));
        if fmuType != fmi2CoSimulation {
            log.error(&format!(
                "{FUNCTION}: fmuType {} is not supported: this FMU is co-simulation only \
                 (fmi2CoSimulation = {fmi2CoSimulation})",
                fmuType as i32
            ));
            return std::ptr::null_mut();
        }
        // SAFETY: as for every string argument.
        let guid = unsafe { text(fmuGUID, "fmuGUID") };
        match Instance::create(FUNCTION, name, guid, "fmuGUID", log) {
            Some(inst) => Box::into_raw(Box::new(inst)) as fmi2Component,
            None => std::ptr::null_mut(),
        }
    }));
    result.unwrap_or_else(|p| {
        eprintln!(
            "{FUNCTION}: internal error (panic): {}",
            panic_text(p.as_ref())
        );
        std::ptr::null_mut()
    })
}

/// # Safety
/// `c` is NULL or a live instance; it must not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: c came from Box::into_raw in fmi2Instantiate.
        let inst = unsafe { Box::from_raw(c as *mut Instance) };
        debug_assert!(allowed(Call::FreeInstance, inst.state));
        inst.log.call("fmi2FreeInstance");
        drop(inst);
    }));
    if let Err(p) = result {
        eprintln!(
            "fmi2FreeInstance: internal error (panic): {}",
            panic_text(p.as_ref())
        );
    }
}

/// # Safety
/// Pointers are NULL or valid as the standard describes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    run(c, Call::SetDebugLogging, |i| {
        let names = texts(categories, nCategories, "categories")?;
        i.set_debug_logging(boolean(loggingOn), &names)
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    run(c, Call::SetupExperiment, |i| {
        i.setup(
            boolean(toleranceDefined).then_some(tolerance),
            startTime,
            boolean(stopTimeDefined).then_some(stopTime),
        )
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    run(c, Call::EnterInitializationMode, |i| {
        i.enter_initialization()
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    run(c, Call::ExitInitializationMode, |i| i.exit_initialization())
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    run(c, Call::Terminate, |i| i.terminate())
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    run(c, Call::Reset, |i| i.reset())
}

/// # Safety
/// Pointers are NULL or valid for `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    run(c, Call::GetReal, |i| {
        i.get_reals(
            slice(vr, nvr, "vr")?,
            slice_mut(value, nvr, "value")?,
            "Real",
        )
    })
}

/// # Safety
/// Pointers are NULL or valid for `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    run(c, Call::GetInteger, |i| {
        // Enumerations are reached through the Integer functions.
        let (vr, value) = (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?);
        i.get_enumerations(vr, value, "Integer or Enumeration")
    })
}

/// # Safety
/// Pointers are NULL or valid for `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    run(c, Call::GetBoolean, |i| {
        i.get_booleans(
            slice(vr, nvr, "vr")?,
            slice_mut(value, nvr, "value")?,
            fmi2_boolean,
        )
    })
}

/// # Safety
/// Pointers are NULL or valid for `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    run(c, Call::GetString, |i| {
        slice_mut(value, nvr, "value")?;
        i.absent(slice(vr, nvr, "vr")?, "String")
    })
}

/// # Safety
/// Pointers are NULL or valid for `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    run(c, Call::SetReal, |i| {
        i.set_reals(slice(vr, nvr, "vr")?, slice(value, nvr, "value")?, "Real")
    })
}

/// # Safety
/// Pointers are NULL or valid for `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    run(c, Call::SetInteger, |i| {
        let (vr, value) = (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?);
        i.set_enumerations(vr, value, "Integer or Enumeration")
    })
}

/// # Safety
/// Pointers are NULL or valid for `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    run(c, Call::SetBoolean, |i| {
        let vr = slice(vr, nvr, "vr")?;
        let value: Vec<bool> = slice(value, nvr, "value")?
            .iter()
            .map(|&b| boolean(b))
            .collect();
        i.set_booleans(vr, &value)
    })
}

/// # Safety
/// Pointers are NULL or valid for `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    run(c, Call::SetString, |i| {
        slice(value, nvr, "value")?;
        i.absent(slice(vr, nvr, "vr")?, "String")
    })
}

/// # Safety
/// `FMUstate` is NULL or valid for reads and writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    run(c, Call::GetFMUstate, |i| {
        i.get_fmu_state(out(FMUstate, "FMUstate")?)
    })
}

/// # Safety
/// `c` is NULL or a live instance; `FMUstate` is checked against the instance's own.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    run(c, Call::SetFMUstate, |i| i.set_fmu_state(FMUstate))
}

/// # Safety
/// `FMUstate` is NULL or valid for reads and writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    run(c, Call::FreeFMUstate, |i| {
        i.free_fmu_state(out(FMUstate, "FMUstate")?)
    })
}

/// # Safety
/// `size` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    run(c, Call::SerializedFMUstateSize, |i| {
        i.serialized_fmu_state_size(FMUstate, out(size, "size")?)
    })
}

/// # Safety
/// `serializedState` is NULL or valid for `size` bytes of writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    run(c, Call::SerializeFMUstate, |i| {
        let buffer = slice_mut(serializedState as *mut u8, size, "serializedState")?;
        i.serialize_fmu_state(FMUstate, buffer, "fmi2SerializedFMUstateSize")
    })
}

/// # Safety
/// `serializedState` is NULL or valid for `size` bytes; `FMUstate` is NULL or
/// valid for reads and writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    run(c, Call::DeSerializeFMUstate, |i| {
        let bytes = slice(serializedState as *const u8, size, "serializedState")?;
        i.deserialize_fmu_state(bytes, out(FMUstate, "FMUstate")?)
    })
}

/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    run(c, Call::GetDirectionalDerivative, |i| {
        i.directional_derivative(
            slice(vUnknown_ref, nUnknown, "vUnknown_ref")?,
            slice(vKnown_ref, nKnown, "vKnown_ref")?,
            slice(dvKnown, nKnown, "dvKnown")?,
            slice_mut(dvUnknown, nUnknown, "dvUnknown")?,
        )
    })
}

/// # Safety
/// Pointers are NULL or valid for `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    run(c, Call::SetRealInputDerivatives, |i| {
        i.set_input_derivatives(
            slice(vr, nvr, "vr")?,
            slice(order, nvr, "order")?,
            slice(value, nvr, "value")?,
        )
    })
}

/// # Safety
/// Pointers are NULL or valid for `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    run(c, Call::GetRealOutputDerivatives, |i| {
        i.output_derivatives(
            slice(vr, nvr, "vr")?,
            slice(order, nvr, "order")?,
            slice_mut(value, nvr, "value")?,
        )
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    run(c, Call::DoStep, |i| {
        i.do_step(currentCommunicationPoint, communicationStepSize)
            .map(|report| report.status)
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // The call table refuses it in every state: there is never a step in
    // progress to cancel.
    run(c, Call::CancelStep, |_| {
        Err("no asynchronous step is in progress".into())
    })
}

/// # Safety
/// `value` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    run(c, Call::GetStatus, |i| {
        status::status(i, s, out(value, "value")?)
    })
}

/// # Safety
/// `value` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    run(c, Call::GetRealStatus, |i| {
        status::real_status(i, s, out(value, "value")?)
    })
}

/// # Safety
/// `value` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    run(c, Call::GetIntegerStatus, |i| {
        out(value, "value")?;
        status::integer_status(i, s)
    })
}

/// # Safety
/// `value` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    run(c, Call::GetBooleanStatus, |i| {
        status::boolean_status(i, s, out(value, "value")?)
    })
}

/// # Safety
/// `value` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    run(c, Call::GetStringStatus, |i| {
        status::string_status(i, s, out(value, "value")?)
    })
}

/// Each export has exactly the function type of the standard's header (the
/// bindgen-generated `fmi2...TYPE`): a signature that differs does not build.
/// The list is every function of fmi2Functions.h.
macro_rules! typed_as_in_the_header {
    ($($function:ident: $header_type:ident),* $(,)?) => {
        $(const _: fmi_sys::fmi2::$header_type = Some($function);)*
    };
}

typed_as_in_the_header!(
    fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
    fmi2GetVersion: fmi2GetVersionTYPE,
    fmi2Instantiate: fmi2InstantiateTYPE,
    fmi2FreeInstance: fmi2FreeInstanceTYPE,
    fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
    fmi2SetupExperiment: fmi2SetupExperimentTYPE,
    fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
    fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
    fmi2Terminate: fmi2TerminateTYPE,
    fmi2Reset: fmi2ResetTYPE,
    fmi2GetReal: fmi2GetRealTYPE,
    fmi2GetInteger: fmi2GetIntegerTYPE,
    fmi2GetBoolean: fmi2GetBooleanTYPE,
    fmi2GetString: fmi2GetStringTYPE,
    fmi2SetReal: fmi2SetRealTYPE,
    fmi2SetInteger: fmi2SetIntegerTYPE,
    fmi2SetBoolean: fmi2SetBooleanTYPE,
    fmi2SetString: fmi2SetStringTYPE,
    fmi2GetFMUstate: fmi2GetFMUstateTYPE,
    fmi2SetFMUstate: fmi2SetFMUstateTYPE,
    fmi2FreeFMUstate: fmi2FreeFMUstateTYPE,
    fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
    fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE,
    fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
    fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE,
    fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE,
    fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE,
    fmi2DoStep: fmi2DoStepTYPE,
    fmi2CancelStep: fmi2CancelStepTYPE,
    fmi2GetStatus: fmi2GetStatusTYPE,
    fmi2GetRealStatus: fmi2GetRealStatusTYPE,
    fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE,
    fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE,
    fmi2GetStringStatus: fmi2GetStringStatusTYPE,
    fmi2EnterEventMode: fmi2EnterEventModeTYPE,
    fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE,
    fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE,
    fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE,
    fmi2SetTime: fmi2SetTimeTYPE,
    fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE,
    fmi2GetDerivatives: fmi2GetDerivativesTYPE,
    fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE,
    fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE,
    fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE,
);

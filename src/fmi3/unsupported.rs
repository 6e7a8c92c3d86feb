//! The FMI 3.0 functions of what this FMU does not provide. The standard
//! requires every function of fmi3Functions.h to be exported; these check
//! their instance and call state like all others and refuse with a message
//! that says why: Model Exchange and Scheduled Execution (the FMU is
//! co-simulation only), clocks, structural parameters, the evaluation of
//! discrete states, and the variable types the FMU has no variables of.
#![allow(non_snake_case)]

use super::calls::{self, Call};
use super::exports::scalars;
use super::logger::Logger;
use super::types::*;
use crate::fmu::log::Log;
use crate::guard::{run, slice, slice_mut};

const CO_SIMULATION_ONLY: &str = "this FMU is co-simulation only";
const NO_DISCRETE_STATES: &str =
    "this FMU has no discrete states to evaluate (providesEvaluateDiscreteStates = false)";
const NO_CLOCKS: &str = "this FMU has no clocks";
const NO_STRUCTURAL_PARAMETERS: &str = "this FMU has no structural parameters";

/// # Safety
/// `instance` is NULL or a live instance.
unsafe fn refuse(instance: fmi3Instance, call: Call, why: &str) -> fmi3Status {
    unsafe { run(instance, call, |_| Err(why.to_string())) }
}

/// Logs why through the host's logger, if any, and returns NULL.
fn refuse_instance(
    function: &str,
    interface: &str,
    env: fmi3InstanceEnvironment,
    logger: fmi3LogMessageCallback,
) -> fmi3Instance {
    let log = Log::new(Box::new(Logger::new(logger, env)), false);
    log.error(&format!(
        "{function}: {interface} is not supported: {CO_SIMULATION_ONLY} (fmi3InstantiateCoSimulation)"
    ));
    std::ptr::null_mut()
}

/// # Safety
/// Pointers are NULL or valid as the standard describes.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    refuse_instance(
        "fmi3InstantiateModelExchange",
        "Model Exchange",
        instanceEnvironment,
        logMessage,
    )
}

/// # Safety
/// Pointers are NULL or valid as the standard describes.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    refuse_instance(
        "fmi3InstantiateScheduledExecution",
        "Scheduled Execution",
        instanceEnvironment,
        logMessage,
    )
}

/// fmi3Get/Set of a variable type the FMU has none of: every value reference
/// is refused, naming the variable if it is one of another type.
macro_rules! absent_type {
    ($get:ident, $set:ident, $ty:ty, $name:literal, $get_call:expr, $set_call:expr) => {
        /// # Safety
        /// Pointers are NULL or valid for their counts.
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $ty,
            nValues: usize,
        ) -> fmi3Status {
            run(instance, $get_call, |i| {
                scalars(nValueReferences, nValues)?;
                slice_mut(values, nValues, "values")?;
                i.absent(
                    slice(valueReferences, nValueReferences, "valueReferences")?,
                    $name,
                )
            })
        }

        /// # Safety
        /// Pointers are NULL or valid for their counts.
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $ty,
            nValues: usize,
        ) -> fmi3Status {
            run(instance, $set_call, |i| {
                scalars(nValueReferences, nValues)?;
                slice(values, nValues, "values")?;
                i.absent(
                    slice(valueReferences, nValueReferences, "valueReferences")?,
                    $name,
                )
            })
        }
    };
}

absent_type!(
    fmi3GetFloat32,
    fmi3SetFloat32,
    fmi3Float32,
    "Float32",
    calls::GET_FLOAT32,
    calls::SET_FLOAT32
);
absent_type!(
    fmi3GetInt8,
    fmi3SetInt8,
    fmi3Int8,
    "Int8",
    calls::GET_INT8,
    calls::SET_INT8
);
absent_type!(
    fmi3GetUInt8,
    fmi3SetUInt8,
    fmi3UInt8,
    "UInt8",
    calls::GET_UINT8,
    calls::SET_UINT8
);
absent_type!(
    fmi3GetInt16,
    fmi3SetInt16,
    fmi3Int16,
    "Int16",
    calls::GET_INT16,
    calls::SET_INT16
);
absent_type!(
    fmi3GetUInt16,
    fmi3SetUInt16,
    fmi3UInt16,
    "UInt16",
    calls::GET_UINT16,
    calls::SET_UINT16
);
absent_type!(
    fmi3GetInt32,
    fmi3SetInt32,
    fmi3Int32,
    "Int32",
    calls::GET_INT32,
    calls::SET_INT32
);
absent_type!(
    fmi3GetUInt32,
    fmi3SetUInt32,
    fmi3UInt32,
    "UInt32",
    calls::GET_UINT32,
    calls::SET_UINT32
);
absent_type!(
    fmi3GetUInt64,
    fmi3SetUInt64,
    fmi3UInt64,
    "UInt64",
    calls::GET_UINT64,
    calls::SET_UINT64
);
absent_type!(
    fmi3GetString,
    fmi3SetString,
    fmi3String,
    "String",
    calls::GET_STRING,
    calls::SET_STRING
);

/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    run(instance, calls::GET_BINARY, |i| {
        scalars(nValueReferences, nValues)?;
        slice_mut(valueSizes, nValues, "valueSizes")?;
        slice_mut(values, nValues, "values")?;
        i.absent(
            slice(valueReferences, nValueReferences, "valueReferences")?,
            "Binary",
        )
    })
}

/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    run(instance, calls::SET_BINARY, |i| {
        scalars(nValueReferences, nValues)?;
        slice(valueSizes, nValues, "valueSizes")?;
        slice(values, nValues, "values")?;
        i.absent(
            slice(valueReferences, nValueReferences, "valueReferences")?,
            "Binary",
        )
    })
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    refuse(instance, calls::GET_CLOCK, NO_CLOCKS)
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    refuse(instance, calls::SET_CLOCK, NO_CLOCKS)
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _intervals: *mut fmi3Float64,
    _qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    refuse(instance, calls::GET_INTERVAL_DECIMAL, NO_CLOCKS)
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64,
    _qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    refuse(instance, calls::GET_INTERVAL_FRACTION, NO_CLOCKS)
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _shifts: *mut fmi3Float64,
) -> fmi3Status {
    refuse(instance, calls::GET_SHIFT_DECIMAL, NO_CLOCKS)
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    refuse(instance, calls::GET_SHIFT_FRACTION, NO_CLOCKS)
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _intervals: *const fmi3Float64,
) -> fmi3Status {
    refuse(instance, calls::SET_INTERVAL_DECIMAL, NO_CLOCKS)
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64,
) -> fmi3Status {
    refuse(instance, calls::SET_INTERVAL_FRACTION, NO_CLOCKS)
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _shifts: *const fmi3Float64,
) -> fmi3Status {
    refuse(instance, calls::SET_SHIFT_DECIMAL, NO_CLOCKS)
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64,
) -> fmi3Status {
    refuse(instance, calls::SET_SHIFT_FRACTION, NO_CLOCKS)
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    instance: fmi3Instance,
    _clockReference: fmi3ValueReference,
    _activationTime: fmi3Float64,
) -> fmi3Status {
    refuse(
        instance,
        calls::ACTIVATE_MODEL_PARTITION,
        CO_SIMULATION_ONLY,
    )
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    refuse(
        instance,
        calls::EVALUATE_DISCRETE_STATES,
        NO_DISCRETE_STATES,
    )
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    refuse(
        instance,
        calls::ENTER_CONFIGURATION_MODE,
        NO_STRUCTURAL_PARAMETERS,
    )
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    refuse(
        instance,
        calls::EXIT_CONFIGURATION_MODE,
        NO_STRUCTURAL_PARAMETERS,
    )
}

/// The Model Exchange functions on an instance: `$name($extra args)`.
macro_rules! model_exchange_only {
    ($($function:ident($($arg:ident: $ty:ty),*) => $call:expr;)*) => {
        $(
            /// A Model Exchange function.
            ///
            /// # Safety
            /// `instance` is NULL or a live instance.
            #[no_mangle]
            pub unsafe extern "C" fn $function(instance: fmi3Instance, $($arg: $ty),*) -> fmi3Status {
                refuse(instance, $call, CO_SIMULATION_ONLY)
            }
        )*
    };
}

model_exchange_only! {
    fmi3EnterContinuousTimeMode() => calls::ENTER_CONTINUOUS_TIME_MODE;
    fmi3CompletedIntegratorStep(
        _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
        _enterEventMode: *mut fmi3Boolean,
        _terminateSimulation: *mut fmi3Boolean
    ) => calls::COMPLETED_INTEGRATOR_STEP;
    fmi3SetTime(_time: fmi3Float64) => calls::SET_TIME;
    fmi3SetContinuousStates(_continuousStates: *const fmi3Float64, _nContinuousStates: usize)
        => calls::SET_CONTINUOUS_STATES;
    fmi3GetContinuousStateDerivatives(_derivatives: *mut fmi3Float64, _nContinuousStates: usize)
        => calls::GET_CONTINUOUS_STATE_DERIVATIVES;
    fmi3GetEventIndicators(_eventIndicators: *mut fmi3Float64, _nEventIndicators: usize)
        => calls::GET_EVENT_INDICATORS;
    fmi3GetContinuousStates(_continuousStates: *mut fmi3Float64, _nContinuousStates: usize)
        => calls::GET_CONTINUOUS_STATES;
    fmi3GetNominalsOfContinuousStates(_nominals: *mut fmi3Float64, _nContinuousStates: usize)
        => calls::GET_NOMINALS_OF_CONTINUOUS_STATES;
    fmi3GetNumberOfEventIndicators(_nEventIndicators: *mut usize)
        => calls::GET_NUMBER_OF_EVENT_INDICATORS;
    fmi3GetNumberOfContinuousStates(_nContinuousStates: *mut usize)
        => calls::GET_NUMBER_OF_CONTINUOUS_STATES;
}

//! The exported FMI 3.0 functions of co-simulation and the common API. Each one
//! only converts its C arguments and calls one method of the core's
//! [`Instance`] through [`run`], which catches panics and checks the pointer
//! and the call state. The functions of what this FMU does not provide are in
//! [`super::unsupported`].
#![allow(non_snake_case)]

use super::calls;
use super::logger::Logger;
use super::types::*;
use crate::fmu::interface::DependencyKind;
use crate::fmu::log::Log;
use crate::fmu::{Instance, Status};
use crate::guard::{out, panic_text, run, slice, slice_mut, text, texts};
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The variables are scalars: every value reference has one value.
pub(super) fn scalars(nvr: usize, n_values: usize) -> Result<(), String> {
    if nvr == n_values {
        Ok(())
    } else {
        Err(format!(
            "nValues = {n_values} for {nvr} value references: every variable of this FMU is a scalar"
        ))
    }
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// # Safety
/// Pointers are NULL or valid as the standard describes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    run(instance, calls::SET_DEBUG_LOGGING, |i| {
        let names = texts(categories, nCategories, "categories")?;
        i.set_debug_logging(loggingOn, &names)
    })
}

/// Returns NULL, after logging why if there is a logger, for a NULL or empty
/// instance name, a token that is not this binary's and required intermediate
/// variables (it provides no intermediate update). With `eventModeUsed` the
/// instance enters Event Mode after initialization and on
/// `fmi3EnterEventMode`; without, it stays in Step Mode. `earlyReturnAllowed`
/// is accepted either way: the FMU never returns early. A NULL logger is
/// allowed: the instance then works silently.
///
/// # Safety
/// Pointers are NULL or valid as the standard describes.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    _earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    const FUNCTION: &str = "fmi3InstantiateCoSimulation";
    let result = catch_unwind(AssertUnwindSafe(|| {
        let log = Log::new(
            Box::new(Logger::new(logMessage, instanceEnvironment)),
            loggingOn,
        );
        if nRequiredIntermediateVariables > 0 {
            log.error(&format!(
                "{FUNCTION}: {nRequiredIntermediateVariables} required intermediate variables, but \
                 this FMU provides no intermediate update (providesIntermediateUpdate = false)"
            ));
            return std::ptr::null_mut();
        }
        // SAFETY: as for every string argument.
        let name = unsafe { text(instanceName, "instanceName") };
        let token = unsafe { text(instantiationToken, "instantiationToken") };
        match Instance::create(FUNCTION, name, token, "instantiationToken", log) {
            Some(mut inst) => {
                if eventModeUsed {
                    inst.use_event_mode();
                }
                Box::into_raw(Box::new(inst)) as fmi3Instance
            }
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
/// `instance` is NULL or a live instance; it must not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    if instance.is_null() {
        return;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: instance came from Box::into_raw in fmi3InstantiateCoSimulation.
        let inst = unsafe { Box::from_raw(instance as *mut Instance) };
        debug_assert!(calls::allowed(calls::FREE_INSTANCE, inst.state));
        inst.log.call(calls::FREE_INSTANCE.name);
        drop(inst);
    }));
    if let Err(p) = result {
        eprintln!(
            "fmi3FreeInstance: internal error (panic): {}",
            panic_text(p.as_ref())
        );
    }
}

/// The setup of the experiment and the entry into Initialization Mode.
///
/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    run(instance, calls::ENTER_INITIALIZATION_MODE, |i| {
        let status = i.setup(
            toleranceDefined.then_some(tolerance),
            startTime,
            stopTimeDefined.then_some(stopTime),
        )?;
        i.enter_initialization()?;
        Ok(status)
    })
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    run(instance, calls::EXIT_INITIALIZATION_MODE, |i| {
        i.exit_initialization()
    })
}

/// From Step Mode into Event Mode, for an instance created with
/// `eventModeUsed = true`: the inputs set there and the outputs read there are
/// those of the current communication point, evaluated from the committed
/// state as between two steps (the compensator's v answers the u_d set in the
/// same Event Mode, without a step's delay).
///
/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    run(instance, calls::ENTER_EVENT_MODE, |i| i.enter_event_mode())
}

/// The FMU has no discrete states, clocks or events of its own: every flag
/// is false, and no next event time is defined (`nextEventTime` 0).
///
/// # Safety
/// `instance` is NULL or a live instance; the out-pointers are valid for writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    run(instance, calls::UPDATE_DISCRETE_STATES, |i| {
        let status = i.update_discrete_states()?;
        // One at a time: the host may pass one variable for several flags.
        *out(discreteStatesNeedUpdate, "discreteStatesNeedUpdate")? = false;
        *out(terminateSimulation, "terminateSimulation")? = false;
        *out(
            nominalsOfContinuousStatesChanged,
            "nominalsOfContinuousStatesChanged",
        )? = false;
        *out(
            valuesOfContinuousStatesChanged,
            "valuesOfContinuousStatesChanged",
        )? = false;
        *out(nextEventTimeDefined, "nextEventTimeDefined")? = false;
        *out(nextEventTime, "nextEventTime")? = 0.0;
        Ok(status)
    })
}

/// From Event Mode back into Step Mode.
///
/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    run(instance, calls::ENTER_STEP_MODE, |i| i.enter_step_mode())
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    run(instance, calls::TERMINATE, |i| i.terminate())
}

/// # Safety
/// `instance` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    run(instance, calls::RESET, |i| i.reset())
}

/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    run(instance, calls::GET_FLOAT64, |i| {
        scalars(nValueReferences, nValues)?;
        let vr = slice(valueReferences, nValueReferences, "valueReferences")?;
        i.get_reals(vr, slice_mut(values, nValues, "values")?, "Float64")
    })
}

/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    run(instance, calls::SET_FLOAT64, |i| {
        scalars(nValueReferences, nValues)?;
        let vr = slice(valueReferences, nValueReferences, "valueReferences")?;
        i.set_reals(vr, slice(values, nValues, "values")?, "Float64")
    })
}

/// Enumerations are reached through the Int64 functions in FMI 3.0.
///
/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    run(instance, calls::GET_INT64, |i| {
        scalars(nValueReferences, nValues)?;
        let vr = slice(valueReferences, nValueReferences, "valueReferences")?;
        i.get_enumerations(
            vr,
            slice_mut(values, nValues, "values")?,
            "Int64 or Enumeration",
        )
    })
}

/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    run(instance, calls::SET_INT64, |i| {
        scalars(nValueReferences, nValues)?;
        let vr = slice(valueReferences, nValueReferences, "valueReferences")?;
        i.set_enumerations(
            vr,
            slice(values, nValues, "values")?,
            "Int64 or Enumeration",
        )
    })
}

/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    run(instance, calls::GET_BOOLEAN, |i| {
        scalars(nValueReferences, nValues)?;
        let vr = slice(valueReferences, nValueReferences, "valueReferences")?;
        i.get_booleans(vr, slice_mut(values, nValues, "values")?, |b| b)
    })
}

/// The values are read as bytes (nonzero is true): a host's buffer of
/// anything but 0 and 1 must not be undefined behaviour.
///
/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    run(instance, calls::SET_BOOLEAN, |i| {
        scalars(nValueReferences, nValues)?;
        let vr = slice(valueReferences, nValueReferences, "valueReferences")?;
        let bytes = slice(values as *const u8, nValues, "values")?;
        let values: Vec<bool> = bytes.iter().map(|&b| b != 0).collect();
        i.set_booleans(vr, &values)
    })
}

/// # Safety
/// `nDependencies` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    run(instance, calls::GET_NUMBER_OF_VARIABLE_DEPENDENCIES, |i| {
        let n = out(nDependencies, "nDependencies")?;
        *n = i.dependencies(valueReference)?.len();
        Ok(Status::Ok)
    })
}

fn kind(k: DependencyKind) -> fmi3DependencyKind {
    match k {
        DependencyKind::Dependent => fmi3Dependent,
        DependencyKind::Constant => fmi3Constant,
        DependencyKind::Fixed => fmi3Fixed,
        DependencyKind::Tunable => fmi3Tunable,
        DependencyKind::Discrete => fmi3Discrete,
    }
}

/// # Safety
/// Pointers are NULL or valid for `nDependencies` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    run(instance, calls::GET_VARIABLE_DEPENDENCIES, |i| {
        let deps = i.dependencies(dependent)?;
        if nDependencies != deps.len() {
            return Err(format!(
                "nDependencies = {nDependencies}, but value reference {dependent} has {} \
                 (see fmi3GetNumberOfVariableDependencies)",
                deps.len()
            ));
        }
        let n = nDependencies;
        let of_dependent = slice_mut(elementIndicesOfDependent, n, "elementIndicesOfDependent")?;
        let vrs = slice_mut(independents, n, "independents")?;
        let of_independents = slice_mut(
            elementIndicesOfIndependents,
            n,
            "elementIndicesOfIndependents",
        )?;
        let kinds = slice_mut(dependencyKinds, n, "dependencyKinds")?;
        for (j, &(vr, k)) in deps.iter().enumerate() {
            // Element index 0: the whole variable (all of them are scalars).
            of_dependent[j] = 0;
            vrs[j] = vr;
            of_independents[j] = 0;
            kinds[j] = kind(k);
        }
        Ok(Status::Ok)
    })
}

/// # Safety
/// `FMUState` is NULL or valid for reads and writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    run(instance, calls::GET_FMU_STATE, |i| {
        i.get_fmu_state(out(FMUState, "FMUState")?)
    })
}

/// # Safety
/// `instance` is NULL or a live instance; `FMUState` is checked against the
/// instance's own.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    run(instance, calls::SET_FMU_STATE, |i| {
        i.set_fmu_state(FMUState)
    })
}

/// # Safety
/// `FMUState` is NULL or valid for reads and writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    run(instance, calls::FREE_FMU_STATE, |i| {
        i.free_fmu_state(out(FMUState, "FMUState")?)
    })
}

/// # Safety
/// `size` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    run(instance, calls::SERIALIZED_FMU_STATE_SIZE, |i| {
        i.serialized_fmu_state_size(FMUState, out(size, "size")?)
    })
}

/// # Safety
/// `serializedState` is NULL or valid for `size` bytes of writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    run(instance, calls::SERIALIZE_FMU_STATE, |i| {
        let buffer = slice_mut(serializedState, size, "serializedState")?;
        i.serialize_fmu_state(FMUState, buffer, "fmi3SerializedFMUStateSize")
    })
}

/// A state serialized by either ABI of this FMU is accepted: the format and
/// the model are the same.
///
/// # Safety
/// `serializedState` is NULL or valid for `size` bytes; `FMUState` is NULL or
/// valid for reads and writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    run(instance, calls::DESERIALIZE_FMU_STATE, |i| {
        let bytes = slice(serializedState, size, "serializedState")?;
        i.deserialize_fmu_state(bytes, out(FMUState, "FMUState")?)
    })
}

/// The seed and sensitivity arrays have one value per known and unknown
/// (all variables are scalars).
fn derivative_sizes(
    n_unknowns: usize,
    n_knowns: usize,
    n_seed: usize,
    n_sensitivity: usize,
    adjoint: bool,
) -> Result<(), String> {
    let (seeds_of, sensitivities_of) = if adjoint {
        (n_unknowns, n_knowns)
    } else {
        (n_knowns, n_unknowns)
    };
    if n_seed != seeds_of || n_sensitivity != sensitivities_of {
        return Err(format!(
            "nSeed = {n_seed} and nSensitivity = {n_sensitivity} for {n_unknowns} unknowns and \
             {n_knowns} knowns: must be {seeds_of} and {sensitivities_of} (all variables are scalars)"
        ));
    }
    Ok(())
}

/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    run(instance, calls::GET_DIRECTIONAL_DERIVATIVE, |i| {
        derivative_sizes(nUnknowns, nKnowns, nSeed, nSensitivity, false)?;
        i.directional_derivative(
            slice(unknowns, nUnknowns, "unknowns")?,
            slice(knowns, nKnowns, "knowns")?,
            slice(seed, nSeed, "seed")?,
            slice_mut(sensitivity, nSensitivity, "sensitivity")?,
        )
    })
}

/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    run(instance, calls::GET_ADJOINT_DERIVATIVE, |i| {
        derivative_sizes(nUnknowns, nKnowns, nSeed, nSensitivity, true)?;
        i.adjoint_derivative(
            slice(unknowns, nUnknowns, "unknowns")?,
            slice(knowns, nKnowns, "knowns")?,
            slice(seed, nSeed, "seed")?,
            slice_mut(sensitivity, nSensitivity, "sensitivity")?,
        )
    })
}

/// Order 1: the slopes at the end of the last step in the direction the
/// inputs moved (FMI 3.0 has no input derivatives: the inputs are held).
///
/// # Safety
/// Pointers are NULL or valid for their counts.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    run(instance, calls::GET_OUTPUT_DERIVATIVES, |i| {
        scalars(nValueReferences, nValues)?;
        i.output_derivatives(
            slice(valueReferences, nValueReferences, "valueReferences")?,
            slice(orders, nValueReferences, "orders")?,
            slice_mut(values, nValues, "values")?,
        )
    })
}

/// The out-arguments: no event handling is ever needed (the FMU has no events
/// of its own: a host using Event Mode enters it at communication points of
/// its choosing), the FMU never asks to terminate and never returns early; `lastSuccessfulTime`
/// is the end of the step, or its start when the step was discarded. They are
/// written whatever the status, when the pointers are not NULL.
///
/// # Safety
/// `instance` is NULL or a live instance; the out-pointers are valid for writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    run(instance, calls::DO_STEP, |i| {
        let event = out(eventHandlingNeeded, "eventHandlingNeeded")?;
        let terminate = out(terminateSimulation, "terminateSimulation")?;
        let early = out(earlyReturn, "earlyReturn")?;
        let last = out(lastSuccessfulTime, "lastSuccessfulTime")?;
        *event = false;
        *terminate = false;
        *early = false;
        *last = i.time();
        let report = i.do_step(currentCommunicationPoint, communicationStepSize)?;
        *last = report.last_successful_time;
        Ok(report.status)
    })
}

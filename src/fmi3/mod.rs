//! The FMI 3.0 co-simulation ABI over the core ([`crate::fmu`]).
//!
//! * [`types`]: the C types, from the bindings of the standard's headers.
//! * [`calls`]: the call table of FMI 3.0's state machine.
//! * [`logger`]: the host's logger as the core's log sink.
//! * [`exports`]: the exported functions of co-simulation and the common API,
//!   each a guarded call of one core method.
//! * [`unsupported`]: the exported functions of what the FMU does not provide,
//!   which refuse with a message.

pub mod calls;
pub mod exports;
pub mod logger;
pub mod types;
pub mod unsupported;

use exports::*;
use unsupported::*;

/// Each export has exactly the function type of the standard's header (the
/// bindgen-generated `fmi3...TYPE`): a signature that differs does not build.
/// The list is every function of fmi3Functions.h.
macro_rules! typed_as_in_the_header {
    ($($function:ident: $header_type:ident),* $(,)?) => {
        $(const _: fmi_sys::fmi3::$header_type = Some($function);)*
    };
}

typed_as_in_the_header!(
    fmi3ActivateModelPartition: fmi3ActivateModelPartitionTYPE,
    fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE,
    fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE,
    fmi3DoStep: fmi3DoStepTYPE,
    fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE,
    fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE,
    fmi3EnterEventMode: fmi3EnterEventModeTYPE,
    fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE,
    fmi3EnterStepMode: fmi3EnterStepModeTYPE,
    fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE,
    fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE,
    fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE,
    fmi3FreeFMUState: fmi3FreeFMUStateTYPE,
    fmi3FreeInstance: fmi3FreeInstanceTYPE,
    fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE,
    fmi3GetBinary: fmi3GetBinaryTYPE,
    fmi3GetBoolean: fmi3GetBooleanTYPE,
    fmi3GetClock: fmi3GetClockTYPE,
    fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE,
    fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE,
    fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE,
    fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE,
    fmi3GetFMUState: fmi3GetFMUStateTYPE,
    fmi3GetFloat32: fmi3GetFloat32TYPE,
    fmi3GetFloat64: fmi3GetFloat64TYPE,
    fmi3GetInt16: fmi3GetInt16TYPE,
    fmi3GetInt32: fmi3GetInt32TYPE,
    fmi3GetInt64: fmi3GetInt64TYPE,
    fmi3GetInt8: fmi3GetInt8TYPE,
    fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE,
    fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE,
    fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE,
    fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE,
    fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE,
    fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE,
    fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE,
    fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE,
    fmi3GetShiftFraction: fmi3GetShiftFractionTYPE,
    fmi3GetString: fmi3GetStringTYPE,
    fmi3GetUInt16: fmi3GetUInt16TYPE,
    fmi3GetUInt32: fmi3GetUInt32TYPE,
    fmi3GetUInt64: fmi3GetUInt64TYPE,
    fmi3GetUInt8: fmi3GetUInt8TYPE,
    fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE,
    fmi3GetVersion: fmi3GetVersionTYPE,
    fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE,
    fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE,
    fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE,
    fmi3Reset: fmi3ResetTYPE,
    fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE,
    fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE,
    fmi3SetBinary: fmi3SetBinaryTYPE,
    fmi3SetBoolean: fmi3SetBooleanTYPE,
    fmi3SetClock: fmi3SetClockTYPE,
    fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE,
    fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE,
    fmi3SetFMUState: fmi3SetFMUStateTYPE,
    fmi3SetFloat32: fmi3SetFloat32TYPE,
    fmi3SetFloat64: fmi3SetFloat64TYPE,
    fmi3SetInt16: fmi3SetInt16TYPE,
    fmi3SetInt32: fmi3SetInt32TYPE,
    fmi3SetInt64: fmi3SetInt64TYPE,
    fmi3SetInt8: fmi3SetInt8TYPE,
    fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE,
    fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE,
    fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE,
    fmi3SetShiftFraction: fmi3SetShiftFractionTYPE,
    fmi3SetString: fmi3SetStringTYPE,
    fmi3SetTime: fmi3SetTimeTYPE,
    fmi3SetUInt16: fmi3SetUInt16TYPE,
    fmi3SetUInt32: fmi3SetUInt32TYPE,
    fmi3SetUInt64: fmi3SetUInt64TYPE,
    fmi3SetUInt8: fmi3SetUInt8TYPE,
    fmi3Terminate: fmi3TerminateTYPE,
    fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE,
);

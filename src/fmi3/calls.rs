//! FMI 3.0's call table for co-simulation with Event Mode (hasEventMode =
//! true), as the standard's state machine (sections 2.3 and 4.2) allows: which
//! function may be called in which state, in the shape of [`guard::Call`]
//! (each function's row, the states each row allows, the states' names). The
//! states are the core's ([`State`]); FMI 3.0 names them differently, has no
//! stepFailed (a discarded step leaves the instance in Step Mode, so the
//! core's step failed counts as Step Mode here), and has no error state (after
//! an error the instance is Terminated, so the core's error counts as
//! Terminated). Event Mode is entered only by an instance whose host
//! instantiated it with `eventModeUsed = true`; `fmi3EnterEventMode` of any
//! other is refused by the core.
//!
//! Every function of fmi3Functions.h is exported, as the standard requires;
//! those of the interface types and capabilities this FMU has not (Model
//! Exchange, Scheduled Execution, clocks, structural parameters, the
//! evaluation of discrete states) are callable in every state but fatal and
//! refuse with a message saying why.

use super::types::*;
use crate::fmu::{State, Status};
use crate::guard::{self, Entry, States};

pub use crate::guard::allowed;

/// A row of the table: functions allowed in the same states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Row {
    SetDebugLogging,
    FreeInstance,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    Dependencies,
    FmuState,
    Derivatives,
    OutputDerivatives,
    DoStep,
    EnterEventMode,
    /// Of Event Mode only: the discrete-state update, the way out.
    EventMode,
    /// Of an interface type or capability this FMU does not have.
    Unsupported,
}

/// A function that acts on an instance: its entry in the table.
pub type Call = Entry<Row>;

pub const SET_DEBUG_LOGGING: Call = Call::new("fmi3SetDebugLogging", Row::SetDebugLogging);
pub const FREE_INSTANCE: Call = Call::new("fmi3FreeInstance", Row::FreeInstance);
pub const ENTER_INITIALIZATION_MODE: Call =
    Call::new("fmi3EnterInitializationMode", Row::EnterInitializationMode);
pub const EXIT_INITIALIZATION_MODE: Call =
    Call::new("fmi3ExitInitializationMode", Row::ExitInitializationMode);
pub const ENTER_EVENT_MODE: Call = Call::new("fmi3EnterEventMode", Row::EnterEventMode);
pub const TERMINATE: Call = Call::new("fmi3Terminate", Row::Terminate);
pub const RESET: Call = Call::new("fmi3Reset", Row::Reset);
pub const GET_FLOAT32: Call = Call::new("fmi3GetFloat32", Row::Get);
pub const SET_FLOAT32: Call = Call::new("fmi3SetFloat32", Row::Set);
pub const GET_FLOAT64: Call = Call::new("fmi3GetFloat64", Row::Get);
pub const SET_FLOAT64: Call = Call::new("fmi3SetFloat64", Row::Set);
pub const GET_INT8: Call = Call::new("fmi3GetInt8", Row::Get);
pub const SET_INT8: Call = Call::new("fmi3SetInt8", Row::Set);
pub const GET_UINT8: Call = Call::new("fmi3GetUInt8", Row::Get);
pub const SET_UINT8: Call = Call::new("fmi3SetUInt8", Row::Set);
pub const GET_INT16: Call = Call::new("fmi3GetInt16", Row::Get);
pub const SET_INT16: Call = Call::new("fmi3SetInt16", Row::Set);
pub const GET_UINT16: Call = Call::new("fmi3GetUInt16", Row::Get);
pub const SET_UINT16: Call = Call::new("fmi3SetUInt16", Row::Set);
pub const GET_INT32: Call = Call::new("fmi3GetInt32", Row::Get);
pub const SET_INT32: Call = Call::new("fmi3SetInt32", Row::Set);
pub const GET_UINT32: Call = Call::new("fmi3GetUInt32", Row::Get);
pub const SET_UINT32: Call = Call::new("fmi3SetUInt32", Row::Set);
pub const GET_INT64: Call = Call::new("fmi3GetInt64", Row::Get);
pub const SET_INT64: Call = Call::new("fmi3SetInt64", Row::Set);
pub const GET_UINT64: Call = Call::new("fmi3GetUInt64", Row::Get);
pub const SET_UINT64: Call = Call::new("fmi3SetUInt64", Row::Set);
pub const GET_BOOLEAN: Call = Call::new("fmi3GetBoolean", Row::Get);
pub const SET_BOOLEAN: Call = Call::new("fmi3SetBoolean", Row::Set);
pub const GET_STRING: Call = Call::new("fmi3GetString", Row::Get);
pub const SET_STRING: Call = Call::new("fmi3SetString", Row::Set);
pub const GET_BINARY: Call = Call::new("fmi3GetBinary", Row::Get);
pub const SET_BINARY: Call = Call::new("fmi3SetBinary", Row::Set);
pub const GET_CLOCK: Call = Call::new("fmi3GetClock", Row::Unsupported);
pub const SET_CLOCK: Call = Call::new("fmi3SetClock", Row::Unsupported);
pub const GET_NUMBER_OF_VARIABLE_DEPENDENCIES: Call =
    Call::new("fmi3GetNumberOfVariableDependencies", Row::Dependencies);
pub const GET_VARIABLE_DEPENDENCIES: Call =
    Call::new("fmi3GetVariableDependencies", Row::Dependencies);
pub const GET_FMU_STATE: Call = Call::new("fmi3GetFMUState", Row::FmuState);
pub const SET_FMU_STATE: Call = Call::new("fmi3SetFMUState", Row::FmuState);
pub const FREE_FMU_STATE: Call = Call::new("fmi3FreeFMUState", Row::FmuState);
pub const SERIALIZED_FMU_STATE_SIZE: Call = Call::new("fmi3SerializedFMUStateSize", Row::FmuState);
pub const SERIALIZE_FMU_STATE: Call = Call::new("fmi3SerializeFMUState", Row::FmuState);
pub const DESERIALIZE_FMU_STATE: Call = Call::new("fmi3DeserializeFMUState", Row::FmuState);
pub const GET_DIRECTIONAL_DERIVATIVE: Call =
    Call::new("fmi3GetDirectionalDerivative", Row::Derivatives);
pub const GET_ADJOINT_DERIVATIVE: Call = Call::new("fmi3GetAdjointDerivative", Row::Derivatives);
pub const ENTER_CONFIGURATION_MODE: Call =
    Call::new("fmi3EnterConfigurationMode", Row::Unsupported);
pub const EXIT_CONFIGURATION_MODE: Call = Call::new("fmi3ExitConfigurationMode", Row::Unsupported);
pub const GET_INTERVAL_DECIMAL: Call = Call::new("fmi3GetIntervalDecimal", Row::Unsupported);
pub const GET_INTERVAL_FRACTION: Call = Call::new("fmi3GetIntervalFraction", Row::Unsupported);
pub const GET_SHIFT_DECIMAL: Call = Call::new("fmi3GetShiftDecimal", Row::Unsupported);
pub const GET_SHIFT_FRACTION: Call = Call::new("fmi3GetShiftFraction", Row::Unsupported);
pub const SET_INTERVAL_DECIMAL: Call = Call::new("fmi3SetIntervalDecimal", Row::Unsupported);
pub const SET_INTERVAL_FRACTION: Call = Call::new("fmi3SetIntervalFraction", Row::Unsupported);
pub const SET_SHIFT_DECIMAL: Call = Call::new("fmi3SetShiftDecimal", Row::Unsupported);
pub const SET_SHIFT_FRACTION: Call = Call::new("fmi3SetShiftFraction", Row::Unsupported);
pub const EVALUATE_DISCRETE_STATES: Call =
    Call::new("fmi3EvaluateDiscreteStates", Row::Unsupported);
pub const UPDATE_DISCRETE_STATES: Call = Call::new("fmi3UpdateDiscreteStates", Row::EventMode);
pub const ENTER_CONTINUOUS_TIME_MODE: Call =
    Call::new("fmi3EnterContinuousTimeMode", Row::Unsupported);
pub const COMPLETED_INTEGRATOR_STEP: Call =
    Call::new("fmi3CompletedIntegratorStep", Row::Unsupported);
pub const SET_TIME: Call = Call::new("fmi3SetTime", Row::Unsupported);
pub const SET_CONTINUOUS_STATES: Call = Call::new("fmi3SetContinuousStates", Row::Unsupported);
pub const GET_CONTINUOUS_STATE_DERIVATIVES: Call =
    Call::new("fmi3GetContinuousStateDerivatives", Row::Unsupported);
pub const GET_EVENT_INDICATORS: Call = Call::new("fmi3GetEventIndicators", Row::Unsupported);
pub const GET_CONTINUOUS_STATES: Call = Call::new("fmi3GetContinuousStates", Row::Unsupported);
pub const GET_NOMINALS_OF_CONTINUOUS_STATES: Call =
    Call::new("fmi3GetNominalsOfContinuousStates", Row::Unsupported);
pub const GET_NUMBER_OF_EVENT_INDICATORS: Call =
    Call::new("fmi3GetNumberOfEventIndicators", Row::Unsupported);
pub const GET_NUMBER_OF_CONTINUOUS_STATES: Call =
    Call::new("fmi3GetNumberOfContinuousStates", Row::Unsupported);
pub const ENTER_STEP_MODE: Call = Call::new("fmi3EnterStepMode", Row::EventMode);
pub const ACTIVATE_MODEL_PARTITION: Call =
    Call::new("fmi3ActivateModelPartition", Row::Unsupported);
pub const GET_OUTPUT_DERIVATIVES: Call =
    Call::new("fmi3GetOutputDerivatives", Row::OutputDerivatives);
pub const DO_STEP: Call = Call::new("fmi3DoStep", Row::DoStep);

/// Every function that acts on an instance.
pub const ALL: [Call; 71] = [
    SET_DEBUG_LOGGING,
    FREE_INSTANCE,
    ENTER_INITIALIZATION_MODE,
    EXIT_INITIALIZATION_MODE,
    ENTER_EVENT_MODE,
    TERMINATE,
    RESET,
    GET_FLOAT32,
    SET_FLOAT32,
    GET_FLOAT64,
    SET_FLOAT64,
    GET_INT8,
    SET_INT8,
    GET_UINT8,
    SET_UINT8,
    GET_INT16,
    SET_INT16,
    GET_UINT16,
    SET_UINT16,
    GET_INT32,
    SET_INT32,
    GET_UINT32,
    SET_UINT32,
    GET_INT64,
    SET_INT64,
    GET_UINT64,
    SET_UINT64,
    GET_BOOLEAN,
    SET_BOOLEAN,
    GET_STRING,
    SET_STRING,
    GET_BINARY,
    SET_BINARY,
    GET_CLOCK,
    SET_CLOCK,
    GET_NUMBER_OF_VARIABLE_DEPENDENCIES,
    GET_VARIABLE_DEPENDENCIES,
    GET_FMU_STATE,
    SET_FMU_STATE,
    FREE_FMU_STATE,
    SERIALIZED_FMU_STATE_SIZE,
    SERIALIZE_FMU_STATE,
    DESERIALIZE_FMU_STATE,
    GET_DIRECTIONAL_DERIVATIVE,
    GET_ADJOINT_DERIVATIVE,
    ENTER_CONFIGURATION_MODE,
    EXIT_CONFIGURATION_MODE,
    GET_INTERVAL_DECIMAL,
    GET_INTERVAL_FRACTION,
    GET_SHIFT_DECIMAL,
    GET_SHIFT_FRACTION,
    SET_INTERVAL_DECIMAL,
    SET_INTERVAL_FRACTION,
    SET_SHIFT_DECIMAL,
    SET_SHIFT_FRACTION,
    EVALUATE_DISCRETE_STATES,
    UPDATE_DISCRETE_STATES,
    ENTER_CONTINUOUS_TIME_MODE,
    COMPLETED_INTEGRATOR_STEP,
    SET_TIME,
    SET_CONTINUOUS_STATES,
    GET_CONTINUOUS_STATE_DERIVATIVES,
    GET_EVENT_INDICATORS,
    GET_CONTINUOUS_STATES,
    GET_NOMINALS_OF_CONTINUOUS_STATES,
    GET_NUMBER_OF_EVENT_INDICATORS,
    GET_NUMBER_OF_CONTINUOUS_STATES,
    ENTER_STEP_MODE,
    ACTIVATE_MODEL_PARTITION,
    GET_OUTPUT_DERIVATIVES,
    DO_STEP,
];

const INS: States = States::of(State::Instantiated);
const INI: States = States::of(State::InitializationMode);
/// Step Mode, also after a discarded step.
const STEP: States = States::of(State::StepMode).or(States::of(State::StepFailed));
const EVT: States = States::of(State::EventMode);
/// Terminated, also after an error.
const TRM: States = States::of(State::Terminated).or(States::of(State::Error));
const FAT: States = States::of(State::Fatal);
/// The super state FMU State Settable: everything but fatal.
const SETTABLE: States = INS.or(INI).or(STEP).or(EVT).or(TRM);

/// The table.
const fn allowed_states(row: Row) -> States {
    match row {
        Row::SetDebugLogging | Row::Reset | Row::FmuState => SETTABLE,
        // Listed in Instantiated, Initialization Mode, Event Mode and
        // Terminated, not in Step Mode (sections 2.3 and 4.2.1).
        Row::Dependencies => INS.or(INI).or(EVT).or(TRM),
        Row::FreeInstance => SETTABLE.or(FAT),
        Row::EnterInitializationMode => INS,
        Row::ExitInitializationMode => INI,
        Row::Terminate => STEP.or(EVT),
        // Start values can be read before initialization.
        Row::Get => SETTABLE,
        // Which variables may be set in which of these states is decided per
        // value by their causality and variability (crate::fmu::lifecycle).
        Row::Set => INS.or(INI).or(STEP).or(EVT),
        Row::Derivatives => INI.or(STEP).or(EVT).or(TRM),
        Row::OutputDerivatives => STEP.or(TRM),
        Row::DoStep => STEP,
        Row::EnterEventMode => STEP,
        Row::EventMode => EVT,
        Row::Unsupported => SETTABLE,
    }
}

/// The state's name in FMI 3.0.
pub fn state_name(state: State) -> &'static str {
    match state {
        State::Instantiated => "Instantiated",
        State::InitializationMode => "Initialization Mode",
        State::StepMode | State::StepFailed => "Step Mode",
        State::EventMode => "Event Mode",
        State::Terminated => "Terminated",
        State::Error => "Terminated (after an error)",
        State::Fatal => "fatal",
    }
}

impl guard::Call for Call {
    type Row = Row;
    type Status = fmi3Status;
    const ERROR: fmi3Status = fmi3Error;

    fn entry(self) -> Entry<Row> {
        self
    }

    fn allowed_states(row: Row) -> States {
        allowed_states(row)
    }

    fn state_name(state: State) -> &'static str {
        state_name(state)
    }

    fn status(status: Status) -> fmi3Status {
        match status {
            Status::Ok => fmi3OK,
            Status::Warning => fmi3Warning,
            Status::Discard => fmi3Discard,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_of_fmi3() {
        for (i, a) in ALL.iter().enumerate() {
            assert!(a.name.starts_with("fmi3"));
            assert!(ALL[i + 1..].iter().all(|b| b.name != a.name), "{}", a.name);
        }
    }

    #[test]
    fn event_mode_is_left_only_into_step_mode() {
        assert!(allowed(ENTER_STEP_MODE, State::EventMode));
        assert!(allowed(UPDATE_DISCRETE_STATES, State::EventMode));
        assert!(allowed(SET_FLOAT64, State::EventMode));
        assert!(allowed(TERMINATE, State::EventMode));
        assert!(!allowed(DO_STEP, State::EventMode));
        assert!(!allowed(ENTER_EVENT_MODE, State::EventMode));
        assert!(!allowed(ENTER_STEP_MODE, State::StepMode));
    }

    #[test]
    fn a_discarded_step_leaves_step_mode_usable() {
        assert!(allowed(DO_STEP, State::StepFailed));
        assert!(allowed(TERMINATE, State::StepFailed));
        assert!(!allowed(DO_STEP, State::Error));
        assert!(allowed(RESET, State::Error));
    }
}

//! FMI 2.0's co-simulation call table (standard, section 4.2.4): which
//! function may be called in which state, in the shape of [`guard::Call`]
//! (each function's row, the states each row allows, the states' names). The
//! states are the core's ([`State`]); there is no stepCanceled or
//! stepInProgress, since fmi2DoStep always completes before it returns
//! (canRunAsynchronuously = false). FMI 2.0 has no Event Mode: an FMI 2.0
//! instance never enters the core's Event Mode (an FMU state saved by FMI 3.0
//! in Event Mode restores into stepComplete), so no row allows it.
//!
//! The Model Exchange functions of fmi2Functions.h are exported too (see
//! [`super::unsupported`]): callable in every state but fatal, where they
//! refuse with a message saying why.

use super::types::*;
use crate::fmu::{State, Status};
use crate::guard::{self, Entry, States};

pub use crate::guard::allowed;

/// The functions that act on an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
}

impl Call {
    /// Every function that acts on an instance.
    pub const ALL: [Call; 41] = [
        Call::SetDebugLogging,
        Call::FreeInstance,
        Call::SetupExperiment,
        Call::EnterInitializationMode,
        Call::ExitInitializationMode,
        Call::Terminate,
        Call::Reset,
        Call::GetReal,
        Call::GetInteger,
        Call::GetBoolean,
        Call::GetString,
        Call::SetReal,
        Call::SetInteger,
        Call::SetBoolean,
        Call::SetString,
        Call::GetFMUstate,
        Call::SetFMUstate,
        Call::FreeFMUstate,
        Call::SerializedFMUstateSize,
        Call::SerializeFMUstate,
        Call::DeSerializeFMUstate,
        Call::GetDirectionalDerivative,
        Call::SetRealInputDerivatives,
        Call::GetRealOutputDerivatives,
        Call::DoStep,
        Call::CancelStep,
        Call::GetStatus,
        Call::GetRealStatus,
        Call::GetIntegerStatus,
        Call::GetBooleanStatus,
        Call::GetStringStatus,
        Call::EnterEventMode,
        Call::NewDiscreteStates,
        Call::EnterContinuousTimeMode,
        Call::CompletedIntegratorStep,
        Call::SetTime,
        Call::SetContinuousStates,
        Call::GetDerivatives,
        Call::GetEventIndicators,
        Call::GetContinuousStates,
        Call::GetNominalsOfContinuousStates,
    ];
}

/// A row of the table: functions allowed in the same states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Row {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    FmuState,
    Derivatives,
    InputDerivatives,
    OutputDerivatives,
    DoStep,
    CancelStep,
    Status,
    /// Of Model Exchange, which this FMU does not provide.
    ModelExchange,
}

const INS: States = States::of(State::Instantiated);
const INI: States = States::of(State::InitializationMode);
const SC: States = States::of(State::StepMode);
const SF: States = States::of(State::StepFailed);
const TRM: States = States::of(State::Terminated);
const ERR: States = States::of(State::Error);
const FAT: States = States::of(State::Fatal);

/// Everything but `fatal`.
const RECOVERABLE: States = INS.or(INI).or(SC).or(SF).or(TRM).or(ERR);
/// Where variable values can be read (in stepFailed and error for diagnosis
/// only, as the standard says).
const READABLE: States = INI.or(SC).or(SF).or(TRM).or(ERR);

/// The table. `fmi2FreeInstance` is also allowed in `fatal`: the memory is ours
/// and a host must be able to release it.
const fn allowed_states(row: Row) -> States {
    match row {
        Row::SetDebugLogging | Row::Reset | Row::FmuState => RECOVERABLE,
        Row::FreeInstance => RECOVERABLE.or(FAT),
        Row::SetupExperiment | Row::EnterInitializationMode => INS,
        Row::ExitInitializationMode => INI,
        Row::Terminate => SC.or(SF),
        Row::Get | Row::Derivatives => READABLE,
        // Which variables may be set in which of these states is decided per
        // value by their causality and variability (crate::fmu::lifecycle).
        Row::Set | Row::InputDerivatives => INS.or(INI).or(SC),
        Row::OutputDerivatives => SC.or(SF).or(TRM).or(ERR),
        Row::DoStep => SC,
        // Only in stepInProgress, which this FMU never enters.
        Row::CancelStep => States::NONE,
        Row::Status => SC.or(SF).or(TRM),
        // Refused with their reason wherever the instance can still log.
        Row::ModelExchange => RECOVERABLE,
    }
}

/// The state's name in FMI 2.0.
pub fn state_name(state: State) -> &'static str {
    match state {
        State::Instantiated => "instantiated",
        State::InitializationMode => "initializationMode",
        State::StepMode => "stepComplete",
        State::EventMode => "Event Mode (of FMI 3.0 only)",
        State::StepFailed => "stepFailed",
        State::Terminated => "terminated",
        State::Error => "error",
        State::Fatal => "fatal",
    }
}

impl guard::Call for Call {
    type Row = Row;
    type Status = fmi2Status;
    const ERROR: fmi2Status = fmi2Error;

    fn entry(self) -> Entry<Row> {
        let (name, row) = match self {
            Call::SetDebugLogging => ("fmi2SetDebugLogging", Row::SetDebugLogging),
            Call::FreeInstance => ("fmi2FreeInstance", Row::FreeInstance),
            Call::SetupExperiment => ("fmi2SetupExperiment", Row::SetupExperiment),
            Call::EnterInitializationMode => {
                ("fmi2EnterInitializationMode", Row::EnterInitializationMode)
            }
            Call::ExitInitializationMode => {
                ("fmi2ExitInitializationMode", Row::ExitInitializationMode)
            }
            Call::Terminate => ("fmi2Terminate", Row::Terminate),
            Call::Reset => ("fmi2Reset", Row::Reset),
            Call::GetReal => ("fmi2GetReal", Row::Get),
            Call::GetInteger => ("fmi2GetInteger", Row::Get),
            Call::GetBoolean => ("fmi2GetBoolean", Row::Get),
            Call::GetString => ("fmi2GetString", Row::Get),
            Call::SetReal => ("fmi2SetReal", Row::Set),
            Call::SetInteger => ("fmi2SetInteger", Row::Set),
            Call::SetBoolean => ("fmi2SetBoolean", Row::Set),
            Call::SetString => ("fmi2SetString", Row::Set),
            Call::GetFMUstate => ("fmi2GetFMUstate", Row::FmuState),
            Call::SetFMUstate => ("fmi2SetFMUstate", Row::FmuState),
            Call::FreeFMUstate => ("fmi2FreeFMUstate", Row::FmuState),
            Call::SerializedFMUstateSize => ("fmi2SerializedFMUstateSize", Row::FmuState),
            Call::SerializeFMUstate => ("fmi2SerializeFMUstate", Row::FmuState),
            Call::DeSerializeFMUstate => ("fmi2DeSerializeFMUstate", Row::FmuState),
            Call::GetDirectionalDerivative => ("fmi2GetDirectionalDerivative", Row::Derivatives),
            Call::SetRealInputDerivatives => ("fmi2SetRealInputDerivatives", Row::InputDerivatives),
            Call::GetRealOutputDerivatives => {
                ("fmi2GetRealOutputDerivatives", Row::OutputDerivatives)
            }
            Call::DoStep => ("fmi2DoStep", Row::DoStep),
            Call::CancelStep => ("fmi2CancelStep", Row::CancelStep),
            Call::GetStatus => ("fmi2GetStatus", Row::Status),
            Call::GetRealStatus => ("fmi2GetRealStatus", Row::Status),
            Call::GetIntegerStatus => ("fmi2GetIntegerStatus", Row::Status),
            Call::GetBooleanStatus => ("fmi2GetBooleanStatus", Row::Status),
            Call::GetStringStatus => ("fmi2GetStringStatus", Row::Status),
            Call::EnterEventMode => ("fmi2EnterEventMode", Row::ModelExchange),
            Call::NewDiscreteStates => ("fmi2NewDiscreteStates", Row::ModelExchange),
            Call::EnterContinuousTimeMode => ("fmi2EnterContinuousTimeMode", Row::ModelExchange),
            Call::CompletedIntegratorStep => ("fmi2CompletedIntegratorStep", Row::ModelExchange),
            Call::SetTime => ("fmi2SetTime", Row::ModelExchange),
            Call::SetContinuousStates => ("fmi2SetContinuousStates", Row::ModelExchange),
            Call::GetDerivatives => ("fmi2GetDerivatives", Row::ModelExchange),
            Call::GetEventIndicators => ("fmi2GetEventIndicators", Row::ModelExchange),
            Call::GetContinuousStates => ("fmi2GetContinuousStates", Row::ModelExchange),
            Call::GetNominalsOfContinuousStates => {
                ("fmi2GetNominalsOfContinuousStates", Row::ModelExchange)
            }
        };
        Entry::new(name, row)
    }

    fn allowed_states(row: Row) -> States {
        allowed_states(row)
    }

    fn state_name(state: State) -> &'static str {
        state_name(state)
    }

    fn status(status: Status) -> fmi2Status {
        match status {
            Status::Ok => fmi2OK,
            Status::Warning => fmi2Warning,
            Status::Discard => fmi2Discard,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_after_initialization() {
        assert!(allowed(Call::DoStep, State::StepMode));
        for s in [
            State::Instantiated,
            State::InitializationMode,
            State::Terminated,
            State::Error,
        ] {
            assert!(!allowed(Call::DoStep, s));
        }
    }

    #[test]
    fn fatal_allows_only_free() {
        assert!(allowed(Call::FreeInstance, State::Fatal));
        assert!(!allowed(Call::Reset, State::Fatal));
        assert!(!allowed(Call::GetReal, State::Fatal));
    }

    #[test]
    fn error_allows_recovery() {
        for c in [
            Call::Reset,
            Call::SetFMUstate,
            Call::GetReal,
            Call::FreeInstance,
        ] {
            assert!(allowed(c, State::Error), "{c:?}");
        }
    }
}

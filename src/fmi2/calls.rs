//! FMI 2.0's co-simulation call table (standard, section 4.2.4): which
//! function may be called in which state. The states are the core's
//! ([`State`]); there is no stepCanceled or stepInProgress, since fmi2DoStep
//! always completes before it returns (canRunAsynchronuously = false).

use super::types::*;
use crate::fmu::{State, Status};
use crate::guard;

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
}

impl Call {
    /// Every function that acts on an instance.
    pub const ALL: [Call; 31] = [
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
    ];
}

const INS: u16 = State::Instantiated.bit();
const INI: u16 = State::InitializationMode.bit();
const SC: u16 = State::StepMode.bit();
const SF: u16 = State::StepFailed.bit();
const TRM: u16 = State::Terminated.bit();
const ERR: u16 = State::Error.bit();
const FAT: u16 = State::Fatal.bit();

/// Everything but `fatal`.
const RECOVERABLE: u16 = INS | INI | SC | SF | TRM | ERR;
/// Where variable values can be read (in stepFailed and error for diagnosis
/// only, as the standard says).
const READABLE: u16 = INI | SC | SF | TRM | ERR;

/// The table. `fmi2FreeInstance` is also allowed in `fatal`: the memory is ours
/// and a host must be able to release it.
const fn allowed_states(call: Call) -> u16 {
    match call {
        Call::SetDebugLogging => RECOVERABLE,
        Call::FreeInstance => RECOVERABLE | FAT,
        Call::SetupExperiment => INS,
        Call::EnterInitializationMode => INS,
        Call::ExitInitializationMode => INI,
        Call::Terminate => SC | SF,
        Call::Reset => RECOVERABLE,
        Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => READABLE,
        // Which variables may be set in which of these states is decided per
        // value by their causality and variability (crate::fmu::lifecycle).
        Call::SetReal | Call::SetInteger | Call::SetBoolean | Call::SetString => INS | INI | SC,
        Call::GetFMUstate
        | Call::SetFMUstate
        | Call::FreeFMUstate
        | Call::SerializedFMUstateSize
        | Call::SerializeFMUstate
        | Call::DeSerializeFMUstate => RECOVERABLE,
        Call::GetDirectionalDerivative => READABLE,
        Call::SetRealInputDerivatives => INS | INI | SC,
        Call::GetRealOutputDerivatives => SC | SF | TRM | ERR,
        Call::DoStep => SC,
        // Only in stepInProgress, which this FMU never enters.
        Call::CancelStep => 0,
        Call::GetStatus
        | Call::GetRealStatus
        | Call::GetIntegerStatus
        | Call::GetBooleanStatus
        | Call::GetStringStatus => SC | SF | TRM,
    }
}

/// Whether `call` is legal in `state`.
pub fn allowed(call: Call, state: State) -> bool {
    allowed_states(call) & state.bit() != 0
}

/// The state's name in FMI 2.0.
pub fn state_name(state: State) -> &'static str {
    match state {
        State::Instantiated => "instantiated",
        State::InitializationMode => "initializationMode",
        State::StepMode => "stepComplete",
        State::StepFailed => "stepFailed",
        State::Terminated => "terminated",
        State::Error => "error",
        State::Fatal => "fatal",
    }
}

impl guard::Call for Call {
    type Status = fmi2Status;
    const ERROR: fmi2Status = fmi2Error;

    fn name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::FreeInstance => "fmi2FreeInstance",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::GetReal => "fmi2GetReal",
            Call::GetInteger => "fmi2GetInteger",
            Call::GetBoolean => "fmi2GetBoolean",
            Call::GetString => "fmi2GetString",
            Call::SetReal => "fmi2SetReal",
            Call::SetInteger => "fmi2SetInteger",
            Call::SetBoolean => "fmi2SetBoolean",
            Call::SetString => "fmi2SetString",
            Call::GetFMUstate => "fmi2GetFMUstate",
            Call::SetFMUstate => "fmi2SetFMUstate",
            Call::FreeFMUstate => "fmi2FreeFMUstate",
            Call::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFMUstate => "fmi2SerializeFMUstate",
            Call::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus",
            Call::GetRealStatus => "fmi2GetRealStatus",
            Call::GetIntegerStatus => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus => "fmi2GetBooleanStatus",
            Call::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    fn allowed(self, state: State) -> bool {
        allowed(self, state)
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

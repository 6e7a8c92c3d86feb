//! The states of an instance, common to both ABIs, and which variables may be
//! set in which of them.
//!
//! Which *function* may be called in which state is each ABI's table
//! (`fmi2::calls`, `fmi3::calls`, both in the shape of `crate::guard::Call`);
//! the transitions are made by the core's
//! methods ([`super::Instance`]). Which *variable* may be set in a state is the
//! same for both standards and decided here only.

use super::interface::{Causality, Variability};

/// States of a co-simulation instance. There is no step in progress:
/// a step always completes before its call returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    /// FMI 2.0's stepComplete, FMI 3.0's Step Mode.
    StepMode,
    /// FMI 3.0's Event Mode of co-simulation, for a host that instantiated
    /// with Event Mode: inputs are set and outputs read at one instant, as
    /// between two steps, and no step is taken.
    EventMode,
    /// A step returned Discard (FMI 2.0's stepFailed).
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

impl State {
    /// Every state.
    pub const ALL: [State; 8] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepMode,
        State::EventMode,
        State::StepFailed,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];
}

/// Why a variable cannot be set now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NotSettable {
    /// Outputs (and anything but inputs and parameters) are never set.
    Causality(Causality),
    /// A fixed parameter after initialization.
    Fixed,
    /// Nothing can be set in this state.
    State,
}

/// Whether a variable of this causality and variability can be set in `state`
/// (FMI 2.0 section 4.2.4, FMI 3.0 section 4.2.1: inputs and tunable
/// parameters until the end of the simulation, in Step Mode as in Event Mode,
/// fixed parameters until the end of initialization).
pub fn settable(
    causality: Causality,
    variability: Variability,
    state: State,
) -> Result<(), NotSettable> {
    let before_steps = matches!(state, State::Instantiated | State::InitializationMode);
    let stepping = matches!(state, State::StepMode | State::EventMode);
    if !(before_steps || stepping) {
        return Err(NotSettable::State);
    }
    match (causality, variability) {
        (Causality::Input, _) => Ok(()),
        (Causality::Parameter, Variability::Tunable) => Ok(()),
        (Causality::Parameter, Variability::Fixed) if before_steps => Ok(()),
        (Causality::Parameter, Variability::Fixed) => Err(NotSettable::Fixed),
        (c @ Causality::Parameter, _)
        | (c @ Causality::CalculatedParameter, _)
        | (c @ Causality::Output, _)
        | (c @ Causality::Local, _)
        | (c @ Causality::Independent, _) => Err(NotSettable::Causality(c)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_parameters_only_before_the_steps() {
        let fixed = |s| settable(Causality::Parameter, Variability::Fixed, s);
        assert_eq!(fixed(State::Instantiated), Ok(()));
        assert_eq!(fixed(State::InitializationMode), Ok(()));
        assert_eq!(fixed(State::StepMode), Err(NotSettable::Fixed));
        assert_eq!(
            settable(Causality::Parameter, Variability::Tunable, State::StepMode),
            Ok(())
        );
        assert_eq!(
            settable(Causality::Output, Variability::Continuous, State::StepMode),
            Err(NotSettable::Causality(Causality::Output))
        );
        assert_eq!(
            settable(Causality::Input, Variability::Continuous, State::Terminated),
            Err(NotSettable::State)
        );
        assert_eq!(
            settable(Causality::Input, Variability::Continuous, State::EventMode),
            Ok(())
        );
        assert_eq!(
            settable(Causality::Parameter, Variability::Fixed, State::EventMode),
            Err(NotSettable::Fixed)
        );
    }
}

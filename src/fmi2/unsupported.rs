//! The Model Exchange functions of fmi2Functions.h. FMI 2.0 requires a
//! co-simulation FMU to export only the common and co-simulation functions,
//! but importers that resolve every function of the header when they load
//! the library (a missing one is an `undefined symbol`) then refuse the FMU.
//! These are exported so that such importers load it; each checks its
//! instance and call state like all others and refuses with fmi2Error and a
//! message that says why.
#![allow(non_snake_case)]

use super::calls::Call;
use super::types::*;
use crate::guard::run;

const CO_SIMULATION_ONLY: &str =
    "this FMU is co-simulation only: the Model Exchange functions are not supported";

/// The Model Exchange functions on an instance: `$name($extra args)`.
macro_rules! model_exchange_only {
    ($($function:ident($($arg:ident: $ty:ty),*) => $call:expr;)*) => {
        $(
            /// A Model Exchange function.
            ///
            /// # Safety
            /// `c` is NULL or a live instance.
            #[no_mangle]
            pub unsafe extern "C" fn $function(c: fmi2Component, $($arg: $ty),*) -> fmi2Status {
                unsafe { run(c, $call, |_| Err(CO_SIMULATION_ONLY.to_string())) }
            }
        )*
    };
}

model_exchange_only! {
    fmi2EnterEventMode() => Call::EnterEventMode;
    fmi2NewDiscreteStates(_fmi2eventInfo: *mut fmi2EventInfo) => Call::NewDiscreteStates;
    fmi2EnterContinuousTimeMode() => Call::EnterContinuousTimeMode;
    fmi2CompletedIntegratorStep(
        _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
        _enterEventMode: *mut fmi2Boolean,
        _terminateSimulation: *mut fmi2Boolean
    ) => Call::CompletedIntegratorStep;
    fmi2SetTime(_time: fmi2Real) => Call::SetTime;
    fmi2SetContinuousStates(_x: *const fmi2Real, _nx: usize) => Call::SetContinuousStates;
    fmi2GetDerivatives(_derivatives: *mut fmi2Real, _nx: usize) => Call::GetDerivatives;
    fmi2GetEventIndicators(_eventIndicators: *mut fmi2Real, _ni: usize)
        => Call::GetEventIndicators;
    fmi2GetContinuousStates(_x: *mut fmi2Real, _nx: usize) => Call::GetContinuousStates;
    fmi2GetNominalsOfContinuousStates(_x_nominal: *mut fmi2Real, _nx: usize)
        => Call::GetNominalsOfContinuousStates;
}

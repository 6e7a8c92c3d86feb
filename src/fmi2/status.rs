//! FMI 2.0's status queries (fmi2Get*Status), which FMI 3.0 has no
//! counterpart of: answered from the core's last step and time.

use super::calls::Call;
use super::types::*;
use crate::fmu::{Instance, Outcome, Status};
use crate::guard::Call as _;

const PENDING_STATUS: &std::ffi::CStr =
    c"no asynchronous step: fmi2DoStep completes before it returns";

/// A status kind the function does not report: a warning and Discard.
fn unavailable(inst: &Instance, call: Call, kind: fmi2StatusKind) -> Outcome {
    inst.log.warning(&format!(
        "{}: status kind {} is not available",
        call.name(),
        kind as i32
    ));
    Ok(Status::Discard)
}

pub fn status(inst: &mut Instance, kind: fmi2StatusKind, value: &mut fmi2Status) -> Outcome {
    if kind != fmi2DoStepStatus {
        return unavailable(inst, Call::GetStatus, kind);
    }
    *value = Call::status(inst.last_step());
    Ok(Status::Ok)
}

pub fn real_status(inst: &mut Instance, kind: fmi2StatusKind, value: &mut f64) -> Outcome {
    if kind != fmi2LastSuccessfulTime {
        return unavailable(inst, Call::GetRealStatus, kind);
    }
    *value = inst.time();
    Ok(Status::Ok)
}

pub fn integer_status(inst: &mut Instance, kind: fmi2StatusKind) -> Outcome {
    unavailable(inst, Call::GetIntegerStatus, kind)
}

/// The FMU never asks the master to stop.
pub fn boolean_status(
    inst: &mut Instance,
    kind: fmi2StatusKind,
    value: &mut fmi2Boolean,
) -> Outcome {
    if kind != fmi2Terminated {
        return unavailable(inst, Call::GetBooleanStatus, kind);
    }
    *value = fmi2False;
    Ok(Status::Ok)
}

pub fn string_status(inst: &mut Instance, kind: fmi2StatusKind, value: &mut fmi2String) -> Outcome {
    if kind != fmi2PendingStatus {
        return unavailable(inst, Call::GetStringStatus, kind);
    }
    *value = PENDING_STATUS.as_ptr();
    Ok(Status::Ok)
}

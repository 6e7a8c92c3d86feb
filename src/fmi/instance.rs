//! One FMU instance: the call state, the logger, the simulation and the FMU
//! states it handed out. Each public method implements one `fmi2*` function
//! after the boundary ([`super::exports`]) has checked the pointers and the
//! call state.

use super::logger::Logger;
use super::simulation::{Simulation, StepFailure, StepOutcome};
use super::snapshot::Snapshot;
use super::state_machine::State;
use super::types::*;
use std::os::raw::c_void;

/// Success statuses of a call; failures are `Err(message)` and become
/// fmi2Error at the boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
}

impl Status {
    pub fn code(self) -> fmi2Status {
        match self {
            Status::Ok => fmi2OK,
            Status::Warning => fmi2Warning,
            Status::Discard => fmi2Discard,
        }
    }
}

pub type Outcome = Result<Status, String>;

pub struct Instance {
    pub logger: Logger,
    pub state: State,
    simulation: Simulation,
    /// FMU states created by this instance and not yet freed; only these are
    /// accepted back, so a foreign pointer is refused instead of dereferenced.
    snapshots: Vec<*mut Snapshot>,
    last_step: fmi2Status,
}

const PENDING_STATUS: &std::ffi::CStr =
    c"no asynchronous step: fmi2DoStep completes before it returns";

impl Drop for Instance {
    fn drop(&mut self) {
        for p in self.snapshots.drain(..) {
            // SAFETY: every pointer in the list came from Box::into_raw and was
            // removed from the list when freed.
            drop(unsafe { Box::from_raw(p) });
        }
    }
}

impl Instance {
    pub fn new(logger: Logger) -> Result<Instance, String> {
        Ok(Instance {
            logger,
            state: State::Instantiated,
            simulation: Simulation::new()?,
            snapshots: Vec::new(),
            last_step: fmi2OK,
        })
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Outcome {
        self.logger.set_debug_logging(on, categories)?;
        Ok(Status::Ok)
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Outcome {
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(format!("stopTime = {stop} is before startTime = {start}"));
            }
        }
        match self.simulation.setup_experiment(tolerance, start)? {
            Some(note) => {
                self.logger.warning(&note);
                Ok(Status::Warning)
            }
            None => Ok(Status::Ok),
        }
    }

    pub fn enter_initialization_mode(&mut self) -> Outcome {
        self.state = State::InitializationMode;
        Ok(Status::Ok)
    }

    pub fn exit_initialization_mode(&mut self) -> Outcome {
        let outcome = self.simulation.exit_initialization(&self.logger)?;
        self.state = State::StepComplete;
        Ok(match outcome {
            StepOutcome::Ok => Status::Ok,
            StepOutcome::Saturated => Status::Warning,
        })
    }

    pub fn terminate(&mut self) -> Outcome {
        self.state = State::Terminated;
        Ok(Status::Ok)
    }

    /// Back to the start values, as if just instantiated; FMU states already
    /// handed out stay valid.
    pub fn reset(&mut self) -> Outcome {
        self.simulation = Simulation::new()?;
        self.state = State::Instantiated;
        self.last_step = fmi2OK;
        Ok(Status::Ok)
    }

    pub fn get_real(&mut self, refs: &[u32], values: &mut [f64]) -> Outcome {
        for (r, v) in refs.iter().zip(values.iter_mut()) {
            *v = self.simulation.get_real(*r)?;
        }
        Ok(Status::Ok)
    }

    pub fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Outcome {
        self.simulation.set_reals(refs, values)?;
        Ok(Status::Ok)
    }

    pub fn get_integer(&mut self, refs: &[u32], values: &mut [i32]) -> Outcome {
        for (r, v) in refs.iter().zip(values.iter_mut()) {
            *v = self.simulation.get_integer(*r)?;
        }
        Ok(Status::Ok)
    }

    pub fn set_integer(&mut self, refs: &[u32], values: &[i32]) -> Outcome {
        self.simulation.set_integers(refs, values)?;
        Ok(Status::Ok)
    }

    pub fn get_boolean(&mut self, refs: &[u32], values: &mut [fmi2Boolean]) -> Outcome {
        for (r, v) in refs.iter().zip(values.iter_mut()) {
            *v = if self.simulation.get_boolean(*r)? {
                fmi2True
            } else {
                fmi2False
            };
        }
        Ok(Status::Ok)
    }

    pub fn set_boolean(&mut self, refs: &[u32], values: &[fmi2Boolean]) -> Outcome {
        let values: Vec<bool> = values.iter().map(|&b| b != fmi2False).collect();
        self.simulation.set_booleans(refs, &values)?;
        Ok(Status::Ok)
    }

    /// The FMU has no String variables: any value reference is unknown.
    pub fn get_string(&mut self, refs: &[u32]) -> Outcome {
        match refs.first() {
            Some(r) => Err(no_string(*r)),
            None => Ok(Status::Ok),
        }
    }

    pub fn set_string(&mut self, refs: &[u32]) -> Outcome {
        self.get_string(refs)
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            state: self.state,
            simulation: self.simulation.clone(),
        }
    }

    fn owned(&self, p: fmi2FMUstate) -> Result<*mut Snapshot, String> {
        let p = p as *mut Snapshot;
        if self.snapshots.contains(&p) {
            Ok(p)
        } else {
            Err(format!(
                "FMU state {p:?} was not created by this instance or was freed"
            ))
        }
    }

    /// A non-NULL `*state` that this instance created is overwritten in place;
    /// NULL gets a new FMU state.
    pub fn get_fmu_state(&mut self, state: &mut fmi2FMUstate) -> Outcome {
        self.store(state, self.snapshot())
    }

    fn store(&mut self, state: &mut fmi2FMUstate, snapshot: Snapshot) -> Outcome {
        if state.is_null() {
            let p = Box::into_raw(Box::new(snapshot));
            self.snapshots.push(p);
            *state = p as *mut c_void;
        } else {
            let p = self.owned(*state)?;
            // SAFETY: p is a live snapshot owned by this instance.
            unsafe { *p = snapshot };
        }
        Ok(Status::Ok)
    }

    pub fn set_fmu_state(&mut self, state: fmi2FMUstate) -> Outcome {
        let p = self.owned(state)?;
        // SAFETY: p is a live snapshot owned by this instance.
        let snapshot = unsafe { (*p).clone() };
        self.state = snapshot.state;
        self.simulation = snapshot.simulation;
        Ok(Status::Ok)
    }

    /// Frees `*state` and sets it to NULL; NULL is a no-op.
    pub fn free_fmu_state(&mut self, state: &mut fmi2FMUstate) -> Outcome {
        if state.is_null() {
            return Ok(Status::Ok);
        }
        let p = self.owned(*state)?;
        self.snapshots.retain(|&q| q != p);
        // SAFETY: p came from Box::into_raw and is now out of the list.
        drop(unsafe { Box::from_raw(p) });
        *state = std::ptr::null_mut();
        Ok(Status::Ok)
    }

    fn serialized(&self, state: fmi2FMUstate) -> Result<Vec<u8>, String> {
        let p = self.owned(state)?;
        // SAFETY: p is a live snapshot owned by this instance.
        unsafe { (*p).serialize() }
    }

    pub fn serialized_fmu_state_size(&mut self, state: fmi2FMUstate, size: &mut usize) -> Outcome {
        *size = self.serialized(state)?.len();
        Ok(Status::Ok)
    }

    pub fn serialize_fmu_state(&mut self, state: fmi2FMUstate, buffer: &mut [u8]) -> Outcome {
        let bytes = self.serialized(state)?;
        if buffer.len() != bytes.len() {
            return Err(format!(
                "buffer size {} is not the serialized size {} (see fmi2SerializedFMUstateSize)",
                buffer.len(),
                bytes.len()
            ));
        }
        buffer.copy_from_slice(&bytes);
        Ok(Status::Ok)
    }

    pub fn deserialize_fmu_state(&mut self, bytes: &[u8], state: &mut fmi2FMUstate) -> Outcome {
        let snapshot = Snapshot::deserialize(bytes)?;
        self.store(state, snapshot)
    }

    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Outcome {
        for (u, out) in unknowns.iter().zip(dv_unknown.iter_mut()) {
            let mut sum = 0.0;
            for (k, dk) in knowns.iter().zip(dv_known) {
                sum += self.simulation.partial_derivative(*u, *k)? * dk;
            }
            *out = sum;
        }
        Ok(Status::Ok)
    }

    pub fn set_real_input_derivatives(
        &mut self,
        refs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Outcome {
        self.simulation
            .set_input_derivatives(refs, orders, values)?;
        Ok(Status::Ok)
    }

    pub fn get_real_output_derivatives(
        &mut self,
        refs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Outcome {
        for ((r, o), v) in refs.iter().zip(orders).zip(values.iter_mut()) {
            *v = self.simulation.output_derivative(*r, *o)?;
        }
        Ok(Status::Ok)
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        let status = match self.simulation.do_step(t, h, &self.logger) {
            Ok(StepOutcome::Ok) => Status::Ok,
            Ok(StepOutcome::Saturated) => Status::Warning,
            Err(StepFailure::Refused(msg)) => return Err(msg),
            Err(StepFailure::Failed(msg)) => {
                self.logger.warning(&format!(
                    "fmi2DoStep: step from t = {t} not taken, nothing committed: {msg}"
                ));
                self.state = State::StepFailed;
                Status::Discard
            }
        };
        self.last_step = status.code();
        Ok(status)
    }

    /// Not reachable through the call table (there is never a step in
    /// progress); kept so that every function has its method.
    pub fn cancel_step(&mut self) -> Outcome {
        Err("no asynchronous step is in progress".into())
    }

    fn unavailable(&self, function: &str, kind: fmi2StatusKind) -> Outcome {
        self.logger.warning(&format!(
            "{function}: status kind {} is not available",
            kind as i32
        ));
        Ok(Status::Discard)
    }

    pub fn get_status(&mut self, kind: fmi2StatusKind, value: &mut fmi2Status) -> Outcome {
        if kind != fmi2DoStepStatus {
            return self.unavailable("fmi2GetStatus", kind);
        }
        *value = self.last_step;
        Ok(Status::Ok)
    }

    pub fn get_real_status(&mut self, kind: fmi2StatusKind, value: &mut f64) -> Outcome {
        if kind != fmi2LastSuccessfulTime {
            return self.unavailable("fmi2GetRealStatus", kind);
        }
        *value = self.simulation.time();
        Ok(Status::Ok)
    }

    pub fn get_integer_status(&mut self, kind: fmi2StatusKind, _value: &mut i32) -> Outcome {
        self.unavailable("fmi2GetIntegerStatus", kind)
    }

    /// The FMU never asks the master to stop.
    pub fn get_boolean_status(&mut self, kind: fmi2StatusKind, value: &mut fmi2Boolean) -> Outcome {
        if kind != fmi2Terminated {
            return self.unavailable("fmi2GetBooleanStatus", kind);
        }
        *value = fmi2False;
        Ok(Status::Ok)
    }

    pub fn get_string_status(&mut self, kind: fmi2StatusKind, value: &mut fmi2String) -> Outcome {
        if kind != fmi2PendingStatus {
            return self.unavailable("fmi2GetStringStatus", kind);
        }
        *value = PENDING_STATUS.as_ptr();
        Ok(Status::Ok)
    }
}

fn no_string(r: u32) -> String {
    match super::model_description::name_of(r) {
        Some(name) => {
            format!("value reference {r} ({name}) is not a String variable (the FMU has none)")
        }
        None => format!("unknown value reference {r} (the FMU has no String variables)"),
    }
}

//! One FMU instance, whatever the ABI: the call state, the log, the simulation
//! and the FMU states it handed out. Each public method is one operation of
//! the standards (FMI 2.0 and 3.0 call the same one where they mean the same
//! thing) and runs after the ABI's guard (`crate::guard::run`) has checked the
//! pointers and that the call is legal in the current state.

use super::interface::{name_of, DependencyKind, GUID, INITIAL_DEPENDENCIES, OUTPUT_DEPENDENCIES};
use super::lifecycle::State;
use super::log::Log;
use super::notices::Notices;
use super::parameters::ToleranceNote;
use super::simulation::Simulation;
use super::state_format::Snapshot;
use super::stepping::StepFailure;
use super::variables::none_of_type;
use std::os::raw::c_void;

/// The status of a call that was carried out; a call that was not is an
/// `Err(message)` and becomes the ABI's error status at the guard. Discard
/// is a call carried out whose result the host must not use: a step not taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
}

pub type Outcome = Result<Status, String>;

/// What a step reports besides its status (fmi3DoStep's out-arguments): this
/// FMU has no events, never asks to terminate and never returns early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    pub status: Status,
    /// The end of the last step taken: `t + h`, or `t` when it was discarded.
    pub last_successful_time: f64,
}

pub struct Instance {
    pub log: Log,
    pub state: State,
    /// The ABI function being called, for messages (set by the guard).
    pub function: &'static str,
    simulation: Simulation,
    /// FMU states created by this instance and not yet freed; only these are
    /// accepted back, so a foreign pointer is refused instead of dereferenced.
    snapshots: Vec<*mut Snapshot>,
    last_step: Status,
    /// The host steps with Event Mode (FMI 3.0's `eventModeUsed`): after
    /// initialization and whenever it asks, the instance is in Event Mode
    /// between steps. An instantiation argument: a reset keeps it.
    event_mode_used: bool,
}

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
    /// A new instance at the start values, or `None` after logging why not
    /// (`function` names the ABI's instantiate function in the message).
    /// `instance_name` and `token` are as the host passed them, or why they
    /// could not be read; `token_argument` is the token's name in the ABI
    /// (fmuGUID, instantiationToken). The token must be the model
    /// description's GUID, which is also FMI 3.0's instantiationToken.
    pub fn create(
        function: &'static str,
        instance_name: Result<&str, String>,
        token: Result<&str, String>,
        token_argument: &str,
        log: Log,
    ) -> Option<Instance> {
        let refuse = |msg: &str| {
            log.error(&format!("{function}: {msg}"));
            None
        };
        match instance_name {
            Err(e) => return refuse(&e),
            Ok("") => return refuse("instanceName is empty"),
            Ok(_) => {}
        }
        match token {
            Err(e) => return refuse(&e),
            Ok(g) if g != GUID => {
                return refuse(&format!(
                    "{token_argument} {g} does not match this binary's GUID {GUID}: the model \
                     description and the binary are from different builds"
                ))
            }
            Ok(_) => {}
        }
        match Simulation::new() {
            Ok(simulation) => Some(Instance {
                log,
                state: State::Instantiated,
                function,
                simulation,
                snapshots: Vec::new(),
                last_step: Status::Ok,
                event_mode_used: false,
            }),
            Err(e) => refuse(&e),
        }
    }

    /// Logs the failure of the current call and enters state error, from which
    /// resetting, restoring an FMU state, reading variables and freeing remain
    /// possible.
    pub fn fail(&mut self, message: &str) {
        self.log.error(&format!("{}: {message}", self.function));
        if self.state != State::Fatal {
            self.state = State::Error;
        }
    }

    #[inline(always)]
    fn report(&self, notices: Notices) -> Status {
        if notices.is_empty() {
            return Status::Ok;
        }
        self.log_notices(notices)
    }

    #[inline(never)]
    #[cold]
    fn log_notices(&self, notices: Notices) -> Status {
        let mut status = Status::Ok;
        for n in self.simulation.notices(notices) {
            if n.is_warning() {
                self.log.warning(&n.text());
                status = Status::Warning;
            } else {
                self.log.event(&n.text());
            }
        }
        status
    }

    /// The host will use Event Mode (an instantiation argument).
    pub fn use_event_mode(&mut self) {
        self.event_mode_used = true;
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Outcome {
        self.log.set_debug_logging(on, categories)?;
        Ok(Status::Ok)
    }

    /// The experiment: tolerance, start and stop time (fmi2SetupExperiment;
    /// the arguments of fmi3EnterInitializationMode).
    pub fn setup(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Outcome {
        match self.simulation.setup(tolerance, start, stop)? {
            Some(ToleranceNote::Clamped(note)) => {
                self.log.warning(&note);
                Ok(Status::Warning)
            }
            Some(ToleranceNote::Looser(note)) => {
                self.log.event(&note);
                Ok(Status::Ok)
            }
            None => Ok(Status::Ok),
        }
    }

    pub fn enter_initialization(&mut self) -> Outcome {
        self.state = State::InitializationMode;
        Ok(Status::Ok)
    }

    /// Into Step Mode, or into Event Mode for a host that uses it.
    pub fn exit_initialization(&mut self) -> Outcome {
        let notices = self.simulation.exit_initialization()?;
        self.state = self.between_steps();
        Ok(self.report(notices))
    }

    /// Where the instance waits between steps: Event Mode for a host that
    /// uses it, else Step Mode.
    fn between_steps(&self) -> State {
        if self.event_mode_used {
            State::EventMode
        } else {
            State::StepMode
        }
    }

    /// From Step Mode into Event Mode at the current communication point.
    /// Nothing is committed: in Event Mode inputs are set and outputs read as
    /// between two steps, evaluated from the committed state.
    pub fn enter_event_mode(&mut self) -> Outcome {
        if !self.event_mode_used {
            return Err(
                "Event Mode is not used: the instance was created with eventModeUsed = false"
                    .into(),
            );
        }
        self.state = State::EventMode;
        Ok(Status::Ok)
    }

    /// The discrete-state update of Event Mode: this FMU has no discrete
    /// states, clocks or time events, so nothing changes and no further
    /// update is needed.
    pub fn update_discrete_states(&mut self) -> Outcome {
        Ok(Status::Ok)
    }

    /// From Event Mode back into Step Mode.
    pub fn enter_step_mode(&mut self) -> Outcome {
        self.state = State::StepMode;
        Ok(Status::Ok)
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
        self.last_step = Status::Ok;
        Ok(Status::Ok)
    }

    pub fn get_reals(&mut self, refs: &[u32], values: &mut [f64], accessed_as: &str) -> Outcome {
        self.simulation.get_reals(refs, values, accessed_as)?;
        Ok(Status::Ok)
    }

    pub fn set_reals(&mut self, refs: &[u32], values: &[f64], accessed_as: &str) -> Outcome {
        self.simulation
            .set_reals(refs, values, self.state, accessed_as)?;
        Ok(Status::Ok)
    }

    pub fn get_enumerations<T: From<i32>>(
        &mut self,
        refs: &[u32],
        values: &mut [T],
        accessed_as: &str,
    ) -> Outcome {
        for (r, v) in refs.iter().zip(values.iter_mut()) {
            *v = T::from(self.simulation.get_enumeration(*r, accessed_as)?);
        }
        Ok(Status::Ok)
    }

    pub fn set_enumerations<T: Copy + Into<i64>>(
        &mut self,
        refs: &[u32],
        values: &[T],
        accessed_as: &str,
    ) -> Outcome {
        let values: Vec<i64> = values.iter().map(|&x| x.into()).collect();
        self.simulation
            .set_enumerations(refs, &values, self.state, accessed_as)?;
        Ok(Status::Ok)
    }

    /// `as_abi` turns a boolean into the ABI's representation.
    pub fn get_booleans<T>(
        &mut self,
        refs: &[u32],
        values: &mut [T],
        as_abi: impl Fn(bool) -> T,
    ) -> Outcome {
        for (r, v) in refs.iter().zip(values.iter_mut()) {
            *v = as_abi(self.simulation.get_boolean(*r)?);
        }
        Ok(Status::Ok)
    }

    pub fn set_booleans(&mut self, refs: &[u32], values: &[bool]) -> Outcome {
        self.simulation.set_booleans(refs, values, self.state)?;
        Ok(Status::Ok)
    }

    /// Get or set of a type `ty` the FMU has no variables of (String, and in
    /// FMI 3.0 Float32, the integer types but Int64, Binary, Clock): any value
    /// reference is refused.
    pub fn absent(&mut self, refs: &[u32], ty: &str) -> Outcome {
        match refs.first() {
            Some(r) => Err(none_of_type(*r, ty)),
            None => Ok(Status::Ok),
        }
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            state: self.state,
            simulation: self.simulation.clone(),
        }
    }

    fn owned(&self, p: *mut c_void) -> Result<*mut Snapshot, String> {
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
    pub fn get_fmu_state(&mut self, state: &mut *mut c_void) -> Outcome {
        self.store(state, self.snapshot())
    }

    fn store(&mut self, state: &mut *mut c_void, snapshot: Snapshot) -> Outcome {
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

    /// The call state is the saved one, except that a state saved in Event
    /// Mode restores into Step Mode in an instance whose host does not use
    /// Event Mode (the same point of the simulation: Event Mode commits
    /// nothing), since that host could not leave Event Mode.
    pub fn set_fmu_state(&mut self, state: *mut c_void) -> Outcome {
        let p = self.owned(state)?;
        // SAFETY: p is a live snapshot owned by this instance.
        let snapshot = unsafe { (*p).clone() };
        self.state = match snapshot.state {
            State::EventMode if !self.event_mode_used => State::StepMode,
            saved => saved,
        };
        self.simulation = snapshot.simulation;
        Ok(Status::Ok)
    }

    /// Frees `*state` and sets it to NULL; NULL is a no-op.
    pub fn free_fmu_state(&mut self, state: &mut *mut c_void) -> Outcome {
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

    fn serialized(&self, state: *mut c_void) -> Result<Vec<u8>, String> {
        let p = self.owned(state)?;
        // SAFETY: p is a live snapshot owned by this instance.
        unsafe { (*p).serialize() }
    }

    pub fn serialized_fmu_state_size(&mut self, state: *mut c_void, size: &mut usize) -> Outcome {
        *size = self.serialized(state)?.len();
        Ok(Status::Ok)
    }

    /// `size_function` names the ABI's size query in the message of a wrong
    /// buffer size.
    pub fn serialize_fmu_state(
        &mut self,
        state: *mut c_void,
        buffer: &mut [u8],
        size_function: &str,
    ) -> Outcome {
        let bytes = self.serialized(state)?;
        if buffer.len() != bytes.len() {
            return Err(format!(
                "buffer size {} is not the serialized size {} (see {size_function})",
                buffer.len(),
                bytes.len()
            ));
        }
        buffer.copy_from_slice(&bytes);
        Ok(Status::Ok)
    }

    pub fn deserialize_fmu_state(&mut self, bytes: &[u8], state: &mut *mut c_void) -> Outcome {
        let snapshot = Snapshot::deserialize(bytes)?;
        self.store(state, snapshot)
    }

    /// `dv_unknown = J * dv_known`, J the Jacobian of the unknowns (outputs)
    /// by the knowns (inputs).
    pub fn directional_derivative(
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

    /// `dv_known = J^T * dv_unknown` (FMI 3.0's adjoint derivative).
    pub fn adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_unknown: &[f64],
        dv_known: &mut [f64],
    ) -> Outcome {
        for (k, out) in knowns.iter().zip(dv_known.iter_mut()) {
            let mut sum = 0.0;
            for (u, du) in unknowns.iter().zip(dv_unknown) {
                sum += self.simulation.partial_derivative(*u, *k)? * du;
            }
            *out = sum;
        }
        Ok(Status::Ok)
    }

    pub fn set_input_derivatives(
        &mut self,
        refs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Outcome {
        self.simulation
            .set_input_derivatives(refs, orders, values)?;
        Ok(Status::Ok)
    }

    pub fn output_derivatives(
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

    /// A communication step. A step that could not be integrated is
    /// discarded: nothing committed, state step failed, status Discard.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepReport, String> {
        let status = match self.simulation.do_step(t, h) {
            Ok(notices) => self.report(notices),
            Err(StepFailure::Refused(msg)) => return Err(msg),
            Err(StepFailure::Failed(msg)) => {
                self.log.warning(&format!(
                    "{}: step from t = {t} not taken, nothing committed: {msg}",
                    self.function
                ));
                self.state = State::StepFailed;
                Status::Discard
            }
        };
        self.last_step = status;
        Ok(StepReport {
            status,
            last_successful_time: self.simulation.time(),
        })
    }

    /// What the variable `vr` depends on, from the model description: its
    /// initial unknowns until initialization ends, its outputs after. Inputs,
    /// parameters and the time depend on nothing.
    pub fn dependencies(&self, vr: u32) -> Result<&'static [(u32, DependencyKind)], String> {
        if name_of(vr).is_none() {
            return Err(format!("unknown value reference {vr}"));
        }
        let list = if self.simulation.is_initialized() {
            OUTPUT_DEPENDENCIES
        } else {
            INITIAL_DEPENDENCIES
        };
        Ok(list
            .iter()
            .find(|(unknown, _)| *unknown == vr)
            .map_or(&[][..], |(_, on)| *on))
    }

    /// The status of the last step (fmi2GetStatus).
    pub fn last_step(&self) -> Status {
        self.last_step
    }

    /// The end of the last step taken (the start time before the first).
    pub fn time(&self) -> f64 {
        self.simulation.time()
    }
}

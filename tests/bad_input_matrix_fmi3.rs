//! The bad-input matrix of the FMI 3.0 ABI: one case per row with the exact
//! status and (a substring of) the message the call logs, a NULL instance for
//! every function, and every function in every state against the standard's
//! table (FMI 3.0, sections 2.3 and 4.2) transcribed independently below.
//! `docs/bad-input-matrix-fmi3.md` is generated from it and checked against it
//! (`UPDATE_BAD_INPUT_MATRIX=1 cargo test --test bad_input_matrix_fmi3`).
//!
//! What the core does with values is the same for both ABIs and tabulated in
//! full by the FMI 2.0 matrix; the rows here are those of FMI 3.0's own
//! arguments and functions, and a sample of the shared ones.

mod common;

use common::fmi3::Fmu3;
use common::Message;
use jiles_atherton::fmi3::calls::{self, allowed, state_name, Call, Row};
use jiles_atherton::fmi3::exports::*;
use jiles_atherton::fmi3::types::*;
use jiles_atherton::fmi3::unsupported::*;
use jiles_atherton::fmu::interface::{vr, GUID};
use jiles_atherton::fmu::State;
use std::ptr::{null, null_mut};

#[derive(Clone, Copy, Debug)]
enum Start {
    Instantiated,
    StepMode,
    /// Step Mode of an instance created with `eventModeUsed = true`.
    StepModeWithEvents,
    EventMode,
}

impl Start {
    fn name(self) -> &'static str {
        match self {
            Start::Instantiated => "Instantiated",
            Start::StepMode => "Step Mode",
            Start::StepModeWithEvents => "Step Mode (eventModeUsed)",
            Start::EventMode => "Event Mode",
        }
    }
}

struct Case {
    function: &'static str,
    argument: &'static str,
    situation: &'static str,
    start: Start,
    status: fmi3Status,
    message: &'static str,
    run: fn(&Fmu3) -> fmi3Status,
}

macro_rules! case {
    ($f:expr, $a:expr, $s:expr, $start:ident, $st:expr, $m:expr, $run:expr) => {
        Case {
            function: $f,
            argument: $a,
            situation: $s,
            start: Start::$start,
            status: $st,
            message: $m,
            run: $run,
        }
    };
}

fn status_name(s: fmi3Status) -> &'static str {
    [
        "fmi3OK",
        "fmi3Warning",
        "fmi3Discard",
        "fmi3Error",
        "fmi3Fatal",
    ]
    .get(s as usize)
    .copied()
    .unwrap_or("?")
}

/// fmi3InstantiateCoSimulation with the recording logger of `f`: fmi3OK for an
/// instance (freed again), fmi3Error for NULL.
fn instantiate(
    f: &Fmu3,
    name: Option<&std::ffi::CStr>,
    token: Option<&std::ffi::CStr>,
    event_mode: bool,
    n_intermediate: usize,
) -> fmi3Status {
    let vrs = [vr::M; 2];
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            name.map_or(null(), |n| n.as_ptr()),
            token.map_or(null(), |t| t.as_ptr()),
            null(),
            false,
            true,
            event_mode,
            false,
            vrs.as_ptr(),
            n_intermediate,
            &*f.log as *const _ as *mut _,
            common::fmi3::recording_logger(),
            None,
        )
    };
    if c.is_null() {
        fmi3Error
    } else {
        unsafe { fmi3FreeInstance(c) };
        fmi3OK
    }
}

fn guid() -> std::ffi::CString {
    std::ffi::CString::new(GUID).unwrap_or_default()
}

fn cases() -> Vec<Case> {
    vec![
        case!("fmi3InstantiateCoSimulation", "instanceName", "NULL", Instantiated, fmi3Error, "instanceName is NULL", |f| instantiate(f, None, Some(&guid()), false, 0)),
        case!("fmi3InstantiateCoSimulation", "instanceName", "empty", Instantiated, fmi3Error, "instanceName is empty", |f| instantiate(f, Some(c""), Some(&guid()), false, 0)),
        case!("fmi3InstantiateCoSimulation", "instantiationToken", "NULL", Instantiated, fmi3Error, "instantiationToken is NULL", |f| instantiate(f, Some(c"x"), None, false, 0)),
        case!("fmi3InstantiateCoSimulation", "instantiationToken", "another model's", Instantiated, fmi3Error, "instantiationToken {0} does not match this binary's GUID", |f| instantiate(f, Some(c"x"), Some(c"{0}"), false, 0)),
        case!("fmi3InstantiateCoSimulation", "eventModeUsed", "true: an instance with Event Mode", Instantiated, fmi3OK, "", |f| instantiate(f, Some(c"x"), Some(&guid()), true, 0)),
        case!("fmi3InstantiateCoSimulation", "requiredIntermediateVariables", "2 (no intermediate update)", Instantiated, fmi3Error, "2 required intermediate variables, but this FMU provides no intermediate update", |f| instantiate(f, Some(c"x"), Some(&guid()), false, 2)),
        case!("fmi3InstantiateCoSimulation", "logMessage", "NULL: a silent instance", Instantiated, fmi3OK, "", |_| { let g = guid(); let c = unsafe { fmi3InstantiateCoSimulation(c"x".as_ptr(), g.as_ptr(), null(), false, true, false, false, null(), 0, null_mut(), None, None) }; if c.is_null() { fmi3Error } else { unsafe { fmi3FreeInstance(c) }; fmi3OK } }),
        case!("fmi3InstantiateModelExchange", "(all)", "Model Exchange", Instantiated, fmi3Error, "fmi3InstantiateModelExchange: Model Exchange is not supported: this FMU is co-simulation only", |f| { let g = guid(); let c = unsafe { fmi3InstantiateModelExchange(c"x".as_ptr(), g.as_ptr(), null(), false, true, &*f.log as *const _ as *mut _, common::fmi3::recording_logger()) }; if c.is_null() { fmi3Error } else { fmi3OK } }),
        case!("fmi3InstantiateScheduledExecution", "(all)", "Scheduled Execution", Instantiated, fmi3Error, "Scheduled Execution is not supported: this FMU is co-simulation only", |f| { let g = guid(); let c = unsafe { fmi3InstantiateScheduledExecution(c"x".as_ptr(), g.as_ptr(), null(), false, true, &*f.log as *const _ as *mut _, common::fmi3::recording_logger(), None, None, None) }; if c.is_null() { fmi3Error } else { fmi3OK } }),
        case!("fmi3EnterInitializationMode", "tolerance", "NaN (defined)", Instantiated, fmi3Error, "fmi3EnterInitializationMode: tolerance = NaN: must be finite and > 0", |f| unsafe { fmi3EnterInitializationMode(f.c, true, f64::NAN, 0.0, false, 0.0) }),
        case!("fmi3EnterInitializationMode", "tolerance", "1e-4 (looser than the parameter, which applies)", Instantiated, fmi3OK, "", |f| unsafe { fmi3EnterInitializationMode(f.c, true, 1e-4, 0.0, false, 0.0) }),
        case!("fmi3EnterInitializationMode", "tolerance", "1e-300 (clamped)", Instantiated, fmi3Warning, "tolerance 1e-300 is below the integrator's range; using 1e-14", |f| unsafe { fmi3EnterInitializationMode(f.c, true, 1e-300, 0.0, false, 0.0) }),
        case!("fmi3EnterInitializationMode", "startTime", "NaN", Instantiated, fmi3Error, "startTime = NaN is not finite", |f| unsafe { fmi3EnterInitializationMode(f.c, false, 0.0, f64::NAN, false, 0.0) }),
        case!("fmi3EnterInitializationMode", "stopTime", "before startTime", Instantiated, fmi3Error, "stopTime = 1 is before startTime = 2", |f| unsafe { fmi3EnterInitializationMode(f.c, false, 0.0, 2.0, true, 1.0) }),
        case!("fmi3GetFloat64", "valueReferences", "NULL with nValueReferences = 1", StepMode, fmi3Error, "fmi3GetFloat64: valueReferences is NULL", |f| { let mut x = 0.0; unsafe { fmi3GetFloat64(f.c, null(), 1, &mut x, 1) } }),
        case!("fmi3GetFloat64", "values", "NULL", StepMode, fmi3Error, "fmi3GetFloat64: values is NULL", |f| { let r = vr::M; unsafe { fmi3GetFloat64(f.c, &r, 1, null_mut(), 1) } }),
        case!("fmi3GetFloat64", "nValues", "2 for one value reference", StepMode, fmi3Error, "nValues = 2 for 1 value references: every variable of this FMU is a scalar", |f| { let r = vr::M; let mut x = [0.0; 2]; unsafe { fmi3GetFloat64(f.c, &r, 1, x.as_mut_ptr(), 2) } }),
        case!("fmi3GetFloat64", "valueReferences", "99 (unknown)", StepMode, fmi3Error, "fmi3GetFloat64: unknown value reference 99", |f| f.get_float64(99).0),
        case!("fmi3GetFloat64", "valueReferences", "12 (series: a Boolean)", StepMode, fmi3Error, "value reference 12 (series) is not a Float64 variable", |f| f.get_float64(vr::SERIES).0),
        case!("fmi3GetFloat64", "valueReferences", "0 (time)", StepMode, fmi3OK, "", |f| f.get_float64(0).0),
        case!("fmi3GetFloat64", "valueReferences", "the start values, before initialization", Instantiated, fmi3OK, "", |f| f.get_float64(vr::MS).0),
        case!("fmi3SetFloat64", "values", "u_d = NaN", StepMode, fmi3Error, "fmi3SetFloat64: input u_d = NaN: inputs must be finite", |f| f.set_float64(&[vr::U_D], &[f64::NAN])),
        case!("fmi3SetFloat64", "values", "k = 0", StepMode, fmi3Error, "fmi3SetFloat64: invalid parameter k = 0: must satisfy finite and k > 0", |f| f.set_float64(&[vr::K], &[0.0])),
        case!("fmi3SetFloat64", "values", "B = -Inf", StepMode, fmi3Error, "fmi3SetFloat64: input B = -inf: inputs must be finite", |f| f.set_float64(&[vr::B], &[f64::NEG_INFINITY])),
        case!("fmi3SetFloat64", "values", "sigma = -1", StepMode, fmi3Error, "fmi3SetFloat64: invalid parameter sigma = -1: must satisfy finite and sigma >= 0", |f| f.set_float64(&[vr::SIGMA], &[-1.0])),
        case!("fmi3DoStep", "T", "a temperature at which Ms(T) <= 0: the step fails, nothing committed", StepMode, fmi3Discard, "at T = 1293.15 K: invalid parameter Ms", |f| { f.set_float64(&[vr::MS_T, vr::T_INPUT], &[-2e-3, 1293.15]); f.step(0.0, 1e-3) }),
        case!("fmi3SetFloat64", "valueReferences", "M (an output)", StepMode, fmi3Error, "fmi3SetFloat64: M is an output and cannot be set", |f| f.set_float64(&[vr::M], &[1.0])),
        case!("fmi3SetFloat64", "valueReferences", "time (the independent variable)", StepMode, fmi3Error, "fmi3SetFloat64: time is the independent variable and cannot be set", |f| f.set_float64(&[0], &[1.0])),
        case!("fmi3SetFloat64", "values", "tolerance = 1 (parameter)", StepMode, fmi3Error, "invalid parameter tolerance = 1: must satisfy 1e-14 <= tolerance <= 1e-3", |f| f.set_float64(&[vr::TOLERANCE], &[1.0])),
        case!("fmi3SetInt64", "values", "anhysteretic = 4", Instantiated, fmi3Error, "fmi3SetInt64: anhysteretic = 4: must be 1 (Ising), 2 (Langevin) or 3 (Anisotropic)", |f| { let (r, x) = (vr::ANHYSTERETIC, 4i64); unsafe { fmi3SetInt64(f.c, &r, 1, &x, 1) } }),
        case!("fmi3SetInt64", "values", "anhysteretic = 2^40 (no Int32)", Instantiated, fmi3Error, "anhysteretic = 1099511627776: must be 1 (Ising), 2 (Langevin) or 3 (Anisotropic)", |f| { let (r, x) = (vr::ANHYSTERETIC, 1i64 << 40); unsafe { fmi3SetInt64(f.c, &r, 1, &x, 1) } }),
        case!("fmi3SetInt64", "values", "anhysteretic after initialization (fixed)", StepMode, fmi3Error, "anhysteretic is a fixed parameter: it can only be set before the end of initialization", |f| { let (r, x) = (vr::ANHYSTERETIC, 2i64); unsafe { fmi3SetInt64(f.c, &r, 1, &x, 1) } }),
        case!("fmi3GetInt64", "valueReferences", "5 (Ms: a Float64)", StepMode, fmi3Error, "value reference 5 (Ms) is not a Int64 or Enumeration variable", |f| { let (r, mut x) = (vr::MS, 0i64); unsafe { fmi3GetInt64(f.c, &r, 1, &mut x, 1) } }),
        case!("fmi3SetBoolean", "values", "series after initialization (fixed)", StepMode, fmi3Error, "series is a fixed parameter", |f| { let (r, x) = (vr::SERIES, true); unsafe { fmi3SetBoolean(f.c, &r, 1, &x, 1) } }),
        case!("fmi3SetBoolean", "values", "a byte 2 (nonzero: true)", Instantiated, fmi3OK, "", |f| { let (r, x) = (vr::SERIES, 2u8); unsafe { fmi3SetBoolean(f.c, &r, 1, &x as *const u8 as *const bool, 1) } }),
        case!("fmi3GetFloat32", "valueReferences", "1 (u_d: the FMU has no Float32)", StepMode, fmi3Error, "value reference 1 (u_d) is not a Float32 variable (the FMU has none)", |f| { let (r, mut x) = (vr::U_D, 0f32); unsafe { fmi3GetFloat32(f.c, &r, 1, &mut x, 1) } }),
        case!("fmi3SetUInt64", "valueReferences", "99 (unknown)", StepMode, fmi3Error, "unknown value reference 99 (the FMU has no UInt64 variables)", |f| { let (r, x) = (99u32, 0u64); unsafe { fmi3SetUInt64(f.c, &r, 1, &x, 1) } }),
        case!("fmi3GetString", "valueReferences", "1 (u_d)", StepMode, fmi3Error, "value reference 1 (u_d) is not a String variable (the FMU has none)", |f| { let r = vr::U_D; let mut s: fmi3String = null(); unsafe { fmi3GetString(f.c, &r, 1, &mut s, 1) } }),
        case!("fmi3GetBinary", "valueSizes", "NULL", StepMode, fmi3Error, "fmi3GetBinary: valueSizes is NULL", |f| { let r = vr::U_D; let mut b: fmi3Binary = null(); unsafe { fmi3GetBinary(f.c, &r, 1, null_mut(), &mut b, 1) } }),
        case!("fmi3GetInt8", "nValueReferences", "0 (nothing asked)", StepMode, fmi3OK, "", |f| unsafe { fmi3GetInt8(f.c, null(), 0, null_mut(), 0) }),
        case!("fmi3GetClock", "(all)", "the FMU has no clocks", StepMode, fmi3Error, "fmi3GetClock: this FMU has no clocks", |f| unsafe { fmi3GetClock(f.c, null(), 0, null_mut()) }),
        case!("fmi3GetNumberOfVariableDependencies", "valueReference", "99 (unknown)", Instantiated, fmi3Error, "unknown value reference 99", |f| { let mut n = 0; unsafe { fmi3GetNumberOfVariableDependencies(f.c, 99, &mut n) } }),
        case!("fmi3GetNumberOfVariableDependencies", "nDependencies", "NULL", Instantiated, fmi3Error, "nDependencies is NULL", |f| unsafe { fmi3GetNumberOfVariableDependencies(f.c, vr::M, null_mut()) }),
        case!("fmi3GetVariableDependencies", "nDependencies", "1 for M (has 23 before initialization)", Instantiated, fmi3Error, "nDependencies = 1, but value reference 4 has 23", |f| { let (mut a, mut b, mut c, mut k) = (0usize, 0u32, 0usize, fmi3Dependent); unsafe { fmi3GetVariableDependencies(f.c, vr::M, &mut a, &mut b, &mut c, &mut k, 1) } }),
        case!("fmi3GetVariableDependencies", "independents", "NULL", Instantiated, fmi3Error, "independents is NULL", |f| { let mut a = [0usize; 19]; let mut c = [0usize; 19]; let mut k = [fmi3Dependent; 19]; unsafe { fmi3GetVariableDependencies(f.c, vr::V, a.as_mut_ptr(), null_mut(), c.as_mut_ptr(), k.as_mut_ptr(), 19) } }),
        case!("fmi3GetFMUState", "FMUState", "NULL", StepMode, fmi3Error, "fmi3GetFMUState: FMUState is NULL", |f| unsafe { fmi3GetFMUState(f.c, null_mut()) }),
        case!("fmi3SetFMUState", "FMUState", "a foreign pointer", StepMode, fmi3Error, "was not created by this instance or was freed", |f| { let mut x = 0u64; unsafe { fmi3SetFMUState(f.c, &mut x as *mut u64 as fmi3FMUState) } }),
        case!("fmi3DeserializeFMUState", "serializedState", "one payload bit flipped", StepMode, fmi3Error, "serialized state is corrupt (checksum mismatch)", |f| { let s = f.get_state(); let mut b = f.serialize(s); let i = b.len() - 3; b[i] ^= 4; f.deserialize(&b).0 }),
        case!("fmi3DeserializeFMUState", "serializedState", "format version 1 (an older FMU)", StepMode, fmi3Error, "serialized state has format version 1, this FMU reads version 6", |f| { let s = f.get_state(); let mut b = f.serialize(s); b[8] = 1; f.deserialize(&b).0 }),
        case!("fmi3SerializeFMUState", "size", "one byte short", StepMode, fmi3Error, "(see fmi3SerializedFMUStateSize)", |f| { let s = f.get_state(); let n = f.serialize(s).len(); let mut b = vec![0u8; n - 1]; unsafe { fmi3SerializeFMUState(f.c, s, b.as_mut_ptr(), n - 1) } }),
        case!("fmi3GetDirectionalDerivative", "nSeed", "2 for one known", StepMode, fmi3Error, "nSeed = 2 and nSensitivity = 1 for 1 unknowns and 1 knowns: must be 1 and 1", |f| { let (u, k, s) = (vr::M, vr::H, [1.0; 2]); let mut o = 0.0; unsafe { fmi3GetDirectionalDerivative(f.c, &u, 1, &k, 1, s.as_ptr(), 2, &mut o, 1) } }),
        case!("fmi3GetDirectionalDerivative", "knowns", "M (an output)", StepMode, fmi3Error, "known M is not an input", |f| { let (u, k, s) = (vr::M, vr::M, 1.0); let mut o = 0.0; unsafe { fmi3GetDirectionalDerivative(f.c, &u, 1, &k, 1, &s, 1, &mut o, 1) } }),
        case!("fmi3GetAdjointDerivative", "nSensitivity", "2 for one known", StepMode, fmi3Error, "nSeed = 1 and nSensitivity = 2 for 1 unknowns and 1 knowns: must be 1 and 1", |f| { let (u, k, s) = (vr::M, vr::H, 1.0); let mut o = [0.0; 2]; unsafe { fmi3GetAdjointDerivative(f.c, &u, 1, &k, 1, &s, 1, o.as_mut_ptr(), 2) } }),
        case!("fmi3GetOutputDerivatives", "orders", "2", StepMode, fmi3Error, "derivative order 2 of M: maxOutputDerivativeOrder is 1", |f| { let (r, o) = (vr::M, 2); let mut x = 0.0; unsafe { fmi3GetOutputDerivatives(f.c, &r, 1, &o, &mut x, 1) } }),
        case!("fmi3DoStep", "communicationStepSize", "0", StepMode, fmi3Error, "fmi3DoStep: communicationStepSize = 0: must be finite and > 0", |f| f.step(0.0, 0.0)),
        case!("fmi3DoStep", "currentCommunicationPoint", "not the end of the last step", StepMode, fmi3Error, "currentCommunicationPoint = 1 is not the end of the previous step", |f| f.step(1.0, 1e-3)),
        case!("fmi3DoStep", "lastSuccessfulTime", "NULL", StepMode, fmi3Error, "fmi3DoStep: lastSuccessfulTime is NULL", |f| { let (mut a, mut b, mut c) = (false, false, false); unsafe { fmi3DoStep(f.c, 0.0, 1e-3, false, &mut a, &mut b, &mut c, null_mut()) } }),
        case!("fmi3DoStep", "u_d", "2*Ms (beyond saturation): v at v_max, a warning", StepMode, fmi3Warning, "is not reachable within |v| <= v_max = 1000000", |f| { f.set_float64(&[vr::U_D], &[2.0 * 7.65e5]); f.step(0.0, 1e-3) }),
        case!("fmi3EnterEventMode", "(all)", "instance created with eventModeUsed = false", StepMode, fmi3Error, "fmi3EnterEventMode: Event Mode is not used: the instance was created with eventModeUsed = false", |f| unsafe { fmi3EnterEventMode(f.c) }),
        case!("fmi3EnterEventMode", "(all)", "eventModeUsed = true", StepModeWithEvents, fmi3OK, "", |f| unsafe { fmi3EnterEventMode(f.c) }),
        case!("fmi3EnterStepMode", "(all)", "only from Event Mode", StepMode, fmi3Error, "fmi3EnterStepMode: illegal call in state Step Mode", |f| unsafe { fmi3EnterStepMode(f.c) }),
        case!("fmi3DoStep", "(all)", "in Event Mode (fmi3EnterStepMode first)", EventMode, fmi3Error, "fmi3DoStep: illegal call in state Event Mode", |f| f.step(0.0, 1e-3)),
        case!("fmi3UpdateDiscreteStates", "discreteStatesNeedUpdate", "NULL", EventMode, fmi3Error, "fmi3UpdateDiscreteStates: discreteStatesNeedUpdate is NULL", |f| { let (mut b, mut x) = (false, 0.0); unsafe { fmi3UpdateDiscreteStates(f.c, null_mut(), &mut b, &mut b.clone(), &mut b.clone(), &mut b.clone(), &mut x) } }),
        case!("fmi3UpdateDiscreteStates", "nextEventTime", "NULL", EventMode, fmi3Error, "fmi3UpdateDiscreteStates: nextEventTime is NULL", |f| { let mut b = false; unsafe { fmi3UpdateDiscreteStates(f.c, &mut b, &mut b.clone(), &mut b.clone(), &mut b.clone(), &mut b.clone(), null_mut()) } }),
        case!("fmi3UpdateDiscreteStates", "(all)", "nothing to update: every flag false", EventMode, fmi3OK, "", |f| { let mut b = [true; 5]; let mut x = 1.0; let [b0, b1, b2, b3, b4] = &mut b; let s = unsafe { fmi3UpdateDiscreteStates(f.c, b0, b1, b2, b3, b4, &mut x) }; if b.iter().any(|&x| x) || x != 0.0 { fmi3Fatal } else { s } }),
        case!("fmi3SetFloat64", "values", "u_d = NaN in Event Mode", EventMode, fmi3Error, "fmi3SetFloat64: input u_d = NaN: inputs must be finite", |f| f.set_float64(&[vr::U_D], &[f64::NAN])),
        case!("fmi3SetInt64", "values", "anhysteretic in Event Mode (fixed)", EventMode, fmi3Error, "anhysteretic is a fixed parameter: it can only be set before the end of initialization", |f| { let (r, x) = (vr::ANHYSTERETIC, 2i64); unsafe { fmi3SetInt64(f.c, &r, 1, &x, 1) } }),
        case!("fmi3EvaluateDiscreteStates", "(all)", "no discrete states", EventMode, fmi3Error, "fmi3EvaluateDiscreteStates: this FMU has no discrete states to evaluate (providesEvaluateDiscreteStates = false)", |f| unsafe { fmi3EvaluateDiscreteStates(f.c) }),
        case!("fmi3EnterConfigurationMode", "(all)", "no structural parameters", Instantiated, fmi3Error, "this FMU has no structural parameters", |f| unsafe { fmi3EnterConfigurationMode(f.c) }),
        case!("fmi3SetTime", "(all)", "Model Exchange", StepMode, fmi3Error, "fmi3SetTime: this FMU is co-simulation only", |f| unsafe { fmi3SetTime(f.c, 0.0) }),
        case!("fmi3GetNumberOfContinuousStates", "(all)", "Model Exchange", StepMode, fmi3Error, "this FMU is co-simulation only", |f| { let mut n = 0; unsafe { fmi3GetNumberOfContinuousStates(f.c, &mut n) } }),
        case!("fmi3ActivateModelPartition", "(all)", "Scheduled Execution", StepMode, fmi3Error, "this FMU is co-simulation only", |f| unsafe { fmi3ActivateModelPartition(f.c, 0, 0.0) }),
        case!("fmi3SetDebugLogging", "categories", "an unknown name", StepMode, fmi3Error, "unknown log category \"logEverything\"", |f| { let c = [c"logEverything".as_ptr()]; unsafe { fmi3SetDebugLogging(f.c, true, 1, c.as_ptr()) } }),
    ]
}

fn start(s: Start) -> Fmu3 {
    let f = match s {
        Start::Instantiated | Start::StepMode => Fmu3::new(),
        Start::StepModeWithEvents | Start::EventMode => Fmu3::with_event_mode(),
    };
    match s {
        Start::Instantiated => {}
        Start::StepMode | Start::EventMode => f.initialize(),
        Start::StepModeWithEvents => {
            f.initialize();
            assert_eq!(unsafe { fmi3EnterStepMode(f.c) }, fmi3OK);
        }
    }
    f.clear_log();
    f
}

fn check(case: &Case) -> Result<(), String> {
    let f = start(case.start);
    let status = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| (case.run)(&f)))
        .map_err(|_| format!("{} / {}: panicked", case.function, case.situation))?;
    let logged: Vec<Message> = f
        .messages()
        .into_iter()
        .filter(|m| m.status != fmi3OK as _)
        .collect();
    let mut problems = Vec::new();
    if status != case.status {
        problems.push(format!(
            "status {} instead of {}",
            status_name(status),
            status_name(case.status)
        ));
    }
    let texts: Vec<&String> = logged.iter().map(|m| &m.text).collect();
    if case.message.is_empty() {
        if !logged.is_empty() {
            problems.push(format!("logged {texts:?}"));
        }
    } else if !logged.iter().any(|m| m.text.contains(case.message)) {
        problems.push(format!("message {:?} not among {texts:?}", case.message));
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} / {} / {}: {}",
            case.function,
            case.argument,
            case.situation,
            problems.join("; ")
        ))
    }
}

#[test]
fn every_bad_input_gives_its_status_and_message() {
    let failures: Vec<String> = cases().iter().filter_map(|c| check(c).err()).collect();
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Calls `call` on `c` with arguments that would be valid in a state where
/// the call is allowed.
fn call_with_valid_arguments(c: fmi3Instance, call: Call) -> fmi3Status {
    let r = vr::M;
    let (rh, ru) = (vr::H, vr::U_D);
    let (mut x, mut x2) = (0.0f64, 0.0f64);
    let (mut n, mut z) = (0usize, 0usize);
    let mut b = false;
    let mut st: fmi3FMUState = null_mut();
    let o = 1;
    unsafe {
        match call.name {
            "fmi3SetDebugLogging" => fmi3SetDebugLogging(c, true, 0, null()),
            "fmi3EnterInitializationMode" => {
                fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0)
            }
            "fmi3ExitInitializationMode" => fmi3ExitInitializationMode(c),
            "fmi3EnterEventMode" => fmi3EnterEventMode(c),
            "fmi3Terminate" => fmi3Terminate(c),
            "fmi3Reset" => fmi3Reset(c),
            "fmi3GetFloat64" => fmi3GetFloat64(c, &r, 1, &mut x, 1),
            "fmi3SetFloat64" => fmi3SetFloat64(c, &rh, 1, &x, 1),
            "fmi3GetInt64" => {
                let (a, mut v) = (vr::ANHYSTERETIC, 0i64);
                fmi3GetInt64(c, &a, 1, &mut v, 1)
            }
            "fmi3SetInt64" => {
                let (a, v) = (vr::ANHYSTERETIC, 1i64);
                fmi3SetInt64(c, &a, 1, &v, 1)
            }
            "fmi3GetBoolean" => {
                let a = vr::SERIES;
                fmi3GetBoolean(c, &a, 1, &mut b, 1)
            }
            "fmi3SetBoolean" => {
                let a = vr::SERIES;
                fmi3SetBoolean(c, &a, 1, &b, 1)
            }
            // The types without variables: an empty request is valid.
            "fmi3GetFloat32" => fmi3GetFloat32(c, null(), 0, null_mut(), 0),
            "fmi3SetFloat32" => fmi3SetFloat32(c, null(), 0, null(), 0),
            "fmi3GetInt8" => fmi3GetInt8(c, null(), 0, null_mut(), 0),
            "fmi3SetInt8" => fmi3SetInt8(c, null(), 0, null(), 0),
            "fmi3GetUInt8" => fmi3GetUInt8(c, null(), 0, null_mut(), 0),
            "fmi3SetUInt8" => fmi3SetUInt8(c, null(), 0, null(), 0),
            "fmi3GetInt16" => fmi3GetInt16(c, null(), 0, null_mut(), 0),
            "fmi3SetInt16" => fmi3SetInt16(c, null(), 0, null(), 0),
            "fmi3GetUInt16" => fmi3GetUInt16(c, null(), 0, null_mut(), 0),
            "fmi3SetUInt16" => fmi3SetUInt16(c, null(), 0, null(), 0),
            "fmi3GetInt32" => fmi3GetInt32(c, null(), 0, null_mut(), 0),
            "fmi3SetInt32" => fmi3SetInt32(c, null(), 0, null(), 0),
            "fmi3GetUInt32" => fmi3GetUInt32(c, null(), 0, null_mut(), 0),
            "fmi3SetUInt32" => fmi3SetUInt32(c, null(), 0, null(), 0),
            "fmi3GetUInt64" => fmi3GetUInt64(c, null(), 0, null_mut(), 0),
            "fmi3SetUInt64" => fmi3SetUInt64(c, null(), 0, null(), 0),
            "fmi3GetString" => fmi3GetString(c, null(), 0, null_mut(), 0),
            "fmi3SetString" => fmi3SetString(c, null(), 0, null(), 0),
            "fmi3GetBinary" => fmi3GetBinary(c, null(), 0, null_mut(), null_mut(), 0),
            "fmi3SetBinary" => fmi3SetBinary(c, null(), 0, null(), null(), 0),
            "fmi3GetClock" => fmi3GetClock(c, null(), 0, null_mut()),
            "fmi3SetClock" => fmi3SetClock(c, null(), 0, null()),
            "fmi3GetNumberOfVariableDependencies" => {
                fmi3GetNumberOfVariableDependencies(c, ru, &mut n)
            }
            "fmi3GetVariableDependencies" => fmi3GetVariableDependencies(
                c,
                ru,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
                0,
            ),
            "fmi3GetFMUState" => {
                let s = fmi3GetFMUState(c, &mut st);
                fmi3FreeFMUState(c, &mut st);
                s
            }
            "fmi3SetFMUState" => fmi3SetFMUState(c, null_mut()),
            "fmi3FreeFMUState" => fmi3FreeFMUState(c, &mut st),
            "fmi3SerializedFMUStateSize" => fmi3SerializedFMUStateSize(c, null_mut(), &mut z),
            "fmi3SerializeFMUState" => fmi3SerializeFMUState(c, null_mut(), null_mut(), 0),
            "fmi3DeserializeFMUState" => fmi3DeserializeFMUState(c, null(), 0, &mut st),
            "fmi3GetDirectionalDerivative" => {
                let s = 1.0;
                fmi3GetDirectionalDerivative(c, &r, 1, &rh, 1, &s, 1, &mut x2, 1)
            }
            "fmi3GetAdjointDerivative" => {
                let s = 1.0;
                fmi3GetAdjointDerivative(c, &r, 1, &rh, 1, &s, 1, &mut x2, 1)
            }
            "fmi3EnterConfigurationMode" => fmi3EnterConfigurationMode(c),
            "fmi3ExitConfigurationMode" => fmi3ExitConfigurationMode(c),
            "fmi3GetIntervalDecimal" => {
                fmi3GetIntervalDecimal(c, null(), 0, null_mut(), null_mut())
            }
            "fmi3GetIntervalFraction" => {
                fmi3GetIntervalFraction(c, null(), 0, null_mut(), null_mut(), null_mut())
            }
            "fmi3GetShiftDecimal" => fmi3GetShiftDecimal(c, null(), 0, null_mut()),
            "fmi3GetShiftFraction" => fmi3GetShiftFraction(c, null(), 0, null_mut(), null_mut()),
            "fmi3SetIntervalDecimal" => fmi3SetIntervalDecimal(c, null(), 0, null()),
            "fmi3SetIntervalFraction" => fmi3SetIntervalFraction(c, null(), 0, null(), null()),
            "fmi3SetShiftDecimal" => fmi3SetShiftDecimal(c, null(), 0, null()),
            "fmi3SetShiftFraction" => fmi3SetShiftFraction(c, null(), 0, null(), null()),
            "fmi3EvaluateDiscreteStates" => fmi3EvaluateDiscreteStates(c),
            "fmi3UpdateDiscreteStates" => fmi3UpdateDiscreteStates(
                c,
                &mut b,
                &mut b.clone(),
                &mut b.clone(),
                &mut b.clone(),
                &mut b.clone(),
                &mut x2,
            ),
            "fmi3EnterContinuousTimeMode" => fmi3EnterContinuousTimeMode(c),
            "fmi3CompletedIntegratorStep" => {
                fmi3CompletedIntegratorStep(c, false, &mut b, &mut b.clone())
            }
            "fmi3SetTime" => fmi3SetTime(c, 0.0),
            "fmi3SetContinuousStates" => fmi3SetContinuousStates(c, null(), 0),
            "fmi3GetContinuousStateDerivatives" => {
                fmi3GetContinuousStateDerivatives(c, null_mut(), 0)
            }
            "fmi3GetEventIndicators" => fmi3GetEventIndicators(c, null_mut(), 0),
            "fmi3GetContinuousStates" => fmi3GetContinuousStates(c, null_mut(), 0),
            "fmi3GetNominalsOfContinuousStates" => {
                fmi3GetNominalsOfContinuousStates(c, null_mut(), 0)
            }
            "fmi3GetNumberOfEventIndicators" => fmi3GetNumberOfEventIndicators(c, &mut n),
            "fmi3GetNumberOfContinuousStates" => fmi3GetNumberOfContinuousStates(c, &mut n),
            "fmi3EnterStepMode" => fmi3EnterStepMode(c),
            "fmi3GetOutputDerivatives" => fmi3GetOutputDerivatives(c, &r, 1, &o, &mut x2, 1),
            "fmi3DoStep" => {
                let (mut a, mut e, mut t) = (false, false, false);
                fmi3DoStep(c, 0.0, 1e-3, false, &mut a, &mut e, &mut t, &mut x2)
            }
            "fmi3ActivateModelPartition" => fmi3ActivateModelPartition(c, 0, 0.0),
            "fmi3FreeInstance" => {
                fmi3FreeInstance(c);
                fmi3OK
            }
            other => panic!("no valid call of {other}"),
        }
    }
}

#[test]
fn a_null_instance_is_an_error_for_every_function() {
    for call in calls::ALL {
        if call.name == "fmi3FreeInstance" {
            // fmi3FreeInstance(NULL) does nothing.
            unsafe { fmi3FreeInstance(null_mut()) };
            continue;
        }
        assert_eq!(
            call_with_valid_arguments(null_mut(), call),
            fmi3Error,
            "{}",
            call.name
        );
    }
}

// ---------------------------------------------------------------------------
// Wrong-state calls.

/// The standard's table (FMI 3.0, sections 2.3.2-2.3.9 and 4.2.1, Co-Simulation
/// with Event Mode), written down independently of `src/fmi3/calls.rs`: the
/// states in which each function may be called, out of I = Instantiated,
/// N = Initialization Mode, S = Step Mode, V = Event Mode, T = Terminated,
/// Z = fatal; and F, E for the core's step failed and error, which FMI 3.0
/// counts as Step Mode (a discarded step leaves the FMU where it was) and
/// Terminated (an error terminates). `None`: the function belongs to what the
/// FMU does not provide (another interface type, clocks, configuration, the
/// evaluation of discrete states), which the standard allows in no state of
/// this FMU; it must be refused in every one.
fn standard(name: &str) -> Option<&'static str> {
    Some(match name {
        "fmi3SetDebugLogging" | "fmi3Reset" => "INSFVTE",
        "fmi3FreeInstance" => "INSFVTEZ",
        "fmi3EnterInitializationMode" => "I",
        "fmi3ExitInitializationMode" => "N",
        "fmi3EnterEventMode" => "SF",
        "fmi3UpdateDiscreteStates" | "fmi3EnterStepMode" => "V",
        "fmi3Terminate" => "SFV",
        "fmi3GetFMUState"
        | "fmi3SetFMUState"
        | "fmi3FreeFMUState"
        | "fmi3SerializedFMUStateSize"
        | "fmi3SerializeFMUState"
        | "fmi3DeserializeFMUState" => "INSFVTE",
        "fmi3GetNumberOfVariableDependencies" | "fmi3GetVariableDependencies" => "INVTE",
        "fmi3GetDirectionalDerivative" | "fmi3GetAdjointDerivative" => "NSFVTE",
        "fmi3GetOutputDerivatives" => "SFTE",
        "fmi3DoStep" => "SF",
        n if n.starts_with("fmi3Get")
            && !n.contains("Clock")
            && !n.contains("Interval")
            && !n.contains("Shift")
            && !n.contains("Continuous")
            && !n.contains("Event")
            && !n.contains("Nominals") =>
        {
            "INSFVTE"
        }
        n if n.starts_with("fmi3Set")
            && !n.contains("Clock")
            && !n.contains("Interval")
            && !n.contains("Shift")
            && !n.contains("Continuous")
            && n != "fmi3SetTime" =>
        {
            "INSFV"
        }
        _ => return None,
    })
}

fn letter(s: State) -> char {
    match s {
        State::Instantiated => 'I',
        State::InitializationMode => 'N',
        State::StepMode => 'S',
        State::EventMode => 'V',
        State::StepFailed => 'F',
        State::Terminated => 'T',
        State::Error => 'E',
        State::Fatal => 'Z',
    }
}

#[test]
fn the_call_table_is_the_standards() {
    for call in calls::ALL {
        for state in State::ALL {
            let expected = match standard(call.name) {
                Some(letters) => letters.contains(letter(state)),
                // Refused with its reason in every state but fatal.
                None => state != State::Fatal,
            };
            assert_eq!(
                allowed(call, state),
                expected,
                "{} in {}",
                call.name,
                state_name(state)
            );
            if standard(call.name).is_none() {
                assert_eq!(call.row, Row::Unsupported, "{}", call.name);
            }
        }
    }
}

/// An instance created with `eventModeUsed = true` in `state`, or None for
/// fatal, which no call enters. Step failed is reached by restoring an FMU
/// state recorded in it.
fn in_state(state: State) -> Option<Fmu3> {
    let f = Fmu3::with_event_mode();
    match state {
        State::Instantiated => {}
        State::InitializationMode => assert_eq!(f.enter(), fmi3OK),
        State::EventMode => f.initialize(),
        State::StepMode => {
            f.initialize();
            assert_eq!(unsafe { fmi3EnterStepMode(f.c) }, fmi3OK);
        }
        State::Terminated => {
            f.initialize();
            assert_eq!(unsafe { fmi3Terminate(f.c) }, fmi3OK);
        }
        State::Error => assert_eq!(f.step(0.0, 1e-3), fmi3Error),
        State::StepFailed => {
            f.initialize();
            let s = f.get_state();
            let mut b = f.serialize(s);
            let header = jiles_atherton::fmu::state_format::HEADER_LEN;
            b[header] = 3; // the call state: step failed
            let crc = crc32fast::hash(&b[header..]);
            b[header - 4..header].copy_from_slice(&crc.to_le_bytes());
            let (st, p) = f.deserialize(&b);
            assert_eq!(st, fmi3OK, "{}", f.last_error());
            assert_eq!(unsafe { fmi3SetFMUState(f.c, p) }, fmi3OK);
        }
        State::Fatal => return None,
    }
    f.clear_log();
    Some(f)
}

#[test]
fn every_function_in_every_state() {
    let mut failures = Vec::new();
    for call in calls::ALL {
        if call.name == "fmi3FreeInstance" {
            continue; // allowed everywhere; frees the driver's instance
        }
        for state in State::ALL {
            let Some(f) = in_state(state) else { continue };
            let status = call_with_valid_arguments(f.c, call);
            let illegal = format!("{}: illegal call in state {}", call.name, state_name(state));
            let texts: Vec<String> = f.messages().iter().map(|m| m.text.clone()).collect();
            let refused_as_illegal = texts.iter().any(|t| t.contains(&illegal));
            match standard(call.name) {
                Some(letters) if letters.contains(letter(state)) => {
                    if refused_as_illegal {
                        failures.push(format!("{illegal}, but the standard allows it"));
                    }
                }
                Some(_) => {
                    if status != fmi3Error || !refused_as_illegal {
                        failures.push(format!(
                            "{illegal} expected; got {} {texts:?}",
                            status_name(status)
                        ));
                    }
                }
                None => {
                    let named = texts
                        .iter()
                        .any(|t| t.starts_with(call.name) && t.contains("this FMU"));
                    if status != fmi3Error || !named {
                        failures.push(format!(
                            "{} in {}: expected a refusal saying why; got {} {texts:?}",
                            call.name,
                            state_name(state),
                            status_name(status)
                        ));
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------
// The document.

fn escape(s: &str) -> String {
    s.replace('|', "\\|")
}

fn document() -> String {
    let mut out = String::from(
        "# Bad-input matrix, FMI 3.0\n\n\
         Generated from `tests/bad_input_matrix_fmi3.rs`, which runs every row through the\n\
         exported FMI 3.0 functions and checks the status and that the message is logged\n\
         (the message column is a substring of the logged text). Do not edit by hand:\n\
         `UPDATE_BAD_INPUT_MATRIX=1 cargo test --test bad_input_matrix_fmi3` rewrites it.\n\
         What the core does with values is the same through both ABIs: the FMI 2.0 matrix,\n\
         `docs/bad-input-matrix.md`, tabulates it in full (its messages begin with the\n\
         FMI 2.0 function's name where these begin with the FMI 3.0 one's).\n\n\
         Every `fmi3Error` leaves the instance Terminated (FMI 3.0, 2.3.1), from which\n\
         `fmi3Reset`, `fmi3SetFMUState`, the getters and `fmi3FreeInstance` recover. For the\n\
         instantiate functions, `fmi3Error` in the status column means NULL was returned.\n\n",
    );
    let cases = cases();
    out.push_str(&format!(
        "## Arguments and values ({} cases)\n\n",
        cases.len()
    ));
    out.push_str("| # | function | argument | situation | state before | status | message |\n|---|---|---|---|---|---|---|\n");
    for (i, c) in cases.iter().enumerate() {
        out.push_str(&format!(
            "| {} | `{}` | {} | {} | {} | {} | {} |\n",
            i + 1,
            c.function,
            escape(c.argument),
            escape(c.situation),
            c.start.name(),
            status_name(c.status),
            if c.message.is_empty() {
                "(none)".to_string()
            } else {
                format!("`{}`", escape(c.message))
            }
        ));
    }
    out.push_str(&format!(
        "\n## NULL instance ({} functions)\n\n\
         Every function that takes an instance returns `fmi3Error` for `instance == NULL` and\n\
         logs nothing (there is no instance, hence no logger); `fmi3FreeInstance(NULL)` does\n\
         nothing.\n\n",
        calls::ALL.len()
    ));
    let names: Vec<String> = calls::ALL.iter().map(|c| format!("`{}`", c.name)).collect();
    out.push_str(&names.join(", "));
    out.push('\n');
    let supported: Vec<Call> = calls::ALL
        .into_iter()
        .filter(|c| c.row != Row::Unsupported)
        .collect();
    let mut rows = Vec::new();
    for call in &supported {
        for state in State::ALL {
            if !allowed(*call, state) {
                rows.push((call.name, state_name(state)));
            }
        }
    }
    rows.dedup();
    out.push_str(&format!(
        "\n## Wrong-state calls ({} cases)\n\n\
         Every function in every state where the standard's table does not allow it, called\n\
         with otherwise valid arguments, returns `fmi3Error` and logs `FUNCTION: illegal call\n\
         in state STATE`. The call table of `src/fmi3/calls.rs` is checked against an\n\
         independent transcription of the standard's. The functions of what the FMU does not\n\
         provide ({}: other interface types, clocks, configuration, the evaluation of\n\
         discrete states) are refused in every state with their reason (rows above). The\n\
         instances are created with `eventModeUsed = true`; without it, `fmi3EnterEventMode`\n\
         is refused (rows above) and the instance never enters Event Mode. State fatal is\n\
         never entered.\n\n",
        rows.len(),
        calls::ALL.len() - supported.len()
    ));
    out.push_str("| # | function | state |\n|---|---|---|\n");
    for (i, (f, s)) in rows.iter().enumerate() {
        out.push_str(&format!("| {} | `{f}` | {s} |\n", i + 1));
    }
    out
}

#[test]
fn matrix_document_is_current() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/bad-input-matrix-fmi3.md");
    let doc = document();
    if std::env::var_os("UPDATE_BAD_INPUT_MATRIX").is_some() {
        std::fs::write(path, &doc).expect("write the document");
    }
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        committed == doc,
        "docs/bad-input-matrix-fmi3.md is stale: run UPDATE_BAD_INPUT_MATRIX=1 cargo test --test bad_input_matrix_fmi3"
    );
}

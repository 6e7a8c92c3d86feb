//! The bad-input matrix: one case per row, each with the exact status and
//! (a substring of) the message the call logs. The table in
//! `docs/bad-input-matrix.md` is generated from these cases and checked
//! against them (`matrix_document_is_current`; regenerate with
//! `UPDATE_BAD_INPUT_MATRIX=1 cargo test --test bad_input_matrix`).
//!
//! The wrong-state part loops over every function and every state and checks
//! the library's state table against the standard's (FMI 2.0, section 4.2.4)
//! transcribed independently below.

mod common;

use common::*;
use jiles_atherton::fmi2::calls::{allowed, state_name, Call};
use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmi2::types::*;
use jiles_atherton::fmi2::unsupported::*;
use jiles_atherton::fmu::interface::{items, vr, GUID};
use jiles_atherton::fmu::State;
use jiles_atherton::guard::Call as _;
use std::ffi::CString;
use std::ptr::{null, null_mut};

/// Where a case starts.
#[derive(Clone, Copy, Debug)]
enum Start {
    Instantiated,
    StepComplete,
}

impl Start {
    fn name(self) -> &'static str {
        match self {
            Start::Instantiated => "instantiated",
            Start::StepComplete => "stepComplete",
        }
    }
}

struct Case {
    function: &'static str,
    argument: &'static str,
    situation: &'static str,
    start: Start,
    status: fmi2Status,
    /// Substring of the message logged with the status; "" = nothing logged
    /// at warning or error level.
    message: &'static str,
    run: fn(&Fmu) -> fmi2Status,
}

const N: fmi2Component = null_mut();
const HUGE: usize = usize::MAX;

fn status_name(s: fmi2Status) -> &'static str {
    [
        "fmi2OK",
        "fmi2Warning",
        "fmi2Discard",
        "fmi2Error",
        "fmi2Fatal",
        "fmi2Pending",
    ]
    .get(s as usize)
    .copied()
    .unwrap_or("?")
}

fn start(s: Start) -> Fmu {
    let fmu = Fmu::new();
    match s {
        Start::Instantiated => {}
        Start::StepComplete => fmu.initialize(),
    }
    fmu.clear_log();
    fmu
}

/// Instantiates with the recording logger of `fmu`; returns fmi2OK for an
/// instance (freed again) and fmi2Error for NULL.
fn instantiate(
    fmu: &Fmu,
    name: Option<&str>,
    fmu_type: fmi2Type,
    guid: Option<&str>,
    functions: Option<&fmi2CallbackFunctions>,
) -> fmi2Status {
    let name = name.map(|n| CString::new(n).unwrap_or_default());
    let guid = guid.map(|g| CString::new(g).unwrap_or_default());
    let own = callbacks(&fmu.log);
    let functions: *const fmi2CallbackFunctions = match functions {
        Some(f) => f,
        None => &*own,
    };
    let c = unsafe {
        fmi2Instantiate(
            name.as_ref().map_or(null(), |n| n.as_ptr()),
            fmu_type,
            guid.as_ref().map_or(null(), |g| g.as_ptr()),
            null(),
            functions,
            fmi2False,
            fmi2True,
        )
    };
    if c.is_null() {
        fmi2Error
    } else {
        unsafe { fmi2FreeInstance(c) };
        fmi2OK
    }
}

fn set1(f: &Fmu, r: u32, x: f64) -> fmi2Status {
    f.set_real(&[r], &[x])
}

/// A serialized state of `fmu` with its payload changed by `edit` and the
/// header's length and checksum made to match.
fn forged(fmu: &Fmu, edit: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let st = fmu.get_state();
    let mut b = fmu.serialize(st);
    let mut st = st;
    unsafe { fmi2FreeFMUstate(fmu.c, &mut st) };
    let mut payload = b.split_off(HEADER);
    edit(&mut payload);
    b[50..58].copy_from_slice(&(payload.len() as u64).to_le_bytes());
    b[58..62].copy_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    b.extend(payload);
    b
}

const HEADER: usize = 62;

fn replace_f64(payload: &mut [u8], from: f64, to: f64) {
    let from = from.to_le_bytes();
    let i = payload
        .windows(8)
        .position(|w| w == from)
        .expect("value in the payload");
    payload[i..i + 8].copy_from_slice(&to.to_le_bytes());
}

fn deser(f: &Fmu, b: &[u8]) -> fmi2Status {
    let (s, mut st) = f.deserialize(b);
    if !st.is_null() {
        unsafe { fmi2FreeFMUstate(f.c, &mut st) };
    }
    s
}

macro_rules! case {
    ($f:literal, $a:literal, $s:literal, $start:ident, $st:ident, $m:literal, $run:expr) => {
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

#[rustfmt::skip]
fn cases() -> Vec<Case> {
    vec![
        // --- fmi2Instantiate ---
        case!("fmi2Instantiate", "fmuGUID", "wrong GUID", Instantiated, fmi2Error, "fmi2Instantiate: fmuGUID {00000000-0000-0000-0000-000000000000} does not match this binary's GUID", |f| instantiate(f, Some("x"), fmi2CoSimulation, Some("{00000000-0000-0000-0000-000000000000}"), None)),
        case!("fmi2Instantiate", "fmuGUID", "NULL", Instantiated, fmi2Error, "fmi2Instantiate: fmuGUID is NULL", |f| instantiate(f, Some("x"), fmi2CoSimulation, None, None)),
        case!("fmi2Instantiate", "fmuGUID", "empty", Instantiated, fmi2Error, "fmi2Instantiate: fmuGUID  does not match", |f| instantiate(f, Some("x"), fmi2CoSimulation, Some(""), None)),
        case!("fmi2Instantiate", "instanceName", "NULL", Instantiated, fmi2Error, "fmi2Instantiate: instanceName is NULL", |f| instantiate(f, None, fmi2CoSimulation, Some(GUID), None)),
        case!("fmi2Instantiate", "instanceName", "empty", Instantiated, fmi2Error, "fmi2Instantiate: instanceName is empty", |f| instantiate(f, Some(""), fmi2CoSimulation, Some(GUID), None)),
        case!("fmi2Instantiate", "fmuType", "fmi2ModelExchange", Instantiated, fmi2Error, "fmi2Instantiate: fmuType 0 is not supported: this FMU is co-simulation only", |f| instantiate(f, Some("x"), fmi2ModelExchange, Some(GUID), None)),
        case!("fmi2Instantiate", "fmuType", "7 (no such type)", Instantiated, fmi2Error, "fmi2Instantiate: fmuType 7 is not supported", |f| instantiate(f, Some("x"), 7, Some(GUID), None)),
        case!("fmi2Instantiate", "functions", "NULL (nobody to tell)", Instantiated, fmi2Error, "", |_| {
            let g = CString::new(GUID).unwrap_or_default();
            let c = unsafe { fmi2Instantiate(c"x".as_ptr(), fmi2CoSimulation, g.as_ptr(), null(), null(), 0, 1) };
            if c.is_null() { fmi2Error } else { unsafe { fmi2FreeInstance(c) }; fmi2OK }
        }),
        case!("fmi2Instantiate", "functions->logger", "NULL: works silently", Instantiated, fmi2OK, "", |f| {
            let fs = fmi2CallbackFunctions { logger: None, allocateMemory: None, freeMemory: None, stepFinished: None, componentEnvironment: null_mut() };
            instantiate(f, Some("x"), fmi2CoSimulation, Some(GUID), Some(&fs))
        }),
        case!("fmi2Instantiate", "functions->logger", "NULL with a wrong GUID: NULL, silently", Instantiated, fmi2Error, "", |f| {
            let fs = fmi2CallbackFunctions { logger: None, allocateMemory: None, freeMemory: None, stepFinished: None, componentEnvironment: null_mut() };
            instantiate(f, Some("x"), fmi2CoSimulation, Some("{wrong}"), Some(&fs))
        }),
        case!("fmi2Instantiate", "fmuResourceLocation", "NULL (not used)", Instantiated, fmi2OK, "", |f| instantiate(f, Some("x"), fmi2CoSimulation, Some(GUID), None)),

        // --- parameters out of range (fmi2SetReal) ---
        case!("fmi2SetReal", "Ms", "-1", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter Ms = -1: must satisfy finite and Ms > 0", |f| set1(f, vr::MS, -1.0)),
        case!("fmi2SetReal", "Ms", "0", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter Ms = 0: must satisfy finite and Ms > 0", |f| set1(f, vr::MS, 0.0)),
        case!("fmi2SetReal", "Ms", "NaN", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter Ms = NaN: must satisfy finite and Ms > 0", |f| set1(f, vr::MS, f64::NAN)),
        case!("fmi2SetReal", "Ms", "+Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter Ms = inf: must satisfy finite and Ms > 0", |f| set1(f, vr::MS, f64::INFINITY)),
        case!("fmi2SetReal", "Ms", "-Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter Ms = -inf: must satisfy finite and Ms > 0", |f| set1(f, vr::MS, f64::NEG_INFINITY)),
        case!("fmi2SetReal", "Ms", "1e7 (alpha*Ms/a >= 1 with alpha = 0.032)", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter alpha = 0.032: must satisfy alpha*Ms/a < 1 (Ising)", |f| set1(f, vr::MS, 1e7)),
        case!("fmi2SetReal", "a", "0", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter a = 0: must satisfy finite and a > 0", |f| set1(f, vr::A, 0.0)),
        case!("fmi2SetReal", "a", "-1", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter a = -1: must satisfy finite and a > 0", |f| set1(f, vr::A, -1.0)),
        case!("fmi2SetReal", "a", "NaN", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter a = NaN: must satisfy finite and a > 0", |f| set1(f, vr::A, f64::NAN)),
        case!("fmi2SetReal", "a", "+Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter a = inf: must satisfy finite and a > 0", |f| set1(f, vr::A, f64::INFINITY)),
        case!("fmi2SetReal", "a", "-Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter a = -inf: must satisfy finite and a > 0", |f| set1(f, vr::A, f64::NEG_INFINITY)),
        case!("fmi2SetReal", "alpha", "10 (alpha*Ms/a >= 1)", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter alpha = 10: must satisfy alpha*Ms/a < 1 (Ising)", |f| set1(f, vr::ALPHA, 10.0)),
        case!("fmi2SetReal", "alpha", "0.6 with Langevin (alpha*Ms/(3a) >= 1)", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter alpha = 0.6: must satisfy alpha*Ms/(3a) < 1 (Langevin)", |f| { f.set_integer(vr::ANHYSTERETIC, items::ANHYSTERETIC_LANGEVIN); set1(f, vr::ALPHA, 0.6) }),
        case!("fmi2SetReal", "alpha", "NaN", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter alpha = NaN: must satisfy alpha finite", |f| set1(f, vr::ALPHA, f64::NAN)),
        case!("fmi2SetReal", "alpha", "+Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter alpha = inf: must satisfy alpha finite", |f| set1(f, vr::ALPHA, f64::INFINITY)),
        case!("fmi2SetReal", "alpha", "-Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter alpha = -inf: must satisfy alpha finite", |f| set1(f, vr::ALPHA, f64::NEG_INFINITY)),
        case!("fmi2SetReal", "k", "0", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter k = 0: must satisfy finite and k > 0", |f| set1(f, vr::K, 0.0)),
        case!("fmi2SetReal", "k", "-1", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter k = -1: must satisfy finite and k > 0", |f| set1(f, vr::K, -1.0)),
        case!("fmi2SetReal", "k", "NaN", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter k = NaN: must satisfy finite and k > 0", |f| set1(f, vr::K, f64::NAN)),
        case!("fmi2SetReal", "k", "+Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter k = inf: must satisfy finite and k > 0", |f| set1(f, vr::K, f64::INFINITY)),
        case!("fmi2SetReal", "k", "-Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter k = -inf: must satisfy finite and k > 0", |f| set1(f, vr::K, f64::NEG_INFINITY)),
        case!("fmi2SetReal", "c", "-0.1", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter c = -0.1: must satisfy 0 <= c < 1", |f| set1(f, vr::C, -0.1)),
        case!("fmi2SetReal", "c", "1", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter c = 1: must satisfy 0 <= c < 1", |f| set1(f, vr::C, 1.0)),
        case!("fmi2SetReal", "c", "NaN", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter c = NaN: must satisfy 0 <= c < 1", |f| set1(f, vr::C, f64::NAN)),
        case!("fmi2SetReal", "c", "+Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter c = inf: must satisfy 0 <= c < 1", |f| set1(f, vr::C, f64::INFINITY)),
        case!("fmi2SetReal", "c", "-Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter c = -inf: must satisfy 0 <= c < 1", |f| set1(f, vr::C, f64::NEG_INFINITY)),
        case!("fmi2SetReal", "v_max", "0", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter v_max = 0: must satisfy finite and v_max > 0", |f| set1(f, vr::V_MAX, 0.0)),
        case!("fmi2SetReal", "v_max", "-1", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter v_max = -1: must satisfy finite and v_max > 0", |f| set1(f, vr::V_MAX, -1.0)),
        case!("fmi2SetReal", "v_max", "NaN", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter v_max = NaN: must satisfy finite and v_max > 0", |f| set1(f, vr::V_MAX, f64::NAN)),
        case!("fmi2SetReal", "v_max", "+Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter v_max = inf: must satisfy finite and v_max > 0", |f| set1(f, vr::V_MAX, f64::INFINITY)),
        case!("fmi2SetReal", "v_max", "-Inf", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter v_max = -inf: must satisfy finite and v_max > 0", |f| set1(f, vr::V_MAX, f64::NEG_INFINITY)),
        case!("fmi2SetReal", "c", "1 while stepping (tunable)", StepComplete, fmi2Error, "fmi2SetReal: invalid parameter c = 1: must satisfy 0 <= c < 1", |f| set1(f, vr::C, 1.0)),
        case!("fmi2SetReal", "Ms, c", "Ms valid, c invalid: nothing set", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter c = 2", |f| f.set_real(&[vr::MS, vr::C], &[5e5, 2.0])),
        case!("fmi2SetInteger", "anhysteretic", "0 (no item)", Instantiated, fmi2Error, "fmi2SetInteger: anhysteretic = 0: must be 1 (Ising), 2 (Langevin) or 3 (Anisotropic)", |f| f.set_integer(vr::ANHYSTERETIC, 0)),
        case!("fmi2SetInteger", "anhysteretic", "4 (no item)", Instantiated, fmi2Error, "fmi2SetInteger: anhysteretic = 4: must be 1 (Ising), 2 (Langevin) or 3 (Anisotropic)", |f| f.set_integer(vr::ANHYSTERETIC, 4)),
        case!("fmi2SetInteger", "anhysteretic", "3 (Anisotropic, easy axis) with alpha valid for Langevin only", Instantiated, fmi2Error, "anhysteretic = Anisotropic: invalid parameter alpha = 0.5", |f| { f.set_integer(vr::ANHYSTERETIC, 2); f.set_real(&[vr::ALPHA, vr::K_AN], &[0.5, 1e6]); f.set_integer(vr::ANHYSTERETIC, 3) }),
        case!("fmi2SetReal", "K_an", "-1", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter K_an = -1: must satisfy finite and K_an >= 0", |f| set1(f, vr::K_AN, -1.0)),
        case!("fmi2SetReal", "K_an", "NaN while stepping (tunable)", StepComplete, fmi2Error, "fmi2SetReal: invalid parameter K_an = NaN", |f| set1(f, vr::K_AN, f64::NAN)),
        case!("fmi2SetReal", "psi", "2 (beyond pi/2)", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter psi = 2: must satisfy 0 <= psi <= pi/2", |f| set1(f, vr::PSI, 2.0)),
        case!("fmi2SetReal", "psi", "-0.1", Instantiated, fmi2Error, "invalid parameter psi = -0.1", |f| set1(f, vr::PSI, -0.1)),
        case!("fmi2SetReal", "t", "1.5", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter t = 1.5: must satisfy 0 <= t <= 1", |f| set1(f, vr::T_PARAMETER, 1.5)),
        case!("fmi2SetReal", "t", "-Inf", StepComplete, fmi2Error, "invalid parameter t = -inf", |f| set1(f, vr::T_PARAMETER, f64::NEG_INFINITY)),
        case!("fmi2SetInteger", "anhysteretic", "-2147483648", Instantiated, fmi2Error, "fmi2SetInteger: anhysteretic = -2147483648: must be", |f| f.set_integer(vr::ANHYSTERETIC, i32::MIN)),
        case!("fmi2SetInteger", "anhysteretic", "set after initialization (fixed)", StepComplete, fmi2Error, "fmi2SetInteger: anhysteretic is a fixed parameter: it can only be set before the end of initialization", |f| f.set_integer(vr::ANHYSTERETIC, items::ANHYSTERETIC_LANGEVIN)),
        case!("fmi2SetBoolean", "series", "set after initialization (fixed)", StepComplete, fmi2Error, "fmi2SetBoolean: series is a fixed parameter", |f| f.set_boolean(vr::SERIES, true)),
        case!("fmi2SetBoolean", "series", "value 7 (not 0/1): taken as true", Instantiated, fmi2OK, "", |f| { let (r, x) = (vr::SERIES, 7); unsafe { fmi2SetBoolean(f.c, &r, 1, &x) } }),

        // --- the dynamic field, the drive, the temperature law ---
        case!("fmi2SetReal", "sigma", "-1", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter sigma = -1: must satisfy finite and sigma >= 0", |f| set1(f, vr::SIGMA, -1.0)),
        case!("fmi2SetReal", "sigma", "NaN while stepping (tunable)", StepComplete, fmi2Error, "fmi2SetReal: invalid parameter sigma = NaN", |f| set1(f, vr::SIGMA, f64::NAN)),
        case!("fmi2SetReal", "d", "0", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter d = 0: must satisfy finite and d > 0", |f| set1(f, vr::D, 0.0)),
        case!("fmi2SetReal", "sigma", "1e300 with d = 1e200 (k_e not finite)", Instantiated, fmi2Error, "must satisfy sigma*d^2 finite", |f| f.set_real(&[vr::SIGMA, vr::D], &[1e300, 1e200])),
        case!("fmi2SetReal", "k_exc", "-Inf", StepComplete, fmi2Error, "fmi2SetReal: invalid parameter k_exc = -inf: must satisfy finite and k_exc >= 0", |f| set1(f, vr::K_EXC, f64::NEG_INFINITY)),
        case!("fmi2SetReal", "T_ref", "0", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter T_ref = 0: must satisfy finite and T_ref > 0", |f| set1(f, vr::T_REF, 0.0)),
        case!("fmi2SetReal", "Ms_T", "NaN", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter Ms_T = NaN: must satisfy finite", |f| set1(f, vr::MS_T, f64::NAN)),
        case!("fmi2SetReal", "epsilon", "1e-9 with tau = 0", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter epsilon = 1e-9: must satisfy epsilon = 0 where tau = 0 (the second-order term acts through the relaxation)", |f| set1(f, vr::EPSILON, 1e-9)),
        case!("fmi2SetReal", "tau", "-1", StepComplete, fmi2Error, "fmi2SetReal: invalid parameter tau = -1: must satisfy finite and tau >= 0", |f| set1(f, vr::TAU, -1.0)),
        case!("fmi2SetReal", "tau", "1e-6 with only sigma, driven by the field", StepComplete, fmi2Error, "fmi2SetReal: a relaxing eddy field (tau > 0) without epsilon or k_exc cannot be driven by the field", |f| f.set_real(&[vr::SIGMA, vr::TAU], &[1e6, 1e-6])),
        case!("fmi2SetInteger", "drive", "3 (no item)", Instantiated, fmi2Error, "fmi2SetInteger: drive = 3: must be 1 (field) or 2 (flux)", |f| f.set_integer(vr::DRIVE, 3)),
        case!("fmi2SetInteger", "drive", "flux with series = true", Instantiated, fmi2Error, "drive = 2: series = true drives the actuator by the compensator's field: it needs drive = field", |f| { f.set_boolean(vr::SERIES, true); f.set_integer(vr::DRIVE, 2) }),
        case!("fmi2SetInteger", "drive", "set after initialization (fixed)", StepComplete, fmi2Error, "fmi2SetInteger: drive is a fixed parameter", |f| f.set_integer(vr::DRIVE, 2)),
        case!("fmi2SetInteger", "geometry", "0 (no item)", StepComplete, fmi2Error, "fmi2SetInteger: geometry = 0: must be 1 (lamination) or 2 (rod)", |f| f.set_integer(vr::GEOMETRY, 0)),
        case!("fmi2DoStep", "T", "a temperature at which Ms(T) <= 0: the step fails, nothing committed", StepComplete, fmi2Discard, "at T = 1293.15 K: invalid parameter Ms", |f| { set1(f, vr::MS_T, -2e-3); set1(f, vr::T_INPUT, 1293.15); f.step(0.0, 1e-3) }),
        case!("fmi2DoStep", "T", "0 K (not a temperature): the step fails", StepComplete, fmi2Discard, "at T = 0 K: invalid parameter T = 0: must satisfy finite and T > 0 (K)", |f| { set1(f, vr::MS_T, -1e-3); set1(f, vr::T_INPUT, 0.0); f.step(0.0, 1e-3) }),
        case!("fmi2SetReal", "B", "NaN", StepComplete, fmi2Error, "fmi2SetReal: input B = NaN: inputs must be finite", |f| set1(f, vr::B, f64::NAN)),
        case!("fmi2SetReal", "T", "+Inf", StepComplete, fmi2Error, "fmi2SetReal: input T = inf: inputs must be finite", |f| set1(f, vr::T_INPUT, f64::INFINITY)),

        // --- inputs ---
        case!("fmi2SetReal", "u_d", "NaN", StepComplete, fmi2Error, "fmi2SetReal: input u_d = NaN: inputs must be finite", |f| set1(f, vr::U_D, f64::NAN)),
        case!("fmi2SetReal", "u_d", "+Inf", StepComplete, fmi2Error, "fmi2SetReal: input u_d = inf: inputs must be finite", |f| set1(f, vr::U_D, f64::INFINITY)),
        case!("fmi2SetReal", "u_d", "-Inf", StepComplete, fmi2Error, "fmi2SetReal: input u_d = -inf: inputs must be finite", |f| set1(f, vr::U_D, f64::NEG_INFINITY)),
        case!("fmi2SetReal", "H", "NaN", StepComplete, fmi2Error, "fmi2SetReal: input H = NaN: inputs must be finite", |f| set1(f, vr::H, f64::NAN)),
        case!("fmi2SetReal", "H", "+Inf", StepComplete, fmi2Error, "fmi2SetReal: input H = inf: inputs must be finite", |f| set1(f, vr::H, f64::INFINITY)),
        case!("fmi2SetReal", "H", "-Inf", StepComplete, fmi2Error, "fmi2SetReal: input H = -inf: inputs must be finite", |f| set1(f, vr::H, f64::NEG_INFINITY)),
        case!("fmi2SetReal", "v", "an output", StepComplete, fmi2Error, "fmi2SetReal: v is an output and cannot be set", |f| set1(f, vr::V, 1.0)),
        case!("fmi2SetReal", "M", "an output", StepComplete, fmi2Error, "fmi2SetReal: M is an output and cannot be set", |f| set1(f, vr::M, 1.0)),
        case!("fmi2DoStep", "u_d", "2*Ms (beyond saturation): v at v_max, one warning", StepComplete, fmi2Warning, "is not reachable within |v| <= v_max = 1000000; v saturates at 1000000", |f| { set1(f, vr::U_D, 2.0 * 7.65e5); f.step(0.0, 1e-3) }),
        case!("fmi2DoStep", "u_d", "-2*Ms, second step of the excursion: no second warning", StepComplete, fmi2OK, "", |f| { set1(f, vr::U_D, -2.0 * 7.65e5); f.step(0.0, 1e-3); f.clear_log(); f.step(1e-3, 1e-3) }),
        case!("fmi2GetReal", "v", "u_d beyond saturation, before a step: v_max", StepComplete, fmi2OK, "", |f| { set1(f, vr::U_D, 1e9); let (s, v) = f.get_real(vr::V); if v == 1e6 { s } else { fmi2Fatal } }),
        case!("fmi2DoStep", "u_d", "1e300 (far beyond saturation)", StepComplete, fmi2Warning, "v saturates at 1000000", |f| { set1(f, vr::U_D, 1e300); f.step(0.0, 1e-3) }),
        case!("fmi2DoStep", "H", "1e10 (deep in saturation): M finite, within Ms to 1e-6", StepComplete, fmi2OK, "", |f| { set1(f, vr::H, 1e10); let s = f.step(0.0, 1e-3); let (g, m) = f.get_real(vr::M); if g == fmi2OK && m.abs() <= 7.65e5 * (1.0 + 1e-6) { s } else { fmi2Fatal } }),
        case!("fmi2DoStep", "H", "1e300 (far beyond saturation): reached in O(log) steps, M within Ms to 1e-5", StepComplete, fmi2OK, "", |f| { set1(f, vr::H, 1e300); let s = f.step(0.0, 1e-3); let (g, m) = f.get_real(vr::M); if g == fmi2OK && (m.abs() - 7.65e5).abs() <= 7.65e5 * 1e-5 { s } else { fmi2Fatal } }),
        case!("fmi2DoStep", "input derivative", "u_d + du_d/dt*h overflows", StepComplete, fmi2Error, "fmi2DoStep: the inputs at the end of the step are not finite", |f| { let (r, o, d) = (vr::U_D, 1, f64::MAX); unsafe { fmi2SetRealInputDerivatives(f.c, &r, 1, &o, &d) }; f.step(0.0, 10.0) }),

        // --- unknown value references ---
        case!("fmi2GetReal", "vr", "999 (unknown)", StepComplete, fmi2Error, "fmi2GetReal: unknown value reference 999", |f| f.get_real(999).0),
        case!("fmi2GetReal", "vr", "4294967295 (unknown)", StepComplete, fmi2Error, "fmi2GetReal: unknown value reference 4294967295", |f| f.get_real(u32::MAX).0),
        case!("fmi2GetReal", "vr", "40 (unknown)", StepComplete, fmi2Error, "fmi2GetReal: unknown value reference 40", |f| f.get_real(40).0),
        case!("fmi2SetReal", "time", "the independent variable", StepComplete, fmi2Error, "fmi2SetReal: time is the independent variable and cannot be set", |f| set1(f, vr::TIME, 1.0)),
        case!("fmi2SetReal", "tolerance", "0 (parameter)", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter tolerance = 0: must satisfy 1e-14 <= tolerance <= 1e-3", |f| set1(f, vr::TOLERANCE, 0.0)),
        case!("fmi2SetReal", "tolerance", "1e-2 while stepping (parameter)", StepComplete, fmi2Error, "fmi2SetReal: invalid parameter tolerance = 0.01: must satisfy 1e-14 <= tolerance <= 1e-3", |f| set1(f, vr::TOLERANCE, 1e-2)),
        case!("fmi2SetReal", "tolerance", "NaN (parameter)", Instantiated, fmi2Error, "fmi2SetReal: invalid parameter tolerance = NaN: must satisfy 1e-14 <= tolerance <= 1e-3", |f| set1(f, vr::TOLERANCE, f64::NAN)),
        case!("fmi2GetReal", "vr", "12 (series: a Boolean)", StepComplete, fmi2Error, "fmi2GetReal: value reference 12 (series) is not a Real variable", |f| f.get_real(vr::SERIES).0),
        case!("fmi2SetReal", "vr", "999 (unknown)", Instantiated, fmi2Error, "fmi2SetReal: unknown value reference 999", |f| set1(f, 999, 1.0)),
        case!("fmi2SetReal", "vr", "11 (anhysteretic: an Enumeration)", Instantiated, fmi2Error, "fmi2SetReal: value reference 11 (anhysteretic) is not a Real variable", |f| set1(f, vr::ANHYSTERETIC, 1.0)),
        case!("fmi2GetInteger", "vr", "999 (unknown)", StepComplete, fmi2Error, "fmi2GetInteger: unknown value reference 999", |f| { let (r, mut x) = (999u32, 0); unsafe { fmi2GetInteger(f.c, &r, 1, &mut x) } }),
        case!("fmi2GetInteger", "vr", "5 (Ms: a Real)", StepComplete, fmi2Error, "fmi2GetInteger: value reference 5 (Ms) is not a Integer or Enumeration variable", |f| { let (r, mut x) = (vr::MS, 0); unsafe { fmi2GetInteger(f.c, &r, 1, &mut x) } }),
        case!("fmi2SetInteger", "vr", "999 (unknown)", Instantiated, fmi2Error, "fmi2SetInteger: unknown value reference 999", |f| f.set_integer(999, 1)),
        case!("fmi2GetBoolean", "vr", "999 (unknown)", StepComplete, fmi2Error, "fmi2GetBoolean: unknown value reference 999", |f| { let (r, mut x) = (999u32, 0); unsafe { fmi2GetBoolean(f.c, &r, 1, &mut x) } }),
        case!("fmi2SetBoolean", "vr", "999 (unknown)", Instantiated, fmi2Error, "fmi2SetBoolean: unknown value reference 999", |f| f.set_boolean(999, true)),
        case!("fmi2GetString", "vr", "1 (u_d: the FMU has no String variables)", StepComplete, fmi2Error, "fmi2GetString: value reference 1 (u_d) is not a String variable (the FMU has none)", |f| { let r = 1u32; let mut s: fmi2String = null(); unsafe { fmi2GetString(f.c, &r, 1, &mut s) } }),
        case!("fmi2GetString", "vr", "999 (unknown)", StepComplete, fmi2Error, "fmi2GetString: unknown value reference 999 (the FMU has no String variables)", |f| { let r = 999u32; let mut s: fmi2String = null(); unsafe { fmi2GetString(f.c, &r, 1, &mut s) } }),
        case!("fmi2SetString", "vr", "999 (unknown)", Instantiated, fmi2Error, "fmi2SetString: unknown value reference 999", |f| { let r = 999u32; let s = c"x".as_ptr(); unsafe { fmi2SetString(f.c, &r, 1, &s) } }),
        case!("fmi2SetRealInputDerivatives", "vr", "999 (unknown)", StepComplete, fmi2Error, "fmi2SetRealInputDerivatives: unknown value reference 999", |f| { let (r, o, d) = (999u32, 1, 1.0); unsafe { fmi2SetRealInputDerivatives(f.c, &r, 1, &o, &d) } }),
        case!("fmi2SetRealInputDerivatives", "vr", "3 (v: an output)", StepComplete, fmi2Error, "fmi2SetRealInputDerivatives: v is not a Real input", |f| { let (r, o, d) = (vr::V, 1, 1.0); unsafe { fmi2SetRealInputDerivatives(f.c, &r, 1, &o, &d) } }),
        case!("fmi2SetRealInputDerivatives", "order", "0", StepComplete, fmi2Error, "fmi2SetRealInputDerivatives: derivative order 0 of u_d: only order 1 is supported", |f| { let (r, o, d) = (vr::U_D, 0, 1.0); unsafe { fmi2SetRealInputDerivatives(f.c, &r, 1, &o, &d) } }),
        case!("fmi2SetRealInputDerivatives", "order", "2", StepComplete, fmi2Error, "fmi2SetRealInputDerivatives: derivative order 2 of u_d: only order 1 is supported", |f| { let (r, o, d) = (vr::U_D, 2, 1.0); unsafe { fmi2SetRealInputDerivatives(f.c, &r, 1, &o, &d) } }),
        case!("fmi2SetRealInputDerivatives", "value", "NaN", StepComplete, fmi2Error, "fmi2SetRealInputDerivatives: derivative of u_d = NaN: must be finite", |f| { let (r, o, d) = (vr::U_D, 1, f64::NAN); unsafe { fmi2SetRealInputDerivatives(f.c, &r, 1, &o, &d) } }),
        case!("fmi2SetRealInputDerivatives", "value", "+Inf", StepComplete, fmi2Error, "fmi2SetRealInputDerivatives: derivative of H = inf: must be finite", |f| { let (r, o, d) = (vr::H, 1, f64::INFINITY); unsafe { fmi2SetRealInputDerivatives(f.c, &r, 1, &o, &d) } }),
        case!("fmi2GetRealOutputDerivatives", "vr", "1 (u_d: an input)", StepComplete, fmi2Error, "fmi2GetRealOutputDerivatives: u_d is not an output", |f| { let (r, o, mut d) = (vr::U_D, 1, 0.0); unsafe { fmi2GetRealOutputDerivatives(f.c, &r, 1, &o, &mut d) } }),
        case!("fmi2GetRealOutputDerivatives", "vr", "999 (unknown)", StepComplete, fmi2Error, "fmi2GetRealOutputDerivatives: unknown value reference 999", |f| { let (r, o, mut d) = (999u32, 1, 0.0); unsafe { fmi2GetRealOutputDerivatives(f.c, &r, 1, &o, &mut d) } }),
        case!("fmi2GetRealOutputDerivatives", "order", "2", StepComplete, fmi2Error, "fmi2GetRealOutputDerivatives: derivative order 2 of M: maxOutputDerivativeOrder is 1", |f| { let (r, o, mut d) = (vr::M, 2, 0.0); unsafe { fmi2GetRealOutputDerivatives(f.c, &r, 1, &o, &mut d) } }),
        case!("fmi2GetDirectionalDerivative", "vUnknown_ref", "1 (u_d: an input)", StepComplete, fmi2Error, "fmi2GetDirectionalDerivative: unknown u_d is not an output", |f| { let (u, k, dk, mut du) = (vr::U_D, vr::U_D, 1.0, 0.0); unsafe { fmi2GetDirectionalDerivative(f.c, &u, 1, &k, 1, &dk, &mut du) } }),
        case!("fmi2GetDirectionalDerivative", "vKnown_ref", "4 (M: an output)", StepComplete, fmi2Error, "fmi2GetDirectionalDerivative: known M is not an input", |f| { let (u, k, dk, mut du) = (vr::M, vr::M, 1.0, 0.0); unsafe { fmi2GetDirectionalDerivative(f.c, &u, 1, &k, 1, &dk, &mut du) } }),
        case!("fmi2GetDirectionalDerivative", "vKnown_ref", "999 (unknown)", StepComplete, fmi2Error, "fmi2GetDirectionalDerivative: unknown value reference 999", |f| { let (u, k, dk, mut du) = (vr::M, 999u32, 1.0, 0.0); unsafe { fmi2GetDirectionalDerivative(f.c, &u, 1, &k, 1, &dk, &mut du) } }),

        // --- nvr = 0 (NULL arrays allowed) ---
        case!("fmi2GetReal", "nvr", "0 with NULL arrays", StepComplete, fmi2OK, "", |f| unsafe { fmi2GetReal(f.c, null(), 0, null_mut()) }),
        case!("fmi2SetReal", "nvr", "0 with NULL arrays", StepComplete, fmi2OK, "", |f| unsafe { fmi2SetReal(f.c, null(), 0, null()) }),
        case!("fmi2GetInteger", "nvr", "0 with NULL arrays", StepComplete, fmi2OK, "", |f| unsafe { fmi2GetInteger(f.c, null(), 0, null_mut()) }),
        case!("fmi2SetInteger", "nvr", "0 with NULL arrays", Instantiated, fmi2OK, "", |f| unsafe { fmi2SetInteger(f.c, null(), 0, null()) }),
        case!("fmi2GetBoolean", "nvr", "0 with NULL arrays", StepComplete, fmi2OK, "", |f| unsafe { fmi2GetBoolean(f.c, null(), 0, null_mut()) }),
        case!("fmi2SetBoolean", "nvr", "0 with NULL arrays", Instantiated, fmi2OK, "", |f| unsafe { fmi2SetBoolean(f.c, null(), 0, null()) }),
        case!("fmi2GetString", "nvr", "0 with NULL arrays", StepComplete, fmi2OK, "", |f| unsafe { fmi2GetString(f.c, null(), 0, null_mut()) }),
        case!("fmi2SetString", "nvr", "0 with NULL arrays", Instantiated, fmi2OK, "", |f| unsafe { fmi2SetString(f.c, null(), 0, null()) }),
        case!("fmi2SetRealInputDerivatives", "nvr", "0 with NULL arrays", StepComplete, fmi2OK, "", |f| unsafe { fmi2SetRealInputDerivatives(f.c, null(), 0, null(), null()) }),
        case!("fmi2GetRealOutputDerivatives", "nvr", "0 with NULL arrays", StepComplete, fmi2OK, "", |f| unsafe { fmi2GetRealOutputDerivatives(f.c, null(), 0, null(), null_mut()) }),
        case!("fmi2GetDirectionalDerivative", "nUnknown, nKnown", "0 with NULL arrays", StepComplete, fmi2OK, "", |f| unsafe { fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null_mut()) }),
        case!("fmi2SetDebugLogging", "nCategories", "0 with NULL: all debug categories", Instantiated, fmi2OK, "", |f| unsafe { fmi2SetDebugLogging(f.c, fmi2True, 0, null()) }),

        // --- huge nvr ---
        case!("fmi2GetReal", "nvr", "SIZE_MAX with NULL vr", StepComplete, fmi2Error, "fmi2GetReal: vr is NULL", |f| unsafe { fmi2GetReal(f.c, null(), HUGE, null_mut()) }),
        case!("fmi2GetReal", "nvr", "SIZE_MAX with real arrays", StepComplete, fmi2Error, "fmi2GetReal: vr: length 18446744073709551615 is too large", |f| { let r = [vr::M]; let mut v = [0.0]; unsafe { fmi2GetReal(f.c, r.as_ptr(), HUGE, v.as_mut_ptr()) } }),
        case!("fmi2SetReal", "nvr", "SIZE_MAX with real arrays", StepComplete, fmi2Error, "fmi2SetReal: vr: length 18446744073709551615 is too large", |f| { let r = [vr::H]; let v = [0.0]; unsafe { fmi2SetReal(f.c, r.as_ptr(), HUGE, v.as_ptr()) } }),
        case!("fmi2GetInteger", "nvr", "SIZE_MAX with real arrays", StepComplete, fmi2Error, "fmi2GetInteger: vr: length 18446744073709551615 is too large", |f| { let r = [vr::ANHYSTERETIC]; let mut v = [0]; unsafe { fmi2GetInteger(f.c, r.as_ptr(), HUGE, v.as_mut_ptr()) } }),
        case!("fmi2SetInteger", "nvr", "2^62 with real arrays", Instantiated, fmi2Error, "fmi2SetInteger: vr: length 4611686018427387904 is too large", |f| { let r = [vr::ANHYSTERETIC]; let v = [1]; unsafe { fmi2SetInteger(f.c, r.as_ptr(), 1 << 62, v.as_ptr()) } }),
        case!("fmi2GetBoolean", "nvr", "SIZE_MAX with real arrays", StepComplete, fmi2Error, "fmi2GetBoolean: vr: length 18446744073709551615 is too large", |f| { let r = [vr::SERIES]; let mut v = [0]; unsafe { fmi2GetBoolean(f.c, r.as_ptr(), HUGE, v.as_mut_ptr()) } }),
        case!("fmi2SetBoolean", "nvr", "SIZE_MAX with real arrays", Instantiated, fmi2Error, "fmi2SetBoolean: vr: length 18446744073709551615 is too large", |f| { let r = [vr::SERIES]; let v = [0]; unsafe { fmi2SetBoolean(f.c, r.as_ptr(), HUGE, v.as_ptr()) } }),
        case!("fmi2GetString", "nvr", "SIZE_MAX with real arrays", StepComplete, fmi2Error, "fmi2GetString: value: length 18446744073709551615 is too large", |f| { let r = [1u32]; let mut v = [null()]; unsafe { fmi2GetString(f.c, r.as_ptr(), HUGE, v.as_mut_ptr()) } }),
        case!("fmi2SetString", "nvr", "SIZE_MAX with real arrays", Instantiated, fmi2Error, "fmi2SetString: value: length 18446744073709551615 is too large", |f| { let r = [1u32]; let v = [c"x".as_ptr()]; unsafe { fmi2SetString(f.c, r.as_ptr(), HUGE, v.as_ptr()) } }),
        case!("fmi2SetDebugLogging", "nCategories", "SIZE_MAX with a real array", Instantiated, fmi2Error, "fmi2SetDebugLogging: categories: length 18446744073709551615 is too large", |f| { let v = [c"logCalls".as_ptr()]; unsafe { fmi2SetDebugLogging(f.c, fmi2True, HUGE, v.as_ptr()) } }),
        case!("fmi2GetDirectionalDerivative", "nKnown", "SIZE_MAX with real arrays", StepComplete, fmi2Error, "fmi2GetDirectionalDerivative: vKnown_ref: length 18446744073709551615 is too large", |f| { let (u, k, dk, mut du) = (vr::M, vr::H, 1.0, 0.0); unsafe { fmi2GetDirectionalDerivative(f.c, &u, 1, &k, HUGE, &dk, &mut du) } }),
        case!("fmi2SetRealInputDerivatives", "nvr", "SIZE_MAX with real arrays", StepComplete, fmi2Error, "fmi2SetRealInputDerivatives: vr: length 18446744073709551615 is too large", |f| { let (r, o, d) = (vr::H, 1, 1.0); unsafe { fmi2SetRealInputDerivatives(f.c, &r, HUGE, &o, &d) } }),
        case!("fmi2GetRealOutputDerivatives", "nvr", "SIZE_MAX with real arrays", StepComplete, fmi2Error, "fmi2GetRealOutputDerivatives: vr: length 18446744073709551615 is too large", |f| { let (r, o, mut d) = (vr::M, 1, 0.0); unsafe { fmi2GetRealOutputDerivatives(f.c, &r, HUGE, &o, &mut d) } }),

        // --- NULL argument pointers ---
        case!("fmi2GetReal", "vr", "NULL", StepComplete, fmi2Error, "fmi2GetReal: vr is NULL", |f| { let mut v = 0.0; unsafe { fmi2GetReal(f.c, null(), 1, &mut v) } }),
        case!("fmi2GetReal", "value", "NULL", StepComplete, fmi2Error, "fmi2GetReal: value is NULL", |f| { let r = vr::M; unsafe { fmi2GetReal(f.c, &r, 1, null_mut()) } }),
        case!("fmi2SetReal", "vr", "NULL", StepComplete, fmi2Error, "fmi2SetReal: vr is NULL", |f| { let v = 0.0; unsafe { fmi2SetReal(f.c, null(), 1, &v) } }),
        case!("fmi2SetReal", "value", "NULL", StepComplete, fmi2Error, "fmi2SetReal: value is NULL", |f| { let r = vr::H; unsafe { fmi2SetReal(f.c, &r, 1, null()) } }),
        case!("fmi2GetInteger", "vr", "NULL", StepComplete, fmi2Error, "fmi2GetInteger: vr is NULL", |f| { let mut v = 0; unsafe { fmi2GetInteger(f.c, null(), 1, &mut v) } }),
        case!("fmi2GetInteger", "value", "NULL", StepComplete, fmi2Error, "fmi2GetInteger: value is NULL", |f| { let r = vr::ANHYSTERETIC; unsafe { fmi2GetInteger(f.c, &r, 1, null_mut()) } }),
        case!("fmi2SetInteger", "vr", "NULL", Instantiated, fmi2Error, "fmi2SetInteger: vr is NULL", |f| { let v = 1; unsafe { fmi2SetInteger(f.c, null(), 1, &v) } }),
        case!("fmi2SetInteger", "value", "NULL", Instantiated, fmi2Error, "fmi2SetInteger: value is NULL", |f| { let r = vr::ANHYSTERETIC; unsafe { fmi2SetInteger(f.c, &r, 1, null()) } }),
        case!("fmi2GetBoolean", "vr", "NULL", StepComplete, fmi2Error, "fmi2GetBoolean: vr is NULL", |f| { let mut v = 0; unsafe { fmi2GetBoolean(f.c, null(), 1, &mut v) } }),
        case!("fmi2GetBoolean", "value", "NULL", StepComplete, fmi2Error, "fmi2GetBoolean: value is NULL", |f| { let r = vr::SERIES; unsafe { fmi2GetBoolean(f.c, &r, 1, null_mut()) } }),
        case!("fmi2SetBoolean", "vr", "NULL", Instantiated, fmi2Error, "fmi2SetBoolean: vr is NULL", |f| { let v = 1; unsafe { fmi2SetBoolean(f.c, null(), 1, &v) } }),
        case!("fmi2SetBoolean", "value", "NULL", Instantiated, fmi2Error, "fmi2SetBoolean: value is NULL", |f| { let r = vr::SERIES; unsafe { fmi2SetBoolean(f.c, &r, 1, null()) } }),
        case!("fmi2GetString", "vr", "NULL", StepComplete, fmi2Error, "fmi2GetString: vr is NULL", |f| { let mut v: fmi2String = null(); unsafe { fmi2GetString(f.c, null(), 1, &mut v) } }),
        case!("fmi2GetString", "value", "NULL", StepComplete, fmi2Error, "fmi2GetString: value is NULL", |f| { let r = 1u32; unsafe { fmi2GetString(f.c, &r, 1, null_mut()) } }),
        case!("fmi2SetString", "vr", "NULL", Instantiated, fmi2Error, "fmi2SetString: vr is NULL", |f| { let v = c"x".as_ptr(); unsafe { fmi2SetString(f.c, null(), 1, &v) } }),
        case!("fmi2SetString", "value", "NULL", Instantiated, fmi2Error, "fmi2SetString: value is NULL", |f| { let r = 1u32; unsafe { fmi2SetString(f.c, &r, 1, null()) } }),
        case!("fmi2SetDebugLogging", "categories", "NULL with nCategories = 1", Instantiated, fmi2Error, "fmi2SetDebugLogging: categories is NULL", |f| unsafe { fmi2SetDebugLogging(f.c, fmi2True, 1, null()) }),
        case!("fmi2SetDebugLogging", "categories[0]", "NULL", Instantiated, fmi2Error, "fmi2SetDebugLogging: categories[0] is NULL", |f| { let v: [fmi2String; 1] = [null()]; unsafe { fmi2SetDebugLogging(f.c, fmi2True, 1, v.as_ptr()) } }),
        case!("fmi2SetDebugLogging", "categories[0]", "\"logEverything\" (unknown)", Instantiated, fmi2Error, "fmi2SetDebugLogging: unknown log category \"logEverything\" (known: logStatusError, logStatusWarning, logCalls, logEvents)", |f| { let v = [c"logEverything".as_ptr()]; unsafe { fmi2SetDebugLogging(f.c, fmi2True, 1, v.as_ptr()) } }),
        case!("fmi2SetDebugLogging", "categories[0]", "not UTF-8", Instantiated, fmi2Error, "fmi2SetDebugLogging: categories[0] is not UTF-8", |f| { let v = [c"\xff\xfe".as_ptr()]; unsafe { fmi2SetDebugLogging(f.c, fmi2True, 1, v.as_ptr()) } }),
        case!("fmi2GetFMUstate", "FMUstate", "NULL", StepComplete, fmi2Error, "fmi2GetFMUstate: FMUstate is NULL", |f| unsafe { fmi2GetFMUstate(f.c, null_mut()) }),
        case!("fmi2GetFMUstate", "*FMUstate", "a pointer this instance did not create", StepComplete, fmi2Error, "fmi2GetFMUstate: FMU state", |f| { let mut x = 0u64; let mut p = &mut x as *mut u64 as fmi2FMUstate; unsafe { fmi2GetFMUstate(f.c, &mut p) } }),
        case!("fmi2SetFMUstate", "FMUstate", "NULL", StepComplete, fmi2Error, "fmi2SetFMUstate: FMU state 0x0 was not created by this instance or was freed", |f| unsafe { fmi2SetFMUstate(f.c, null_mut()) }),
        case!("fmi2SetFMUstate", "FMUstate", "another instance's state", StepComplete, fmi2Error, "fmi2SetFMUstate: FMU state", |f| { let o = Fmu::new(); let s = o.get_state(); unsafe { fmi2SetFMUstate(f.c, s) } }),
        case!("fmi2SetFMUstate", "FMUstate", "a freed state", StepComplete, fmi2Error, "was not created by this instance or was freed", |f| { let s = f.get_state(); let mut t = s; unsafe { fmi2FreeFMUstate(f.c, &mut t); fmi2SetFMUstate(f.c, s) } }),
        case!("fmi2FreeFMUstate", "FMUstate", "NULL", StepComplete, fmi2Error, "fmi2FreeFMUstate: FMUstate is NULL", |f| unsafe { fmi2FreeFMUstate(f.c, null_mut()) }),
        case!("fmi2FreeFMUstate", "*FMUstate", "NULL: nothing to do", StepComplete, fmi2OK, "", |f| { let mut p: fmi2FMUstate = null_mut(); unsafe { fmi2FreeFMUstate(f.c, &mut p) } }),
        case!("fmi2FreeFMUstate", "*FMUstate", "freed twice", StepComplete, fmi2Error, "fmi2FreeFMUstate: FMU state", |f| { let s = f.get_state(); let (mut a, mut b) = (s, s); unsafe { fmi2FreeFMUstate(f.c, &mut a); fmi2FreeFMUstate(f.c, &mut b) } }),
        case!("fmi2SerializedFMUstateSize", "FMUstate", "NULL", StepComplete, fmi2Error, "fmi2SerializedFMUstateSize: FMU state 0x0 was not created", |f| { let mut n = 0; unsafe { fmi2SerializedFMUstateSize(f.c, null_mut(), &mut n) } }),
        case!("fmi2SerializedFMUstateSize", "size", "NULL", StepComplete, fmi2Error, "fmi2SerializedFMUstateSize: size is NULL", |f| { let s = f.get_state(); unsafe { fmi2SerializedFMUstateSize(f.c, s, null_mut()) } }),
        case!("fmi2SerializeFMUstate", "FMUstate", "NULL", StepComplete, fmi2Error, "fmi2SerializeFMUstate: FMU state 0x0 was not created", |f| { let mut b = [0u8; 8]; unsafe { fmi2SerializeFMUstate(f.c, null_mut(), b.as_mut_ptr() as *mut fmi2Byte, 8) } }),
        case!("fmi2SerializeFMUstate", "serializedState", "NULL", StepComplete, fmi2Error, "fmi2SerializeFMUstate: serializedState is NULL", |f| { let s = f.get_state(); unsafe { fmi2SerializeFMUstate(f.c, s, null_mut(), 100) } }),
        case!("fmi2SerializeFMUstate", "size", "one byte short", StepComplete, fmi2Error, "fmi2SerializeFMUstate: buffer size", |f| { let s = f.get_state(); let n = f.serialize(s).len() - 1; let mut b = vec![0u8; n]; unsafe { fmi2SerializeFMUstate(f.c, s, b.as_mut_ptr() as *mut fmi2Byte, n) } }),
        case!("fmi2SerializeFMUstate", "size", "0 (with NULL)", StepComplete, fmi2Error, "fmi2SerializeFMUstate: buffer size 0 is not the serialized size", |f| { let s = f.get_state(); unsafe { fmi2SerializeFMUstate(f.c, s, null_mut(), 0) } }),
        case!("fmi2DeSerializeFMUstate", "serializedState", "NULL with size > 0", StepComplete, fmi2Error, "fmi2DeSerializeFMUstate: serializedState is NULL", |f| { let mut p = null_mut(); unsafe { fmi2DeSerializeFMUstate(f.c, null(), 100, &mut p) } }),
        case!("fmi2DeSerializeFMUstate", "FMUstate", "NULL", StepComplete, fmi2Error, "fmi2DeSerializeFMUstate: FMUstate is NULL", |f| { let s = f.get_state(); let b = f.serialize(s); unsafe { fmi2DeSerializeFMUstate(f.c, b.as_ptr() as *const fmi2Byte, b.len(), null_mut()) } }),
        case!("fmi2GetDirectionalDerivative", "vUnknown_ref", "NULL", StepComplete, fmi2Error, "fmi2GetDirectionalDerivative: vUnknown_ref is NULL", |f| { let (k, dk, mut du) = (vr::H, 1.0, 0.0); unsafe { fmi2GetDirectionalDerivative(f.c, null(), 1, &k, 1, &dk, &mut du) } }),
        case!("fmi2GetDirectionalDerivative", "vKnown_ref", "NULL", StepComplete, fmi2Error, "fmi2GetDirectionalDerivative: vKnown_ref is NULL", |f| { let (u, dk, mut du) = (vr::M, 1.0, 0.0); unsafe { fmi2GetDirectionalDerivative(f.c, &u, 1, null(), 1, &dk, &mut du) } }),
        case!("fmi2GetDirectionalDerivative", "dvKnown", "NULL", StepComplete, fmi2Error, "fmi2GetDirectionalDerivative: dvKnown is NULL", |f| { let (u, k, mut du) = (vr::M, vr::H, 0.0); unsafe { fmi2GetDirectionalDerivative(f.c, &u, 1, &k, 1, null(), &mut du) } }),
        case!("fmi2GetDirectionalDerivative", "dvUnknown", "NULL", StepComplete, fmi2Error, "fmi2GetDirectionalDerivative: dvUnknown is NULL", |f| { let (u, k, dk) = (vr::M, vr::H, 1.0); unsafe { fmi2GetDirectionalDerivative(f.c, &u, 1, &k, 1, &dk, null_mut()) } }),
        case!("fmi2SetRealInputDerivatives", "vr", "NULL", StepComplete, fmi2Error, "fmi2SetRealInputDerivatives: vr is NULL", |f| { let (o, d) = (1, 1.0); unsafe { fmi2SetRealInputDerivatives(f.c, null(), 1, &o, &d) } }),
        case!("fmi2SetRealInputDerivatives", "order", "NULL", StepComplete, fmi2Error, "fmi2SetRealInputDerivatives: order is NULL", |f| { let (r, d) = (vr::H, 1.0); unsafe { fmi2SetRealInputDerivatives(f.c, &r, 1, null(), &d) } }),
        case!("fmi2SetRealInputDerivatives", "value", "NULL", StepComplete, fmi2Error, "fmi2SetRealInputDerivatives: value is NULL", |f| { let (r, o) = (vr::H, 1); unsafe { fmi2SetRealInputDerivatives(f.c, &r, 1, &o, null()) } }),
        case!("fmi2GetRealOutputDerivatives", "vr", "NULL", StepComplete, fmi2Error, "fmi2GetRealOutputDerivatives: vr is NULL", |f| { let (o, mut d) = (1, 0.0); unsafe { fmi2GetRealOutputDerivatives(f.c, null(), 1, &o, &mut d) } }),
        case!("fmi2GetRealOutputDerivatives", "order", "NULL", StepComplete, fmi2Error, "fmi2GetRealOutputDerivatives: order is NULL", |f| { let (r, mut d) = (vr::M, 0.0); unsafe { fmi2GetRealOutputDerivatives(f.c, &r, 1, null(), &mut d) } }),
        case!("fmi2GetRealOutputDerivatives", "value", "NULL", StepComplete, fmi2Error, "fmi2GetRealOutputDerivatives: value is NULL", |f| { let (r, o) = (vr::M, 1); unsafe { fmi2GetRealOutputDerivatives(f.c, &r, 1, &o, null_mut()) } }),
        case!("fmi2GetStatus", "value", "NULL", StepComplete, fmi2Error, "fmi2GetStatus: value is NULL", |f| unsafe { fmi2GetStatus(f.c, fmi2DoStepStatus, null_mut()) }),
        case!("fmi2GetRealStatus", "value", "NULL", StepComplete, fmi2Error, "fmi2GetRealStatus: value is NULL", |f| unsafe { fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, null_mut()) }),
        case!("fmi2GetIntegerStatus", "value", "NULL", StepComplete, fmi2Error, "fmi2GetIntegerStatus: value is NULL", |f| unsafe { fmi2GetIntegerStatus(f.c, fmi2DoStepStatus, null_mut()) }),
        case!("fmi2GetBooleanStatus", "value", "NULL", StepComplete, fmi2Error, "fmi2GetBooleanStatus: value is NULL", |f| unsafe { fmi2GetBooleanStatus(f.c, fmi2Terminated, null_mut()) }),
        case!("fmi2GetStringStatus", "value", "NULL", StepComplete, fmi2Error, "fmi2GetStringStatus: value is NULL", |f| unsafe { fmi2GetStringStatus(f.c, fmi2PendingStatus, null_mut()) }),
        case!("fmi2GetStatus", "s", "fmi2PendingStatus (not available)", StepComplete, fmi2Discard, "fmi2GetStatus: status kind 1 is not available", |f| { let mut v = 0; unsafe { fmi2GetStatus(f.c, fmi2PendingStatus, &mut v) } }),
        case!("fmi2GetRealStatus", "s", "99 (no such kind)", StepComplete, fmi2Discard, "fmi2GetRealStatus: status kind 99 is not available", |f| { let mut v = 0.0; unsafe { fmi2GetRealStatus(f.c, 99, &mut v) } }),
        case!("fmi2GetIntegerStatus", "s", "any kind (none available)", StepComplete, fmi2Discard, "fmi2GetIntegerStatus: status kind 0 is not available", |f| { let mut v = 0; unsafe { fmi2GetIntegerStatus(f.c, fmi2DoStepStatus, &mut v) } }),
        case!("fmi2GetBooleanStatus", "s", "-1 (no such kind)", StepComplete, fmi2Discard, "fmi2GetBooleanStatus: status kind -1 is not available", |f| { let mut v = 0; unsafe { fmi2GetBooleanStatus(f.c, -1i32 as fmi2StatusKind, &mut v) } }),
        case!("fmi2GetStringStatus", "s", "fmi2DoStepStatus (not available)", StepComplete, fmi2Discard, "fmi2GetStringStatus: status kind 0 is not available", |f| { let mut v: fmi2String = null(); unsafe { fmi2GetStringStatus(f.c, fmi2DoStepStatus, &mut v) } }),

        // --- fmi2SetupExperiment ---
        case!("fmi2SetupExperiment", "startTime", "NaN", Instantiated, fmi2Error, "fmi2SetupExperiment: startTime = NaN is not finite", |f| unsafe { fmi2SetupExperiment(f.c, 0, 0.0, f64::NAN, 0, 0.0) }),
        case!("fmi2SetupExperiment", "startTime", "+Inf", Instantiated, fmi2Error, "fmi2SetupExperiment: startTime = inf is not finite", |f| unsafe { fmi2SetupExperiment(f.c, 0, 0.0, f64::INFINITY, 0, 0.0) }),
        case!("fmi2SetupExperiment", "startTime", "-Inf", Instantiated, fmi2Error, "fmi2SetupExperiment: startTime = -inf is not finite", |f| unsafe { fmi2SetupExperiment(f.c, 0, 0.0, f64::NEG_INFINITY, 0, 0.0) }),
        case!("fmi2SetupExperiment", "tolerance", "NaN (defined)", Instantiated, fmi2Error, "fmi2SetupExperiment: tolerance = NaN: must be finite and > 0", |f| unsafe { fmi2SetupExperiment(f.c, 1, f64::NAN, 0.0, 0, 0.0) }),
        case!("fmi2SetupExperiment", "tolerance", "0 (defined)", Instantiated, fmi2Error, "fmi2SetupExperiment: tolerance = 0: must be finite and > 0", |f| unsafe { fmi2SetupExperiment(f.c, 1, 0.0, 0.0, 0, 0.0) }),
        case!("fmi2SetupExperiment", "tolerance", "-1 (defined)", Instantiated, fmi2Error, "fmi2SetupExperiment: tolerance = -1: must be finite and > 0", |f| unsafe { fmi2SetupExperiment(f.c, 1, -1.0, 0.0, 0, 0.0) }),
        case!("fmi2SetupExperiment", "tolerance", "+Inf (defined)", Instantiated, fmi2Error, "fmi2SetupExperiment: tolerance = inf: must be finite and > 0", |f| unsafe { fmi2SetupExperiment(f.c, 1, f64::INFINITY, 0.0, 0, 0.0) }),
        case!("fmi2SetupExperiment", "tolerance", "NaN (not defined: ignored)", Instantiated, fmi2OK, "", |f| unsafe { fmi2SetupExperiment(f.c, 0, f64::NAN, 0.0, 0, 0.0) }),
        case!("fmi2SetupExperiment", "tolerance", "1e-4 (looser than the parameter, which applies; an event under logEvents)", Instantiated, fmi2OK, "", |f| unsafe { fmi2SetupExperiment(f.c, 1, 1e-4, 0.0, 0, 0.0) }),
        case!("fmi2SetupExperiment", "tolerance", "1 (looser than the parameter, which applies; an event under logEvents)", Instantiated, fmi2OK, "", |f| unsafe { fmi2SetupExperiment(f.c, 1, 1.0, 0.0, 0, 0.0) }),
        case!("fmi2SetupExperiment", "tolerance", "1e-300 (clamped)", Instantiated, fmi2Warning, "tolerance 1e-300 is below the integrator's range; using 1e-14", |f| unsafe { fmi2SetupExperiment(f.c, 1, 1e-300, 0.0, 0, 0.0) }),
        case!("fmi2DoStep", "communicationStepSize", "past stopTime", StepComplete, fmi2Error, "fmi2DoStep: the step to 2.5 goes past stopTime = 2.0", |f| { unsafe { fmi2Reset(f.c); fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 1, 2.0) }; f.enter(); f.exit(); f.step(0.0, 2.5) }),
        case!("fmi2SetupExperiment", "stopTime", "before startTime", Instantiated, fmi2Error, "fmi2SetupExperiment: stopTime = 1 is before startTime = 2", |f| unsafe { fmi2SetupExperiment(f.c, 0, 0.0, 2.0, 1, 1.0) }),
        case!("fmi2SetupExperiment", "stopTime", "NaN (defined)", Instantiated, fmi2Error, "fmi2SetupExperiment: stopTime = NaN is before startTime = 0", |f| unsafe { fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 1, f64::NAN) }),
        case!("fmi2SetupExperiment", "stopTime", "NaN (not defined: ignored)", Instantiated, fmi2OK, "", |f| unsafe { fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, f64::NAN) }),

        // --- fmi2DoStep ---
        case!("fmi2DoStep", "communicationStepSize", "0", StepComplete, fmi2Error, "fmi2DoStep: communicationStepSize = 0: must be finite and > 0", |f| f.step(0.0, 0.0)),
        case!("fmi2DoStep", "communicationStepSize", "-1e-3", StepComplete, fmi2Error, "fmi2DoStep: communicationStepSize = -0.001: must be finite and > 0", |f| f.step(0.0, -1e-3)),
        case!("fmi2DoStep", "communicationStepSize", "NaN", StepComplete, fmi2Error, "fmi2DoStep: communicationStepSize = NaN: must be finite and > 0", |f| f.step(0.0, f64::NAN)),
        case!("fmi2DoStep", "communicationStepSize", "+Inf", StepComplete, fmi2Error, "fmi2DoStep: communicationStepSize = inf: must be finite and > 0", |f| f.step(0.0, f64::INFINITY)),
        case!("fmi2DoStep", "communicationStepSize", "5e-324 (smallest positive)", StepComplete, fmi2OK, "", |f| f.step(0.0, 5e-324)),
        case!("fmi2DoStep", "currentCommunicationPoint", "NaN", StepComplete, fmi2Error, "fmi2DoStep: currentCommunicationPoint = NaN is not finite", |f| f.step(f64::NAN, 1e-3)),
        case!("fmi2DoStep", "currentCommunicationPoint", "-Inf", StepComplete, fmi2Error, "fmi2DoStep: currentCommunicationPoint = -inf is not finite", |f| f.step(f64::NEG_INFINITY, 1e-3)),
        case!("fmi2DoStep", "currentCommunicationPoint", "0.5 at t = 0 (not the previous end)", StepComplete, fmi2Error, "fmi2DoStep: currentCommunicationPoint = 0.5 is not the end of the previous step, 0", |f| f.step(0.5, 1e-3)),
        case!("fmi2DoStep", "currentCommunicationPoint", "repeats the previous step's start", StepComplete, fmi2Error, "fmi2DoStep: currentCommunicationPoint = 0 is not the end of the previous step, 0.001", |f| { f.step(0.0, 1e-3); f.step(0.0, 1e-3) }),
        case!("fmi2DoStep", "currentCommunicationPoint", "skips ahead of the previous end", StepComplete, fmi2Error, "fmi2DoStep: currentCommunicationPoint = 0.002 is not the end of the previous step, 0.001", |f| { f.step(0.0, 1e-3); f.step(2e-3, 1e-3) }),
        case!("fmi2DoStep", "currentCommunicationPoint", "accumulated t += h rounding (within 1e-9 relative)", StepComplete, fmi2OK, "", |f| { let mut t = 0.0; for _ in 0..10 { f.step(t, 0.1); t += 0.1; } f.step(1.0, 0.1) }),
        case!("fmi2DoStep", "t + h", "overflows to +Inf", StepComplete, fmi2Error, "fmi2DoStep: the end of the step, 1e308 + 1.7e308, is not finite", |f| {
            unsafe { fmi2Reset(f.c); fmi2SetupExperiment(f.c, 0, 0.0, 1e308, 0, 0.0) };
            f.enter(); f.exit(); f.clear_log();
            f.step(1e308, 1.7e308)
        }),

        // --- serialized FMU states ---
        case!("fmi2DeSerializeFMUstate", "serializedState", "zero-length (NULL, 0)", StepComplete, fmi2Error, "fmi2DeSerializeFMUstate: serialized state too short: 0 bytes, the header alone is 62", |f| deser(f, &[])),
        case!("fmi2DeSerializeFMUstate", "serializedState", "truncated by one byte", StepComplete, fmi2Error, "serialized state is truncated or padded", |f| { let s = f.get_state(); let b = f.serialize(s); deser(f, &b[..b.len() - 1]) }),
        case!("fmi2DeSerializeFMUstate", "serializedState", "truncated inside the header", StepComplete, fmi2Error, "serialized state too short: 30 bytes", |f| { let s = f.get_state(); let b = f.serialize(s); deser(f, &b[..30]) }),
        case!("fmi2DeSerializeFMUstate", "serializedState", "padded by one byte", StepComplete, fmi2Error, "serialized state is truncated or padded", |f| { let s = f.get_state(); let mut b = f.serialize(s); b.push(0); deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "serializedState", "one payload bit flipped", StepComplete, fmi2Error, "serialized state is corrupt (checksum mismatch)", |f| { let s = f.get_state(); let mut b = f.serialize(s); let i = b.len() - 3; b[i] ^= 4; deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "serializedState", "a foreign file (ZIP header)", StepComplete, fmi2Error, "not a serialized state of this FMU (wrong magic bytes)", |f| deser(f, b"PK\x03\x04 this is some other file entirely, long enough for a header")),
        case!("fmi2DeSerializeFMUstate", "serializedState", "format version 1 (an older FMU)", StepComplete, fmi2Error, "serialized state has format version 1, this FMU reads version 6", |f| { let s = f.get_state(); let mut b = f.serialize(s); b[8] = 1; deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "serializedState", "another model's GUID", StepComplete, fmi2Error, "serialized state belongs to model", |f| { let s = f.get_state(); let mut b = f.serialize(s); b[14] ^= 1; deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "serializedState", "all zeros", StepComplete, fmi2Error, "wrong magic bytes", |f| deser(f, &[0u8; 200])),
        case!("fmi2DeSerializeFMUstate", "payload", "valid checksum, garbage payload", StepComplete, fmi2Error, "serialized state is invalid: the call state 255 is not a state (0..=5 or 7)", |f| { let b = forged(f, |p| { p.clear(); p.extend([0xff; 16]); }); deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "payload", "valid checksum, payload truncated", StepComplete, fmi2Error, "serialized state ends inside", |f| { let b = forged(f, |p| { p.truncate(p.len() / 2); }); deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "payload", "valid checksum, bytes after the payload", StepComplete, fmi2Error, "serialized state has 1 bytes after its payload", |f| { let b = forged(f, |p| p.push(0)); deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "payload", "valid checksum, state fatal", StepComplete, fmi2Error, "serialized state is in state fatal", |f| { let b = forged(f, |p| p[0] = 6); deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "payload", "valid checksum, state 8 (none)", StepComplete, fmi2Error, "serialized state is invalid: the call state 8 is not a state (0..=5 or 7)", |f| { let b = forged(f, |p| p[0] = 8); deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "payload", "valid checksum, Ms = -1", StepComplete, fmi2Error, "serialized state is invalid: the parameters: invalid parameter Ms = -1", |f| { let b = forged(f, |p| replace_f64(p, 7.65e5, -1.0)); deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "payload", "valid checksum, c = NaN", StepComplete, fmi2Error, "serialized state is invalid: the parameters: invalid parameter c = NaN", |f| { let b = forged(f, |p| replace_f64(p, 0.18, f64::NAN)); deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "payload", "valid checksum, v_max = 0", StepComplete, fmi2Error, "serialized state is invalid: invalid parameter v_max = 0", |f| { let b = forged(f, |p| replace_f64(p, 1e6, 0.0)); deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "payload", "valid checksum, tolerance = -1e-8", StepComplete, fmi2Error, "serialized state is invalid: invalid parameter tolerance = -1e-8: must satisfy 1e-14 <= tolerance <= 1e-3", |f| { let b = forged(f, |p| replace_f64(p, 1e-8, -1e-8)); deser(f, &b) }),
        case!("fmi2DeSerializeFMUstate", "payload", "valid checksum, tolerance = 1e-300", StepComplete, fmi2Error, "serialized state is invalid: invalid parameter tolerance = 1e-300: must satisfy 1e-14 <= tolerance <= 1e-3", |f| { let b = forged(f, |p| replace_f64(p, 1e-8, 1e-300)); deser(f, &b) }),

        // --- Model Exchange functions (exported for importers that resolve them all) ---
        case!("fmi2EnterEventMode", "(all)", "Model Exchange", StepComplete, fmi2Error, "fmi2EnterEventMode: this FMU is co-simulation only: the Model Exchange functions are not supported", |f| unsafe { fmi2EnterEventMode(f.c) }),
        case!("fmi2NewDiscreteStates", "(all)", "Model Exchange", StepComplete, fmi2Error, "fmi2NewDiscreteStates: this FMU is co-simulation only: the Model Exchange functions are not supported", |f| { let mut e = fmi2EventInfo { newDiscreteStatesNeeded: 0, terminateSimulation: 0, nominalsOfContinuousStatesChanged: 0, valuesOfContinuousStatesChanged: 0, nextEventTimeDefined: 0, nextEventTime: 0.0 }; unsafe { fmi2NewDiscreteStates(f.c, &mut e) } }),
        case!("fmi2EnterContinuousTimeMode", "(all)", "Model Exchange", StepComplete, fmi2Error, "fmi2EnterContinuousTimeMode: this FMU is co-simulation only: the Model Exchange functions are not supported", |f| unsafe { fmi2EnterContinuousTimeMode(f.c) }),
        case!("fmi2CompletedIntegratorStep", "(all)", "Model Exchange", StepComplete, fmi2Error, "fmi2CompletedIntegratorStep: this FMU is co-simulation only: the Model Exchange functions are not supported", |f| { let (mut a, mut b) = (0, 0); unsafe { fmi2CompletedIntegratorStep(f.c, 0, &mut a, &mut b) } }),
        case!("fmi2SetTime", "(all)", "Model Exchange", Instantiated, fmi2Error, "fmi2SetTime: this FMU is co-simulation only: the Model Exchange functions are not supported", |f| unsafe { fmi2SetTime(f.c, 0.0) }),
        case!("fmi2SetContinuousStates", "(all)", "Model Exchange", StepComplete, fmi2Error, "fmi2SetContinuousStates: this FMU is co-simulation only: the Model Exchange functions are not supported", |f| unsafe { fmi2SetContinuousStates(f.c, null(), 0) }),
        case!("fmi2GetDerivatives", "(all)", "Model Exchange", StepComplete, fmi2Error, "fmi2GetDerivatives: this FMU is co-simulation only: the Model Exchange functions are not supported", |f| unsafe { fmi2GetDerivatives(f.c, null_mut(), 0) }),
        case!("fmi2GetEventIndicators", "(all)", "Model Exchange", StepComplete, fmi2Error, "fmi2GetEventIndicators: this FMU is co-simulation only: the Model Exchange functions are not supported", |f| unsafe { fmi2GetEventIndicators(f.c, null_mut(), 0) }),
        case!("fmi2GetContinuousStates", "(all)", "Model Exchange", StepComplete, fmi2Error, "fmi2GetContinuousStates: this FMU is co-simulation only: the Model Exchange functions are not supported", |f| unsafe { fmi2GetContinuousStates(f.c, null_mut(), 0) }),
        case!("fmi2GetNominalsOfContinuousStates", "(all)", "Model Exchange", StepComplete, fmi2Error, "fmi2GetNominalsOfContinuousStates: this FMU is co-simulation only: the Model Exchange functions are not supported", |f| unsafe { fmi2GetNominalsOfContinuousStates(f.c, null_mut(), 0) }),
    ]
}

fn check(case: &Case) -> Result<(), String> {
    let fmu = start(case.start);
    let status = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| (case.run)(&fmu)))
        .map_err(|_| {
            format!(
                "{} / {} / {}: panicked",
                case.function, case.argument, case.situation
            )
        })?;
    let logged: Vec<Message> = fmu
        .messages()
        .into_iter()
        .filter(|m| m.status != fmi2OK)
        .collect();
    let mut problems = Vec::new();
    if status != case.status {
        problems.push(format!(
            "status {} instead of {}",
            status_name(status),
            status_name(case.status)
        ));
    }
    if case.message.is_empty() {
        if !logged.is_empty() {
            problems.push(format!(
                "logged {:?}",
                logged.iter().map(|m| &m.text).collect::<Vec<_>>()
            ));
        }
    } else if !logged.iter().any(|m| m.text.contains(case.message)) {
        problems.push(format!(
            "message {:?} not among {:?}",
            case.message,
            logged.iter().map(|m| &m.text).collect::<Vec<_>>()
        ));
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

// ---------------------------------------------------------------------------
// A NULL component: every function returns fmi2Error and there is nobody to
// log to (fmi2FreeInstance(NULL) does nothing).

fn call_with_null_component(call: Call) -> Option<fmi2Status> {
    let n = N;
    let mut x = 0.0;
    let mut i = 0;
    let mut st: fmi2Status = fmi2OK;
    let mut p: fmi2FMUstate = null_mut();
    let mut s: fmi2String = null();
    let mut z = 0usize;
    let r = vr::M;
    let o = 1;
    unsafe {
        Some(match call {
            Call::SetDebugLogging => fmi2SetDebugLogging(n, 1, 0, null()),
            Call::FreeInstance => {
                fmi2FreeInstance(n);
                return None;
            }
            Call::SetupExperiment => fmi2SetupExperiment(n, 0, 0.0, 0.0, 0, 0.0),
            Call::EnterInitializationMode => fmi2EnterInitializationMode(n),
            Call::ExitInitializationMode => fmi2ExitInitializationMode(n),
            Call::Terminate => fmi2Terminate(n),
            Call::Reset => fmi2Reset(n),
            Call::GetReal => fmi2GetReal(n, &r, 1, &mut x),
            Call::GetInteger => fmi2GetInteger(n, &r, 1, &mut i),
            Call::GetBoolean => fmi2GetBoolean(n, &r, 1, &mut i),
            Call::GetString => fmi2GetString(n, &r, 1, &mut s),
            Call::SetReal => fmi2SetReal(n, &r, 1, &x),
            Call::SetInteger => fmi2SetInteger(n, &r, 1, &i),
            Call::SetBoolean => fmi2SetBoolean(n, &r, 1, &i),
            Call::SetString => fmi2SetString(n, &r, 1, &s),
            Call::GetFMUstate => fmi2GetFMUstate(n, &mut p),
            Call::SetFMUstate => fmi2SetFMUstate(n, p),
            Call::FreeFMUstate => fmi2FreeFMUstate(n, &mut p),
            Call::SerializedFMUstateSize => fmi2SerializedFMUstateSize(n, p, &mut z),
            Call::SerializeFMUstate => fmi2SerializeFMUstate(n, p, null_mut(), 0),
            Call::DeSerializeFMUstate => fmi2DeSerializeFMUstate(n, null(), 0, &mut p),
            Call::GetDirectionalDerivative => {
                fmi2GetDirectionalDerivative(n, &r, 1, &r, 1, &x, &mut x)
            }
            Call::SetRealInputDerivatives => fmi2SetRealInputDerivatives(n, &r, 1, &o, &x),
            Call::GetRealOutputDerivatives => fmi2GetRealOutputDerivatives(n, &r, 1, &o, &mut x),
            Call::DoStep => fmi2DoStep(n, 0.0, 1e-3, 0),
            Call::CancelStep => fmi2CancelStep(n),
            Call::GetStatus => fmi2GetStatus(n, 0, &mut st),
            Call::GetRealStatus => fmi2GetRealStatus(n, 2, &mut x),
            Call::GetIntegerStatus => fmi2GetIntegerStatus(n, 0, &mut i),
            Call::GetBooleanStatus => fmi2GetBooleanStatus(n, 3, &mut i),
            Call::GetStringStatus => fmi2GetStringStatus(n, 1, &mut s),
            model_exchange => call_model_exchange(n, model_exchange),
        })
    }
}

#[test]
fn a_null_component_is_an_error_for_every_function() {
    for call in Call::ALL {
        if let Some(s) = call_with_null_component(call) {
            assert_eq!(s, fmi2Error, "{}", call.name());
        }
    }
}

// ---------------------------------------------------------------------------
// Wrong-state calls.

/// The standard's table (FMI 2.0.4, section 4.2.4, co-simulation), written
/// down independently of `src/fmi2/calls.rs`: for each function the
/// states in which it may be called, out of
/// I = instantiated, N = initializationMode, C = stepComplete, F = stepFailed,
/// X = stepCanceled, T = terminated, E = error, Z = fatal. stepInProgress is
/// left out: fmi2DoStep never returns fmi2Pending here. fmi2FreeInstance is
/// also accepted in fatal (the host must be able to release the memory).
/// `None`: a Model Exchange function, which the co-simulation table does not
/// list; it must be refused with its reason in every state but fatal.
fn standard(call: Call) -> Option<&'static str> {
    Some(match call {
        Call::SetDebugLogging => "INCFXTE",
        Call::FreeInstance => "INCFXTEZ",
        Call::SetupExperiment | Call::EnterInitializationMode => "I",
        Call::ExitInitializationMode => "N",
        Call::Terminate => "CF",
        Call::Reset => "INCFXTE",
        Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => "NCFXTE",
        Call::SetReal | Call::SetInteger | Call::SetBoolean | Call::SetString => "INC",
        Call::GetFMUstate
        | Call::SetFMUstate
        | Call::FreeFMUstate
        | Call::SerializedFMUstateSize
        | Call::SerializeFMUstate
        | Call::DeSerializeFMUstate => "INCFXTE",
        Call::GetDirectionalDerivative => "NCFXTE",
        Call::SetRealInputDerivatives => "INC",
        Call::GetRealOutputDerivatives => "CFXTE",
        Call::DoStep => "C",
        Call::CancelStep => "",
        Call::GetStatus
        | Call::GetRealStatus
        | Call::GetIntegerStatus
        | Call::GetBooleanStatus
        | Call::GetStringStatus => "CFXT",
        Call::EnterEventMode
        | Call::NewDiscreteStates
        | Call::EnterContinuousTimeMode
        | Call::CompletedIntegratorStep
        | Call::SetTime
        | Call::SetContinuousStates
        | Call::GetDerivatives
        | Call::GetEventIndicators
        | Call::GetContinuousStates
        | Call::GetNominalsOfContinuousStates => return None,
    })
}

/// The core's states that are FMI 2.0's: all but Event Mode, which only an
/// FMI 3.0 instance enters.
fn fmi2_states() -> impl Iterator<Item = State> {
    State::ALL.into_iter().filter(|&s| s != State::EventMode)
}

fn letter(s: State) -> char {
    match s {
        State::Instantiated => 'I',
        State::InitializationMode => 'N',
        State::StepMode => 'C',
        State::EventMode => 'V',
        State::StepFailed => 'F',
        State::Terminated => 'T',
        State::Error => 'E',
        State::Fatal => 'Z',
    }
}

#[test]
fn the_state_table_is_the_standards() {
    for call in Call::ALL {
        assert!(
            !allowed(call, State::EventMode),
            "{} in Event Mode",
            call.name()
        );
        for state in fmi2_states() {
            let expected = match standard(call) {
                Some(letters) => letters.contains(letter(state)),
                None => state != State::Fatal,
            };
            assert_eq!(
                allowed(call, state),
                expected,
                "{} in {}",
                call.name(),
                state_name(state)
            );
        }
    }
}

/// An instance in `state`, or None for fatal, which no call enters, and for
/// Event Mode, which no FMI 2.0 instance enters. stepFailed and stepCanceled are reached by restoring an FMU state whose
/// serialized call state was set to them (fmi2DoStep fails only when the
/// integrator does, which valid inputs do not provoke).
fn in_state(state: State) -> Option<Fmu> {
    let fmu = Fmu::new();
    match state {
        State::Instantiated => {}
        State::InitializationMode => {
            fmu.setup();
            fmu.enter();
        }
        State::StepMode => fmu.initialize(),
        State::Terminated => {
            fmu.initialize();
            assert_eq!(unsafe { fmi2Terminate(fmu.c) }, fmi2OK);
        }
        State::Error => {
            assert_eq!(fmu.step(0.0, 1e-3), fmi2Error);
        }
        State::StepFailed => {
            fmu.initialize();
            let b = forged(&fmu, |p| p[0] = 3); // the call state: step failed
            let (s, st) = fmu.deserialize(&b);
            assert_eq!(s, fmi2OK, "{}", fmu.last_error());
            assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, st) }, fmi2OK);
        }
        State::Fatal | State::EventMode => return None,
    }
    fmu.clear_log();
    Some(fmu)
}

/// Calls `call` on `fmu` with valid arguments.
fn call_with_valid_arguments(fmu: &Fmu, call: Call) -> fmi2Status {
    let c = fmu.c;
    let mut x = 0.0;
    let mut i = 0;
    let mut st: fmi2Status = fmi2OK;
    let mut s: fmi2String = null();
    let rm = vr::M;
    let rh = vr::H;
    let o = 1;
    unsafe {
        match call {
            Call::SetDebugLogging => fmi2SetDebugLogging(c, 1, 0, null()),
            Call::FreeInstance => fmi2OK,
            Call::SetupExperiment => fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            Call::EnterInitializationMode => fmi2EnterInitializationMode(c),
            Call::ExitInitializationMode => fmi2ExitInitializationMode(c),
            Call::Terminate => fmi2Terminate(c),
            Call::Reset => fmi2Reset(c),
            Call::GetReal => fmi2GetReal(c, &rm, 1, &mut x),
            Call::GetInteger => {
                let r = vr::ANHYSTERETIC;
                fmi2GetInteger(c, &r, 1, &mut i)
            }
            Call::GetBoolean => {
                let r = vr::SERIES;
                fmi2GetBoolean(c, &r, 1, &mut i)
            }
            Call::GetString => fmi2GetString(c, null(), 0, &mut s),
            Call::SetReal => fmi2SetReal(c, &rh, 1, &x),
            Call::SetInteger => fmi2SetInteger(c, null(), 0, null()),
            Call::SetBoolean => fmi2SetBoolean(c, null(), 0, null()),
            Call::SetString => fmi2SetString(c, null(), 0, null()),
            Call::GetFMUstate => {
                let mut p = null_mut();
                let s = fmi2GetFMUstate(c, &mut p);
                fmi2FreeFMUstate(c, &mut p);
                s
            }
            Call::SetFMUstate => fmi2SetFMUstate(c, null_mut()),
            Call::FreeFMUstate => {
                let mut p = null_mut();
                fmi2FreeFMUstate(c, &mut p)
            }
            Call::SerializedFMUstateSize => {
                let mut n = 0;
                fmi2SerializedFMUstateSize(c, null_mut(), &mut n)
            }
            Call::SerializeFMUstate => fmi2SerializeFMUstate(c, null_mut(), null_mut(), 0),
            Call::DeSerializeFMUstate => {
                let mut p = null_mut();
                fmi2DeSerializeFMUstate(c, null(), 0, &mut p)
            }
            Call::GetDirectionalDerivative => {
                let dk = 1.0;
                fmi2GetDirectionalDerivative(c, &rm, 1, &rh, 1, &dk, &mut x)
            }
            Call::SetRealInputDerivatives => fmi2SetRealInputDerivatives(c, &rh, 1, &o, &x),
            Call::GetRealOutputDerivatives => fmi2GetRealOutputDerivatives(c, &rm, 1, &o, &mut x),
            Call::DoStep => fmi2DoStep(c, 0.0, 1e-3, 0),
            Call::CancelStep => fmi2CancelStep(c),
            Call::GetStatus => fmi2GetStatus(c, fmi2DoStepStatus, &mut st),
            Call::GetRealStatus => fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut x),
            Call::GetIntegerStatus => fmi2GetIntegerStatus(c, fmi2DoStepStatus, &mut i),
            Call::GetBooleanStatus => fmi2GetBooleanStatus(c, fmi2Terminated, &mut i),
            Call::GetStringStatus => fmi2GetStringStatus(c, fmi2PendingStatus, &mut s),
            model_exchange => call_model_exchange(c, model_exchange),
        }
    }
}

/// Calls the Model Exchange function `call` on `c` with arguments that would
/// be valid for a Model Exchange FMU without states or event indicators.
fn call_model_exchange(c: fmi2Component, call: Call) -> fmi2Status {
    let mut info = fmi2EventInfo {
        newDiscreteStatesNeeded: 0,
        terminateSimulation: 0,
        nominalsOfContinuousStatesChanged: 0,
        valuesOfContinuousStatesChanged: 0,
        nextEventTimeDefined: 0,
        nextEventTime: 0.0,
    };
    let (mut a, mut b) = (0, 0);
    unsafe {
        match call {
            Call::EnterEventMode => fmi2EnterEventMode(c),
            Call::NewDiscreteStates => fmi2NewDiscreteStates(c, &mut info),
            Call::EnterContinuousTimeMode => fmi2EnterContinuousTimeMode(c),
            Call::CompletedIntegratorStep => fmi2CompletedIntegratorStep(c, 0, &mut a, &mut b),
            Call::SetTime => fmi2SetTime(c, 0.0),
            Call::SetContinuousStates => fmi2SetContinuousStates(c, null(), 0),
            Call::GetDerivatives => fmi2GetDerivatives(c, null_mut(), 0),
            Call::GetEventIndicators => fmi2GetEventIndicators(c, null_mut(), 0),
            Call::GetContinuousStates => fmi2GetContinuousStates(c, null_mut(), 0),
            Call::GetNominalsOfContinuousStates => {
                fmi2GetNominalsOfContinuousStates(c, null_mut(), 0)
            }
            other => panic!("{} is not a Model Exchange function", other.name()),
        }
    }
}

fn illegal_message(call: Call, state: State) -> String {
    format!(
        "{}: illegal call in state {}",
        call.name(),
        state_name(state)
    )
}

#[test]
fn every_function_in_every_state() {
    let mut failures = Vec::new();
    for call in Call::ALL {
        for state in fmi2_states() {
            let Some(fmu) = in_state(state) else { continue };
            let status = call_with_valid_arguments(&fmu, call);
            let msg = illegal_message(call, state);
            let refused = fmu.messages().iter().any(|m| m.text.contains(&msg));
            if standard(call).is_none() {
                let named = fmu
                    .messages()
                    .iter()
                    .any(|m| m.text.starts_with(call.name()) && m.text.contains("this FMU"));
                if status != fmi2Error || !named {
                    failures.push(format!(
                        "{} in {}: expected a refusal saying why; got {}",
                        call.name(),
                        state_name(state),
                        status_name(status)
                    ));
                }
            } else if allowed(call, state) {
                if refused {
                    failures.push(format!("{msg}, but the table allows it"));
                }
            } else if status != fmi2Error || !refused {
                failures.push(format!(
                    "{} in {}: status {} and messages {:?}",
                    call.name(),
                    state_name(state),
                    status_name(status),
                    fmu.messages().iter().map(|m| &m.text).collect::<Vec<_>>()
                ));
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
    let mut out = String::new();
    out.push_str(
        "# Bad-input matrix\n\n\
         Generated from `tests/bad_input_matrix.rs`, which runs every row through the\n\
         exported functions and checks the status and that the message is logged\n\
         (the message column is a substring of the logged text). Do not edit by hand:\n\
         `UPDATE_BAD_INPUT_MATRIX=1 cargo test --test bad_input_matrix` rewrites it, and\n\
         the test `matrix_document_is_current` fails when it is stale.\n\n\
         Every `fmi2Error` also puts the instance into state `error` (FMI 2.0, 2.1.3),\n\
         from which `fmi2Reset`, `fmi2SetFMUstate`, the getters and\n\
         `fmi2FreeInstance` recover. For `fmi2Instantiate`, `fmi2Error` in the status\n\
         column means it returned NULL and `fmi2OK` that it returned an instance.\n\n",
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
    let nulls: Vec<Call> = Call::ALL.into_iter().collect();
    out.push_str(&format!(
        "\n## NULL component ({} functions)\n\n\
         Every function below returns `fmi2Error` for `c == NULL` and logs nothing (there is no\n\
         instance, hence no logger); `fmi2FreeInstance(NULL)` does nothing.\n\n",
        nulls.len()
    ));
    out.push_str(
        &nulls
            .iter()
            .map(|c| format!("`{}`", c.name()))
            .collect::<Vec<_>>()
            .join(", "),
    );
    out.push('\n');
    let mut rows = Vec::new();
    let supported: Vec<Call> = Call::ALL
        .into_iter()
        .filter(|&c| standard(c).is_some())
        .collect();
    for &call in &supported {
        for state in fmi2_states() {
            if !allowed(call, state) {
                rows.push((call, state));
            }
        }
    }
    out.push_str(&format!(
        "\n## Wrong-state calls ({} cases)\n\n\
         Every function in every state where the standard's table (section 4.2.4) does not\n\
         allow it, called with otherwise valid arguments. The call table of\n\
         `src/fmi2/calls.rs` is checked against an independent transcription of the\n\
         standard's. State `fatal` is never entered (no call returns `fmi2Fatal`), so its\n\
         rows are checked against the table only; stepFailed is reached by restoring an\n\
         FMU state recorded in it. There is no stepCanceled or stepInProgress: fmi2DoStep\n\
         completes before it returns. The Model Exchange functions ({}) are refused in every\n\
         state with their reason (rows above).\n\n",
        rows.len(),
        Call::ALL.len() - supported.len()
    ));
    out.push_str("| # | function | state | status | message |\n|---|---|---|---|---|\n");
    for (i, (call, state)) in rows.iter().enumerate() {
        out.push_str(&format!(
            "| {} | `{}` | {} | fmi2Error | `{}` |\n",
            i + 1,
            call.name(),
            state_name(*state),
            illegal_message(*call, *state)
        ));
    }
    out
}

#[test]
fn matrix_document_is_current() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/bad-input-matrix.md");
    let doc = document();
    if std::env::var_os("UPDATE_BAD_INPUT_MATRIX").is_some() {
        std::fs::write(path, &doc).expect("write the document");
    }
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        committed == doc,
        "docs/bad-input-matrix.md is stale: run UPDATE_BAD_INPUT_MATRIX=1 cargo test --test bad_input_matrix"
    );
}

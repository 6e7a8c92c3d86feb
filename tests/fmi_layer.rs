//! The FMI layer through its exported functions, without evaluating the model:
//! instantiation, the call-state table, argument checks, parameters, logging
//! and FMU-state serialization.

mod common;

use common::*;
use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmi2::types::*;
use jiles_atherton::fmu::interface::{items, vr, GUID};
use std::ffi::{CStr, CString};

#[test]
fn version_and_platform() {
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
    }
}

#[test]
fn wrong_guid_is_refused_with_a_message() {
    let (fmu, log) = Fmu::try_new("{not-the-guid}", fmi2CoSimulation);
    assert!(fmu.is_none());
    assert!(
        log.iter()
            .any(|m| m.status == fmi2Error && m.text.contains("does not match")),
        "{log:?}"
    );
}

#[test]
fn model_exchange_is_refused() {
    let (fmu, log) = Fmu::try_new(GUID, fmi2ModelExchange);
    assert!(fmu.is_none());
    assert!(
        log.iter().any(|m| m.text.contains("co-simulation only")),
        "{log:?}"
    );
}

#[test]
fn null_callbacks_give_null_and_null_logger_works() {
    let guid = CString::new(GUID).unwrap();
    let name = c"x";
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            1,
        )
    };
    assert!(c.is_null());

    let functions = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &functions,
            0,
            1,
        )
    };
    assert!(!c.is_null());
    // Errors are still reported through the status, silently.
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1.0, 0) }, fmi2Error);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn null_or_empty_instance_name_is_refused() {
    let log: Box<Log> = Box::default();
    let functions = callbacks(&log);
    let guid = CString::new(GUID).unwrap();
    for name in [std::ptr::null(), c"".as_ptr()] {
        let c = unsafe {
            fmi2Instantiate(
                name,
                fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &*functions,
                0,
                0,
            )
        };
        assert!(c.is_null());
    }
    assert_eq!(log.borrow().len(), 2, "{:?}", log.borrow());
}

#[test]
fn null_component_is_an_error_everywhere() {
    let n = std::ptr::null_mut();
    unsafe {
        assert_eq!(fmi2DoStep(n, 0.0, 1.0, 0), fmi2Error);
        assert_eq!(fmi2Reset(n), fmi2Error);
        assert_eq!(
            fmi2GetReal(n, std::ptr::null(), 0, std::ptr::null_mut()),
            fmi2Error
        );
        assert_eq!(fmi2SetFMUstate(n, std::ptr::null_mut()), fmi2Error);
        fmi2FreeInstance(n);
    }
}

#[test]
fn wrong_state_is_an_error_and_reset_recovers() {
    let fmu = Fmu::new();
    assert_eq!(fmu.step(0.0, 1e-3), fmi2Error);
    assert!(
        fmu.last_error()
            .contains("fmi2DoStep: illegal call in state instantiated"),
        "{}",
        fmu.last_error()
    );
    // Now in state error: only recovery calls.
    assert_eq!(fmu.enter(), fmi2Error);
    assert!(fmu.last_error().contains("illegal call in state error"));
    assert_eq!(fmu.real(vr::MS), 7.65e5);
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, fmi2OK);
    assert_eq!(fmu.setup(), fmi2OK);
    assert_eq!(fmu.enter(), fmi2OK);
    assert_eq!(fmu.setup(), fmi2Error);
    assert!(fmu
        .last_error()
        .contains("fmi2SetupExperiment: illegal call in state initializationMode"));
}

#[test]
fn cancel_step_is_never_legal() {
    let fmu = Fmu::new();
    assert_eq!(unsafe { fmi2CancelStep(fmu.c) }, fmi2Error);
    assert!(fmu.last_error().contains("fmi2CancelStep"));
}

#[test]
fn null_argument_pointers_are_named() {
    let fmu = Fmu::new();
    let r = vr::MS;
    fmu.setup();
    fmu.enter();
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, &r, 1, std::ptr::null_mut()) },
        fmi2Error
    );
    assert!(
        fmu.last_error().contains("value is NULL"),
        "{}",
        fmu.last_error()
    );
    unsafe { fmi2Reset(fmu.c) };
    assert_eq!(
        unsafe { fmi2SetReal(fmu.c, std::ptr::null(), 1, &1.0) },
        fmi2Error
    );
    assert!(fmu.last_error().contains("vr is NULL"));
    unsafe { fmi2Reset(fmu.c) };
    // Zero elements need no arrays.
    assert_eq!(
        unsafe { fmi2SetReal(fmu.c, std::ptr::null(), 0, std::ptr::null()) },
        fmi2OK
    );
    assert_eq!(
        unsafe { fmi2GetFMUstate(fmu.c, std::ptr::null_mut()) },
        fmi2Error
    );
    assert!(fmu.last_error().contains("FMUstate is NULL"));
}

#[test]
fn unknown_value_references() {
    let fmu = Fmu::new();
    assert_eq!(fmu.set_real(&[999], &[1.0]), fmi2Error);
    assert!(
        fmu.last_error().contains("unknown value reference 999"),
        "{}",
        fmu.last_error()
    );
    unsafe { fmi2Reset(fmu.c) };
    fmu.setup();
    fmu.enter();
    // A Boolean's reference through the Real functions.
    assert_eq!(fmu.get_real(vr::SERIES).0, fmi2Error);
    assert!(
        fmu.last_error().contains("(series) is not a Real variable"),
        "{}",
        fmu.last_error()
    );
    unsafe { fmi2Reset(fmu.c) };
    fmu.setup();
    fmu.enter();
    let r = 1u32;
    let mut s: fmi2String = std::ptr::null();
    assert_eq!(unsafe { fmi2GetString(fmu.c, &r, 1, &mut s) }, fmi2Error);
    assert!(fmu.last_error().contains("(u_d) is not a String variable"));
}

#[test]
fn non_finite_inputs_are_refused() {
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let fmu = Fmu::new();
        assert_eq!(fmu.set_real(&[vr::U_D], &[x]), fmi2Error);
        assert!(
            fmu.last_error().contains("input u_d"),
            "{}",
            fmu.last_error()
        );
        assert_eq!(fmu.real(vr::U_D), 0.0);
    }
}

#[test]
fn a_step_calls_inputs_and_outputs_are_checked_like_any_other() {
    // Several inputs in one call, as a master sets them each step: one bad
    // value refuses the call whole, wherever it is, and changes nothing.
    let stepping = || {
        let fmu = Fmu::new();
        fmu.initialize();
        assert_eq!(fmu.set_real(&[vr::U_D, vr::H], &[1e5, 2e5]), fmi2OK);
        fmu
    };
    let refused = [
        (vec![vr::H, vr::U_D], vec![3e5, f64::NAN], "input u_d = NaN"),
        (
            vec![vr::U_D, vr::H],
            vec![f64::INFINITY, 3e5],
            "input u_d = inf",
        ),
        (vec![vr::U_D, vr::MS], vec![3e5, -1.0], "Ms = -1"),
        (vec![vr::U_D, vr::M], vec![3e5, 1.0], "M is an output"),
        (
            vec![vr::H, vr::TIME],
            vec![3e5, 1.0],
            "the independent variable",
        ),
        (
            vec![vr::H, 999],
            vec![3e5, 1.0],
            "unknown value reference 999",
        ),
    ];
    for (refs, values, expected) in refused {
        let fmu = stepping();
        assert_eq!(fmu.set_real(&refs, &values), fmi2Error, "{refs:?}");
        assert!(fmu.last_error().contains(expected), "{}", fmu.last_error());
        assert_eq!((fmu.real(vr::U_D), fmu.real(vr::H)), (1e5, 2e5));
    }
    let fmu = stepping();
    assert_eq!(fmu.step(0.0, 1e-3), fmi2OK);
    // Outputs read together, alone, and with other variables agree.
    let all = [vr::V, vr::M, vr::U_D, vr::H, vr::TIME, vr::MS];
    let mut together = [f64::NAN; 6];
    let s = unsafe { fmi2GetReal(fmu.c, all.as_ptr(), all.len(), together.as_mut_ptr()) };
    assert_eq!(s, fmi2OK);
    let alone: Vec<f64> = all.iter().map(|&r| fmu.real(r)).collect();
    assert_eq!(together.to_vec(), alone);
    assert_eq!(&together[2..], &[1e5, 2e5, 1e-3, 7.65e5]);
    assert!(together[0] > 0.0 && together[1] > 0.0, "{together:?}");
    // Up to the first unknown one, the values are written.
    let refs = [vr::V, vr::M, 999];
    let mut out = [f64::NAN; 3];
    let s = unsafe { fmi2GetReal(fmu.c, refs.as_ptr(), 3, out.as_mut_ptr()) };
    assert_eq!(s, fmi2Error);
    assert!(fmu.last_error().contains("unknown value reference 999"));
    assert_eq!(&out[..2], &together[..2]);
    // After termination inputs cannot be set, alone or together (the call
    // table refuses the call before the variables are looked at).
    let fmu = stepping();
    assert_eq!(unsafe { fmi2Terminate(fmu.c) }, fmi2OK);
    assert_eq!(fmu.set_real(&[vr::U_D, vr::H], &[3e5, 4e5]), fmi2Error);
    assert_eq!((fmu.real(vr::U_D), fmu.real(vr::H)), (1e5, 2e5));
}

#[test]
fn invalid_parameters_name_the_condition_and_keep_the_old_value() {
    let cases: [(u32, f64, &str); 6] = [
        (vr::C, 1.0, "c = 1: must satisfy 0 <= c < 1"),
        (vr::MS, -1.0, "Ms = -1"),
        (vr::K, f64::NAN, "k = NaN"),
        (vr::A, 0.0, "a = 0"),
        (vr::ALPHA, 10.0, "alpha*Ms/a < 1 (Ising)"),
        (vr::V_MAX, 0.0, "v_max = 0"),
    ];
    for (r, x, expected) in cases {
        let fmu = Fmu::new();
        fmu.setup();
        fmu.enter();
        let old = fmu.real(r);
        assert_eq!(fmu.set_real(&[r], &[x]), fmi2Error);
        assert!(
            fmu.last_error().contains(expected),
            "{} vs {expected}",
            fmu.last_error()
        );
        assert_eq!(fmu.real(r), old);
    }
}

#[test]
fn set_real_is_all_or_nothing() {
    let fmu = Fmu::new();
    // Ms is fine alone, but together with this c the call is refused whole.
    assert_eq!(fmu.set_real(&[vr::MS, vr::C], &[5e5, 2.0]), fmi2Error);
    assert_eq!(fmu.real(vr::MS), 7.65e5);
    unsafe { fmi2Reset(fmu.c) };
    fmu.setup();
    fmu.enter();
    // alpha*Ms/a = 2 alone would be refused; with a larger a in the same call it is valid.
    assert_eq!(
        fmu.set_real(&[vr::ALPHA, vr::A], &[0.4, 4e5]),
        fmi2OK,
        "{}",
        fmu.last_error()
    );
    assert_eq!(fmu.real(vr::ALPHA), 0.4);
    assert_eq!(fmu.real(vr::A), 4e5);
}

#[test]
fn outputs_cannot_be_set() {
    let fmu = Fmu::new();
    assert_eq!(fmu.set_real(&[vr::M], &[1.0]), fmi2Error);
    assert!(fmu.last_error().contains("M is an output"));
}

#[test]
fn anhysteretic_items_and_their_alpha_bound() {
    let fmu = Fmu::new();
    assert_eq!(fmu.set_integer(vr::ANHYSTERETIC, 4), fmi2Error);
    assert!(fmu
        .last_error()
        .contains("must be 1 (Ising), 2 (Langevin) or 3 (Anisotropic)"));
    unsafe { fmi2Reset(fmu.c) };
    // alpha*Ms/a = 2: invalid for Ising, valid for Langevin (2/3 < 1).
    assert_eq!(
        fmu.set_integer(vr::ANHYSTERETIC, items::ANHYSTERETIC_LANGEVIN),
        fmi2OK
    );
    assert_eq!(fmu.set_real(&[vr::ALPHA], &[2.0 * 1.5e5 / 7.65e5]), fmi2OK);
    assert_eq!(
        fmu.set_integer(vr::ANHYSTERETIC, items::ANHYSTERETIC_ISING),
        fmi2Error
    );
    assert!(fmu.last_error().contains("alpha"), "{}", fmu.last_error());
    let mut x = 0;
    let r = vr::ANHYSTERETIC;
    assert_eq!(unsafe { fmi2GetInteger(fmu.c, &r, 1, &mut x) }, fmi2OK);
    assert_eq!(x, items::ANHYSTERETIC_LANGEVIN);
}

#[test]
fn fixed_parameters_can_be_set_in_initialization_mode() {
    let fmu = Fmu::new();
    assert_eq!(fmu.setup(), fmi2OK);
    assert_eq!(fmu.enter(), fmi2OK);
    assert_eq!(fmu.set_boolean(vr::SERIES, true), fmi2OK);
    let mut b = 0;
    let r = vr::SERIES;
    assert_eq!(unsafe { fmi2GetBoolean(fmu.c, &r, 1, &mut b) }, fmi2OK);
    assert_eq!(b, fmi2True);
}

#[test]
fn debug_logging_categories() {
    let fmu = Fmu::new();
    let bad = [c"logNonsense".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, 1, 1, bad.as_ptr()) },
        fmi2Error
    );
    assert!(fmu
        .last_error()
        .contains("unknown log category \"logNonsense\""));
    unsafe { fmi2Reset(fmu.c) };
    let calls = [c"logCalls".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, 0, 1, calls.as_ptr()) },
        fmi2OK
    );
    fmu.clear_log();
    fmu.setup();
    assert!(fmu.messages().iter().all(|m| m.category != "logCalls"));
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, 1, 0, std::ptr::null()) },
        fmi2OK
    );
    fmu.enter();
    assert!(fmu
        .messages()
        .iter()
        .any(|m| m.category == "logCalls" && m.text == "fmi2EnterInitializationMode"));
}

#[test]
fn messages_are_passed_as_data() {
    let fmu = Fmu::new();
    // A category name with printf directives ends up in the message text.
    let evil = [c"%s%n%x".as_ptr()];
    unsafe { fmi2SetDebugLogging(fmu.c, 1, 1, evil.as_ptr()) };
    let log = fmu.messages();
    assert!(!log.is_empty());
    assert!(log.iter().all(|m| m.format == "%s"));
    assert!(log.iter().any(|m| m.text.contains("%s%n%x")));
}

#[test]
fn status_functions() {
    let fmu = Fmu::new();
    let mut s = fmi2OK;
    // Not before the first step.
    assert_eq!(
        unsafe { fmi2GetStatus(fmu.c, fmi2DoStepStatus, &mut s) },
        fmi2Error
    );
}

#[test]
fn fmu_state_round_trip_before_initialization() {
    let fmu = Fmu::new();
    assert_eq!(
        fmu.set_real(&[vr::MS, vr::K, vr::U_D], &[6.1e5, 4321.5, 0.1 + 0.2]),
        fmi2OK
    );
    let state = fmu.get_state();
    let bytes = fmu.serialize(state);

    let other = Fmu::new();
    let (st, restored) = other.deserialize(&bytes);
    assert_eq!(st, fmi2OK, "{}", other.last_error());
    assert_eq!(unsafe { fmi2SetFMUstate(other.c, restored) }, fmi2OK);
    // The state continues where it was: still instantiated.
    assert_eq!(other.setup(), fmi2OK);
    assert_eq!(other.enter(), fmi2OK);
    fmu.setup();
    fmu.enter();
    for r in [vr::MS, vr::K, vr::U_D] {
        assert_eq!(other.real(r).to_bits(), fmu.real(r).to_bits());
    }

    // Overwriting an existing state in place, then freeing both.
    assert_eq!(fmu.set_real(&[vr::MS], &[7e5]), fmi2OK);
    let mut again = state;
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut again) }, fmi2OK);
    assert_eq!(again, state);
    let mut s = state;
    assert_eq!(unsafe { fmi2FreeFMUstate(fmu.c, &mut s) }, fmi2OK);
    assert!(s.is_null());
    let mut r = restored;
    assert_eq!(unsafe { fmi2FreeFMUstate(other.c, &mut r) }, fmi2OK);
}

#[test]
fn corrupt_truncated_and_foreign_buffers_are_refused() {
    let fmu = Fmu::new();
    let state = fmu.get_state();
    let bytes = fmu.serialize(state);
    let expect_refused = |b: &[u8], what: &str| {
        let (st, s) = fmu.deserialize(b);
        assert_eq!(st, fmi2Error, "{what}");
        assert!(s.is_null());
        let msg = fmu.last_error();
        unsafe { fmi2Reset(fmu.c) };
        msg
    };
    assert!(expect_refused(&bytes[..bytes.len() - 1], "truncated").contains("truncated"));
    assert!(expect_refused(&[], "empty").contains("too short"));
    let mut c = bytes.clone();
    let last = c.len() - 1;
    c[last] ^= 0x40;
    assert!(expect_refused(&c, "corrupt").contains("checksum"));
    assert!(expect_refused(
        b"PK\x03\x04 this is some other file entirely, long enough for a header",
        "foreign"
    )
    .contains("magic"));
    let mut v = bytes.clone();
    v[8] = 9;
    assert!(expect_refused(&v, "version").contains("format version 9"));
    let mut g = bytes.clone();
    g[13] ^= 1;
    assert!(expect_refused(&g, "guid").contains("belongs to model"));
}

#[test]
fn foreign_fmu_state_pointers_are_refused() {
    let a = Fmu::new();
    let b = Fmu::new();
    let sa = a.get_state();
    assert_eq!(unsafe { fmi2SetFMUstate(b.c, sa) }, fmi2Error);
    assert!(b.last_error().contains("not created by this instance"));
    let mut x = 0usize;
    let mut bogus = &mut x as *mut usize as fmi2FMUstate;
    assert_eq!(unsafe { fmi2FreeFMUstate(a.c, &mut bogus) }, fmi2Error);
    // A freed state is refused too.
    let mut s = sa;
    assert_eq!(unsafe { fmi2FreeFMUstate(a.c, &mut s) }, fmi2OK);
    unsafe { fmi2Reset(a.c) };
    assert_eq!(unsafe { fmi2SetFMUstate(a.c, sa) }, fmi2Error);
}

#[test]
fn serialize_buffer_of_the_wrong_size_is_refused() {
    let fmu = Fmu::new();
    let state = fmu.get_state();
    let mut buf = vec![0u8; 3];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(fmu.c, state, buf.as_mut_ptr() as *mut fmi2Byte, 3) },
        fmi2Error
    );
    assert!(fmu.last_error().contains("is not the serialized size"));
}

#[test]
fn tolerance_outside_the_range_is_clamped_with_a_warning() {
    let fmu = Fmu::new();
    assert_eq!(
        unsafe { fmi2SetupExperiment(fmu.c, 1, 1e-30, 0.0, 0, 0.0) },
        fmi2Warning
    );
    assert!(fmu
        .messages()
        .iter()
        .any(|m| m.status == fmi2Warning && m.text.contains("tolerance")));
    unsafe { fmi2Reset(fmu.c) };
    assert_eq!(
        unsafe { fmi2SetupExperiment(fmu.c, 1, -1.0, 0.0, 0, 0.0) },
        fmi2Error
    );
    unsafe { fmi2Reset(fmu.c) };
    assert_eq!(
        unsafe { fmi2SetupExperiment(fmu.c, 0, 0.0, 1.0, 1, 0.5) },
        fmi2Error
    );
    assert!(fmu.last_error().contains("before startTime"));
}

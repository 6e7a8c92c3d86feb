//! The one driver of an FMU instance through the exported FMI 2.0 functions,
//! with a logger that records every message: used by the Rust test suites,
//! the fuzz targets and the step bench (they include this file).
#![allow(dead_code)]

pub mod fmi3;

use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmi2::types::*;
use jiles_atherton::fmu::interface::{vr, GUID};
use std::cell::RefCell;
use std::ffi::{CStr, CString};
use std::os::raw::c_char;

#[derive(Debug, Clone)]
pub struct Message {
    pub status: fmi2Status,
    pub category: String,
    pub text: String,
    /// The format the FMU passed: must always be "%s".
    pub format: String,
}

pub type Log = RefCell<Vec<Message>>;

/// Receives the single "%s" argument as a plain sixth parameter. On x86-64 and
/// AArch64 Linux a variadic call passes it exactly like that, so this function
/// can stand in for a variadic C logger (Rust cannot define one on stable).
unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    _instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    arg: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    let s = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    log.borrow_mut().push(Message {
        status,
        category: s(category),
        text: s(arg),
        format: s(format),
    });
}

pub fn recording_logger() -> fmi2CallbackLogger {
    // SAFETY: see `record`; the FMU always calls with exactly one vararg.
    unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(
                fmi2ComponentEnvironment,
                fmi2String,
                fmi2Status,
                fmi2String,
                fmi2String,
                *const c_char,
            ),
            fmi2CallbackLogger,
        >(record)
    }
}

pub struct Fmu {
    pub c: fmi2Component,
    pub log: Box<Log>,
    // Kept alive for the instance's lifetime.
    _functions: Box<fmi2CallbackFunctions>,
}

pub fn callbacks(log: &Log) -> Box<fmi2CallbackFunctions> {
    Box::new(fmi2CallbackFunctions {
        logger: recording_logger(),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut _,
    })
}

impl Fmu {
    pub fn try_new(guid: &str, fmu_type: fmi2Type) -> (Option<Fmu>, Vec<Message>) {
        Fmu::instantiate(guid, fmu_type, true, true)
    }

    /// With or without a logger (NULL), with debug logging on or off.
    pub fn instantiate(
        guid: &str,
        fmu_type: fmi2Type,
        with_logger: bool,
        logging_on: bool,
    ) -> (Option<Fmu>, Vec<Message>) {
        let log: Box<Log> = Box::new(RefCell::new(Vec::new()));
        let mut functions = callbacks(&log);
        if !with_logger {
            functions.logger = None;
        }
        let name = CString::new("test").unwrap();
        let guid = CString::new(guid).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                std::ptr::null(),
                &*functions,
                fmi2False,
                if logging_on { fmi2True } else { fmi2False },
            )
        };
        let messages = log.borrow().clone();
        if c.is_null() {
            (None, messages)
        } else {
            (
                Some(Fmu {
                    c,
                    log,
                    _functions: functions,
                }),
                messages,
            )
        }
    }

    pub fn new() -> Fmu {
        Fmu::try_new(GUID, fmi2CoSimulation)
            .0
            .expect("instantiates")
    }

    /// An instance without a logger (for benches).
    pub fn silent() -> Fmu {
        Fmu::instantiate(GUID, fmi2CoSimulation, false, false)
            .0
            .expect("instantiates")
    }

    /// Every message so far was passed as data (format "%s") with a status
    /// of the standard.
    pub fn check_messages(&self) {
        for m in self.log.borrow().iter() {
            assert_eq!(m.format, "%s", "the format must be constant: {m:?}");
            assert!(
                [fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal].contains(&m.status),
                "{m:?}"
            );
        }
    }

    pub fn messages(&self) -> Vec<Message> {
        self.log.borrow().clone()
    }

    pub fn last_error(&self) -> String {
        self.log
            .borrow()
            .iter()
            .rev()
            .find(|m| m.status == fmi2Error)
            .map(|m| m.text.clone())
            .unwrap_or_default()
    }

    pub fn clear_log(&self) {
        self.log.borrow_mut().clear();
    }

    pub fn set_real(&self, refs: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(refs.len(), values.len());
        unsafe { fmi2SetReal(self.c, refs.as_ptr(), refs.len(), values.as_ptr()) }
    }

    pub fn get_real(&self, r: u32) -> (fmi2Status, f64) {
        let mut x = f64::NAN;
        let s = unsafe { fmi2GetReal(self.c, &r, 1, &mut x) };
        (s, x)
    }

    pub fn real(&self, r: u32) -> f64 {
        let (s, x) = self.get_real(r);
        assert_eq!(s, fmi2OK, "get {r}: {}", self.last_error());
        x
    }

    pub fn set_integer(&self, r: u32, x: i32) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, &r, 1, &x) }
    }

    pub fn set_boolean(&self, r: u32, x: bool) -> fmi2Status {
        let b = if x { fmi2True } else { fmi2False };
        unsafe { fmi2SetBoolean(self.c, &r, 1, &b) }
    }

    pub fn setup(&self) -> fmi2Status {
        unsafe { fmi2SetupExperiment(self.c, fmi2False, 0.0, 0.0, fmi2False, 0.0) }
    }

    pub fn enter(&self) -> fmi2Status {
        unsafe { fmi2EnterInitializationMode(self.c) }
    }

    pub fn exit(&self) -> fmi2Status {
        unsafe { fmi2ExitInitializationMode(self.c) }
    }

    /// Instantiated -> stepComplete, asserting success.
    pub fn initialize(&self) {
        assert_eq!(self.setup(), fmi2OK);
        assert_eq!(self.enter(), fmi2OK);
        let s = self.exit();
        assert!(
            s == fmi2OK || s == fmi2Warning,
            "exit: {}",
            self.last_error()
        );
    }

    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, fmi2False) }
    }

    pub fn get_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            unsafe { fmi2GetFMUstate(self.c, &mut s) },
            fmi2OK,
            "{}",
            self.last_error()
        );
        s
    }

    pub fn serialize(&self, state: fmi2FMUstate) -> Vec<u8> {
        let mut n = 0usize;
        assert_eq!(
            unsafe { fmi2SerializedFMUstateSize(self.c, state, &mut n) },
            fmi2OK
        );
        let mut buf = vec![0u8; n];
        assert_eq!(
            unsafe { fmi2SerializeFMUstate(self.c, state, buf.as_mut_ptr() as *mut fmi2Byte, n) },
            fmi2OK
        );
        buf
    }

    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        let st = unsafe {
            fmi2DeSerializeFMUstate(
                self.c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut s,
            )
        };
        (st, s)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

pub const INPUTS: [u32; 2] = [vr::U_D, vr::H];

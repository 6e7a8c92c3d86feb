//! The driver of an FMU instance through the exported FMI 3.0 functions, with
//! a logger that records every message (FMI 3.0's logger is not variadic, so
//! it is a plain Rust function here).

use super::{Log, Message};
use jiles_atherton::fmi3::exports::*;
use jiles_atherton::fmi3::types::*;
use jiles_atherton::fmu::interface::GUID;
use std::cell::RefCell;
use std::ffi::{CStr, CString};
use std::os::raw::c_char;

unsafe extern "C" fn record(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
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
        status: status as _,
        category: s(category),
        text: s(message),
        format: "%s".into(),
    });
}

pub fn recording_logger() -> fmi3LogMessageCallback {
    Some(record)
}

pub struct Fmu3 {
    pub c: fmi3Instance,
    pub log: Box<Log>,
}

impl Fmu3 {
    /// `fmi3InstantiateCoSimulation` with the recording logger; the log of a
    /// refused instantiation is returned too.
    pub fn try_new(token: &str, event_mode_used: bool) -> (Option<Fmu3>, Vec<Message>) {
        let log: Box<Log> = Box::new(RefCell::new(Vec::new()));
        let name = CString::new("test").unwrap();
        let token = CString::new(token).unwrap();
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                true,
                event_mode_used,
                false,
                std::ptr::null(),
                0,
                &*log as *const Log as *mut _,
                recording_logger(),
                None,
            )
        };
        let messages = log.borrow().clone();
        if c.is_null() {
            (None, messages)
        } else {
            (Some(Fmu3 { c, log }), messages)
        }
    }

    pub fn new() -> Fmu3 {
        Fmu3::try_new(GUID, false).0.expect("instantiates")
    }

    /// An instance whose host uses Event Mode (`eventModeUsed = true`).
    pub fn with_event_mode() -> Fmu3 {
        Fmu3::try_new(GUID, true).0.expect("instantiates")
    }

    pub fn messages(&self) -> Vec<Message> {
        self.log.borrow().clone()
    }

    pub fn last_error(&self) -> String {
        self.log
            .borrow()
            .iter()
            .rev()
            .find(|m| m.status == fmi3Error as _)
            .map(|m| m.text.clone())
            .unwrap_or_default()
    }

    pub fn clear_log(&self) {
        self.log.borrow_mut().clear();
    }

    pub fn enter(&self) -> fmi3Status {
        unsafe { fmi3EnterInitializationMode(self.c, false, 0.0, 0.0, false, 0.0) }
    }

    pub fn exit(&self) -> fmi3Status {
        unsafe { fmi3ExitInitializationMode(self.c) }
    }

    /// Instantiated -> Step Mode (Event Mode with `eventModeUsed`), asserting
    /// success.
    pub fn initialize(&self) {
        assert_eq!(self.enter(), fmi3OK, "{}", self.last_error());
        assert_eq!(self.exit(), fmi3OK, "{}", self.last_error());
    }

    pub fn set_float64(&self, refs: &[u32], values: &[f64]) -> fmi3Status {
        unsafe {
            fmi3SetFloat64(
                self.c,
                refs.as_ptr(),
                refs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    pub fn get_float64(&self, r: u32) -> (fmi3Status, f64) {
        let mut x = f64::NAN;
        let s = unsafe { fmi3GetFloat64(self.c, &r, 1, &mut x, 1) };
        (s, x)
    }

    pub fn step(&self, t: f64, h: f64) -> fmi3Status {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        unsafe {
            fmi3DoStep(
                self.c,
                t,
                h,
                false,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        }
    }

    pub fn get_state(&self) -> fmi3FMUState {
        let mut s: fmi3FMUState = std::ptr::null_mut();
        assert_eq!(
            unsafe { fmi3GetFMUState(self.c, &mut s) },
            fmi3OK,
            "{}",
            self.last_error()
        );
        s
    }

    pub fn serialize(&self, state: fmi3FMUState) -> Vec<u8> {
        let mut n = 0usize;
        assert_eq!(
            unsafe { fmi3SerializedFMUStateSize(self.c, state, &mut n) },
            fmi3OK
        );
        let mut buf = vec![0u8; n];
        assert_eq!(
            unsafe { fmi3SerializeFMUState(self.c, state, buf.as_mut_ptr(), n) },
            fmi3OK
        );
        buf
    }

    pub fn deserialize(&self, bytes: &[u8]) -> (fmi3Status, fmi3FMUState) {
        let mut s: fmi3FMUState = std::ptr::null_mut();
        let st = unsafe { fmi3DeserializeFMUState(self.c, bytes.as_ptr(), bytes.len(), &mut s) };
        (st, s)
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) };
    }
}

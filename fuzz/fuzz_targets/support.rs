//! Shared by the fuzz targets: a logger that reads every message it is given,
//! a reader of fuzz bytes, and instantiation.
#![allow(dead_code)]

use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmu::interface::GUID;
use jiles_atherton::fmi2::types::*;
use std::ffi::{CStr, CString};
use std::os::raw::c_char;

/// Stands in for a variadic C logger: the FMU always passes the format "%s"
/// and one string argument, which x86-64 passes like a sixth parameter.
unsafe extern "C" fn logger(
    _env: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    arg: *const c_char,
) {
    // Read every string completely, so a dangling or unterminated one shows.
    let len = |p: *const c_char| {
        if p.is_null() {
            0
        } else {
            unsafe { CStr::from_ptr(p) }.to_bytes().len()
        }
    };
    let fmt = unsafe { CStr::from_ptr(format) };
    assert_eq!(fmt.to_bytes(), b"%s", "the format must be constant");
    assert!((0..=4).contains(&status), "status {status}");
    std::hint::black_box(len(instance) + len(category) + len(arg));
}

pub fn callbacks(with_logger: bool) -> fmi2CallbackFunctions {
    let logger = unsafe {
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
        >(logger)
    };
    fmi2CallbackFunctions {
        logger: if with_logger { logger } else { None },
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

/// Instantiates with the right GUID; `functions` must outlive the instance.
pub fn instantiate(functions: &fmi2CallbackFunctions, logging_on: bool) -> fmi2Component {
    let guid = CString::new(GUID).unwrap_or_default();
    unsafe {
        fmi2Instantiate(
            c"fuzz".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            functions,
            fmi2False,
            if logging_on { fmi2True } else { fmi2False },
        )
    }
}

/// Consumes fuzz bytes; yields zeros when they run out.
pub struct Bytes<'a>(pub &'a [u8]);

/// Values that sit on the edges of the model's ranges.
const SPECIAL: [f64; 24] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    1e-3,
    3e5,
    -3e5,
    1e6,
    -1e6,
    7.65e5,
    1.5e5,
    0.032,
    5000.0,
    0.18,
    0.999_999,
    1e-300,
    1e300,
];

impl Bytes<'_> {
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }

    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    pub fn u64(&mut self) -> u64 {
        (self.u32() as u64) | ((self.u32() as u64) << 32)
    }

    pub fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// Mostly special or moderate values, sometimes any bit pattern.
    pub fn f64(&mut self) -> f64 {
        let b = self.u8();
        match b {
            0..=95 => SPECIAL[b as usize % SPECIAL.len()],
            96..=223 => (self.u32() as i32) as f64 * 10.0,
            _ => f64::from_bits(self.u64()),
        }
    }

    pub fn take(&mut self, n: usize) -> &[u8] {
        let n = n.min(self.0.len());
        let (a, rest) = self.0.split_at(n);
        self.0 = rest;
        a
    }
}

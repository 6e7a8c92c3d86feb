//! Random sequences of FMI calls with random arguments through the exported
//! C functions: random functions in any state, value references known and
//! unknown, any f64 bit pattern, random counts, NULL pointers, FMU states
//! (own, freed, foreign), serialized buffers and communication points. The
//! library must never crash, abort, leak or hand back a non-finite output
//! with a success status.
#![no_main]

#[path = "support.rs"]
mod support;
#[path = "../../tests/common/mod.rs"]
mod common;

use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmi2::types::*;
use jiles_atherton::fmu::interface::GUID;
use libfuzzer_sys::fuzz_target;
use std::os::raw::c_void;
use std::ptr::{null, null_mut};
use support::Bytes;

const HUGE: [usize; 2] = [usize::MAX, 1 << 62];
const CATEGORIES: [&std::ffi::CStr; 5] = [
    c"logStatusError",
    c"logStatusWarning",
    c"logCalls",
    c"logEvents",
    c"noSuchCategory",
];

/// The argument pointer for `v`: NULL when asked to (or for an empty `v`).
fn or_null<T>(v: &[T], make_null: bool) -> *const T {
    if make_null || v.is_empty() {
        null()
    } else {
        v.as_ptr()
    }
}

/// As [`or_null`], for output arrays.
fn or_null_mut<T>(v: &mut [T], make_null: bool) -> *mut T {
    if make_null || v.is_empty() {
        null_mut()
    } else {
        v.as_mut_ptr()
    }
}

struct Fuzz<'a> {
    b: Bytes<'a>,
    c: fmi2Component,
    states: Vec<fmi2FMUstate>,
    buffers: Vec<Vec<u8>>,
    time: f64,
}

impl Fuzz<'_> {
    fn vr(&mut self) -> u32 {
        match self.b.u8() {
            0..=199 => (self.b.u8() % 15) as u32,
            200..=250 => self.b.u32(),
            _ => u32::MAX,
        }
    }

    /// A count and whether the pointers are to be NULL. Huge counts only
    /// with NULL or with buffers whose byte length overflows (the FMU must
    /// refuse those without touching memory); anything else would be the
    /// caller's undefined behaviour.
    fn count(&mut self) -> (usize, bool, bool) {
        let k = self.b.u8();
        let null_a = k & 0x40 != 0 && k & 0x20 != 0;
        let null_b = k & 0x80 != 0 && k & 0x10 != 0;
        match k & 0x0f {
            0x0f => (HUGE[(k >> 4) as usize & 1], null_a, null_b),
            n => ((n % 5) as usize, null_a, null_b),
        }
    }

    fn vrs(&mut self, n: usize) -> Vec<u32> {
        (0..n.min(8)).map(|_| self.vr()).collect()
    }

    fn fmu_state(&mut self) -> fmi2FMUstate {
        let k = self.b.u8();
        match k % 8 {
            0 => null_mut(),
            // Not a state of this instance: must be refused, not dereferenced.
            1 => &self.time as *const f64 as *mut c_void,
            2 => 0x10 as *mut c_void,
            _ if self.states.is_empty() => null_mut(),
            _ => self.states[k as usize % self.states.len()],
        }
    }

    fn check_status(&self, s: fmi2Status) {
        assert!((0..=4).contains(&s), "status {s}");
    }

    fn real_arrays(&mut self, n: usize) -> Vec<f64> {
        (0..n.min(8)).map(|_| self.b.f64()).collect()
    }

    fn step(&mut self) {
        let op = self.b.u8() % 34;
        let c = self.c;
        let s: fmi2Status = unsafe {
            match op {
                0 => {
                    let (n, null_a, _) = self.count();
                    let ptrs: Vec<*const i8> = (0..n.min(8))
                        .map(|_| match self.b.u8() % 7 {
                            6 => null(),
                            i => CATEGORIES[i as usize % 5].as_ptr(),
                        })
                        .collect();
                    let p = or_null(&ptrs, null_a);
                    let n = if n > 8 { n } else { ptrs.len() };
                    fmi2SetDebugLogging(c, self.b.u8() as i32 % 3, n, p)
                }
                1 => {
                    let (td, tol, start, sd, stop) = (
                        self.b.u8() as i32,
                        self.b.f64(),
                        self.b.f64(),
                        self.b.u8() as i32,
                        self.b.f64(),
                    );
                    let s = fmi2SetupExperiment(c, td & 1, tol, start, sd & 1, stop);
                    if s <= fmi2Warning {
                        self.time = start;
                    }
                    s
                }
                2 => fmi2EnterInitializationMode(c),
                3 => fmi2ExitInitializationMode(c),
                4 => fmi2Terminate(c),
                5 => {
                    let s = fmi2Reset(c);
                    if s == fmi2OK {
                        self.time = 0.0;
                    }
                    s
                }
                6 | 7 => {
                    let (n, na, nb) = self.count();
                    let vr = self.vrs(n);
                    let mut v = vec![0.0; vr.len()];
                    let s = fmi2GetReal(
                        c,
                        or_null(&vr, na),
                        if n > 8 { n } else { vr.len() },
                        or_null_mut(&mut v, nb),
                    );
                    if s <= fmi2Warning && !na && !nb {
                        for x in &v {
                            assert!(x.is_finite(), "fmi2GetReal returned {x} with status {s}");
                        }
                    }
                    s
                }
                8 => {
                    let (n, na, nb) = self.count();
                    let vr = self.vrs(n);
                    let mut v = vec![0i32; vr.len()];
                    fmi2GetInteger(
                        c,
                        or_null(&vr, na),
                        if n > 8 { n } else { vr.len() },
                        or_null_mut(&mut v, nb),
                    )
                }
                9 => {
                    let (n, na, nb) = self.count();
                    let vr = self.vrs(n);
                    let mut v = vec![0i32; vr.len()];
                    fmi2GetBoolean(
                        c,
                        or_null(&vr, na),
                        if n > 8 { n } else { vr.len() },
                        or_null_mut(&mut v, nb),
                    )
                }
                10 => {
                    let (n, na, nb) = self.count();
                    let vr = self.vrs(n);
                    let mut v: Vec<fmi2String> = vec![null(); vr.len()];
                    fmi2GetString(
                        c,
                        or_null(&vr, na),
                        if n > 8 { n } else { vr.len() },
                        or_null_mut(&mut v, nb),
                    )
                }
                11..=13 => {
                    let (n, na, nb) = self.count();
                    let vr = self.vrs(n);
                    let v = self.real_arrays(vr.len());
                    fmi2SetReal(
                        c,
                        or_null(&vr, na),
                        if n > 8 { n } else { vr.len() },
                        or_null(&v, nb),
                    )
                }
                14 => {
                    let (n, na, nb) = self.count();
                    let vr = self.vrs(n);
                    let v: Vec<i32> = (0..vr.len()).map(|_| self.b.u32() as i32 % 4).collect();
                    fmi2SetInteger(
                        c,
                        or_null(&vr, na),
                        if n > 8 { n } else { vr.len() },
                        or_null(&v, nb),
                    )
                }
                15 => {
                    let (n, na, nb) = self.count();
                    let vr = self.vrs(n);
                    let v: Vec<i32> = (0..vr.len()).map(|_| self.b.u8() as i32 - 1).collect();
                    fmi2SetBoolean(
                        c,
                        or_null(&vr, na),
                        if n > 8 { n } else { vr.len() },
                        or_null(&v, nb),
                    )
                }
                16 => {
                    let (n, na, nb) = self.count();
                    let vr = self.vrs(n);
                    let v: Vec<fmi2String> = (0..vr.len())
                        .map(|i| if i % 2 == 0 { c"x".as_ptr() } else { null() })
                        .collect();
                    fmi2SetString(
                        c,
                        or_null(&vr, na),
                        if n > 8 { n } else { vr.len() },
                        or_null(&v, nb),
                    )
                }
                17 => {
                    let mut st = self.fmu_state();
                    let s = if self.b.u8() % 16 == 0 {
                        fmi2GetFMUstate(c, null_mut())
                    } else {
                        fmi2GetFMUstate(c, &mut st)
                    };
                    if s == fmi2OK && !st.is_null() && !self.states.contains(&st) {
                        self.states.push(st);
                    }
                    s
                }
                18 => {
                    let st = self.fmu_state();
                    fmi2SetFMUstate(c, st)
                }
                19 => {
                    let mut st = self.fmu_state();
                    let before = st;
                    let s = if self.b.u8() % 16 == 0 {
                        fmi2FreeFMUstate(c, null_mut())
                    } else {
                        fmi2FreeFMUstate(c, &mut st)
                    };
                    if s == fmi2OK && st.is_null() {
                        self.states.retain(|&p| p != before);
                    }
                    s
                }
                20 | 21 => {
                    let st = self.fmu_state();
                    let mut size = 0usize;
                    let s = if self.b.u8() % 16 == 0 {
                        fmi2SerializedFMUstateSize(c, st, null_mut())
                    } else {
                        fmi2SerializedFMUstateSize(c, st, &mut size)
                    };
                    if s == fmi2OK {
                        // One too few, exact or one too many bytes.
                        let size = (size + (self.b.u8() % 3) as usize).saturating_sub(1);
                        let mut buf = vec![0u8; size];
                        let p = if self.b.u8() % 16 == 0 || buf.is_empty() {
                            null_mut()
                        } else {
                            buf.as_mut_ptr() as *mut fmi2Byte
                        };
                        let s2 = fmi2SerializeFMUstate(c, st, p, buf.len());
                        self.check_status(s2);
                        if s2 == fmi2OK {
                            self.buffers.push(buf);
                        }
                    }
                    s
                }
                22 => {
                    let mut buf = if self.buffers.is_empty() || self.b.u8() % 4 == 0 {
                        let n = self.b.u8() as usize;
                        self.b.take(n).to_vec()
                    } else {
                        let i = self.b.u8() as usize % self.buffers.len();
                        self.buffers[i].clone()
                    };
                    // Flip, truncate or keep.
                    match self.b.u8() % 4 {
                        0 if !buf.is_empty() => {
                            let i = self.b.u32() as usize % buf.len();
                            buf[i] ^= 1 << (self.b.u8() % 8);
                        }
                        1 => {
                            let n = self.b.u32() as usize % (buf.len() + 1);
                            buf.truncate(n);
                        }
                        _ => {}
                    }
                    let mut st = self.fmu_state();
                    let p = if self.b.u8() % 16 == 0 || buf.is_empty() {
                        null()
                    } else {
                        buf.as_ptr() as *const fmi2Byte
                    };
                    let s = fmi2DeSerializeFMUstate(c, p, buf.len(), &mut st);
                    if s == fmi2OK && !st.is_null() && !self.states.contains(&st) {
                        self.states.push(st);
                    }
                    s
                }
                23 => {
                    let (nu, nau, nbu) = self.count();
                    let (nk, nak, nbk) = self.count();
                    let u = self.vrs(nu);
                    let k = self.vrs(nk);
                    let dk = self.real_arrays(k.len());
                    let mut du = vec![0.0; u.len()];
                    fmi2GetDirectionalDerivative(
                        c,
                        or_null(&u, nau),
                        if nu > 8 { nu } else { u.len() },
                        or_null(&k, nak),
                        if nk > 8 { nk } else { k.len() },
                        or_null(&dk, nbk),
                        or_null_mut(&mut du, nbu),
                    )
                }
                24 => {
                    let (n, na, nb) = self.count();
                    let vr = self.vrs(n);
                    let order: Vec<i32> = (0..vr.len()).map(|_| self.b.u8() as i32 % 3).collect();
                    let v = self.real_arrays(vr.len());
                    fmi2SetRealInputDerivatives(
                        c,
                        or_null(&vr, na),
                        if n > 8 { n } else { vr.len() },
                        if self.b.u8() % 16 == 0 || order.is_empty() {
                            null()
                        } else {
                            order.as_ptr()
                        },
                        or_null(&v, nb),
                    )
                }
                25 => {
                    let (n, na, nb) = self.count();
                    let vr = self.vrs(n);
                    let order: Vec<i32> = (0..vr.len()).map(|_| self.b.u8() as i32 % 3).collect();
                    let mut v = vec![0.0; vr.len()];
                    let s = fmi2GetRealOutputDerivatives(
                        c,
                        or_null(&vr, na),
                        if n > 8 { n } else { vr.len() },
                        if self.b.u8() % 16 == 0 || order.is_empty() {
                            null()
                        } else {
                            order.as_ptr()
                        },
                        or_null_mut(&mut v, nb),
                    );
                    if s <= fmi2Warning && !nb {
                        for x in &v {
                            assert!(x.is_finite(), "output derivative {x} with status {s}");
                        }
                    }
                    s
                }
                26..=29 => {
                    let k = self.b.u8();
                    let t = if k & 3 != 0 { self.time } else { self.b.f64() };
                    let h = match k >> 2 & 3 {
                        0 => self.b.f64(),
                        1 => 1e-3,
                        2 => 1e-2,
                        _ => 1.0,
                    };
                    let s = fmi2DoStep(c, t, h, self.b.u8() as i32 % 2);
                    if s <= fmi2Warning {
                        self.time = t + h;
                    }
                    s
                }
                30 => fmi2CancelStep(c),
                31 => {
                    let mut v = 0;
                    let kind = self.b.u8() as fmi2StatusKind % 5;
                    if self.b.u8() % 16 == 0 {
                        fmi2GetStatus(c, kind, null_mut())
                    } else {
                        fmi2GetStatus(c, kind, &mut v)
                    }
                }
                32 => {
                    let mut v = 0.0;
                    let kind = self.b.u8() as fmi2StatusKind % 5;
                    let s = fmi2GetRealStatus(c, kind, &mut v);
                    let mut i = 0;
                    let s2 = fmi2GetIntegerStatus(c, kind, &mut i);
                    self.check_status(s2);
                    s
                }
                _ => {
                    let mut b = 0;
                    let mut p: fmi2String = null();
                    let kind = self.b.u8() as fmi2StatusKind % 5;
                    let s = fmi2GetBooleanStatus(c, kind, &mut b);
                    self.check_status(s);
                    let s = fmi2GetStringStatus(c, kind, &mut p);
                    if s == fmi2OK && !p.is_null() {
                        std::hint::black_box(std::ffi::CStr::from_ptr(p).to_bytes().len());
                    }
                    s
                }
            }
        };
        self.check_status(s);
    }
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let with_logger = b.u8() % 8 != 0;
    let (fmu, _) = common::Fmu::instantiate(GUID, fmi2CoSimulation, with_logger, b.bool());
    let fmu = fmu.expect("instantiation with the right GUID must succeed");
    let c = fmu.c;
    let mut f = Fuzz {
        b,
        c,
        states: Vec::new(),
        buffers: Vec::new(),
        time: 0.0,
    };
    let mut calls = 0;
    while !f.b.is_empty() && calls < 200 {
        f.step();
        calls += 1;
    }
    // Some states are left for fmi2FreeInstance to release.
    if f.b.u8() % 2 == 0 {
        for mut st in std::mem::take(&mut f.states) {
            unsafe { fmi2FreeFMUstate(c, &mut st) };
        }
    }
    fmu.check_messages();
    // Dropping the driver frees the instance with the states left in it.
});

//! Random sequences of FMI 3.0 calls with random arguments through the
//! exported C functions: every function in any state, value references known
//! and unknown, any f64 bit pattern, random counts and nValues, NULL
//! pointers, booleans of any byte, FMU states (own, freed, foreign), serialized
//! buffers (own and mutated), communication points. The library must never
//! crash, abort, leak, return a status outside the standard's, or hand back
//! a non-finite output with a success status.
#![no_main]

#[path = "support.rs"]
mod support;
#[path = "../../tests/common/mod.rs"]
mod common;

use common::fmi3::Fmu3;
use jiles_atherton::fmi3::exports::*;
use jiles_atherton::fmi3::types::*;
use jiles_atherton::fmi3::unsupported::*;
use jiles_atherton::fmu::interface::GUID;
use libfuzzer_sys::fuzz_target;
use std::os::raw::c_void;
use std::ptr::{null, null_mut};
use support::Bytes;

struct Fuzz<'a> {
    b: Bytes<'a>,
    c: fmi3Instance,
    states: Vec<fmi3FMUState>,
    blobs: Vec<Vec<u8>>,
    time: f64,
}

impl Fuzz<'_> {
    fn vr(&mut self) -> u32 {
        match self.b.u8() {
            0..=219 => (self.b.u8() % 16) as u32,
            220..=250 => self.b.u32(),
            _ => u32::MAX,
        }
    }

    /// Small counts only: a large count with a real buffer would be the
    /// caller's undefined behaviour.
    fn count(&mut self) -> usize {
        (self.b.u8() % 5) as usize
    }

    fn vrs(&mut self, n: usize) -> Vec<u32> {
        (0..n).map(|_| self.vr()).collect()
    }

    fn reals(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.b.f64()).collect()
    }

    fn fmu_state(&mut self) -> fmi3FMUState {
        let k = self.b.u8();
        match k % 8 {
            0 => null_mut(),
            1 => &self.time as *const f64 as *mut c_void,
            _ if self.states.is_empty() => null_mut(),
            _ => self.states[k as usize % self.states.len()],
        }
    }

    fn step(&mut self) {
        let c = self.c;
        let op = self.b.u8() % 30;
        let s = unsafe {
            match op {
                0 => {
                    let (tol, start, stop) = (self.b.f64(), self.b.f64(), self.b.f64());
                    fmi3EnterInitializationMode(c, self.b.bool(), tol, start, self.b.bool(), stop)
                }
                1 => fmi3ExitInitializationMode(c),
                2 | 3 => {
                    let n = self.count();
                    let vr = self.vrs(n);
                    let nv = if self.b.u8() % 8 == 0 { self.count() } else { n };
                    let mut out = vec![0.0; nv];
                    let s = fmi3GetFloat64(c, vr.as_ptr(), n, out.as_mut_ptr(), nv);
                    if s == fmi3OK {
                        assert!(out.iter().all(|x| x.is_finite()), "non-finite {out:?} from OK");
                    }
                    s
                }
                4 | 5 => {
                    let n = self.count();
                    let vr = self.vrs(n);
                    let x = self.reals(n);
                    fmi3SetFloat64(c, vr.as_ptr(), n, x.as_ptr(), n)
                }
                6 => {
                    let n = self.count();
                    let vr = self.vrs(n);
                    let x: Vec<i64> = (0..n).map(|_| self.b.u64() as i64 % 4).collect();
                    fmi3SetInt64(c, vr.as_ptr(), n, x.as_ptr(), n)
                }
                7 => {
                    let n = self.count();
                    let vr = self.vrs(n);
                    let mut x = vec![0i64; n];
                    fmi3GetInt64(c, vr.as_ptr(), n, x.as_mut_ptr(), n)
                }
                8 => {
                    let n = self.count();
                    let vr = self.vrs(n);
                    // Any byte: read as a byte by the FMU, never as a Rust bool.
                    let bytes: Vec<u8> = (0..n).map(|_| self.b.u8()).collect();
                    fmi3SetBoolean(c, vr.as_ptr(), n, bytes.as_ptr() as *const bool, n)
                }
                9 => {
                    let n = self.count();
                    let vr = self.vrs(n);
                    let mut x = vec![false; n];
                    fmi3GetBoolean(c, vr.as_ptr(), n, x.as_mut_ptr(), n)
                }
                10 => {
                    let n = self.count();
                    let vr = self.vrs(n);
                    let mut x = vec![0f32; n];
                    fmi3GetFloat32(c, vr.as_ptr(), n, x.as_mut_ptr(), n)
                }
                11 => {
                    let n = self.count();
                    let vr = self.vrs(n);
                    let mut x = vec![null(); n];
                    fmi3GetString(c, vr.as_ptr(), n, x.as_mut_ptr(), n)
                }
                12 => {
                    let vr = self.vr();
                    let mut n = 0usize;
                    let s = fmi3GetNumberOfVariableDependencies(c, vr, &mut n);
                    if s == fmi3OK && n <= 16 {
                        let k = if self.b.bool() { n } else { self.count() };
                        let (mut a, mut v, mut e) = ([0usize; 16], [0u32; 16], [0usize; 16]);
                        let mut kinds = [fmi3Dependent; 16];
                        let s2 = fmi3GetVariableDependencies(
                            c,
                            vr,
                            a.as_mut_ptr(),
                            v.as_mut_ptr(),
                            e.as_mut_ptr(),
                            kinds.as_mut_ptr(),
                            k,
                        );
                        assert!(s2 <= fmi3Fatal);
                    }
                    s
                }
                13 => {
                    let mut st = if self.b.bool() { null_mut() } else { self.fmu_state() };
                    let s = fmi3GetFMUState(c, &mut st);
                    if s == fmi3OK && !self.states.contains(&st) {
                        self.states.push(st);
                    }
                    s
                }
                14 => fmi3SetFMUState(c, self.fmu_state()),
                15 => {
                    let mut st = self.fmu_state();
                    let s = fmi3FreeFMUState(c, &mut st);
                    if s == fmi3OK {
                        // A freed state stays in the list: using it again must be refused.
                        assert!(st.is_null());
                    }
                    s
                }
                16 => {
                    let st = self.fmu_state();
                    let mut n = 0usize;
                    let s = fmi3SerializedFMUStateSize(c, st, &mut n);
                    if s == fmi3OK {
                        let mut buf = vec![0u8; n];
                        if fmi3SerializeFMUState(c, st, buf.as_mut_ptr(), n) == fmi3OK {
                            self.blobs.push(buf);
                        }
                    }
                    s
                }
                17 => {
                    let mut blob = match self.blobs.len() {
                        0 => self.b.take(64).to_vec(),
                        n => self.blobs[self.b.u8() as usize % n].clone(),
                    };
                    if !blob.is_empty() && self.b.bool() {
                        let i = self.b.u32() as usize % blob.len();
                        blob[i] = self.b.u8();
                    }
                    let mut st = null_mut();
                    let s = fmi3DeserializeFMUState(c, blob.as_ptr(), blob.len(), &mut st);
                    if s == fmi3OK {
                        self.states.push(st);
                    }
                    s
                }
                18 | 19 => {
                    let (nu, nk) = (self.count(), self.count());
                    let (u, k) = (self.vrs(nu), self.vrs(nk));
                    let seed = self.reals(if op == 18 { nk } else { nu });
                    let mut out = vec![0.0; if op == 18 { nu } else { nk }];
                    let f = if op == 18 {
                        fmi3GetDirectionalDerivative
                    } else {
                        fmi3GetAdjointDerivative
                    };
                    f(c, u.as_ptr(), nu, k.as_ptr(), nk, seed.as_ptr(), seed.len(), out.as_mut_ptr(), out.len())
                }
                20 => {
                    let n = self.count();
                    let vr = self.vrs(n);
                    let orders: Vec<i32> = (0..n).map(|_| (self.b.u8() % 3) as i32).collect();
                    let mut out = vec![0.0; n];
                    fmi3GetOutputDerivatives(c, vr.as_ptr(), n, orders.as_ptr(), out.as_mut_ptr(), n)
                }
                21..=24 => {
                    let t = if self.b.u8() < 230 { self.time } else { self.b.f64() };
                    let h = match self.b.u8() % 4 {
                        0 => self.b.f64(),
                        _ => 1e-3 * (1 + self.b.u8() as u32) as f64,
                    };
                    let (mut e, mut term, mut early, mut last) = (true, true, true, f64::NAN);
                    let s = fmi3DoStep(c, t, h, self.b.bool(), &mut e, &mut term, &mut early, &mut last);
                    if s <= fmi3Discard {
                        assert!(!e && !term && !early, "an event, termination or early return");
                        assert!(last.is_finite());
                        self.time = last;
                    }
                    s
                }
                25 => fmi3Terminate(c),
                26 => {
                    let s = fmi3Reset(c);
                    self.time = 0.0;
                    s
                }
                27 => fmi3SetDebugLogging(c, self.b.bool(), 0, null()),
                28 => match self.b.u8() % 4 {
                    0 => fmi3SetTime(c, self.b.f64()),
                    1 => fmi3EnterEventMode(c),
                    2 => fmi3EnterStepMode(c),
                    _ => fmi3EnterConfigurationMode(c),
                },
                _ => {
                    let mut n = 0;
                    fmi3GetNumberOfContinuousStates(c, &mut n)
                }
            }
        };
        assert!(s <= fmi3Fatal, "status {s}");
    }
}

fuzz_target!(|data: &[u8]| {
    let b = Bytes(data);
    let fmu = Fmu3::try_new(GUID, false).0.expect("instantiation with the right token");
    let mut f = Fuzz {
        b,
        c: fmu.c,
        states: Vec::new(),
        blobs: Vec::new(),
        time: 0.0,
    };
    let mut calls = 0;
    while !f.b.is_empty() && calls < 200 {
        f.step();
        calls += 1;
    }
    // Some states are left for fmi3FreeInstance to release.
    if f.b.u8() % 2 == 0 {
        for mut st in std::mem::take(&mut f.states) {
            unsafe { fmi3FreeFMUState(fmu.c, &mut st) };
        }
    }
    for m in fmu.messages() {
        assert!(m.status <= fmi3Fatal as _, "{m:?}");
    }
});

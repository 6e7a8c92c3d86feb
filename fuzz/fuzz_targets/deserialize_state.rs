//! Random bytes into fmi2DeSerializeFMUstate: as they come, and as the
//! payload of a valid serialized state with its length and checksum fixed up
//! so that the decoder and the validation behind the checksum are reached.
//! A state that is accepted must be usable: fmi2SetFMUstate, steps, finite
//! outputs, and serializable again.
#![no_main]

#[path = "support.rs"]
mod support;
#[path = "../../tests/common/mod.rs"]
mod common;

use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmu::interface::{vr, GUID};
use jiles_atherton::fmi2::types::*;
use libfuzzer_sys::fuzz_target;
use std::ptr::null_mut;

/// Offsets in the header (src/fmi/snapshot.rs): magic 8, version 4, GUID 38,
/// length 8, CRC-32 4.
const LEN_AT: usize = 50;
const CRC_AT: usize = 58;
const HEADER: usize = 62;

unsafe fn serialize(c: fmi2Component, st: fmi2FMUstate) -> Option<Vec<u8>> {
    let mut n = 0usize;
    if unsafe { fmi2SerializedFMUstateSize(c, st, &mut n) } != fmi2OK {
        return None;
    }
    let mut buf = vec![0u8; n];
    let s = unsafe { fmi2SerializeFMUstate(c, st, buf.as_mut_ptr() as *mut fmi2Byte, n) };
    (s == fmi2OK).then_some(buf)
}

/// Serialized states in several situations: instantiated, stepped (with
/// path caches), saturated.
fn seeds(c: fmi2Component) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    unsafe {
        let mut st = null_mut();
        fmi2GetFMUstate(c, &mut st);
        out.extend(serialize(c, st));
        fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        fmi2EnterInitializationMode(c);
        fmi2ExitInitializationMode(c);
        let mut t = 0.0;
        for (i, x) in [1e5f64, 3e5, -2e5, 5e4, 7.6e5].into_iter().enumerate() {
            let r = [vr::U_D, vr::H];
            let v = [x.min(7e5), x * 0.5];
            fmi2SetReal(c, r.as_ptr(), 2, v.as_ptr());
            fmi2DoStep(c, t, 1e-3, fmi2True);
            t += 1e-3;
            if i % 2 == 1 {
                fmi2GetFMUstate(c, &mut st);
                out.extend(serialize(c, st));
            }
        }
        fmi2FreeFMUstate(c, &mut st);
    }
    out
}

fuzz_target!(|data: &[u8]| {
    let (fmu, _) = common::Fmu::instantiate(GUID, fmi2CoSimulation, true, false);
    let fmu = fmu.expect("instantiation with the right GUID must succeed");
    let c = fmu.c;
    let bytes = match data.split_first() {
        Some((&mode, rest)) if mode & 1 == 1 => {
            // A valid state with a mutated payload and a matching header.
            let seeds = seeds(c);
            let mut buf = seeds[mode as usize / 2 % seeds.len()].clone();
            let mut b = support::Bytes(rest);
            while !b.is_empty() {
                let payload = buf.len() - HEADER;
                match b.u8() % 4 {
                    // Overwrite one byte.
                    0 | 1 if payload > 0 => {
                        let i = HEADER + b.u32() as usize % payload;
                        buf[i] = b.u8();
                    }
                    // Overwrite an f64-sized window with a chosen value.
                    2 if payload >= 8 => {
                        let i = HEADER + b.u32() as usize % (payload - 7);
                        buf[i..i + 8].copy_from_slice(&b.f64().to_le_bytes());
                    }
                    // Truncate or extend.
                    _ => {
                        let n = b.u8() as usize;
                        if n < 128 {
                            buf.truncate(HEADER + payload.saturating_sub(n));
                        } else {
                            buf.extend(std::iter::repeat_n(0x55u8, n - 127));
                        }
                    }
                }
            }
            let payload_len = (buf.len() - HEADER) as u64;
            let crc = crc32fast::hash(&buf[HEADER..]);
            buf[LEN_AT..LEN_AT + 8].copy_from_slice(&payload_len.to_le_bytes());
            buf[CRC_AT..CRC_AT + 4].copy_from_slice(&crc.to_le_bytes());
            buf
        }
        _ => data.to_vec(),
    };
    unsafe {
        let mut st = null_mut();
        let p = if bytes.is_empty() {
            std::ptr::null()
        } else {
            bytes.as_ptr() as *const fmi2Byte
        };
        let s = fmi2DeSerializeFMUstate(c, p, bytes.len(), &mut st);
        assert!(s == fmi2OK || s == fmi2Error, "status {s}");
        if s == fmi2OK {
            assert!(!st.is_null());
            assert_eq!(fmi2SetFMUstate(c, st), fmi2OK);
            // The accepted state is usable and serializes again.
            let again = serialize(c, st).expect("an accepted state serializes again");
            let mut st2 = null_mut();
            let s2 = fmi2DeSerializeFMUstate(
                c,
                again.as_ptr() as *const fmi2Byte,
                again.len(),
                &mut st2,
            );
            assert_eq!(s2, fmi2OK, "a re-serialized accepted state is refused");
            let mut t = 0.0;
            fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut t);
            for x in [2e5, -2e5, 0.0] {
                let r = [vr::U_D, vr::H];
                let v = [x, x];
                fmi2SetReal(c, r.as_ptr(), 2, v.as_ptr());
                let s = fmi2DoStep(c, t, 1e-3, fmi2True);
                if s <= fmi2Warning {
                    t += 1e-3;
                    let refs = [vr::V, vr::M];
                    let mut out = [0.0; 2];
                    if fmi2GetReal(c, refs.as_ptr(), 2, out.as_mut_ptr()) <= fmi2Warning {
                        assert!(
                            out.iter().all(|x| x.is_finite()),
                            "non-finite output {out:?} after a step from an accepted state"
                        );
                    }
                }
            }
            // Whatever the steps did, the instance's state serializes and is
            // accepted back.
            let mut st3 = null_mut();
            if fmi2GetFMUstate(c, &mut st3) == fmi2OK {
                let b = serialize(c, st3).expect("the state after the steps serializes");
                let mut st4 = null_mut();
                let s4 =
                    fmi2DeSerializeFMUstate(c, b.as_ptr() as *const fmi2Byte, b.len(), &mut st4);
                assert_eq!(s4, fmi2OK, "the state after the steps is refused");
                fmi2FreeFMUstate(c, &mut st4);
            }
            fmi2FreeFMUstate(c, &mut st3);
            fmi2FreeFMUstate(c, &mut st2);
            fmi2FreeFMUstate(c, &mut st);
        }
    }
    fmu.check_messages();
});

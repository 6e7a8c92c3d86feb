//! The serialized FMU state as a contract: `tests/data/fmu_state_v6.bin` is a
//! state serialized by this format's version 6 (after the run of
//! [`recorded_run`]), checked in. Whatever changes inside the code, that file
//! must keep meaning what it meant: the values below are read back from it
//! exactly, re-encoding it gives its bytes back, and continuing from it
//! follows the run it was saved from.
//!
//! The header's GUID is that of the model description the file was written
//! with; a state of another interface is refused by design (tested in the
//! bad-input matrix), so the test puts the current GUID into the header
//! before reading: what is under test here is the payload.
//!
//! `cargo test --test state_format -- --ignored --nocapture write_the_file`
//! writes the file anew and prints the values; only for a new format version.

mod common;

use common::Fmu;
use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmi2::types::*;
use jiles_atherton::fmu::interface::{vr, GUID};
use jiles_atherton::fmu::state_format::{FORMAT_VERSION, HEADER_LEN};

const BLOB: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fmu_state_v6.bin");
/// The previous version's file (of the build without the dynamic field, the
/// flux drive and the temperature): refused.
const BLOB_PREVIOUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fmu_state_v5.bin");

/// The run the file was saved after: initialization at u_d = 1e5, H = -5e4
/// with tolerance 1e-9 and k = 4000, a dynamic field (sigma 1e6 S/m, 1 mm
/// laminae, k_exc 2) and Ms falling with the temperature, steps up and back
/// down (a reversal) at rising temperature, a v_max of 5e5, and input
/// derivatives set for the next step.
fn recorded_run(f: &Fmu) {
    assert_eq!(
        unsafe { fmi2SetupExperiment(f.c, fmi2True, 1e-9, 0.5, fmi2False, 0.0) },
        fmi2OK
    );
    assert_eq!(f.set_real(&[vr::K, vr::V_MAX], &[4000.0, 5e5]), fmi2OK);
    assert_eq!(
        f.set_real(&[vr::SIGMA, vr::K_EXC, vr::MS_T], &[1e6, 2.0, -1e-3]),
        fmi2OK
    );
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.set_real(&[vr::U_D, vr::H], &[1e5, -5e4]), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    let mut t = 0.5;
    for (u, h, temperature) in [(3e5, 1e5, 300.0), (4e5, 2.5e5, 310.0), (2e5, 1.5e5, 320.0)] {
        assert_eq!(
            f.set_real(&[vr::U_D, vr::H, vr::T_INPUT], &[u, h, temperature]),
            fmi2OK
        );
        assert_eq!(f.step(t, 0.01), fmi2OK);
        t += 0.01;
    }
    let (r, o, d) = ([vr::U_D, vr::H], [1, 1], [1e6, -2e6]);
    assert_eq!(
        unsafe { fmi2SetRealInputDerivatives(f.c, r.as_ptr(), 2, o.as_ptr(), d.as_ptr()) },
        fmi2OK
    );
}

/// What the file holds, as read through the FMI functions: (value
/// reference, value as bits).
const RECORDED: [(u32, u64); 14] = [
    (vr::U_D, 0x4108_6a00_0000_0000),
    (vr::H, 0x4102_4f80_0000_0000),
    (vr::V, 0x40de_e774_940c_b09a),
    (vr::M, 0x4122_96c3_f069_07fd),
    (vr::MS, 0x4127_5890_0000_0000),
    (vr::A, 0x4102_4f80_0000_0000),
    (vr::ALPHA, 0x3fa0_624d_d2f1_a9fc),
    (vr::K, 0x40af_4000_0000_0000),
    (vr::C, 0x3fc7_0a3d_70a3_d70a),
    (vr::V_MAX, 0x411e_8480_0000_0000),
    (vr::T_INPUT, 0x4074_0000_0000_0000),
    (vr::B_OF_H, 0x3fee_86d5_4562_5136),
    (vr::P_EDDY, 0x4058_8887_09e0_0f91),
    (vr::SIGMA, 0x412e_8480_0000_0000),
];
const RECORDED_TIME: u64 = 0x3fe0_f5c2_8f5c_28f6;

fn with_current_guid(mut bytes: Vec<u8>) -> Vec<u8> {
    let mut g = [b' '; 38];
    g[..GUID.len()].copy_from_slice(GUID.as_bytes());
    bytes[12..50].copy_from_slice(&g);
    bytes
}

fn restored() -> (Fmu, Vec<u8>) {
    let bytes = with_current_guid(std::fs::read(BLOB).expect("tests/data/fmu_state_v6.bin"));
    let f = Fmu::new();
    let (s, st) = f.deserialize(&bytes);
    assert_eq!(s, fmi2OK, "{}", f.last_error());
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, st) }, fmi2OK);
    (f, bytes)
}

#[test]
fn the_file_is_of_this_format_version() {
    let bytes = std::fs::read(BLOB).expect("tests/data/fmu_state_v6.bin");
    assert_eq!(&bytes[..8], b"JAFMUST\0");
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 6);
    assert_eq!(
        FORMAT_VERSION, 6,
        "a new version needs a new checked-in state"
    );
    assert!(bytes.len() > HEADER_LEN);
}

#[test]
fn the_previous_versions_file_is_refused_with_its_version_named() {
    let bytes =
        with_current_guid(std::fs::read(BLOB_PREVIOUS).expect("tests/data/fmu_state_v5.bin"));
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 5);
    let f = Fmu::new();
    let (s, _) = f.deserialize(&bytes);
    assert_eq!(s, fmi2Error);
    let msg = f.last_error();
    assert!(
        msg.contains("format version 5, this FMU reads version 6"),
        "{msg}"
    );
}

#[test]
fn the_recorded_values_read_back_exactly() {
    let (f, _) = restored();
    for (r, bits) in RECORDED {
        let x = f.real(r);
        assert_eq!(
            x.to_bits(),
            bits,
            "vr {r}: {x:e} is not {:e}",
            f64::from_bits(bits)
        );
    }
    let mut t = 0.0;
    assert_eq!(
        unsafe { fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t) },
        fmi2OK
    );
    assert_eq!(t.to_bits(), RECORDED_TIME, "{t}");
}

#[test]
fn re_encoding_gives_the_same_bytes() {
    let (f, bytes) = restored();
    let st = f.get_state();
    assert_eq!(f.serialize(st), bytes);
}

#[test]
fn continuing_from_the_file_follows_the_recorded_run() {
    let (restored, _) = restored();
    let fresh = Fmu::new();
    recorded_run(&fresh);
    let mut t = 0.53;
    for i in 0..20 {
        let x = 2e5 + 1.5e4 * i as f64;
        for f in [&restored, &fresh] {
            if i > 0 {
                assert_eq!(f.set_real(&[vr::U_D, vr::H], &[x, -x]), fmi2OK);
            }
            assert_eq!(f.step(t, 0.01), fmi2OK);
        }
        // Within the tolerance, not bit for bit: the file stays while the
        // integrator may change (within a build a restored state continues
        // bit for bit: tests/fmi_semantics.rs, tests/python/test_fmu_results.py).
        for r in [vr::V, vr::M] {
            let (a, b) = (restored.real(r), fresh.real(r));
            assert!(
                (a - b).abs() <= 1e-7 * 7.65e5,
                "step {i} vr {r}: {a} vs {b}"
            );
        }
        t += 0.01;
    }
}

/// Not a check: writes the file, for a new format version.
#[test]
#[ignore = "writes tests/data/fmu_state_v6.bin"]
fn write_the_file() {
    let f = Fmu::new();
    recorded_run(&f);
    let st = f.get_state();
    std::fs::write(BLOB, f.serialize(st)).expect("write the state");
    for (r, _) in RECORDED {
        println!("    (vr {r}, {:#018x}),", f.real(r).to_bits());
    }
    let mut t = 0.0;
    unsafe { fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t) };
    println!("time {:#018x}", t.to_bits());
}

//! The serialized FMU state as a contract: `tests/data/fmu_state_v7.bin` is a
//! state serialized by this format's version 7 (after the run of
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

const BLOB: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fmu_state_v7.bin");
/// The previous version's file (of the build without the adaptive
/// compensator): refused.
const BLOB_PREVIOUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fmu_state_v6.bin");

/// The run the file was saved after: initialization at u_d = 1e5, H = -5e4
/// with tolerance 1e-9 and k = 4000, a dynamic field (sigma 1e6 S/m, 1 mm
/// laminae, k_exc 2) and Ms falling with the temperature, steps up and back
/// down (a reversal) at rising temperature, a v_max of 5e5; then Ms without
/// a temperature coefficient, adaptation switched on (estimating Ms, a and
/// k) and steps up again with measurements 4 % above the demand of the step
/// before (the estimates move); and input derivatives set for the next step.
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
    assert_eq!(f.set_real(&[vr::MS_T], &[0.0]), fmi2OK);
    let on = [fmi2True, fmi2True];
    let refs = [vr::ADAPT, vr::ESTIMATE_K];
    assert_eq!(
        unsafe { fmi2SetBoolean(f.c, refs.as_ptr(), 2, on.as_ptr()) },
        fmi2OK
    );
    for i in 0..ADAPTING_STEPS {
        let u = 2e5 + 5e3 * i as f64;
        assert_eq!(
            f.set_real(&[vr::U_D, vr::M_MEAS], &[u, measured(u)]),
            fmi2OK
        );
        assert_eq!(f.step(t, 0.01), fmi2OK, "{}", f.last_error());
        t += 0.01;
    }
    let (r, o, d) = ([vr::U_D, vr::H], [1, 1], [1e6, -2e6]);
    assert_eq!(
        unsafe { fmi2SetRealInputDerivatives(f.c, r.as_ptr(), 2, o.as_ptr(), d.as_ptr()) },
        fmi2OK
    );
}

/// The steps of the recorded run with adaptation on.
const ADAPTING_STEPS: usize = 60;

/// The measurement of the recorded run after a step to `u`: 4 % more than
/// the demand of the step before (5e3 A/m less).
fn measured(u: f64) -> f64 {
    1.04 * (u - 5e3)
}

/// What the file holds, as read through the FMI functions: (value
/// reference, value as bits).
const RECORDED: [(u32, u64); 19] = [
    (vr::U_D, 0x411e_3660_0000_0000),
    (vr::H, 0x4102_4f80_0000_0000),
    (vr::V, 0x40f8_851e_cbdb_fe5d),
    (vr::M, 0x4122_96ba_afe7_ab24),
    (vr::MS, 0x4127_5890_0000_0000),
    (vr::A, 0x4102_4f80_0000_0000),
    (vr::ALPHA, 0x3fa0_624d_d2f1_a9fc),
    (vr::K, 0x40af_4000_0000_0000),
    (vr::C, 0x3fc7_0a3d_70a3_d70a),
    (vr::V_MAX, 0x411e_8480_0000_0000),
    (vr::T_INPUT, 0x4074_0000_0000_0000),
    (vr::B_OF_H, 0x3fee_86a2_aaf3_706c),
    (vr::P_EDDY, 0x3b56_d958_f30f_ace8),
    (vr::SIGMA, 0x412e_8480_0000_0000),
    (vr::M_MEAS, 0x411f_1a80_0000_0000),
    (vr::MS_EST, 0x4127_af2c_7fba_6800),
    (vr::A_EST, 0x4102_3ee3_0bdd_eea0),
    (vr::K_EST, 0x40af_44d8_e166_1815),
    (vr::MS_EST_SD, 0x40cd_17a0_f2e6_288f),
];
const RECORDED_TIME: u64 = 0x3ff2_147a_e147_ae17;

fn with_current_guid(mut bytes: Vec<u8>) -> Vec<u8> {
    let mut g = [b' '; 38];
    g[..GUID.len()].copy_from_slice(GUID.as_bytes());
    bytes[12..50].copy_from_slice(&g);
    bytes
}

fn restored() -> (Fmu, Vec<u8>) {
    let bytes = with_current_guid(std::fs::read(BLOB).expect("tests/data/fmu_state_v7.bin"));
    let f = Fmu::new();
    let (s, st) = f.deserialize(&bytes);
    assert_eq!(s, fmi2OK, "{}", f.last_error());
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, st) }, fmi2OK);
    (f, bytes)
}

#[test]
fn the_file_is_of_this_format_version() {
    let bytes = std::fs::read(BLOB).expect("tests/data/fmu_state_v7.bin");
    assert_eq!(&bytes[..8], b"JAFMUST\0");
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 7);
    assert_eq!(
        FORMAT_VERSION, 7,
        "a new version needs a new checked-in state"
    );
    assert!(bytes.len() > HEADER_LEN);
}

#[test]
fn the_previous_versions_file_is_refused_with_its_version_named() {
    let bytes =
        with_current_guid(std::fs::read(BLOB_PREVIOUS).expect("tests/data/fmu_state_v6.bin"));
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 6);
    let f = Fmu::new();
    let (s, _) = f.deserialize(&bytes);
    assert_eq!(s, fmi2Error);
    let msg = f.last_error();
    assert!(
        msg.contains("format version 6, this FMU reads version 7"),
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

fn time_of(f: &Fmu) -> f64 {
    let mut t = f64::NAN;
    assert_eq!(
        unsafe { fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t) },
        fmi2OK
    );
    t
}

#[test]
fn continuing_from_the_file_follows_the_recorded_run() {
    let (restored, _) = restored();
    let fresh = Fmu::new();
    recorded_run(&fresh);
    let mut t = time_of(&restored);
    assert_eq!(t.to_bits(), time_of(&fresh).to_bits());
    for i in 0..20 {
        let x = 2e5 + 1.5e4 * i as f64;
        for f in [&restored, &fresh] {
            if i > 0 {
                // The measurement: 4 % above the last step's demand.
                let m = 1.04 * f.real(vr::U_D);
                assert_eq!(
                    f.set_real(&[vr::U_D, vr::H, vr::M_MEAS], &[x, -x, m]),
                    fmi2OK
                );
            }
            assert_eq!(f.step(t, 0.01), fmi2OK, "{}", f.last_error());
        }
        // Within the tolerance, not bit for bit: the file stays while the
        // integrator may change (within a build a restored state continues
        // bit for bit: tests/fmi_semantics.rs, tests/python/test_fmu_results.py).
        for r in [vr::V, vr::M, vr::MS_EST] {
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
#[ignore = "writes tests/data/fmu_state_v7.bin"]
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

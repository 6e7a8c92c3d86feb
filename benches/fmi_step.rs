//! Cost of one communication step through the C ABI (set inputs, fmi2DoStep,
//! get outputs) against the core's cost per sample (evaluate and commit both
//! operators directly), on the same compensated triangle. Prints numbers;
//! asserts nothing about time.
//!
//! For instruction counts, `FMI_STEP_ONCE=core|fmi|none` runs one path once
//! (20 000 steps) and prints nothing:
//!   cargo bench --bench fmi_step --no-run, then
//!   FMI_STEP_ONCE=fmi valgrind --tool=callgrind target/release/deps/fmi_step-<hash>
//! per step: (count - count of `none`) / 20 000 (`fmi` includes the one
//! instantiation and initialization, a fraction of an instruction per step).

#[path = "../tests/common/mod.rs"]
mod common;

use ja_physics::{
    Curve, Forward, ForwardEval, Inverse, InverseEval, Model, DEFAULT_FIELD_LIMIT,
    DEFAULT_TOLERANCE, PAPER,
};
use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmi2::types::*;
use jiles_atherton::fmu::interface::vr;
use std::hint::black_box;
use std::time::Instant;

const STEPS: usize = 20_000;
const H: f64 = 1e-4;

fn u_d(i: usize) -> f64 {
    let x = (i % 4000) as f64 / 4000.0;
    3e5 * if x < 0.25 {
        4.0 * x
    } else if x < 0.75 {
        2.0 - 4.0 * x
    } else {
        4.0 * x - 4.0
    }
}

fn core_ns_per_sample() -> f64 {
    let model = Model::new(PAPER, Curve::Ising).expect("paper parameters are valid");
    let mut inverse =
        Inverse::new(model, DEFAULT_TOLERANCE, DEFAULT_FIELD_LIMIT).expect("valid limit");
    let mut forward = Forward::new(model, DEFAULT_TOLERANCE);
    let start = Instant::now();
    // In place, as the FMU's step evaluates.
    let (mut e, mut f) = (InverseEval::EMPTY, ForwardEval::EMPTY);
    for i in 0..STEPS {
        inverse.evaluate_into(u_d(i), &mut e).expect("compensator");
        forward.evaluate_into(e.v, &mut f).expect("actuator");
        inverse.commit(&e);
        forward.commit(&f);
        black_box(forward.m());
    }
    start.elapsed().as_nanos() as f64 / STEPS as f64
}

fn fmi_ns_per_step() -> f64 {
    let fmu = common::Fmu::silent();
    let c = fmu.c;
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        let series = vr::SERIES;
        assert_eq!(fmi2SetBoolean(c, &series, 1, &fmi2True), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        let input = vr::U_D;
        let outputs = [vr::V, vr::M];
        let mut values = [0.0; 2];
        let start = Instant::now();
        for i in 0..STEPS {
            let u = u_d(i);
            fmi2SetReal(c, &input, 1, &u);
            fmi2DoStep(c, i as f64 * H, H, fmi2True);
            fmi2GetReal(c, outputs.as_ptr(), 2, values.as_mut_ptr());
            black_box(values);
        }
        start.elapsed().as_nanos() as f64 / STEPS as f64
    }
}

fn main() {
    // For instruction counts (callgrind): one run of either path, nothing else.
    if let Ok(which) = std::env::var("FMI_STEP_ONCE") {
        match which.as_str() {
            "core" => black_box(core_ns_per_sample()),
            "fmi" => black_box(fmi_ns_per_step()),
            "none" => 0.0,
            other => {
                eprintln!("FMI_STEP_ONCE={other}: expected core, fmi or none");
                std::process::exit(2);
            }
        };
        return;
    }
    // Warm up both paths once, then the best of several alternating runs of
    // each, so that a busy machine disturbs both alike.
    core_ns_per_sample();
    fmi_ns_per_step();
    let (mut core, mut fmi) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..9 {
        core = core.min(core_ns_per_sample());
        fmi = fmi.min(fmi_ns_per_step());
    }
    println!("best of 9 runs of {STEPS} steps each");
    println!("core (evaluate + commit, both operators): {core:10.1} ns/sample");
    println!("FMI  (SetReal + DoStep + GetReal):        {fmi:10.1} ns/step");
    println!(
        "overhead of the FMI layer:                {:10.1} ns/step ({:.1}%)",
        fmi - core,
        100.0 * (fmi - core) / core
    );
}

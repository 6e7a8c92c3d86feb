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
//!
//! The adaptive compensator's cost: one instance (not in series) through the
//! C ABI with adaptation off and on in the same run, on the same recorded
//! inputs (u_d, M_meas): 20 periods of a 1 Hz triangle of 0.85 Ms at 1000
//! steps per period, M_meas the response of an exact actuator to the
//! adapting compensator's commands plus Gaussian noise of 0.5 % of Ms, as in
//! docs/adaptive.md. `FMI_STEP_ONCE=adaptive-off|adaptive-on` runs one of
//! them once, `adaptive-none` only records the inputs (the baseline to
//! subtract from those two).

#[path = "../tests/common/mod.rs"]
mod common;

#[path = "../physics/tests/common/cosim.rs"]
#[allow(dead_code)]
mod cosim;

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
/// The adaptive workload's step (1000 steps per period of 1 s).
const ADAPT_H: f64 = 1e-3;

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

/// The adaptive workload's inputs (u_d, M_meas) of each step: an adapting
/// instance drives an exact actuator (the core's forward operator), whose M
/// plus noise is the next step's measurement.
fn recorded_adaptive_inputs() -> Vec<(f64, f64)> {
    let amplitude = 0.85 * PAPER.ms;
    let noise = 0.005 * PAPER.ms;
    let model = Model::new(PAPER, Curve::Ising).expect("paper parameters are valid");
    let mut actuator = Forward::new(model, DEFAULT_TOLERANCE);
    let mut gauss = cosim::Gaussian::new(7);
    let fmu = adaptive_instance(true);
    let c = fmu.c;
    let mut m_meas = 0.0;
    (0..STEPS)
        .map(|i| {
            let t = i as f64 * ADAPT_H;
            let input = (amplitude * cosim::Wave::Triangle.at(t), m_meas);
            let v = unsafe { adaptive_step(c, i, input) }[0];
            let mut f = ForwardEval::EMPTY;
            actuator.evaluate_into(v, &mut f).expect("actuator");
            actuator.commit(&f);
            m_meas = actuator.m() + noise * gauss.next();
            input
        })
        .collect()
}

/// An initialized instance with `adapt` set.
fn adaptive_instance(adapt: bool) -> common::Fmu {
    let fmu = common::Fmu::silent();
    let c = fmu.c;
    let adapt = if adapt { fmi2True } else { fmi2False };
    let flag = vr::ADAPT;
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2SetBoolean(c, &flag, 1, &adapt), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
    }
    fmu
}

/// One communication step: set u_d and M_meas, step from step i's time, get
/// v and M.
///
/// # Safety
/// `c` is an initialized instance.
unsafe fn adaptive_step(c: fmi2Component, i: usize, (u, m): (f64, f64)) -> [f64; 2] {
    let inputs = [vr::U_D, vr::M_MEAS];
    let outputs = [vr::V, vr::M];
    let mut values = [0.0; 2];
    fmi2SetReal(c, inputs.as_ptr(), 2, [u, m].as_ptr());
    let status = fmi2DoStep(c, i as f64 * ADAPT_H, ADAPT_H, fmi2True);
    assert_eq!(status, fmi2OK, "the recorded inputs are accepted");
    fmi2GetReal(c, outputs.as_ptr(), 2, values.as_mut_ptr());
    values
}

fn adaptive_ns_per_step(inputs: &[(f64, f64)], adapt: bool) -> f64 {
    let fmu = adaptive_instance(adapt);
    let c = fmu.c;
    let start = Instant::now();
    for (i, &input) in inputs.iter().enumerate() {
        black_box(unsafe { adaptive_step(c, i, black_box(input)) });
    }
    start.elapsed().as_nanos() as f64 / inputs.len() as f64
}

fn main() {
    // For instruction counts (callgrind): one run of either path, nothing else.
    if let Ok(which) = std::env::var("FMI_STEP_ONCE") {
        match which.as_str() {
            "core" => black_box(core_ns_per_sample()),
            "fmi" => black_box(fmi_ns_per_step()),
            "none" => 0.0,
            "adaptive-off" => black_box(adaptive_ns_per_step(&recorded_adaptive_inputs(), false)),
            "adaptive-on" => black_box(adaptive_ns_per_step(&recorded_adaptive_inputs(), true)),
            "adaptive-none" => black_box(recorded_adaptive_inputs().len() as f64),
            other => {
                eprintln!(
                    "FMI_STEP_ONCE={other}: expected core, fmi, none, adaptive-off, adaptive-on or adaptive-none"
                );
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

    // The adaptive compensator, off and on alternately on the same inputs.
    let inputs = recorded_adaptive_inputs();
    adaptive_ns_per_step(&inputs, false);
    adaptive_ns_per_step(&inputs, true);
    let (mut off, mut on) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..9 {
        off = off.min(adaptive_ns_per_step(&inputs, false));
        on = on.min(adaptive_ns_per_step(&inputs, true));
    }
    println!(
        "adaptive compensator, {} steps (SetReal u_d, M_meas + DoStep + GetReal v, M), best of 9:",
        inputs.len()
    );
    println!("  adaptation off: {off:10.1} ns/step");
    println!("  adaptation on:  {on:10.1} ns/step ({:.1}x)", on / off);
}

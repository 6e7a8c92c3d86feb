//! Memory, concurrency and endurance through the exported functions:
//! instantiate/free cycles at constant memory, instances in threads
//! bit-identical to sequential runs, and 10^7 communication steps of a
//! cycling input without drift or growth.

mod common;

use common::*;
use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmi2::types::*;
use jiles_atherton::fmu::interface::{vr, GUID};
use std::ffi::CString;

/// Resident set size in bytes, from /proc/self/statm.
fn rss() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: u64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    pages * 4096
}

const MS: f64 = 7.65e5;

/// The memory measurements share the process: they run one at a time.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// An initialized instance with the debug categories off, so the recording
/// logger does not grow with every call.
fn quiet() -> Fmu {
    let fmu = Fmu::new();
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, fmi2False, 0, std::ptr::null()) },
        fmi2OK
    );
    fmu.initialize();
    fmu
}

/// One full life of an instance, with FMU states and a serialization.
fn cycle(functions: &fmi2CallbackFunctions, guid: &CString) {
    unsafe {
        let c = fmi2Instantiate(
            c"cycle".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            functions,
            fmi2False,
            fmi2False,
        );
        assert!(!c.is_null());
        fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        fmi2EnterInitializationMode(c);
        fmi2ExitInitializationMode(c);
        let (r, x) = (vr::H, 1e4);
        fmi2SetReal(c, &r, 1, &x);
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, fmi2True), fmi2OK);
        let mut st = std::ptr::null_mut();
        fmi2GetFMUstate(c, &mut st);
        let mut n = 0;
        fmi2SerializedFMUstateSize(c, st, &mut n);
        let mut buf = vec![0u8; n];
        fmi2SerializeFMUstate(c, st, buf.as_mut_ptr() as *mut fmi2Byte, n);
        let mut st2 = std::ptr::null_mut();
        fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const fmi2Byte, n, &mut st2);
        fmi2FreeFMUstate(c, &mut st2);
        // One state is left for fmi2FreeInstance; one call fails.
        fmi2DoStep(c, 5.0, 1e-3, fmi2True);
        fmi2FreeInstance(c);
    }
}

#[test]
fn instantiate_free_cycles_at_constant_memory() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let log: Log = Default::default();
    let functions = callbacks(&log);
    let guid = CString::new(GUID).unwrap_or_default();
    for _ in 0..10_000 {
        cycle(&functions, &guid);
        log.borrow_mut().clear();
    }
    let after_10k = rss();
    for _ in 10_000..100_000 {
        cycle(&functions, &guid);
        log.borrow_mut().clear();
    }
    let after_100k = rss();
    eprintln!("RSS after 10 000 cycles: {after_10k} B, after 100 000: {after_100k} B");
    assert!(
        after_100k <= after_10k + 256 * 1024,
        "RSS grew from {after_10k} to {after_100k} bytes"
    );
}

/// Steps one instance through `n` samples of a sinusoid in `u_d` and `H`;
/// returns the bit patterns of v and M after every step.
fn run(amplitude: f64, n: usize) -> Vec<(u64, u64)> {
    let fmu = quiet();
    let h = 1e-3;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let x = amplitude * (i as f64 * 0.05).sin();
        assert_eq!(fmu.set_real(&INPUTS, &[x, 0.5 * x]), fmi2OK);
        let s = fmu.step(i as f64 * h, h);
        assert!(s == fmi2OK || s == fmi2Warning, "{}", fmu.last_error());
        out.push((fmu.real(vr::V).to_bits(), fmu.real(vr::M).to_bits()));
    }
    out
}

#[test]
fn eight_threads_are_bit_identical_to_sequential_runs() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let amplitudes: Vec<f64> = (0..8).map(|i| 1e5 + 8e4 * i as f64).collect();
    let n = 5_000;
    let sequential: Vec<_> = amplitudes.iter().map(|&a| run(a, n)).collect();
    let threads: Vec<_> = amplitudes
        .iter()
        .map(|&a| std::thread::spawn(move || run(a, n)))
        .collect();
    for (i, t) in threads.into_iter().enumerate() {
        let parallel = t.join().expect("thread finishes");
        assert!(parallel == sequential[i], "instance {i} differs");
    }
}

/// Number of steps of the endurance run: 10^6 in `cargo test`; tests/abuse/run.sh
/// runs the full 10^7 (ENDURANCE_STEPS).
fn endurance_steps() -> usize {
    std::env::var("ENDURANCE_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000)
}

#[test]
fn endurance_of_a_cycling_input() {
    const PER_CYCLE: usize = 100;
    let steps = endurance_steps();
    let cycles = steps / PER_CYCLE;
    assert!(cycles > 20);
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let fmu = quiet();
    let h = 1e-4;
    let mut t = 0.0;
    let mut loop_10 = Vec::new();
    let mut last = Vec::new();
    let mut rss_10 = 0;
    let mut max_m: f64 = 0.0;
    let mut max_v: f64 = 0.0;
    let started = std::time::Instant::now();
    for k in 0..cycles {
        let record = k == 10 || k == cycles - 1;
        if record {
            last.clear();
        }
        for i in 0..PER_CYCLE {
            let phase = 2.0 * std::f64::consts::PI * i as f64 / PER_CYCLE as f64;
            let u_d = 6e5 * phase.sin();
            let field = 2.5e5 * phase.sin();
            fmu.set_real(&INPUTS, &[u_d, field]);
            let s = fmu.step(t, h);
            assert!(s == fmi2OK, "step {k}/{i}: {}", fmu.last_error());
            t += h;
            let v = fmu.real(vr::V);
            let m = fmu.real(vr::M);
            assert!(v.is_finite() && m.is_finite());
            max_m = max_m.max(m.abs());
            max_v = max_v.max(v.abs());
            if record {
                last.push((v, m));
            }
        }
        if k == 10 {
            loop_10 = last.clone();
            rss_10 = rss();
        }
    }
    let rss_end = rss();
    let drift_m = loop_10
        .iter()
        .zip(&last)
        .map(|(a, b)| (a.1 - b.1).abs())
        .fold(0.0, f64::max);
    let drift_v = loop_10
        .iter()
        .zip(&last)
        .map(|(a, b)| (a.0 - b.0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "{} steps in {:.1} s: max |M| = {max_m:e}, max |v| = {max_v:e}, \
         drift of the loop from cycle 10 to {}: M {drift_m:e} A/m, v {drift_v:e} A/m; \
         RSS {rss_10} -> {rss_end} B",
        cycles * PER_CYCLE,
        started.elapsed().as_secs_f64(),
        cycles - 1
    );
    assert!(max_m <= MS, "|M| reached {max_m}");
    assert!(drift_m <= 1e-7 * MS, "M drifted by {drift_m}");
    assert!(drift_v <= 1e-7 * MS, "v drifted by {drift_v}");
    assert!(
        rss_end <= rss_10 + 256 * 1024,
        "RSS grew {rss_10} -> {rss_end}"
    );
}

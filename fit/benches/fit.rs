//! Time to fit: a synthetic 500-point loop (ferrite-like parameters, 1% noise),
//! then the measured loops of `data/` (data/README.md): the largest loop of each file
//! alone, and all loops of each file jointly, for both curves.
//!
//! Run: `cargo bench -p ja-fit --bench fit`. Prints seconds and the NRMS reached.
//! Goals: one loop < 2 s, all loops of a file jointly < 10 s.

#[path = "../tests/measured_data/mod.rs"]
mod measured_data;

use ja_fit::{fit, simulate_loop, FitOptions, Loop};
use ja_physics::{Curve, Model, RawParams, DEFAULT_TOLERANCE};
use measured_data::measured_loops;
use std::time::Instant;

fn report(what: &str, set: &[Loop], opts: &FitOptions) {
    let t = Instant::now();
    match fit(set, opts, &mut |_| {}) {
        Ok(r) => println!(
            "{what}: {:.3} s, {} simulations, NRMS per loop {:?}",
            t.elapsed().as_secs_f64(),
            r.evaluations,
            r.nrms
                .iter()
                .map(|e| format!("{:.2}%", 100.0 * e))
                .collect::<Vec<_>>()
        ),
        Err(e) => println!("{what}: failed: {e}"),
    }
}

/// One loop of 500 samples, H = 80 cos(2 pi j/500) A/m, simulated from a
/// ferrite-like set, with deterministic noise of 1% of max|M| (xorshift,
/// uniform in +-sqrt(3)%, i.e. 1% RMS).
fn synthetic(curve: Curve) -> Loop {
    let (ms, a) = (3.0e5, 30.0);
    let raw = RawParams {
        ms,
        a,
        alpha: 0.9 * a / (ms * curve.max_slope()),
        k: 12.0,
        c: 0.3,
    };
    let model = Model::new(raw, curve).expect("valid parameters");
    let n = 500;
    let h: Vec<f64> = (0..n)
        .map(|j| 80.0 * (std::f64::consts::TAU * j as f64 / n as f64).cos())
        .collect();
    let m = simulate_loop(model, DEFAULT_TOLERANCE, &h).expect("simulates");
    let scale = m.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let mut state = 0x9e3779b97f4a7c15u64;
    let m = m
        .iter()
        .map(|v| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            v + 0.01 * scale * 3f64.sqrt() * (2.0 * u - 1.0)
        })
        .collect();
    Loop::new("synthetic", h, m)
}

fn main() {
    for curve in [Curve::Ising, Curve::Langevin] {
        let l = synthetic(curve);
        report(
            &format!("synthetic {curve:?} loop ({} points)", l.h.len()),
            std::slice::from_ref(&l),
            &FitOptions::new(curve),
        );
    }
    for file in ["mnzn_ferrite.csv", "m130_27s_steel.csv"] {
        let loops = measured_loops(file);
        for curve in [Curve::Ising, Curve::Langevin] {
            let opts = FitOptions::new(curve);
            let Some(last) = loops.last() else { continue };
            report(
                &format!(
                    "{file} {curve:?} loop {} alone ({} points)",
                    last.id,
                    last.h.len()
                ),
                std::slice::from_ref(last),
                &opts,
            );
            report(
                &format!("{file} {curve:?} all {} loops jointly", loops.len()),
                &loops,
                &opts,
            );
        }
    }
}

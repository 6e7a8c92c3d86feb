//! Cost per sample of the forward and inverse operators on the fixed
//! input (a 1 Hz triangle sampled at 1 kHz, paper parameters), against the
//! floor: one evaluation of F per sample on the same path.
//!
//! Run: `cargo bench -p ja-physics --bench core`. Prints numbers; asserts nothing.

use ja_physics::{
    Curve, Direction, Forward, Inverse, Model, DEFAULT_FIELD_LIMIT, DEFAULT_TOLERANCE, PAPER,
};
use std::hint::black_box;
use std::time::Instant;

const SAMPLES_PER_PERIOD: usize = 1000;
const PERIODS: usize = 20;

/// Triangle of amplitude `amp` starting at 0 and going up first.
fn triangle(amp: f64) -> Vec<f64> {
    (1..=SAMPLES_PER_PERIOD * PERIODS)
        .map(|i| {
            let phase = (i % SAMPLES_PER_PERIOD) as f64 / SAMPLES_PER_PERIOD as f64;
            let tri = if phase < 0.25 {
                4.0 * phase
            } else if phase < 0.75 {
                2.0 - 4.0 * phase
            } else {
                4.0 * phase - 4.0
            };
            amp * tri
        })
        .collect()
}

/// Best of `runs` timings of `f`, in ns per sample.
fn best_ns(samples: usize, runs: usize, mut f: impl FnMut() -> f64) -> f64 {
    (0..runs)
        .map(|_| {
            let t = Instant::now();
            black_box(f());
            t.elapsed().as_nanos() as f64 / samples as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let runs = 15;
    println!(
        "samples per run: {} ({} periods of 1 Hz at 1 kHz); best of {runs}",
        SAMPLES_PER_PERIOD * PERIODS,
        PERIODS
    );
    println!(
        "{:<9} {:<8} {:>8} {:>12} {:>12} {:>8}",
        "curve", "operator", "tol", "ns/sample", "floor ns", "ratio"
    );
    for curve in [Curve::Ising, Curve::Langevin] {
        let model = Model::new(PAPER, curve).expect("paper parameters are valid");
        let fields = triangle(3e5);
        let demands = triangle(6e5);
        for tol in [DEFAULT_TOLERANCE, 1e-10] {
            // The path (H, M, direction) the floor evaluates F on.
            let mut fwd = Forward::new(model, tol);
            let states: Vec<(f64, f64, Direction)> = fields
                .iter()
                .map(|&h| {
                    let m = fwd.step(h).expect("finite input");
                    (h, m, fwd.direction())
                })
                .collect();
            let floor = best_ns(states.len(), runs, || {
                states
                    .iter()
                    .map(|&(h, m, d)| model.susceptibility(black_box(h), black_box(m), d).value)
                    .sum()
            });
            let forward = best_ns(fields.len(), runs, || {
                let mut f = Forward::new(model, tol);
                fields
                    .iter()
                    .map(|&h| f.step(black_box(h)).unwrap_or(f64::NAN))
                    .sum()
            });
            println!(
                "{:<9} {:<8} {:>8.0e} {:>12.1} {:>12.1} {:>8.2}",
                format!("{curve:?}"),
                "forward",
                tol,
                forward,
                floor,
                forward / floor
            );

            let mut inv = Inverse::new(model, tol, DEFAULT_FIELD_LIMIT).expect("valid limit");
            let states: Vec<(f64, f64, Direction)> = demands
                .iter()
                .map(|&u| {
                    let v = inv.step(u).expect("finite input");
                    (v, u, Direction::between(0.0, 1.0).unwrap_or(Direction::Up))
                })
                .collect();
            let floor = best_ns(states.len(), runs, || {
                states
                    .iter()
                    .map(|&(v, m, d)| {
                        1.0 / model.susceptibility(black_box(v), black_box(m), d).value
                    })
                    .sum()
            });
            let inverse = best_ns(demands.len(), runs, || {
                let mut i = Inverse::new(model, tol, DEFAULT_FIELD_LIMIT).expect("valid limit");
                demands
                    .iter()
                    .map(|&u| i.step(black_box(u)).unwrap_or(f64::NAN))
                    .sum()
            });
            println!(
                "{:<9} {:<8} {:>8.0e} {:>12.1} {:>12.1} {:>8.2}",
                format!("{curve:?}"),
                "inverse",
                tol,
                inverse,
                floor,
                inverse / floor
            );
        }
    }
}

//! Cost per sample of the forward and inverse operators on a fixed
//! input (a 1 Hz triangle sampled at 1 kHz, paper parameters), against the
//! floor: one evaluation of F per sample on the same path.
//!
//! The anisotropic curve runs on the same parameters with the anisotropy of
//! `ANISOTROPIC` (easy and hard axis, pure and mixed); the last table gives
//! its cost per sample over the Langevin curve's.
//!
//! Run: `cargo bench -p ja-physics --bench core`. Prints numbers; asserts nothing.
//!
//! For instruction counts, `CORE_ONCE=CURVE,OPERATOR,TOL` (e.g.
//! `Ising,inverse,1e-10`; CURVE as printed, OPERATOR `forward`, `inverse` or
//! `floor-forward` / `floor-inverse` (the path, then its floor once), TOL
//! `1e-8` or `1e-10`) runs that path once (20 000 samples) and prints nothing;
//! `CORE_ONCE=none` only builds the input and exits:
//!   cargo bench -p ja-physics --bench core --no-run, then
//!   CORE_ONCE=Ising,forward,1e-8 valgrind --tool=callgrind target/release/deps/core-<hash>
//! per sample: (count - count of `none`) / 20 000; one F per sample is the
//! count of `floor-forward` less that of `forward`, over 20 000.

use ja_physics::{
    Anisotropy, Curve, Direction, Forward, Inverse, Model, DEFAULT_FIELD_LIMIT, DEFAULT_TOLERANCE,
    PAPER,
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

/// Anisotropies on the paper's Ms and a (mu0*Ms*a = 1.44e5 J/m^3): |beta| = 3.
const ANISOTROPIC: [(&str, Anisotropy); 3] = [
    (
        "aniso-easy",
        Anisotropy {
            k_an: 4.33e5,
            psi: 0.0,
            t: 1.0,
        },
    ),
    (
        "aniso-hard",
        Anisotropy {
            k_an: 4.33e5,
            psi: std::f64::consts::FRAC_PI_2,
            t: 1.0,
        },
    ),
    (
        "mixed-0.5",
        Anisotropy {
            k_an: 4.33e5,
            psi: 0.0,
            t: 0.5,
        },
    ),
];

/// The curves the bench runs, by the names it prints.
fn curves() -> Vec<(String, Curve)> {
    let mut curves = vec![
        ("Ising".to_string(), Curve::Ising),
        ("Langevin".to_string(), Curve::Langevin),
    ];
    for (name, an) in ANISOTROPIC {
        let curve = an.curve(PAPER.ms, PAPER.a).expect("valid anisotropy");
        curves.push((name.to_string(), curve));
    }
    curves
}

/// One path of the bench, once, for callgrind (`CORE_ONCE`).
fn once(which: &str) -> Result<(), String> {
    if which == "none" {
        // The inputs alone, which every path builds first.
        black_box(triangle(3e5));
        return Ok(());
    }
    let parts: Vec<&str> = which.split(',').collect();
    let [name, operator, tol] = parts[..] else {
        return Err(format!(
            "CORE_ONCE={which}: expected CURVE,OPERATOR,TOL or none"
        ));
    };
    let tol: f64 = tol
        .parse()
        .map_err(|_| format!("CORE_ONCE: tolerance {tol:?} is not a number"))?;
    let (_, curve) = curves()
        .into_iter()
        .find(|(n, _)| n == name)
        .ok_or_else(|| format!("CORE_ONCE: unknown curve {name:?}"))?;
    let model = Model::new(PAPER, curve).expect("paper parameters are valid");
    let mut sum = 0.0;
    match operator {
        "forward" | "floor-forward" => {
            let mut f = Forward::new(model, tol);
            for h in triangle(3e5) {
                let m = f.step(black_box(h)).unwrap_or(f64::NAN);
                if operator == "floor-forward" {
                    sum += model
                        .susceptibility(black_box(h), black_box(m), f.direction())
                        .value;
                }
                sum += m;
            }
        }
        "inverse" | "floor-inverse" => {
            let mut i = Inverse::new(model, tol, DEFAULT_FIELD_LIMIT).expect("valid limit");
            for u in triangle(6e5) {
                let v = i.step(black_box(u)).unwrap_or(f64::NAN);
                if operator == "floor-inverse" {
                    sum += 1.0
                        / model
                            .susceptibility(black_box(v), black_box(u), Direction::Up)
                            .value;
                }
                sum += v;
            }
        }
        other => return Err(format!("CORE_ONCE: unknown operator {other:?}")),
    }
    black_box(sum);
    Ok(())
}

fn main() {
    if let Ok(which) = std::env::var("CORE_ONCE") {
        if let Err(e) = once(&which) {
            eprintln!("{e}");
            std::process::exit(2);
        }
        return;
    }
    let runs = 15;
    println!(
        "samples per run: {} ({} periods of 1 Hz at 1 kHz); best of {runs}",
        SAMPLES_PER_PERIOD * PERIODS,
        PERIODS
    );
    println!(
        "{:<10} {:<8} {:>8} {:>12} {:>12} {:>8}",
        "curve", "operator", "tol", "ns/sample", "floor ns", "ratio"
    );
    let curves = curves();
    // (curve, operator, tol) -> ns per sample, for the ratio to Langevin.
    let mut costs: Vec<(String, &str, f64, f64)> = Vec::new();
    for (name, curve) in &curves {
        let curve = *curve;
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
                "{:<10} {:<8} {:>8.0e} {:>12.1} {:>12.1} {:>8.2}",
                name,
                "forward",
                tol,
                forward,
                floor,
                forward / floor
            );
            costs.push((name.clone(), "forward", tol, forward));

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
                "{:<10} {:<8} {:>8.0e} {:>12.1} {:>12.1} {:>8.2}",
                name,
                "inverse",
                tol,
                inverse,
                floor,
                inverse / floor
            );
            costs.push((name.clone(), "inverse", tol, inverse));
        }
    }
    println!("\ncost per sample over the Langevin curve's (goal for the anisotropic: <= 5)");
    for (name, op, tol, ns) in &costs {
        let langevin = costs
            .iter()
            .find(|c| c.0 == "Langevin" && c.1 == *op && c.2 == *tol)
            .map_or(f64::NAN, |c| c.3);
        if name != "Langevin" {
            println!("{name:<10} {op:<8} {tol:>8.0e} {:>8.2}", ns / langevin);
        }
    }
}

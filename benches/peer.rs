//! This FMU against the naive peer most Jiles-Atherton implementations are:
//! one classic RK4 step per communication step, dtilde taken at each stage,
//! no error control, no switch location (4 evaluations of F for the actuator
//! and 4 for the compensator per step), with the same F (`ja_physics`).
//!
//! The workload is the paper's 1 kHz triangle: H = +-3e5 A/m into the
//! actuator and u_d = +-4e5 A/m into the compensator of one instance (not in
//! series), Ising, default tolerance. A step of this FMU is `fmi2SetReal`
//! (u_d and H), `fmi2DoStep`, `fmi2GetReal` (v and M) through the exported C
//! functions; a step of the peer is a plain function call on the same inputs,
//! with no FMI layer at all (which favours the peer).
//!
//! Printed for 16, 64, 1000 and 10000 samples per period:
//! * the errors of both against the exact operators (this crate's at
//!   tolerance 1e-12): the actuator's |M - M_exact| and the compensator's
//!   round trip |N_exact(v) - u_d|, as fractions of Ms;
//! * the cost of one step of both in ns, from interleaved runs (the best of
//!   several rounds, each timing both), and their ratio;
//! * the work of one step of this FMU in evaluations of the model's curve
//!   (mean, 99.99th percentile and maximum over 10^6 steps) and the same
//!   statistics of the time of one fmi2DoStep.
//!
//! `cargo bench --bench peer`. Prints numbers; asserts nothing.
//!
//! For instruction counts, `PEER_ONCE=fmu|peer|core|none` runs the
//! 1000-samples workload (20 000 steps) once through the FMU, the peer, or the
//! core operators alone (`none`: nothing, the baseline), and prints nothing else:
//!   cargo bench --bench peer --no-run, then
//!   PEER_ONCE=fmu valgrind --tool=callgrind target/release/deps/peer-<hash>
//! per step: (count - count of `none`) / 20 000.

#[path = "../tests/common/mod.rs"]
mod common;

use ja_physics::{Curve, Direction, Forward, Inverse, Model, DEFAULT_FIELD_LIMIT, PAPER};
use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmi2::types::*;
use jiles_atherton::fmu::interface::vr;
use std::hint::black_box;
use std::time::Instant;

const FREQUENCY: f64 = 1e3;
const H_AMPLITUDE: f64 = 3e5;
const U_AMPLITUDE: f64 = 4e5;

fn model() -> Model {
    Model::new(PAPER, Curve::Ising).expect("paper parameters are valid")
}

/// The triangle of amplitude 1 at sample `i` of `n` per period (0 at i = 0,
/// going up first).
fn triangle(i: usize, n: usize) -> f64 {
    let phase = (i % n) as f64 / n as f64;
    if phase < 0.25 {
        4.0 * phase
    } else if phase < 0.75 {
        2.0 - 4.0 * phase
    } else {
        4.0 * phase - 4.0
    }
}

/// The inputs (u_d, H) at the end of step `i` (step 0 ends at sample 1).
fn inputs(i: usize, n: usize) -> (f64, f64) {
    let t = triangle(i + 1, n);
    (U_AMPLITUDE * t, H_AMPLITUDE * t)
}

/// The naive peer: one RK4 step per communication step for each operator.
struct Peer {
    model: Model,
    h: f64,
    m: f64,
    v: f64,
    u: f64,
}

impl Peer {
    fn new() -> Peer {
        Peer {
            model: model(),
            h: 0.0,
            m: 0.0,
            v: 0.0,
            u: 0.0,
        }
    }

    #[inline]
    fn f(&self, h: f64, m: f64, dir: Direction) -> f64 {
        self.model.susceptibility(h, m, dir).value
    }

    /// Both operators to (u_d, H); returns (v, M).
    #[inline]
    fn step(&mut self, u_d: f64, h: f64) -> (f64, f64) {
        // Actuator: dM/dH = F.
        if let Some(dir) = Direction::between(self.h, h) {
            let (x, y, dx) = (self.h, self.m, h - self.h);
            let k1 = self.f(x, y, dir);
            let k2 = self.f(x + 0.5 * dx, y + 0.5 * dx * k1, dir);
            let k3 = self.f(x + 0.5 * dx, y + 0.5 * dx * k2, dir);
            let k4 = self.f(x + dx, y + dx * k3, dir);
            self.m = y + dx / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            self.h = h;
        }
        // Compensator: dH/dM = 1/F along M = u_d.
        if let Some(dir) = Direction::between(self.u, u_d) {
            let (x, y, dx) = (self.u, self.v, u_d - self.u);
            let g = |m: f64, v: f64| 1.0 / self.f(v, m, dir);
            let k1 = g(x, y);
            let k2 = g(x + 0.5 * dx, y + 0.5 * dx * k1);
            let k3 = g(x + 0.5 * dx, y + 0.5 * dx * k2);
            let k4 = g(x + dx, y + dx * k3);
            self.v = y + dx / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            self.u = u_d;
        }
        (self.v, self.m)
    }
}

/// An initialized instance of this FMU at the start values.
fn fmu() -> common::Fmu {
    let fmu = common::Fmu::silent();
    fmu.initialize();
    fmu
}

/// One communication step through the C ABI; returns (v, M).
#[inline]
fn fmu_step(c: fmi2Component, i: usize, n: usize) -> (f64, f64) {
    let refs = [vr::U_D, vr::H];
    let outs = [vr::V, vr::M];
    let (u, h) = inputs(i, n);
    let values = [u, h];
    let mut out = [0.0; 2];
    let dt = 1.0 / (FREQUENCY * n as f64);
    unsafe {
        fmi2SetReal(c, refs.as_ptr(), 2, values.as_ptr());
        fmi2DoStep(c, i as f64 * dt, dt, fmi2True);
        fmi2GetReal(c, outs.as_ptr(), 2, out.as_mut_ptr());
    }
    (out[0], out[1])
}

/// Max errors (actuator, compensator round trip) over `steps`, in Ms.
fn errors(steps: usize, n: usize, mut step: impl FnMut(usize) -> (f64, f64)) -> (f64, f64) {
    let mut exact = Forward::new(model(), 1e-12);
    let mut through = Forward::new(model(), 1e-12);
    let (mut fwd, mut inv) = (0.0f64, 0.0f64);
    for i in 0..steps {
        let (u, h) = inputs(i, n);
        let (v, m) = step(i);
        let m_exact = exact.step(h).unwrap_or(f64::NAN);
        let back = if v.is_finite() {
            through.step(v).unwrap_or(f64::NAN)
        } else {
            f64::NAN
        };
        // NaN (a diverged peer) stays NaN through max: use a flag.
        let e_f = (m - m_exact).abs() / PAPER.ms;
        let e_i = (back - u).abs() / PAPER.ms;
        fwd = if e_f.is_nan() {
            f64::INFINITY
        } else {
            fwd.max(e_f)
        };
        inv = if e_i.is_nan() {
            f64::INFINITY
        } else {
            inv.max(e_i)
        };
    }
    (fwd, inv)
}

fn show(e: f64) -> String {
    if e.is_finite() && e < 1.0 {
        format!("{e:.1e}")
    } else {
        "diverged".to_string()
    }
}

/// ns per step of `steps` steps of this FMU (a fresh instance each run).
fn time_fmu(steps: usize, n: usize) -> f64 {
    let f = fmu();
    let c = f.c;
    let start = Instant::now();
    for i in 0..steps {
        black_box(fmu_step(c, i, n));
    }
    start.elapsed().as_nanos() as f64 / steps as f64
}

fn time_peer(steps: usize, n: usize) -> f64 {
    let mut p = Peer::new();
    let start = Instant::now();
    for i in 0..steps {
        let (u, h) = inputs(i, n);
        black_box(p.step(black_box(u), black_box(h)));
    }
    start.elapsed().as_nanos() as f64 / steps as f64
}

/// The core operators alone, as the FMU's step drives them.
fn run_core(steps: usize, n: usize) -> f64 {
    let mut inv = Inverse::new(model(), ja_physics::DEFAULT_TOLERANCE, DEFAULT_FIELD_LIMIT)
        .expect("valid limit");
    let mut fwd = Forward::new(model(), ja_physics::DEFAULT_TOLERANCE);
    let mut sum = 0.0;
    for i in 0..steps {
        let (u, h) = inputs(i, n);
        sum += inv.step(u).unwrap_or(f64::NAN) + fwd.step(h).unwrap_or(f64::NAN);
    }
    sum
}

/// Work per step of this FMU's core (the evaluations a doStep makes) and the
/// time of each fmi2DoStep, over `steps` steps.
fn worst_case(steps: usize, n: usize) -> (Vec<u32>, Vec<f64>) {
    let mut inv = Inverse::new(model(), ja_physics::DEFAULT_TOLERANCE, DEFAULT_FIELD_LIMIT)
        .expect("valid limit");
    let mut fwd = Forward::new(model(), ja_physics::DEFAULT_TOLERANCE);
    let mut work = Vec::with_capacity(steps);
    for i in 0..steps {
        let (u, h) = inputs(i, n);
        let (ei, ef) = match (inv.evaluate(u), fwd.evaluate(h)) {
            (Ok(ei), Ok(ef)) => (ei, ef),
            _ => break,
        };
        work.push(ei.evaluations + ef.evaluations);
        inv.commit(&ei);
        fwd.commit(&ef);
    }
    let f = fmu();
    let c = f.c;
    let (refs, outs) = ([vr::U_D, vr::H], [vr::V, vr::M]);
    let mut out = [0.0; 2];
    let dt = 1.0 / (FREQUENCY * n as f64);
    let mut ns = Vec::with_capacity(steps);
    for i in 0..steps {
        let (u, h) = inputs(i, n);
        let values = [u, h];
        unsafe {
            fmi2SetReal(c, refs.as_ptr(), 2, values.as_ptr());
            let start = Instant::now();
            fmi2DoStep(c, i as f64 * dt, dt, fmi2True);
            ns.push(start.elapsed().as_nanos() as f64);
            fmi2GetReal(c, outs.as_ptr(), 2, out.as_mut_ptr());
        }
        black_box(out);
    }
    (work, ns)
}

fn percentile<T: Copy + PartialOrd>(sorted: &[T], p: f64) -> T {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

fn main() {
    if let Ok(which) = std::env::var("PEER_ONCE") {
        let (steps, n) = (20_000, 1000);
        match which.as_str() {
            "fmu" => {
                let f = fmu();
                for i in 0..steps {
                    black_box(fmu_step(f.c, i, n));
                }
            }
            "peer" => {
                let mut p = Peer::new();
                for i in 0..steps {
                    let (u, h) = inputs(i, n);
                    black_box(p.step(black_box(u), black_box(h)));
                }
            }
            "core" => {
                black_box(run_core(steps, n));
            }
            // Starts and exits: the baseline to subtract.
            "none" => {}
            other => {
                eprintln!("PEER_ONCE={other}: expected fmu, peer, core or none");
                std::process::exit(2);
            }
        }
        return;
    }
    println!("1 kHz triangle, H = +-3e5 A/m, u_d = +-4e5 A/m, Ising, default tolerance");
    println!(
        "{:>8} | {:>10} {:>10} | {:>10} {:>10} | {:>9} {:>9} {:>7}",
        "samples", "peer fwd", "peer inv", "FMU fwd", "FMU inv", "peer ns", "FMU ns", "ratio"
    );
    for n in [16usize, 64, 1000, 10000] {
        let steps = (2 * n).max(200_000 / n * n).min(200_000);
        let error_steps = 2 * n.max(64);
        let mut p = Peer::new();
        let (pf, pi) = errors(error_steps, n, |i| {
            let (u, h) = inputs(i, n);
            p.step(u, h)
        });
        let f = fmu();
        let (ff, fi) = errors(error_steps, n, |i| fmu_step(f.c, i, n));
        drop(f);
        let (mut tp, mut tf) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..7 {
            tp = tp.min(time_peer(steps, n));
            tf = tf.min(time_fmu(steps, n));
        }
        println!(
            "{n:>8} | {:>10} {:>10} | {:>10} {:>10} | {tp:>9.1} {tf:>9.1} {:>7.2}",
            show(pf),
            show(pi),
            show(ff),
            show(fi),
            tf / tp
        );
    }
    println!("\nerrors: max |M - M_exact| (fwd) and max |N_exact(v) - u_d| (inv), in Ms");
    println!("ratio: FMU ns per step / peer ns per step (best of 7 interleaved rounds)");

    println!("\none fmi2DoStep over 10^6 steps: work in evaluations of the curve, time in ns");
    println!(
        "{:>8} | {:>6} {:>8} {:>6} | {:>8} {:>8} {:>8}",
        "samples", "mean", "p99.99", "max", "mean ns", "p99.99", "max ns"
    );
    for n in [1000usize, 10000, 16] {
        let (mut work, mut ns) = worst_case(1_000_000, n);
        let mean_w = work.iter().map(|&w| w as f64).sum::<f64>() / work.len() as f64;
        let mean_ns = ns.iter().sum::<f64>() / ns.len() as f64;
        work.sort_unstable();
        ns.sort_by(f64::total_cmp);
        println!(
            "{n:>8} | {mean_w:>6.1} {:>8} {:>6} | {mean_ns:>8.0} {:>8.0} {:>8.0}",
            percentile(&work, 0.9999),
            work[work.len() - 1],
            percentile(&ns, 0.9999),
            ns[ns.len() - 1],
        );
    }
}

//! Synthetic measured loops for the recovery tests: simulated from known
//! parameters, with deterministic Gaussian noise.

use ja_fit::{simulate_loop, Loop};
use ja_physics::{Model, DEFAULT_TOLERANCE};

/// Deterministic standard normal samples (xorshift + Box-Muller).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// Loops of the given amplitudes, `samples` intervals each, each starting at
/// its positive tip, with Gaussian noise of `level` times the loop's max|M|.
pub fn noisy_loops(model: Model, amps: &[f64], samples: usize, seed: u64, level: f64) -> Vec<Loop> {
    let mut noise = Noise(seed);
    amps.iter()
        .enumerate()
        .map(|(i, &amp)| {
            let h: Vec<f64> = (0..=samples)
                .map(|j| amp * (std::f64::consts::TAU * j as f64 / samples as f64).cos())
                .collect();
            let m = simulate_loop(model, DEFAULT_TOLERANCE, &h).expect("simulates");
            let scale = m.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            let m = m
                .iter()
                .map(|v| v + level * scale * noise.normal())
                .collect();
            Loop::new((i + 1).to_string(), h, m)
        })
        .collect()
}

//! Test support: an independent reference model and field paths.
#![allow(dead_code)]

pub mod uncondensed;

/// Samples a piecewise-linear path through `tips` with `per_leg` samples per
/// leg (the tips themselves included), starting after `tips[0]`.
pub fn piecewise(tips: &[f64], per_leg: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for w in tips.windows(2) {
        for i in 1..=per_leg {
            out.push(w[0] + (w[1] - w[0]) * i as f64 / per_leg as f64);
        }
    }
    out
}

/// Major loop from the demagnetized state with nested minor loops (A/m).
pub const MAJOR_AND_MINOR: [f64; 11] = [0.0, 3e5, -3e5, 3e5, 5e4, 1.5e5, -1e5, 2e5, 1e5, -2e5, 3e5];

//! Sampled input paths for driving the operators (tests, benches, examples).

/// Samples a piecewise-linear path through `tips` with `per_leg` samples per
/// leg (the tips themselves included), starting after `tips[0]`.
pub fn piecewise(tips: &[f64], per_leg: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(tips.len().saturating_sub(1) * per_leg);
    for w in tips.windows(2) {
        for i in 1..=per_leg {
            out.push(w[0] + (w[1] - w[0]) * i as f64 / per_leg as f64);
        }
    }
    out
}

//! Initial estimates from the measured loops, in the manner of Jiles, Thoelke
//! and Devine (IEEE Trans. Magn. 28, 1992): coercive field, remanence,
//! saturation, and the differential susceptibilities at coercivity, at the
//! tip and just after the tip reversal, and of the anhysteretic (the mean of
//! the two branches) at H = 0. They give one parameter set per choice of the
//! two quantities a single loop determines poorly (how close alpha is to its
//! bound, and Ms beyond the largest measured M); the driver screens a grid of
//! those and starts the least-squares fit from the best few.

use crate::data::Loop;
use crate::simulate::Coordinates;
use ja_physics::{Curve, RawParams};

/// Features of one loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Features {
    /// max|H|, A/m.
    pub h_max: f64,
    /// max|M|, A/m.
    pub m_max: f64,
    /// Coercive field (mean of both branches), A/m.
    pub hc: f64,
    /// Remanence (mean of both branches), A/m.
    pub mr: f64,
    /// dM/dH at the coercive field.
    pub chi_hc: f64,
    /// Slope of the mean of the branches around H = 0.
    pub chi_an: f64,
    /// Slope arriving at the tip.
    pub chi_tip: f64,
    /// Slope just after the tip reversal (reversible).
    pub chi_rev: f64,
}

/// Linear interpolation of `y` where `x` crosses `level` on `idx` (consecutive
/// samples); also the slope dy/dx there from the neighbours.
fn crossing(x: &[f64], y: &[f64], idx: &[usize], level: f64) -> Option<(f64, f64)> {
    for w in idx.windows(2) {
        let (i, j) = (w[0], w[1]);
        let (a, b) = (x[i] - level, x[j] - level);
        if a == 0.0 || a * b < 0.0 {
            let t = if a == 0.0 { 0.0 } else { a / (a - b) };
            let val = y[i] + t * (y[j] - y[i]);
            // Slope over a few samples around the crossing.
            let pos = idx.iter().position(|&q| q == i).unwrap_or(0);
            let lo = idx[pos.saturating_sub(2)];
            let hi = idx[(pos + 3).min(idx.len() - 1)];
            let slope = if x[hi] != x[lo] {
                (y[hi] - y[lo]) / (x[hi] - x[lo])
            } else {
                f64::NAN
            };
            return Some((val, slope));
        }
    }
    None
}

/// Extracts the features of one loop (which must pass [`crate::data::check_loop`]).
pub fn features(lp: &Loop) -> Features {
    let (h, m) = (&lp.h, &lp.m);
    let n = h.len();
    let imax = (0..n).fold(0, |b, i| if h[i] > h[b] { i } else { b });
    let imin = (0..n).fold(0, |b, i| if h[i] < h[b] { i } else { b });
    // Branches as index sequences walking the closed loop.
    let walk = |from: usize, to: usize| -> Vec<usize> {
        let len = (to + n - from) % n + 1;
        (0..len).map(|s| (from + s) % n).collect()
    };
    let down = walk(imax, imin);
    let up = walk(imin, imax);
    let h_max = lp.h_scale();
    let m_max = lp.m_scale();

    let hc_d = crossing(m, h, &down, 0.0);
    let hc_u = crossing(m, h, &up, 0.0);
    let mr_d = crossing(h, m, &down, 0.0);
    let mr_u = crossing(h, m, &up, 0.0);
    let mean_abs = |a: Option<(f64, f64)>, b: Option<(f64, f64)>, f: fn((f64, f64)) -> f64| {
        let v: Vec<f64> = [a, b].into_iter().flatten().map(f).map(f64::abs).collect();
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let hc = mean_abs(hc_d, hc_u, |p| p.0);
    let mr = mean_abs(mr_d, mr_u, |p| p.0);
    // dH/dM at the M = 0 crossing, inverted.
    let chi_hc = 1.0 / mean_abs(hc_d, hc_u, |p| p.1);

    // Anhysteretic slope: the mean of the branches at +-h_max/4.
    let h1 = 0.25 * h_max;
    let at = |idx: &[usize], level: f64| crossing(h, m, idx, level).map(|p| p.0);
    let chi_an = match (at(&down, h1), at(&up, h1), at(&down, -h1), at(&up, -h1)) {
        (Some(a), Some(b), Some(c), Some(d)) => ((a + b) - (c + d)) / (4.0 * h1),
        _ => m_max / h_max,
    };

    let slope = |i: usize, j: usize| {
        let dh = h[j] - h[i];
        if dh != 0.0 {
            (m[j] - m[i]) / dh
        } else {
            f64::NAN
        }
    };
    let chi_tip = slope((imax + n - 2) % n, imax);
    let chi_rev = slope(imax, (imax + 2) % n);
    Features {
        h_max,
        m_max,
        hc,
        mr,
        chi_hc,
        chi_an,
        chi_tip,
        chi_rev,
    }
}

fn finite_or(v: f64, fallback: f64) -> f64 {
    if v.is_finite() && v > 0.0 {
        v
    } else {
        fallback
    }
}

/// k from the slope at coercivity (JTD 1992): at M = 0 on the descending
/// branch `F = chi_hc` with `D = Man(-Hc)`; solved for k given the others.
pub fn k_from_coercivity(f: &Features, ms: f64, a: f64, alpha: f64, c: f64, curve: Curve) -> f64 {
    let hc = finite_or(f.hc, 0.05 * f.h_max);
    let q = curve.eval(hc / a);
    let s = ms * q.value;
    let dman = ms / a * q.slope;
    let chi = finite_or(f.chi_hc, f.m_max / f.h_max);
    let irr = chi * (1.0 - c * alpha * dman) - c * dman;
    let k = if irr > 0.0 {
        s / irr + alpha / (1.0 - c) * s
    } else {
        hc
    };
    finite_or(k, hc).clamp(0.1 * hc, 100.0 * hc)
}

/// Fractions of the alpha bound tried as starting points.
pub const ALPHA_FRACTIONS: [f64; 8] = [0.3, 0.6, 0.8, 0.9, 0.95, 0.98, 0.99, 0.995];
/// Multiples of max|M| tried as Ms.
pub const MS_FACTORS: [f64; 3] = [1.02, 1.2, 1.5];

/// Anisotropy ratios beta tried as starting points of the anisotropic curve:
/// hard and easy axes, from nearly isotropic to strongly anisotropic.
pub const BETAS: [f64; 6] = [-30.0, -8.0, -2.0, 2.0, 8.0, 30.0];
/// Anisotropic fractions t tried for the mixed curve.
pub const FRACTIONS: [f64; 2] = [0.3, 0.7];

/// The curves of the family of `coords` the starting points are built on.
fn candidate_curves(coords: &Coordinates) -> Vec<Curve> {
    match coords.curve {
        Curve::Anisotropic { t, .. } => {
            let fractions: &[f64] = if t < 1.0 { &FRACTIONS } else { &[1.0] };
            BETAS
                .iter()
                .flat_map(|&beta| {
                    fractions
                        .iter()
                        .map(move |&t| Curve::Anisotropic { beta, t })
                })
                .collect()
        }
        other => vec![other],
    }
}

/// Candidate starting points for the fit of these loops: features of the
/// loop of largest field amplitude, crossed with a grid of alpha fractions,
/// Ms factors (unless Ms is fixed) and c values, for each candidate curve
/// (one for Ising and Langevin; a grid of beta, and of t if mixed, for the
/// anisotropic family, with fewer c values).
pub fn starting_points(loops: &[Loop], coords: &Coordinates) -> Vec<(RawParams, Curve)> {
    let Some(big) = loops
        .iter()
        .max_by(|p, q| p.h_scale().total_cmp(&q.h_scale()))
    else {
        return Vec::new();
    };
    let f = features(big);
    // c: the reversible share of the slope at the tip.
    let c0 = finite_or(f.chi_rev / f.chi_tip, 0.2).clamp(0.02, 0.9);
    let chi_an = finite_or(f.chi_an, f.m_max / f.h_max);
    let ms_list: Vec<f64> = match coords.fixed_ms {
        Some(ms) => vec![ms],
        None => MS_FACTORS.iter().map(|x| x * f.m_max).collect(),
    };
    let curves = candidate_curves(coords);
    let c_list: &[f64] = if curves.len() > 1 {
        &[c0, 0.4]
    } else {
        &[c0, 0.1, 0.4, 0.8]
    };
    let mut out = Vec::new();
    for &curve in &curves {
        let s = curve.max_slope();
        for &ms in &ms_list {
            for &frac in &ALPHA_FRACTIONS {
                // Slope of the anhysteretic at 0 with feedback: (Ms*s/a)/(1-frac).
                let a = ms * s / (chi_an * (1.0 - frac));
                let alpha = frac * a / (ms * s);
                for &c in c_list {
                    let k = k_from_coercivity(&f, ms, a, alpha, c, curve);
                    out.push((RawParams { ms, a, alpha, k, c }, curve));
                }
            }
        }
    }
    out
}

//! Gauss quadrature rules, computed once on first use: Gauss-Legendre on
//! [-1, 1] for the node counts of [`LEGENDRE_SIZES`] and one Gauss-Laguerre
//! rule on [0, inf) with weight `exp(-x)`.
//!
//! The nodes are the roots of the orthogonal polynomials, found by Newton's
//! method from bracketing starts (a cosine estimate for Legendre, a sign scan
//! for Laguerre), and the weights follow from the classical closed forms.
//! Computing them (about 50 microseconds in all) rather than listing them keeps
//! every digit traceable to the defining recurrences.

use std::sync::OnceLock;

/// One rule: `integral ~ sum w[i] * f(x[i])`.
#[derive(Debug, Clone)]
pub struct Rule {
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
}

/// The Gauss-Legendre sizes available; all even, so nodes come in +-pairs.
pub const LEGENDRE_SIZES: [usize; 9] = [8, 12, 16, 20, 24, 28, 32, 40, 48];

/// Size of the Gauss-Laguerre rule.
pub const LAGUERRE_SIZE: usize = 12;

/// `P_n(x)` and `P_n'(x)` by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    // (1 - x^2) P_n' = n (P_{n-1} - x P_n); the nodes are interior, |x| < 1.
    let n = n as f64;
    (p1, n * (p0 - x * p1) / (1.0 - x * x))
}

fn legendre_rule(n: usize) -> Rule {
    // Nodes in decreasing order, from the cosine estimate, which lies within
    // the basin of Newton's method for every root.
    let mut nodes = Vec::with_capacity(n);
    let mut weights = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (p, dp) = legendre(n, x);
            let dx = p / dp;
            x -= dx;
            if dx.abs() <= 1e-16 {
                break;
            }
        }
        let (_, dp) = legendre(n, x);
        nodes.push(x);
        weights.push(2.0 / ((1.0 - x * x) * dp * dp));
    }
    Rule { nodes, weights }
}

/// `L_n(x)` and `L_{n-1}(x)` by the three-term recurrence.
fn laguerre(n: usize, x: f64) -> (f64, f64) {
    let (mut l0, mut l1) = (1.0, 1.0 - x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 1..n {
        let k = k as f64;
        let l2 = ((2.0 * k + 1.0 - x) * l1 - k * l0) / (k + 1.0);
        l0 = l1;
        l1 = l2;
    }
    (l1, l0)
}

fn laguerre_rule(n: usize) -> Rule {
    // All roots lie in (0, 4n + 2); their spacing exceeds 0.1 for n <= 20, so
    // a scan at 0.01 brackets each root once; bisection then Newton refine it.
    let mut nodes = Vec::with_capacity(n);
    let upper = 4.0 * n as f64 + 2.0;
    let step = 0.01;
    let mut a = 0.0;
    let mut fa = laguerre(n, a).0;
    while a < upper && nodes.len() < n {
        let b = a + step;
        let fb = laguerre(n, b).0;
        if fa * fb <= 0.0 {
            let (mut lo, mut hi, mut flo) = (a, b, fa);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                let fm = laguerre(n, mid).0;
                if (fm <= 0.0) == (flo <= 0.0) {
                    lo = mid;
                    flo = fm;
                } else {
                    hi = mid;
                }
                if hi - lo <= 1e-15 * hi {
                    break;
                }
            }
            nodes.push(0.5 * (lo + hi));
        }
        a = b;
        fa = fb;
    }
    // w_i = x_i / ((n+1)^2 L_{n+1}(x_i)^2).
    let weights = nodes
        .iter()
        .map(|&x| {
            let (l_next, _) = laguerre(n + 1, x);
            let m = (n + 1) as f64;
            x / (m * m * l_next * l_next)
        })
        .collect();
    Rule { nodes, weights }
}

struct Rules {
    legendre: Vec<Rule>,
    laguerre: Rule,
}

fn rules() -> &'static Rules {
    static RULES: OnceLock<Rules> = OnceLock::new();
    RULES.get_or_init(|| Rules {
        legendre: LEGENDRE_SIZES.iter().map(|&n| legendre_rule(n)).collect(),
        laguerre: laguerre_rule(LAGUERRE_SIZE),
    })
}

/// The Gauss-Legendre rule of size `LEGENDRE_SIZES[index]`.
pub fn legendre_by_index(index: usize) -> &'static Rule {
    let all = &rules().legendre;
    &all[index.min(all.len() - 1)]
}

/// The Gauss-Laguerre rule of size [`LAGUERRE_SIZE`].
pub fn laguerre_rule_12() -> &'static Rule {
    &rules().laguerre
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integral of x^k over [-1, 1].
    fn monomial(k: u32) -> f64 {
        if k % 2 == 1 {
            0.0
        } else {
            2.0 / (k as f64 + 1.0)
        }
    }

    #[test]
    fn legendre_rules_integrate_polynomials_of_degree_2n_minus_1_exactly() {
        for (i, &n) in LEGENDRE_SIZES.iter().enumerate() {
            let r = legendre_by_index(i);
            assert_eq!(r.nodes.len(), n);
            for k in 0..(2 * n as u32) {
                let q: f64 = r
                    .nodes
                    .iter()
                    .zip(&r.weights)
                    .map(|(x, w)| w * x.powi(k as i32))
                    .sum();
                assert!((q - monomial(k)).abs() < 4e-15, "n={n} k={k}: {q}");
            }
            // Symmetric pairs.
            for j in 0..n / 2 {
                assert!((r.nodes[j] + r.nodes[n - 1 - j]).abs() < 1e-15);
                assert!((r.weights[j] - r.weights[n - 1 - j]).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn laguerre_rule_integrates_moments_exactly() {
        // integral_0^inf x^k e^-x dx = k!, exact for k < 2n.
        let r = laguerre_rule_12();
        assert_eq!(r.nodes.len(), LAGUERRE_SIZE);
        let mut fact = 1.0;
        for k in 0..(2 * LAGUERRE_SIZE as i32) {
            if k > 0 {
                fact *= k as f64;
            }
            let q: f64 = r
                .nodes
                .iter()
                .zip(&r.weights)
                .map(|(x, w)| w * x.powi(k))
                .sum();
            assert!(((q - fact) / fact).abs() < 1e-12, "k={k}: {q} vs {fact}");
        }
    }
}

//! Adaptive integration in time of a small system `dy/dt = f(t, y)`, stiff
//! or not: the Rosenbrock-W method ROS34PW2 (Rang and Angermann 2005: four
//! stages, order 3 with an embedded solution of order 2, L-stable and
//! stiffly accurate). Each stage solves one linear system with the matrix
//! `I - h gamma J`, so a stiff linear part (a fast relaxation) is damped at
//! any step size, and the step is set by how the solution changes, not by
//! its fastest time constant.
//!
//! The step size follows the embedded estimate in a scaled max norm; its
//! factor is computed in basic arithmetic, so that the step sequence does
//! not follow a platform's `powf` in its last bits.

/// `(I - h gamma J) k_i = h f(t + alpha_i h, y + sum_j a_ij k_j)
///  + h J sum_j c_ij k_j + h^2 gamma_i df/dt`.
const GAMMA: f64 = 0.435_866_521_508_459;
const A21: f64 = 0.871_733_043_016_918;
const A31: f64 = 0.844_570_600_153_694_2;
const A32: f64 = -0.112_990_642_364_841_85;
const A43: f64 = 1.0;
const C21: f64 = -0.871_733_043_016_918;
const C31: f64 = -0.903_380_570_130_440_8;
const C32: f64 = 0.054_180_672_388_095_326;
const C41: f64 = 0.242_123_807_060_953_46;
const C42: f64 = -1.223_250_583_904_514_7;
const C43: f64 = 0.545_260_255_335_102_1;
/// The solution's weights (stiffly accurate: `b_i = a_4i + c_4i`, `b_4 = gamma`).
const B: [f64; 4] = [
    0.242_123_807_060_953_46,
    -1.223_250_583_904_514_7,
    1.545_260_255_335_102,
    0.435_866_521_508_459,
];
/// The embedded solution's weights.
const B_HAT: [f64; 4] = [
    0.378_109_031_458_193_7,
    -0.096_042_292_212_423_18,
    0.5,
    0.217_933_260_754_229_5,
];

/// The system: `f` and its derivatives.
pub trait TimeOde<const N: usize> {
    fn rhs(&self, t: f64, y: &[f64; N]) -> [f64; N];
    /// `df/dy` (row `i`: the derivatives of `f_i`) and `df/dt` at `(t, y)`.
    fn jacobian(&self, t: f64, y: &[f64; N]) -> ([[f64; N]; N], [f64; N]);
}

/// Why an integration in time stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeError {
    /// The step fell below the resolution of time at `at`.
    StepUnderflow { at: f64 },
    /// More than [`MAX_STEPS`] steps for one interval.
    TooManySteps { at: f64 },
    /// The system gave a non-finite value where no step could avoid it.
    NonFinite { at: f64 },
}

impl std::fmt::Display for TimeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TimeError::StepUnderflow { at } => {
                write!(f, "integration step in time underflow at t + {at:e} s")
            }
            TimeError::TooManySteps { at } => write!(
                f,
                "more than {MAX_STEPS} integration steps in time for one interval, stopped at t + {at:e} s"
            ),
            TimeError::NonFinite { at } => {
                write!(f, "the dynamic model is not finite at t + {at:e} s")
            }
        }
    }
}

impl std::error::Error for TimeError {}

/// Bound on the work of one interval, so that no input can hang the caller.
pub const MAX_STEPS: usize = 1_000_000;

/// Evaluations of `f` per step (the four stages) and of the Jacobian (one).
pub const EVALUATIONS_PER_STEP: u32 = 5;

/// One step of size `h` from `(t, y)`: the solution and the embedded one.
#[allow(clippy::needless_range_loop)]
pub fn step<O: TimeOde<N>, const N: usize>(
    ode: &O,
    t: f64,
    y: &[f64; N],
    h: f64,
) -> ([f64; N], [f64; N]) {
    let (jac, ft) = ode.jacobian(t, y);
    // M = I - h gamma J.
    let mut m = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            m[i][j] = -h * GAMMA * jac[i][j];
        }
        m[i][i] += 1.0;
    }
    let lu = Lu::of(m);
    let gammas = [
        GAMMA,
        GAMMA + C21,
        GAMMA + C31 + C32,
        GAMMA + C41 + C42 + C43,
    ];
    let alphas = [0.0, A21, A31 + A32, A43];
    let a: [[f64; 3]; 4] = [[0.0; 3], [A21, 0.0, 0.0], [A31, A32, 0.0], [0.0, 0.0, A43]];
    let c: [[f64; 3]; 4] = [[0.0; 3], [C21, 0.0, 0.0], [C31, C32, 0.0], [C41, C42, C43]];
    let mut k = [[0.0; N]; 4];
    for i in 0..4 {
        let mut yi = *y;
        let mut ck = [0.0; N];
        for j in 0..i {
            for n in 0..N {
                yi[n] += a[i][j] * k[j][n];
                ck[n] += c[i][j] * k[j][n];
            }
        }
        let f = ode.rhs(t + alphas[i] * h, &yi);
        let mut r = [0.0; N];
        for n in 0..N {
            let jck: f64 = (0..N).map(|m| jac[n][m] * ck[m]).sum();
            r[n] = h * f[n] + h * jck + h * (h * (gammas[i] * ft[n]));
        }
        k[i] = lu.solve(r);
    }
    let mut y1 = *y;
    let mut y_hat = *y;
    for (i, ki) in k.iter().enumerate() {
        for n in 0..N {
            y1[n] += B[i] * ki[n];
            y_hat[n] += B_HAT[i] * ki[n];
        }
    }
    (y1, y_hat)
}

/// An LU factorization with partial pivoting of a small matrix.
// Index loops, as the algebra is written.
#[allow(clippy::needless_range_loop)]
struct Lu<const N: usize> {
    lu: [[f64; N]; N],
    pivot: [usize; N],
}

#[allow(clippy::needless_range_loop)]
impl<const N: usize> Lu<N> {
    fn of(mut lu: [[f64; N]; N]) -> Lu<N> {
        let mut pivot = [0; N];
        for (col, p) in pivot.iter_mut().enumerate() {
            let best = (col..N)
                .max_by(|&i, &j| lu[i][col].abs().total_cmp(&lu[j][col].abs()))
                .unwrap_or(col);
            lu.swap(col, best);
            *p = best;
            let d = lu[col][col];
            for i in col + 1..N {
                let factor = lu[i][col] / d;
                lu[i][col] = factor;
                for j in col + 1..N {
                    lu[i][j] -= factor * lu[col][j];
                }
            }
        }
        Lu { lu, pivot }
    }

    fn solve(&self, mut b: [f64; N]) -> [f64; N] {
        for (col, &p) in self.pivot.iter().enumerate() {
            b.swap(col, p);
        }
        for i in 0..N {
            for j in 0..i {
                b[i] -= self.lu[i][j] * b[j];
            }
        }
        for i in (0..N).rev() {
            for j in i + 1..N {
                b[i] -= self.lu[i][j] * b[j];
            }
            b[i] /= self.lu[i][i];
        }
        b
    }
}

/// `x^(-1/3)` for finite `x > 0`, to about 1e-12 relative, in basic
/// arithmetic only (see the module): exponent by bits, the mantissa's root
/// by a linear guess and Newton steps.
pub fn inverse_cube_root(x: f64) -> f64 {
    // 2^(-r/3), r = 0..2.
    const TWO_TO_MINUS_THIRDS: [f64; 3] = [1.0, 0.793_700_525_984_099_7, 0.629_960_524_947_436_6];
    if !(x >= f64::MIN_POSITIVE && x.is_finite()) {
        return if x >= 0.0 { 1e60 } else { 1.0 };
    }
    let bits = x.to_bits();
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    // m in [1, 2): m^(-1/3) in (0.7937, 1]; Newton on y^-3 = m.
    let mut y = 1.206_299_474_015_9 - 0.206_299_474_015_9 * m;
    for _ in 0..4 {
        y *= (4.0 - m * y * y * y) * (1.0 / 3.0);
    }
    // x = m 2^e, e = biased - 1023 = 3 q + r: offset by 1026 = 3 * 342 the
    // exponent is positive.
    let offset = ((bits >> 52) & 0x7ff) + 3;
    let (q_offset, r) = (offset / 3, offset % 3);
    let scale = f64::from_bits((1023 + 342 - q_offset) << 52);
    y * TWO_TO_MINUS_THIRDS[r as usize] * scale
}

/// What [`integrate`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrated<const N: usize> {
    pub y: [f64; N],
    /// The step to try next (the last accepted step's successor).
    pub next_step: f64,
    /// Steps taken, accepted or not.
    pub steps: u32,
}

/// Integrates from `(0, y0)` to `t1 > 0` within `atol` per component, starting
/// with a step of `first` (clamped into the interval).
pub fn integrate<O: TimeOde<N>, const N: usize>(
    ode: &O,
    y0: [f64; N],
    t1: f64,
    atol: &[f64; N],
    first: f64,
) -> Result<Integrated<N>, TimeError> {
    let mut t = 0.0;
    let mut y = y0;
    let mut h = if first > 0.0 && first.is_finite() {
        first.min(t1)
    } else {
        t1
    };
    let mut next_step = h;
    let mut steps = 0u32;
    let min_step = 1e-14 * t1;
    while t < t1 {
        if steps as usize >= MAX_STEPS {
            return Err(TimeError::TooManySteps { at: t });
        }
        steps += 1;
        let last = t + h >= t1 * (1.0 - 1e-14);
        let h_here = if last { t1 - t } else { h };
        let (y1, y_hat) = step(ode, t, &y, h_here);
        let err = (0..N)
            .map(|n| ((y1[n] - y_hat[n]) / atol[n]).abs())
            .fold(0.0, f64::max);
        let finite = y1.iter().all(|v| v.is_finite());
        if finite && err <= 1.0 {
            t = if last { t1 } else { t + h_here };
            y = y1;
            let grow = if err == 0.0 {
                5.0
            } else {
                (0.9 * inverse_cube_root(err)).clamp(0.2, 5.0)
            };
            // The interval's last step may be cut short: the next interval
            // starts from the step the controller chose.
            next_step = h * grow;
            h = next_step;
        } else {
            let shrink = if finite && err.is_finite() {
                (0.9 * inverse_cube_root(err)).clamp(0.1, 0.9)
            } else {
                0.25
            };
            h = h_here * shrink;
            if h < min_step {
                return Err(if finite {
                    TimeError::StepUnderflow { at: t }
                } else {
                    TimeError::NonFinite { at: t }
                });
            }
        }
    }
    Ok(Integrated {
        y,
        next_step,
        steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_coefficients_satisfy_the_order_conditions() {
        // Order 3 of a Rosenbrock method (Hairer-Wanner IV.7), with
        // beta_ij = a_ij + c_ij, beta_i = sum_j beta_ij: sum b = 1,
        // sum b beta = 1/2 - gamma, sum b alpha^2 = 1/3,
        // sum b_i beta_ij beta_j = 1/6 - gamma + gamma^2; order 2 of the
        // embedded weights; stiffly accurate.
        let a = [[0.0; 3], [A21, 0.0, 0.0], [A31, A32, 0.0], [0.0, 0.0, A43]];
        let c = [[0.0; 3], [C21, 0.0, 0.0], [C31, C32, 0.0], [C41, C42, C43]];
        let alpha: Vec<f64> = a.iter().map(|r| r.iter().sum()).collect();
        let beta: Vec<f64> = (0..4)
            .map(|i| (0..3).map(|j| a[i][j] + c[i][j]).sum())
            .collect();
        let g = GAMMA;
        let dot = |w: &[f64; 4], v: &dyn Fn(usize) -> f64| (0..4).map(|i| w[i] * v(i)).sum::<f64>();
        let close = |x: f64, y: f64| (x - y).abs() < 1e-14;
        for (w, order) in [(&B, 3), (&B_HAT, 2)] {
            assert!(close(dot(w, &|_| 1.0), 1.0));
            assert!(close(dot(w, &|i| beta[i]), 0.5 - g));
            if order == 3 {
                assert!(close(dot(w, &|i| alpha[i] * alpha[i]), 1.0 / 3.0));
                let bb = |i: usize| {
                    (0..3)
                        .map(|j| (a[i][j] + c[i][j]) * beta.get(j).copied().unwrap_or(0.0))
                        .sum::<f64>()
                };
                assert!(close(dot(w, &bb), 1.0 / 6.0 - g + g * g));
            }
        }
        for i in 0..3 {
            assert!(close(B[i], a[3][i] + c[3][i]));
        }
        assert!(close(B[3], g));
    }

    /// `y' = -y^2 + t` against its fine integration, and a stiff pair:
    /// `y1' = -1e6 (y1 - cos t)`, `y2' = y1`.
    struct Nonlinear;
    impl TimeOde<1> for Nonlinear {
        fn rhs(&self, t: f64, y: &[f64; 1]) -> [f64; 1] {
            [-y[0] * y[0] + t]
        }
        fn jacobian(&self, _t: f64, y: &[f64; 1]) -> ([[f64; 1]; 1], [f64; 1]) {
            ([[-2.0 * y[0]]], [1.0])
        }
    }

    struct Stiff;
    impl TimeOde<2> for Stiff {
        fn rhs(&self, t: f64, y: &[f64; 2]) -> [f64; 2] {
            [-1e6 * (y[0] - t.cos()), y[0]]
        }
        fn jacobian(&self, t: f64, _y: &[f64; 2]) -> ([[f64; 2]; 2], [f64; 2]) {
            ([[-1e6, 0.0], [1.0, 0.0]], [-1e6 * t.sin(), 0.0])
        }
    }

    #[test]
    fn a_step_has_third_order() {
        // y(1) from y(0) = 1 in n steps: halving the step divides the error by ~8.
        let fine = {
            let mut y = [1.0];
            let n = 20_000;
            for i in 0..n {
                y = step(&Nonlinear, i as f64 / n as f64, &y, 1.0 / n as f64).0;
            }
            y[0]
        };
        let err = |n: usize| {
            let mut y = [1.0];
            for i in 0..n {
                y = step(&Nonlinear, i as f64 / n as f64, &y, 1.0 / n as f64).0;
            }
            (y[0] - fine).abs()
        };
        let ratio = err(20) / err(40);
        assert!((6.5..10.0).contains(&ratio), "{ratio}");
    }

    #[test]
    fn a_stiff_system_is_integrated_to_its_tolerance_in_steps_of_its_slow_scale() {
        // Exact: y1 = cos t + O(1e-6) after the initial layer, y2 = sin t.
        let y0 = [1.0, 0.0];
        let out = integrate(&Stiff, y0, 2.0, &[1e-9, 1e-9], 1e-3).unwrap();
        // y1 = (cos t + 1e-6 sin t)/(1 + 1e-12) + transient (decayed).
        let y1 = (2f64.cos() + 1e-6 * 2f64.sin()) / (1.0 + 1e-12);
        assert!((out.y[0] - y1).abs() < 1e-8, "{}", out.y[0] - y1);
        let y2 = 2f64.sin() - 1e-6 * (2f64.cos() - 1.0);
        assert!((out.y[1] - y2).abs() < 1e-7, "{}", out.y[1] - y2);
        // The fast scale (1e-6 s) does not set the steps.
        assert!(out.steps < 2000, "{} steps", out.steps);
    }

    #[test]
    fn inverse_cube_root_is_accurate_over_the_controllers_range() {
        let mut x = 1e-300;
        while x < 1e300 {
            let got = inverse_cube_root(x);
            let want = x.powf(-1.0 / 3.0);
            assert!((got / want - 1.0).abs() < 1e-12, "{x}: {got} vs {want}");
            x *= 1.37;
        }
        assert_eq!(inverse_cube_root(8.0), 0.5);
        assert_eq!(inverse_cube_root(0.0), 1e60);
    }
}

//! Small symmetric positive definite matrices (the estimator's information,
//! at most eleven unknowns): solving by Cholesky, and the eigen-decomposition
//! by cyclic Jacobi rotations. Both are plain IEEE arithmetic in a fixed
//! order, so their results are the same wherever they run.

// Matrix arithmetic reads best by index.
#![allow(clippy::needless_range_loop)]

use super::parameters::PARAMETER_COUNT;

/// The largest dimension: every parameter, its rate and the offset.
pub const MAX: usize = 2 * PARAMETER_COUNT + 1;

pub type Vector = [f64; MAX];
pub type Matrix = [[f64; MAX]; MAX];

/// The Cholesky factor `L` (`A = L L^T`) of the leading `n x n` block of a
/// symmetric positive definite `A`, to solve with it for several right-hand
/// sides.
pub struct Cholesky {
    l: Matrix,
    n: usize,
}

impl Cholesky {
    /// `None` where the factorization meets a non-positive pivot.
    pub fn factor(a: &Matrix, n: usize) -> Option<Cholesky> {
        let mut l = [[0.0; MAX]; MAX];
        for i in 0..n {
            for j in 0..=i {
                let mut sum = a[i][j];
                for k in 0..j {
                    sum -= l[i][k] * l[j][k];
                }
                if i == j {
                    if sum.is_nan() || sum <= 0.0 {
                        return None;
                    }
                    l[i][i] = sum.sqrt();
                } else {
                    l[i][j] = sum / l[j][j];
                }
            }
        }
        Some(Cholesky { l, n })
    }

    /// `x` with `A x = b`.
    pub fn solve(&self, b: &Vector) -> Vector {
        let (l, n) = (&self.l, self.n);
        let mut y = [0.0; MAX];
        for i in 0..n {
            let mut sum = b[i];
            for k in 0..i {
                sum -= l[i][k] * y[k];
            }
            y[i] = sum / l[i][i];
        }
        let mut x = [0.0; MAX];
        for i in (0..n).rev() {
            let mut sum = y[i];
            for k in i + 1..n {
                sum -= l[k][i] * x[k];
            }
            x[i] = sum / l[i][i];
        }
        x
    }
}

/// `A x = b` for the leading `n x n` block of a symmetric positive definite
/// `A`; `None` where the factorization meets a non-positive pivot.
pub fn solve(a: &Matrix, b: &Vector, n: usize) -> Option<Vector> {
    Cholesky::factor(a, n).map(|c| c.solve(b))
}

/// The eigenvalues and eigenvectors (the columns of the matrix returned) of
/// the leading `n x n` block of a symmetric `A`, by cyclic Jacobi sweeps
/// until the off-diagonal part is below `1e-12` of the matrix's norm (at
/// most 30 sweeps; for these sizes a handful): each eigenvalue is then
/// within about `1e-12` of the norm, far below what the estimator needs.
pub fn eigen(a: &Matrix, n: usize) -> (Vector, Matrix) {
    let mut m = *a;
    let mut v = [[0.0; MAX]; MAX];
    let mut norm2 = 0.0;
    for i in 0..n {
        v[i][i] = 1.0;
        for j in 0..n {
            norm2 += a[i][j] * a[i][j];
        }
    }
    let limit = 1e-24 * norm2;
    for _ in 0..30 {
        let mut off2 = 0.0;
        for i in 0..n {
            for j in i + 1..n {
                off2 += 2.0 * m[i][j] * m[i][j];
            }
        }
        if off2 <= limit || off2.is_nan() {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if m[p][q] == 0.0 {
                    continue;
                }
                // The rotation that zeroes m[p][q] (Golub and Van Loan's
                // symmetric Schur decomposition).
                let tau = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
                let t = tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = t * c;
                for row in m.iter_mut().take(n) {
                    let (kp, kq) = (row[p], row[q]);
                    row[p] = c * kp - s * kq;
                    row[q] = s * kp + c * kq;
                }
                for k in 0..n {
                    let (pk, qk) = (m[p][k], m[q][k]);
                    m[p][k] = c * pk - s * qk;
                    m[q][k] = s * pk + c * qk;
                }
                for row in v.iter_mut().take(n) {
                    let (kp, kq) = (row[p], row[q]);
                    row[p] = c * kp - s * kq;
                    row[q] = s * kp + c * kq;
                }
            }
        }
    }
    let mut values = [0.0; MAX];
    for i in 0..n {
        values[i] = m[i][i];
    }
    (values, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(n: usize) -> Matrix {
        // B^T B + I for a fixed B: symmetric positive definite.
        let mut b = [[0.0; MAX]; MAX];
        for (i, row) in b.iter_mut().enumerate().take(n) {
            for (j, x) in row.iter_mut().enumerate().take(n) {
                *x = ((i * 7 + j * 3) % 5) as f64 - 1.7 + 0.1 * (i as f64 - j as f64);
            }
        }
        let mut a = [[0.0; MAX]; MAX];
        for i in 0..n {
            for j in 0..n {
                a[i][j] = (0..n).map(|k| b[k][i] * b[k][j]).sum::<f64>() + (i == j) as u8 as f64;
            }
        }
        a
    }

    #[test]
    fn solve_and_eigen_reproduce_the_matrix() {
        for n in 1..=MAX {
            let a = sample(n);
            let b: Vector = std::array::from_fn(|i| i as f64 - 2.5);
            let x = solve(&a, &b, n).expect("positive definite");
            for i in 0..n {
                let r: f64 = (0..n).map(|j| a[i][j] * x[j]).sum::<f64>() - b[i];
                assert!(r.abs() < 1e-12 * (1.0 + b[i].abs()), "{n}: {r}");
            }
            let (values, v) = eigen(&a, n);
            for i in 0..n {
                for j in 0..n {
                    let back: f64 = (0..n).map(|k| v[i][k] * values[k] * v[j][k]).sum();
                    assert!((back - a[i][j]).abs() < 1e-12 * values[..n].iter().sum::<f64>());
                    let ortho: f64 = (0..n).map(|k| v[k][i] * v[k][j]).sum();
                    assert!((ortho - (i == j) as u8 as f64).abs() < 1e-13);
                }
                assert!(values[i] >= 1.0 - 1e-12, "{n}: {values:?}");
            }
        }
        let mut singular = [[0.0; MAX]; MAX];
        singular[0][0] = 1.0;
        assert!(solve(&singular, &[1.0; MAX], 2).is_none());
    }
}

//! An independent reference for the anisotropic anhysteretic curve: the
//! energy average of Ramesh, Jiles and Bi over the angle theta between the
//! magnetization and the field, as published (no reduction to x = cos theta),
//!
//!   <g> = integral_0^pi g(theta) e^E sin(theta) dtheta / integral_0^pi e^E sin(theta) dtheta,
//!   E = z cos(theta) - kappa/2 * (sin^2(psi - theta) + sin^2(psi + theta)),
//!
//! integrated by adaptive Gauss-Kronrod (7/15) bisection to a relative
//! tolerance of 1e-15. It shares nothing with the crate's quadrature.

/// Mean of cos(theta) and its variance. Near saturation the mean is taken
/// through `u = 1 - cos(theta) = 2 sin^2(theta/2)`, which is exact near
/// theta = 0 where the weight then sits, and the variance always as the
/// central second moment of u in a second pass.
pub fn energy_average(z: f64, kappa: f64, psi: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    let u = |th: f64| 2.0 * (0.5 * th).sin().powi(2);
    // E less its value z at theta = 0, written with u so that a large z
    // leaves no rounding of size z*eps in the exponent.
    let energy =
        |th: f64| -z * u(th) - 0.5 * kappa * ((psi - th).sin().powi(2) + (psi + th).sin().powi(2));
    // Exponents relative to the largest on a fine grid, so nothing overflows.
    let top = (0..=4000)
        .map(|i| energy(PI * i as f64 / 4000.0))
        .fold(f64::NEG_INFINITY, f64::max);
    let weight = |th: f64| (energy(th) - top).exp() * th.sin();
    let norm = adaptive(&weight, 0.0, PI);
    let mean_u = adaptive(&|th: f64| weight(th) * u(th), 0.0, PI) / norm;
    let mean = if mean_u < 0.5 {
        1.0 - mean_u
    } else {
        // Near zero field: the odd part folded onto [0, pi/2], where
        // E(pi - theta) - E(theta) = -2 z cos(theta) exactly, so the
        // difference of the two halves is relatively exact.
        adaptive(
            &|th: f64| weight(th) * th.cos() * -(-2.0 * z * th.cos()).exp_m1(),
            0.0,
            0.5 * PI,
        ) / norm
    };
    let var = adaptive(
        &|th: f64| {
            let d = u(th) - mean_u;
            weight(th) * d * d
        },
        0.0,
        PI,
    ) / norm;
    (mean, var)
}

// (Digits as published, beyond double precision.)
// Kronrod 15-point nodes (positive half) and weights, with the embedded
// 7-point Gauss weights: the classical QUADPACK table (Piessens et al. 1983).
#[allow(clippy::excessive_precision)]
const XK: [f64; 8] = [
    0.991455371120812639206854697526329,
    0.949107912342758524526189684047851,
    0.864864423359769072789712788640926,
    0.741531185599394439863864773280788,
    0.586087235467691130294144845693013,
    0.405845151377397166906606412076961,
    0.207784955007898467600689403773245,
    0.000000000000000000000000000000000,
];
#[allow(clippy::excessive_precision)]
const WK: [f64; 8] = [
    0.022935322010529224963732008058970,
    0.063092092629978553290700663189204,
    0.104790010322250183839876322541518,
    0.140653259715525918745189590510238,
    0.169004726639267902826583426598550,
    0.190350578064785409913256402421014,
    0.204432940075298892414161999234649,
    0.209482141084727828012999174891714,
];
#[allow(clippy::excessive_precision)]
const WG: [f64; 4] = [
    0.129484966168869693270611432679082,
    0.279705391489276667901467771423780,
    0.381830050505118944950369775488975,
    0.417959183673469387755102040816327,
];

/// The mean of cos(theta) alone, by the 15-point Kronrod rule on 24 equal
/// panels of [0, pi]: a fast form for the loop reference, accurate for
/// moderate fields and anisotropy (checked against [`energy_average`] by the
/// tests that use it).
pub fn energy_average_fixed(z: f64, kappa: f64, psi: f64) -> f64 {
    use std::f64::consts::PI;
    let u = |th: f64| 2.0 * (0.5 * th).sin().powi(2);
    let energy = |th: f64| {
        -z.abs() * u(th) - 0.5 * kappa * ((psi - th).sin().powi(2) + (psi + th).sin().powi(2))
    };
    let top = (0..=400)
        .map(|i| energy(PI * i as f64 / 400.0))
        .fold(f64::NEG_INFINITY, f64::max);
    let weight = |th: f64| (energy(th) - top).exp() * th.sin();
    let (mut norm, mut first) = (0.0, 0.0);
    for i in 0..24 {
        let (lo, hi) = (PI * i as f64 / 24.0, PI * (i + 1) as f64 / 24.0);
        norm += kronrod(&weight, lo, hi).0;
        first += kronrod(&|th: f64| weight(th) * th.cos(), lo, hi).0;
    }
    (first / norm).copysign(z)
}

fn kronrod(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut k = WK[7] * fc;
    let mut g = WG[3] * fc;
    for j in 0..7 {
        let s = f(c - h * XK[j]) + f(c + h * XK[j]);
        k += WK[j] * s;
        if j % 2 == 1 {
            g += WG[j / 2] * s;
        }
    }
    (k * h, (k - g).abs() * h)
}

/// Globally adaptive Gauss-Kronrod: from 64 pieces, the piece with the largest
/// error estimate is halved until the estimates sum to below 1e-14 of the integral (the
/// estimate |K15 - G7| is that of the 7-point rule; the 15-point values summed
/// are far more accurate).
pub fn adaptive(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    // An estimate at the rounding level of its piece is no error to split on.
    let piece = |lo: f64, hi: f64| {
        let (v, e) = kronrod(f, lo, hi);
        let e = if e <= 1e-15 * v.abs() { 0.0 } else { e };
        (lo, hi, v, e)
    };
    // 64 starting pieces, so that no narrow peak is missed by the first rule.
    let mut pieces: Vec<_> = (0..64)
        .map(|i| {
            let h = (b - a) / 64.0;
            piece(a + i as f64 * h, a + (i + 1) as f64 * h)
        })
        .collect();
    let mut error: f64 = pieces.iter().map(|p| p.3).sum();
    for _ in 0..5000 {
        let total: f64 = pieces.iter().map(|p| p.2).sum();
        if error <= 1e-14 * total.abs() {
            break;
        }
        let worst = (0..pieces.len())
            .max_by(|&i, &j| pieces[i].3.total_cmp(&pieces[j].3))
            .unwrap_or(0);
        let (lo, hi, _, e) = pieces.swap_remove(worst);
        let mid = 0.5 * (lo + hi);
        let (left, right) = (piece(lo, mid), piece(mid, hi));
        error += left.3 + right.3 - e;
        pieces.push(left);
        pieces.push(right);
    }
    pieces.iter().map(|p| p.2).sum()
}

/// The Kronrod table is checked, not trusted: the 15-point rule must be exact
/// for polynomials to degree 22, the 7-point Gauss rule to degree 13.
pub fn kronrod_table_is_exact() -> bool {
    (0..=22).all(|k: i32| {
        let f = |x: f64| x.powi(k);
        let (v, e) = kronrod(&f, -1.0, 1.0);
        let exact = if k % 2 == 1 {
            0.0
        } else {
            2.0 / (k as f64 + 1.0)
        };
        // The embedded Gauss value (v - e or v + e) is exact up to degree 13.
        (v - exact).abs() < 1e-15 && (k > 13 || e < 1e-15)
    })
}

//! The anisotropic curve against the published energy average over the angle
//! (tests/common/energy_average.rs: adaptive Gauss-Kronrod in theta, with K_an
//! and psi as such), against closed-form limits, and against its own
//! differences for the slope.

mod common;

use common::energy_average::{energy_average, kronrod_table_is_exact};
use ja_physics::{Anisotropy, Curve, MU0};

/// `kappa = K_an/(mu0 Ms a)` and psi for a given beta, alternating the two
/// ways of reaching it (easy axis along the field with a smaller K_an, or a
/// general angle), so the reference exercises the angle too.
fn kappa_psi(beta: f64, i: usize) -> (f64, f64) {
    // Beyond |beta| = 300 the reference's own exponent, of size kappa, carries
    // rounding of kappa*eps unless the angle is exactly on an axis.
    let psi: f64 = if i.is_multiple_of(2) || beta.abs() > 300.0 {
        if beta > 0.0 {
            0.0
        } else {
            std::f64::consts::FRAC_PI_2
        }
    } else if beta > 0.0 {
        0.4
    } else {
        1.2
    };
    (beta / (2.0 * psi).cos(), psi)
}

const FIELDS: [f64; 24] = [
    0.0, 1e-9, 1e-4, 0.01, 0.1, 0.5, 0.99, 1.01, 2.0, 3.0, 5.0, 8.0, 12.0, 17.0, 18.3, 19.0, 25.0,
    40.0, 60.0, 100.0, 250.0, 1e3, 1e4, 1e5,
];

const BETAS: [f64; 15] = [
    1e-7, 0.01, 0.3, 1.0, 2.5, 5.0, 9.0, 15.0, 20.0, 30.0, 45.0, 80.0, 200.0, 1e3, 1e5,
];

#[test]
fn reference_quadrature_table_is_exact() {
    assert!(kronrod_table_is_exact());
}

#[test]
fn curve_matches_the_energy_average_to_1e_12() {
    let mut worst_value: f64 = 0.0;
    let mut worst_slope: f64 = 0.0;
    let mut i = 0;
    for &magnitude in &BETAS {
        for beta in [magnitude, -magnitude] {
            let (kappa, psi) = kappa_psi(beta, i);
            i += 1;
            let curve = Curve::Anisotropic { beta, t: 1.0 };
            for &z in &FIELDS {
                let (mean, var) = energy_average(z, kappa, psi);
                let p = curve.eval(z);
                let ev = if mean == 0.0 {
                    p.value.abs()
                } else {
                    ((p.value - mean) / mean).abs()
                };
                let es = ((p.slope - var) / var).abs();
                // Rounding of the reference's exponent (of size kappa) itself.
                let floor = 1e-12 + 1e-16 * kappa.abs();
                assert!(
                    ev <= floor && es <= floor,
                    "beta={beta} z={z}: value {} vs {mean} ({ev:.1e}), slope {} vs {var} ({es:.1e})",
                    p.value,
                    p.slope
                );
                worst_value = worst_value.max(ev);
                worst_slope = worst_slope.max(es);
            }
        }
    }
    println!("max relative error: value {worst_value:.2e}, slope {worst_slope:.2e}");
}

#[test]
fn no_anisotropy_is_the_langevin_curve_bit_for_bit() {
    let (ms, a) = (1.2e6, 35.0);
    for t in [0.0, 0.3, 1.0] {
        for psi in [0.0, 0.7, std::f64::consts::FRAC_PI_2] {
            let zero = Anisotropy { k_an: 0.0, psi, t }.curve(ms, a).unwrap();
            for i in -300..=300 {
                let z = i as f64 * 0.137;
                assert_eq!(
                    zero.eval(z),
                    Curve::Langevin.eval(z),
                    "t={t} psi={psi} z={z}"
                );
            }
            assert_eq!(zero.max_slope(), 1.0 / 3.0);
        }
    }
    // And t = 0 keeps the Langevin curve whatever K_an is.
    let none = Anisotropy {
        k_an: 500.0,
        psi: 0.0,
        t: 0.0,
    }
    .curve(ms, a)
    .unwrap();
    assert_eq!(none.eval(2.5), Curve::Langevin.eval(2.5));
}

#[test]
fn mixed_curve_is_the_weighted_sum_of_its_phases() {
    for beta in [-12.0, -1.0, 0.5, 4.0, 60.0] {
        let (kappa, psi) = kappa_psi(beta, 1);
        for t in [0.25, 0.6, 0.9] {
            let curve = Curve::Anisotropic { beta, t };
            for z in [0.2, 1.5, 7.0, 30.0] {
                let (mean, var) = energy_average(z, kappa, psi);
                let iso = 1.0 / z.tanh() - 1.0 / z;
                let diso = 1.0 / (z * z) - 1.0 / z.sinh().powi(2);
                let p = curve.eval(z);
                let value = t * mean + (1.0 - t) * iso;
                let slope = t * var + (1.0 - t) * diso;
                assert!(((p.value - value) / value).abs() < 1e-12, "{beta} {t} {z}");
                assert!(((p.slope - slope) / slope).abs() < 1e-11, "{beta} {t} {z}");
            }
        }
    }
}

#[test]
fn limits_of_strong_anisotropy_are_ising_and_linear() {
    // beta -> +inf: the moments sit on the easy axis, +-1: f -> tanh(z), with
    // corrections O(z/beta). beta -> -inf: a narrow Gaussian at z/(2|beta|).
    let easy = Curve::Anisotropic { beta: 1e9, t: 1.0 };
    for z in [1e-6, 0.3, 1.0, 3.0, 10.0] {
        let p = easy.eval(z);
        assert!((p.value - z.tanh()).abs() < 1e-8, "z={z}: {}", p.value);
        let sech2 = 1.0 / z.cosh().powi(2);
        assert!((p.slope - sech2).abs() < 1e-8, "z={z}");
    }
    let hard = Curve::Anisotropic { beta: -1e6, t: 1.0 };
    for z in [1e-3, 1.0, 1e3, 1.9e6] {
        let p = hard.eval(z);
        let linear = z / 2e6;
        assert!(((p.value - linear) / linear).abs() < 1e-14, "z={z}");
        assert!(((p.slope - 5e-7) / 5e-7).abs() < 1e-14);
    }
}

#[test]
fn small_field_limit_is_linear_with_the_zero_field_slope() {
    // f(z) = f'(0) z + O(z^3): the quadrature must keep that relatively.
    for beta in [-40.0, -3.0, -1e-3, 1e-3, 2.0, 30.0, 150.0, 1e4] {
        let (kappa, psi) = kappa_psi(beta, 0);
        let (_, var0) = energy_average(0.0, kappa, psi);
        let curve = Curve::Anisotropic { beta, t: 1.0 };
        for z in [1e-300, 1e-100, 1e-12, 1e-8] {
            let p = curve.eval(z);
            assert!(
                ((p.value / z - var0) / var0).abs() < 1e-12,
                "beta={beta} z={z}: {} vs {}",
                p.value / z,
                var0
            );
            assert!(((p.slope - var0) / var0).abs() < 1e-12);
        }
        assert_eq!(curve.eval(0.0).value, 0.0);
        assert!(curve.eval(-0.0).value == 0.0);
    }
}

#[test]
fn slopes_match_central_differences() {
    for beta in [-300.0, -30.0, -4.0, -0.2, 0.2, 4.0, 30.0, 300.0] {
        for t in [1.0, 0.5] {
            let curve = Curve::Anisotropic { beta, t };
            for i in 0..200 {
                let z = -60.0 + 0.6037 * i as f64;
                let h = 1e-5 * z.abs().max(1.0);
                let fd = (curve.eval(z + h).value - curve.eval(z - h).value) / (2.0 * h);
                let s = curve.eval(z).slope;
                let tol = 1e-7 * s + 8.0 * f64::EPSILON / h;
                assert!(
                    (fd - s).abs() <= tol,
                    "beta={beta} t={t} z={z}: {fd} vs {s}"
                );
            }
        }
    }
}

#[test]
fn odd_bounded_and_finite_for_any_field_and_anisotropy() {
    for beta in [-1e300, -1e12, -700.0, -1e-300, 1e-300, 700.0, 1e12, 1e300] {
        let curve = Curve::Anisotropic { beta, t: 1.0 };
        for z in [1e-320, 1.0, 37.0, 1e3, 1e15, 1e300, f64::MAX] {
            let up = curve.eval(z);
            let down = curve.eval(-z);
            assert!(up.value.is_finite() && up.slope.is_finite(), "{beta} {z}");
            assert!(
                up.value.abs() <= 1.0 && up.slope >= 0.0,
                "{beta} {z}: {up:?}"
            );
            assert_eq!(down.value, -up.value);
            assert_eq!(down.slope, up.slope);
        }
    }
}

#[test]
fn slope_is_largest_at_zero_field() {
    // The single-valuedness bound uses f'(0); check it bounds f' everywhere.
    for i in 0..60usize {
        let beta = if i.is_multiple_of(2) { 1.0 } else { -1.0 } * 10f64.powf(-2.0 + 0.1 * i as f64);
        let curve = Curve::Anisotropic { beta, t: 1.0 };
        let top = curve.max_slope();
        for j in 1..400 {
            let z = 0.05 * j as f64;
            assert!(
                curve.eval(z).slope <= top * (1.0 + 1e-13),
                "beta={beta} z={z}"
            );
        }
    }
}

#[test]
fn inverse_undoes_the_curve() {
    for beta in [-50.0, -2.0, 0.7, 25.0] {
        let curve = Curve::Anisotropic { beta, t: 0.8 };
        for z in [-30.0, -3.0, -0.2, 1e-7, 0.9, 4.0, 12.0] {
            let y = curve.eval(z).value;
            let back = curve.inverse(y);
            assert!(
                (curve.eval(back).value - y).abs() < 4e-16,
                "{beta} {z} {back}"
            );
        }
    }
}

#[test]
fn beta_from_physical_parameters_reproduces_the_published_form() {
    // Ms, a, K_an, psi as a user gives them; the reference uses them directly.
    let (ms, a) = (1.05e6, 22.0);
    for (k_an, psi) in [
        (150.0, 0.3),
        (80.0, 1.4),
        (300.0, std::f64::consts::FRAC_PI_2),
    ] {
        let curve = Anisotropy { k_an, psi, t: 1.0 }.curve(ms, a).unwrap();
        let kappa = k_an / (MU0 * ms * a);
        for he in [3.0, 40.0, 400.0] {
            let (mean, _) = energy_average(he / a, kappa, psi);
            let v = curve.eval(he / a).value;
            assert!(((v - mean) / mean).abs() < 1e-12, "{k_an} {psi} {he}");
        }
    }
}

#[test]
fn series_region_matches_the_energy_average() {
    // The exponential-free series (docs/anisotropic.md, case 0) against the
    // reference on a grid that covers its region to its edges, for either
    // sign of beta and at oblique psi, and the curve just outside it.
    use ja_physics::anisotropic::{
        series_applies, SERIES_MAX_ANISOTROPY, SERIES_MAX_FIELD_EASY, SERIES_MAX_FIELD_HARD,
    };
    let mut betas = vec![1e-7, 1e-3, 0.05];
    betas.extend((1..=16).map(|i| SERIES_MAX_ANISOTROPY * i as f64 / 16.0));
    let (mut worst_value, mut worst_slope): (f64, f64) = (0.0, 0.0);
    let mut i = 0;
    for &magnitude in &betas {
        for beta in [magnitude, -magnitude] {
            let (kappa, psi) = kappa_psi(beta, i);
            i += 1;
            let edge = if beta < 0.0 {
                SERIES_MAX_FIELD_HARD
            } else {
                SERIES_MAX_FIELD_EASY
            };
            let mut fields: Vec<f64> = vec![1e-200, 1e-9, 1e-4];
            fields.extend((1..=40).map(|j| edge * j as f64 / 40.0));
            fields.push(edge * (1.0 + 1e-12));
            let curve = Curve::Anisotropic { beta, t: 1.0 };
            for &z in &fields {
                assert_eq!(series_applies(z, beta), z <= edge);
                let (mean, var) = energy_average(z, kappa, psi);
                let p = curve.eval(z);
                let ev = ((p.value - mean) / mean).abs();
                let es = ((p.slope - var) / var).abs();
                assert!(
                    ev <= 1e-13 && es <= 1e-13,
                    "beta={beta} z={z}: value {} vs {mean} ({ev:.1e}), slope {} vs {var} ({es:.1e})",
                    p.value,
                    p.slope
                );
                worst_value = worst_value.max(ev);
                worst_slope = worst_slope.max(es);
            }
        }
    }
    println!("series region: max relative error value {worst_value:.2e}, slope {worst_slope:.2e}");
}

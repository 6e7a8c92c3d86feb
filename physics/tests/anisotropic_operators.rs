//! The forward and inverse operators with the anisotropic curve, against the
//! uncondensed model driven by the published energy average over the angle
//! (K_an and psi as such), and the round trip.

mod common;

use common::energy_average::{energy_average, energy_average_fixed};
use common::piecewise;
use common::uncondensed::{RefCurve, RefParams, Reference};
use ja_physics::{
    Anisotropy, Curve, Forward, Inverse, Model, RawParams, DEFAULT_FIELD_LIMIT, DEFAULT_TOLERANCE,
    MU0,
};

/// A soft material (amorphous-like scale): Ms 1e6 A/m, a 50 A/m.
fn soft(curve: Curve) -> RawParams {
    let (ms, a) = (1.0e6, 50.0);
    let probe = RawParams {
        ms,
        a,
        alpha: 0.0,
        k: 40.0,
        c: 0.3,
    };
    RawParams {
        alpha: 0.5 * a / (ms * curve.max_slope()),
        ..probe
    }
}

/// Anisotropies with |beta| = 5 on the soft material, on and off the axes.
fn anisotropies() -> Vec<(&'static str, Anisotropy)> {
    let scale = MU0 * 1.0e6 * 50.0;
    vec![
        (
            "easy axis",
            Anisotropy {
                k_an: 5.0 * scale,
                psi: 0.0,
                t: 1.0,
            },
        ),
        (
            "hard axis",
            Anisotropy {
                k_an: 5.0 * scale,
                psi: std::f64::consts::FRAC_PI_2,
                t: 1.0,
            },
        ),
        (
            "oblique, mixed",
            Anisotropy {
                k_an: 5.0 * scale / (0.6f64).cos(),
                psi: 0.3,
                t: 0.6,
            },
        ),
    ]
}

fn reference(raw: RawParams, an: &Anisotropy, dh: f64) -> Reference {
    let curve = RefCurve::Anisotropic {
        kappa: an.k_an / (MU0 * raw.ms * raw.a),
        psi: an.psi,
        t: an.t,
    };
    Reference::new(RefParams::of(raw, curve), dh)
}

#[test]
fn fixed_reference_rule_agrees_with_the_adaptive_one() {
    for (kappa, psi) in [(5.0, 0.0), (5.0, std::f64::consts::FRAC_PI_2), (6.06, 0.3)] {
        for z in [1e-3, 0.7, 3.0, 9.0, 16.0] {
            let (mean, _) = energy_average(z, kappa, psi);
            let fixed = energy_average_fixed(z, kappa, psi);
            // Relative, but absolute near zero field (the loop reference needs
            // M to ~1e-12 Ms, not the small-field mean relatively).
            assert!(
                (fixed - mean).abs() < 1e-13 * mean.abs() + 1e-15,
                "{kappa} {psi} {z}: {fixed} vs {mean}"
            );
        }
    }
}

#[test]
fn forward_agrees_with_the_uncondensed_energy_average_model() {
    // Major loop to 8a, a minor loop, and back.
    let tips = [0.0, 400.0, -400.0, 150.0, -60.0, 400.0];
    for (name, an) in anisotropies() {
        let probe = soft(Curve::Langevin);
        let curve = an.curve(probe.ms, probe.a).expect("valid anisotropy");
        let raw = soft(curve);
        let mut fwd = Forward::new(Model::new(raw, curve).expect("valid"), 1e-12);
        let mut r = reference(raw, &an, 0.25);
        let err = piecewise(&tips, 25)
            .iter()
            .map(|&h| (fwd.step(h).expect("finite") - r.go(h)).abs() / raw.ms)
            .fold(0.0, f64::max);
        println!("{name}: max |M - M_ref| = {err:.2e} Ms");
        assert!(err <= 1e-7, "{name}: {err:e}");
    }
}

#[test]
fn default_tolerance_agrees_with_the_reference_to_1e7_ms() {
    let tips = [0.0, 400.0, -400.0, 400.0];
    for (name, an) in anisotropies() {
        let probe = soft(Curve::Langevin);
        let curve = an.curve(probe.ms, probe.a).expect("valid anisotropy");
        let raw = soft(curve);
        let mut fwd = Forward::new(Model::new(raw, curve).expect("valid"), DEFAULT_TOLERANCE);
        let mut r = reference(raw, &an, 0.25);
        let err = piecewise(&tips, 100)
            .iter()
            .map(|&h| (fwd.step(h).expect("finite") - r.go(h)).abs() / raw.ms)
            .fold(0.0, f64::max);
        println!("{name}: default tolerance {err:.2e} Ms");
        assert!(err <= 1e-7, "{name}: {err:e}");
    }
}

#[test]
fn inverse_round_trip_and_reference() {
    for (name, an) in anisotropies() {
        let probe = soft(Curve::Langevin);
        let curve = an.curve(probe.ms, probe.a).expect("valid anisotropy");
        let raw = soft(curve);
        let model = Model::new(raw, curve).expect("valid");
        let u = 0.8 * raw.ms;
        let tips = [0.0, u, -u, u, 0.2 * u, 0.6 * u, -0.5 * u, 0.3 * u, -u, u];
        for per_leg in [4usize, 100] {
            let mut inv = Inverse::new(model, DEFAULT_TOLERANCE, DEFAULT_FIELD_LIMIT).expect("ok");
            let mut fwd = Forward::new(model, DEFAULT_TOLERANCE);
            let err = piecewise(&tips, per_leg)
                .iter()
                .map(|&x| {
                    let v = inv.step(x).expect("finite");
                    assert!(!inv.saturated());
                    (fwd.step(v).expect("finite") - x).abs() / raw.ms
                })
                .fold(0.0, f64::max);
            println!("{name} {per_leg}/leg: round trip {err:.2e} Ms");
            assert!(err <= 1e-7, "{name} {per_leg}: {err:e}");
        }
        // The compensator's field drives the independent model to u_d.
        let mut inv = Inverse::new(model, 1e-12, DEFAULT_FIELD_LIMIT).expect("ok");
        let mut r = reference(raw, &an, 0.25);
        let err = piecewise(&tips[..4], 10)
            .iter()
            .map(|&x| (r.go(inv.step(x).expect("finite")) - x).abs() / raw.ms)
            .fold(0.0, f64::max);
        println!("{name}: reference(inverse(u)) - u: {err:.2e} Ms");
        assert!(err <= 1e-7, "{name}: {err:e}");
    }
}

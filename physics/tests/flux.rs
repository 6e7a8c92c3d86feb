//! The flux-driven operator (B -> H): against the uncondensed model driven
//! by the field it finds, against its forward twin (B = mu0 (H + M(H)) from
//! the actuator model), and independent of the sampling.

mod common;

use common::piecewise;
use common::uncondensed::{RefCurve, RefParams, Reference};
use ja_physics::{Curve, FluxDriven, Forward, Model, RawParams, DEFAULT_TOLERANCE, MU0, PAPER};

/// A field limit no flux density of these paths comes near.
const NO_LIMIT: f64 = 1e12;

/// `B/mu0` along a major loop with nested minor loops, reaching `amp` (A/m,
/// in `H + M`) at its tips.
fn flux_path(amp: f64, per_leg: usize) -> Vec<f64> {
    let tips = [
        0.0,
        amp,
        -amp,
        0.6 * amp,
        -0.2 * amp,
        0.8 * amp,
        -0.9 * amp,
        0.3 * amp,
        amp,
    ];
    piecewise(&tips, per_leg)
}

fn ref_curve(curve: Curve) -> RefCurve {
    match curve {
        Curve::Ising => RefCurve::Ising,
        Curve::Langevin => RefCurve::Langevin,
        Curve::Anisotropic { beta, t } => RefCurve::Anisotropic {
            kappa: beta,
            psi: 0.0,
            t,
        },
    }
}

/// The paper's material and a soft ferrite (a and k of tens of A/m, where H
/// is a small part of B/mu0), each with the amplitude of its loops in H + M.
fn materials() -> Vec<(&'static str, RawParams, Curve, f64, f64)> {
    let ferrite = RawParams {
        ms: 2.576034e5,
        a: 60.13756,
        alpha: 1.780021e-4,
        k: 24.10255,
        c: 0.8306948,
    };
    vec![
        ("paper, Ising", PAPER, Curve::Ising, 1.1 * PAPER.ms, 2.0),
        (
            "paper, Langevin",
            PAPER,
            Curve::Langevin,
            1.1 * PAPER.ms,
            2.0,
        ),
        (
            "paper, anisotropic",
            PAPER,
            Curve::Anisotropic { beta: 3.0, t: 1.0 },
            1.1 * PAPER.ms,
            2.0,
        ),
        (
            "ferrite, Ising",
            ferrite,
            Curve::Ising,
            0.95 * ferrite.ms,
            4e-3,
        ),
    ]
}

#[test]
fn the_field_found_gives_the_flux_on_the_uncondensed_model() {
    // H from the operator at a tight tolerance, fed to the independent model:
    // H + M there is the demanded B/mu0.
    // (The anisotropic curve's reference, a quadrature per evaluation, is
    // too slow for this path; its forward twin below checks it.)
    for (name, raw, curve, amp, dh) in materials()
        .into_iter()
        .filter(|m| !matches!(m.2, Curve::Anisotropic { .. }))
    {
        let model = Model::new(raw, curve).unwrap();
        let mut flux = FluxDriven::new(model, 1e-12, NO_LIMIT).unwrap();
        let mut r = Reference::new(RefParams::of(raw, ref_curve(curve)), dh);
        let mut worst: f64 = 0.0;
        for b in flux_path(amp, 40) {
            let h = flux.step(b).unwrap();
            assert!(!flux.saturated(), "{name}");
            worst = worst.max((h + r.go(h) - b).abs() / raw.ms);
        }
        println!("{name}: H + M_ref(H) - B/mu0 within {worst:.2e} Ms");
        assert!(worst <= 1e-8, "{name}: {worst:e}");
    }
}

#[test]
fn the_forward_twin_reproduces_the_flux_at_the_default_tolerance() {
    // B = mu0 (H + M(H)) with M from the actuator model of the same
    // tolerance: the two integrate the same field path on the same steps.
    for (name, raw, curve, amp, _) in materials() {
        let model = Model::new(raw, curve).unwrap();
        for per_leg in [4usize, 250] {
            let mut flux = FluxDriven::new(model, DEFAULT_TOLERANCE, NO_LIMIT).unwrap();
            let mut fwd = Forward::new(model, DEFAULT_TOLERANCE);
            let mut worst: f64 = 0.0;
            for b in flux_path(amp, per_leg) {
                let h = flux.step(b).unwrap();
                let m = fwd.step(h).unwrap();
                worst = worst.max((h + m - b).abs() / raw.ms);
                assert_eq!(flux.flux(), b, "{name}");
                assert_eq!(flux.magnetization(), b - h, "{name}");
            }
            println!("{name}, {per_leg}/leg: B/mu0 - (H + M(H)) within {worst:.2e} Ms");
            assert!(worst <= 1e-7, "{name} {per_leg}: {worst:e}");
        }
    }
}

#[test]
fn the_field_depends_on_the_flux_path_not_on_its_sampling() {
    // The same path in 4, 64 and 1000 samples per leg: the fields at the
    // tips agree to the level's resolution (the steps depend only on the
    // reversal points).
    for (name, raw, curve, amp, _) in materials() {
        let model = Model::new(raw, curve).unwrap();
        let tips_of = |per_leg: usize| -> Vec<f64> {
            let mut flux = FluxDriven::new(model, DEFAULT_TOLERANCE, NO_LIMIT).unwrap();
            flux_path(amp, per_leg)
                .iter()
                .enumerate()
                .filter_map(|(i, &b)| {
                    let h = flux.step(b).unwrap();
                    ((i + 1) % per_leg == 0).then_some(h)
                })
                .collect()
        };
        let coarse = tips_of(4);
        for per_leg in [64, 1000] {
            for (a, b) in coarse.iter().zip(tips_of(per_leg)) {
                let scale = a.abs().max(raw.a);
                assert!(
                    (a - b).abs() <= 1e-9 * scale,
                    "{name} {per_leg}: {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn a_flux_far_beyond_saturation_is_reached_and_left() {
    // 10 T on the paper's material (mu0 Ms = 0.96 T): H = B/mu0 - M with M
    // at Ms to the tolerance; and back to 0.
    let model = Model::new(PAPER, Curve::Ising).unwrap();
    let mut flux = FluxDriven::new(model, DEFAULT_TOLERANCE, NO_LIMIT).unwrap();
    let b = 10.0 / MU0;
    let h = flux.step(b).unwrap();
    assert!((b - h - PAPER.ms).abs() <= 1e-6 * PAPER.ms, "{}", b - h);
    let h0 = flux.step(0.0).unwrap();
    assert!(h0 < 0.0, "the remanence needs a negative field: {h0}");
    let mut fwd = Forward::new(model, DEFAULT_TOLERANCE);
    fwd.step(h).unwrap();
    let m0 = fwd.step(h0).unwrap();
    assert!((h0 + m0).abs() <= 1e-7 * PAPER.ms, "{}", h0 + m0);
}

//! The operators against independent references: the uncondensed model,
//! resampled paths, and the forward operator run on the inverse's output.

mod common;

use common::uncondensed::{RefCurve, RefParams, Reference};
use common::{piecewise, MAJOR_AND_MINOR};
use ja_physics::{
    Curve, Forward, Inverse, Model, RawParams, DEFAULT_FIELD_LIMIT, DEFAULT_TOLERANCE, PAPER,
};

const CURVES: [Curve; 2] = [Curve::Ising, Curve::Langevin];

fn model(curve: Curve) -> Model {
    Model::new(PAPER, curve).unwrap()
}

fn reference(raw: RawParams, curve: Curve, dh: f64) -> Reference {
    let curve = match curve {
        Curve::Ising => RefCurve::Ising,
        Curve::Langevin => RefCurve::Langevin,
        // beta = kappa*cos(2 psi): on the easy axis kappa = beta.
        Curve::Anisotropic { beta, t } => RefCurve::Anisotropic {
            kappa: beta,
            psi: 0.0,
            t,
        },
    };
    Reference::new(RefParams::of(raw, curve), dh)
}

/// Largest |operator - reference| over a path, in units of Ms.
fn max_forward_error(raw: RawParams, curve: Curve, tol: f64, path: &[f64]) -> f64 {
    let mut fwd = Forward::new(Model::new(raw, curve).unwrap(), tol);
    let mut r = reference(raw, curve, 2.0);
    path.iter()
        .map(|&h| (fwd.step(h).unwrap() - r.go(h)).abs() / raw.ms)
        .fold(0.0, f64::max)
}

#[test]
fn forward_agrees_with_uncondensed_model_on_major_and_minor_loops() {
    let path = piecewise(&MAJOR_AND_MINOR, 40);
    for curve in CURVES {
        let err = max_forward_error(PAPER, curve, 1e-12, &path);
        println!("{curve:?}: max |M - M_ref| = {err:.2e} Ms");
        assert!(err <= 1e-8, "{curve:?}: {err:e}");
    }
}

#[test]
fn default_tolerance_is_within_1e7_ms_on_the_papers_loops() {
    let path = piecewise(&MAJOR_AND_MINOR, 250);
    for curve in CURVES {
        let err = max_forward_error(PAPER, curve, DEFAULT_TOLERANCE, &path);
        println!("{curve:?}: default tolerance error {err:.2e} Ms");
        assert!(err <= 1e-7, "{curve:?}: {err:e}");
    }
}

#[test]
fn forward_agrees_with_reference_for_other_parameters() {
    // A soft, strongly coupled material and one without reversible part.
    let soft = RawParams {
        ms: 1.6e6,
        a: 60.0,
        alpha: 3.0e-5,
        k: 40.0,
        c: 0.3,
    };
    let stiff = RawParams { c: 0.0, ..PAPER };
    for (raw, tips) in [
        (soft, vec![0.0, 200.0, -200.0, 120.0, -50.0, 200.0]),
        (stiff, vec![0.0, 3e5, -3e5, 1e5, -1e5, 3e5]),
    ] {
        for curve in CURVES {
            let path = piecewise(&tips, 30);
            let mut fwd = Forward::new(Model::new(raw, curve).unwrap(), 1e-12);
            let mut r = reference(raw, curve, (tips[1] - tips[0]) / 2e4);
            let err = path
                .iter()
                .map(|&h| (fwd.step(h).unwrap() - r.go(h)).abs() / raw.ms)
                .fold(0.0, f64::max);
            println!("{raw:?} {curve:?}: {err:.2e} Ms");
            assert!(err <= 1e-8, "{raw:?} {curve:?}: {err:e}");
        }
    }
}

#[test]
fn a_strong_reversible_part_is_integrated_to_the_tolerance_inside_steps() {
    // c = 0.95: the reversible part dominates and the curve bends within a
    // step, where the interpolant is read at 400 samples per leg. The
    // interpolant's leading error term is symmetric about a step's middle,
    // which a check of its slope there sees only through h dF/dM (that check
    // let the Langevin curve reach 1.26x the tolerance here); a check of its
    // value against the scheme's own midpoint sees it.
    let raw = RawParams { c: 0.95, ..PAPER };
    let path = piecewise(&MAJOR_AND_MINOR, 400);
    for curve in CURVES {
        for tol in [1e-8, 1e-10] {
            let err = max_forward_error(raw, curve, tol, &path);
            println!(
                "c = 0.95, {curve:?}: {:.2} x the tolerance {tol:e}",
                err / tol
            );
            assert!(err <= tol, "{curve:?} at {tol:e}: {err:e}");
        }
    }
}

#[test]
fn rate_independence_across_sampling_densities() {
    // One period of a +-3e5 triangle, then a minor loop; tips on every grid.
    let tips: [f64; 6] = [0.0, 3e5, -3e5, 3e5, -1.5e5, 1.5e5];
    for curve in CURVES {
        let runs: Vec<(usize, Vec<f64>)> = [16usize, 64, 1024, 65536]
            .iter()
            .map(|&n| {
                // n samples per period = n/4 per quarter-period leg of 3e5 A/m.
                let per = n / 4;
                let mut fwd = Forward::new(model(curve), DEFAULT_TOLERANCE);
                let mut out = Vec::new();
                for w in tips.windows(2) {
                    let legs = ((w[1] - w[0]).abs() / 3e5 * per as f64).round() as usize;
                    for i in 1..=legs {
                        out.push(
                            fwd.step(w[0] + (w[1] - w[0]) * i as f64 / legs as f64)
                                .unwrap(),
                        );
                    }
                }
                (per, out)
            })
            .collect();
        let (coarse_per, coarse) = &runs[0];
        for (per, fine) in &runs[1..] {
            let ratio = per / coarse_per;
            let err = coarse
                .iter()
                .enumerate()
                .map(|(i, m)| (m - fine[(i + 1) * ratio - 1]).abs())
                .fold(0.0, f64::max)
                / PAPER.ms;
            println!("{curve:?}: {per} vs {coarse_per} per leg: {err:.2e} Ms");
            assert!(err <= 1e-7, "{curve:?} {per}: {err:e}");
        }
    }
}

#[test]
fn rate_independence_on_an_irregular_path() {
    // A polyline through a phase-shifted sine sampled at 16 per period (tips
    // at irregular fields), then the same polyline refined 4, 64 and 4096 times.
    let coarse_tips: Vec<f64> = (0..=32)
        .map(|i| 3e5 * (2.0 * std::f64::consts::PI * i as f64 / 16.0 + 0.3).sin())
        .collect();
    let tips: Vec<f64> = std::iter::once(0.0).chain(coarse_tips).collect();
    for curve in CURVES {
        let run = |refine: usize| {
            let mut fwd = Forward::new(model(curve), DEFAULT_TOLERANCE);
            piecewise(&tips, refine)
                .iter()
                .map(|&h| fwd.step(h).unwrap())
                .collect::<Vec<_>>()
        };
        let base = run(1);
        for refine in [4usize, 64, 4096] {
            let fine = run(refine);
            let err = base
                .iter()
                .enumerate()
                .map(|(i, m)| (m - fine[(i + 1) * refine - 1]).abs())
                .fold(0.0, f64::max)
                / PAPER.ms;
            println!("{curve:?}: refined x{refine}: {err:.2e} Ms");
            assert!(err <= 1e-7, "{curve:?} {refine}: {err:e}");
        }
    }
}

fn triangle_with_minor_loops(per_leg: usize) -> Vec<f64> {
    let u = 0.8 * PAPER.ms;
    let tips = [0.0, u, -u, u, 0.2 * u, 0.6 * u, -0.5 * u, 0.3 * u, -u, u];
    piecewise(&tips, per_leg)
}

#[test]
fn inverse_round_trip() {
    for curve in CURVES {
        // 16 samples per period = 4 per leg; and fine.
        for per_leg in [4usize, 250] {
            let path = triangle_with_minor_loops(per_leg);
            let mut inv =
                Inverse::new(model(curve), DEFAULT_TOLERANCE, DEFAULT_FIELD_LIMIT).unwrap();
            let mut fwd = Forward::new(model(curve), DEFAULT_TOLERANCE);
            let mut err: f64 = 0.0;
            for &u in &path {
                let v = inv.step(u).unwrap();
                assert!(!inv.saturated());
                err = err.max((fwd.step(v).unwrap() - u).abs());
            }
            println!(
                "{curve:?} {per_leg}/leg: round trip {:.2e} Ms",
                err / PAPER.ms
            );
            assert!(
                err <= 1e-7 * PAPER.ms,
                "{curve:?} {per_leg}: {:e}",
                err / PAPER.ms
            );
        }
    }
}

#[test]
fn inverse_agrees_with_uncondensed_model() {
    // v from the compensator fed to the independent model reproduces u_d.
    for curve in CURVES {
        let path = triangle_with_minor_loops(20);
        let mut inv = Inverse::new(model(curve), 1e-12, DEFAULT_FIELD_LIMIT).unwrap();
        let mut r = reference(PAPER, curve, 2.0);
        let err = path
            .iter()
            .map(|&u| (r.go(inv.step(u).unwrap()) - u).abs() / PAPER.ms)
            .fold(0.0, f64::max);
        println!("{curve:?}: reference(inverse(u)) - u: {err:.2e} Ms");
        assert!(err <= 1e-8, "{curve:?}: {err:e}");
    }
}

#[test]
fn unreachable_demand_saturates_at_the_field_limit_and_recovers() {
    for curve in CURVES {
        let v_max = 3e5;
        let mut inv = Inverse::new(model(curve), DEFAULT_TOLERANCE, v_max).unwrap();
        let mut fwd = Forward::new(model(curve), DEFAULT_TOLERANCE);
        let m_at_limit = fwd.step(v_max).unwrap();
        // Asking for 0.99 Ms needs far more than 3e5 A/m.
        let v = inv.step(0.99 * PAPER.ms).unwrap();
        assert_eq!(v, v_max);
        assert!(inv.saturated());
        assert!(
            (inv.m() - m_at_limit).abs() < 1e-7 * PAPER.ms,
            "{} vs {m_at_limit}",
            inv.m()
        );
        // Still more: stays put.
        assert_eq!(inv.step(PAPER.ms * 2.0).unwrap(), v_max);
        // Back down from the limit: behaves as the forward model reversed at v_max.
        let v = inv.step(0.0).unwrap();
        assert!(!inv.saturated());
        assert!((fwd.step(v).unwrap()).abs() < 1e-7 * PAPER.ms);
    }
}

#[test]
fn no_reversible_part_inverse_jumps_the_field() {
    // c = 0: after a reversal F = 0 until M meets the anhysteretic curve, so the
    // compensator must jump v; the round trip must still hold.
    let raw = RawParams { c: 0.0, ..PAPER };
    for curve in CURVES {
        let m = Model::new(raw, curve).unwrap();
        let mut inv = Inverse::new(m, DEFAULT_TOLERANCE, DEFAULT_FIELD_LIMIT).unwrap();
        let mut fwd = Forward::new(m, DEFAULT_TOLERANCE);
        let u = 0.6 * raw.ms;
        for &x in &piecewise(&[0.0, u, -u, 0.3 * u, -0.2 * u], 10) {
            let v = inv.step(x).unwrap();
            let back = fwd.step(v).unwrap();
            assert!(
                (back - x).abs() < 1e-6 * raw.ms,
                "{curve:?} u={x} v={v} back={back}"
            );
        }
    }
}

#[test]
fn parameters_change_between_evaluations_and_state_carries_over() {
    for curve in CURVES {
        let mut fwd = Forward::new(model(curve), 1e-11);
        let mut r = reference(PAPER, curve, 2.0);
        for &h in &piecewise(&[0.0, 2e5, -1e5], 20) {
            fwd.step(h).unwrap();
            r.go(h);
        }
        let changed = RawParams {
            k: 6000.0,
            a: 1.4e5,
            ..PAPER
        };
        fwd.set_model(Model::new(changed, curve).unwrap());
        assert_eq!(fwd.h(), -1e5);
        // The reference carries M over: Mirr follows from M under the new parameters.
        let mut r2 = reference(changed, curve, 2.0);
        r2.h = r.h;
        r2.m = r.m;
        let man = r2.p.man(r.h + changed.alpha * r.m);
        r2.mirr = (r.m - changed.c * man) / (1.0 - changed.c);
        let err = piecewise(&[-1e5, 3e5, -3e5], 20)
            .iter()
            .map(|&h| (fwd.step(h).unwrap() - r2.go(h)).abs() / PAPER.ms)
            .fold(0.0, f64::max);
        assert!(err <= 1e-8, "{curve:?}: {err:e}");
    }
}

/// The parameters `ja-fit` finds for the measured loops of `data/`
/// (docs/ja-fit.md), with each file's largest loop amplitude (A/m).
fn fitted_materials() -> [(&'static str, RawParams, Curve, f64); 4] {
    let set = |ms, a, alpha, k, c| RawParams { ms, a, alpha, k, c };
    [
        (
            "ferrite, Ising",
            set(2.576034e5, 60.13756, 1.780021e-4, 24.10255, 0.8306948),
            Curve::Ising,
            80.0,
        ),
        (
            "ferrite, Langevin",
            set(3.047322e5, 18.14732, 1.233049e-4, 19.71126, 0.7895683),
            Curve::Langevin,
            80.0,
        ),
        (
            "steel, Ising",
            set(1.572070e6, 847.4764, 5.202899e-4, 62.29263, 0.8804818),
            Curve::Ising,
            217.0,
        ),
        (
            "steel, Langevin",
            set(1.855273e6, 252.4923, 3.897508e-4, 50.55318, 0.8512155),
            Curve::Langevin,
            217.0,
        ),
    ]
}

/// Largest |operator - reference| in Ms on a major loop with minor loops of
/// the material's amplitude.
fn fitted_material_error(raw: RawParams, curve: Curve, amp: f64, tol: f64) -> f64 {
    let path = piecewise(&[0.0, amp, -amp, 0.5 * amp, -0.25 * amp, amp], 250);
    let mut fwd = Forward::new(Model::new(raw, curve).unwrap(), tol);
    let mut r = reference(raw, curve, amp / 2e4);
    path.iter()
        .map(|&h| (fwd.step(h).unwrap() - r.go(h)).abs() / raw.ms)
        .fold(0.0, f64::max)
}

/// Every fitted material within `bound` (in Ms) of the uncondensed model at
/// integrator tolerance `tol`.
fn assert_fitted_materials_within(tol: f64, bound: f64) {
    for (name, raw, curve, amp) in fitted_materials() {
        let err = fitted_material_error(raw, curve, amp, tol);
        println!("{name}: {err:.2e} Ms at tolerance {tol:e}");
        assert!(err <= bound, "{name}: {err:e}");
    }
}

/// The fitted materials at a tight tolerance (measured: 6.9e-13 to 2.5e-12 Ms).
#[test]
fn fitted_materials_agree_with_the_uncondensed_model() {
    assert_fitted_materials_within(1e-12, 1e-9);
}

/// The tolerance holds inside steps as well as at their ends, on the soft
/// ferrite fits too (a and k of tens of A/m, where an interpolant controlled
/// only at the step ends was 1.9e-7 to 3.0e-7 Ms off): within 1e-7 Ms at the
/// default tolerance (the measured errors: docs/performance.md).
#[test]
fn fitted_materials_within_1e7_ms_at_the_default_tolerance() {
    assert_fitted_materials_within(DEFAULT_TOLERANCE, 1e-7);
}

/// And within 1e-9 Ms at tolerance 1e-10 (measured: 5.2e-11 to 8.8e-11).
#[test]
fn fitted_materials_within_1e9_ms_at_tolerance_1e10() {
    assert_fitted_materials_within(1e-10, 1e-9);
}

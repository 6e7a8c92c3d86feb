//! The anisotropic and mixed curves in ja-fit: the measured anisotropic loops
//! of `data/` (data/README.md), and recovery of known parameters from synthetic noisy
//! anisotropic loops.
//!
//! Targets and what is reached (docs/ja-fit.md, "Anisotropic materials"):
//! * amorphous alloy, anisotropic curve: <= 0.4% NRMS (reached: 0.34%);
//! * M130-27s steel, one set for all three loops, mixed curve: every loop
//!   better than the isotropic fit (5.1/6.6/5.5%), goal <= 3% (reached:
//!   1.30/2.24/3.00%).
//! * recovery: the five parameters, beta and t within 2% - met from
//!   noise-free loops (worst 0.04%), not from noisy ones. From 1% noise the
//!   fits reach the noise floor (NRMS 0.95-1.0% per loop), fit the data
//!   better than the true parameters do, and recover Ms within 0.2%, but a
//!   and beta (and alpha, k, c, t) are off by up to 9-17% (at 0.1% noise
//!   still 2.7% and 9.6%): the loops change less than the noise along a
//!   direction in which a and beta move together, so the data do not
//!   determine them to 2%. Asserted: the noise-free recovery within 2%, and
//!   for noisy loops the noise floor, a fit at least as good as the truth,
//!   and Ms. K_an and psi are not recovered apart in any case: the curve
//!   depends on them only through `K_an*cos(2 psi)` (docs/anisotropic.md),
//!   so beta is what is compared.

mod common;
mod measured_data;

use ja_fit::{anisotropic_family, evaluate, fit, FitOptions, Loop};
use ja_physics::{Anisotropy, Curve, Model, RawParams};
use measured_data::measured_loops as data;

#[test]
fn amorphous_alloy_within_0_4_percent() {
    let loops = data("amorphous_alloy.csv");
    let r = fit(
        &loops,
        &FitOptions::new(anisotropic_family(false)),
        &mut |_| {},
    )
    .expect("fit succeeds");
    println!(
        "amorphous anisotropic: {:?} {:?} nrms {:?}",
        r.params, r.curve, r.nrms
    );
    assert!(r.nrms[0] <= 0.004, "NRMS {:.3}%", 100.0 * r.nrms[0]);
}

#[test]
fn steel_mixed_beats_the_isotropic_fit_on_every_loop() {
    let loops = data("m130_27s_steel.csv");
    let r = fit(
        &loops,
        &FitOptions::new(anisotropic_family(true)),
        &mut |_| {},
    )
    .expect("fit succeeds");
    println!(
        "steel mixed: {:?} {:?} nrms {:?}",
        r.params, r.curve, r.nrms
    );
    // The isotropic fits of the same loops (tests/real_data.rs, docs/ja-fit.md).
    let isotropic = [0.0501, 0.0651, 0.0552];
    for (i, (e, iso)) in r.nrms.iter().zip(isotropic).enumerate() {
        assert!(
            e < &iso,
            "loop {}: {:.3}% vs isotropic {:.2}%",
            i + 1,
            100.0 * e,
            100.0 * iso
        );
        assert!(*e <= 0.0301, "loop {}: {:.3}%", i + 1, 100.0 * e);
    }
}

/// Loops of the given amplitudes with Gaussian noise of `level` times max|M|.
fn measured(model: Model, amps: &[f64], seed: u64, level: f64) -> Vec<Loop> {
    common::noisy_loops(model, amps, 300, seed, level)
}

/// What a recovery fit found.
struct Recovery {
    /// Largest relative error of the five parameters, beta (and t).
    worst: f64,
    /// Each parameter's true and fitted value, for messages.
    report: String,
    fitted: ja_fit::FitResult,
    /// The true parameters' errors on the same (noisy) loops.
    at_truth: ja_fit::FitResult,
}

fn recover(name: &str, truth: RawParams, an: Anisotropy, amps: &[f64], noise: f64) -> Recovery {
    let curve = an.curve(truth.ms, truth.a).expect("valid anisotropy");
    let model = Model::new(truth, curve).expect("valid parameters");
    let loops = measured(model, amps, 0x9e3779b97f4a7c15, noise);
    let family = anisotropic_family(an.t < 1.0);
    let r = fit(&loops, &FitOptions::new(family), &mut |_| {}).expect("fit succeeds");
    let at_truth = evaluate(&loops, truth, curve).expect("the truth simulates");
    let (Curve::Anisotropic { beta: b0, t: t0 }, Curve::Anisotropic { beta: b1, t: t1 }) =
        (curve, r.curve)
    else {
        panic!("{name}: not an anisotropic fit: {:?}", r.curve);
    };
    let p = r.params;
    let mut pairs = vec![
        ("Ms", truth.ms, p.ms),
        ("a", truth.a, p.a),
        ("alpha", truth.alpha, p.alpha),
        ("k", truth.k, p.k),
        ("c", truth.c, p.c),
        ("beta", b0, b1),
    ];
    if an.t < 1.0 {
        pairs.push(("t", t0, t1));
    }
    let mut report = String::new();
    let mut worst = 0.0f64;
    for (n, t, f) in pairs {
        let rel = (f - t).abs() / t.abs();
        worst = worst.max(rel);
        report += &format!(" {n}: {t:.5e} -> {f:.5e} ({:.3}%);", 100.0 * rel);
    }
    println!(
        "{name}, noise {:.1}%: worst {:.2}%;{report} nrms {:?}, at the truth {:?}",
        100.0 * noise,
        100.0 * worst,
        r.nrms,
        at_truth.nrms
    );
    Recovery {
        worst,
        report,
        fitted: r,
        at_truth,
    }
}

/// From noisy loops: the fit must reach the noise floor and fit the data at
/// least as well as the true parameters do (so the search found the data's
/// minimum, and the distance from the truth is what the noise allows), with
/// Ms within 2%.
fn recover_from_noisy_loops(name: &str, truth: RawParams, an: Anisotropy, amps: &[f64]) {
    let r = recover(name, truth, an, amps, 0.01);
    for e in &r.fitted.nrms {
        assert!(
            *e <= 0.0105,
            "{name}: NRMS {e} above the 1% noise:{}",
            r.report
        );
    }
    assert!(
        r.fitted.nrms_overall <= r.at_truth.nrms_overall * (1.0 + 1e-3),
        "{name}: the fit ({}) is worse than the truth ({}) on the data: the search \
         stopped short of the minimum:{}",
        r.fitted.nrms_overall,
        r.at_truth.nrms_overall,
        r.report
    );
    assert!(
        (r.fitted.params.ms - truth.ms).abs() <= 0.02 * truth.ms,
        "{name}:{}",
        r.report
    );
}

/// alpha at a fraction of its bound for the curve (as the isotropic recovery
/// sets do): far below it, alpha has no visible effect on the loops.
fn with_alpha(raw: RawParams, an: Anisotropy, fraction: f64) -> RawParams {
    let curve = an.curve(raw.ms, raw.a).expect("valid anisotropy");
    RawParams {
        alpha: fraction * raw.a / (raw.ms * curve.max_slope()),
        ..raw
    }
}

#[test]
#[ignore = "about 7 minutes: cargo test --release -p ja-fit --test anisotropic -- --ignored"]
fn recovers_a_hard_axis_amorphous_like_set() {
    let an = Anisotropy {
        k_an: 150.0,
        psi: std::f64::consts::FRAC_PI_2,
        t: 1.0,
    };
    let raw = RawParams {
        ms: 1.05e6,
        a: 20.0,
        alpha: 0.0,
        k: 6.0,
        c: 0.5,
    };
    recover_from_noisy_loops(
        "hard axis",
        with_alpha(raw, an, 0.8),
        an,
        &[100.0, 400.0, 2000.0],
    );
}

/// The mixed easy-axis set of the recovery tests (alpha set by `with_alpha`).
fn mixed_easy_axis_set() -> (RawParams, Anisotropy) {
    let an = Anisotropy {
        k_an: 400.0,
        psi: 0.2,
        t: 0.6,
    };
    let raw = RawParams {
        ms: 1.5e6,
        a: 60.0,
        alpha: 0.0,
        k: 25.0,
        c: 0.4,
    };
    (raw, an)
}

#[test]
fn recovers_a_mixed_easy_axis_set() {
    let (raw, an) = mixed_easy_axis_set();
    recover_from_noisy_loops(
        "mixed easy axis",
        with_alpha(raw, an, 0.8),
        an,
        &[60.0, 200.0, 1500.0],
    );
}

/// Without noise the same search recovers every parameter of the mixed set
/// within 2%: the search is not what limits the noisy recovery.
#[test]
fn recovers_the_mixed_set_from_noise_free_loops() {
    let (raw, an) = mixed_easy_axis_set();
    let r = recover(
        "mixed easy axis",
        with_alpha(raw, an, 0.8),
        an,
        &[60.0, 200.0, 1500.0],
        0.0,
    );
    assert!(
        r.worst <= 0.02,
        "worst {:.2}%:{}",
        100.0 * r.worst,
        r.report
    );
}

/// A curve family that contains another never fits worse than it: on the
/// MnZn ferrite loops the mixed curve (which is the anisotropic curve at
/// t = 1, and the Ising curve in its easy-axis limit) must reach at least
/// the objective (the sum of the loops' squared NRMS, what every fit
/// minimizes) of the separate anisotropic and Ising fits. A search of the
/// mixed family from its own screened starts alone stops at the Ising limit
/// (1.49% overall NRMS), above the anisotropic fit (1.31%).
#[test]
fn ferrite_mixed_is_never_worse_than_the_curves_it_contains() {
    use ja_fit::optimize::objective;
    let loops = data("mnzn_ferrite.csv");
    let run = |curve: Curve| fit(&loops, &FitOptions::new(curve), &mut |_| {}).expect("fit");
    let mixed = run(anisotropic_family(true));
    // Rounding margin: the Ising optimum, evaluated as a mixed curve at the
    // largest beta, differs from the Ising curve far below this.
    let margin = 1.0 + 1e-6;
    for (name, other) in [
        ("anisotropic", run(anisotropic_family(false))),
        ("Ising", run(Curve::Ising)),
    ] {
        println!(
            "ferrite mixed: objective {:.6e}, NRMS {:?} (overall {:.4}%); {name}: {:.6e}, {:?} ({:.4}%)",
            objective(&mixed),
            mixed.nrms,
            100.0 * mixed.nrms_overall,
            objective(&other),
            other.nrms,
            100.0 * other.nrms_overall
        );
        assert!(
            objective(&mixed) <= objective(&other) * margin,
            "mixed objective {:.6e} worse than {name} {:.6e}",
            objective(&mixed),
            objective(&other)
        );
    }
    // The anisotropic optimum (beta = -2.73, t = 1) is the best of the three.
    assert!(mixed.nrms_overall <= 0.0131, "{}", mixed.nrms_overall);
}

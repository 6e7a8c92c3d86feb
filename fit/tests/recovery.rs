//! Recovery: loops simulated from known parameters, with 1% noise, are fitted
//! back to within 2% per parameter (several sets, both curves).

mod common;

use ja_fit::{fit, FitOptions, Loop};
use ja_physics::{Curve, Model, RawParams, PAPER};

/// Loops of the given amplitudes with 1% noise.
fn measured(raw: RawParams, curve: Curve, amps: &[f64], seed: u64) -> Vec<Loop> {
    let model = Model::new(raw, curve).expect("valid test parameters");
    common::noisy_loops(model, amps, 400, seed, 0.01)
}

fn check(name: &str, truth: RawParams, curve: Curve, amps: &[f64]) {
    let loops = measured(truth, curve, amps, 0x9e3779b97f4a7c15);
    let result = fit(&loops, &FitOptions::new(curve), &mut |_| {}).expect("fit succeeds");
    let p = result.params;
    let pairs = [
        ("Ms", truth.ms, p.ms),
        ("a", truth.a, p.a),
        ("alpha", truth.alpha, p.alpha),
        ("k", truth.k, p.k),
        ("c", truth.c, p.c),
    ];
    let mut report = String::new();
    let mut worst = 0.0f64;
    for (n, t, f) in pairs {
        let rel = (f - t).abs() / t.abs();
        worst = worst.max(rel);
        report += &format!(" {n}: {t:.5e} -> {f:.5e} ({:.3}%);", 100.0 * rel);
    }
    println!("{name} {curve:?}:{report} nrms {:?}", result.nrms);
    assert!(
        worst <= 0.02,
        "{name} {curve:?}: parameter off by more than 2%:{report}"
    );
}

/// Soft ferrite-like set: a and k of tens of A/m, alpha near its bound.
fn ferrite(curve: Curve) -> RawParams {
    let (ms, a) = (3.0e5, 30.0);
    RawParams {
        ms,
        a,
        alpha: 0.9 * a / (ms * curve.max_slope()),
        k: 12.0,
        c: 0.3,
    }
}

/// Steel-like set.
fn steel(curve: Curve) -> RawParams {
    let (ms, a) = (1.5e6, 300.0);
    RawParams {
        ms,
        a,
        alpha: 0.7 * a / (ms * curve.max_slope()),
        k: 40.0,
        c: 0.5,
    }
}

#[test]
fn recovers_ferrite_like_ising() {
    check(
        "ferrite-like",
        ferrite(Curve::Ising),
        Curve::Ising,
        &[20.0, 50.0, 150.0],
    );
}

#[test]
fn recovers_ferrite_like_langevin() {
    check(
        "ferrite-like",
        ferrite(Curve::Langevin),
        Curve::Langevin,
        &[20.0, 50.0, 150.0],
    );
}

#[test]
fn recovers_steel_like_ising() {
    check(
        "steel-like",
        steel(Curve::Ising),
        Curve::Ising,
        &[100.0, 300.0, 1000.0],
    );
}

#[test]
fn recovers_steel_like_langevin() {
    check(
        "steel-like",
        steel(Curve::Langevin),
        Curve::Langevin,
        &[100.0, 300.0, 1000.0],
    );
}

/// The paper's Terfenol-D set is not identifiable to 2% from 1%-noise loops:
/// c and k trade off against each other with no visible change of the loops
/// (the fit reaches the noise floor with c anywhere from 0 to 0.3). What must
/// hold there is that the fit reaches the noise floor, i.e. finds the minimum.
fn reaches_noise_floor(curve: Curve) {
    let loops = measured(PAPER, curve, &[2e5, 5e5, 1.5e6], 0x9e3779b97f4a7c15);
    let result = fit(&loops, &FitOptions::new(curve), &mut |_| {}).expect("fit succeeds");
    println!(
        "paper {curve:?}: {:?} nrms {:?}",
        result.params, result.nrms
    );
    for e in &result.nrms {
        assert!(*e <= 0.0105, "paper {curve:?}: NRMS {e} above the 1% noise");
    }
}

#[test]
fn paper_set_fits_to_the_noise_floor_ising() {
    reaches_noise_floor(Curve::Ising);
}

#[test]
fn paper_set_fits_to_the_noise_floor_langevin() {
    reaches_noise_floor(Curve::Langevin);
}

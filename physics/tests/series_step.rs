//! Where the Ising curve's Taylor series step is taken, and where the
//! exponential scheme takes over: far out in saturation, near the pole, and
//! on the other curves. Accuracy against the uncondensed model is
//! `reference.rs`'s (both curves, every material), rate independence
//! `properties.rs`'s.

mod common;

use common::uncondensed::{RefCurve, RefParams, Reference};
use ja_physics::{Curve, Forward, Inverse, Model, RawParams, DEFAULT_FIELD_LIMIT, PAPER};

fn series_kept(f: &Forward) -> bool {
    f.memory().path.is_some_and(|p| p.series.is_some())
}

#[test]
fn the_ising_path_is_stepped_by_its_series_and_saturation_by_the_exponential_scheme() {
    let mut fwd = Forward::new(Model::new(PAPER, Curve::Ising).unwrap(), 1e-8);
    fwd.step(2e5).unwrap();
    assert!(series_kept(&fwd), "on the loop");
    // |z| = |H + alpha M|/a > 10 beyond ~1.5e6 A/m.
    fwd.step(1e8).unwrap();
    assert!(!series_kept(&fwd), "far out in saturation");
    // Back down the same leg's reversal: the series again once inside.
    fwd.step(-2e5).unwrap();
    assert!(series_kept(&fwd), "back on the loop");
    let mut langevin = Forward::new(Model::new(PAPER, Curve::Langevin).unwrap(), 1e-8);
    langevin.step(2e5).unwrap();
    assert!(!series_kept(&langevin));
    // The compensator's path too.
    let mut inv = Inverse::new(
        Model::new(PAPER, Curve::Ising).unwrap(),
        1e-8,
        DEFAULT_FIELD_LIMIT,
    )
    .unwrap();
    inv.step(5e5).unwrap();
    assert!(inv.memory().path.is_some_and(|p| p.series.is_some()));
}

/// A history through saturation and back, where each leg changes scheme
/// (on the way down: exponential beyond |z| = 10, the series through the
/// loop, exponential again), against the uncondensed model.
#[test]
fn a_leg_that_changes_scheme_stays_on_the_reference() {
    let mut fwd = Forward::new(Model::new(PAPER, Curve::Ising).unwrap(), 1e-8);
    let mut r = Reference::new(RefParams::of(PAPER, RefCurve::Ising), 20.0);
    let path = [2e6, -2e6, 1e5];
    let mut worst: f64 = 0.0;
    let mut h_prev = 0.0;
    for &h_end in &path {
        for i in 1..=400 {
            let h = h_prev + (h_end - h_prev) * i as f64 / 400.0;
            let m = fwd.step(h).unwrap();
            worst = worst.max((m - r.go(h)).abs() / PAPER.ms);
        }
        h_prev = h_end;
    }
    assert!(worst <= 1e-7, "{worst:e}");
}

/// Where the pinning comes within half of k of its pole the exponential
/// scheme takes the step and applies the pole rule, which the FMU reports.
#[test]
fn near_the_pole_the_exponential_scheme_applies_the_rule() {
    // alphat*|D| reaches k on a +-3e5 A/m loop with the coupling near its
    // largest (the anhysteretic curve nearly vertical at the origin).
    let raw = RawParams {
        alpha: 0.995 * PAPER.a / PAPER.ms,
        ..PAPER
    };
    let mut fwd = Forward::new(Model::new(raw, Curve::Ising).unwrap(), 1e-8);
    let mut poles = 0;
    let mut exponential_steps = 0;
    let mut series_steps = 0;
    for h in ja_physics::sampling::piecewise(&[0.0, 3e5, -3e5, 3e5], 300) {
        let e = fwd.evaluate(h).unwrap();
        poles += usize::from(e.pole);
        fwd.commit(&e);
        if series_kept(&fwd) {
            series_steps += 1;
        } else {
            exponential_steps += 1;
        }
    }
    assert!(poles > 0, "the pole rule acts on this loop");
    assert!(
        series_steps > 0 && exponential_steps > 0,
        "{series_steps} {exponential_steps}"
    );
}

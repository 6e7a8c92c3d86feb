//! Where the Taylor series step is taken (Ising and Langevin curves), and
//! where the exponential scheme takes over: far out in saturation, near the
//! pole, and on the anisotropic curve. Accuracy against the uncondensed model is
//! `reference.rs`'s (both curves, every material), rate independence
//! `properties.rs`'s.

mod common;

use common::uncondensed::{RefCurve, RefParams, Reference};
use ja_physics::{Curve, Forward, Inverse, Model, RawParams, DEFAULT_FIELD_LIMIT, PAPER};

fn series_kept(f: &Forward) -> bool {
    f.memory().path.is_some_and(|p| p.series.is_some())
}

#[test]
fn the_loop_is_stepped_by_its_series_and_saturation_by_the_exponential_scheme() {
    let mut fwd = Forward::new(Model::new(PAPER, Curve::Ising).unwrap(), 1e-8);
    fwd.step(2e5).unwrap();
    assert!(series_kept(&fwd), "on the loop");
    // |z| = |H + alpha M|/a > 10 beyond ~1.5e6 A/m.
    fwd.step(1e8).unwrap();
    assert!(!series_kept(&fwd), "far out in saturation");
    // Back down the same leg's reversal: the series again once inside.
    fwd.step(-2e5).unwrap();
    assert!(series_kept(&fwd), "back on the loop");
    // The Langevin curve's too, on either side of z = 0 (composed from its
    // Taylor coefficients near it, divided by z away from it); the
    // anisotropic curve's is the exponential scheme's.
    let mut langevin = Forward::new(Model::new(PAPER, Curve::Langevin).unwrap(), 1e-8);
    langevin.step(2e4).unwrap();
    assert!(series_kept(&langevin), "Langevin near z = 0");
    langevin.step(3e5).unwrap();
    assert!(series_kept(&langevin), "Langevin at z = 2");
    let anisotropic = Curve::Anisotropic { beta: 3.0, t: 1.0 };
    let mut anisotropic = Forward::new(Model::new(PAPER, anisotropic).unwrap(), 1e-8);
    anisotropic.step(2e5).unwrap();
    assert!(!series_kept(&anisotropic));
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

/// On a monotone field path M moves with H (F >= 0): no sample may go the
/// other way by more than rounding.
fn assert_monotone(fwd: &mut Forward, path: &[f64], what: &str) {
    let (mut h_prev, mut m_prev) = (fwd.h(), fwd.m());
    for &h in path {
        let m = fwd.step(h).unwrap_or_else(|e| panic!("{what} at {h}: {e}"));
        assert!(m.is_finite(), "{what} at {h}: {m}");
        let rounding = 1e-12 * m.abs().max(m_prev.abs()).max(f64::MIN_POSITIVE);
        assert!(
            (m - m_prev) * (h - h_prev).signum() >= -rounding,
            "{what}: M goes {m_prev} -> {m} while H goes {h_prev} -> {h}"
        );
        (h_prev, m_prev) = (h, m);
    }
}

/// A pinning far below the anhysteretic width makes the stretch stiff: the
/// stable series step would be tiny against what its terms allow, and the
/// exponential scheme takes it (it integrates the relaxation exactly).
#[test]
fn stiff_stretches_are_left_to_the_exponential_scheme() {
    for (k, tol) in [
        (1e-3, 1e-3),
        (1e-2, 1e-8),
        (1e-1, 1e-8),
        (1.0, 1e-8),
        (1.0, 1e-3),
    ] {
        let model = Model::new(RawParams { k, ..PAPER }, Curve::Ising).unwrap();
        let e = Forward::new(model, tol)
            .evaluate(3e5)
            .unwrap_or_else(|e| panic!("k {k} tol {tol}: {e}"));
        // The exponential scheme alone: 238 143 evaluations at k = 1e-3 and
        // tolerance 1e-3, 73 710 at 1e-2, 16 010 at 0.1, 3 558 at 1 (1e-8);
        // the series on these stretches took millions or failed.
        assert!(
            e.evaluations < 300_000,
            "k {k} tol {tol}: {}",
            e.evaluations
        );
        let mut fwd = Forward::new(model, tol);
        let up: Vec<f64> = (1..=400).map(|i| 0.05 * i as f64).collect();
        assert_monotone(&mut fwd, &up, &format!("k {k} tol {tol}"));
    }
}

/// Materials whose coefficients would leave the normal numbers (a huge `a`,
/// a tiny `Ms`) take the exponential scheme: finite results, monotone legs,
/// and the same loop as at a tight tolerance.
#[test]
fn badly_scaled_materials_take_the_exponential_scheme() {
    let scaled = |s: f64| RawParams {
        ms: PAPER.ms * s,
        a: PAPER.a * s,
        k: PAPER.k * s,
        ..PAPER
    };
    for (name, raw) in [
        ("a = 1.5e30", scaled(1e25)),
        ("a = 1.5e105", scaled(1e100)),
        (
            "Ms = 1e-300",
            RawParams {
                ms: 1e-300,
                ..PAPER
            },
        ),
    ] {
        for tol in [1e-3, 1e-8] {
            let model = Model::new(raw, Curve::Ising).unwrap();
            let amp = 2.0 * raw.a;
            let path = ja_physics::sampling::piecewise(&[0.0, amp, -amp, amp], 100);
            let mut fwd = Forward::new(model, tol);
            assert_monotone(&mut fwd, &path[..100], name);
            let mut fwd = Forward::new(model, tol);
            let mut tight = Forward::new(model, 1e-12);
            for &h in &path {
                let (m, m_tight) = (fwd.step(h).unwrap(), tight.step(h).unwrap());
                assert!(
                    (m - m_tight).abs() <= 10.0 * tol * raw.ms,
                    "{name} tol {tol} at {h:e}: {m:e} vs {m_tight:e}"
                );
            }
        }
    }
}

/// The compensator and an actuator of the same tolerance integrate the same
/// curve with the same steps, also where a step ends at the switch (whose
/// position differs between them in the last bits): in series the actuator
/// returns the demand to the resolution of the compensator's level search,
/// far below the tolerance. The README's example: a triangle of 6e5 A/m at
/// 1 ms for 2 s, and the same with 50 samples per leg.
#[test]
fn in_series_the_actuator_returns_the_demand_to_the_level_resolution() {
    let model = Model::new(PAPER, Curve::Ising).unwrap();
    for per_leg in [500, 50] {
        let path = ja_physics::sampling::piecewise(&[0.0, 6e5, -6e5, 0.0], per_leg);
        let mut inv = Inverse::new(model, 1e-8, DEFAULT_FIELD_LIMIT).unwrap();
        let mut fwd = Forward::new(model, 1e-8);
        let worst = path
            .iter()
            .map(|&u| (fwd.step(inv.step(u).unwrap()).unwrap() - u).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= 1e-11 * PAPER.ms,
            "{per_leg} per leg: {:e} Ms",
            worst / PAPER.ms
        );
    }
}

/// Where the stable step is too short for the series (a pinning small
/// against `a`), none of its orders is computed: `expand` refuses at the
/// start, on both curves (else every step of a stiff stretch would pay for
/// an expansion it then throws away).
#[test]
fn a_stiff_point_is_refused_before_it_is_expanded() {
    use ja_physics::series::expand;
    for curve in [Curve::Ising, Curve::Langevin] {
        let paper = Model::new(PAPER, curve).unwrap();
        let stiff = Model::new(RawParams { k: 300.0, ..PAPER }, curve).unwrap();
        for (model, expanded) in [(paper, true), (stiff, false)] {
            let mut fwd = Forward::new(model, 1e-8);
            let m = fwd.step(1e5).unwrap();
            let irreversible = model.offset(1e5, m) > 0.0;
            let e = expand(&model, 1e5, m, fwd.direction(), irreversible);
            assert_eq!(e.is_some(), expanded, "{curve:?}, k {}", model.params.k());
        }
    }
}

/// Above the tolerance at which the exponential scheme's steps outgrow the
/// series' (`SeriesCurve::loosest_tolerance`), the exponential scheme steps.
#[test]
fn at_a_loose_tolerance_the_exponential_scheme_steps() {
    use ja_physics::series::SeriesCurve;
    for (curve, kind) in [
        (Curve::Ising, SeriesCurve::Ising),
        (Curve::Langevin, SeriesCurve::Langevin),
    ] {
        let model = Model::new(PAPER, curve).unwrap();
        let loosest = kind.loosest_tolerance();
        for (tol, series) in [(0.5 * loosest, true), (2.0 * loosest, false)] {
            let mut fwd = Forward::new(model, tol);
            fwd.step(2e5).unwrap();
            assert_eq!(series_kept(&fwd), series, "{curve:?} at {tol:e}");
        }
    }
}

/// With a negative coupling and c near 1 the pinning's pole lies a few A/m
/// past the switch (alphat = alpha/(1 - c) large and negative), closer than
/// a loose tolerance: the series' errors are kept within a tenth of that
/// distance, so that a looser tolerance does not cost more work than a
/// tighter one (without that bound: 2.6x the evaluations of the tolerance
/// 100x tighter, Ising; 1.9x, Langevin).
#[test]
fn a_pole_near_the_switch_does_not_make_loose_tolerances_costly() {
    let tips: Vec<f64> = [
        0.0, 0.3, 0.05, 0.6, -0.6, 0.9, 0.2, -0.95, 0.001, -0.001, 0.97, -0.2,
    ]
    .iter()
    .map(|u| u * PAPER.ms)
    .collect();
    let demands = ja_physics::sampling::piecewise(&tips, 20);
    for (curve, c, loose) in [
        (Curve::Ising, 0.9999, 2e-6),
        (Curve::Langevin, 0.999999, 2e-8),
    ] {
        let raw = RawParams {
            alpha: -2.94,
            c,
            ..PAPER
        };
        let model = Model::new(raw, curve).unwrap();
        let work = |tol: f64| {
            let mut inv = Inverse::new(model, tol, 1e300).unwrap();
            let mut evaluations = 0u64;
            for &u in &demands {
                let e = inv.evaluate(u).unwrap();
                evaluations += u64::from(e.evaluations);
                inv.commit(&e);
            }
            evaluations
        };
        let (at_loose, at_tight) = (work(loose), work(0.01 * loose));
        assert!(
            at_loose as f64 <= 1.3 * at_tight as f64,
            "{curve:?}: {at_loose} evaluations at {loose:e}, {at_tight} at {:e}",
            0.01 * loose
        );
    }
}

use super::length::{allows, exp2, log2, reach, STEP_SAFETY};
use super::stability::DAMPING;
use super::*;
use crate::polynomial::first_rise;
use crate::{Direction, Model, RawParams, PAPER};

fn paper() -> Model {
    Model::new(PAPER, Curve::Ising).unwrap()
}

/// The solution through a point on one branch by a fine integration of
/// the F of docs/model.md (classic RK4, 4096 steps): the reference the series must
/// follow.
fn reference_solution(model: &Model, h0: f64, m0: f64, dir: Direction, irr: bool, s: f64) -> f64 {
    let f = |h: f64, m: f64| {
        let frac = model.fraction_on(h, m, dir, Some(irr));
        frac.num / frac.den
    };
    let n = 4096;
    let step = s / n as f64;
    let (mut h, mut m) = (h0, m0);
    for _ in 0..n {
        let k1 = f(h, m);
        let k2 = f(h + 0.5 * step, m + 0.5 * step * k1);
        let k3 = f(h + 0.5 * step, m + 0.5 * step * k2);
        let k4 = f(h + step, m + step * k3);
        m += step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        h += step;
    }
    m
}

/// Within the step the series allows at a tolerance, it is that close to
/// the solution (the reference is ~1e-12 Ms close), and its offset's
/// series is Man - M along it. Returns how many points had a series
/// step at 1e-8 (where the stable step is short against `a` or the
/// terms', the exponential scheme takes the stretch), and how many steps
/// at any of the tolerances were damped ([`DAMPED_REACH`]).
fn follows_the_solution(model: &Model, points: &[(f64, f64, Direction, bool)]) -> (usize, usize) {
    let (mut stepped, mut damped) = (0, 0);
    for &(h0, m0, dir, irr) in points {
        // None where the stable step is short against a.
        let Some(e) = expand(model, h0, m0, dir, irr) else {
            continue;
        };
        for tol in [1e-6, 1e-8, 1e-10] {
            let Some(allowed) = step_length(&e, irr, tol * PAPER.ms, PAPER.a) else {
                continue;
            };
            let (len, y) = (allowed.len, damp(e.y, allowed.len, allowed.stable));
            stepped += usize::from(tol == 1e-8);
            damped += usize::from(allowed.len > allowed.stable);
            assert!(len > 1e3, "({h0}, {m0}): {len}");
            for s in [0.25 * len, 0.5 * len, len] {
                let got = eval(&y, dir.sign() * s);
                let want = reference_solution(model, h0, m0, dir, irr, dir.sign() * s);
                assert!(
                    (got - want).abs() <= tol * PAPER.ms,
                    "{:?} ({h0}, {m0}) {dir:?} irreversible {irr}, tol {tol}, s {s}: {got} vs {want}",
                    model.curve
                );
            }
        }
        if let Some(allowed) = step_length(&e, irr, 1e-8 * PAPER.ms, PAPER.a) {
            let s = dir.sign() * allowed.len;
            let m = eval(&e.y, s);
            let want = model.offset(h0 + s, m);
            let got = eval(&e.offset, s);
            assert!((got - want).abs() <= 1e-8 * PAPER.ms, "{got} vs {want}");
        }
    }
    (stepped, damped)
}

#[test]
fn the_series_follows_the_solution_on_both_branches() {
    // Points on either side, in either direction, near and away from z = 0.
    let points = 5;
    let (stepped, _) = follows_the_solution(
        &paper(),
        &[
            (0.0, 0.0, Direction::Up, true),
            // On the paper's major loop, ascending and descending.
            (-2.5838e4, -1.78025e5, Direction::Up, true),
            (1.46584e5, 6.22099e5, Direction::Down, true),
            (3e5, 7.4e5, Direction::Down, false),
            (-1e5, 1e5, Direction::Up, false),
        ],
    );
    assert_eq!(stepped, points);
}

#[test]
fn the_langevin_series_follows_the_solution_near_and_away_from_zero() {
    // Points of the paper's loop (|z| <= ~2.1: both sides of the
    // composition's |z0| <= 1 and of z = 0), on the branch they are on,
    // and beyond it into saturation.
    let model = Model::new(PAPER, Curve::Langevin).unwrap();
    let mut fwd = crate::Forward::new(model, 1e-10);
    let mut points = Vec::new();
    let loop_and_beyond = crate::sampling::piecewise(&[0.0, 3e5, -3e5, 3e5, 1.2e6], 600);
    for (i, &h) in loop_and_beyond.iter().enumerate() {
        let m = fwd.step(h).unwrap();
        // Every 37th sample and the first after each reversal.
        if (i % 37 == 0 && i > 0) || i % 600 == 1 {
            let dir = fwd.direction();
            let irreversible = dir.sign() * model.offset(h, m) > 0.0;
            points.push((h, m, dir, irreversible));
        }
    }
    assert!(points.iter().any(|p| p.3) && points.iter().any(|p| !p.3));
    let (stepped, damped) = follows_the_solution(&model, &points);
    assert!(
        4 * stepped >= 3 * points.len(),
        "{stepped} of {}",
        points.len()
    );
    // In saturation the steps are the damped polynomial's.
    assert!(damped >= 5, "{damped} damped steps");
}

/// `R(x)` of the module's polynomials: the factor a step of `x` relaxation
/// lengths puts on a perturbation, from the exponential's Taylor terms
/// with the last two multiplied by `last`.
fn perturbation_factor(x: f64, last: [f64; 2]) -> f64 {
    let mut term = 1.0;
    let mut sum = 1.0;
    for n in 1..=SERIES_DEGREE {
        term *= -x / n as f64;
        sum += term
            * match n {
                11 => last[0],
                12 => last[1],
                _ => 1.0,
            };
    }
    sum
}

#[test]
fn the_damped_polynomial_damps_perturbations_to_its_reach_and_beyond() {
    let plain = |x| perturbation_factor(x, [1.0, 1.0]);
    let damped = |x| perturbation_factor(x, DAMPING);
    for i in 0..=960 {
        let x = 0.01 * i as f64;
        assert!(damped(x).abs() <= 1.0, "{x}: {}", damped(x));
        if x >= 2.0 {
            assert!(damped(x).abs() <= 0.3, "{x}: {}", damped(x));
        }
        if x <= STABLE_REACH {
            assert!(plain(x).abs() <= 1.0, "{x}: {}", plain(x));
        }
    }
    // A margin of 28% against a relaxation that grows along the step, as
    // the plain series' 5.8 against its 4.5.
    assert!(damped(1.28 * DAMPED_REACH).abs() < 1.0);
    assert!(plain(1.28 * STABLE_REACH).abs() < 1.0);
    assert!(plain(DAMPED_REACH).abs() > 20.0);
}

#[test]
fn a_damped_step_is_not_taken_where_the_rate_falls_along_it() {
    // A relaxation that is mostly the anhysteretic's curvature (c near
    // 1, negative alpha): it falls by a quarter over a step of 7.5 of its
    // start's lengths, where the damped polynomial multiplies a
    // perturbation by 10. Every step the path takes is measured.
    let (ms, a) = (7.65e5, 1.5e5);
    let raw = RawParams {
        ms,
        a,
        alpha: -5.0 * a / ms,
        k: 1000.0,
        c: 0.999,
    };
    let model = Model::new(raw, Curve::Ising).unwrap();
    let mut fwd = crate::Forward::new(model, 1e-12);
    let mut m = 0.0;
    for h in crate::sampling::piecewise(&[0.0, -12.0 * a, -4.0 * a], 200) {
        m = fwd.step(h).unwrap();
    }
    let (mut h, dir, atol) = (-4.0 * a, Direction::Up, 1e-8 * ms);
    let start = StepStart {
        after_series: true,
        rate: None,
    };
    let (mut damped, mut refused, mut worst) = (0, 0, 0.0f64);
    while h < 4.0 * a {
        let irr = model.offset(h, m) > 0.0;
        let Some(st) = field_step(&model, (h, m), dir, irr, atol, 1e9, start) else {
            break;
        };
        let e = expand(&model, h, m, dir, irr).unwrap();
        let stable = STABLE_REACH / e.relaxation;
        if irr && st.len >= stable {
            let allowed = step_length(&e, irr, atol, a).unwrap();
            refused += usize::from(allowed.len > st.len && st.len == stable);
            let eps = 1e-5 * atol;
            let moved = expand(&model, h, m + eps, dir, irr).unwrap();
            let factor = (eval(&damp(moved.y, st.len, stable), st.len) - eval(&st.y, st.len)) / eps;
            worst = worst.max(factor.abs());
            damped += usize::from(st.len > stable);
        }
        if st.watch.is_some_and(|g| first_rise(&g, st.len).is_some()) {
            break;
        }
        m = eval(&st.y, st.len);
        h += st.len;
    }
    assert!(worst < 1.0, "a step multiplies a perturbation by {worst}");
    // Damped where the rate holds, the plain stable step where not.
    assert!(
        damped > 0 && refused > 0,
        "{damped} damped, {refused} refused"
    );
}

#[test]
fn a_perturbation_of_m_shrinks_across_a_damped_step_as_across_the_exact_one() {
    // Deep in the Langevin curve's saturation, on the irreversible
    // branch: two starts 1e-6 Ms apart, stepped by the series and by the
    // fine reference over the damped reach.
    let model = Model::new(PAPER, Curve::Langevin).unwrap();
    let (h0, dir) = (5e5, Direction::Up);
    let mut fwd = crate::Forward::new(model, 1e-10);
    let mut m0 = 0.0;
    for h in crate::sampling::piecewise(&[0.0, h0], 100) {
        m0 = fwd.step(h).unwrap();
    }
    let e = expand(&model, h0, m0, dir, true).unwrap();
    let len = DAMPED_REACH / e.relaxation;
    let allowed = step_length(&e, true, 1e-8 * PAPER.ms, PAPER.a).unwrap();
    assert!(allowed.len > allowed.stable, "{allowed:?}");
    let eps = 1e-6 * PAPER.ms;
    // The step's polynomial, damped (past the plain stable step) or not.
    let end = |m: f64, damped: bool| {
        let y = expand(&model, h0, m, dir, true).unwrap().y;
        let y = if damped {
            damp(y, len, allowed.stable)
        } else {
            y
        };
        eval(&y, len)
    };
    let exact = reference_solution(&model, h0, m0 + eps, dir, true, len)
        - reference_solution(&model, h0, m0, dir, true, len);
    let damped = end(m0 + eps, true) - end(m0, true);
    let plain = end(m0 + eps, false) - end(m0, false);
    assert!(exact.abs() < 0.01 * eps, "{exact}");
    assert!(damped.abs() < 0.3 * eps, "{damped}");
    assert!(plain.abs() > 10.0 * eps, "{plain}");
}

#[test]
fn the_first_coefficients_are_the_models_slope_and_curvature() {
    let model = paper();
    let (h0, m0, dir) = (5e4, 2.4e5, Direction::Up);
    let e = expand(&model, h0, m0, dir, true).unwrap();
    let lin = model.linearization_on(h0, m0, dir, Some(true)).unwrap();
    assert!((e.y[1] / lin.f - 1.0).abs() < 1e-14);
    // y'' = dF/dH + dF/dM F.
    let curvature = lin.df_dh + lin.df_dm * lin.f;
    assert!(
        (2.0 * e.y[2] / curvature - 1.0).abs() < 1e-12,
        "{} vs {curvature}",
        2.0 * e.y[2]
    );
    // The relaxation rate is |dF/dM| on either branch.
    for irr in [true, false] {
        let e = expand(&model, h0, m0, dir, irr).unwrap();
        let lin = model.linearization_on(h0, m0, dir, Some(irr)).unwrap();
        assert!(
            (e.relaxation / lin.df_dm.abs() - 1.0).abs() < 1e-12,
            "{irr}: {} vs {}",
            e.relaxation,
            lin.df_dm
        );
    }
}

#[test]
fn the_series_is_not_used_where_it_does_not_apply() {
    let model = paper();
    // Far out in saturation, near the pole, and for the anisotropic curve.
    assert!(expand(&model, 1e7, 7.65e5, Direction::Up, true).is_none());
    let near_pole = RawParams {
        alpha: 0.1,
        k: 1000.0,
        ..PAPER
    };
    let m = Model::new(near_pole, Curve::Ising).unwrap();
    // delta*D = 2e4 A/m: alphat*|D| = 2.4e3 > k/2.
    assert!(expand(&m, 0.0, -2e4, Direction::Up, true).is_none());
    assert!(expand(&m, 0.0, -2e4, Direction::Up, false).is_some());
    let anisotropic = Curve::Anisotropic { beta: 3.0, t: 1.0 };
    let anisotropic = Model::new(PAPER, anisotropic).unwrap();
    assert!(expand(&anisotropic, 0.0, 0.0, Direction::Up, true).is_none());
    // Without anisotropy it is the Langevin curve, series and all.
    let plain = Curve::Anisotropic { beta: 0.0, t: 1.0 };
    let plain = Model::new(PAPER, plain).unwrap();
    let langevin = Model::new(PAPER, Curve::Langevin).unwrap();
    assert_eq!(
        expand(&plain, 1e5, 2e5, Direction::Up, true),
        expand(&langevin, 1e5, 2e5, Direction::Up, true)
    );
}

#[test]
fn step_lengths_are_in_basic_arithmetic_and_close_to_the_root() {
    for x in [1e-300, 3.7e-20, 0.5, 1.0, 1.9, 2.0, 1e10, 1e300] {
        assert!((log2(x) - x.log2()).abs() < 3e-6, "{x}");
    }
    for x in [-999.5, -30.25, -1.0, -0.3, 0.0, 0.7, 12.9, 999.9] {
        assert!((exp2(x) / x.exp2() - 1.0).abs() < 1e-7, "{x}");
    }
    let mut c = [0.0; SERIES_TERMS];
    c[SERIES_DEGREE] = 1e-60;
    c[SERIES_DEGREE - 1] = 1e-50;
    let want = STEP_SAFETY
        * (1e-8f64 / 1e-50)
            .powf(1.0 / 11.0)
            .min((1e-8f64 / 1e-60).powf(1.0 / 12.0));
    assert!((reach(&c, 1e-8) / want - 1.0).abs() < 1e-5);
    assert_eq!(reach(&[0.0; SERIES_TERMS], 1e-8), f64::INFINITY);
    // Without the logarithms: whether a step is within the reach.
    for (c11, c12) in [(1e-50, 1e-60), (1e-60, 1e-50), (0.0, 3e-40), (2e-45, 0.0)] {
        c[SERIES_DEGREE - 1] = c11;
        c[SERIES_DEGREE] = c12;
        let r = reach(&c, 1e-8);
        assert!(allows(&c, 1e-8, (1.0 - 1e-5) * r));
        assert!(!allows(&c, 1e-8, (1.0 + 1e-5) * r));
    }
    assert!(allows(&[0.0; SERIES_TERMS], 1e-8, 1e20));
}

#[test]
fn the_switch_is_found_on_the_offsets_series() {
    let model = paper();
    // After a reversal at the top of the paper's loop: reversible until
    // Man meets M again. Step on, each step as long as it may be, until
    // the switch is inside one.
    let (mut h, mut m, dir) = (3e5, 7.43e5, Direction::Down);
    let mut found = None;
    for _ in 0..200 {
        let st = field_step(
            &model,
            (h, m),
            dir,
            false,
            1e-8 * PAPER.ms,
            1e9,
            StepStart {
                after_series: true,
                rate: None,
            },
        )
        .unwrap();
        assert!(st.len > 0.0);
        if let Some(d) = first_rise(&st.watch.unwrap(), st.len) {
            found = Some((h - d, eval(&st.y, -d)));
            break;
        }
        m = eval(&st.y, -st.len);
        h -= st.len;
    }
    let (hs, ms) = found.expect("the switch is reached");
    assert!(
        model.offset(hs, ms).abs() < 1e-6 * PAPER.ms,
        "{}",
        model.offset(hs, ms)
    );
}

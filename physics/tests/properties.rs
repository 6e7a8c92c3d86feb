//! The pole rule and property tests over random parameters and paths.

use ja_physics::{
    Curve, Direction, Forward, Inverse, Model, RawParams, DEFAULT_TOLERANCE, PAPER, POLE_FLOOR,
};
use proptest::prelude::*;

#[test]
fn pole_rule_keeps_susceptibility_finite_non_negative_and_reports_it() {
    // A nearly vertical anhysteretic curve (alpha at 99.5% of its bound) needs
    // a susceptibility that only alphat*|D| close to k can give: the pole.
    for curve in [Curve::Ising, Curve::Langevin] {
        let alpha = 0.995 * PAPER.a / (PAPER.ms * curve.max_slope());
        let raw = RawParams { alpha, ..PAPER };
        let model = Model::new(raw, curve).unwrap();
        let mut fwd = Forward::new(model, DEFAULT_TOLERANCE);
        let mut pole_seen = false;
        let tips = [0.0, 3e5, -3e5, 3e5];
        for w in tips.windows(2) {
            for i in 1..=200 {
                let h = w[0] + (w[1] - w[0]) * i as f64 / 200.0;
                let e = fwd.evaluate(h).unwrap();
                pole_seen |= e.pole;
                assert!(
                    e.m.is_finite() && e.m.abs() < raw.ms,
                    "{curve:?} h={h} m={}",
                    e.m
                );
                fwd.commit(&e);
                let f = fwd.slope();
                assert!(f.is_finite() && f >= 0.0, "{curve:?} F={f}");
            }
        }
        assert!(pole_seen, "{curve:?}: the pole was never reported");
    }
}

#[test]
fn pole_rule_is_continuous_at_the_threshold() {
    let model = Model::new(PAPER, Curve::Ising).unwrap();
    let p = &model.params;
    let alphat = p.alpha() / (1.0 - p.c());
    // Choose M so that s = Man - M puts k - alphat*s exactly at the floor.
    let h = 1e5;
    let s_star = (1.0 - POLE_FLOOR) * p.k() / alphat;
    let man_at = |m: f64| model.anhysteretic(h + p.alpha() * m).0;
    // Solve man_at(m) - m = s for m by bisection (man_at(m) - m is decreasing).
    let m_for = |s: f64| {
        let (mut lo, mut hi) = (-p.ms(), p.ms());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if man_at(mid) - mid > s {
                lo = mid
            } else {
                hi = mid
            }
        }
        0.5 * (lo + hi)
    };
    let below = model.susceptibility(h, m_for(s_star * (1.0 - 1e-9)), Direction::Up);
    let above = model.susceptibility(h, m_for(s_star * (1.0 + 1e-9)), Direction::Up);
    assert!(!below.pole && above.pole);
    let rel = (below.value - above.value).abs() / below.value;
    assert!(rel < 1e-6, "jump {rel:e}");
    // Far beyond the pole (where the plain formula is negative) it stays positive.
    let deep = model.susceptibility(h, m_for(3.0 * p.k() / alphat), Direction::Up);
    assert!(deep.pole && deep.value > 0.0 && deep.value.is_finite());
}

fn valid_params() -> impl Strategy<Value = (RawParams, Curve)> {
    (
        1e4f64..2e6,
        1.0f64..2e5,
        -0.5f64..0.95,
        1e-2f64..2.0,
        0.0f64..0.95,
        prop::bool::ANY,
    )
        .prop_map(|(ms, a, alpha_frac, k_frac, c, ising)| {
            let curve = if ising { Curve::Ising } else { Curve::Langevin };
            // alpha as a fraction of its single-valuedness bound; k relative to a.
            let alpha = alpha_frac * a / (ms * curve.max_slope());
            (
                RawParams {
                    ms,
                    a,
                    alpha,
                    k: k_frac * a,
                    c,
                },
                curve,
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn forward_is_finite_bounded_and_follows_the_direction(
        (raw, curve) in valid_params(),
        tips in prop::collection::vec(-8.0f64..8.0, 2..8),
        per_leg in 1usize..6,
    ) {
        let model = Model::new(raw, curve).unwrap();
        let mut fwd = Forward::new(model, DEFAULT_TOLERANCE);
        let slack = 1e-6 * raw.ms;
        // Tips in units of a, closed by a return to the first extreme field.
        let mut fields: Vec<f64> = tips.iter().map(|t| t * raw.a).collect();
        fields.push(fields[0]);
        let mut prev_h = 0.0;
        let mut prev_m = 0.0;
        for &tip in &fields {
            for i in 1..=per_leg {
                let h = prev_h + (tip - prev_h) * i as f64 / per_leg as f64;
                let m = fwd.step(h).unwrap();
                prop_assert!(m.is_finite() && m.abs() <= raw.ms * (1.0 + 1e-6), "m = {m}");
                // M moves with H (F >= 0).
                prop_assert!((m - prev_m) * (h - prev_h) >= -slack * slack.max(1.0),
                    "h {prev_h}->{h}, m {prev_m}->{m}");
                prop_assert!(fwd.slope() >= 0.0 && fwd.slope().is_finite());
                prev_h = h;
                prev_m = m;
            }
        }
    }

    #[test]
    fn inverse_is_finite_and_within_the_field_limit(
        (raw, curve) in valid_params(),
        tips in prop::collection::vec(-1.2f64..1.2, 2..6),
        v_max_in_a in 0.5f64..20.0,
    ) {
        let model = Model::new(raw, curve).unwrap();
        let v_max = v_max_in_a * raw.a;
        let mut inv = Inverse::new(model, DEFAULT_TOLERANCE, v_max).unwrap();
        let mut prev_u = 0.0;
        let mut prev_v = 0.0;
        for &t in &tips {
            let u = t * raw.ms;
            let v = inv.step(u).unwrap();
            prop_assert!(v.is_finite() && v.abs() <= v_max * (1.0 + 1e-12), "v = {v}");
            // Near saturation the integration error may put M a few tolerances past Ms.
            prop_assert!(inv.m().abs() <= raw.ms * (1.0 + 1e-6), "m = {}", inv.m());
            // The field moves with the demand.
            prop_assert!((v - prev_v) * (u - prev_u) >= -1e-9 * v_max * raw.ms, "u {prev_u}->{u} v {prev_v}->{v}");
            prev_u = u;
            prev_v = v;
        }
    }
}

/// Far in saturation M sits on the anhysteretic curve (the pinning lag there,
/// k*dMan/dHe, is below 1e-11 Ms), whatever the history: checked against the
/// closed-form curves after a history that crosses the range where every
/// step is at the explicit stability limit and the pinning switch chatters
/// (1e8 to 1e10 A/m with the paper's a), many times in both directions.
#[test]
fn deep_saturation_stays_on_the_anhysteretic_curve() {
    let man = |curve: Curve, he: f64| {
        let z = he / PAPER.a;
        PAPER.ms
            * match curve {
                Curve::Langevin => 1.0 / z.tanh() - 1.0 / z,
                _ => z.tanh(),
            }
    };
    for curve in [Curve::Ising, Curve::Langevin] {
        let mut fwd = Forward::new(Model::new(PAPER, curve).unwrap(), DEFAULT_TOLERANCE);
        for h in [
            1e4, 1e6, 1e8, 1e10, -1e9, 1e7, -1e15, 3e11, -3e7, 1e15, -1e15, 3e11,
        ] {
            let m = fwd.step(h).unwrap();
            if h.abs() >= 1e10 {
                // He = H + alpha*M, solved by fixed point (alpha*Ms << |H|).
                let mut expected = PAPER.ms * h.signum();
                for _ in 0..3 {
                    expected = man(curve, h + PAPER.alpha * expected);
                }
                let err = (m - expected).abs() / PAPER.ms;
                assert!(err <= 1e-7, "{curve:?} at {h:e}: {err:e}");
            }
            assert!(
                m.abs() <= PAPER.ms * (1.0 + 1e-7),
                "{curve:?} at {h:e}: {m}"
            );
        }
    }
}

#[test]
fn reversals_far_out_in_saturation_are_integrated() {
    // Beyond ~4e14 A/m the first step of a stretch (1e-3 a) is below what the
    // position resolves; the stretch must start anyway, and come back.
    for curve in [Curve::Ising, Curve::Langevin] {
        let model = Model::new(PAPER, curve).unwrap();
        let mut fwd = Forward::new(model, DEFAULT_TOLERANCE);
        for h in [1e17, 0.0, 1e300, -1e300, 1e5] {
            let m = fwd
                .step(h)
                .unwrap_or_else(|e| panic!("{curve:?} to {h:e}: {e}"));
            assert!(
                m.is_finite() && m.abs() <= PAPER.ms * (1.0 + 1e-7),
                "{curve:?} {h:e}: {m}"
            );
            if h.abs() >= 1e17 {
                assert!(
                    (m.abs() - PAPER.ms).abs() < 1e-5 * PAPER.ms,
                    "{curve:?} {h:e}: {m}"
                );
            }
        }
    }
}

#[test]
fn very_large_fields_are_reached_in_few_steps() {
    // Deep saturation: the path to 1e15 A/m must neither fail nor take long
    // (how close M is to the curve there: the test above).
    for curve in [Curve::Ising, Curve::Langevin] {
        let mut fwd = Forward::new(Model::new(PAPER, curve).unwrap(), DEFAULT_TOLERANCE);
        for h in [1e15, -1e15, 3e11, f64::MAX / 4.0] {
            let m = fwd.step(h).unwrap();
            assert!(
                m.is_finite() && (m.abs() - PAPER.ms).abs() < 1e-5 * PAPER.ms,
                "{curve:?} {h}: {m}"
            );
        }
    }
}

#[test]
fn the_largest_fields_and_field_limits_are_reached_not_overflowed() {
    // Steps grow with the distance from the origin; near the largest f64 a
    // step's end must not overflow (it would leave a NaN in the state). M
    // there is Ms to the tolerance (the test above: within 1e-5 Ms).
    for curve in [Curve::Ising, Curve::Langevin] {
        let model = Model::new(PAPER, curve).unwrap();
        let mut fwd = Forward::new(model, DEFAULT_TOLERANCE);
        for h in [f64::MAX, -f64::MAX, 1.7e308, 0.0] {
            let m = fwd.step(h).unwrap();
            assert!(
                m.is_finite() && m.abs() < 1.00001 * PAPER.ms,
                "{curve:?} {h}: {m}"
            );
        }
        for v_max in [1.7e308, f64::MAX] {
            let mut inv = Inverse::new(model, DEFAULT_TOLERANCE, v_max).unwrap();
            assert_eq!(inv.step(2.0 * PAPER.ms).unwrap(), v_max, "{curve:?}");
            let m = inv.m();
            assert!(
                inv.saturated() && m.is_finite() && m < 1.00001 * PAPER.ms,
                "{m}"
            );
            let v = inv.step(-0.5 * PAPER.ms).unwrap();
            assert!(
                v.is_finite() && v < 0.0 && !inv.saturated(),
                "{curve:?}: {v}"
            );
            assert_eq!(inv.m(), -0.5 * PAPER.ms);
        }
    }
}

#[test]
fn a_field_limit_lowered_below_the_command_holds_it_until_the_demand_turns() {
    // The state carries over a parameter change: v beyond the new limit stays
    // where it is while the demand pushes on (saturated), and moves back
    // from there, with no jump, when it turns.
    for curve in [Curve::Ising, Curve::Langevin] {
        let model = Model::new(PAPER, curve).unwrap();
        let mut inv = Inverse::new(model, DEFAULT_TOLERANCE, 1e6).unwrap();
        let mut fwd = Forward::new(model, 1e-12);
        let v0 = inv.step(0.8 * PAPER.ms).unwrap();
        fwd.step(v0).unwrap();
        inv.set_field_limit(0.2 * v0).unwrap();
        assert_eq!(inv.step(0.85 * PAPER.ms).unwrap(), v0);
        assert!(inv.saturated());
        assert_eq!(inv.m(), 0.8 * PAPER.ms);
        let mut last = v0;
        for i in 1..=20 {
            let u = (0.8 - 0.01 * i as f64) * PAPER.ms;
            let v = inv.step(u).unwrap();
            assert!(v <= last && !inv.saturated(), "{curve:?} {u}: {v}");
            assert!(
                (fwd.step(v).unwrap() - u).abs() < 1e-7 * PAPER.ms,
                "{curve:?} {u}"
            );
            last = v;
        }
    }
}

#[test]
fn motion_sliding_along_the_switch_is_integrated_in_few_steps() {
    // c -> 1 with a strong pinning (sets the fitter's optimizer visits): on
    // the virgin curve M follows Man with Man - M at the rounding's scale,
    // each side's branch leading back across the switch. A step that starts
    // across the switch on a side's branch must give way to the points' own
    // (on a side's only, each step advanced ~5% of its length: 1e5-1e6
    // evaluations for this move).
    for k in [2e3, 21495.0, 8e4] {
        let raw = RawParams {
            ms: 765117.7410920192,
            a: 156808.85295714604,
            alpha: 0.04586020633330303,
            k,
            c: 0.999999999,
        };
        let model = Model::new(raw, Curve::Ising).unwrap();
        let reference = Forward::new(model, 1e-12).evaluate(1.5e6).unwrap().m;
        for tol in [DEFAULT_TOLERANCE, 1e-6] {
            let e = Forward::new(model, tol).evaluate(1.5e6).unwrap();
            assert!(e.evaluations < 20_000, "k {k} tol {tol}: {}", e.evaluations);
            let err = (e.m - reference).abs() / raw.ms;
            assert!(err <= 10.0 * tol, "k {k} tol {tol}: {err:e}");
        }
    }
}

//! The adaptive compensator in the co-simulation wiring of two FMU instances
//! (tests/common/cosim.rs) against actuators of known, different or
//! drifting parameters: the estimates against the known truth, the tracking
//! error against the goals; its safety rules; without adaptation the
//! compensator bit for bit; its memory.

mod common;

use common::cosim::{errors_per_period, estimate_errors, within_from, Record, Run, Wave};
use common::piecewise;
use ja_physics::adaptive::{
    AdaptError, AdaptSettings, Adaptive, AdaptiveMemory, Estimated, ParameterSet,
};
use ja_physics::{Curve, Inverse, Model, RawParams, DEFAULT_FIELD_LIMIT, DEFAULT_TOLERANCE, PAPER};

const STEPS: usize = 1000;
const AMPLITUDE: f64 = 0.85 * PAPER.ms;
const NOISE: f64 = 0.005 * PAPER.ms;

fn settings(parameters: &[Estimated]) -> AdaptSettings {
    let mut s = AdaptSettings::new(PAPER.ms);
    s.parameters = ParameterSet::of(parameters);
    s
}

fn run(
    curve: Curve,
    actuator: impl Fn(f64) -> RawParams + 'static,
    demand: impl Fn(f64) -> f64 + 'static,
    seconds: usize,
    adapt: Option<AdaptSettings>,
) -> Vec<Record> {
    Run {
        curve,
        nominal: PAPER,
        actuator: Box::new(actuator),
        demand: Box::new(demand),
        steps_per_second: STEPS,
        seconds,
        noise: NOISE,
        offset: 0.0,
        seed: 11,
        tolerance: DEFAULT_TOLERANCE,
        adapt,
    }
    .run()
}

fn max_from(errors: &[f64], first: usize) -> f64 {
    errors.iter().skip(first).fold(0.0, |m, &e| m.max(e))
}

fn compensator(curve: Curve, settings: AdaptSettings, adapt: bool) -> Adaptive {
    let model = Model::new(PAPER, curve).expect("the paper's parameters");
    let inverse = Inverse::new(model, DEFAULT_TOLERANCE, DEFAULT_FIELD_LIMIT).expect("a limit");
    let mut c = Adaptive::new(inverse, settings).expect("valid settings");
    c.set_adapt(adapt).expect("a curve to adapt on");
    c
}

#[test]
fn a_drifting_actuator_is_followed() {
    // The drift: Ms -5 %, a +5 % linearly over 60 periods.
    let drift = |t: f64| {
        let s = (t / 60.0).min(1.0);
        RawParams {
            ms: PAPER.ms * (1.0 - 0.05 * s),
            a: PAPER.a * (1.0 + 0.05 * s),
            ..PAPER
        }
    };
    for wave in [Wave::Triangle, Wave::Sine] {
        let demand = move |t| AMPLITUDE * wave.at(t);
        let off = errors_per_period(
            &run(Curve::Ising, drift, demand, 60, None),
            STEPS,
            AMPLITUDE,
        );
        let adapt = Some(AdaptSettings::new(PAPER.ms));
        let on = errors_per_period(
            &run(Curve::Ising, drift, demand, 60, adapt),
            STEPS,
            AMPLITUDE,
        );
        // Without adaptation the error grows to several % ...
        assert!(off[59] > 0.05, "{wave:?}: {}", off[59]);
        // ... with it, it stays within 0.5 % of the amplitude from the 5th
        // period on.
        assert!(max_from(&on, 5) <= 0.005, "{wave:?}: {:?}", on);
    }
}

#[test]
fn a_wrong_start_converges_to_the_actuators_parameters() {
    let wrong = |_| RawParams {
        ms: PAPER.ms * 1.05,
        a: PAPER.a * 0.92,
        k: PAPER.k * 1.2,
        ..PAPER
    };
    let parameters = [Estimated::Ms, Estimated::A, Estimated::K];
    for wave in [Wave::Triangle, Wave::Sine] {
        let demand = move |t| AMPLITUDE * wave.at(t);
        let records = run(Curve::Ising, wrong, demand, 20, Some(settings(&parameters)));
        let estimates = estimate_errors(&records, STEPS, &parameters[..2]);
        let within = within_from(&estimates, 0.005).expect("Ms and a converge");
        assert!(
            within <= 10,
            "{wave:?}: Ms and a within 0.5 % only from period {within}"
        );
        let errors = errors_per_period(&records, STEPS, AMPLITUDE);
        assert!(
            max_from(&errors, within.max(1)) <= 0.003,
            "{wave:?}: {errors:?}"
        );
    }
}

#[test]
fn the_langevin_curve_adapts_too() {
    let wrong = |_| RawParams {
        ms: PAPER.ms * 1.05,
        a: PAPER.a * 0.92,
        ..PAPER
    };
    let demand = |t| AMPLITUDE * Wave::Triangle.at(t);
    let records = run(
        Curve::Langevin,
        wrong,
        demand,
        10,
        Some(AdaptSettings::new(PAPER.ms)),
    );
    let estimates = estimate_errors(&records, STEPS, &[Estimated::Ms, Estimated::A]);
    let within = within_from(&estimates, 0.005).expect("Ms and a converge");
    assert!(within <= 5, "within 0.5 % from period {within}");
    let errors = errors_per_period(&records, STEPS, AMPLITUDE);
    assert!(max_from(&errors, within.max(1)) <= 0.003, "{errors:?}");
}

#[test]
fn an_exact_actuator_is_not_harmed() {
    for wave in [Wave::Triangle, Wave::Sine] {
        let demand = move |t| AMPLITUDE * wave.at(t);
        let off = errors_per_period(
            &run(Curve::Ising, |_| PAPER, demand, 100, None),
            STEPS,
            AMPLITUDE,
        );
        let adapt = Some(AdaptSettings::new(PAPER.ms));
        let records = run(Curve::Ising, |_| PAPER, demand, 100, adapt);
        let on = errors_per_period(&records, STEPS, AMPLITUDE);
        for (period, (a, b)) in off.iter().zip(&on).enumerate() {
            assert!(
                b - a <= 5e-4,
                "{wave:?}, period {period}: {a} without, {b} with"
            );
        }
        let estimates = estimate_errors(&records, STEPS, &[Estimated::Ms, Estimated::A]);
        let worst = estimates.iter().flatten().fold(0.0f64, |m, &x| m.max(x));
        assert!(worst <= 2e-3, "{wave:?}: estimates {worst} from nominal");
    }
}

#[test]
fn a_sensors_zero_error_is_taken_by_the_offset() {
    // A zero error of 1 % of Ms on every measurement of an exact actuator:
    // the offset estimate takes it, the parameters stay.
    let records = Run {
        curve: Curve::Ising,
        nominal: PAPER,
        actuator: Box::new(|_| PAPER),
        demand: Box::new(|t| AMPLITUDE * Wave::Triangle.at(t)),
        steps_per_second: STEPS,
        seconds: 20,
        noise: NOISE,
        offset: 0.01 * PAPER.ms,
        seed: 4,
        tolerance: DEFAULT_TOLERANCE,
        adapt: Some(AdaptSettings::new(PAPER.ms)),
    }
    .run();
    let estimates = estimate_errors(&records, STEPS, &[Estimated::Ms, Estimated::A]);
    let worst = estimates.iter().flatten().fold(0.0f64, |m, &x| m.max(x));
    assert!(worst <= 2e-3, "estimates {worst} from nominal");
    let errors = errors_per_period(&records, STEPS, AMPLITUDE);
    assert!(max_from(&errors, 0) <= 5e-4, "{errors:?}");
}

#[test]
fn a_constant_or_tiny_demand_leaves_the_estimates_alone() {
    // The triangle, held for 100 periods' time at half its amplitude while
    // rising, then resumed; the actuator's Ms and a wrong, so that the
    // estimates are moving when the hold begins.
    let (start, span) = (5.125, 100.0);
    let held = move |t: f64| {
        let t = if t < start {
            t
        } else if t < start + span {
            start
        } else {
            t - span
        };
        AMPLITUDE * Wave::Triangle.at(t)
    };
    let wrong = |_| RawParams {
        ms: PAPER.ms * 1.05,
        a: PAPER.a * 0.92,
        ..PAPER
    };
    let mut track = Vec::new();
    let records = Run {
        curve: Curve::Ising,
        nominal: PAPER,
        actuator: Box::new(wrong),
        demand: Box::new(held),
        steps_per_second: STEPS,
        seconds: 110,
        noise: NOISE,
        offset: 0.0,
        seed: 5,
        tolerance: DEFAULT_TOLERANCE,
        adapt: Some(AdaptSettings::new(PAPER.ms)),
    }
    .run_with(|_, c| track.push(c.memory()));
    let first = (start * STEPS as f64).round() as usize;
    let last = first + (span * STEPS as f64).round() as usize;
    // The first step of the hold moves to the held demand, the second pairs
    // its measurement with that move's (new) point; from then on the
    // estimates, the compensator's model and v stay, bit for bit.
    for k in first + 2..last {
        assert_eq!(
            track[k].inverse.model,
            track[first + 1].inverse.model,
            "step {k}"
        );
        assert_eq!(
            track[k].estimator.theta,
            track[first + 1].estimator.theta,
            "step {k}"
        );
        assert_eq!(
            records[k].v.to_bits(),
            records[first].v.to_bits(),
            "step {k}"
        );
    }
    // No jump in v when the triangle resumes: its steps are as long as
    // before the hold.
    let dv = |k: usize| (records[k].v - records[k - 1].v).abs();
    let before = (first - 20..first).map(dv).fold(0.0, f64::max);
    let after = (last..last + 20).map(dv).fold(0.0, f64::max);
    assert!(
        after <= 1.5 * before,
        "|dv| {after} after the hold, {before} before"
    );

    // A triangle of 1 % of Ms excites nothing: the estimates stay nominal.
    let tiny = |t| 0.01 * PAPER.ms * Wave::Triangle.at(t);
    let records = run(
        Curve::Ising,
        |_| PAPER,
        tiny,
        30,
        Some(AdaptSettings::new(PAPER.ms)),
    );
    assert!(records.iter().all(|r| r.estimates == PAPER));
}

#[test]
fn without_adaptation_it_is_the_compensator_bit_for_bit() {
    // Reversals, minor loops and a demand beyond the field limit.
    let ms = PAPER.ms;
    let demands = piecewise(
        &[
            0.0,
            0.9 * ms,
            -0.5 * ms,
            0.3 * ms,
            0.1 * ms,
            0.9999 * ms,
            0.2 * ms,
        ],
        97,
    );
    for curve in [Curve::Ising, Curve::Langevin] {
        let model = Model::new(PAPER, curve).expect("the paper's parameters");
        let mut plain = Inverse::new(model, DEFAULT_TOLERANCE, 3e5).expect("a limit");
        let mut c = Adaptive::new(plain.clone(), AdaptSettings::new(ms)).expect("settings");
        for (i, &u) in demands.iter().enumerate() {
            // The measurement and the time are not used: not even a NaN.
            let e = c.evaluate(u, f64::NAN, -1.0).expect("a finite demand");
            let p = plain.evaluate(u).expect("a finite demand");
            assert_eq!(e.inverse, p, "{curve:?} sample {i}");
            let unmeasured = c.evaluate_unmeasured(u).expect("a finite demand");
            assert_eq!(unmeasured.inverse, p, "{curve:?} sample {i}");
            if i % 2 == 0 {
                c.commit(&e);
                plain.commit(&p);
            } else {
                assert_eq!(
                    c.step(u, f64::NAN, 0.0).expect("finite"),
                    plain.step(u).expect("finite")
                );
            }
            assert_eq!(c.memory().inverse, plain.memory(), "{curve:?} sample {i}");
        }
        assert_eq!(c.estimates(), PAPER);
    }
}

#[test]
fn a_move_without_a_measurement_keeps_the_estimator() {
    // The move that leaves initialization: no response is measured yet.
    // The estimator stays as it is; the first measurement afterwards pairs
    // with the moved point (a fresh one).
    let mut c = compensator(Curve::Ising, AdaptSettings::new(PAPER.ms), true);
    let before = c.memory().estimator;
    let eval = c.evaluate_unmeasured(0.3 * PAPER.ms).expect("reachable");
    assert!(eval.update.is_none());
    c.commit(&eval);
    assert_eq!(c.memory().estimator, before);
    assert!(c.memory().fresh);
    assert!(c.sensitivity().iter().any(|&s| s != 0.0));
    let eval = c
        .evaluate(0.31 * PAPER.ms, 1.01 * c.m(), 1e-3)
        .expect("plausible");
    assert!(eval.update.is_some_and(|u| u.fresh));
}

#[test]
fn the_estimates_change_without_a_jump_in_v() {
    // At every step of a wrong start, the command the new estimates give
    // against the one the estimates before the step would have given: the
    // difference is a small part of the step's own move (the state (v, M)
    // carries over; the new parameters change only the slope along which v
    // moves to u_d), and where the demand stays, v stays whatever the
    // estimates do.
    let wrong = RawParams {
        ms: PAPER.ms * 1.05,
        a: PAPER.a * 0.92,
        ..PAPER
    };
    let settings = AdaptSettings::new(PAPER.ms);
    let mut c = compensator(Curve::Ising, settings, true);
    let mut actuator =
        ja_physics::Forward::new(Model::new(wrong, Curve::Ising).expect("valid"), 1e-8);
    let mut noise = common::cosim::Gaussian::new(3);
    let (mut changed, mut held, mut m_meas) = (0, 0, 0.0);
    for k in 0..6 * STEPS {
        let t = k as f64 / STEPS as f64;
        // Held for a step now and then.
        let u = AMPLITUDE * Wave::Triangle.at(if k % 97 == 0 { t - 1e-3 } else { t });
        let before = c.inverse().evaluate(u).expect("reachable").v;
        let eval = c
            .evaluate(u, m_meas, 1e-3)
            .expect("a plausible measurement");
        if eval.model() != c.inverse().model() {
            changed += 1;
            let own_move = (before - c.v()).abs();
            let jump = (eval.v() - before).abs();
            // Measured: at most 4.8 % of the move, in the first periods,
            // where the estimates move by max_step per update.
            assert!(
                jump <= 0.1 * own_move,
                "step {k}: {jump} for a move of {own_move}"
            );
        }
        if u == c.m() {
            held += 1;
            assert_eq!(eval.v(), c.v(), "step {k}");
        }
        c.commit(&eval);
        m_meas = actuator.step(c.v()).expect("finite") + NOISE * noise.next();
    }
    assert!(changed > 100, "{changed} changes of the estimates");
    assert!(held > 30, "{held} held steps");
}

#[test]
fn measurements_are_refused_with_a_message_and_nothing_changes() {
    let mut c = compensator(Curve::Ising, AdaptSettings::new(PAPER.ms), true);
    for k in 1..=300 {
        let u = AMPLITUDE * Wave::Triangle.at(k as f64 * 1e-3);
        c.step(u, c.m(), 1e-3).expect("its own prediction");
    }
    let before = c.memory();
    let u = c.m() + 1e3;
    let cases: [(f64, f64, &str); 6] = [
        (f64::NAN, 1e-3, "M_meas = NaN is not finite"),
        (f64::INFINITY, 1e-3, "M_meas = inf is not finite"),
        (2.0 * PAPER.ms, 1e-3, "lies beyond 1.5*Ms_est"),
        (-1.6 * PAPER.ms, 1e-3, "lies beyond 1.5*Ms_est"),
        (c.m() + 0.5 * PAPER.ms, 1e-3, "predicted standard deviation"),
        (c.m(), 0.0, "must be finite and > 0"),
    ];
    for (m_meas, dt, message) in cases {
        let e = c.step(u, m_meas, dt).expect_err("refused");
        assert!(e.to_string().contains(message), "{e}");
        assert!(
            matches!(
                e,
                AdaptError::NonFinite(_)
                    | AdaptError::BeyondSaturation { .. }
                    | AdaptError::Outlier { .. }
                    | AdaptError::TimeStep(_)
            ),
            "{e:?}"
        );
        assert_eq!(c.memory(), before, "{message}");
    }
    // A plausible one is taken.
    c.step(u, c.m() + 0.001 * PAPER.ms, 1e-3)
        .expect("a plausible measurement");
}

#[test]
fn estimates_stay_valid_and_move_by_bounded_steps() {
    // Estimating alpha with Ms and a, the actuator's coupling alpha*Ms/a
    // beyond the estimator's limit 0.99 (its own 0.995, valid): the
    // estimates stop at the limit, and no update moves any estimate by more
    // than max_step (relative).
    let nominal = RawParams {
        alpha: 0.97 * PAPER.a / PAPER.ms,
        ..PAPER
    };
    let actuator = RawParams {
        alpha: 0.995 * PAPER.a / PAPER.ms,
        ..PAPER
    };
    let mut s = settings(&[Estimated::Ms, Estimated::A, Estimated::Alpha]);
    s.max_step = 5e-4;
    // So close to the bound the curve is steep, and the first residuals lie
    // far beyond what a prior spread of 10 % explains.
    s.outlier = 1e3;
    let mut track = Vec::new();
    Run {
        curve: Curve::Ising,
        nominal,
        actuator: Box::new(move |_| actuator),
        demand: Box::new(|t| 0.7 * PAPER.ms * Wave::Triangle.at(t)),
        steps_per_second: STEPS,
        seconds: 10,
        noise: NOISE,
        offset: 0.0,
        seed: 2,
        tolerance: DEFAULT_TOLERANCE,
        adapt: Some(s),
    }
    .run_with(|_, c| track.push((c.estimates(), c.last_update().is_some_and(|u| u.projected))));
    let coupling = |r: &RawParams| r.alpha * r.ms / r.a;
    let mut projected = 0;
    for w in track.windows(2) {
        let ((a, _), (b, p)) = (w[0], w[1]);
        assert!(Model::new(b, Curve::Ising).is_ok());
        assert!(coupling(&b) <= 0.99 * (1.0 + 1e-12), "{}", coupling(&b));
        assert!((b.ms / a.ms).ln().abs() <= 5e-4 * (1.0 + 1e-9));
        assert!((b.a / a.a).ln().abs() <= 5e-4 * (1.0 + 1e-9));
        assert!(((b.alpha - a.alpha) / nominal.alpha).abs() <= 5e-4 * (1.0 + 1e-9));
        projected += usize::from(p);
    }
    assert!(projected > 0, "the limit was never reached");
    let last = track.last().expect("a run").0;
    assert!(coupling(&last) > 0.98, "{}", coupling(&last));
}

#[test]
fn the_memory_continues_bit_identically() {
    let wrong = |_| RawParams {
        ms: PAPER.ms * 1.03,
        a: PAPER.a * 0.96,
        ..PAPER
    };
    let demand = |t| AMPLITUDE * Wave::Sine.at(t);
    let mut memories: Vec<AdaptiveMemory> = Vec::new();
    let records = Run {
        curve: Curve::Ising,
        nominal: PAPER,
        actuator: Box::new(wrong),
        demand: Box::new(demand),
        steps_per_second: STEPS,
        seconds: 4,
        noise: NOISE,
        offset: 0.0,
        seed: 8,
        tolerance: DEFAULT_TOLERANCE,
        adapt: Some(AdaptSettings::new(PAPER.ms)),
    }
    .run_with(|_, c| memories.push(c.memory()));
    // Restored at step 2500, fed the same inputs: the same commands,
    // estimates and memories, bit for bit.
    let k0 = 2500;
    let mut restored = Adaptive::from_memory(&memories[k0]).expect("a valid memory");
    assert_eq!(restored.memory(), memories[k0]);
    let mut noise = common::cosim::Gaussian::new(8);
    let mut m_meas = Vec::with_capacity(records.len());
    let mut previous = noise.next() * NOISE;
    for r in &records {
        m_meas.push(previous);
        previous = r.m + NOISE * noise.next();
    }
    for k in k0 + 1..records.len() {
        let v = restored
            .step(records[k].u_d, m_meas[k], 1e-3)
            .expect("as before");
        assert_eq!(v.to_bits(), records[k].v.to_bits(), "step {k}");
        assert_eq!(restored.memory(), memories[k], "step {k}");
    }
}

#[test]
fn a_corrupted_memory_is_refused() {
    let mut c = compensator(Curve::Ising, AdaptSettings::new(PAPER.ms), true);
    for k in 1..=500 {
        let u = AMPLITUDE * Wave::Triangle.at(k as f64 * 1e-3);
        c.step(u, c.m() * 1.01, 1e-3).expect("plausible");
    }
    let good = c.memory();
    assert!(Adaptive::from_memory(&good).is_ok());
    let mut cases: Vec<(AdaptiveMemory, &str)> = Vec::new();
    let mut m = good;
    m.estimator.information[0][1] = f64::NAN;
    cases.push((m, "not finite"));
    let mut m = good;
    m.estimator.information[0][1] *= 1.5;
    cases.push((m, "not symmetric"));
    let mut m = good;
    m.estimator.information[9][9] = 1.0;
    cases.push((m, "more unknowns"));
    let mut m = good;
    m.estimator.theta[0] = 10.0;
    cases.push((m, "outside the valid set"));
    let mut m = good;
    m.estimator.information[0][0] = -1.0;
    cases.push((m, "not positive definite"));
    let mut m = good;
    m.sensitivity.s[0] = f64::INFINITY;
    cases.push((m, "sensitivities are not finite"));
    let mut m = good;
    m.settings.time_constant = 0.0;
    cases.push((m, "time_constant"));
    for (m, message) in cases {
        let e = Adaptive::from_memory(&m).expect_err(message);
        assert!(e.to_string().contains(message), "{e}");
    }
}

#[test]
fn settings_and_curves_are_checked() {
    let model = Model::new(PAPER, Curve::Ising).expect("valid");
    let inverse = Inverse::new(model, DEFAULT_TOLERANCE, DEFAULT_FIELD_LIMIT).expect("a limit");
    let base = AdaptSettings::new(PAPER.ms);
    type Change = fn(&mut AdaptSettings);
    let cases: [(Change, &str); 8] = [
        (
            |s| s.time_constant = 0.0,
            "invalid parameter time_constant = 0: must satisfy finite and time_constant > 0",
        ),
        (
            |s| s.noise = f64::NAN,
            "invalid parameter noise = NaN: must satisfy finite and noise > 0",
        ),
        (
            |s| s.parameters = ParameterSet::EMPTY,
            "at least one parameter estimated",
        ),
        (|s| s.max_step = -1.0, "max_step"),
        (|s| s.min_step = 1.0, "min_step"),
        (|s| s.range = 1.0, "0 < range < 1"),
        (|s| s.resolution = 0.0, "resolution"),
        (|s| s.significance = 0.5, "significance >= 1"),
    ];
    for (change, message) in cases {
        let mut s = base;
        change(&mut s);
        let e = Adaptive::new(inverse.clone(), s).expect_err(message);
        assert!(e.to_string().contains(message), "{e}");
    }
    // The anisotropic curve has no closed-form second derivative: it runs
    // without adaptation and refuses to adapt.
    let curve = Curve::Anisotropic { beta: 1.0, t: 1.0 };
    let model = Model::new(PAPER, curve).expect("valid");
    let inverse = Inverse::new(model, DEFAULT_TOLERANCE, DEFAULT_FIELD_LIMIT).expect("a limit");
    let mut c = Adaptive::new(inverse, base).expect("valid settings");
    c.step(1e5, 0.0, 1e-3).expect("without adaptation");
    let e = c.set_adapt(true).expect_err("no gradient");
    assert!(
        e.to_string()
            .contains("adaptation needs the Ising or Langevin curve"),
        "{e}"
    );
    assert!(!c.adapt());
}

//! The adaptive compensator in the FMU (docs/adaptive.md, "In the FMU")
//! through the exported functions: which step reads which measurement, with
//! which time since the last one, against the physics crate's adaptive
//! compensator driven by those rules written out here; a refused
//! measurement; switching adaptation on and off; new nominal parameters;
//! input derivatives; the dynamic field, the flux drive and the temperature;
//! the FMU state. How well it estimates is the physics' (physics/tests/
//! adaptive.rs) and, through FMPy, tests/python/test_adaptive.py's.

mod common;

use common::Fmu;
use ja_physics::adaptive::{AdaptSettings, Adaptive, Estimated, ParameterSet};
use ja_physics::dynamic::{compensator, DynamicParams, EddyGeometry};
use ja_physics::{Curve, Inverse, Model, RawParams, DEFAULT_FIELD_LIMIT, PAPER};
use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmi2::types::*;
use jiles_atherton::fmu::interface::vr;

const H: f64 = 1e-3;
const MS: f64 = PAPER.ms;
/// The start value of adapt_noise.
const NOISE: f64 = 3825.0;
/// The start value of the tolerance.
const TOLERANCE: f64 = 1e-8;

/// A 1 Hz triangle of 0.85 Ms at time t.
fn demand(t: f64) -> f64 {
    let ph = t - t.floor();
    let x = if ph < 0.25 {
        4.0 * ph
    } else if ph < 0.75 {
        2.0 - 4.0 * ph
    } else {
        4.0 * ph - 4.0
    };
    0.85 * MS * x
}

/// A deterministic "noise" of about `scale`, different at every step.
fn wobble(k: usize, scale: f64) -> f64 {
    scale * ((k as f64 * 0.7548776662).fract() - 0.5) * 3.4
}

fn ok(f: &Fmu, s: fmi2Status, what: &str) {
    assert!(
        s == fmi2OK || s == fmi2Warning,
        "{what}: {}",
        f.last_error()
    );
}

/// An instance with `adapt` set (and `more` set too) before initialization.
fn instance(adapt: bool, more: &[(u32, f64)]) -> Fmu {
    let f = Fmu::new();
    ok(&f, f.set_boolean(vr::ADAPT, adapt), "set adapt");
    for &(r, x) in more {
        ok(&f, f.set_real(&[r], &[x]), "set a parameter");
    }
    f.initialize();
    f
}

/// The actuator the compensator drives: another instance, its parameters
/// `raw`.
fn actuator(raw: RawParams) -> Fmu {
    let f = Fmu::new();
    ok(
        &f,
        f.set_real(
            &[vr::MS, vr::A, vr::ALPHA, vr::K, vr::C],
            &[raw.ms, raw.a, raw.alpha, raw.k, raw.c],
        ),
        "set the actuator's parameters",
    );
    f.initialize();
    f
}

/// The rules of docs/adaptive.md ("In the FMU") on the physics' adaptive
/// compensator: initialization is a move without a measurement; the step
/// from t_k reads M_meas with the time since the last measurement, the
/// length of the step that ended at t_k, if that step was taken with
/// adaptation on; the first step after initialization (or after adaptation
/// is switched on) reads none.
struct Rules {
    adaptive: Adaptive,
    last_step: f64,
}

impl Rules {
    fn new(nominal: RawParams, settings: AdaptSettings, u0: f64) -> Rules {
        let model = Model::new(nominal, Curve::Ising).expect("valid");
        let inverse = Inverse::new(model, TOLERANCE, DEFAULT_FIELD_LIMIT).expect("valid");
        let mut adaptive = Adaptive::new(inverse, settings).expect("valid settings");
        adaptive.set_adapt(true).expect("Ising");
        let e = adaptive.evaluate_unmeasured(u0).expect("reachable");
        adaptive.commit(&e);
        Rules {
            adaptive,
            last_step: 0.0,
        }
    }

    /// The step with u_d = `u` (held), M_meas = `m`, of length `h`: v.
    fn step(&mut self, u: f64, m: f64, h: f64) -> f64 {
        let e = if self.adaptive.adapt() && self.last_step > 0.0 {
            self.adaptive.evaluate(u, m, self.last_step)
        } else {
            self.adaptive.evaluate_unmeasured(u)
        }
        .expect("a step");
        self.adaptive.commit(&e);
        self.last_step = if self.adaptive.adapt() { h } else { 0.0 };
        e.v()
    }

    fn set_adapt(&mut self, on: bool) {
        if on && !self.adaptive.adapt() {
            self.last_step = 0.0;
        }
        self.adaptive.set_adapt(on).expect("Ising");
        if !on {
            self.last_step = 0.0;
        }
    }
}

fn settings() -> AdaptSettings {
    let mut s = AdaptSettings::new(MS);
    s.noise = NOISE;
    s
}

fn wrong() -> RawParams {
    RawParams {
        ms: MS * 1.05,
        a: PAPER.a * 0.92,
        ..PAPER
    }
}

/// One co-simulation step of `comp` and `act` (Gauss-Seidel): the
/// compensator takes u_d and M_meas at t and commits v at t + h, the
/// actuator moves to it. Returns (v, M).
fn cosim_step(comp: &Fmu, act: &Fmu, t: f64, u: f64, m_meas: f64) -> (f64, f64) {
    ok(
        comp,
        comp.set_real(&[vr::U_D, vr::M_MEAS], &[u, m_meas]),
        "set u_d, M_meas",
    );
    ok(comp, comp.step(t, H), "compensator step");
    let v = comp.real(vr::V);
    ok(act, act.set_real(&[vr::H], &[v]), "set H");
    ok(act, act.step(t, H), "actuator step");
    (v, act.real(vr::M))
}

fn same(a: f64, b: f64, what: &str) {
    assert_eq!(a.to_bits(), b.to_bits(), "{what}: {a:e} vs {b:e}");
}

#[test]
fn each_step_reads_the_measurement_of_the_committed_command() {
    let comp = instance(true, &[]);
    let act = actuator(wrong());
    let mut rules = Rules::new(PAPER, settings(), 0.0);
    let mut m = act.real(vr::M);
    let mut moved = false;
    for k in 0..2500 {
        let t = k as f64 * H;
        let u = demand(t + H);
        let m_meas = m + wobble(k, NOISE);
        let (v, m_act) = cosim_step(&comp, &act, t, u, m_meas);
        same(v, rules.step(u, m_meas, H), &format!("v at step {k}"));
        let est = rules.adaptive.estimates();
        let sd = rules.adaptive.uncertainty();
        for (p, value, deviation) in [
            (Estimated::Ms, vr::MS_EST, vr::MS_EST_SD),
            (Estimated::A, vr::A_EST, vr::A_EST_SD),
            (Estimated::Alpha, vr::ALPHA_EST, vr::ALPHA_EST_SD),
            (Estimated::K, vr::K_EST, vr::K_EST_SD),
            (Estimated::C, vr::C_EST, vr::C_EST_SD),
        ] {
            same(comp.real(value), p.value_of(&est), "an estimate");
            same(
                comp.real(deviation),
                sd[p as usize].unwrap_or(0.0),
                "a standard deviation",
            );
        }
        moved |= est.ms != MS;
        m = m_act;
    }
    assert!(moved, "the estimates never moved");
    let ms = comp.real(vr::MS_EST);
    assert!((ms / wrong().ms - 1.0).abs() < 5e-3, "Ms_est = {ms}");
}

#[test]
fn the_first_step_reads_no_measurement_and_the_second_does() {
    let f = instance(true, &[]);
    // Whatever M_meas is at the first step, it is not read.
    ok(&f, f.set_real(&[vr::U_D, vr::M_MEAS], &[1e5, 1e9]), "set");
    ok(&f, f.step(0.0, H), "the first step");
    // The second one reads it, and refuses it.
    f.clear_log();
    assert_eq!(f.step(H, H), fmi2Error);
    let msg = f.last_error();
    assert!(
        msg.contains("fmi2DoStep: M_meas = 1e9 A/m lies beyond 1.5*Ms_est = 1.1475e6 A/m; the measurement is refused"),
        "{msg}"
    );
}

#[test]
fn without_adaptation_m_meas_is_not_read() {
    // adapt = false: wild measurements change nothing, bit for bit, against
    // an instance whose M_meas is never set.
    let a = instance(false, &[]);
    let b = instance(false, &[]);
    for k in 0..1500 {
        let t = k as f64 * H;
        let u = demand(t + H);
        ok(
            &a,
            a.set_real(
                &[vr::U_D, vr::H, vr::M_MEAS],
                &[u, 0.5 * u, 1e300 * wobble(k, 1.0)],
            ),
            "set",
        );
        ok(&b, b.set_real(&[vr::U_D, vr::H], &[u, 0.5 * u]), "set");
        ok(&a, a.step(t, H), "step");
        ok(&b, b.step(t, H), "step");
        for r in [vr::V, vr::M, vr::B_OF_H] {
            same(a.real(r), b.real(r), "an output");
        }
    }
    // The estimate outputs give the parameters used, without deviation.
    for (r, x) in [(vr::MS_EST, MS), (vr::A_EST, PAPER.a), (vr::C_EST, PAPER.c)] {
        assert_eq!(a.real(r), x);
    }
    assert_eq!(a.real(vr::MS_EST_SD), 0.0);
}

#[test]
fn a_refused_measurement_is_an_error_and_commits_nothing() {
    let a = instance(true, &[]);
    let b = instance(true, &[]);
    let act = actuator(wrong());
    let act_b = actuator(wrong());
    let mut m = 0.0;
    let mut t = 0.0;
    for k in 0..400 {
        let u = demand(t + H);
        cosim_step(&b, &act_b, t, u, m);
        m = cosim_step(&a, &act, t, u, m).1;
        t += H;
        let _ = k;
    }
    let before = a.get_state();
    for (bad, message) in [
        (1e9, "M_meas = 1e9 A/m lies beyond 1.5*Ms_est"),
        (-1.1e6, "times its predicted standard deviation"),
    ] {
        a.clear_log();
        ok(
            &a,
            a.set_real(&[vr::U_D, vr::M_MEAS], &[demand(t + H), bad]),
            "set",
        );
        assert_eq!(a.step(t, H), fmi2Error, "M_meas = {bad}");
        let msg = a.last_error();
        assert!(msg.contains(message), "{msg}");
        assert!(msg.contains("the measurement is refused"), "{msg}");
        // The instance is in state error; a saved state brings it back.
        assert_eq!(a.step(t, H), fmi2Error);
        assert!(a.last_error().contains("illegal call in state error"));
        assert_eq!(unsafe { fmi2SetFMUstate(a.c, before) }, fmi2OK);
    }
    // With a good value it continues as if the bad ones had never been.
    for _ in 0..300 {
        let u = demand(t + H);
        let (vb, _) = cosim_step(&b, &act_b, t, u, m);
        let (va, ma) = cosim_step(&a, &act, t, u, m);
        same(va, vb, "v after the refused measurements");
        same(a.real(vr::MS_EST), b.real(vr::MS_EST), "Ms_est");
        m = ma;
        t += H;
    }
    // A non-finite value is refused when it is set, as for any input.
    a.clear_log();
    assert_eq!(a.set_real(&[vr::M_MEAS], &[f64::NAN]), fmi2Error);
    assert!(a
        .last_error()
        .contains("fmi2SetReal: input M_meas = NaN: inputs must be finite"));
}

#[test]
fn a_restored_state_continues_bit_for_bit_while_adapting() {
    let a = instance(true, &[]);
    let act = actuator(wrong());
    let mut m = 0.0;
    let mut t = 0.0;
    for _ in 0..700 {
        m = cosim_step(&a, &act, t, demand(t + H), m).1;
        t += H;
    }
    assert_ne!(a.real(vr::MS_EST), MS, "the estimator is under way");
    let state = a.get_state();
    let act_state = act.get_state();
    let bytes = a.serialize(state);
    let act_bytes = act.serialize(act_state);
    let record = |f: &Fmu, g: &Fmu, mut m: f64| {
        let mut out = vec![];
        let mut t = t;
        for _ in 0..600 {
            let (v, mm) = cosim_step(f, g, t, demand(t + H), m);
            out.push([v, f.real(vr::MS_EST), f.real(vr::A_EST_SD)].map(f64::to_bits));
            m = mm;
            t += H;
        }
        out
    };
    let first = record(&a, &act, m);
    // In place.
    assert_eq!(unsafe { fmi2SetFMUstate(a.c, state) }, fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(act.c, act_state) }, fmi2OK);
    assert_eq!(record(&a, &act, m), first);
    // From its bytes, in new instances.
    let (b, c) = (Fmu::new(), Fmu::new());
    let (s, st) = b.deserialize(&bytes);
    assert_eq!(s, fmi2OK, "{}", b.last_error());
    assert_eq!(unsafe { fmi2SetFMUstate(b.c, st) }, fmi2OK);
    let (s, st) = c.deserialize(&act_bytes);
    assert_eq!(s, fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(c.c, st) }, fmi2OK);
    assert_eq!(record(&b, &c, m), first);
    assert_eq!(b.serialize(b.get_state()).len(), bytes.len());
}

#[test]
fn adaptation_switched_off_returns_to_the_nominal_parameters_and_on_again_continues() {
    let comp = instance(true, &[]);
    let act = actuator(wrong());
    let mut rules = Rules::new(PAPER, settings(), 0.0);
    let mut m = 0.0;
    for k in 0..3000 {
        let t = k as f64 * H;
        if k == 1200 || k == 2000 {
            let on = k == 2000;
            ok(&comp, comp.set_boolean(vr::ADAPT, on), "switch adapt");
            rules.set_adapt(on);
            if !on {
                assert_eq!(comp.real(vr::MS_EST), MS);
                assert_eq!(comp.real(vr::MS_EST_SD), 0.0);
            } else {
                // The estimates as they were when it was switched off.
                same(
                    comp.real(vr::MS_EST),
                    rules.adaptive.estimates().ms,
                    "Ms_est switched on again",
                );
                assert_ne!(comp.real(vr::MS_EST), MS);
            }
        }
        let u = demand(t + H);
        let m_meas = m + wobble(k, NOISE);
        let (v, mm) = cosim_step(&comp, &act, t, u, m_meas);
        same(v, rules.step(u, m_meas, H), &format!("v at step {k}"));
        m = mm;
    }
}

#[test]
fn new_nominal_parameters_restart_the_estimator() {
    let comp = instance(true, &[]);
    let act = actuator(wrong());
    let mut rules = Rules::new(PAPER, settings(), 0.0);
    let mut m = 0.0;
    for k in 0..2000 {
        let t = k as f64 * H;
        if k == 900 {
            ok(&comp, comp.set_real(&[vr::MS], &[MS * 1.04]), "set Ms");
            let model = Model::new(
                RawParams {
                    ms: MS * 1.04,
                    ..PAPER
                },
                Curve::Ising,
            );
            rules
                .adaptive
                .set_nominal(model.expect("valid"))
                .expect("Ising");
            assert_eq!(comp.real(vr::MS_EST), MS * 1.04);
            assert_eq!(comp.real(vr::MS_EST_SD), 0.1 * MS * 1.04, "the prior's");
        }
        if k == 1500 {
            // A parameter of the estimator only: the estimates continue.
            let before = comp.real(vr::MS_EST);
            ok(
                &comp,
                comp.set_real(&[vr::ADAPT_TIME_CONSTANT], &[10.0]),
                "set",
            );
            let mut s = *rules.adaptive.settings();
            s.time_constant = 10.0;
            rules.adaptive.set_settings(s).expect("valid");
            same(
                comp.real(vr::MS_EST),
                before,
                "Ms_est after a new time constant",
            );
        }
        let u = demand(t + H);
        let m_meas = m + wobble(k, NOISE);
        let (v, mm) = cosim_step(&comp, &act, t, u, m_meas);
        same(v, rules.step(u, m_meas, H), &format!("v at step {k}"));
        m = mm;
    }
}

#[test]
fn the_parameters_estimated_are_a_parameter() {
    let mut s = settings();
    s.parameters = ParameterSet::of(&[Estimated::A, Estimated::K]);
    let comp = Fmu::new();
    let on = fmi2True;
    let off = fmi2False;
    let refs = [vr::ADAPT, vr::ESTIMATE_MS, vr::ESTIMATE_K];
    let values = [on, off, on];
    assert_eq!(
        unsafe { fmi2SetBoolean(comp.c, refs.as_ptr(), 3, values.as_ptr()) },
        fmi2OK
    );
    comp.initialize();
    let act = actuator(wrong());
    let mut rules = Rules::new(PAPER, s, 0.0);
    let mut m = 0.0;
    for k in 0..1500 {
        let t = k as f64 * H;
        let u = demand(t + H);
        let (v, mm) = cosim_step(&comp, &act, t, u, m);
        same(v, rules.step(u, m, H), &format!("v at step {k}"));
        m = mm;
    }
    assert_eq!(comp.real(vr::MS_EST), MS, "Ms is not estimated");
    assert_eq!(comp.real(vr::MS_EST_SD), 0.0);
    assert!(comp.real(vr::K_EST_SD) > 0.0);
    // The set cannot become empty.
    comp.clear_log();
    let refs = [vr::ESTIMATE_A, vr::ESTIMATE_K];
    let values = [off, off];
    assert_eq!(
        unsafe { fmi2SetBoolean(comp.c, refs.as_ptr(), 2, values.as_ptr()) },
        fmi2Error
    );
    assert!(
        comp.last_error().contains("no parameter to estimate"),
        "{}",
        comp.last_error()
    );
}

#[test]
fn with_input_derivatives_the_measurement_precedes_the_move_along_the_line() {
    // The path of a step with derivatives: the jump to the inputs set at t
    // (which takes the measurement, paired with the committed state), then
    // the line to their end (without one).
    let comp = instance(true, &[]);
    let act = actuator(wrong());
    let mut rules = Rules::new(PAPER, settings(), 0.0);
    let mut m = 0.0;
    for k in 0..1500 {
        let t = k as f64 * H;
        let (u0, u1) = (demand(t), demand(t + H) + 1e3);
        ok(
            &comp,
            comp.set_real(&[vr::U_D, vr::M_MEAS], &[u0, m]),
            "set",
        );
        let (r, o, d) = (vr::U_D, 1, (u1 - u0) / H);
        ok(
            &comp,
            unsafe { fmi2SetRealInputDerivatives(comp.c, &r, 1, &o, &d) },
            "derivative",
        );
        ok(&comp, comp.step(t, H), "step");
        let v = comp.real(vr::V);
        // The rules: the first move at rest (no step length), the second
        // without a measurement.
        let first = if rules.last_step > 0.0 {
            rules.adaptive.evaluate(u0, m, rules.last_step)
        } else {
            rules.adaptive.evaluate_unmeasured(u0)
        }
        .expect("first move");
        rules.adaptive.commit(&first);
        let second = rules.adaptive.evaluate_unmeasured(u1).expect("second move");
        rules.adaptive.commit(&second);
        rules.last_step = H;
        same(v, second.v(), &format!("v at step {k}"));
        ok(&act, act.set_real(&[vr::H], &[v]), "set H");
        ok(&act, act.step(t, H), "actuator");
        m = act.real(vr::M);
    }
    assert_ne!(comp.real(vr::MS_EST), MS);
    // M_meas itself has no derivative.
    comp.clear_log();
    let (r, o, d) = (vr::M_MEAS, 1, 1.0);
    assert_eq!(
        unsafe { fmi2SetRealInputDerivatives(comp.c, &r, 1, &o, &d) },
        fmi2Error
    );
    assert!(comp.last_error().contains("M_meas is a discrete input"));
}

#[test]
fn between_steps_the_outputs_do_not_take_the_measurement() {
    // Reading v after setting M_meas (no step) is the move with the
    // committed estimates; the step takes the measurement.
    let comp = instance(true, &[]);
    let act = actuator(wrong());
    let mut m = 0.0;
    let mut t = 0.0;
    for _ in 0..500 {
        m = cosim_step(&comp, &act, t, demand(t + H), m).1;
        t += H;
    }
    let u = demand(t + H);
    ok(&comp, comp.set_real(&[vr::U_D], &[u]), "set u_d");
    let v_read = comp.real(vr::V);
    let ms = comp.real(vr::MS_EST);
    ok(
        &comp,
        comp.set_real(&[vr::M_MEAS], &[m + 2e4]),
        "set M_meas",
    );
    same(comp.real(vr::V), v_read, "v read after M_meas is set");
    same(comp.real(vr::MS_EST), ms, "Ms_est read after M_meas is set");
    let (r, k) = (vr::V, vr::M_MEAS);
    let (dk, mut dv) = (1.0, f64::NAN);
    assert_eq!(
        unsafe { fmi2GetDirectionalDerivative(comp.c, &r, 1, &k, 1, &dk, &mut dv) },
        fmi2OK
    );
    assert_eq!(dv, 0.0);
}

#[test]
fn the_dynamic_field_is_added_to_the_adapted_static_command() {
    // sigma > 0: the command is the static field of the estimates' model
    // plus the dynamic field of the demand's rate with that model.
    let (sigma, d) = (2e6, 5e-4);
    let comp = instance(true, &[(vr::SIGMA, sigma), (vr::D, d)]);
    let act = actuator(wrong());
    let losses = DynamicParams {
        sigma,
        d,
        geometry: EddyGeometry::Lamination,
        k_exc: 0.0,
        epsilon: 0.0,
        tau: 0.0,
    }
    .losses()
    .expect("valid");
    let mut rules = Rules::new(PAPER, settings(), 0.0);
    let mut m = 0.0;
    let mut u_last = 0.0;
    for k in 0..1500 {
        let t = k as f64 * H;
        let u = demand(t + H);
        let (v, mm) = cosim_step(&comp, &act, t, u, m);
        let e = if rules.last_step > 0.0 {
            rules.adaptive.evaluate(u, m, rules.last_step)
        } else {
            rules.adaptive.evaluate_unmeasured(u)
        }
        .expect("a step");
        let command = compensator::command(
            e.model(),
            &losses,
            &e.inverse,
            (u - u_last) / H,
            DEFAULT_FIELD_LIMIT,
        );
        rules.adaptive.commit(&e);
        rules.last_step = H;
        same(v, command.v, &format!("v at step {k}"));
        m = mm;
        u_last = u;
    }
    assert_ne!(comp.real(vr::MS_EST), MS);
}

#[test]
fn the_compensator_adapts_whatever_drives_the_instances_own_actuator() {
    // drive = flux: the instance's own actuator is driven by B; the
    // compensator is the same.
    let field = instance(true, &[]);
    let flux = Fmu::new();
    ok(&flux, flux.set_boolean(vr::ADAPT, true), "adapt");
    ok(&flux, flux.set_integer(vr::DRIVE, 2), "drive = flux");
    flux.initialize();
    let act = actuator(wrong());
    let mut m = 0.0;
    for k in 0..1200 {
        let t = k as f64 * H;
        let u = demand(t + H);
        ok(
            &flux,
            flux.set_real(&[vr::U_D, vr::M_MEAS, vr::B], &[u, m, 0.3]),
            "set",
        );
        ok(&flux, flux.step(t, H), "flux step");
        let (v, mm) = cosim_step(&field, &act, t, u, m);
        same(flux.real(vr::V), v, "v");
        same(flux.real(vr::MS_EST), field.real(vr::MS_EST), "Ms_est");
        m = mm;
    }
}

#[test]
fn a_temperature_law_of_the_dynamic_field_only_leaves_the_estimator_alone() {
    // With only sigma_T, a new temperature changes no nominal parameter of
    // the compensator: the estimator continues (no restart at each step).
    let warm = instance(true, &[(vr::SIGMA_T, 1e-3)]);
    let still = instance(true, &[]);
    let (act_a, act_b) = (actuator(wrong()), actuator(wrong()));
    let (mut ma, mut mb) = (0.0, 0.0);
    for k in 0..1200 {
        let t = k as f64 * H;
        let u = demand(t + H);
        ok(
            &warm,
            warm.set_real(&[vr::T_INPUT], &[300.0 + k as f64 * 0.01]),
            "set T",
        );
        let (va, a) = cosim_step(&warm, &act_a, t, u, ma);
        let (vb, b) = cosim_step(&still, &act_b, t, u, mb);
        same(va, vb, "v");
        ma = a;
        mb = b;
    }
    assert_ne!(warm.real(vr::MS_EST), MS);
}

/// Sets parameters of an instance; the status of the last call.
type Setting<'a> = &'a dyn Fn(&Fmu) -> fmi2Status;

#[test]
fn adaptation_is_refused_where_it_cannot_run() {
    let cases: [(Setting, &str); 6] = [
        (
            &|f| {
                f.set_integer(vr::ANHYSTERETIC, 3);
                f.set_real(&[vr::K_AN], &[1e5]);
                f.set_boolean(vr::ADAPT, true)
            },
            "adaptation needs the Ising or Langevin curve (the Anisotropic curve has no closed-form second derivative for the sensitivities)",
        ),
        (
            &|f| {
                f.set_real(&[vr::K_AN], &[1e5]);
                f.set_boolean(vr::ADAPT, true);
                f.set_integer(vr::ANHYSTERETIC, 3)
            },
            "anhysteretic = Anisotropic: adaptation needs the Ising or Langevin curve",
        ),
        (
            &|f| {
                f.set_boolean(vr::SERIES, true);
                f.set_boolean(vr::ADAPT, true)
            },
            "series = true drives the FMU's own actuator",
        ),
        (
            &|f| {
                f.set_real(&[vr::A_T], &[1e-3]);
                f.set_boolean(vr::ADAPT, true)
            },
            "adapt = true estimates the parameters at one temperature: a_T = 0.001",
        ),
        (
            &|f| {
                f.set_boolean(vr::ADAPT, true);
                f.set_real(&[vr::MS_T], &[-1e-3])
            },
            "Ms_T = -0.001 would change the nominal parameters",
        ),
        (
            &|f| f.set_real(&[vr::ADAPT_NOISE], &[0.0]),
            "invalid parameter adapt_noise = 0: must satisfy finite and adapt_noise > 0",
        ),
    ];
    for (run, message) in cases {
        let f = Fmu::new();
        assert_eq!(run(&f), fmi2Error, "{message}");
        assert!(f.last_error().contains(message), "{}", f.last_error());
    }
    // The Langevin curve adapts, and so does the anisotropic curve without
    // anisotropy (K_an = 0: the Langevin curve), until K_an is set.
    let f = Fmu::new();
    assert_eq!(f.set_integer(vr::ANHYSTERETIC, 2), fmi2OK);
    assert_eq!(f.set_boolean(vr::ADAPT, true), fmi2OK);
    assert_eq!(f.set_integer(vr::ANHYSTERETIC, 3), fmi2OK);
    f.initialize();
    assert_eq!(f.set_real(&[vr::K_AN], &[1e5]), fmi2Error);
    assert!(f
        .last_error()
        .contains("fmi2SetReal: adaptation needs the Ising or Langevin curve"));
}

#[test]
fn before_the_first_measurement_the_estimates_are_the_nominal_ones_with_the_prior() {
    let f = Fmu::new();
    ok(&f, f.set_boolean(vr::ADAPT, true), "adapt");
    ok(&f, f.set_real(&[vr::MS, vr::U_D], &[8e5, 2e5]), "set");
    ok(&f, f.setup(), "setup");
    ok(&f, f.enter(), "enter initialization");
    for initialized in [false, true] {
        if initialized {
            ok(&f, f.exit(), "exit initialization");
        }
        assert_eq!(f.real(vr::MS_EST), 8e5);
        // The prior: 10 % of the nominal value.
        assert!((f.real(vr::MS_EST_SD) / 8e4 - 1.0).abs() < 1e-12);
        assert!((f.real(vr::A_EST_SD) / (0.1 * PAPER.a) - 1.0).abs() < 1e-12);
        assert_eq!(f.real(vr::K_EST_SD), 0.0, "k is not estimated");
        assert_eq!(f.real(vr::K_EST), PAPER.k);
    }
    // Estimates have no derivatives.
    let (r, o, mut d) = (vr::MS_EST, 1, 0.0);
    assert_eq!(
        unsafe { fmi2GetRealOutputDerivatives(f.c, &r, 1, &o, &mut d) },
        fmi2Error
    );
}

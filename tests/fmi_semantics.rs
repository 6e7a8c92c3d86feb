//! The time semantics of docs/model.md ("Time semantics of the FMU") through
//! the exported functions. These evaluate the model, so they need the physics
//! implementation.

mod common;

use common::*;
use jiles_atherton::fmi2::exports::*;
use jiles_atherton::fmi2::types::*;
use jiles_atherton::fmu::interface::vr;

const H: f64 = 1e-3;

fn stepped(fmu: &Fmu, t: &mut f64) {
    let s = fmu.step(*t, H);
    assert!(
        s == fmi2OK || s == fmi2Warning,
        "step at {t}: {}",
        fmu.last_error()
    );
    *t += H;
}

#[test]
fn repeated_set_and_get_does_not_accumulate_hysteresis() {
    let fmu = Fmu::new();
    fmu.initialize();
    assert_eq!(fmu.set_real(&[vr::H], &[1e5]), fmi2OK);
    let m1 = fmu.real(vr::M);
    assert!(m1 > 0.0);
    for _ in 0..10 {
        fmu.set_real(&[vr::H], &[-1e5]);
        fmu.real(vr::M);
        fmu.set_real(&[vr::H], &[1e5]);
    }
    assert_eq!(fmu.real(vr::M).to_bits(), m1.to_bits());
    // Back at the committed input the committed state is seen.
    fmu.set_real(&[vr::H], &[0.0]);
    assert_eq!(fmu.real(vr::M), 0.0);
}

#[test]
fn outputs_after_a_step_are_the_values_at_its_end() {
    let a = Fmu::new();
    let b = Fmu::new();
    a.initialize();
    b.initialize();
    // a: H held at 2e4 over the step; b: H moves from 0 to 2e4 linearly.
    a.set_real(&[vr::H], &[2e4]);
    let (r, o, d) = (vr::H, 1, 2e4 / H);
    assert_eq!(
        unsafe { fmi2SetRealInputDerivatives(b.c, &r, 1, &o, &d) },
        fmi2OK
    );
    assert_eq!(a.step(0.0, H), fmi2OK);
    assert_eq!(b.step(0.0, H), fmi2OK);
    assert_eq!(b.real(vr::H), 2e4);
    assert_eq!(a.real(vr::M).to_bits(), b.real(vr::M).to_bits());
    // The derivative was used up by the step: the next step holds the input.
    assert_eq!(b.step(H, H), fmi2OK);
    assert_eq!(b.real(vr::H), 2e4);
}

#[test]
fn communication_point_and_step_size_are_checked() {
    let fmu = Fmu::new();
    fmu.initialize();
    let mut t = 0.0;
    stepped(&fmu, &mut t);
    assert_eq!(fmu.step(5.0, H), fmi2Error);
    assert!(
        fmu.last_error()
            .contains("is not the end of the previous step"),
        "{}",
        fmu.last_error()
    );

    let fmu = Fmu::new();
    fmu.initialize();
    for h in [0.0, -1e-3, f64::NAN] {
        assert_eq!(fmu.step(0.0, h), fmi2Error);
        assert!(fmu.last_error().contains("communicationStepSize"));
        unsafe { fmi2Reset(fmu.c) };
        fmu.initialize();
    }
    // Accumulated rounding of t is accepted, and variable steps too.
    let mut t = 0.0;
    for i in 0..1000 {
        let h = if i % 2 == 0 { 1e-3 } else { 3e-4 };
        assert_eq!(fmu.step(t, h), fmi2OK, "{}", fmu.last_error());
        t += h;
    }
}

#[test]
fn fixed_parameters_cannot_be_set_after_initialization() {
    let fmu = Fmu::new();
    fmu.initialize();
    assert_eq!(fmu.set_boolean(vr::SERIES, true), fmi2Error);
    assert!(fmu.last_error().contains("series is a fixed parameter"));
}

#[test]
fn tunable_parameter_takes_effect_and_state_carries_over() {
    let fmu = Fmu::new();
    fmu.initialize();
    let mut t = 0.0;
    fmu.set_real(&[vr::H], &[5e4]);
    stepped(&fmu, &mut t);
    let m = fmu.real(vr::M);
    assert_eq!(fmu.set_real(&[vr::K], &[8000.0]), fmi2OK);
    // State carried over: at the same H the output is still the committed M.
    assert_eq!(fmu.real(vr::M), m);
    fmu.set_real(&[vr::H], &[6e4]);
    stepped(&fmu, &mut t);
    assert_eq!(fmu.real(vr::K), 8000.0);
    assert_ne!(fmu.real(vr::M), m);
    // Invalid after initialization too: refused, old value kept.
    assert_eq!(fmu.set_real(&[vr::K], &[-1.0]), fmi2Error);
    assert_eq!(fmu.real(vr::K), 8000.0);
}

#[test]
fn unreachable_u_d_warns_once_and_saturates() {
    let fmu = Fmu::new();
    fmu.initialize();
    fmu.set_real(&[vr::V_MAX], &[2e4]);
    fmu.set_real(&[vr::U_D], &[7.6e5]);
    fmu.clear_log();
    assert_eq!(fmu.step(0.0, H), fmi2Warning);
    assert_eq!(fmu.real(vr::V), 2e4);
    assert_eq!(fmu.step(H, H), fmi2OK);
    let warnings = fmu
        .messages()
        .iter()
        .filter(|m| m.status == fmi2Warning)
        .count();
    assert_eq!(warnings, 1);
    let texts = |category: &str| -> Vec<String> {
        let messages = fmu.messages();
        let of_category = messages.iter().filter(|m| m.category == category);
        of_category.map(|m| m.text.clone()).collect()
    };
    let expected = format!(
        "t = {H}: u_d = 760000 is not reachable within |v| <= v_max = 20000; \
         v saturates at 20000"
    );
    assert_eq!(texts("logStatusWarning"), [expected]);
    // Leaving and re-entering is a new excursion.
    fmu.set_real(&[vr::U_D], &[0.0]);
    fmu.clear_log();
    assert_eq!(fmu.step(2.0 * H, H), fmi2OK);
    let expected = format!("t = {}: u_d = 0 is reachable again", 3.0 * H);
    assert_eq!(texts("logEvents"), [expected]);
    fmu.set_real(&[vr::U_D], &[7.6e5]);
    assert_eq!(fmu.step(3.0 * H, H), fmi2Warning);
    // The other way, v saturates at -v_max (the text names v, not the limit).
    fmu.set_real(&[vr::U_D], &[0.0]);
    assert_eq!(fmu.step(4.0 * H, H), fmi2OK);
    fmu.set_real(&[vr::U_D], &[-7.6e5]);
    fmu.clear_log();
    assert_eq!(fmu.step(5.0 * H, H), fmi2Warning);
    let expected = format!(
        "t = {}: u_d = -760000 is not reachable within |v| <= v_max = 20000; \
         v saturates at -20000",
        6.0 * H
    );
    assert_eq!(texts("logStatusWarning"), [expected]);
}

fn series_fmu() -> Fmu {
    let fmu = Fmu::new();
    fmu.setup();
    fmu.enter();
    assert_eq!(fmu.set_boolean(vr::SERIES, true), fmi2OK);
    assert_eq!(fmu.exit(), fmi2OK, "{}", fmu.last_error());
    fmu
}

#[test]
fn series_mode_tracks_u_d_without_delay() {
    let fmu = series_fmu();
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    for i in 0..400 {
        // Triangle 0 -> 3e5 -> -3e5 -> 0.
        let x = i as f64 / 400.0;
        let u = 3e5
            * if x < 0.25 {
                4.0 * x
            } else if x < 0.75 {
                2.0 - 4.0 * x
            } else {
                4.0 * x - 4.0
            };
        fmu.set_real(&[vr::U_D, vr::H], &[u, 9e9]);
        stepped(&fmu, &mut t);
        worst = worst.max((fmu.real(vr::M) - u).abs());
    }
    assert!(worst < 1e-4 * 7.65e5, "tracking error {worst}");
}

#[test]
fn initial_u_d_follows_the_virgin_path() {
    let fmu = series_fmu_with_u(2e5);
    assert!((fmu.real(vr::M) - 2e5).abs() < 1e-3 * 2e5);
    assert!(fmu.real(vr::V) > 0.0);
}

fn series_fmu_with_u(u: f64) -> Fmu {
    let fmu = Fmu::new();
    fmu.setup();
    fmu.enter();
    fmu.set_boolean(vr::SERIES, true);
    fmu.set_real(&[vr::U_D], &[u]);
    assert_eq!(fmu.exit(), fmi2OK, "{}", fmu.last_error());
    fmu
}

#[test]
fn restored_state_continues_bit_identically() {
    let a = Fmu::new();
    a.initialize();
    let mut t = 0.0;
    let drive = |f: &Fmu, i: usize| {
        let h = 2e5 * (i as f64 * 0.07).sin();
        f.set_real(&[vr::H, vr::U_D], &[h, 0.8 * h]);
    };
    for i in 0..50 {
        drive(&a, i);
        stepped(&a, &mut t);
    }
    let bytes = a.serialize(a.get_state());
    let b = Fmu::new();
    let (st, s) = b.deserialize(&bytes);
    assert_eq!(st, fmi2OK, "{}", b.last_error());
    assert_eq!(unsafe { fmi2SetFMUstate(b.c, s) }, fmi2OK);
    let mut tb = t;
    for i in 50..120 {
        drive(&a, i);
        drive(&b, i);
        stepped(&a, &mut t);
        stepped(&b, &mut tb);
        for r in [vr::M, vr::V] {
            assert_eq!(a.real(r).to_bits(), b.real(r).to_bits(), "step {i}");
        }
    }
}

#[test]
fn get_and_set_fmu_state_rewinds() {
    let fmu = Fmu::new();
    fmu.initialize();
    fmu.set_real(&[vr::H], &[1e5]);
    let s = fmu.get_state();
    assert_eq!(fmu.step(0.0, H), fmi2OK);
    let m = fmu.real(vr::M);
    fmu.set_real(&[vr::H], &[-1e5]);
    assert_eq!(fmu.step(H, H), fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, s) }, fmi2OK);
    assert_eq!(fmu.step(0.0, H), fmi2OK);
    assert_eq!(fmu.real(vr::M).to_bits(), m.to_bits());
}

#[test]
fn directional_and_output_derivatives() {
    let fmu = Fmu::new();
    fmu.initialize();
    fmu.set_real(&[vr::H, vr::U_D], &[5e4, 1e5]);
    let mut t = 0.0;
    stepped(&fmu, &mut t);
    let jac = |u: u32, k: u32| {
        let mut out = f64::NAN;
        let one = 1.0;
        let s = unsafe { fmi2GetDirectionalDerivative(fmu.c, &u, 1, &k, 1, &one, &mut out) };
        assert_eq!(s, fmi2OK, "{}", fmu.last_error());
        out
    };
    let dm_dh = jac(vr::M, vr::H);
    let dv_du = jac(vr::V, vr::U_D);
    assert!(dm_dh > 0.0 && dv_du > 0.0);
    assert_eq!(jac(vr::M, vr::U_D), 0.0);
    assert_eq!(jac(vr::V, vr::H), 0.0);
    // Against a forward difference in the direction of the last move (up).
    let m0 = fmu.real(vr::M);
    fmu.set_real(&[vr::H], &[5e4 + 10.0]);
    let fd = (fmu.real(vr::M) - m0) / 10.0;
    assert!((fd - dm_dh).abs() < 1e-3 * dm_dh, "{fd} vs {dm_dh}");
    fmu.set_real(&[vr::H], &[5e4]);

    let (refs, orders, ders) = ([vr::H, vr::U_D], [1, 1], [1e6, 2e6]);
    assert_eq!(
        unsafe {
            fmi2SetRealInputDerivatives(fmu.c, refs.as_ptr(), 2, orders.as_ptr(), ders.as_ptr())
        },
        fmi2OK
    );
    let mut out = [0.0; 2];
    let (o_refs, o_orders) = ([vr::M, vr::V], [1, 1]);
    assert_eq!(
        unsafe {
            fmi2GetRealOutputDerivatives(
                fmu.c,
                o_refs.as_ptr(),
                2,
                o_orders.as_ptr(),
                out.as_mut_ptr(),
            )
        },
        fmi2OK
    );
    assert!((out[0] - dm_dh * 1e6).abs() <= 1e-12 * out[0].abs());
    assert!((out[1] - dv_du * 2e6).abs() <= 1e-12 * out[1].abs());
    let bad = 2;
    let r = vr::M;
    assert_eq!(
        unsafe { fmi2GetRealOutputDerivatives(fmu.c, &r, 1, &bad, out.as_mut_ptr()) },
        fmi2Error
    );
    assert!(fmu.last_error().contains("maxOutputDerivativeOrder is 1"));
}

#[test]
fn status_after_steps() {
    let fmu = Fmu::new();
    fmu.initialize();
    let mut t = 0.0;
    stepped(&fmu, &mut t);
    let mut s = fmi2Error;
    assert_eq!(
        unsafe { fmi2GetStatus(fmu.c, fmi2DoStepStatus, &mut s) },
        fmi2OK
    );
    assert_eq!(s, fmi2OK);
    let mut last = 0.0;
    assert_eq!(
        unsafe { fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut last) },
        fmi2OK
    );
    assert_eq!(last, H);
    let mut b = fmi2True;
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(fmu.c, fmi2Terminated, &mut b) },
        fmi2OK
    );
    assert_eq!(b, fmi2False);
    let mut i = 0;
    assert_eq!(
        unsafe { fmi2GetIntegerStatus(fmu.c, fmi2DoStepStatus, &mut i) },
        fmi2Discard
    );
    assert_eq!(unsafe { fmi2Terminate(fmu.c) }, fmi2OK);
    assert_eq!(fmu.step(t, H), fmi2Error);
}

fn set_derivatives(fmu: &Fmu, refs: &[u32], values: &[f64]) {
    let orders = vec![1; refs.len()];
    let s = unsafe {
        fmi2SetRealInputDerivatives(
            fmu.c,
            refs.as_ptr(),
            refs.len(),
            orders.as_ptr(),
            values.as_ptr(),
        )
    };
    assert_eq!(s, fmi2OK, "{}", fmu.last_error());
}

fn output_derivatives(fmu: &Fmu) -> (f64, f64) {
    let refs = [vr::V, vr::M];
    let orders = [1, 1];
    let mut out = [f64::NAN; 2];
    let s = unsafe {
        fmi2GetRealOutputDerivatives(fmu.c, refs.as_ptr(), 2, orders.as_ptr(), out.as_mut_ptr())
    };
    assert_eq!(s, fmi2OK, "{}", fmu.last_error());
    (out[0], out[1])
}

fn paper_model() -> ja_physics::Model {
    use ja_physics::{Curve, Model, PAPER};
    Model::new(PAPER, Curve::Ising).unwrap()
}

#[test]
fn output_derivative_follows_the_sign_of_the_input_derivative() {
    use ja_physics::{Direction, Forward, DEFAULT_TOLERANCE};
    let fmu = Fmu::new();
    fmu.initialize();
    let mut t = 0.0;
    fmu.set_real(&[vr::H], &[2.5e4]);
    stepped(&fmu, &mut t);
    let mut fwd = Forward::new(paper_model(), DEFAULT_TOLERANCE);
    let m = fwd.step(2.5e4).unwrap();
    for rate in [2e6, -2e6] {
        set_derivatives(&fmu, &[vr::H], &[rate]);
        let (_, dm) = output_derivatives(&fmu);
        let dir = if rate > 0.0 {
            Direction::Up
        } else {
            Direction::Down
        };
        let f = paper_model().susceptibility(2.5e4, m, dir).value;
        assert!(
            (dm - f * rate).abs() <= 1e-9 * (f * rate).abs(),
            "{rate}: {dm} vs {}",
            f * rate
        );
    }
    // Going down right after rising: the reversible slope, far below the rising one.
    let up = paper_model().susceptibility(2.5e4, m, Direction::Up).value;
    let down = paper_model()
        .susceptibility(2.5e4, m, Direction::Down)
        .value;
    assert!(down < 0.5 * up);
}

#[test]
fn output_derivative_after_a_step_uses_that_steps_input_slope() {
    let fmu = Fmu::new();
    fmu.initialize();
    set_derivatives(&fmu, &[vr::H], &[1e6]);
    assert_eq!(fmu.step(0.0, H), fmi2OK);
    let (_, after) = output_derivatives(&fmu);
    assert!(
        after > 0.0,
        "the slope of the last step's line applies at its end"
    );
    // A derivative set now replaces it.
    set_derivatives(&fmu, &[vr::H], &[0.0]);
    assert_eq!(output_derivatives(&fmu).1, 0.0);
}

#[test]
fn input_line_starts_at_the_input_set_at_t() {
    use ja_physics::{Forward, DEFAULT_TOLERANCE};
    let fmu = Fmu::new();
    fmu.initialize();
    let mut t = 0.0;
    fmu.set_real(&[vr::H], &[2e5]);
    stepped(&fmu, &mut t);
    // The master jumps the input to 1e5 at t and lets it rise at 1e7 A/m/s:
    // the path is 2e5 -> 1e5 (down) -> 1.1e5 (up).
    fmu.set_real(&[vr::H], &[1e5]);
    set_derivatives(&fmu, &[vr::H], &[1e7]);
    stepped(&fmu, &mut t);
    let mut fwd = Forward::new(paper_model(), DEFAULT_TOLERANCE);
    for h in [2e5, 1e5, 1.1e5] {
        fwd.step(h).unwrap();
    }
    assert_eq!(fmu.real(vr::H), 1.1e5);
    assert_eq!(fmu.real(vr::M).to_bits(), fwd.m().to_bits());
}

#[test]
fn pole_is_not_reported_on_the_papers_loops() {
    for curve in [1, 2] {
        let fmu = Fmu::new();
        assert_eq!(fmu.setup(), fmi2OK);
        assert_eq!(fmu.enter(), fmi2OK);
        assert_eq!(fmu.set_integer(vr::ANHYSTERETIC, curve), fmi2OK);
        assert_eq!(fmu.exit(), fmi2OK);
        let on = c"logEvents";
        let cats = [on.as_ptr()];
        assert_eq!(
            unsafe { fmi2SetDebugLogging(fmu.c, 1, 1, cats.as_ptr()) },
            fmi2OK
        );
        let mut t = 0.0;
        for h in ja_physics::sampling::piecewise(&[0.0, 3e5, -3e5, 3e5, -3e5], 250) {
            fmu.set_real(&[vr::H], &[h]);
            stepped(&fmu, &mut t);
        }
        let poles: Vec<_> = fmu
            .messages()
            .into_iter()
            .filter(|m| m.text.contains("pole"))
            .collect();
        assert!(poles.is_empty(), "curve {curve}: {poles:?}");
    }
}

#[test]
fn the_pole_rule_is_reported_once_per_excursion_with_its_time() {
    // A nearly vertical anhysteretic curve (alpha at 99.5% of its Ising
    // bound a/Ms) takes the susceptibility to its pole on a major loop; the
    // fine sampling keeps it there for many steps of each excursion.
    let fmu = Fmu::new();
    fmu.setup();
    fmu.enter();
    assert_eq!(
        fmu.set_real(&[vr::ALPHA], &[0.995 * 1.5e5 / 7.65e5]),
        fmi2OK
    );
    assert_eq!(fmu.exit(), fmi2OK, "{}", fmu.last_error());
    fmu.clear_log();
    let mut t = 0.0;
    let mut began = Vec::new();
    for h in ja_physics::sampling::piecewise(&[0.0, 3e5, -3e5, 3e5], 5000) {
        fmu.set_real(&[vr::H], &[h]);
        fmu.clear_log();
        assert_eq!(fmu.step(t, H), fmi2OK, "{}", fmu.last_error());
        t += H;
        let events: Vec<Message> = fmu
            .messages()
            .into_iter()
            .filter(|m| m.category == "logEvents")
            .collect();
        if let Some(e) = events.first() {
            assert_eq!(events.len(), 1, "{events:?}");
            let expected = format!(
                "t = {t}: the susceptibility reached its pole; the pole rule keeps it finite"
            );
            assert_eq!(e.text, expected);
            began.push(t);
        }
    }
    // Reached on each of the three branches at most once, and at least once.
    assert!((1..=3).contains(&began.len()), "{began:?}");
}

#[test]
fn debug_logging_with_categories_logs_only_those() {
    let fmu = Fmu::new();
    let cats = [c"logEvents".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, 1, 0, std::ptr::null()) },
        fmi2OK
    );
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, 1, 1, cats.as_ptr()) },
        fmi2OK
    );
    fmu.clear_log();
    fmu.initialize();
    assert!(
        fmu.messages().iter().all(|m| m.category == "logEvents"),
        "{:?}",
        fmu.messages()
    );
}

/// M along a major loop with nested minor loops, with the importer's
/// tolerance (if any) and the parameter `tolerance` (if set).
fn loop_with_tolerances(importer: Option<f64>, parameter: Option<f64>) -> (Vec<f64>, Vec<Message>) {
    let fmu = Fmu::new();
    let (defined, tol) = match importer {
        Some(t) => (fmi2True, t),
        None => (fmi2False, 0.0),
    };
    assert_eq!(
        unsafe { fmi2SetupExperiment(fmu.c, defined, tol, 0.0, fmi2False, 0.0) },
        fmi2OK
    );
    if let Some(p) = parameter {
        assert_eq!(fmu.set_real(&[vr::TOLERANCE], &[p]), fmi2OK);
    }
    assert_eq!(fmu.enter(), fmi2OK);
    assert_eq!(fmu.exit(), fmi2OK);
    let mut t = 0.0;
    let mut m = Vec::new();
    for h in ja_physics::sampling::piecewise(&[0.0, 3e5, -3e5, 1e5, -1e5, 3e5], 40) {
        fmu.set_real(&[vr::H], &[h]);
        stepped(&fmu, &mut t);
        m.push(fmu.real(vr::M));
    }
    (m, fmu.messages())
}

#[test]
fn an_importers_loose_tolerance_does_not_loosen_the_model() {
    let (exact, _) = loop_with_tolerances(None, None);
    for importer in [1e-3, 1e-4, 1e-6, 1e-8] {
        let (m, log) = loop_with_tolerances(Some(importer), None);
        assert_eq!(
            m, exact,
            "importer tolerance {importer:e} changed the results"
        );
        let noted = log.iter().any(|l| {
            l.text
                .contains("is looser than the FMU's parameter tolerance")
        });
        assert_eq!(noted, importer > 1e-8, "{importer:e}: {log:?}");
    }
    // A tighter one does tighten: the results move (by far less than 1e-7 Ms).
    let (tight, _) = loop_with_tolerances(Some(1e-11), None);
    assert_ne!(tight, exact);
    let worst = tight
        .iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-7 * 7.65e5, "{worst}");
}

#[test]
fn the_tolerance_parameter_loosens_on_request() {
    let (exact, _) = loop_with_tolerances(None, None);
    let (loose, _) = loop_with_tolerances(None, Some(1e-4));
    let worst = loose
        .iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // Looser, as asked: further from the exact loop than the default's 1e-7 Ms.
    assert!(worst > 1e-7 * 7.65e5, "{worst}");
    // Importer and parameter: the tighter of the two.
    let (both, _) = loop_with_tolerances(Some(1e-8), Some(1e-4));
    assert_eq!(both, exact);
}

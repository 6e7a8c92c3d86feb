//! FMI 3.0 co-simulation with Event Mode (`eventModeUsed = true`), driven as a
//! master that evaluates direct feedthrough at each communication point does
//! it (Simulink's scheme): Event Mode at t with the inputs of t, the outputs
//! of t read there, then Step Mode and the step. The values themselves are
//! checked against the independent Python reference by
//! `tests/python/test_fmi3.py`; here the call sequence, the flags and the
//! semantics that Event Mode shares with a set-then-get between two steps.

mod common;

use common::fmi3::Fmu3;
use common::Fmu;
use jiles_atherton::fmi2::exports::fmi2SetFMUstate;
use jiles_atherton::fmi2::types::fmi2OK;
use jiles_atherton::fmi3::exports::*;
use jiles_atherton::fmi3::types::*;
use jiles_atherton::fmu::interface::vr;

const H: f64 = 1e-3;

fn enter_event_mode(f: &Fmu3) {
    assert_eq!(
        unsafe { fmi3EnterEventMode(f.c) },
        fmi3OK,
        "{}",
        f.last_error()
    );
}

fn enter_step_mode(f: &Fmu3) {
    assert_eq!(
        unsafe { fmi3EnterStepMode(f.c) },
        fmi3OK,
        "{}",
        f.last_error()
    );
}

/// fmi3UpdateDiscreteStates' flags: (discreteStatesNeedUpdate,
/// terminateSimulation, nominalsOfContinuousStatesChanged,
/// valuesOfContinuousStatesChanged, nextEventTimeDefined).
fn update_discrete_states(f: &Fmu3) -> [bool; 5] {
    let mut flags = [true; 5];
    let mut next = f64::NAN;
    let [a, b, c, d, e] = &mut flags;
    let s = unsafe { fmi3UpdateDiscreteStates(f.c, a, b, c, d, e, &mut next) };
    assert_eq!(s, fmi3OK, "{}", f.last_error());
    flags
}

/// The DoStep out-arguments: (eventHandlingNeeded, terminateSimulation,
/// earlyReturn, lastSuccessfulTime).
fn do_step(f: &Fmu3, t: f64) -> (bool, bool, bool, f64) {
    let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
    let s = unsafe {
        fmi3DoStep(
            f.c,
            t,
            H,
            false,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
    };
    assert_eq!(s, fmi3OK, "{}", f.last_error());
    (event, terminate, early, last)
}

fn triangle(n: usize) -> f64 {
    // 6e5 A/m amplitude, period 400 steps
    let x = (n % 400) as f64 / 400.0;
    6e5 * if x < 0.25 {
        4.0 * x
    } else if x < 0.75 {
        2.0 - 4.0 * x
    } else {
        4.0 * x - 4.0
    }
}

#[test]
fn after_initialization_the_instance_is_in_event_mode_and_asks_for_nothing() {
    let f = Fmu3::with_event_mode();
    f.initialize();
    // In Event Mode no step is taken until the master leaves it.
    assert_eq!(f.step(0.0, H), fmi3Error);
    assert!(
        f.last_error().contains("illegal call in state Event Mode"),
        "{}",
        f.last_error()
    );
}

#[test]
fn the_master_loop_reads_the_feedthrough_at_each_instant() {
    let f = Fmu3::with_event_mode();
    f.initialize();
    assert_eq!(update_discrete_states(&f), [false; 5]);
    enter_step_mode(&f);
    let g = Fmu3::new(); // the same run without Event Mode: set, get, step
    g.initialize();
    let mut t = 0.0;
    for n in 0..1200 {
        let u = triangle(n);
        enter_event_mode(&f);
        assert_eq!(f.set_float64(&[vr::U_D], &[u]), fmi3OK);
        let (s, v) = f.get_float64(vr::V);
        assert_eq!(s, fmi3OK);
        assert_eq!(update_discrete_states(&f), [false; 5]);
        enter_step_mode(&f);
        let (event, terminate, early, last) = do_step(&f, t);
        assert!(!event && !terminate && !early, "step {n}");
        assert_eq!(last, t + H);
        // Event Mode evaluates as a set-then-get between two steps does.
        assert_eq!(g.set_float64(&[vr::U_D], &[u]), fmi3OK);
        assert_eq!(g.get_float64(vr::V).1.to_bits(), v.to_bits(), "step {n}");
        assert_eq!(g.step(t, H), fmi3OK);
        // And the step holds the input: its output at t + h answers u(t).
        assert_eq!(f.get_float64(vr::V).1.to_bits(), v.to_bits(), "step {n}");
        t += H;
    }
}

#[test]
fn repeated_sets_in_event_mode_do_not_accumulate_hysteresis() {
    let f = Fmu3::with_event_mode();
    f.initialize();
    assert_eq!(f.set_float64(&[vr::H], &[1e5]), fmi3OK);
    let m1 = f.get_float64(vr::M).1;
    assert!(m1 > 0.0);
    for _ in 0..10 {
        f.set_float64(&[vr::H], &[-1e5]);
        f.get_float64(vr::M);
        f.set_float64(&[vr::H], &[1e5]);
    }
    assert_eq!(f.get_float64(vr::M).1.to_bits(), m1.to_bits());
    // Leaving and re-entering Event Mode commits nothing either.
    enter_step_mode(&f);
    enter_event_mode(&f);
    f.set_float64(&[vr::H], &[0.0]);
    assert_eq!(f.get_float64(vr::M).1, 0.0);
}

#[test]
fn tunable_parameters_are_set_in_event_mode_and_fixed_ones_refused() {
    let f = Fmu3::with_event_mode();
    f.initialize();
    assert_eq!(f.set_float64(&[vr::K], &[4000.0]), fmi3OK);
    assert_eq!(f.get_float64(vr::K).1, 4000.0);
    let (r, x) = (vr::ANHYSTERETIC, 2i64);
    assert_eq!(unsafe { fmi3SetInt64(f.c, &r, 1, &x, 1) }, fmi3Error);
}

#[test]
fn terminate_from_event_mode() {
    let f = Fmu3::with_event_mode();
    f.initialize();
    assert_eq!(unsafe { fmi3Terminate(f.c) }, fmi3OK);
}

#[test]
fn an_fmu_state_saved_in_event_mode_restores_into_it_where_it_is_used() {
    let f = Fmu3::with_event_mode();
    f.initialize();
    let saved = f.get_state();
    enter_step_mode(&f);
    do_step(&f, 0.0);
    assert_eq!(unsafe { fmi3SetFMUState(f.c, saved) }, fmi3OK);
    // Back in Event Mode: a step is refused until the master leaves it.
    assert_eq!(f.step(0.0, H), fmi3Error);

    // An instance without Event Mode, and an FMI 2.0 instance, restore the
    // same point of the simulation into Step Mode (stepComplete).
    let bytes = f.serialize(saved);
    let g = Fmu3::new();
    let (s, p) = g.deserialize(&bytes);
    assert_eq!(s, fmi3OK, "{}", g.last_error());
    assert_eq!(unsafe { fmi3SetFMUState(g.c, p) }, fmi3OK);
    assert_eq!(g.step(0.0, H), fmi3OK, "{}", g.last_error());

    let two = Fmu::new();
    let (s, p) = two.deserialize(&bytes);
    assert_eq!(s, fmi2OK, "{}", two.last_error());
    assert_eq!(unsafe { fmi2SetFMUstate(two.c, p) }, fmi2OK);
    assert_eq!(two.step(0.0, H), fmi2OK, "{}", two.last_error());
}

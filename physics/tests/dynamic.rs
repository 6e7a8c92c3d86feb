//! The dynamic field's operators against each other and against the static
//! model: the compensator's command makes the field-driven actuator follow
//! the demand at any frequency; the actuator's state lies on the static
//! model's path; a vanishing dynamic field gives the static model.

use ja_physics::dynamic::actuator::DynamicForward;
use ja_physics::dynamic::compensator;
use ja_physics::dynamic::{EddyGeometry, Losses};
use ja_physics::{
    Curve, Direction, Forward, Inverse, Model, DEFAULT_FIELD_LIMIT, DEFAULT_TOLERANCE, MU0, PAPER,
};

static EVALS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// A laminated Terfenol-D rod: sigma 1.6e6 S/m, 1 mm laminae, and an
/// excess coefficient.
fn losses() -> Losses {
    Losses::new(1.6e6, 1e-3, EddyGeometry::Lamination, 2.0).unwrap()
}

fn model() -> Model {
    Model::new(PAPER, Curve::Ising).unwrap()
}

/// A triangle of amplitude `amp` at `freq`, sampled `n` times per period.
fn triangle(amp: f64, freq: f64, n: usize, periods: usize) -> (Vec<f64>, f64) {
    let dt = 1.0 / (freq * n as f64);
    let u = (0..=n * periods)
        .map(|i| {
            let phase = (i % n) as f64 / n as f64;
            amp * (1.0 - 4.0 * (phase - 0.25).abs()).max(-1.0)
        })
        .collect();
    (u, dt)
}

/// The demand `u` (samples every `dt`, moving linearly between them) through
/// the dynamic compensator into the dynamic actuator, driven over each step
/// by the command along the demand's line: the largest |M - u_d| at the
/// samples, in Ms.
fn tracking_error(u: &[f64], dt: f64, losses: Losses, tol: f64) -> f64 {
    let model = model();
    let mut inv = Inverse::new(model, tol, DEFAULT_FIELD_LIMIT).unwrap();
    let mut act = DynamicForward::new(model, losses, tol);
    let mut worst: f64 = 0.0;
    for w in u.windows(2) {
        let (u0, u1) = (w[0], w[1]);
        let rate = (u1 - u0) / dt;
        // The command along the line: the static compensator from its
        // committed state to the demand at tau, with the rate there.
        let field = |tau: f64| {
            let e = inv.evaluate(u0 + rate * tau).expect("a reachable demand");
            let c = compensator::command(&model, &losses, &e, rate, DEFAULT_FIELD_LIMIT);
            let dir = if rate > 0.0 {
                Direction::Up
            } else {
                Direction::Down
            };
            let f = model.susceptibility(e.v, e.m, dir).value;
            (c.v, rate / f.max(1e-12))
        };
        let e = act.evaluate(&field, dt).expect("an integrable step");
        EVALS.fetch_add(e.evaluations as usize, std::sync::atomic::Ordering::Relaxed);
        act.commit(&e);
        inv.step(u1).unwrap();
        worst = worst.max((act.m() - u1).abs() / PAPER.ms);
    }
    worst
}

#[test]
fn the_dynamic_compensator_makes_the_actuator_follow_at_any_frequency() {
    for freq in [1.0, 100.0, 1000.0] {
        let (u, dt) = triangle(0.85 * PAPER.ms, freq, 400, 2);
        for tol in [1e-6, 1e-8, 1e-10] {
            EVALS.store(0, std::sync::atomic::Ordering::Relaxed);
            let err = tracking_error(&u, dt, losses(), tol);
            let per =
                EVALS.load(std::sync::atomic::Ordering::Relaxed) as f64 / (u.len() - 1) as f64;
            println!("{freq} Hz, tol {tol:e}: max |M - u_d| = {err:.2e} Ms, {per:.1} evaluations per sample");
        }
        let err = tracking_error(&u, dt, losses(), DEFAULT_TOLERANCE);
        assert!(err < 1e-6, "{freq} Hz: {err:e}");
    }
}

#[test]
fn the_static_compensator_falls_behind_a_dynamic_actuator() {
    // The same actuator driven by the static command: the loop lags and
    // widens with frequency.
    let model = model();
    let mut errs = vec![];
    for freq in [1.0, 100.0, 1000.0] {
        let (u, dt) = triangle(0.85 * PAPER.ms, freq, 400, 2);
        let mut inv = Inverse::new(model, DEFAULT_TOLERANCE, DEFAULT_FIELD_LIMIT).unwrap();
        let mut act = DynamicForward::new(model, losses(), DEFAULT_TOLERANCE);
        let mut worst: f64 = 0.0;
        for w in u.windows(2) {
            let (u0, u1) = (w[0], w[1]);
            let rate = (u1 - u0) / dt;
            let field = |tau: f64| {
                let e = inv.evaluate(u0 + rate * tau).unwrap();
                (e.v, 0.0)
            };
            let e = act.evaluate(&field, dt).unwrap();
            act.commit(&e);
            inv.step(u1).unwrap();
            worst = worst.max((act.m() - u1).abs() / PAPER.ms);
        }
        println!("{freq} Hz, static command: max |M - u_d| = {worst:.2e} Ms");
        errs.push(worst);
    }
    assert!(
        errs[0] < 1e-3 && errs[1] > 10.0 * errs[0] && errs[2] > 3.0 * errs[1],
        "{errs:?}"
    );
}

/// The ODE of the dynamic actuator in both its states, `(H_hyst, M)`,
/// `dH_hyst/dt = R^-1(H_a - H_hyst)/(mu0 (1 + F))`, `dM/dt = F dH_hyst/dt`,
/// by classic RK4 in fine fixed steps: `(H_hyst, M)` at the samples.
fn fine_reference(h: &[f64], dt: f64, losses: &Losses, substeps: usize) -> Vec<(f64, f64)> {
    let model = model();
    let rhs = |g_field: f64, y: [f64; 2]| {
        let g = g_field - y[0];
        let dir = if g >= 0.0 {
            Direction::Up
        } else {
            Direction::Down
        };
        let f = model.susceptibility(y[0], y[1], dir).value;
        let rate = losses.rate(g).0 / (MU0 * (1.0 + f));
        [rate, f * rate]
    };
    let mut y = [0.0, 0.0];
    let mut out = vec![];
    let d = dt / substeps as f64;
    for w in h.windows(2) {
        let slope = (w[1] - w[0]) / dt;
        for i in 0..substeps {
            let t = i as f64 * d;
            let at = |s: f64| w[0] + slope * s;
            let k1 = rhs(at(t), y);
            let y2 = [y[0] + 0.5 * d * k1[0], y[1] + 0.5 * d * k1[1]];
            let k2 = rhs(at(t + 0.5 * d), y2);
            let y3 = [y[0] + 0.5 * d * k2[0], y[1] + 0.5 * d * k2[1]];
            let k3 = rhs(at(t + 0.5 * d), y3);
            let y4 = [y[0] + d * k3[0], y[1] + d * k3[1]];
            let k4 = rhs(at(t + d), y4);
            for n in 0..2 {
                y[n] += d / 6.0 * (k1[n] + 2.0 * k2[n] + 2.0 * k3[n] + k4[n]);
            }
        }
        out.push((y[0], y[1]));
    }
    out
}

#[test]
fn the_actuator_agrees_with_a_fine_explicit_integration() {
    // At 1 kHz, where the dynamic field is a large part of the applied one:
    // the reference's error falls as its step's fourth power (checked by
    // two step sizes), far below the difference asserted.
    let model = model();
    let losses = losses();
    let (h, dt) = triangle(3e5, 1000.0, 100, 2);
    let coarse = fine_reference(&h, dt, &losses, 800);
    let fine = fine_reference(&h, dt, &losses, 1600);
    let mut act = DynamicForward::new(model, losses, 1e-10);
    let (mut worst, mut own, mut lag): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for (i, w) in h.windows(2).enumerate() {
        let rate = (w[1] - w[0]) / dt;
        let e = act.evaluate(&|tau| (w[0] + rate * tau, rate), dt).unwrap();
        act.commit(&e);
        worst = worst.max((act.m() - fine[i].1).abs() / PAPER.ms);
        own = own.max((coarse[i].1 - fine[i].1).abs() / PAPER.ms);
        lag = lag.max((act.h_hyst() - w[1]).abs() / PAPER.ms);
    }
    println!("1 kHz: |M - M_ref| {worst:.2e} Ms (reference's own {own:.2e}); H_a - H_hyst up to {lag:.2e} Ms");
    assert!(
        own < 1e-9 && worst < 1e-8 && lag > 1e-3,
        "{worst:e} {own:e} {lag:e}"
    );
}

#[test]
fn a_vanishing_dynamic_field_gives_the_static_model() {
    // The difference from the static model falls with the eddy coefficient.
    let model = model();
    let (h, dt) = triangle(3e5, 50.0, 200, 1);
    let diff = |k_e: f64| {
        let losses = Losses::from_coefficients(k_e, 0.0).unwrap();
        let mut act = DynamicForward::new(model, losses, 1e-10);
        let mut fwd = Forward::new(model, 1e-10);
        let mut worst: f64 = 0.0;
        for w in h.windows(2) {
            let rate = (w[1] - w[0]) / dt;
            let e = act.evaluate(&|tau| (w[0] + rate * tau, rate), dt).unwrap();
            act.commit(&e);
            worst = worst.max((fwd.step(w[1]).unwrap() - act.m()).abs() / PAPER.ms);
        }
        worst
    };
    let (d1, d2) = (diff(1e-3), diff(1e-5));
    println!("k_e 1e-3: {d1:.2e} Ms, 1e-5: {d2:.2e} Ms");
    assert!(d2 < d1 / 30.0 && d2 < 1e-3, "{d1:e} {d2:e}");
}

//! The sensitivities dM/dp against central differences of the actuator
//! operator N at p +- dp on the same field path (tight tolerance,
//! Richardson-extrapolated), on major and minor loops of both curves, for all
//! five parameters: along a given field path, and along the adaptive
//! compensator's own path.

mod common;

use common::{piecewise, MAJOR_AND_MINOR};
use ja_physics::adaptive::{
    AdaptSettings, Adaptive, Estimated, ParameterSet, PathSensitivity, PARAMETER_COUNT,
};
use ja_physics::{Curve, Forward, Inverse, Model, RawParams, DEFAULT_FIELD_LIMIT, PAPER};

/// The actuator's M along `path` with the parameters `raw`.
fn forward(raw: RawParams, curve: Curve, path: &[f64]) -> Vec<f64> {
    let mut f = Forward::new(Model::new(raw, curve).expect("valid parameters"), 1e-13);
    path.iter()
        .map(|&h| f.step(h).expect("a finite field"))
        .collect()
}

/// `dM/dp` along `path` by central differences of N at p +- e and p +- e/2,
/// Richardson-extrapolated (truncation ~ e^4), per parameter.
fn differences(curve: Curve, path: &[f64]) -> [Vec<f64>; PARAMETER_COUNT] {
    Estimated::ALL.map(|p| {
        let x = p.value_of(&PAPER);
        let central = |e: f64| -> Vec<f64> {
            let (mut up, mut down) = (PAPER, PAPER);
            p.set_in(&mut up, x + e);
            p.set_in(&mut down, x - e);
            let (u, d) = (forward(up, curve, path), forward(down, curve, path));
            u.iter().zip(&d).map(|(u, d)| (u - d) / (2.0 * e)).collect()
        };
        let e = 1e-4 * x.abs();
        let (coarse, fine) = (central(e), central(0.5 * e));
        coarse
            .iter()
            .zip(&fine)
            .map(|(c, f)| (4.0 * f - c) / 3.0)
            .collect()
    })
}

/// The error bounds of the sensitivities' integration at tolerance `tol`:
/// `tol*Ms` on M and on each `p dM/dp`.
fn tolerances(tol: f64) -> [f64; 1 + PARAMETER_COUNT] {
    let mut atol = [tol * PAPER.ms; 1 + PARAMETER_COUNT];
    for p in Estimated::ALL {
        atol[1 + p as usize] = tol * PAPER.ms / p.value_of(&PAPER).abs();
    }
    atol
}

/// The largest `|S_p - FD_p| * p / Ms` over the path, per parameter.
fn worst(s: &[[f64; PARAMETER_COUNT]], fd: &[Vec<f64>; PARAMETER_COUNT]) -> [f64; PARAMETER_COUNT] {
    Estimated::ALL.map(|p| {
        let i = p as usize;
        s.iter()
            .zip(&fd[i])
            .map(|(s, d)| (s[i] - d).abs() * p.value_of(&PAPER).abs() / PAPER.ms)
            .fold(0.0, f64::max)
    })
}

#[test]
fn sensitivities_are_the_differences_of_the_actuator_along_a_field_path() {
    let all = ParameterSet::of(&Estimated::ALL);
    for curve in [Curve::Ising, Curve::Langevin] {
        let model = Model::new(PAPER, curve).expect("the paper's parameters");
        // Finely and coarsely sampled: the moves are many short ones or a
        // few long ones with reversals, switches and minor loops inside.
        for per_leg in [400, 7] {
            let path = piecewise(&MAJOR_AND_MINOR, per_leg);
            let fd = differences(curve, &path);
            for (tol, bound) in [(1e-10, 1e-9), (1e-8, 1e-7)] {
                let mut actuator = Forward::new(model, tol);
                let mut sensitivity = PathSensitivity::ZERO;
                let mut along = Vec::new();
                for &h in &path {
                    let from = (actuator.h(), actuator.m());
                    let moved = sensitivity
                        .advance(&model, all, &tolerances(tol), from, h)
                        .expect("a finite path");
                    actuator.step(h).expect("a finite field");
                    // The system's own M is the actuator's, to the tolerance.
                    assert!((moved.m - actuator.m()).abs() <= 10.0 * tol * PAPER.ms);
                    sensitivity = moved.sensitivity;
                    along.push(sensitivity.s);
                }
                let w = worst(&along, &fd);
                for p in Estimated::ALL {
                    assert!(
                        w[p as usize] <= bound,
                        "{curve:?}, {per_leg} per leg, tol {tol:e}: {p:?} off by {:e} Ms",
                        w[p as usize]
                    );
                }
            }
        }
    }
}

#[test]
fn sensitivities_along_the_adaptive_compensators_own_path() {
    // Adapting, with measurements equal to its predictions: the estimates
    // stay the nominal parameters, the compensator is the plain one bit for
    // bit, and its sensitivities are N's differences along its own v.
    let ms = PAPER.ms;
    let demands: Vec<f64> = piecewise(
        &[0.0, 0.8 * ms, -0.8 * ms, 0.5 * ms, 0.1 * ms, 0.7 * ms],
        250,
    );
    for curve in [Curve::Ising, Curve::Langevin] {
        let model = Model::new(PAPER, curve).expect("the paper's parameters");
        let tol = 1e-10;
        let inverse = Inverse::new(model, tol, DEFAULT_FIELD_LIMIT).expect("a valid limit");
        let mut plain = inverse.clone();
        let mut settings = AdaptSettings::new(ms);
        settings.parameters = ParameterSet::of(&Estimated::ALL);
        let mut c = Adaptive::new(inverse, settings).expect("valid settings");
        c.set_adapt(true).expect("a curve with a gradient");
        let (mut path, mut along) = (Vec::new(), Vec::new());
        for &u in &demands {
            let v = c.step(u, c.m(), 1e-3).expect("a reachable demand");
            assert_eq!(v.to_bits(), plain.step(u).expect("reachable").to_bits());
            assert_eq!(c.estimates(), PAPER);
            path.push(v);
            along.push(*c.sensitivity());
        }
        let fd = differences(curve, &path);
        let w = worst(&along, &fd);
        for p in Estimated::ALL {
            assert!(
                w[p as usize] <= 1e-9,
                "{curve:?}: {p:?} off by {:e} Ms",
                w[p as usize]
            );
        }
    }
}

//! The field-driven dynamic actuator: the applied field `H_a(t)` given, the
//! static field `H_hyst` follows from the ODE the dynamic field makes,
//! `H_a = H_hyst + R(dB/dt)`, `B = mu0 (H_hyst + M)`:
//!
//! `dH_hyst/dt = R^-1(H_a - H_hyst) / (mu0 (1 + F))`,
//!
//! `F = dM/dH_hyst` the static model's susceptibility on the branch of the
//! static field's motion (towards the applied field: `delta` is the sign of
//! `H_a - H_hyst`), and `M` the static model's magnetization along the path
//! of `H_hyst` ([`crate::Forward`]: exact and rate-independent, the same
//! operator the static actuator is).
//!
//! So only the static field is integrated in time ([`super::rosenbrock`],
//! with its error in the flux `H_hyst + M`, `(1 + F)` times its own, within
//! the tolerance of Ms), with the linear field's relaxation state `w` where
//! it relaxes (`tau dw/dt = dB/dt - w`, `R^-1` then taken with that state:
//! [`Losses::rate_with`]). Its steps are cut where it turns (where the rate
//! changes sign, located on the step's cubic interpolants), where the static
//! operator is committed, so that each step moves it one way. Where the
//! dynamic field is zero the operator is the static one.

use super::rosenbrock::{inverse_cube_root, step, TimeError, TimeOde};
use super::Losses;
use crate::anisotropy::MU0;
use crate::direction::Direction;
use crate::forward::Forward;
use crate::roots;
use crate::susceptibility::Model;
use std::cell::Cell;
use std::convert::Infallible;

/// The state of the dynamic actuator: the static operator along the static
/// field's path, and the time step to try next.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicForward {
    forward: Forward,
    losses: Losses,
    step: f64,
    /// The linear field's relaxation state.
    w: f64,
}

/// The state [`DynamicForward::evaluate`] ends in.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicForwardEval {
    /// The static operator at the end.
    pub forward: Forward,
    /// The time step to try next.
    pub step: f64,
    /// The applied field at the end.
    pub h: f64,
    /// `dB/dt` at the end (T/s).
    pub b_rate: f64,
    /// The linear field's relaxation state at the end (T/s; 0 where it does
    /// not relax).
    pub w: f64,
    /// Evaluations of the curve (of F and along the static path).
    pub evaluations: u32,
}

impl DynamicForwardEval {
    pub fn h_hyst(&self) -> f64 {
        self.forward.h()
    }
    pub fn m(&self) -> f64 {
        self.forward.m()
    }
}

/// The ODE of the module's doc, the static operator committed at the step's
/// start, the applied field `field(tau) = (H_a, dH_a/dtau)`.
struct FieldDriven<'a, F> {
    forward: &'a Forward,
    losses: &'a Losses,
    field: &'a F,
    /// The direction where `H_a = H_hyst` exactly.
    resting: Direction,
    /// Evaluations of the curve so far (of F, and along the static path).
    work: &'a Cell<u32>,
}

impl<F: Fn(f64) -> (f64, f64)> FieldDriven<'_, F> {
    /// The part of the field that drives the rate at `(tau, h, w)`: the
    /// rate has its sign.
    #[inline]
    fn drive(&self, tau: f64, h: f64, w: f64) -> f64 {
        (self.field)(tau).0 - h - self.losses.state_weight() * w
    }

    #[inline]
    fn direction(&self, g: f64) -> Direction {
        if g > 0.0 {
            Direction::Up
        } else if g < 0.0 {
            Direction::Down
        } else {
            self.resting
        }
    }

    /// `F` at the static field `h` on the path from the committed state, on
    /// the branch of `dir`; NaN where the path cannot be integrated (the
    /// step then fails).
    fn susceptibility(&self, h: f64, dir: Direction) -> f64 {
        match self.forward.evaluate(h) {
            Ok(e) => {
                self.work.set(
                    self.work
                        .get()
                        .saturating_add(e.evaluations.saturating_add(1)),
                );
                self.forward.model().susceptibility(h, e.m, dir).value
            }
            Err(_) => f64::NAN,
        }
    }

    /// `(dH_hyst/dtau, dw/dtau)` at `(tau, h, w)`.
    fn rates(&self, tau: f64, h: f64, w: f64) -> [f64; 2] {
        let g = (self.field)(tau).0 - h;
        let f = self.susceptibility(h, self.direction(self.drive(tau, h, w)));
        let b_rate = self.losses.rate_with(g, w).0;
        [b_rate / (MU0 * (1.0 + f)), self.relaxation(b_rate, w)]
    }

    /// `dw/dtau`: 0 where the linear field does not relax.
    #[inline]
    fn relaxation(&self, b_rate: f64, w: f64) -> f64 {
        if self.losses.relaxes() {
            (b_rate - w) / self.losses.tau()
        } else {
            0.0
        }
    }
}

impl<F: Fn(f64) -> (f64, f64)> TimeOde<2> for FieldDriven<'_, F> {
    fn rhs(&self, tau: f64, y: &[f64; 2]) -> [f64; 2] {
        self.rates(tau, y[0], y[1])
    }

    /// The stiff part exactly (`dR^-1/dg`), the path's own change of F
    /// (second order in the rate) left out: a W-method's Jacobian need not
    /// be exact.
    fn jacobian(&self, tau: f64, y: &[f64; 2]) -> ([[f64; 2]; 2], [f64; 2]) {
        let (h_a, h_a_rate) = (self.field)(tau);
        let g = h_a - y[0];
        let f = self.susceptibility(y[0], self.direction(self.drive(tau, y[0], y[1])));
        let q = 1.0 / (MU0 * (1.0 + f));
        let slope = self.losses.rate_with(g, y[1]).1;
        let c_w = self.losses.state_weight();
        // The rate by H_hyst, by w and by time.
        let (by_h, by_w, by_t) = (-slope, -c_w * slope, slope * h_a_rate);
        let relax = if self.losses.relaxes() {
            1.0 / self.losses.tau()
        } else {
            0.0
        };
        (
            [[by_h * q, by_w * q], [by_h * relax, (by_w - 1.0) * relax]],
            [by_t * q, by_t * relax],
        )
    }
}

impl DynamicForward {
    /// Demagnetized, at the tolerance `tol` of the static operator (and of
    /// the flux's error in time). `losses` should not be static: the static
    /// model is [`Forward`].
    pub fn new(model: Model, losses: Losses, tol: f64) -> DynamicForward {
        DynamicForward {
            forward: Forward::new(model, tol),
            losses,
            step: f64::INFINITY,
            w: 0.0,
        }
    }

    /// The state after `duration` seconds of the applied field `field(tau) =
    /// (H_a, dH_a/dtau)`, `tau` in `[0, duration]`; state unchanged.
    pub fn evaluate<F: Fn(f64) -> (f64, f64)>(
        &self,
        field: &F,
        duration: f64,
    ) -> Result<DynamicForwardEval, TimeError> {
        advance(
            &self.forward,
            &self.losses,
            (self.step, self.w),
            field,
            duration,
        )
    }

    /// Makes an evaluation of this operator the committed state.
    pub fn commit(&mut self, eval: &DynamicForwardEval) {
        self.forward.clone_from(&eval.forward);
        self.step = eval.step;
        self.w = eval.w;
    }

    /// The static field `H_hyst`.
    pub fn h_hyst(&self) -> f64 {
        self.forward.h()
    }
    pub fn m(&self) -> f64 {
        self.forward.m()
    }
    pub fn direction(&self) -> Direction {
        self.forward.direction()
    }
    /// The flux density `mu0 (H_hyst + M)`.
    pub fn b(&self) -> f64 {
        MU0 * (self.forward.h() + self.forward.m())
    }
    /// The static operator along the static field.
    pub fn forward(&self) -> &Forward {
        &self.forward
    }
    pub fn losses(&self) -> &Losses {
        &self.losses
    }
}

/// The dynamic actuator from the static operator `forward` (committed at
/// the static field), its next time step `first_step`, after `duration`
/// seconds of the applied field `field(tau) = (H_a, dH_a/dtau)`: see the
/// module.
pub fn advance<F: Fn(f64) -> (f64, f64)>(
    forward: &Forward,
    losses: &Losses,
    (first_step, w0): (f64, f64),
    field: &F,
    duration: f64,
) -> Result<DynamicForwardEval, TimeError> {
    let mut forward = forward.clone();
    let mut w = w0;
    // The direction the static field moves in: the sign of H_a - H_hyst,
    // kept where that is within the step's tolerance of 0 (at a turn).
    let mut dir = forward.direction();
    let mut tau = 0.0;
    let mut h = first_step.min(duration);
    let mut next_step = first_step;
    let mut steps = 0usize;
    let work = Cell::new(0u32);
    // A turn located at a step's start flips the direction once there.
    let mut flipped_here = false;
    let min_step = 1e-14 * duration;
    while tau < duration {
        if steps >= super::rosenbrock::MAX_STEPS {
            return Err(TimeError::TooManySteps { at: tau });
        }
        steps += 1;
        let last = tau + h >= duration * (1.0 - 1e-14);
        let h_here = if last { duration - tau } else { h };
        let shifted = |t: f64| field(tau + t);
        let y0 = forward.h();
        let c_w = losses.state_weight();
        let g0 = shifted(0.0).0 - y0 - c_w * w;
        // The step's tolerance in the static field: the flux's error is
        // (1 + F) times its own; in the relaxation's state, the field it
        // makes.
        let f0 = forward.model().susceptibility(y0, forward.m(), dir).value;
        let atol = forward.tolerance() * forward.model().params.ms() / (1.0 + f0);
        let atol_w = if c_w != 0.0 {
            atol / c_w.abs()
        } else {
            f64::INFINITY
        };
        if g0.abs() > atol {
            dir = if g0 > 0.0 {
                Direction::Up
            } else {
                Direction::Down
            };
        }
        let ode = FieldDriven {
            forward: &forward,
            losses,
            field: &shifted,
            resting: dir,
            work: &work,
        };
        let (y1, y_hat) = step(&ode, 0.0, &[y0, w], h_here);
        let err = ((y1[0] - y_hat[0]) / atol)
            .abs()
            .max(((y1[1] - y_hat[1]) / atol_w).abs());
        let finite = y1[0].is_finite() && y1[1].is_finite();
        if !(finite && err <= 1.0) {
            let shrink = if err.is_finite() {
                (0.9 * inverse_cube_root(err)).clamp(0.1, 0.9)
            } else {
                0.25
            };
            h = h_here * shrink;
            if h < min_step {
                return Err(if finite {
                    TimeError::StepUnderflow { at: tau }
                } else {
                    TimeError::NonFinite { at: tau }
                });
            }
            continue;
        }
        let g1 = ode.drive(h_here, y1[0], y1[1]);
        let turns = dir.sign() * g1 < 0.0 && g1.abs() > atol;
        let (h_taken, y_end) = if turns {
            // The static field turns inside the step: step to where its
            // rate changes sign, found on the step's cubics.
            let slope0 = ode.rates(0.0, y0, w);
            let slope1 = ode.rates(h_here, y1[0], y1[1]);
            let at = turning_point(
                &|t| ode.drive(t, 0.0, 0.0),
                [(y0, slope0[0]), (w, slope0[1])],
                [(y1[0], slope1[0]), (y1[1], slope1[1])],
                (h_here, c_w),
                g0,
                g1,
            );
            if at * h_here < min_step && !flipped_here {
                // At its start: the step before ended at the turn.
                dir = dir.opposite();
                flipped_here = true;
                continue;
            }
            let h_turn = (at * h_here).max(min_step);
            steps += 1;
            (h_turn, step(&ode, 0.0, &[y0, w], h_turn).0)
        } else {
            (h_here, y1)
        };
        w = y_end[1];
        let e = forward
            .evaluate(y_end[0])
            .map_err(|_| TimeError::NonFinite { at: tau })?;
        work.set(work.get().saturating_add(e.evaluations));
        forward.commit(&e);
        flipped_here = false;
        if turns {
            dir = dir.opposite();
            tau += h_taken;
        } else {
            tau = if last { duration } else { tau + h_taken };
            let grow = if err == 0.0 {
                5.0
            } else {
                (0.9 * inverse_cube_root(err)).clamp(0.2, 5.0)
            };
            next_step = h * grow;
            h = next_step;
        }
    }
    let (h_end, _) = field(duration);
    let g = h_end - forward.h();
    let b_rate = if g == 0.0 && w == 0.0 {
        0.0
    } else {
        losses.rate_with(g, w).0
    };
    Ok(DynamicForwardEval {
        forward,
        step: next_step,
        h: h_end,
        b_rate,
        w,
        evaluations: work.get(),
    })
}

/// Where in a step of `h` the driving field `H_a - H_hyst - c_w w` (the
/// applied part `applied(tau)`, the states on their cubic Hermite
/// interpolants from `start` to `end`, each `(value, slope)`) changes sign,
/// as a fraction of the step: it goes from `g0` to `g1`, of opposite signs.
fn turning_point<A: Fn(f64) -> f64>(
    applied: &A,
    start: [(f64, f64); 2],
    end: [(f64, f64); 2],
    (h, c_w): (f64, f64),
    g0: f64,
    g1: f64,
) -> f64 {
    let hermite = |t: f64, (y0, slope0): (f64, f64), (y1, slope1): (f64, f64)| {
        let u = 1.0 - t;
        u * u * (1.0 + 2.0 * t) * y0
            + t * t * (3.0 - 2.0 * t) * y1
            + h * t * u * (u * slope0 - t * slope1)
    };
    let g = |t: f64| {
        let y = hermite(t, start[0], end[0]);
        let w = if c_w != 0.0 {
            hermite(t, start[1], end[1])
        } else {
            0.0
        };
        applied(t * h) - y - c_w * w
    };
    let found: Result<f64, Infallible> = roots::illinois(
        |t| Ok(g(t)),
        (0.0, g0),
        (1.0, g1),
        |_, _, a, b| (b - a).abs() <= 1e-12,
        100,
    );
    found.unwrap_or_else(|never| match never {})
}

//! The sensitivities `S_p = dM/dp` of the field path's magnetization to the
//! parameters, at a fixed field path, integrated along a monotone stretch
//! with the magnetization itself (docs/adaptive.md, "Sensitivities").
//!
//! On each branch of the pinning switch, `dM/dH = F(H, M; p)` gives
//! `dS/dH = F_M S + F_p`. The system `(M, S)` is integrated by the
//! Dormand-Prince 5(4) pair with error control on every component at the
//! model's tolerance, the stages of a step on one branch; where the switch
//! (`delta*(Man - M)` changing sign) falls inside a step it is located on
//! the step's Hermite interpolant and stepped to exactly, so that the kink
//! of the right-hand side lies on a step boundary. `S` is continuous there
//! (F is, the irreversible term vanishing at the switch) and at a reversal
//! (whose field the path fixes): no jump conditions but continuity.

use super::gradient::{gradient, switch, Gradient};
use super::parameters::{ParameterSet, PARAMETER_COUNT};
use crate::direction::Direction;
use crate::field::first_field_step;
use crate::integrator::dormand_prince::{
    A21, A31, A32, A41, A42, A43, A51, A52, A53, A54, A61, A62, A63, A64, A65, B1, B3, B4, B5, B6,
    C2, C3, C4, C5, E1, E3, E4, E5, E6, E7,
};
use crate::integrator::{PathError, MAX_STEPS};
use crate::roots::illinois;
use crate::susceptibility::Model;
use std::convert::Infallible;

/// Components of the integrated system: M, then the sensitivities of the
/// estimated parameters in the order of [`super::Estimated::ALL`].
const COMPONENTS: usize = 1 + PARAMETER_COUNT;

type State = [f64; COMPONENTS];

/// The sensitivities at the end of the last move, with the step the next
/// move on the same stretch starts with: plain data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSensitivity {
    /// `dM/dp` (A/m per unit of p) for each parameter, in the order of
    /// [`super::Estimated::ALL`]; zero for one not estimated.
    pub s: [f64; PARAMETER_COUNT],
    /// The next trial step (magnitude) of a stretch in `dir`; `0` where
    /// none has begun (a move then starts with the field path's first step).
    pub step: f64,
    pub dir: Direction,
}

/// Where a move of [`PathSensitivity::advance`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensitivityMove {
    pub sensitivity: PathSensitivity,
    /// M at the move's end by this integration (the operator's own M is
    /// the one committed; the two agree to the tolerance).
    pub m: f64,
    /// Accepted steps and evaluations of the gradient (of the curve).
    pub steps: u32,
    pub evaluations: u32,
}

impl PathSensitivity {
    /// The demagnetized state's: it depends on no parameter.
    pub const ZERO: PathSensitivity = PathSensitivity {
        s: [0.0; PARAMETER_COUNT],
        step: 0.0,
        dir: Direction::Up,
    };

    /// Checked plain data: finite values, a step `>= 0`.
    pub fn is_valid(&self) -> bool {
        self.s.iter().all(|x| x.is_finite()) && self.step.is_finite() && self.step >= 0.0
    }

    /// Integrates `(M, S)` from `(h0, m0)` with the present sensitivities
    /// monotonically to `h1`, for the parameters of `set`, each step's
    /// local error within `atol[0]` (A/m) on M and `atol[1 + p]` on `S_p`.
    /// The state is unchanged; the move is returned.
    pub fn advance(
        &self,
        model: &Model,
        set: ParameterSet,
        atol: &[f64; COMPONENTS],
        (h0, m0): (f64, f64),
        h1: f64,
    ) -> Result<SensitivityMove, PathError> {
        if !(h0.is_finite() && h1.is_finite() && m0.is_finite()) {
            return Err(PathError::NonFinite(if h1.is_finite() { h0 } else { h1 }));
        }
        let Some(dir) = Direction::between(h0, h1) else {
            return Ok(SensitivityMove {
                sensitivity: *self,
                m: m0,
                steps: 0,
                evaluations: 0,
            });
        };
        let system = System { model, dir, set };
        let mut y = [0.0; COMPONENTS];
        y[0] = m0;
        y[1..].copy_from_slice(&self.s);
        let sign = dir.sign();
        let scale = 2.0 * model.params.a();
        let mut step = if self.dir == dir && self.step > 0.0 {
            self.step
        } else {
            first_field_step(model)
        };
        let mut x = h0;
        // At the switch itself (the demagnetized state) the solution enters
        // the irreversible side: on the reversible branch `delta*(Man - M)`
        // grows (docs/adaptive.md).
        let mut above = switch(model, x, y[0], dir) >= 0.0;
        let mut evaluations = 2;
        let mut k1 = system.rhs(&system.gradient(x, y[0], Some(above))?, &y);
        // Switches located at the very start of a step flip the side without
        // moving; more than two in a row would be rounding, not a switch.
        let mut idle_flips = 0;
        let mut steps = 0u32;
        loop {
            let remaining = sign * (h1 - x);
            if remaining <= 0.0 {
                break;
            }
            if steps as usize >= MAX_STEPS {
                return Err(PathError::TooManySteps { at: x });
            }
            let max = scale.max(0.25 * x.abs());
            let min = 1e-13 * x.abs().max(1e-3 * scale);
            let mut len = step.min(max);
            let last = len >= remaining;
            if last {
                len = remaining;
            }
            let h = sign * len;
            let trial = system.dp_step(x, &y, &k1, h, above, &mut evaluations)?;
            let error = trial.error_norm(&system, atol);
            if error.is_nan() || error > 1.0 {
                // Also for a non-finite error: shrink.
                let factor = if error.is_finite() {
                    (0.9 * error.powf(-0.2)).clamp(0.2, 0.9)
                } else {
                    0.2
                };
                step = len * factor;
                if step < min {
                    return Err(PathError::StepUnderflow { at: x });
                }
                continue;
            }
            let grow = if error > 0.0 {
                (0.9 * error.powf(-0.2)).clamp(0.2, 5.0)
            } else {
                5.0
            };
            let x1 = if last { h1 } else { x + h };
            if (trial.end.switch > 0.0) != above && idle_flips < 2 {
                // The switch is inside: step to it on this branch, and go on
                // from it on the other.
                let at = locate_switch(&system, x, &y, &k1, x1, &trial, &mut evaluations);
                if at == x {
                    idle_flips += 1;
                } else {
                    let to = system.dp_step(x, &y, &k1, at - x, above, &mut evaluations)?;
                    y = to.y1;
                    idle_flips = 0;
                    steps += 1;
                }
                x = at;
                above = !above;
                k1 = system.stage(x, &y, above, &mut evaluations)?;
                step = len * grow;
                continue;
            }
            idle_flips = 0;
            y = trial.y1;
            x = x1;
            k1 = trial.k7;
            steps += 1;
            if !last || grow < 1.0 {
                step = len * grow;
            }
        }
        let mut s = [0.0; PARAMETER_COUNT];
        for p in set.iter() {
            s[p as usize] = y[1 + p as usize];
        }
        Ok(SensitivityMove {
            sensitivity: PathSensitivity { s, step, dir },
            m: y[0],
            steps,
            evaluations,
        })
    }
}

/// The system `(M, S)` on one stretch.
struct System<'a> {
    model: &'a Model,
    dir: Direction,
    set: ParameterSet,
}

/// One trial step of the pair.
struct Trial {
    y1: State,
    k7: State,
    err: State,
    end: Gradient,
}

impl Trial {
    /// The largest error relative to its component's tolerance.
    fn error_norm(&self, system: &System, atol: &[f64; COMPONENTS]) -> f64 {
        let mut worst = self.err[0].abs() / atol[0];
        for p in system.set.iter() {
            let i = 1 + p as usize;
            worst = worst.max(self.err[i].abs() / atol[i]);
        }
        if self.y1.iter().all(|v| v.is_finite()) {
            worst
        } else {
            f64::NAN
        }
    }
}

impl System<'_> {
    #[inline]
    fn gradient(&self, h: f64, m: f64, irreversible: Option<bool>) -> Result<Gradient, PathError> {
        // The compensator checks its curve before it adapts: every curve it
        // adapts on has a gradient.
        gradient(self.model, h, m, self.dir, irreversible).ok_or(PathError::NonFinite(f64::NAN))
    }

    /// `(F, F_M S + F_p)` for the estimated parameters (zero elsewhere).
    #[inline]
    fn rhs(&self, g: &Gradient, y: &State) -> State {
        let mut d = [0.0; COMPONENTS];
        d[0] = g.f;
        for p in self.set.iter() {
            let i = 1 + p as usize;
            d[i] = g.df_dm * y[i] + g.df_dp[p as usize];
        }
        d
    }

    #[inline]
    fn stage(
        &self,
        x: f64,
        y: &State,
        above: bool,
        evaluations: &mut u32,
    ) -> Result<State, PathError> {
        *evaluations += 1;
        Ok(self.rhs(&self.gradient(x, y[0], Some(above))?, y))
    }

    /// One step of the pair from `(x, y)` with first stage `k1`, of signed
    /// length `h`, on the branch of the side `above`.
    fn dp_step(
        &self,
        x: f64,
        y: &State,
        k1: &State,
        h: f64,
        above: bool,
        evaluations: &mut u32,
    ) -> Result<Trial, PathError> {
        let comb = |w: &[(f64, &State)]| {
            let mut out = *y;
            for i in 0..COMPONENTS {
                let mut sum = 0.0;
                for (c, k) in w {
                    sum += c * k[i];
                }
                out[i] += h * sum;
            }
            out
        };
        let k2 = self.stage(x + C2 * h, &comb(&[(A21, k1)]), above, evaluations)?;
        let k3 = self.stage(
            x + C3 * h,
            &comb(&[(A31, k1), (A32, &k2)]),
            above,
            evaluations,
        )?;
        let k4 = self.stage(
            x + C4 * h,
            &comb(&[(A41, k1), (A42, &k2), (A43, &k3)]),
            above,
            evaluations,
        )?;
        let k5 = self.stage(
            x + C5 * h,
            &comb(&[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]),
            above,
            evaluations,
        )?;
        let k6 = self.stage(
            x + h,
            &comb(&[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)]),
            above,
            evaluations,
        )?;
        let y1 = comb(&[(B1, k1), (B3, &k3), (B4, &k4), (B5, &k5), (B6, &k6)]);
        let end = self.gradient(x + h, y1[0], Some(above))?;
        *evaluations += 1;
        let k7 = self.rhs(&end, &y1);
        let mut err = [0.0; COMPONENTS];
        for i in 0..COMPONENTS {
            err[i] =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        // The end's switch is the point's, whatever the branch evaluated.
        Ok(Trial { y1, k7, err, end })
    }
}

/// The field in `(x0, x1]` where the switch changes sign, on the cubic
/// Hermite interpolant of M over the step (the Illinois variant of regula
/// falsi, [`illinois`]): its error is the interpolant's, far below what a misplaced kink
/// costs at the tolerance (docs/adaptive.md).
fn locate_switch(
    system: &System,
    x0: f64,
    y0: &State,
    k1: &State,
    x1: f64,
    trial: &Trial,
    evaluations: &mut u32,
) -> f64 {
    let h = x1 - x0;
    let (m0, m1, f0, f1) = (y0[0], trial.y1[0], k1[0] * h, trial.k7[0] * h);
    let m_at = |t: f64| {
        let u = 1.0 - t;
        m0 * u * u * (1.0 + 2.0 * t) + m1 * t * t * (3.0 - 2.0 * t) + f0 * t * u * u
            - f1 * t * t * u
    };
    let mut g = |t: f64| -> Result<f64, Infallible> {
        *evaluations += 1;
        Ok(switch(system.model, x0 + t * h, m_at(t), system.dir))
    };
    let Ok(g0) = g(0.0);
    let g1 = trial.end.switch;
    if g0 == 0.0 || (g0 > 0.0) == (g1 > 0.0) {
        // The start is on the end's side already (by rounding, at the
        // switch itself): the switch is at the start.
        return x0;
    }
    let close = |_: f64, _: f64, a: f64, b: f64| (b - a).abs() <= 1e-12;
    let Ok(t) = illinois(g, (0.0, g0), (1.0, g1), close, 60);
    x0 + t * h
}

//! The compensator's dynamic field: the field command that makes the
//! dynamic actuator follow a desired magnetization `u_d(t)`.
//!
//! Given the desired path of M, the static compensator gives the static
//! field `H_hyst = N^-1(u_d)` exactly, and with it the flux
//! `B = mu0 (H_hyst + u_d)`, whose rate along the demand is
//! `dB/dt = mu0 (1 + 1/F) du_d/dt` (`dH_hyst/du_d = 1/F`): the command is
//! `v = H_hyst + R(dB/dt)`, explicit, no ODE.

use super::Losses;
use crate::anisotropy::MU0;
use crate::direction::Direction;
use crate::inverse::InverseEval;
use crate::susceptibility::Model;

/// Where F vanishes (no reversible part on a reversible stretch) the rate
/// `dH_hyst/du_d = 1/F` is capped here, as the compensator's slope is.
const MAX_INVERSE_SLOPE: f64 = 1e12;

/// The dynamic command at the end of a move of the static compensator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// The field command `H_hyst + R(dB/dt)`, within the field limit.
    pub v: f64,
    /// `dB/dt` (T/s) the command drives.
    pub b_rate: f64,
    /// The command sits at the field limit (the static one, or the dynamic
    /// field pushed it there).
    pub saturated: bool,
}

/// `dB/dt` along the demand moving at `u_rate` (A/m per s) at the static
/// compensator's point `(v, m)`: `mu0 (1 + 1/F) du_d/dt`, `F` on the branch
/// the demand moves on (at the start of a move the last move's direction
/// may still be the compensator's); 0 where it is saturated or at rest.
pub fn flux_rate(model: &Model, (v, m): (f64, f64), u_rate: f64, saturated: bool) -> f64 {
    if saturated || u_rate == 0.0 {
        return 0.0;
    }
    let dir = if u_rate > 0.0 {
        Direction::Up
    } else {
        Direction::Down
    };
    let f = model.susceptibility(v, m, dir).value;
    let per_f = if f * MAX_INVERSE_SLOPE > 1.0 {
        1.0 / f
    } else {
        MAX_INVERSE_SLOPE
    };
    MU0 * u_rate * (1.0 + per_f)
}

/// The command for the static compensator's evaluation `eval` (its end on
/// the demand's path), the demand moving at `u_rate` (A/m per s) there,
/// within the field limit `v_max`, the linear field in its steady state.
pub fn command(
    model: &Model,
    losses: &Losses,
    eval: &InverseEval,
    u_rate: f64,
    v_max: f64,
) -> Command {
    let b_rate = flux_rate(model, (eval.v, eval.m), u_rate, eval.saturated);
    limited(eval, b_rate, losses.field(b_rate), v_max)
}

/// As [`command`], with the linear field's state `w` at the end (a relaxing
/// field: [`Losses::relaxed_along`]).
pub fn command_relaxed(
    model: &Model,
    losses: &Losses,
    eval: &InverseEval,
    u_rate: f64,
    v_max: f64,
    w: f64,
) -> Command {
    let b_rate = flux_rate(model, (eval.v, eval.m), u_rate, eval.saturated);
    limited(eval, b_rate, losses.field_with(b_rate, w), v_max)
}

/// The static field with the dynamic `field`, within `v_max`.
fn limited(eval: &InverseEval, b_rate: f64, field: f64, v_max: f64) -> Command {
    let v = eval.v + field;
    if v.abs() > v_max {
        Command {
            v: v_max.copysign(v),
            b_rate,
            saturated: true,
        }
    } else {
        Command {
            v,
            b_rate,
            saturated: eval.saturated,
        }
    }
}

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

/// The command for the static compensator's evaluation `eval` (its end on
/// the demand's path), the demand moving at `u_rate` (A/m per s) there,
/// within the field limit `v_max`.
pub fn command(
    model: &Model,
    losses: &Losses,
    eval: &InverseEval,
    u_rate: f64,
    v_max: f64,
) -> Command {
    // Saturated, M does not follow the demand: no flux rate; at rest none.
    let b_rate = if eval.saturated || u_rate == 0.0 {
        0.0
    } else {
        // dH_hyst/du_d = 1/F on the branch the demand moves on (at the
        // start of a move the evaluation's direction is still the last one).
        let dir = if u_rate > 0.0 {
            Direction::Up
        } else {
            Direction::Down
        };
        let f = model.susceptibility(eval.v, eval.m, dir).value;
        let per_f = if f * MAX_INVERSE_SLOPE > 1.0 {
            1.0 / f
        } else {
            MAX_INVERSE_SLOPE
        };
        MU0 * u_rate * (1.0 + per_f)
    };
    let v = eval.v + losses.field(b_rate);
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

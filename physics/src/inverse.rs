//! The compensator N^-1: desired magnetization u_d -> field command v.
//!
//! Paper eq. 9, `dH/dM = 1/F(H, M; delta)` along the desired magnetization,
//! delta = sign(dM), describes the same curve in the (H, M) plane as the
//! actuator's `dM/dH = F` (F >= 0, so H and M move together and delta is
//! the same). The compensator integrates that curve in H, as the actuator
//! does, and finds v where M reaches u_d on the dense output of the step
//! that covers it. In H the curve is regular where its slope in M is not:
//! where F vanishes (no reversible part after a reversal: the field jumps)
//! and towards saturation (the field grows without bound, `a/(1 - M/Ms)` on
//! the Langevin curve), and just after the switch, where H(M) has a
//! square-root singularity that steps in M resolve only with many short
//! steps. Steps are not cut at the demands, so the results do not depend on
//! how finely u_d is sampled; the field limit is a level of H, read off the
//! same steps.

use crate::direction::Direction;
use crate::field::{field_settings, first_field_step, FieldOde, FluxOde};
use crate::integrator::PathOde;
use crate::integrator::{self, LevelGuess, Path, PathError};
use crate::memory::{check_finite, stored_tolerance, InverseMemory, MemoryError};
use crate::params::{clamp_tolerance, ParamError, ParamName};
use crate::susceptibility::Model;
use std::marker::PhantomData;

/// Default compensator field limit `v_max`, A/m.
pub const DEFAULT_FIELD_LIMIT: f64 = 1e6;

/// Where F vanishes (c = 0 on a reversible stretch, or deep saturation) the
/// slope dv/du_d the compensator reports is capped here.
const MAX_INVERSE_SLOPE: f64 = 1e12;

/// `1/F`, capped at [`MAX_INVERSE_SLOPE`].
#[inline]
fn reciprocal_slope(f: f64) -> f64 {
    if f * MAX_INVERSE_SLOPE > 1.0 {
        1.0 / f
    } else {
        MAX_INVERSE_SLOPE
    }
}

/// How close to u_d, as a fraction of the integration's tolerance, the
/// magnetization on a step's dense output is brought at the field found: far
/// below what the dense output itself is accurate to.
const LEVEL_RESOLUTION: f64 = 1e-4;

/// What an operator that finds the field of a level reads along the field
/// path: the magnetization (the compensator) or the flux `H + M`.
pub trait Level: Copy + PartialEq + std::fmt::Debug {
    /// The field path in this quantity, as the integrator's system.
    type Ode<'a>: PathOde;
    fn ode(model: &Model, dir: Direction) -> Self::Ode<'_>;
    /// `dy/dH` where `dM/dH` is `f`.
    fn slope(f: f64) -> f64;
}

/// The compensator's level: the magnetization, `y = M`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Magnetization;

impl Level for Magnetization {
    type Ode<'a> = FieldOde<'a>;
    #[inline(always)]
    fn ode(model: &Model, dir: Direction) -> FieldOde<'_> {
        FieldOde { model, dir }
    }
    #[inline(always)]
    fn slope(f: f64) -> f64 {
        f
    }
}

/// The flux-driven operator's level: `y = H + M = B/mu0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flux;

impl Level for Flux {
    type Ode<'a> = FluxOde<'a>;
    #[inline(always)]
    fn ode(model: &Model, dir: Direction) -> FluxOde<'_> {
        FluxOde { model, dir }
    }
    #[inline(always)]
    fn slope(f: f64) -> f64 {
        1.0 + f
    }
}

/// The compensator `N^-1`: the field `v` at which the magnetization reaches
/// the demand `u_d`.
pub type Inverse = LevelOperator<Magnetization>;

/// The flux-driven operator: the field `H` at which `H + M` reaches `B/mu0`
/// (B = mu0 (H + M)); its `m` is that `y`, `H + M`.
pub type FluxDriven = LevelOperator<Flux>;

/// An operator that finds the field at which a quantity `y` of the field
/// path ([`Level`]) reaches a demanded level, with committed state (v, y)
/// and a field limit v_max.
///
/// `m` is the level quantity the model has at `v`: equal to the last demand
/// when it was reachable, the value at the limit when not.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelOperator<Q: Level> {
    model: Model,
    tol: f64,
    v_max: f64,
    v: f64,
    m: f64,
    dir: Direction,
    /// At the field limit in direction `dir`.
    saturated: bool,
    path: Option<Path>,
    /// The kept step's [`LevelGuess`], derived from `path` (kept with it, so
    /// that the samples read off one step do not each compute it).
    level_guess: Option<LevelGuess>,
    quantity: PhantomData<Q>,
}

/// Result of [`Inverse::evaluate`].
#[derive(Debug, Clone, PartialEq)]
pub struct InverseEval {
    /// Field command.
    pub v: f64,
    /// Magnetization the model reaches at `v` (= u_d unless saturated).
    pub m: f64,
    pub dir: Direction,
    /// u_d was not reachable within |v| <= v_max: v sits at the limit.
    pub saturated: bool,
    pub pole: bool,
    /// The work of the evaluation, in evaluations of the model's curve (of
    /// F or of the pinning switch).
    pub evaluations: u32,
    path: Option<Path>,
    /// The [`LevelGuess`] of `path`'s step, which the move found its level
    /// with (the operator keeps it on commit).
    level_guess: Option<LevelGuess>,
    /// As [`crate::ForwardEval`]'s: the operator's path is unchanged.
    keeps_path: bool,
}

impl InverseEval {
    /// A move that leaves the path as it is (none, or read inside it).
    #[inline]
    fn set_kept(&mut self, v: f64, m: f64, dir: Direction, saturated: bool) {
        self.v = v;
        self.m = m;
        self.dir = dir;
        self.saturated = saturated;
        self.pole = false;
        self.evaluations = 0;
        self.keeps_path = true;
    }

    /// Nothing evaluated yet: a slot for [`Inverse::evaluate_into`], not an
    /// evaluation to commit.
    pub const EMPTY: InverseEval = InverseEval {
        v: 0.0,
        m: 0.0,
        dir: Direction::Up,
        saturated: false,
        pole: false,
        evaluations: 0,
        path: None,
        level_guess: None,
        keeps_path: false,
    };
}

/// `v_max` as the compensator accepts it: finite and > 0.
pub fn check_field_limit(v_max: f64) -> Result<f64, ParamError> {
    if v_max.is_finite() && v_max > 0.0 {
        Ok(v_max)
    } else {
        Err(ParamError {
            name: ParamName::FieldLimit,
            value: v_max,
            condition: "finite and v_max > 0",
        })
    }
}

impl<Q: Level> LevelOperator<Q> {
    /// Demagnetized (v = 0, M = 0). `v_max` must be finite and > 0.
    pub fn new(model: Model, tol: f64, v_max: f64) -> Result<LevelOperator<Q>, ParamError> {
        Ok(LevelOperator {
            model,
            tol: clamp_tolerance(tol),
            v_max: check_field_limit(v_max)?,
            v: 0.0,
            m: 0.0,
            dir: Direction::Up,
            saturated: false,
            path: None,
            level_guess: None,
            quantity: PhantomData,
        })
    }

    /// How close to u_d the field found brings the dense output.
    #[inline]
    fn within(&self) -> f64 {
        LEVEL_RESOLUTION * self.tol * self.model.params.ms()
    }

    /// The field that takes the model from the committed (v, M) to `u_d`; state unchanged.
    pub fn evaluate(&self, u_d: f64) -> Result<InverseEval, PathError> {
        let mut eval = InverseEval::EMPTY;
        self.evaluate_into(u_d, &mut eval)?;
        Ok(eval)
    }

    /// [`Inverse::evaluate`] into `eval` (unspecified after an error), as
    /// [`crate::Forward::evaluate_into`].
    pub fn evaluate_into(&self, u_d: f64, eval: &mut InverseEval) -> Result<(), PathError> {
        if !u_d.is_finite() {
            return Err(PathError::NonFinite(u_d));
        }
        let Some(dir) = Direction::between(self.m, u_d) else {
            eval.set_kept(self.v, self.m, self.dir, self.saturated);
            return Ok(());
        };
        // At the limit (or beyond it, after the limit was lowered) and
        // pushing further: v stays.
        if (self.saturated && dir == self.dir) || dir.sign() * self.v >= self.v_max {
            eval.set_kept(self.v, self.m, dir, true);
            return Ok(());
        }
        if let Some((v, m, saturated)) = self.read_inside(dir, u_d) {
            eval.set_kept(self.monotone(dir, v), m, dir, saturated);
            return Ok(());
        }
        let ode = Q::ode(&self.model, dir);
        let (path, started) = Path::resume_into(
            &mut eval.path,
            &self.path,
            &ode,
            (self.v, self.m),
            dir,
            first_field_step(&self.model),
        );
        let settings = field_settings(&self.model, self.tol);
        let adv = integrator::advance_to_level(
            &ode,
            path,
            (u_d, self.v_max, self.within()),
            &settings,
            &mut eval.level_guess,
        )?;
        eval.v = self.monotone(dir, adv.x);
        eval.m = adv.y;
        eval.dir = dir;
        eval.saturated = adv.limited;
        eval.pole = adv.flagged;
        eval.evaluations = adv.evaluations.saturating_add(started);
        eval.keeps_path = false;
        Ok(())
    }

    /// The field of a move in `dir` from the committed one: never behind it
    /// (a level is found to within a small fraction of the tolerance on a
    /// dense output that is monotone only to that tolerance).
    #[inline]
    fn monotone(&self, dir: Direction, v: f64) -> f64 {
        if dir.sign() * (v - self.v) < 0.0 {
            self.v
        } else {
            v
        }
    }

    /// Makes an evaluation the committed state: only one that `evaluate` or
    /// `evaluate_into` of this operator, in its present state, returned `Ok`
    /// for (not [`InverseEval::EMPTY`], nor what a failed `evaluate_into`
    /// left, nor another operator's).
    pub fn commit(&mut self, eval: &InverseEval) {
        self.v = eval.v;
        self.m = eval.m;
        self.dir = eval.dir;
        self.saturated = eval.saturated;
        if !eval.keeps_path {
            Path::copy_option(&mut self.path, &eval.path);
            self.level_guess = eval.level_guess;
        }
    }

    /// The path to continue from, with its level guess.
    fn set_path(&mut self, path: &Option<Path>) {
        Path::copy_option(&mut self.path, path);
        self.level_guess = self.path.as_ref().and_then(Path::level_guess);
    }

    /// The common sample of a fine sampling: a move to `u_d` whose level (or
    /// the field limit) the kept step reaches, read off it (see
    /// [`Path::read_level_inside`]): `(v, M, saturated)`.
    #[inline]
    fn read_inside(&self, dir: Direction, u_d: f64) -> Option<(f64, f64, bool)> {
        // `level_guess` is there exactly when the path's step is complete.
        let guess = self.level_guess.as_ref()?;
        self.path
            .as_ref()?
            .read_level_inside(dir, u_d, self.v_max, self.within(), guess)
    }

    /// Evaluate and commit in one go; returns v.
    pub fn step(&mut self, u_d: f64) -> Result<f64, PathError> {
        // As `Forward::step`: the common sample without a slot.
        if let Some(dir) = Direction::between(self.m, u_d) {
            if !self.saturated {
                if let Some((v, m, saturated)) = self.read_inside(dir, u_d) {
                    self.v = self.monotone(dir, v);
                    self.m = m;
                    self.dir = dir;
                    self.saturated = saturated;
                    return Ok(self.v);
                }
            }
        }
        let mut e = InverseEval::EMPTY;
        self.evaluate_into(u_d, &mut e)?;
        self.commit(&e);
        Ok(e.v)
    }

    pub fn v(&self) -> f64 {
        self.v
    }
    pub fn m(&self) -> f64 {
        self.m
    }
    pub fn saturated(&self) -> bool {
        self.saturated
    }

    fn slope_of(&self, v: f64, m: f64, dir: Direction, saturated: bool) -> f64 {
        if saturated {
            return 0.0;
        }
        reciprocal_slope(Q::slope(self.model.susceptibility(v, m, dir).value))
    }

    /// dv/du_d at the committed state in the last direction (0 while saturated).
    pub fn slope(&self) -> f64 {
        self.slope_of(self.v, self.m, self.dir, self.saturated)
    }

    /// dv/du_d at the committed state for a further move in `dir`.
    pub fn slope_toward(&self, dir: Direction) -> f64 {
        self.slope_of(self.v, self.m, dir, self.saturated && dir == self.dir)
    }

    /// The direction of the last move.
    pub fn direction(&self) -> Direction {
        self.dir
    }

    /// dv/du_d at the end of an evaluation for a further move in `dir`: 0 while
    /// saturated and pushing further into the limit.
    pub fn slope_at(&self, eval: &InverseEval, dir: Direction) -> f64 {
        self.slope_of(eval.v, eval.m, dir, eval.saturated && dir == eval.dir)
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// New parameters; the state (v, M) carries over.
    pub fn set_model(&mut self, model: Model) {
        if model != self.model {
            self.model = model;
            self.set_path(&None);
            self.saturated = false;
        }
    }

    /// The operator's memory as plain data.
    pub fn memory(&self) -> InverseMemory {
        InverseMemory {
            model: self.model,
            tolerance: self.tol,
            v_max: self.v_max,
            v: self.v,
            m: self.m,
            dir: self.dir,
            saturated: self.saturated,
            path: self.path.as_ref().map(Path::memory),
        }
    }

    /// The operator with that memory, checked as the constructor would.
    pub fn from_memory(memory: &InverseMemory) -> Result<LevelOperator<Q>, MemoryError> {
        check_finite(&[memory.v, memory.m], "the compensator's state")?;
        let mut inverse = LevelOperator {
            model: memory.model,
            tol: stored_tolerance(memory.tolerance)?,
            v_max: check_field_limit(memory.v_max).map_err(|e| MemoryError(e.to_string()))?,
            v: memory.v,
            m: memory.m,
            dir: memory.dir,
            saturated: memory.saturated,
            path: None,
            level_guess: None,
            quantity: PhantomData,
        };
        inverse.set_path(&memory.path.as_ref().map(Path::from_memory).transpose()?);
        Ok(inverse)
    }

    pub fn field_limit(&self) -> f64 {
        self.v_max
    }

    /// Must be finite and > 0; on error nothing changes. The state carries
    /// over: a limit lowered below the present |v| holds v where it is while
    /// the demand pushes further (saturated), and v moves back from there
    /// when the demand turns.
    pub fn set_field_limit(&mut self, v_max: f64) -> Result<(), ParamError> {
        let v_max = check_field_limit(v_max)?;
        if v_max != self.v_max {
            self.v_max = v_max;
            self.set_path(&None);
            self.saturated = false;
        }
        Ok(())
    }

    pub fn tolerance(&self) -> f64 {
        self.tol
    }

    pub fn set_tolerance(&mut self, tol: f64) {
        let tol = clamp_tolerance(tol);
        if tol != self.tol {
            self.tol = tol;
            self.set_path(&None);
        }
    }
}

impl LevelOperator<Flux> {
    /// The committed `B/mu0`: the last demand, or where the field limit
    /// stopped it.
    pub fn flux(&self) -> f64 {
        self.m
    }

    /// The committed magnetization, `B/mu0 - H`.
    pub fn magnetization(&self) -> f64 {
        self.m - self.v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Curve, DEFAULT_FIELD_LIMIT, PAPER};

    #[test]
    fn the_kept_level_guess_is_the_kept_steps() {
        // The commit keeps the guess the move found its level with instead of
        // computing it again: it must be the one the kept step gives (what a
        // restored operator computes), after moves that integrate and reads
        // off the kept step, through reversals and minor loops.
        let ms = PAPER.ms;
        let levels: Vec<f64> = (0..3000)
            .map(|i| {
                let phase = (i % 300) as f64 / 300.0;
                let tri = 1.0 - 4.0 * (phase - 0.5).abs();
                ms * (0.9 * tri + 0.05 * (i as f64 * 0.37).sin())
            })
            .collect();
        for curve in [Curve::Ising, Curve::Langevin] {
            let model = Model::new(PAPER, curve).expect("the paper's parameters");
            let mut inv = Inverse::new(model, 1e-8, DEFAULT_FIELD_LIMIT).expect("a valid limit");
            let mut moves = 0;
            for (i, &u) in levels.iter().enumerate() {
                let mut eval = InverseEval::EMPTY;
                inv.evaluate_into(u, &mut eval).expect("a reachable level");
                if !eval.keeps_path {
                    moves += 1;
                }
                inv.commit(&eval);
                let own = inv.path.as_ref().and_then(Path::level_guess);
                assert_eq!(inv.level_guess, own, "{curve:?}, sample {i}");
            }
            assert!(moves > 300, "{curve:?}: {moves} moves integrated");
        }
    }
}

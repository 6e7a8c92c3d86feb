//! The compensator N^-1: desired magnetization u_d -> field command v.
//!
//! Paper eq. 9: `dH/dM = 1/F(H, M; delta)` integrated along the desired
//! magnetization, delta = sign(dM) (F >= 0, so H and M move together).

use super::exponential::Linear;
use super::forward::Forward;
use super::integrator::{self, Branch, EndPoint, Linearized, Path, PathError, PathOde, Settings};
use super::memory::{check_finite, check_tolerance, InverseMemory, MemoryError};
use super::params::{ParamError, ParamName};
use super::roots;
use super::susceptibility::{Direction, Model, SusceptibilityFraction};
use serde::{Deserialize, Serialize};

/// Where F vanishes (c = 0 on a reversible stretch, or deep saturation) the field
/// must jump; the slope dH/dM is capped here so the jump is a steep, finite ramp
/// that the switch or the field limit ends.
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

/// `1/F` for `F = num/den` (`den > 0`), capped the same way, in one division.
#[inline]
fn reciprocal_of_fraction(f: &SusceptibilityFraction) -> f64 {
    if f.num * MAX_INVERSE_SLOPE > f.den {
        f.den / f.num
    } else {
        MAX_INVERSE_SLOPE
    }
}

struct MagnetizationOde<'a> {
    model: &'a Model,
    dir: Direction,
}

impl PathOde for MagnetizationOde<'_> {
    #[inline]
    fn rhs(&self, m: f64, h: f64) -> f64 {
        self.rhs_on(m, h, Branch::Own)
    }
    #[inline]
    fn rhs_on(&self, m: f64, h: f64, branch: Branch) -> f64 {
        let f = self
            .model
            .fraction_on(h, m, self.dir, branch.irreversible());
        reciprocal_of_fraction(&f)
    }
    #[inline]
    fn switch(&self, m: f64, h: f64) -> f64 {
        self.model.switch(h, m, self.dir)
    }
    #[inline]
    fn end_point(&self, m: f64, h: f64, branch: Branch) -> EndPoint {
        let f = self
            .model
            .fraction_on(h, m, self.dir, branch.irreversible());
        EndPoint {
            rhs: reciprocal_of_fraction(&f),
            switch: f.switch,
            flagged: f.pole,
        }
    }
    /// `1/F` with its derivatives `-(dF/dH)/F^2` and `-(dF/dM)/F^2`; where
    /// the cap applies the slope is constant.
    #[inline]
    fn linearize(&self, m: f64, h: f64, branch: Branch) -> Option<Linearized> {
        let l = self
            .model
            .linearization_on(h, m, self.dir, branch.irreversible())?;
        let lin = if l.f * MAX_INVERSE_SLOPE > 1.0 {
            let inv = 1.0 / l.f;
            let inv2 = inv * inv;
            Linear {
                f: inv,
                dy: -l.df_dh * inv2,
                dx: -l.df_dm * inv2,
            }
        } else {
            Linear {
                f: MAX_INVERSE_SLOPE,
                dy: 0.0,
                dx: 0.0,
            }
        };
        Some(Linearized {
            lin,
            switch: l.switch,
            flagged: l.pole,
        })
    }
}

/// Inverse operator with committed state (v, M) and a field limit v_max.
///
/// `m` is the magnetization the actuator model has at `v`: equal to the last
/// u_d when it was reachable, the value at the limit when not.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Inverse {
    model: Model,
    tol: f64,
    v_max: f64,
    v: f64,
    m: f64,
    dir: Direction,
    /// At the field limit in direction `dir`.
    saturated: bool,
    path: Option<Path>,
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

impl Inverse {
    /// Demagnetized (v = 0, M = 0). `v_max` must be finite and > 0.
    pub fn new(model: Model, tol: f64, v_max: f64) -> Result<Inverse, ParamError> {
        Ok(Inverse {
            model,
            tol: super::clamp_tolerance(tol),
            v_max: check_field_limit(v_max)?,
            v: 0.0,
            m: 0.0,
            dir: Direction::Up,
            saturated: false,
            path: None,
        })
    }

    fn settings(&self) -> Settings {
        let p = &self.model.params;
        Settings {
            // A field error dv shows as F*dv in the actuator's output; F is at
            // most about the anhysteretic susceptibility at the origin.
            atol: self.tol * p.ms() / self.model.anhysteretic_susceptibility_max().max(1.0),
            step_scale: 0.5 * p.ms(),
            limit: Some(self.v_max),
        }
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
        if self.saturated && dir == self.dir {
            eval.set_kept(self.v, self.m, dir, true);
            return Ok(());
        }
        if let Some(v) = self.read_inside(dir, u_d) {
            eval.set_kept(v, u_d, dir, false);
            return Ok(());
        }
        let ode = MagnetizationOde {
            model: &self.model,
            dir,
        };
        let (path, started) = Path::resume_into(
            &mut eval.path,
            &self.path,
            &ode,
            (self.m, self.v),
            dir,
            1e-3 * self.model.params.ms(),
        );
        let adv = match integrator::advance(&ode, path, u_d, &self.settings()) {
            Ok(adv) => adv,
            // dH/dM is singular where F vanishes on an irreversible stretch
            // (c = 0 right after the switch or at the virgin start, H ~ sqrt(M)):
            // solve through the forward model, which is regular there. (The
            // work of the failed attempt is not counted.)
            Err(PathError::StepUnderflow { .. } | PathError::TooManySteps { .. }) => {
                *eval = self.evaluate_through_forward(u_d, dir)?;
                return Ok(());
            }
            Err(e) => return Err(e),
        };
        let (m, saturated) = match adv.limited_at {
            Some(m_limit) => (m_limit, true),
            None => (u_d, false),
        };
        eval.v = adv.y;
        eval.m = m;
        eval.dir = dir;
        eval.saturated = saturated;
        eval.pole = adv.flagged;
        eval.evaluations = adv.evaluations.saturating_add(started);
        eval.keeps_path = false;
        Ok(())
    }

    /// The inverse as a root of the forward model: the field v in the direction
    /// of motion with `N(v) = u_d` from the committed state, by regula falsi
    /// (Illinois) on a bracket that ends at the field limit.
    fn evaluate_through_forward(&self, u_d: f64, dir: Direction) -> Result<InverseEval, PathError> {
        let mut fwd = Forward::new(self.model, self.tol);
        fwd.set_state(self.v, self.m);
        let s = dir.sign();
        let work = std::cell::Cell::new(0u32);
        let miss = |v: f64| {
            fwd.evaluate(v).map(|e| {
                work.set(work.get().saturating_add(e.evaluations));
                s * (e.m - u_d)
            })
        };
        let fb = miss(s * self.v_max)?;
        let done = |v: f64, m: f64, saturated| InverseEval {
            v,
            m,
            dir,
            saturated,
            pole: false,
            evaluations: work.get(),
            path: None,
            keeps_path: false,
        };
        if fb < 0.0 || s * self.v >= self.v_max {
            return Ok(done(s * self.v_max, u_d + s * fb, true));
        }
        let tol = 0.1 * self.tol * self.model.params.ms();
        let v = roots::illinois(
            miss,
            (self.v, s * (self.m - u_d)),
            (s * self.v_max, fb),
            |_, miss_at, a, b| miss_at.abs() <= tol || a == b,
            200,
        )?;
        Ok(done(v, u_d, false))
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
            self.path = eval.path;
        }
    }

    /// The common sample of a fine sampling: a move to `u_d` that ends
    /// inside the kept step, read off it (see [`Path::read_inside`]); the
    /// step ends at the field limit if it reached it, so `u_d` is reachable.
    /// Not from a saturated state, which the path does not describe.
    #[inline]
    fn read_inside(&self, dir: Direction, u_d: f64) -> Option<f64> {
        if self.saturated {
            return None;
        }
        self.path.as_ref()?.read_inside(dir, u_d)
    }

    /// Evaluate and commit in one go; returns v.
    pub fn step(&mut self, u_d: f64) -> Result<f64, PathError> {
        // As `Forward::step`: the common sample without a slot.
        if let Some(dir) = Direction::between(self.m, u_d) {
            if let Some(v) = self.read_inside(dir, u_d) {
                self.v = v;
                self.m = u_d;
                self.dir = dir;
                return Ok(v);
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
        reciprocal_slope(self.model.susceptibility(v, m, dir).value)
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
            self.path = None;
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
    pub fn from_memory(memory: &InverseMemory) -> Result<Inverse, MemoryError> {
        check_finite(&[memory.v, memory.m], "the compensator's state")?;
        Ok(Inverse {
            model: memory.model,
            tol: check_tolerance(memory.tolerance)?,
            v_max: check_field_limit(memory.v_max).map_err(|e| MemoryError(e.to_string()))?,
            v: memory.v,
            m: memory.m,
            dir: memory.dir,
            saturated: memory.saturated,
            path: memory.path.as_ref().map(Path::from_memory).transpose()?,
        })
    }

    pub fn field_limit(&self) -> f64 {
        self.v_max
    }

    /// Must be finite and > 0; on error nothing changes.
    pub fn set_field_limit(&mut self, v_max: f64) -> Result<(), ParamError> {
        let v_max = check_field_limit(v_max)?;
        if v_max != self.v_max {
            self.v_max = v_max;
            self.path = None;
            self.saturated = false;
        }
        Ok(())
    }

    pub fn tolerance(&self) -> f64 {
        self.tol
    }

    pub fn set_tolerance(&mut self, tol: f64) {
        let tol = super::clamp_tolerance(tol);
        if tol != self.tol {
            self.tol = tol;
            self.path = None;
        }
    }
}

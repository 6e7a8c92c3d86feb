//! The actuator model N: applied field H -> magnetization M.

use super::integrator::{self, Path, PathError, PathOde, Settings};
use super::susceptibility::{Direction, Model};
use serde::{Deserialize, Serialize};
use std::cell::Cell;

/// `dM/dH = F(H, M; delta)` along a monotone field path, switching on
/// `delta*(Man - M)`. Records whether the pole rule was used.
pub(crate) struct FieldOde<'a> {
    pub model: &'a Model,
    pub dir: Direction,
    pub pole: Cell<bool>,
}

impl PathOde for FieldOde<'_> {
    #[inline]
    fn rhs(&self, h: f64, m: f64) -> f64 {
        let f = self.model.susceptibility(h, m, self.dir);
        if f.pole {
            self.pole.set(true);
        }
        f.value
    }
    #[inline]
    fn switch(&self, h: f64, m: f64) -> f64 {
        self.dir.sign() * self.model.offset(h, m)
    }
    #[inline]
    fn rhs_and_switch(&self, h: f64, m: f64) -> (f64, f64) {
        let (f, offset) = self.model.susceptibility_and_offset(h, m, self.dir);
        if f.pole {
            self.pole.set(true);
        }
        (f.value, self.dir.sign() * offset)
    }
}

/// Forward operator with committed state (H, M, last direction).
///
/// Besides the state it keeps the integrator's last step (the path cache), so a
/// monotone sequence of fields reuses one adaptive step sequence whatever the
/// sampling; the cache is dropped on reversal or parameter change.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Forward {
    model: Model,
    tol: f64,
    h: f64,
    m: f64,
    dir: Direction,
    path: Option<Path>,
}

/// Result of [`Forward::evaluate`]: the state the operator would have after moving to `h`.
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardEval {
    pub h: f64,
    pub m: f64,
    /// Direction of the move (the previous one if `h` did not change).
    pub dir: Direction,
    /// The pole rule was applied somewhere on the way.
    pub pole: bool,
    path: Option<Path>,
}

impl Forward {
    /// Demagnetized: H = 0, M = 0.
    pub fn new(model: Model, tol: f64) -> Forward {
        Forward {
            model,
            tol: super::clamp_tolerance(tol),
            h: 0.0,
            m: 0.0,
            dir: Direction::Up,
            path: None,
        }
    }

    fn settings(&self) -> Settings {
        let p = &self.model.params;
        Settings {
            atol: self.tol * p.ms(),
            // Steps longer than the anhysteretic width gain nothing.
            max_step: 2.0 * p.a(),
            limit: None,
        }
    }

    /// M after moving monotonically from the committed H to `h`; state unchanged.
    pub fn evaluate(&self, h: f64) -> Result<ForwardEval, PathError> {
        if !h.is_finite() {
            return Err(PathError::NonFinite(h));
        }
        let Some(dir) = Direction::between(self.h, h) else {
            return Ok(ForwardEval {
                h,
                m: self.m,
                dir: self.dir,
                pole: false,
                path: self.path,
            });
        };
        let ode = FieldOde {
            model: &self.model,
            dir,
            pole: Cell::new(false),
        };
        let path = match self.path {
            Some(p) if p.dir == dir => p,
            _ => Path::start(&ode, self.h, self.m, dir, 1e-3 * self.model.params.a()),
        };
        let adv = integrator::advance(&ode, &path, h, &self.settings())?;
        Ok(ForwardEval {
            h,
            m: adv.y,
            dir,
            pole: ode.pole.get(),
            path: Some(adv.path),
        })
    }

    /// Makes an evaluation the committed state.
    pub fn commit(&mut self, eval: ForwardEval) {
        self.h = eval.h;
        self.m = eval.m;
        self.dir = eval.dir;
        self.path = eval.path;
    }

    /// Evaluate and commit in one go.
    pub fn step(&mut self, h: f64) -> Result<f64, PathError> {
        let e = self.evaluate(h)?;
        let m = e.m;
        self.commit(e);
        Ok(m)
    }

    pub fn h(&self) -> f64 {
        self.h
    }
    pub fn m(&self) -> f64 {
        self.m
    }
    pub fn direction(&self) -> Direction {
        self.dir
    }

    /// dM/dH at the committed state in the last direction of motion.
    pub fn slope(&self) -> f64 {
        self.model.susceptibility(self.h, self.m, self.dir).value
    }

    /// dM/dH at the end of an evaluation, in its direction.
    pub fn slope_at(&self, eval: &ForwardEval) -> f64 {
        self.model.susceptibility(eval.h, eval.m, eval.dir).value
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// New parameters; the state (H, M) carries over.
    pub fn set_model(&mut self, model: Model) {
        if model != self.model {
            self.model = model;
            self.path = None;
        }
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

    /// Sets the state directly (e.g. a non-demagnetized start); drops the cache.
    pub fn set_state(&mut self, h: f64, m: f64) {
        self.h = h;
        self.m = m;
        self.path = None;
    }
}

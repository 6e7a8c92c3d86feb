//! The system a path integrator integrates: `dy/dx = f(x, y)` with a
//! switching function, and what it may offer besides `f` (its partial
//! derivatives, its Taylor series step).

use crate::polynomial::SERIES_TERMS;

/// The branch of a right-hand side with a switch that an evaluation takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// The point's own (by the sign of the switch there): the solution's.
    Own,
    /// The branch of the side `switch > 0` (`true`) or the other, continued
    /// past the switch: smooth across it, so a step on it has no kink inside
    /// and locates the switch on its interpolant (see [`advance`](super::advance)).
    Side(bool),
}

impl Branch {
    /// As the model takes it: `Some(above)` for a side, `None` for the
    /// point's own.
    #[inline]
    pub fn irreversible(self) -> Option<bool> {
        match self {
            Branch::Own => None,
            Branch::Side(above) => Some(above),
        }
    }
}

/// The system being integrated.
pub trait PathOde {
    /// `dy/dx` (on the point's own branch).
    fn rhs(&self, x: f64, y: f64) -> f64;
    /// `dy/dx` on `branch`; a system without a switch has one branch.
    #[inline]
    fn rhs_on(&self, x: f64, y: f64, _branch: Branch) -> f64 {
        self.rhs(x, y)
    }
    /// The switching function; the branch of `rhs` changes with its sign.
    fn switch(&self, x: f64, y: f64) -> f64;
    /// The last stage of a step, at its end point: `rhs_on` `branch`, the
    /// point's `switch`, and whether the point is flagged (reported to the
    /// caller when the step is accepted). Together because they share work.
    #[inline]
    fn end_point(&self, x: f64, y: f64, branch: Branch) -> EndPoint {
        EndPoint {
            rhs: self.rhs_on(x, y, branch),
            switch: self.switch(x, y),
            flagged: false,
        }
    }
    /// `f` on `branch` with its partial derivatives, the point's switch and
    /// its flag, where the system has them: it is then stepped by the
    /// exponential scheme ([`super::exponential`]), else by the
    /// Dormand-Prince pair. A system answers for every point or for none.
    #[inline]
    fn linearize(&self, _x: f64, _y: f64, _branch: Branch) -> Option<Linearized> {
        None
    }
    /// The step from `(x, y)` on the branch of the side `above` by the
    /// solution's Taylor series, within `atol` and at most `max_len` long,
    /// where the system has one there: it is then taken instead of the
    /// exponential scheme's (see [`SeriesStep`]). `start`: what the step
    /// before tells ([`StepStart`]): whether it was a series step too (else
    /// the exponential scheme has the stretch, and may keep it where the
    /// choice is its to make, as at a switch), and the relaxation rate.
    #[inline]
    fn series_step(
        &self,
        _x: f64,
        _y: f64,
        _above: bool,
        _atol: f64,
        _max_len: f64,
        _start: StepStart,
    ) -> Option<SeriesStep> {
        None
    }
}

/// What the integrator knows at a series step's start from the step before.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepStart {
    /// The step before was a series step.
    pub after_series: bool,
    /// `|df/dy|` at the start, where the step before's linearization gives it.
    pub rate: Option<f64>,
}

/// What [`PathOde::series_step`] returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesStep {
    /// `y(x + s) = sum y[n] s^n`.
    pub y: [f64; SERIES_TERMS],
    /// The step's length (magnitude), `> 0`: its end is within the tolerance.
    pub len: f64,
    /// Where the branch can end inside the step, the series of a positive
    /// multiple of the switching function in the distance `d >= 0` moved
    /// (`None`: it cannot, as on the irreversible branch, which moves away
    /// from the switch).
    pub watch: Option<[f64; SERIES_TERMS]>,
}

/// What [`PathOde::linearize`] returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearized {
    pub lin: Linear,
    pub switch: f64,
    pub flagged: bool,
}

/// What [`PathOde::end_point`] returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndPoint {
    pub rhs: f64,
    pub switch: f64,
    pub flagged: bool,
}

/// `f` and its partial derivatives at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear {
    pub f: f64,
    /// `df/dy`.
    pub dy: f64,
    /// `df/dx`.
    pub dx: f64,
}

impl Linear {
    /// `d^2y/dx^2` along the solution: `df/dx + df/dy f`.
    pub fn curvature(&self) -> f64 {
        self.dx + self.dy * self.f
    }
}

//! The integration state along one monotone stretch of a path: the last
//! accepted step (its dense output) and what the next one starts from.

use super::segment::{read_series, Segment};
use super::system::PathOde;
use crate::direction::Direction;
use crate::polynomial::SERIES_TERMS;

/// Evaluations of `f` that [`Path::start`] makes (its right-hand side and its
/// switching function).
pub(super) const EVALUATIONS_TO_START: u32 = 2;

/// Integration state along one monotone stretch of a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Path {
    /// The last accepted step; the next one starts at its end.
    pub seg: Segment,
    pub dir: Direction,
    /// Size of the next step to try (magnitude).
    pub step: f64,
    /// The side of the switching function the integration is on (`g > 0`).
    pub above: bool,
    /// The last step was the Taylor series' ([`PathOde::series_step`]): its
    /// polynomial in `theta`, `y = sum b[n] theta^n`, is the dense output
    /// (`seg` then holds its interval and ends). Kept here, not in the
    /// segment, which the exponential scheme's trials move about.
    pub(super) series: Option<[f64; SERIES_TERMS]>,
}

impl Path {
    /// `y(x)` read off the kept step when a move in `dir` to `x` ends inside
    /// it and its interpolant is complete: what [`advance`](super::advance) returns then,
    /// with no evaluation and nothing changed (the common sample of a fine
    /// sampling). `None` when the move needs [`advance`](super::advance).
    #[inline]
    pub fn read_inside(&self, dir: Direction, x: f64) -> Option<f64> {
        if self.dir != dir || dir.sign() * (x - self.seg.x1) > 0.0 {
            return None;
        }
        match &self.series {
            Some(b) => Some(read_series(&self.seg, b, x)),
            None => self.seg.read(x),
        }
    }

    /// `*slot = Some(*self)`, returning it, without moving a series' 13
    /// coefficients where there are none: a path is copied on every move
    /// that integrates (and on its commit), and a path of the other schemes
    /// never has them.
    #[inline]
    pub fn copy_into<'a>(&self, slot: &'a mut Option<Path>) -> &'a mut Path {
        let p = slot.insert(Path {
            series: None,
            ..*self
        });
        if self.series.is_some() {
            p.series = self.series;
        }
        p
    }

    /// `*to = *from` by [`Path::copy_into`]: how an operator commits the path
    /// of an evaluation.
    #[inline]
    pub fn copy_option(to: &mut Option<Path>, from: &Option<Path>) {
        match from {
            Some(p) => {
                p.copy_into(to);
            }
            None => *to = None,
        }
    }

    /// Puts into `slot` the path a move from `(x, y)` in `dir` continues:
    /// the `kept` one if it runs that way, else a new stretch (see
    /// [`Path::start`]); returns it with the evaluations that made it.
    pub fn resume_into<'a, O: PathOde>(
        slot: &'a mut Option<Path>,
        kept: &Option<Path>,
        ode: &O,
        (x, y): (f64, f64),
        dir: Direction,
        step0: f64,
    ) -> (&'a mut Path, u32) {
        match kept {
            Some(p) if p.dir == dir => (p.copy_into(slot), 0),
            _ => (
                slot.insert(Path::start(ode, x, y, dir, step0)),
                EVALUATIONS_TO_START,
            ),
        }
    }

    /// Starts a stretch at `(x, y)`. `step0` is the first trial step: a scale of
    /// the problem, not of the sampling, so that results do not depend on it.
    pub fn start<O: PathOde>(ode: &O, x: f64, y: f64, dir: Direction, step0: f64) -> Path {
        Path {
            seg: Segment::point(x, y, ode.rhs(x, y)),
            dir,
            step: step0,
            above: ode.switch(x, y) > 0.0,
            series: None,
        }
    }
}

//! A move along the path: to a value of `x`, or to the step that covers a
//! level, one step at a time by the scheme the system's point allows.

use super::exponential::Started;
use super::path::Path;
use super::segment::read_series;
use super::step_control::{accept_trial, PathError, Settings, StepBounds, Work, MAX_STEPS};
use super::switch::take_trial;
use super::system::PathOde;
use super::taylor::series_step;

/// Where a move goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// To this value of `x`.
    At(f64),
    /// To the first step whose end reaches `level` in `y` or `limit` (a
    /// magnitude, in the direction of motion) in `x`, with its interpolant
    /// complete: the move to the level ends on it
    /// ([`advance_to_level`](super::advance_to_level)). The [`Advance`] holds
    /// that step's end.
    Covering { level: f64, limit: f64 },
}

/// Where a move ended (the path to continue from is the one [`advance`]
/// moved).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advance {
    /// `x` at the end: the target's, the level's or the limit.
    pub x: f64,
    /// `y` there (the level itself where it was reached).
    pub y: f64,
    /// A move to a level stopped at the limit short of it.
    pub limited: bool,
    /// An accepted step ended at a point the system flagged.
    pub flagged: bool,
    /// The work of the move: evaluations of `f` and of the switching
    /// function (each costs about one evaluation of the model's curve).
    pub evaluations: u32,
}

impl Target {
    /// A target's values must be finite.
    #[inline(always)]
    fn check(self) -> Result<(), PathError> {
        match self {
            Target::At(x) if !x.is_finite() => Err(PathError::NonFinite(x)),
            Target::Covering { level, limit } if !(level.is_finite() && limit.is_finite()) => {
                Err(PathError::NonFinite(if level.is_finite() {
                    limit
                } else {
                    level
                }))
            }
            _ => Ok(()),
        }
    }
}

/// Integrates from the end of `p.seg` until `target` is covered, returning
/// `y(target)` from the dense output; `p` becomes the state to continue from
/// (in place: the path is the largest part of an operator's state, and
/// moving it through return values costs more than a step's bookkeeping).
/// After an error `p` is wherever the integration stopped: callers move a
/// copy and keep their committed path.
///
/// Each step is the system's series step where it has one
/// ([`taylor`](super::taylor)), else trials of the exponential scheme or the
/// pair until one is accepted ([`step_control`](super::step_control)), cut
/// where it crosses the switch ([`switch`](super::switch)).
pub fn advance<O: PathOde>(
    ode: &O,
    p: &mut Path,
    target: Target,
    set: &Settings,
) -> Result<Advance, PathError> {
    target.check()?;
    let mut work = Work {
        evaluations: 0,
        flagged: false,
        idle_flips: 0,
    };
    let mut steps = 0usize;
    loop {
        if let Some((x, y)) = reached(ode, p, target, &mut work.evaluations) {
            return Ok(Advance {
                x,
                y,
                limited: false,
                flagged: work.flagged,
                evaluations: work.evaluations,
            });
        }
        steps += 1;
        if steps > MAX_STEPS {
            return Err(PathError::TooManySteps { at: p.seg.x1 });
        }
        let bounds = StepBounds::at(p.seg.x1, p.dir.sign(), set);
        // After an exponential step (or at a stretch's start) its
        // linearization is at hand or needed anyway: its rate tells the
        // series whether its stable step is too short before it expands (on
        // a stiff stretch, every step). After a series step the series goes
        // on without it. A function of the path's state either way.
        let started = p
            .series
            .is_none()
            .then(|| Started::at_end_of(ode, p, p.seg.f1, &mut work.evaluations));
        if series_step(ode, p, set, bounds, started.as_ref(), &mut work) {
            continue;
        }
        let mut started =
            started.unwrap_or_else(|| Started::at_end_of(ode, p, p.seg.f1, &mut work.evaluations));
        let accepted = accept_trial(ode, p, set, bounds, &mut started, &mut work)?;
        take_trial(ode, p, set, bounds, &started, accepted, &mut work);
    }
}

/// The end of a move whose target the kept step covers: `(x, y)` read off
/// its dense output (its midpoint correction computed where it is not
/// yet), or for a move to a level, the step's end.
#[inline(always)]
fn reached<O: PathOde>(
    ode: &O,
    p: &mut Path,
    target: Target,
    evaluations: &mut u32,
) -> Option<(f64, f64)> {
    let s = p.dir.sign();
    match (target, &p.series) {
        (Target::At(x), None) => {
            (s * (x - p.seg.x1) <= 0.0).then(|| (x, p.seg.value(ode, x, evaluations)))
        }
        (Target::At(x), Some(b)) => {
            (s * (x - p.seg.x1) <= 0.0).then(|| (x, read_series(&p.seg, b, x)))
        }
        (Target::Covering { level, limit }, None) => {
            p.seg.covers_level(s, level, limit).then(|| {
                p.seg.correction(ode, evaluations);
                (p.seg.x1, p.seg.y1())
            })
        }
        (Target::Covering { level, limit }, Some(_)) => p
            .seg
            .covers_level(s, level, limit)
            .then(|| (p.seg.x1, p.seg.y1())),
    }
}

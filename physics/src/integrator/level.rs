//! The compensator's search for a level: the move to the first point where
//! `y` reaches a level (within a limit of `x`), ended on the step that covers
//! it and found on that step's dense output from the step's [`LevelGuess`],
//! and the reads of later levels off the same step.

use super::moves::{advance, Advance, Target};
use super::path::Path;
use super::segment::{curvature_bound, Segment};
use super::step_control::{PathError, Settings};
use super::system::PathOde;
use crate::direction::Direction;
use crate::polynomial::{self, SERIES_TERMS};

/// A move to the `x` at which `y` reaches `level`, or to `limit` (a
/// magnitude, in the direction of motion) if `y` has not reached it there:
/// on the first step whose end reaches either ([`Target::Covering`]), and
/// there the first crossing where the dense output is monotone (it is, to
/// the tolerance; where it is not, a crossing of the level). Found on that
/// step's dense output, to within `within` of the level (far below the
/// tolerance), by the same arithmetic however the move was sampled: with the
/// step's [`LevelGuess`], which is put into `guess` for the reads that
/// follow on the same step ([`Path::read_level_inside`]).
pub fn advance_to_level<O: PathOde>(
    ode: &O,
    p: &mut Path,
    (level, limit, within): (f64, f64, f64),
    set: &Settings,
    guess: &mut Option<LevelGuess>,
) -> Result<Advance, PathError> {
    let mut adv = advance(ode, p, Target::Covering { level, limit }, set)?;
    let s = p.dir.sign();
    let (x, y, limited) = match &p.series {
        Some(b) => {
            let guess = guess.insert(LevelGuess::of_series(&p.seg, b));
            meet_level(&guess.dense(&p.seg, b), guess, s, level, limit, within)
        }
        None => {
            // Computed by the move (no evaluation here).
            let q = p.seg.correction(ode, &mut adv.evaluations);
            let guess = guess.insert(LevelGuess::of(&p.seg, q));
            p.seg.meet_level(q, guess, s, level, limit, within)
        }
    };
    Ok(Advance {
        x,
        y,
        limited,
        ..adv
    })
}

/// What the search for a level on a step starts from, a function of the
/// step alone (a caller that reads many levels off one step computes it
/// once): the first guess is the cubic in `y` through the step's ends with
/// the reciprocals of the interpolant's slopes there, each clamped to [0, 3]
/// in units of the chord's (which keeps it monotone), and Taylor's bound
/// needs the curvature's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelGuess {
    /// `1/(y1 - y0)`.
    inverse_rise: f64,
    /// The guess `theta = w (g1 + w (g2 + ...))` in the level's fraction
    /// `w = (y - y0)/(y1 - y0)` of the rise: the inverse Hermite polynomial
    /// (cubic on a segment, `g4 = g5 = 0`; quintic on a series step) in
    /// powers of `w`, so that a read evaluates it by Horner's rule.
    poly: [f64; 5],
    /// Half of the dense output's curvature bound.
    half_curvature: f64,
    /// A series step's derivative coefficients ([`SeriesDense`]; zeros on a
    /// segment): the slope of every Newton step of a read.
    slope: [f64; SERIES_TERMS],
}

impl LevelGuess {
    /// The guess for `seg` with the interpolant's last coefficient `q`.
    pub fn of(seg: &Segment, q: f64) -> LevelGuess {
        LevelGuess::of_dense(&Hermite { seg, q }, [0.0; SERIES_TERMS])
    }

    /// The guess for a series step's polynomial `b` over `seg`.
    pub(super) fn of_series(seg: &Segment, b: &[f64; SERIES_TERMS]) -> LevelGuess {
        let slope = polynomial::derivative(b);
        LevelGuess::of_dense(&SeriesDense { seg, b, d: &slope }, slope)
    }

    /// The dense output of the series step `b` over `seg` this guess is of.
    pub(super) fn dense<'a>(
        &'a self,
        seg: &'a Segment,
        b: &'a [f64; SERIES_TERMS],
    ) -> SeriesDense<'a> {
        SeriesDense {
            seg,
            b,
            d: &self.slope,
        }
    }

    fn of_dense<D: Dense>(d: &D, slope: [f64; SERIES_TERMS]) -> LevelGuess {
        let r2 = d.seg().r[1];
        let (d0, d1) = d.end_slopes();
        let (m0, m1) = (r2 / d0, r2 / d1);
        let clamped = |m: f64| m.clamp(0.0, 3.0);
        // theta'' = -Y'' theta'^3 with Y = (y - y0)/(y1 - y0) in theta.
        let inverse_curvature = |m: f64, dd: f64| {
            if D::LONG && clamped(m) == m {
                -dd / r2 * m * m * m
            } else {
                0.0
            }
        };
        let (dd0, dd1) = if D::LONG {
            d.end_curvatures()
        } else {
            (0.0, 0.0)
        };
        // The curvatures first: 0 where a slope is clamped.
        let (k0, k1) = (inverse_curvature(m0, dd0), inverse_curvature(m1, dd1));
        let (m0, m1) = (clamped(m0), clamped(m1));
        // The Hermite bases in powers of w (v = 1 - w): the cubic's
        // w v^2 m0 + w^2 (3 - 2w - v m1), the quintic's w^3 (10 - 15w + 6w^2)
        // + m0 (w - w^3 (6 - 8w + 3w^2)) + m1 w^3 (-4 + 7w - 3w^2)
        // + k0 w^2 v^3/2 + k1 w^3 v^2/2.
        let poly = if D::LONG {
            [
                m0,
                0.5 * k0,
                10.0 - 6.0 * m0 - 4.0 * m1 - 1.5 * k0 + 0.5 * k1,
                -15.0 + 8.0 * m0 + 7.0 * m1 + 1.5 * k0 - k1,
                6.0 - 3.0 * m0 - 3.0 * m1 - 0.5 * k0 + 0.5 * k1,
            ]
        } else {
            [m0, 3.0 - m1 - 2.0 * m0, m0 + m1 - 2.0, 0.0, 0.0]
        };
        LevelGuess {
            inverse_rise: 1.0 / r2,
            poly,
            half_curvature: 0.5 * d.curvature_bound(),
            slope,
        }
    }
}

/// The dense output of a kept step, in `theta` over `[0, 1]`, as the level
/// search reads it: the segment's own or a series'. `seg` gives the step's
/// interval and its ends (`r1 = y0`, `r1 + r2 = y1`).
pub(super) trait Dense {
    /// A series step: long, so its guess is the inverse quintic Hermite
    /// (the cubic's error grows as the step's fourth power), and where the
    /// first Newton step from it is not accepted a second is taken and the
    /// search goes on from the first (else from the chord).
    const LONG: bool;
    fn seg(&self) -> &Segment;
    fn at(&self, t: f64) -> f64;
    fn at_with_slope(&self, t: f64) -> (f64, f64);
    /// The slopes in `theta` at 0 and 1.
    fn end_slopes(&self) -> (f64, f64);
    /// A bound on `|y''|` in `theta` over `[0, 1]`.
    fn curvature_bound(&self) -> f64;
    /// `y''` in `theta` at 0 and 1 (read only where [`Dense::LONG`]).
    fn end_curvatures(&self) -> (f64, f64);
}

/// A segment's own dense output with its last coefficient `q`.
pub(super) struct Hermite<'a> {
    seg: &'a Segment,
    q: f64,
}

impl Dense for Hermite<'_> {
    const LONG: bool = false;
    #[inline(always)]
    fn seg(&self) -> &Segment {
        self.seg
    }
    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        self.seg.at_theta(t, self.q)
    }
    #[inline(always)]
    fn at_with_slope(&self, t: f64) -> (f64, f64) {
        self.seg.at_theta_with_slope(t, self.q)
    }
    #[inline]
    fn end_slopes(&self) -> (f64, f64) {
        // See `at_theta_with_slope`.
        let [_, r2, r3, r4, _] = self.seg.r;
        (r2 + r3, r2 - r3 - r4)
    }
    #[inline]
    fn curvature_bound(&self) -> f64 {
        curvature_bound(&self.seg.r, self.q)
    }
    fn end_curvatures(&self) -> (f64, f64) {
        (0.0, 0.0)
    }
}

/// A series step's polynomial `sum b[n] theta^n` over its segment's ends,
/// with its derivative's coefficients `d` ([`polynomial::derivative`]), which
/// the step's [`LevelGuess`] keeps.
pub(super) struct SeriesDense<'a> {
    seg: &'a Segment,
    b: &'a [f64; SERIES_TERMS],
    d: &'a [f64; SERIES_TERMS],
}

impl Dense for SeriesDense<'_> {
    const LONG: bool = true;
    #[inline(always)]
    fn seg(&self) -> &Segment {
        self.seg
    }
    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        polynomial::eval(self.b, t)
    }
    #[inline(always)]
    fn at_with_slope(&self, t: f64) -> (f64, f64) {
        (polynomial::eval(self.b, t), polynomial::eval(self.d, t))
    }
    #[inline]
    fn end_slopes(&self) -> (f64, f64) {
        (self.b[1], self.d.iter().sum())
    }
    #[inline]
    fn curvature_bound(&self) -> f64 {
        polynomial::curvature_bound(self.b)
    }
    #[inline]
    fn end_curvatures(&self) -> (f64, f64) {
        let at_one = self
            .b
            .iter()
            .enumerate()
            .skip(2)
            .map(|(n, bn)| (n * (n - 1)) as f64 * bn)
            .sum();
        (2.0 * self.b[2], at_one)
    }
}

/// Where a move in direction `s` to the first point where `y` reaches
/// `level` within `|x| <= limit` ends on a step that covers it
/// ([`Segment::covers_level`]), on its dense output `d` with the step's
/// [`LevelGuess`]: `(x, y, limited)`, `y` within `within` of `level` where it
/// is reached. A function of the step and the level alone.
///
/// One Newton step from the guess is taken when Taylor's bound,
/// `max|y''|/2 * step^2`, puts it within `within` (nearly always on the
/// segments: the guess is good to the square of the step's curvature); else
/// Newton's method safeguarded by bisection goes on.
#[inline(always)]
pub(super) fn meet_level<D: Dense>(
    d: &D,
    guess: &LevelGuess,
    s: f64,
    level: f64,
    limit: f64,
    within: f64,
) -> (f64, f64, bool) {
    let seg = d.seg();
    let span = seg.x1 - seg.x0;
    let [r1, r2, ..] = seg.r;
    if s * seg.x1 > limit && span != 0.0 {
        let t_end = (s * limit - seg.x0) / span;
        let y_end = d.at(t_end);
        if s * (y_end - level) < 0.0 {
            return (s * limit, y_end, true);
        }
        let x = if s * (r1 - level) >= 0.0 {
            seg.x0
        } else {
            level_in(d, s, level, within, (t_end, y_end), None)
        };
        // The level at or before the limit; rounding may put x a last
        // bit beyond it.
        return (s * (s * x).min(limit), level, false);
    }
    if s * (r1 + r2 - level) < 0.0 {
        return (seg.x1, r1 + r2, true);
    }
    if s * (r1 - level) >= 0.0 || span == 0.0 {
        return (seg.x0, level, false);
    }
    let w = (level - r1) * guess.inverse_rise;
    let [g1, g2, g3, g4, g5] = guess.poly;
    let t = if D::LONG {
        w * (g1 + w * (g2 + w * (g3 + w * (g4 + w * g5))))
    } else {
        w * (g1 + w * (g2 + w * g3))
    };
    let (y, dy) = d.at_with_slope(t);
    let newton = t - (y - level) / dy;
    let step = newton - t;
    let inside = newton > 0.0 && newton < 1.0;
    if inside && guess.half_curvature * step * step <= within {
        return (seg.x0 + newton * span, level, false);
    }
    if D::LONG && inside {
        // A second Newton step, under the same bound.
        let (y, dy) = d.at_with_slope(newton);
        let second = newton - (y - level) / dy;
        let step = second - newton;
        if second > 0.0 && second < 1.0 && guess.half_curvature * step * step <= within {
            return (seg.x0 + second * span, level, false);
        }
    }
    let start = (D::LONG && inside).then_some(newton);
    (
        level_in(d, s, level, within, (1.0, r1 + r2), start),
        level,
        false,
    )
}

/// The `x` where `y` reaches `level` inside `theta` in `(0, t_end]` of the
/// dense output `d`, `y_end` being `y` at `t_end` (`y` below the level at 0,
/// not below it at `t_end`, in direction `s`): Newton's method safeguarded by
/// bisection, from `start` or else the chord.
#[cold]
fn level_in<D: Dense>(
    d: &D,
    s: f64,
    level: f64,
    within: f64,
    (t_end, y_end): (f64, f64),
    start: Option<f64>,
) -> f64 {
    let seg = d.seg();
    let span = seg.x1 - seg.x0;
    let g0 = s * (seg.r[0] - level);
    let g_end = s * (y_end - level);
    let curvature = d.curvature_bound();
    let (mut lo, mut hi) = (0.0, t_end);
    let mut t = start.unwrap_or(t_end * g0 / (g0 - g_end));
    for _ in 0..LEVEL_ITERATIONS {
        let (y, dy) = d.at_with_slope(t);
        let g = s * (y - level);
        if g.abs() <= within {
            break;
        }
        if g < 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let newton = t - (y - level) / dy;
        let next = if newton > lo && newton < hi {
            let step = newton - t;
            if 0.5 * curvature * step * step <= within {
                t = newton;
                break;
            }
            newton
        } else {
            0.5 * (lo + hi)
        };
        if next == t {
            break;
        }
        t = next;
    }
    seg.x0 + t * span
}

/// Bound on the iterations that find a level on a step: bisection alone
/// narrows `[0, 1]` to below the resolution of `theta` in this many.
const LEVEL_ITERATIONS: usize = 64;

impl Segment {
    /// Where such a move ([`Segment::covers_level`]) ends on this step,
    /// with the interpolant's last coefficient `q` and the step's
    /// [`LevelGuess`]: see [`meet_level`].
    #[inline(always)]
    pub(super) fn meet_level(
        &self,
        q: f64,
        guess: &LevelGuess,
        s: f64,
        level: f64,
        limit: f64,
        within: f64,
    ) -> (f64, f64, bool) {
        meet_level(&Hermite { seg: self, q }, guess, s, level, limit, within)
    }
}

impl Path {
    /// As [`Path::read_inside`] for a move to a level ([`advance_to_level`]):
    /// `(x, y, limited)`. `guess` is this path's [`Path::level_guess`], which
    /// a caller reading many levels off one step keeps. Always inline: it
    /// is the common sample of every level operator, and with more than one
    /// of them in a crate (the compensator and the flux-driven actuator) the
    /// compiler would otherwise keep it out of line for all.
    #[inline(always)]
    pub fn read_level_inside(
        &self,
        dir: Direction,
        level: f64,
        limit: f64,
        within: f64,
        guess: &LevelGuess,
    ) -> Option<(f64, f64, bool)> {
        let s = dir.sign();
        if self.dir != dir || !self.seg.covers_level(s, level, limit) {
            return None;
        }
        if let Some(b) = &self.series {
            let d = guess.dense(&self.seg, b);
            return Some(meet_level(&d, guess, s, level, limit, within));
        }
        let q = self.seg.q?;
        Some(self.seg.meet_level(q, guess, s, level, limit, within))
    }

    /// The [`LevelGuess`] of the kept step, once its interpolant is complete.
    pub fn level_guess(&self) -> Option<LevelGuess> {
        if let Some(b) = &self.series {
            return Some(LevelGuess::of_series(&self.seg, b));
        }
        Some(LevelGuess::of(&self.seg, self.seg.q?))
    }
}

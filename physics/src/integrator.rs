//! Adaptive path integrator for one scalar ODE `dy/dx = f(x, y)` along a
//! monotone path in `x`.
//!
//! Three schemes, by what the system offers. Where it has the solution's
//! Taylor series ([`PathOde::series_step`]: the Ising and Langevin curves,
//! away from deep saturation and the pole; [`crate::series`]), a step of that
//! series, its length set by its last terms (no trial, no rejection) and its
//! polynomial the dense output: steps ~5x longer than the next scheme's at the same
//! tolerance. Else ([`PathOde::linearize`]) where `f`
//! has its partial derivatives, the exponential Rosenbrock step exprb54s4
//! ([`crate::exponential`]) with its quintic Hermite interpolant, which
//! integrates the linear part (the pinning's fast relaxation) exactly and so
//! takes steps ~3x longer, its interpolant judged against the scheme's own
//! midpoint output; else the Dormand-Prince 5(4) pair with Shampine's dense
//! output, corrected at the midpoint (one more evaluation: see [`Segment`]).
//! Every scheme's error control covers the inside of a step as well as its
//! end (the series' truncation error grows along the step to its end, where
//! its last terms bound it): results are read anywhere inside steps, so an
//! interpolant worse than the end point would be the error the user sees. It integrates *ahead*: the
//! last accepted step is kept as a [`Segment`], and a later target that falls
//! inside it is read off the dense output without a new evaluation. The step
//! sequence therefore depends only on the path's reversal points, never on
//! how densely the path is sampled, which is what makes the operators
//! rate-independent.
//!
//! The sign change of a switching function `g(x, y)` (the dtilde switch of
//! MODEL.md) stops a step where it occurs instead of being stepped across: it
//! is located by root-finding on the dense output and then stepped to
//! exactly, so that the kink of the right-hand side falls on a step boundary.
//!
//! A move goes to a value of `x` (the actuator: a field) or to where `y`
//! reaches a level (the compensator: the field at which M reaches the demand,
//! within a limit of `x`), read off the dense output either way: targets
//! never cut steps (see [`Target`]).

use super::exponential::{exprb54s4, hermite, Linear, Step};
use super::roots;
use super::series::{self, SERIES_TERMS};
use super::susceptibility::Direction;
use serde::{Deserialize, Serialize};
use std::convert::Infallible;
use std::fmt;

/// The branch of a right-hand side with a switch that an evaluation takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// The point's own (by the sign of the switch there): the solution's.
    Own,
    /// The branch of the side `switch > 0` (`true`) or the other, continued
    /// past the switch: smooth across it, so a step on it has no kink inside
    /// and locates the switch on its interpolant (see [`advance`]).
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
    /// exponential scheme ([`crate::exponential`]), else by the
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

/// Why a path could not be integrated.
#[derive(Debug, Clone, PartialEq)]
pub enum PathError {
    /// The requested end of the path is NaN or infinite.
    NonFinite(f64),
    /// The step size fell below the resolution of the independent variable.
    StepUnderflow { at: f64 },
    /// More steps than [`MAX_STEPS`] for one move.
    TooManySteps { at: f64 },
}

impl fmt::Display for PathError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PathError::NonFinite(x) => write!(f, "path end {x} is not finite"),
            PathError::StepUnderflow { at } => write!(f, "integration step underflow at {at}"),
            PathError::TooManySteps { at } => {
                write!(
                    f,
                    "more than {MAX_STEPS} integration steps in one move, stopped at {at}"
                )
            }
        }
    }
}

impl std::error::Error for PathError {}

/// Bound on the work of one move, so that no input can hang the caller.
pub const MAX_STEPS: usize = 1_000_000;

/// Evaluations of `f` per trial step (stages 2 to 6 and the end point); a
/// trial within the end point's tolerance makes one more, for the
/// interpolant's midpoint correction.
pub const EVALUATIONS_PER_STEP: u32 = 6;

/// `max |theta^2 (1-theta)^2 (2 theta - 1)|` over `[0, 1]` (at
/// `theta = 1/2 +- 1/sqrt(20)`): the largest change the midpoint correction
/// `q` makes to the interpolant is this times `|q|`.
const CORRECTION_PEAK: f64 = 0.017_888_543_819_998_32;

/// `|h*df/dy|` beyond which a step is taken as limited by stability (the
/// edge of the pair's stability region on the negative axis is ~3.3).
const STIFF_LIMIT: f64 = 3.25;

/// Differences of stage values below this fraction of the values are taken
/// as rounding (about 4500 ulps).
const STAGE_NOISE: f64 = 1e-12;

/// Evaluations per trial step of the exponential scheme: three stages and
/// the end point's linearization (each about one evaluation of the curve);
/// a step makes one more, the linearization at its start.
pub const EXPONENTIAL_EVALUATIONS_PER_STEP: u32 = 4;

/// The work of a step of the Taylor series ([`PathOde::series_step`]), in
/// evaluations of `f`: it evaluates the curve once, and the arithmetic of
/// its coefficients and its length costs about as much as fifteen more
/// (~2 000 instructions against ~126 for one evaluation of the Ising F,
/// docs/performance.md).
pub const SERIES_EVALUATIONS_PER_STEP: u32 = 16;

/// Evaluations of `f` that [`Path::start`] makes (its right-hand side and its
/// switching function).
pub const EVALUATIONS_TO_START: u32 = 2;

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Difference of the 5th- and 4th-order weights: the local error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Shampine's 4th-order continuous extension.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// One accepted step with its dense output
/// `y(theta) = r1 + theta*(r2 + (1-theta)*(r3 + theta*(r4 + (1-theta)*r5)))`
/// (Shampine's, of 4th order) plus the midpoint correction
/// `q*theta^2*(1-theta)^2*(2*theta-1)`, `theta = (x - x0)/(x1 - x0)`.
///
/// The pair's own estimate bounds the error at a step's end, not inside it,
/// and on a curved stretch (after a reversal) the 4th-order interpolant can
/// be an order of magnitude worse than the end point. The correction makes the
/// interpolant's slope at the midpoint equal to `f` there (one evaluation),
/// which removes the antisymmetric part of its error, and its size is the
/// estimate of that error that the step control bounds (see [`advance`]).
///
/// A step of the exponential scheme holds its quintic Hermite interpolant in
/// the same basis, `q` being part of it (from the curvature at both ends).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    pub x0: f64,
    pub x1: f64,
    r: [f64; 5],
    /// `f(x1, y1)`: the first stage of the next step (FSAL).
    f1: f64,
    /// The midpoint correction (or the Hermite interpolant's last
    /// coefficient, from its step), once computed: part of the memory, so a
    /// restored segment reads as it did without recomputing it (the
    /// Hermite's from the step's linearizations, which its ends alone do not
    /// give where the step ends at the switch: on which side is a matter of
    /// rounding).
    q: Option<f64>,
    /// The exponential scheme's `(df/dy, df/dx)` at `(x1, y1)` (with `f1`, the
    /// linearization the next step starts from): kept, not part of the memory
    /// (recomputed exactly). Only these two: a segment a few bytes larger is
    /// copied by a `memcpy` call instead of inline moves.
    #[serde(skip)]
    end: Option<[f64; 2]>,
}

impl Segment {
    /// A segment of zero length at one point.
    fn point(x: f64, y: f64, f: f64) -> Segment {
        Segment {
            x0: x,
            x1: x,
            r: [y, 0.0, 0.0, 0.0, 0.0],
            f1: f,
            q: Some(0.0),
            end: None,
        }
    }

    /// The ends of a series step from `x0` to `x1` with the polynomial
    /// `sum b[n] theta^n` (which [`Path::series`] keeps): the segment's own
    /// dense output is not read.
    fn ends_of_series(x0: f64, x1: f64, b: &[f64; SERIES_TERMS]) -> Segment {
        let y0 = b[0];
        let (y1, slope) = series::eval_with_slope(b, 1.0);
        Segment {
            x0,
            x1,
            r: [y0, y1 - y0, 0.0, 0.0, 0.0],
            f1: slope / (x1 - x0),
            q: Some(0.0),
            end: None,
        }
    }

    pub fn y1(&self) -> f64 {
        self.r[0] + self.r[1]
    }

    #[inline(always)]
    fn at_theta(&self, t: f64, q: f64) -> f64 {
        let [r1, r2, r3, r4, r5] = self.r;
        let u = 1.0 - t;
        r1 + t * (r2 + u * (r3 + t * (r4 + u * (r5 + q * (t - u)))))
    }

    /// The midpoint correction `q` (see the type): `8*(h*f_mid - y'(1/2))`
    /// with the quartic's `y'(1/2) = r2 + r4/4` (in theta) and `f_mid` taken
    /// at the quartic's midpoint value. Counts its evaluation.
    fn correction<O: PathOde>(&mut self, ode: &O, evaluations: &mut u32) -> f64 {
        if let Some(q) = self.q {
            return q;
        }
        let h = self.x1 - self.x0;
        let [_, r2, _, r4, _] = self.r;
        let f_mid = ode.rhs(self.x0 + 0.5 * h, self.at_theta(0.5, 0.0));
        *evaluations = evaluations.saturating_add(1);
        let q = 8.0 * (h * f_mid - r2 - 0.25 * r4);
        // A non-finite slope inside the step (a capped pole) leaves the quartic.
        let q = if q.is_finite() { q } else { 0.0 };
        self.q = Some(q);
        q
    }

    /// Dense output at `x` (which should lie in `[x0, x1]`) if the interpolant
    /// is complete (`q` computed, or not needed there).
    #[inline]
    fn read(&self, x: f64) -> Option<f64> {
        if x == self.x1 {
            return Some(self.y1());
        }
        let span = self.x1 - self.x0;
        if span == 0.0 {
            return Some(self.r[0]);
        }
        Some(self.at_theta((x - self.x0) / span, self.q?))
    }

    /// Dense output at `x` (which should lie in `[x0, x1]`), computing the
    /// midpoint correction first if it is not yet.
    #[inline]
    fn value<O: PathOde>(&mut self, ode: &O, x: f64, evaluations: &mut u32) -> f64 {
        if let Some(y) = self.read(x) {
            return y;
        }
        let q = self.correction(ode, evaluations);
        self.at_theta((x - self.x0) / (self.x1 - self.x0), q)
    }

    /// [`Segment::at_theta`] with its derivative in `theta`.
    #[inline(always)]
    fn at_theta_with_slope(&self, t: f64, q: f64) -> (f64, f64) {
        let [r1, r2, r3, r4, r5] = self.r;
        let u = 1.0 - t;
        let d = r5 + q * (t - u);
        let c = r4 + u * d;
        let b = r3 + t * c;
        let a = r2 + u * b;
        let dc = 2.0 * q * u - d;
        let db = c + t * dc;
        let da = u * db - b;
        (r1 + t * a, a + t * da)
    }

    /// A move in direction `s` to the first point where `y` reaches
    /// `level`, within `|x| <= limit`: covered by this step if its end
    /// reaches either.
    #[inline]
    fn covers_level(&self, s: f64, level: f64, limit: f64) -> bool {
        s * (self.y1() - level) >= 0.0 || s * self.x1 >= limit
    }

    /// Where such a move ([`Segment::covers_level`]) ends on this step,
    /// with the interpolant's last coefficient `q` and the step's
    /// [`LevelGuess`]: see [`meet_level`].
    #[inline(always)]
    fn meet_level(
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

/// `y(x)` on a series step (`x` in its interval), as [`Segment::read`].
#[inline]
fn read_series(seg: &Segment, b: &[f64; SERIES_TERMS], x: f64) -> f64 {
    if x == seg.x1 {
        return seg.y1();
    }
    let span = seg.x1 - seg.x0;
    if span == 0.0 {
        return seg.r[0];
    }
    series::eval(b, (x - seg.x0) / span)
}

/// The dense output of a kept step, in `theta` over `[0, 1]`, as the level
/// search reads it: the segment's own or a series'. `seg` gives the step's
/// interval and its ends (`r1 = y0`, `r1 + r2 = y1`).
trait Dense {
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
struct Hermite<'a> {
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
/// with its derivative's coefficients `d` ([`series::derivative`]), which
/// the step's [`LevelGuess`] keeps.
struct SeriesDense<'a> {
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
        series::eval(self.b, t)
    }
    #[inline(always)]
    fn at_with_slope(&self, t: f64) -> (f64, f64) {
        (series::eval(self.b, t), series::eval(self.d, t))
    }
    #[inline]
    fn end_slopes(&self) -> (f64, f64) {
        (self.b[1], self.d.iter().sum())
    }
    #[inline]
    fn curvature_bound(&self) -> f64 {
        series::curvature_bound(self.b)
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
fn meet_level<D: Dense>(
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
    fn of_series(seg: &Segment, b: &[f64; SERIES_TERMS]) -> LevelGuess {
        let slope = series::derivative(b);
        LevelGuess::of_dense(&SeriesDense { seg, b, d: &slope }, slope)
    }

    /// The dense output of the series step `b` over `seg` this guess is of.
    fn dense<'a>(&'a self, seg: &'a Segment, b: &'a [f64; SERIES_TERMS]) -> SeriesDense<'a> {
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

/// A bound on `|y''|` in `theta` over `[0, 1]` of the dense output with
/// coefficients `r` and last coefficient `q`: the second derivatives of its
/// basis terms (`t u`, `t^2 u`, `t^2 u^2` and `t^2 u^2 (2t - 1)`, `u = 1 - t`)
/// are at most 2, 4, 2 and 2 in magnitude there.
#[inline]
fn curvature_bound(r: &[f64; 5], q: f64) -> f64 {
    2.0 * (r[2].abs() + 2.0 * r[3].abs() + r[4].abs() + q.abs())
}

/// Bound on the iterations that find a level on a step: bisection alone
/// narrows `[0, 1]` to below the resolution of `theta` in this many.
const LEVEL_ITERATIONS: usize = 64;

/// Integration state along one monotone stretch of a path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    series: Option<[f64; SERIES_TERMS]>,
}

impl Path {
    pub fn memory(&self) -> crate::memory::PathMemory {
        crate::memory::PathMemory {
            x0: self.seg.x0,
            x1: self.seg.x1,
            dense: self.seg.r,
            interpolant: self.seg.q,
            f1: self.seg.f1,
            dir: self.dir,
            step: self.step,
            above: self.above,
            series: self.series,
        }
    }

    pub fn from_memory(m: &crate::memory::PathMemory) -> Result<Path, crate::memory::MemoryError> {
        m.check()?;
        Ok(Path {
            seg: Segment {
                x0: m.x0,
                x1: m.x1,
                r: m.dense,
                f1: m.f1,
                q: m.interpolant,
                end: None,
            },
            dir: m.dir,
            step: m.step,
            above: m.above,
            series: m.series,
        })
    }

    /// `y(x)` read off the kept step when a move in `dir` to `x` ends inside
    /// it and its interpolant is complete: what [`advance`] returns then,
    /// with no evaluation and nothing changed (the common sample of a fine
    /// sampling). `None` when the move needs [`advance`].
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

    /// As [`Path::read_inside`] for a move to a level ([`advance_to_level`]):
    /// `(x, y, limited)`. `guess` is this path's [`Path::level_guess`], which
    /// a caller reading many levels off one step keeps.
    #[inline]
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

/// Where a move goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// To this value of `x`.
    At(f64),
    /// To the first step whose end reaches `level` in `y` or `limit` (a
    /// magnitude, in the direction of motion) in `x`, with its interpolant
    /// complete: the move to the level ends on it ([`advance_to_level`]).
    /// The [`Advance`] holds that step's end.
    Covering { level: f64, limit: f64 },
}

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

/// Accuracy and shape of one integration.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// Absolute tolerance on the local error of `y` per step.
    pub atol: f64,
    /// The scale of the problem's steps: near the origin no step is longer;
    /// further out a step may be as long as a quarter of the distance from
    /// the origin (so that far fields are reached in O(log) steps), and the
    /// smallest step is relative to this scale or that distance.
    pub step_scale: f64,
}

struct Trial {
    seg: Segment,
    err: f64,
    /// The exponential scheme's own midpoint output (order 4, like the end's
    /// estimate), against which [`judge`] measures its interpolant where the
    /// interpolant's leading error term, `theta^3 (1-theta)^3`, peaks.
    mid: f64,
    /// `|h*df/dy| > STIFF_LIMIT`: the midpoint correction, which evaluates
    /// `f` on the interpolant, is then dominated by the interpolant's error
    /// times that factor, not by its shape.
    stiff: bool,
    /// The switching function at the end of the step.
    g1: f64,
    /// The end point was flagged by the system.
    flagged: bool,
}

impl Trial {
    /// A step of the exponential scheme: its segment is the Hermite
    /// interpolant (q part of it, not a correction). Only that scheme keeps
    /// the end's linearization.
    fn hermite(&self) -> bool {
        self.seg.end.is_some()
    }
}

#[inline]
fn dp_step<O: PathOde>(ode: &O, x: f64, y: f64, k1: f64, h: f64, branch: Branch) -> Trial {
    let f = |x, y| ode.rhs_on(x, y, branch);
    let k2 = f(x + C2 * h, y + h * (A21 * k1));
    let k3 = f(x + C3 * h, y + h * (A31 * k1 + A32 * k2));
    let k4 = f(x + C4 * h, y + h * (A41 * k1 + A42 * k2 + A43 * k3));
    let k5 = f(
        x + C5 * h,
        y + h * (A51 * k1 + A52 * k2 + A53 * k3 + A54 * k4),
    );
    let x1 = x + h;
    let y6 = y + h * (A61 * k1 + A62 * k2 + A63 * k3 + A64 * k4 + A65 * k5);
    let k6 = f(x1, y6);
    let dy = h * (B1 * k1 + B3 * k3 + B4 * k4 + B5 * k5 + B6 * k6);
    let y1 = y + dy;
    let end = ode.end_point(x1, y1, branch);
    let k7 = end.rhs;
    let err = h * (E1 * k1 + E3 * k3 + E4 * k4 + E5 * k5 + E6 * k6 + E7 * k7);
    let r3 = h * k1 - dy;
    let r4 = dy - h * k7 - r3;
    let r5 = h * (D1 * k1 + D3 * k3 + D4 * k4 + D5 * k5 + D6 * k6 + D7 * k7);
    Trial {
        seg: Segment {
            x0: x,
            x1,
            r: [y, dy, r3, r4, r5],
            f1: k7,
            q: None,
            end: None,
        },
        err: err.abs(),
        mid: 0.0,
        // h*df/dy from the two stages at the end point (Hairer's stiffness
        // test for this pair): past 3.25 the step is limited by stability.
        // Only where the two stages differ by more than rounding: else the
        // quotient is noise, and a decision on noise would make the step
        // sequence depend on the platform's last bits.
        stiff: (y1 - y6).abs() > STAGE_NOISE * (y.abs() + dy.abs())
            && (h * (k7 - k6)).abs() > STIFF_LIMIT * (y1 - y6).abs(),
        g1: end.switch,
        flagged: end.flagged,
    }
}

/// A step of the exponential scheme from `(x, y)`, linearized there.
#[inline]
fn exponential_step<O: PathOde>(
    ode: &O,
    x: f64,
    y: f64,
    at: &Linear,
    h: f64,
    branch: Branch,
) -> Trial {
    let Step { y1, err, mid } = exprb54s4(|x, y| ode.rhs_on(x, y, branch), x, y, at, h);
    let x1 = x + h;
    // The segment's end as it reads it back (y0 + dy), and its span as a
    // restored segment computes it: so a restored path recomputes q exactly.
    let dy = y1 - y;
    let y1 = y + dy;
    let end = ode.linearize(x1, y1, branch).unwrap_or_else(|| {
        let e = ode.end_point(x1, y1, branch);
        Linearized {
            lin: Linear {
                f: e.rhs,
                dy: 0.0,
                dx: 0.0,
            },
            switch: e.switch,
            flagged: e.flagged,
        }
    });
    let (r, q) = hermite(y, y1, x1 - x, at, &end.lin);
    let seg = Segment {
        x0: x,
        x1,
        r,
        f1: end.lin.f,
        q: Some(q),
        end: Some([end.lin.dy, end.lin.dx]),
    };
    Trial {
        mid,
        seg,
        err,
        stiff: false,
        g1: end.switch,
        flagged: end.flagged,
    }
}

/// A trial step by the system's scheme on `branch`; returns it with its
/// evaluations.
#[inline]
fn trial_step<O: PathOde>(
    ode: &O,
    (x, y, f0): (f64, f64, f64),
    at: Option<&Linear>,
    h: f64,
    branch: Branch,
) -> (Trial, u32) {
    match at {
        Some(at) => (
            exponential_step(ode, x, y, at, h, branch),
            EXPONENTIAL_EVALUATIONS_PER_STEP,
        ),
        None => (dp_step(ode, x, y, f0, h, branch), EVALUATIONS_PER_STEP),
    }
}

/// The root in `(0, 1]` of `g(theta)` with `g(0)` and `g(1)` of opposite signs
/// (or `g(0) == 0`).
fn root_in_unit(mut g: impl FnMut(f64) -> f64, g0: f64, g1: f64) -> f64 {
    if g0 == 0.0 {
        return 0.0;
    }
    let found: Result<f64, Infallible> = roots::illinois(
        |t| Ok(g(t)),
        (0.0, g0),
        (1.0, g1),
        |_, _, a, b| (b - a).abs() <= 1e-14,
        100,
    );
    found.unwrap_or_else(|never| match never {})
}

/// `x^(-1/5)` for finite `x > 0`, to about 1e-11 relative, in basic arithmetic
/// only: the step-size factor, which must not carry a platform's `powf` last
/// bits into the step sequence (and costs a fraction of it). Exponent by bits,
/// the mantissa's root by a linear guess and three Newton steps.
fn inverse_fifth_root(x: f64) -> f64 {
    // 2^(-r/5), r = 0..4.
    const TWO_TO_MINUS_FIFTHS: [f64; 5] = [
        1.0,
        0.870_550_563_296_124_2,
        0.757_858_283_255_198_9,
        0.659_753_955_386_447_1,
        0.574_349_177_498_517_3,
    ];
    if !(x >= f64::MIN_POSITIVE && x.is_finite()) {
        // Zero or subnormal: as large as any caller can use; else no growth.
        return if x >= 0.0 { 1e60 } else { 1.0 };
    }
    let bits = x.to_bits();
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    // m in [1, 2): m^(-1/5) in (0.8706, 1]; Newton on y^-5 = m.
    let mut y = 1.129_449_436_703_875_8 - 0.129_449_436_703_875_8 * m;
    for _ in 0..3 {
        let y2 = y * y;
        y *= (6.0 - m * y2 * y2 * y) * 0.2;
    }
    // x = m 2^e with e = biased - 1023 = 5 q + r, r in 0..5. Offset by
    // 1025 = 5 * 205 the exponent is positive (a normal x has biased >= 1),
    // so q and r come from an unsigned division by a constant: 2^-q is
    // 2^(1228 - (biased + 2) / 5 - 1023).
    let offset = ((bits >> 52) & 0x7ff) + 2;
    let (q_offset, r) = (offset / 5, offset % 5);
    let scale = f64::from_bits((1228 - q_offset) << 52);
    y * TWO_TO_MINUS_FIFTHS[r as usize] * scale
}

/// A trial step's error relative to `atol` (accepted when <= 1 and its end
/// is finite): the end point's estimate and, where the end point passes and
/// `with_interpolant`, the interpolant's. The step must be good inside, where
/// it is read, not only at its end. The pair's quartic: the largest effect of
/// its midpoint correction (one evaluation); at the stability limit a
/// correction would measure the stiffness (f evaluated off the solution), not
/// the interpolant: there the quartic is read and the end point decides. The
/// exponential scheme's Hermite interpolant: its distance from the scheme's
/// midpoint output ([`Trial::mid`], no evaluation).
fn judge<O: PathOde>(
    ode: &O,
    t: &mut Trial,
    atol: f64,
    with_interpolant: bool,
    evaluations: &mut u32,
) -> f64 {
    let err = t.err / atol;
    if t.hermite() {
        if !(err <= 1.0 && with_interpolant) {
            return err;
        }
        // A step whose ends differ by at most the tolerance is read as the
        // line between them where that fits the midpoint better: a monotone
        // solution (dy/dx >= 0 for either operator) lies between its ends.
        // That is deep saturation, where M sits at Ms to rounding and the
        // slopes are the rounding noise of Man - M: the quintic's curvatures,
        // h^2 (df/dx + df/dy f), would bend it by far more than the tolerance
        // on the long steps there (h df/dy ~ -1e6).
        let seg = &mut t.seg;
        let mut interior = (seg.at_theta(0.5, seg.q.unwrap_or(0.0)) - t.mid).abs();
        if (seg.y1() - seg.r[0]).abs() <= atol {
            let line = (seg.r[0] + 0.5 * seg.r[1] - t.mid).abs();
            if line < interior {
                seg.r[2] = 0.0;
                seg.r[3] = 0.0;
                seg.r[4] = 0.0;
                seg.q = Some(0.0);
                interior = line;
            }
        }
        err.max(interior / atol)
    } else if t.stiff {
        t.seg.q = Some(0.0);
        err
    } else if err <= 1.0 && with_interpolant {
        err.max(CORRECTION_PEAK * t.seg.correction(ode, evaluations).abs() / atol)
    } else {
        err
    }
}

/// How much a rejected step with error `err` (relative) shrinks.
fn shrink_factor(err: f64) -> f64 {
    if err.is_finite() {
        (0.9 * inverse_fifth_root(err)).clamp(0.1, 0.9)
    } else {
        0.1
    }
}

/// A trial with relative error `err` is accepted.
#[inline]
fn passes(t: &Trial, err: f64) -> bool {
    err <= 1.0 && t.seg.y1().is_finite() && t.seg.f1.is_finite()
}

/// How much the step after an accepted trial grows: by the end point's
/// estimate only. The interpolant's estimate is a difference of two close
/// values (the pair's: f at a rounded midpoint, times h*df/dy), so its last
/// bits follow the platform's libm; in the step size they would make every
/// later step (and the results, below the tolerance) differ between
/// platforms.
#[inline]
fn growth(t: &Trial, atol: f64) -> f64 {
    let end_err = t.err / atol;
    if end_err == 0.0 {
        5.0
    } else {
        (0.9 * inverse_fifth_root(end_err)).clamp(0.2, 5.0)
    }
}

/// The step ends on the other side of the switch than it started.
#[inline]
fn crosses(above: bool, g1: f64) -> bool {
    (g1 > 0.0) != above && g1 != 0.0
}

/// Where in a step `seg` that [`crosses`] the switch it lies, as a fraction
/// of the step, on the interpolant with `q` (see the caller).
fn locate_switch<O: PathOde>(
    ode: &O,
    seg: &Segment,
    q: f64,
    above: bool,
    g1: f64,
    evaluations: &mut u32,
) -> f64 {
    let (x, h) = (seg.x0, seg.x1 - seg.x0);
    let g0 = ode.switch(x, seg.r[0]);
    *evaluations = evaluations.saturating_add(1);
    let g0 = if (g0 > 0.0) == above { g0 } else { 0.0 };
    root_in_unit(
        |t| {
            *evaluations = evaluations.saturating_add(1);
            ode.switch(x + t * h, seg.at_theta(t, q))
        },
        g0,
        g1,
    )
}

/// The end of `seg`, a step to a located switch, is at the switch within the
/// tolerance: on the far side of it from `above`, or `y` moved by `atol`
/// either way is. Closer than that the side is a matter of the step's
/// error (where the motion slides along the switch, of its rounding), and
/// the integration goes on from the far side.
fn at_switch<O: PathOde>(
    ode: &O,
    seg: &Segment,
    atol: f64,
    above: bool,
    evaluations: &mut u32,
) -> bool {
    let (x, y) = (seg.x1, seg.y1());
    [0.0, -atol, atol].into_iter().any(|dy| {
        *evaluations = evaluations.saturating_add(1);
        (ode.switch(x, y + dy) > 0.0) != above
    })
}

/// The linearization an exponential step starts from at the end of `p`'s
/// segment (`f0` its `f`), the branch it is made on and the point's own
/// linearization where that differs. The branch: the point's own, except
/// where the point's side is not the integration's (at a located switch,
/// where it is a matter of rounding): there the step starts into the side
/// the integration went on to, on its branch, so that its linearization and
/// its stages agree (a linearization of one branch with stages on the other
/// is an explicit scheme on a stiff problem). The point's own linearization
/// is then kept, for a step that slides along the switch.
fn start_linearization<O: PathOde>(
    ode: &O,
    p: &Path,
    f0: f64,
    evaluations: &mut u32,
) -> (Option<Linear>, Branch, Option<Linear>) {
    let (x, y) = (p.seg.x1, p.seg.y1());
    match p.seg.end {
        Some([dy, dx]) => (Some(Linear { f: f0, dy, dx }), Branch::Own, None),
        None => match ode.linearize(x, y, Branch::Own) {
            Some(point) if (point.switch > 0.0) == p.above => {
                *evaluations = evaluations.saturating_add(1);
                (Some(point.lin), Branch::Own, None)
            }
            Some(point) => {
                *evaluations = evaluations.saturating_add(2);
                let side = Branch::Side(p.above);
                (
                    ode.linearize(x, y, side).map(|a| a.lin),
                    side,
                    Some(point.lin),
                )
            }
            None => (None, Branch::Own, None),
        },
    }
}

/// Integrates from the end of `p.seg` until `target` is covered, returning
/// `y(target)` from the dense output; `p` becomes the state to continue from
/// (in place: the path is the largest part of an operator's state, and
/// moving it through return values costs more than a step's bookkeeping).
/// After an error `p` is wherever the integration stopped: callers move a
/// copy and keep their committed path.
pub fn advance<O: PathOde>(
    ode: &O,
    p: &mut Path,
    target: Target,
    set: &Settings,
) -> Result<Advance, PathError> {
    let s = p.dir.sign();
    match target {
        Target::At(x) if !x.is_finite() => return Err(PathError::NonFinite(x)),
        Target::Covering { level, limit } if !(level.is_finite() && limit.is_finite()) => {
            return Err(PathError::NonFinite(if level.is_finite() {
                limit
            } else {
                level
            }))
        }
        _ => {}
    }
    let mut steps = 0usize;
    let mut evaluations = 0u32;
    // Events found at the very start of a step flip the side without moving;
    // more than two in a row would be an oscillation of rounding, not a switch.
    let mut idle_flips = 0u32;
    let mut flagged = false;
    loop {
        let reached = match (target, &p.series) {
            (Target::At(x), None) => (s * (x - p.seg.x1) <= 0.0)
                .then(|| (x, p.seg.value(ode, x, &mut evaluations), false)),
            (Target::At(x), Some(b)) => {
                (s * (x - p.seg.x1) <= 0.0).then(|| (x, read_series(&p.seg, b, x), false))
            }
            (Target::Covering { level, limit }, None) => {
                p.seg.covers_level(s, level, limit).then(|| {
                    p.seg.correction(ode, &mut evaluations);
                    (p.seg.x1, p.seg.y1(), false)
                })
            }
            (Target::Covering { level, limit }, Some(_)) => p
                .seg
                .covers_level(s, level, limit)
                .then(|| (p.seg.x1, p.seg.y1(), false)),
        };
        if let Some((x, y, limited)) = reached {
            return Ok(Advance {
                x,
                y,
                limited,
                flagged,
                evaluations,
            });
        }
        steps += 1;
        if steps > MAX_STEPS {
            return Err(PathError::TooManySteps { at: p.seg.x1 });
        }
        let x = p.seg.x1;
        let y = p.seg.y1();
        let f0 = p.seg.f1;
        // Far out (deep saturation) steps may grow with the distance from the
        // origin, so that any finite target is reached in O(log) steps. A
        // quarter of it: longer steps there cross the pinning switch too often
        // and leave M measurably above Ms.
        let max_step = set.step_scale.max(0.25 * x.abs());
        // Outward, the step's end must stay finite (a target or limit near
        // the largest f64 is reached exactly, not overflowed).
        let max_step = if s * x > 0.0 {
            max_step.min(f64::MAX - x.abs())
        } else {
            max_step
        };
        let min_step = 1e-13 * x.abs().max(set.step_scale * 1e-3);
        // After an exponential step (or at a stretch's start) its
        // linearization is at hand or needed anyway: its rate tells the
        // series whether its stable step is too short before it expands (on
        // a stiff stretch, every step). After a series step the series goes
        // on without it. A function of the path's state either way.
        let started = p
            .series
            .is_none()
            .then(|| start_linearization(ode, p, f0, &mut evaluations));
        let start = StepStart {
            after_series: p.series.is_some(),
            rate: started.as_ref().and_then(|l| l.0).map(|lin| lin.dy.abs()),
        };
        if let Some(st) = ode
            .series_step(x, y, p.above, set.atol, max_step, start)
            .filter(|st| st.len >= min_step)
        {
            // The series' step: its length from its own last terms (no trial,
            // no rejection), ended where the switching function turns.
            evaluations = evaluations.saturating_add(SERIES_EVALUATIONS_PER_STEP);
            let mut len = st.len;
            let switch = st.watch.and_then(|g| series::first_rise(&g, len));
            if let Some(d) = switch {
                len = d;
            }
            if len >= min_step {
                let x1 = x + s * len;
                let b = series::scaled(&st.y, x1 - x);
                p.seg = Segment::ends_of_series(x, x1, &b);
                p.series = Some(b);
                p.step = len;
                idle_flips = 0;
            }
            if switch.is_some() {
                p.above = !p.above;
            }
            continue;
        }
        // Else the exponential scheme's step.
        let (mut at, mut branch, own) =
            started.unwrap_or_else(|| start_linearization(ode, p, f0, &mut evaluations));
        // The switch handling below that evaluates a side's branch (the
        // probe, the step to the switch on its side's, the check that it was
        // reached) is the exponential scheme's; the pair's steps are on each
        // point's branch (on a side's branch they cost the fitter's
        // optimizer its patience on the anisotropic curve: ~2x the time).
        let linearized = at.is_some();
        // A stretch starts with a step of the problem's scale, which far out
        // (a reversal beyond ~4e14 A/m) is below what the position resolves:
        // start from the smallest step it does.
        let mut h = s * p.step.max(4.0 * min_step).min(max_step);
        let from = (x, y, f0);
        let (trial, grow, probe) = loop {
            if h.abs() < min_step {
                return Err(PathError::StepUnderflow { at: x });
            }
            let (mut t, work) = trial_step(ode, from, at.as_ref(), h, branch);
            evaluations = evaluations.saturating_add(work);
            // A step with the switch inside is cut there, and the step to
            // the switch is judged with its interpolant below.
            let crossing = crosses(p.above, t.g1);
            if crossing && branch != Branch::Own {
                // The side's branch leads straight back across the switch:
                // the motion slides along it, which the points' own branches
                // follow (crossing it to rounding inside the step) and no one
                // side's does. The step is made on them.
                branch = Branch::Own;
                at = own;
                continue;
            }
            let err = judge(ode, &mut t, set.atol, !crossing, &mut evaluations);
            if passes(&t, err) {
                let grow = growth(&t, set.atol);
                break (t, grow, false);
            }
            if crossing && idle_flips == 0 && own.is_none() && linearized {
                // Rejected across the switch, most often by the kink inside
                // (the error of a kink falls as h^2, not h^5, so shrinking
                // by the controller's rule takes many trials to step over
                // it): redone on the starting side's branch, smooth across
                // the switch, the step locates it on its interpolant. That
                // probe is never taken as the solution, only the step to the
                // switch below (on the same branch, which is the solution's
                // up to the switch). Not where the motion slides (above):
                // the switch is at its start there.
                let (mut probe, work) =
                    trial_step(ode, from, at.as_ref(), h, Branch::Side(p.above));
                evaluations = evaluations.saturating_add(work);
                let inside = probe.hermite();
                let probe_err = judge(ode, &mut probe, set.atol, inside, &mut evaluations);
                if crosses(p.above, probe.g1) {
                    if passes(&probe, probe_err) {
                        let grow = growth(&probe, set.atol);
                        break (probe, grow, true);
                    }
                    // Too long even without the kink: its own error sizes it.
                    h *= shrink_factor(probe_err);
                    continue;
                }
            }
            h *= shrink_factor(err);
        };
        let next_step = (h.abs() * grow).min(max_step);
        let seg = trial.seg;

        // Earliest event inside the step, as a fraction of it.
        let g1 = trial.g1;
        // The quartic of the pair (its correction is meaningless with the
        // kink inside); the Hermite interpolant of the exponential scheme.
        let q = if trial.hermite() {
            seg.q.unwrap_or(0.0)
        } else {
            0.0
        };
        let switch_at = crosses(p.above, g1)
            .then(|| locate_switch(ode, &seg, q, p.above, g1, &mut evaluations));
        let Some(theta) = switch_at else {
            debug_assert!(!probe, "a probe crosses the switch");
            p.seg = seg;
            p.series = None;
            if (g1 > 0.0) != p.above {
                // On the switch to the last bit (g1 = 0): the next step
                // starts as after a located switch, whose linearization is
                // not kept (and a restored path's is not either).
                p.seg.end = None;
            }
            p.step = next_step;
            flagged |= trial.flagged;
            idle_flips = 0;
            continue;
        };
        if idle_flips >= 2 {
            // Rounding dither around g = 0: take the step, trust its end sign.
            debug_assert!(!probe, "no probe after an idle flip");
            flagged |= trial.flagged;
            p.seg = seg;
            p.series = None;
            p.step = next_step;
            p.above = g1 > 0.0;
            idle_flips = 0;
            continue;
        }
        let h_event = theta * h;
        if h_event.abs() > min_step {
            // Step exactly to the event so its kink lies on a step boundary,
            // on the branch of the side it starts on: its end, on the switch,
            // is then linearized on the branch the step was made on (the
            // Hermite interpolant is made with it; the other side's
            // curvature would bend it).
            let to_side = if linearized && own.is_none() {
                Branch::Side(p.above)
            } else {
                branch
            };
            let (mut to_event, work) = trial_step(ode, from, at.as_ref(), h_event, to_side);
            evaluations = evaluations.saturating_add(work);
            let err = judge(ode, &mut to_event, set.atol, true, &mut evaluations);
            if !passes(&to_event, err) {
                // The step to the switch is judged like any other: it fails
                // where the switch was located on a poor interpolant and its
                // kink is inside, or where the far side is stiff and its
                // stages land there. Nothing is taken: the move goes on from
                // the same point with a shorter step, which finds the switch
                // again.
                p.step = h_event.abs() * shrink_factor(err);
                continue;
            }
            flagged |= to_event.flagged;
            p.seg = to_event.seg;
            p.series = None;
            idle_flips = 0;
            if linearized && !at_switch(ode, &to_event.seg, set.atol, p.above, &mut evaluations) {
                // Short of the switch by more than the tolerance (located on
                // an interpolant with the kink inside): still on this side,
                // which the integration goes on from; the next step finds the
                // switch again, closer.
                p.step = next_step;
                continue;
            }
        } else {
            idle_flips += 1;
        }
        p.step = next_step;
        p.above = !p.above;
        // The step to the switch ended on the branch it was made on: the
        // next starts from a linearization on the new side's.
        p.seg.end = None;
        // The target may lie before the event point: the loop head reads it off.
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = y: closed form e^x.
    struct Exp;
    impl PathOde for Exp {
        fn rhs(&self, _x: f64, y: f64) -> f64 {
            y
        }
        fn switch(&self, _x: f64, _y: f64) -> f64 {
            1.0
        }
    }

    /// y' = |x - 1|-kinked slope: y' = 0 for x < 1, y' = 2(x - 1) beyond:
    /// switch g = x - 1; closed form y = max(x-1, 0)^2.
    struct Kink;
    impl PathOde for Kink {
        fn rhs(&self, x: f64, _y: f64) -> f64 {
            2.0 * (x - 1.0).max(0.0)
        }
        fn switch(&self, x: f64, _y: f64) -> f64 {
            x - 1.0
        }
    }

    fn settings(atol: f64) -> Settings {
        Settings {
            atol,
            step_scale: 1.0,
        }
    }

    #[test]
    fn exponential_to_tolerance_and_dense_output_is_accurate() {
        let mut p = Path::start(&Exp, 0.0, 1.0, Direction::Up, 1e-3);
        let a = advance(&Exp, &mut p, Target::At(2.0), &settings(1e-12)).unwrap();
        assert!((a.y - 2f64.exp()).abs() < 1e-10, "{}", a.y - 2f64.exp());
        // Dense output of the kept segment.
        let mut seg = p.seg;
        let mut evaluations = 0;
        for i in 0..=10 {
            let x = seg.x0 + (seg.x1 - seg.x0) * i as f64 / 10.0;
            let y = seg.value(&Exp, x, &mut evaluations);
            assert!((y - x.exp()).abs() < 1e-9, "x={x}");
        }
    }

    #[test]
    fn reading_inside_the_kept_step_is_what_advance_returns() {
        type Rhs<'a> = &'a dyn Fn(f64, f64) -> f64;
        let riccati = |_: f64, y: f64| -y * y;
        let exp = |_: f64, y: f64| y;
        let cases: [(Rhs, Direction, f64); 2] = [
            (&riccati, Direction::Up, 1.5),
            (&exp, Direction::Down, -2.0),
        ];
        for (ode, dir, target) in cases {
            struct Of<'a>(Rhs<'a>);
            impl PathOde for Of<'_> {
                fn rhs(&self, x: f64, y: f64) -> f64 {
                    (self.0)(x, y)
                }
                fn switch(&self, _x: f64, _y: f64) -> f64 {
                    1.0
                }
            }
            let ode = Of(ode);
            let mut p = Path::start(&ode, 0.0, 1.0, dir, 1e-3);
            advance(&ode, &mut p, Target::At(target), &settings(1e-10)).unwrap();
            let (x0, x1) = (p.seg.x0, p.seg.x1);
            assert!(x0 != x1);
            for i in 0..=20 {
                let x = target + (x1 - target) * i as f64 / 20.0;
                let mut moved = p;
                let want = advance(&ode, &mut moved, Target::At(x), &settings(1e-10)).unwrap();
                assert_eq!(want.evaluations, 0);
                assert_eq!(moved, p);
                assert_eq!(p.read_inside(dir, x), Some(want.y), "{x}");
            }
            // Beyond the step, or the other way: not a read.
            assert_eq!(p.read_inside(dir, x1 + dir.sign() * 1e-9), None);
            let back = match dir {
                Direction::Up => Direction::Down,
                Direction::Down => Direction::Up,
            };
            assert_eq!(p.read_inside(back, target), None);
            // A restored step reads as the kept one; without its last
            // coefficient (not yet computed) advance computes it.
            let mid = 0.5 * (x0 + x1);
            let restored = Path::from_memory(&p.memory()).unwrap();
            assert_eq!(restored.read_inside(dir, mid), p.read_inside(dir, mid));
            let mut memory = p.memory();
            memory.interpolant = None;
            let partial = Path::from_memory(&memory).unwrap();
            assert_eq!(partial.read_inside(dir, mid), None);
        }
    }

    #[test]
    fn backwards_path() {
        let p = Path::start(&Exp, 0.0, 1.0, Direction::Down, 1e-3);
        let mut p = p;
        let a = advance(&Exp, &mut p, Target::At(-3.0), &settings(1e-13)).unwrap();
        assert!((a.y - (-3f64).exp()).abs() < 1e-12);
    }

    #[test]
    fn dense_output_has_fourth_order() {
        // Halving one step divides the midpoint error by ~2^5.
        let err = |h: f64| {
            let t = dp_step(&Exp, 0.0, 1.0, 1.0, h, Branch::Own);
            (t.seg.at_theta(0.5, 0.0) - (0.5 * h).exp()).abs()
        };
        let ratio = err(0.2) / err(0.1);
        assert!(ratio > 25.0 && ratio < 40.0, "{ratio}");
    }

    #[test]
    fn inverse_fifth_root_is_accurate_over_the_controllers_range() {
        let mut x = 1e-310;
        while x < 1e300 {
            let got = inverse_fifth_root(x);
            let want = x.powf(-0.2);
            if x >= f64::MIN_POSITIVE {
                assert!((got / want - 1.0).abs() < 1e-11, "{x}: {got} vs {want}");
            } else {
                assert!(got >= 1e60, "{x}: {got}");
            }
            x *= 1.37;
        }
        assert_eq!(inverse_fifth_root(32.0), 0.5);
        // Every exponent: a factor 32 in x is exactly a factor 1/2 (the same
        // mantissa, the next q), from the smallest normal to the largest.
        let mut x = f64::MIN_POSITIVE * 1.3;
        while x * 32.0 < f64::MAX {
            assert_eq!(
                inverse_fifth_root(32.0 * x),
                0.5 * inverse_fifth_root(x),
                "{x:e}"
            );
            x *= 2.0;
        }
        assert_eq!(inverse_fifth_root(0.0), 1e60);
        assert_eq!(inverse_fifth_root(f64::NAN), 1.0);
    }

    /// y' = -y^2, y(0) = 1: closed form 1/(1 + x) (nonlinear, so the
    /// interpolant's error has an antisymmetric part).
    struct Riccati;
    impl PathOde for Riccati {
        fn rhs(&self, _x: f64, y: f64) -> f64 {
            -y * y
        }
        fn switch(&self, _x: f64, _y: f64) -> f64 {
            1.0
        }
    }

    #[test]
    fn midpoint_correction_reduces_the_interpolants_error() {
        // The quartic's local error off the midpoint falls as h^5; the
        // correction removes the antisymmetric part of it (here 40-70% of
        // the error at theta = 1/4 and 3/4) and changes nothing at the
        // midpoint and the ends.
        for theta in [0.25, 0.75] {
            let errors = |h: f64| {
                let t = dp_step(&Riccati, 0.0, 1.0, -1.0, h, Branch::Own);
                let mut seg = t.seg;
                let mut n = 0;
                let q = seg.correction(&Riccati, &mut n);
                assert_eq!(n, 1);
                assert_eq!(seg.at_theta(0.5, q), seg.at_theta(0.5, 0.0));
                assert_eq!(seg.at_theta(1.0, q), seg.y1());
                let exact = 1.0 / (1.0 + theta * h);
                (
                    (seg.at_theta(theta, 0.0) - exact).abs(),
                    (seg.at_theta(theta, q) - exact).abs(),
                )
            };
            let (quartic_1, corrected_1) = errors(0.2);
            let (quartic_2, corrected_2) = errors(0.1);
            let ratio = quartic_1 / quartic_2;
            assert!((25.0..45.0).contains(&ratio), "{theta}: {ratio}");
            for (corrected, quartic) in [(corrected_1, quartic_1), (corrected_2, quartic_2)] {
                assert!(
                    corrected < 0.75 * quartic,
                    "{theta}: {corrected} vs {quartic}"
                );
            }
        }
    }

    #[test]
    fn switch_is_located_not_stepped_across() {
        let p = Path::start(&Kink, 0.0, 0.0, Direction::Up, 0.7);
        let mut p = p;
        let a = advance(&Kink, &mut p, Target::At(3.0), &settings(1e-12)).unwrap();
        assert!((a.y - 4.0).abs() < 1e-11, "{}", a.y - 4.0);
        assert!(p.above);
    }

    /// [`Kink`] with its linearization, for the exponential scheme, and
    /// (`branches`) each side's branch continued past the switch: above,
    /// `2(x - 1)` (negative below x = 1); below, 0.
    struct LinearizedKink {
        branches: bool,
    }
    impl LinearizedKink {
        fn above(&self, x: f64, branch: Branch) -> bool {
            match branch {
                Branch::Side(above) if self.branches => above,
                _ => x > 1.0,
            }
        }
    }
    impl PathOde for LinearizedKink {
        fn rhs(&self, x: f64, y: f64) -> f64 {
            self.rhs_on(x, y, Branch::Own)
        }
        fn rhs_on(&self, x: f64, _y: f64, branch: Branch) -> f64 {
            if self.above(x, branch) {
                2.0 * (x - 1.0)
            } else {
                0.0
            }
        }
        fn switch(&self, x: f64, _y: f64) -> f64 {
            x - 1.0
        }
        fn linearize(&self, x: f64, y: f64, branch: Branch) -> Option<Linearized> {
            Some(Linearized {
                lin: Linear {
                    f: self.rhs_on(x, y, branch),
                    dy: 0.0,
                    dx: if self.above(x, branch) { 2.0 } else { 0.0 },
                },
                switch: self.switch(x, y),
                flagged: false,
            })
        }
    }

    #[test]
    fn a_switch_is_located_on_its_sides_branch() {
        // The first step across x = 1 is rejected by its kink; redone on the
        // branch it started on (smooth across the switch), it locates the
        // switch at once, where without the branches the step shrinks
        // towards it over many trials.
        let mut work = [0; 2];
        for (branches, work) in [false, true].into_iter().zip(&mut work) {
            let ode = LinearizedKink { branches };
            let mut p = Path::start(&ode, 0.0, 0.0, Direction::Up, 0.7);
            let a = advance(&ode, &mut p, Target::At(3.0), &settings(1e-12)).unwrap();
            assert!((a.y - 4.0).abs() < 1e-11, "{branches}: {}", a.y - 4.0);
            assert!(p.above);
            *work = a.evaluations;
        }
        println!("evaluations without the branches, with: {work:?}");
        assert!(work[1] * 2 < work[0], "{work:?}");
    }

    /// A move to `level` within `limit` ([`advance_to_level`]), whose guess
    /// must be the one the path's step gives.
    fn to_level<O: PathOde>(ode: &O, p: &mut Path, level: f64, limit: f64, atol: f64) -> Advance {
        let mut guess = None;
        let a = advance_to_level(ode, p, (level, limit, 1e-15), &settings(atol), &mut guess)
            .expect("a move to a level");
        assert_eq!(guess, p.level_guess(), "the guess is the step's");
        a
    }

    #[test]
    fn a_level_is_met_where_the_solution_reaches_it() {
        // y = e^x from (0, 1): y reaches 10 at ln 10, up; 0.5 at ln 0.5, down.
        for (dir, want) in [(Direction::Up, 10.0), (Direction::Down, 0.5)] {
            let mut p = Path::start(&Exp, 0.0, 1.0, dir, 1e-3);
            let a = to_level(&Exp, &mut p, want, 20.0, 1e-12);
            assert!(!a.limited);
            assert_eq!(a.y, want);
            let x = f64::ln(want);
            assert!((a.x - x).abs() < 1e-11, "{dir:?}: {} vs {x}", a.x);
        }
    }

    #[test]
    fn a_level_beyond_the_limit_stops_at_the_limit() {
        for (dir, s) in [(Direction::Up, 1.0), (Direction::Down, -1.0)] {
            let mut p = Path::start(&Exp, 0.0, 1.0, dir, 1e-3);
            let a = to_level(&Exp, &mut p, s * 1e9 + 1.0, 3.0, 1e-12);
            assert!(a.limited);
            assert_eq!(a.x, s * 3.0);
            let y = f64::exp(s * 3.0);
            assert!(
                (a.y - y).abs() < 1e-11 * y.max(1.0),
                "{dir:?}: {} vs {y}",
                a.y
            );
        }
    }

    #[test]
    fn a_level_is_found_to_its_resolution_on_any_series_step() {
        // Series steps of the Ising curve from points anywhere in the loop's
        // range, on their branch and in either direction, some cut by a
        // limit: as for the segments, the field found lies on the step and
        // within the limit, and the series there is within the resolution
        // of the level, or the limit stops the move short of it.
        let model = crate::Model::new(crate::PAPER, crate::Curve::Ising).unwrap();
        let ms = crate::PAPER.ms;
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut cases, mut limited_cases) = (0, 0);
        for i in 0..40_000 {
            let dir = if i % 2 == 0 {
                Direction::Up
            } else {
                Direction::Down
            };
            let s = dir.sign();
            let h0 = 6e5 * uniform() - 3e5;
            let m0 = ms * (1.9 * uniform() - 0.95);
            let tol = [1e-6, 1e-8, 1e-10][i % 3];
            // The point's own branch, as the integration takes it.
            let irreversible = s * model.offset(h0, m0) > 0.0;
            let Some(st) = series::field_step(
                &model,
                (h0, m0),
                dir,
                irreversible,
                tol * ms,
                3e5,
                StepStart {
                    after_series: true,
                    rate: None,
                },
            ) else {
                continue;
            };
            let x1 = h0 + s * st.len;
            let b = series::scaled(&st.y, x1 - h0);
            let seg = Segment::ends_of_series(h0, x1, &b);
            let guess = LevelGuess::of_series(&seg, &b);
            let d = guess.dense(&seg, &b);
            let rise = seg.r[1].abs();
            if rise == 0.0 || rise.is_nan() {
                continue;
            }
            cases += 1;
            let level = seg.r[0] + seg.r[1] * (1e-9 + (1.0 - 1e-9) * uniform());
            let limit = if i % 8 < 4 {
                1e9
            } else {
                s * h0 + st.len * uniform()
            };
            let within = 1e-4 * tol * ms;
            let (x, y, limited) = meet_level(&d, &guess, s, level, limit, within);
            let theta = (x - h0) / (x1 - h0);
            assert!(
                (0.0..=1.0).contains(&theta) && s * x <= limit,
                "case {i}: x = {x}, limit {limit}"
            );
            if limited {
                limited_cases += 1;
                assert_eq!(s * x, limit, "case {i}");
                assert!(s * (y - level) < 0.0, "case {i}: the level is reached");
            } else {
                let miss = (series::eval(&b, theta) - level).abs();
                assert!(
                    miss <= within + 1e-14 * rise,
                    "case {i}: {miss:e} of {within:e}"
                );
            }
        }
        assert!(
            cases > 10_000 && limited_cases > 1000,
            "{cases} {limited_cases}"
        );
    }

    #[test]
    fn a_level_is_found_to_its_resolution_on_any_step() {
        // Steps of every shape the dense output can take (steep and flat
        // ends, interiors bent to non-monotone), in both directions, some
        // cut by a limit inside: the field found lies on the step and within
        // the limit, and either the quintic there is within the resolution of
        // the level, or the level is not reached by the limit, which is then
        // where the move stops.
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut limited_cases = 0;
        for i in 0..40_000 {
            let s = if i % 2 == 0 { 1.0 } else { -1.0 };
            let rise = 1.0 + 10.0 * uniform();
            let bend = if i % 8 < 2 { 10.0 } else { 1.0 };
            let mut coefficient = || bend * rise * (2.0 * uniform() - 1.0);
            let (r3, r4, r5, q) = (coefficient(), coefficient(), coefficient(), coefficient());
            let r = [5.0 * uniform(), s * rise, r3, r4, r5];
            let seg = Segment {
                x0: 2.0 * s,
                x1: 3.0 * s,
                r,
                f1: 0.0,
                q: Some(q),
                end: None,
            };
            let level = r[0] + s * rise * (1e-9 + (1.0 - 1e-9) * uniform());
            let limit = if i % 4 < 2 { 10.0 } else { 2.0 + uniform() };
            let within = 1e-9 * rise;
            let (x, y, limited) =
                seg.meet_level(q, &LevelGuess::of(&seg, q), s, level, limit, within);
            let theta = s * x - 2.0;
            assert!(
                (0.0..=1.0).contains(&theta) && s * x <= limit,
                "case {i}: x = {x}, limit {limit}"
            );
            if limited {
                limited_cases += 1;
                assert_eq!(s * x, limit, "case {i}");
                assert_eq!(y, seg.at_theta(theta, q), "case {i}");
                assert!(s * (y - level) < 0.0, "case {i}: the level is reached");
            } else {
                let miss = (seg.at_theta(theta, q) - level).abs();
                assert!(miss <= within + 1e-14 * rise, "case {i}: {miss:e}");
            }
        }
        assert!(limited_cases > 1000, "{limited_cases}");
    }

    #[test]
    fn reading_a_level_inside_the_kept_step_is_what_advance_returns() {
        // Levels sampled finely, each move continuing the kept path, against
        // one move from the start to each (the same steps, so the same bits).
        let levels: Vec<f64> = (1..=200).map(|i| 1.0 + 0.05 * i as f64).collect();
        let mut fine = Path::start(&Exp, 0.0, 1.0, Direction::Up, 1e-3);
        let mut read = 0;
        for &l in &levels {
            let guess = fine.level_guess().expect("a complete step");
            let got = match fine.read_level_inside(Direction::Up, l, 50.0, 1e-15, &guess) {
                Some(r) => {
                    read += 1;
                    r
                }
                None => {
                    let a = to_level(&Exp, &mut fine, l, 50.0, 1e-10);
                    (a.x, a.y, a.limited)
                }
            };
            let mut p = Path::start(&Exp, 0.0, 1.0, Direction::Up, 1e-3);
            let a = to_level(&Exp, &mut p, l, 50.0, 1e-10);
            assert_eq!(got, (a.x, a.y, a.limited), "level {l}");
            assert!((a.x - l.ln()).abs() < 1e-9, "level {l}: {}", a.x);
        }
        assert!(read > 100, "{read} of {} read inside", levels.len());
    }

    #[test]
    fn non_finite_target_is_refused() {
        let mut p = Path::start(&Exp, 0.0, 1.0, Direction::Up, 1e-3);
        assert!(matches!(
            advance(&Exp, &mut p, Target::At(f64::NAN), &settings(1e-9)),
            Err(PathError::NonFinite(_))
        ));
    }
}

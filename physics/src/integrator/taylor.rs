//! A step of the system's own Taylor series ([`PathOde::series_step`]): its
//! length set by its last terms (no trial, no rejection), ended where the
//! switching function turns, its polynomial the dense output.

use super::exponential::Started;
use super::path::Path;
use super::segment::Segment;
use super::step_control::{Settings, StepBounds, Work};
use super::system::{PathOde, StepStart};
use crate::polynomial;

/// The work of a step of the Taylor series ([`PathOde::series_step`]), in
/// evaluations of `f`: it evaluates the curve once, and the arithmetic of
/// its coefficients and its length costs about as much as fifteen more
/// (measured in docs/performance.md).
pub const SERIES_EVALUATIONS_PER_STEP: u32 = 16;

/// Takes the series step from the end of `p` where the system has one there
/// at least `bounds.min` long, `started` being the linearization at hand
/// after a step of the exponential scheme (its rate tells the series whether
/// its stable step is too short before it expands): whether it took it.
#[inline(always)]
pub(super) fn series_step<O: PathOde>(
    ode: &O,
    p: &mut Path,
    set: &Settings,
    bounds: StepBounds,
    started: Option<&Started>,
    work: &mut Work,
) -> bool {
    let (x, y) = (p.seg.x1, p.seg.y1());
    let start = StepStart {
        after_series: p.series.is_some(),
        rate: started.and_then(Started::rate),
    };
    let Some(st) = ode
        .series_step(x, y, p.above, set.atol, bounds.max, start)
        .filter(|st| st.len >= bounds.min)
    else {
        return false;
    };
    work.evaluations = work.evaluations.saturating_add(SERIES_EVALUATIONS_PER_STEP);
    let mut len = st.len;
    let switch = st.watch.and_then(|g| polynomial::first_rise(&g, len));
    if let Some(d) = switch {
        len = d;
    }
    if len >= bounds.min {
        let x1 = x + p.dir.sign() * len;
        let b = polynomial::scaled(&st.y, x1 - x);
        p.seg = Segment::ends_of_series(x, x1, &b);
        p.series = Some(b);
        p.step = len;
        work.idle_flips = 0;
    }
    if switch.is_some() {
        p.above = !p.above;
    }
    true
}

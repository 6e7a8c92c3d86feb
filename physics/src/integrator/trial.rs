//! A trial step as a scheme makes it and the step control judges it.

use super::segment::Segment;

pub(super) struct Trial {
    pub(super) seg: Segment,
    pub(super) err: f64,
    /// The exponential scheme's own midpoint output (order 4, like the end's
    /// estimate), against which [`judge`] measures its interpolant where the
    /// interpolant's leading error term, `theta^3 (1-theta)^3`, peaks.
    pub(super) mid: f64,
    /// `|h*df/dy| > STIFF_LIMIT`: the midpoint correction, which evaluates
    /// `f` on the interpolant, is then dominated by the interpolant's error
    /// times that factor, not by its shape.
    pub(super) stiff: bool,
    /// The switching function at the end of the step.
    pub(super) g1: f64,
    /// The end point was flagged by the system.
    pub(super) flagged: bool,
}

impl Trial {
    /// A step of the exponential scheme: its segment is the Hermite
    /// interpolant (q part of it, not a correction). Only that scheme keeps
    /// the end's linearization.
    pub(super) fn hermite(&self) -> bool {
        self.seg.end.is_some()
    }
}

/// The step ends on the other side of the switch than it started.
#[inline]
pub(super) fn crosses(above: bool, g1: f64) -> bool {
    (g1 > 0.0) != above && g1 != 0.0
}

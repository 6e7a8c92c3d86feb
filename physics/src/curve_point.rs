//! A normalized anhysteretic curve's value and slope at one point.

/// Value and slope of a normalized curve at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// `f(z)`, in (-1, 1).
    pub value: f64,
    /// `f'(z)`, in [0, max_slope].
    pub slope: f64,
}

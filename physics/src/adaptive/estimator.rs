//! The recursive estimator of the parameters from the prediction error of the
//! compensator's model (docs/adaptive.md, "The estimator"): Gauss-Newton in
//! information form with forgetting towards the prior, estimates moved only
//! in the directions the data determine, bounded per update and kept in the
//! valid parameter set, with a measurement offset estimated beside them.

// Matrix arithmetic reads best by index.
#![allow(clippy::needless_range_loop)]

use super::parameters::{Coordinates, Estimated, PARAMETER_COUNT};
use super::settings::AdaptSettings;
use super::symmetric::{self, Matrix, Vector};
use super::AdaptError;
use crate::anhysteretic::Curve;
use crate::params::{Params, RawParams};
use crate::susceptibility::Model;

/// Estimates of a coupling `alpha*Ms*s/a` beyond this (or beyond the
/// nominal's, when that is larger) are not taken: the susceptibility's
/// denominator `1 - c*alpha*Man'` stays away from zero.
const COUPLING_LIMIT: f64 = 0.99;

/// Prior standard deviation of the measurement offset, as a fraction of the
/// nominal Ms.
const OFFSET_PRIOR: f64 = 0.05;

/// A measurement whose magnitude exceeds this multiple of the estimated Ms
/// is refused: no magnetization lies there, whatever the noise.
pub const MEASUREMENT_LIMIT: f64 = 1.5;

/// The estimator's state. Its unknowns, in this order: the estimated
/// parameters in the coordinates `theta` of [`Coordinates`] (in the order
/// of [`Estimated::ALL`]); where drift is modelled, their rates, as the
/// change over one time constant; where estimated, the measurement offset
/// in units of the nominal Ms. It holds the least-squares fit of all of
/// them, the estimates (the parameters the compensator uses, which follow
/// the fit where the data determine it) and the information matrix of the
/// unknowns in the same units (the inverse of their covariance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimator {
    coords: Coordinates,
    curve: Curve,
    settings: AdaptSettings,
    theta: Vector,
    /// The parameter values of `theta`'s estimates.
    raw: RawParams,
    /// The least-squares fit of the same unknowns to the data in memory,
    /// which the estimates follow where the data determine it.
    fit: Vector,
    information: Matrix,
}

/// The estimator's state as plain data (its nominal parameters, curve and
/// settings are the compensator's, stored with it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorMemory {
    /// The estimates: the estimated parameters' coordinates, then (at the
    /// offset's index of the unknowns, see [`Estimator`]) the offset; the
    /// other entries zero.
    pub theta: [f64; symmetric::MAX],
    /// The least-squares fit of the unknowns; unused entries zero.
    pub fit: [f64; symmetric::MAX],
    /// Their information matrix (row-major, the leading block used).
    pub information: [[f64; symmetric::MAX]; symmetric::MAX],
}

/// What one measurement did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Update {
    /// The measurement minus the prediction, A/m.
    pub residual: f64,
    /// The predicted standard deviation of the residual, A/m.
    pub spread: f64,
    /// The measurement was at a new point of the path (else it only aged
    /// the information).
    pub fresh: bool,
    /// How many directions of the estimates the data determined well enough
    /// to move in.
    pub excited: usize,
    /// The step was shortened by the bound per update.
    pub bounded: bool,
    /// The step was shortened to stay in the valid parameter set.
    pub projected: bool,
}

impl Estimator {
    /// At the nominal parameters with the prior information.
    pub fn new(nominal: &Model, settings: AdaptSettings) -> Estimator {
        let coords = Coordinates::new(nominal.params.raw());
        let mut e = Estimator {
            coords,
            curve: nominal.curve,
            settings,
            theta: [0.0; symmetric::MAX],
            raw: nominal.params.raw(),
            fit: [0.0; symmetric::MAX],
            information: [[0.0; symmetric::MAX]; symmetric::MAX],
        };
        let prior = e.prior();
        for i in 0..symmetric::MAX {
            e.information[i][i] = prior[i];
        }
        e
    }

    /// The estimator with a stored state, checked: finite, the estimates
    /// valid, the information symmetric and positive definite.
    pub fn from_memory(
        nominal: &Model,
        settings: AdaptSettings,
        memory: &EstimatorMemory,
    ) -> Result<Estimator, String> {
        let mut e = Estimator::new(nominal, settings);
        let layout = e.layout();
        let finite = memory
            .theta
            .iter()
            .chain(&memory.fit)
            .all(|x| x.is_finite())
            && memory.information.iter().flatten().all(|x| x.is_finite());
        if !finite {
            return Err("the estimator's state is not finite".into());
        }
        e.theta = memory.theta;
        e.fit = memory.fit;
        e.information = memory.information;
        for i in 0..symmetric::MAX {
            let estimate = i < layout.n || Some(i) == layout.offset;
            if (!estimate && e.theta[i] != 0.0) || (i >= layout.unknowns && e.fit[i] != 0.0) {
                return Err("the estimator's state has more unknowns than its settings".into());
            }
            for j in 0..symmetric::MAX {
                if (i >= layout.unknowns || j >= layout.unknowns) && e.information[i][j] != 0.0 {
                    return Err("the estimator's state has more unknowns than its settings".into());
                }
                if e.information[i][j] != e.information[j][i] {
                    return Err("the estimator's information is not symmetric".into());
                }
            }
        }
        if symmetric::solve(&e.information, &[0.0; symmetric::MAX], layout.unknowns).is_none() {
            return Err("the estimator's information is not positive definite".into());
        }
        if !e.valid(&e.theta) {
            return Err(format!(
                "the stored estimates {} are outside the valid set",
                describe(&e.raw_of(&e.theta))
            ));
        }
        e.raw = e.raw_of(&e.theta);
        Ok(e)
    }

    pub fn memory(&self) -> EstimatorMemory {
        EstimatorMemory {
            theta: self.theta,
            fit: self.fit,
            information: self.information,
        }
    }

    pub fn settings(&self) -> &AdaptSettings {
        &self.settings
    }

    /// `dp/dtheta` of the estimator's coordinate of `p` at the value `x`.
    pub fn jacobian(&self, p: Estimated, x: f64) -> f64 {
        self.coords.jacobian(p, x)
    }

    fn layout(&self) -> Layout {
        Layout::of(&self.settings)
    }

    /// The prior information, a diagonal: the estimates' prior spread
    /// (relative), the rates' (per time constant) and the offset's.
    fn prior(&self) -> Vector {
        let layout = self.layout();
        let mut j = [0.0; symmetric::MAX];
        let level = 1.0 / (self.settings.prior * self.settings.prior);
        let rate = self.settings.drift_rate * self.settings.time_constant;
        for i in 0..layout.n {
            j[i] = level;
            if let Some(r) = layout.rate(i) {
                j[r] = 1.0 / (rate * rate);
            }
        }
        if let Some(o) = layout.offset {
            j[o] = 1.0 / (OFFSET_PRIOR * OFFSET_PRIOR);
        }
        j
    }

    /// The estimated parameters with the nominal values of the others.
    pub fn estimates(&self) -> RawParams {
        self.raw
    }

    fn raw_of(&self, theta: &Vector) -> RawParams {
        let mut raw = *self.coords.nominal();
        for (i, p) in self.settings.parameters.iter().enumerate() {
            p.set_in(&mut raw, self.coords.value(p, theta[i]));
        }
        raw
    }

    /// The model of the estimates (valid: the estimator keeps them so).
    pub fn model(&self) -> Model {
        Model {
            params: Params::new(self.estimates(), self.curve)
                .expect("the estimator keeps its estimates valid"),
            curve: self.curve,
        }
    }

    /// The measurement offset estimated, A/m (0 where it is not estimated).
    pub fn offset(&self) -> f64 {
        match self.layout().offset {
            Some(o) => self.theta[o] * self.coords.nominal().ms,
            None => 0.0,
        }
    }

    /// The rate of each estimated parameter's fit, in its unit per second
    /// (`None` for one not estimated, or where drift is not modelled).
    pub fn rates(&self) -> [Option<f64>; PARAMETER_COUNT] {
        let layout = self.layout();
        let mut out = [None; PARAMETER_COUNT];
        for (i, p) in self.settings.parameters.iter().enumerate() {
            if let Some(r) = layout.rate(i) {
                let per_second = self.fit[r] / self.settings.time_constant;
                out[p as usize] = Some(per_second * self.coords.jacobian(p, p.value_of(&self.raw)));
            }
        }
        out
    }

    /// The standard deviation of each estimated parameter (in its unit),
    /// from the information: `None` for one not estimated.
    pub fn uncertainty(&self) -> [Option<f64>; PARAMETER_COUNT] {
        let n = self.layout().n;
        let (values, v) = symmetric::eigen(&self.parameter_information(&self.information), n);
        let mut out = [None; PARAMETER_COUNT];
        for (i, p) in self.settings.parameters.iter().enumerate() {
            let variance: f64 = (0..n).map(|k| v[i][k] * v[i][k] / values[k]).sum();
            let sd = variance.max(0.0).sqrt();
            out[p as usize] = Some(sd * self.coords.jacobian(p, p.value_of(&self.raw)));
        }
        out
    }

    /// The estimated parameters' information with the other unknowns (rates,
    /// offset) eliminated, the Schur complement: what the data say about the
    /// parameters whatever the others. The leading `n x n` block.
    fn parameter_information(&self, j: &Matrix) -> Matrix {
        let layout = self.layout();
        let (n, m) = (layout.n, layout.unknowns - layout.n);
        let mut c = [[0.0; symmetric::MAX]; symmetric::MAX];
        for r in 0..n {
            c[r][..n].copy_from_slice(&j[r][..n]);
        }
        if m == 0 {
            return c;
        }
        let mut others = [[0.0; symmetric::MAX]; symmetric::MAX];
        for a in 0..m {
            others[a][..m].copy_from_slice(&j[n + a][n..n + m]);
        }
        let factor = symmetric::Cholesky::factor(&others, m)
            .expect("the information stays positive definite");
        for s in 0..n {
            let mut column = [0.0; symmetric::MAX];
            for a in 0..m {
                column[a] = j[n + a][s];
            }
            let x = factor.solve(&column);
            for r in 0..n {
                c[r][s] -= (0..m).map(|a| j[r][n + a] * x[a]).sum::<f64>();
            }
        }
        // Exactly symmetric, for the eigen-decomposition.
        for r in 0..n {
            for s in 0..r {
                let mean = 0.5 * (c[r][s] + c[s][r]);
                c[r][s] = mean;
                c[s][r] = mean;
            }
        }
        c
    }

    /// The standard deviations (relative) of the estimates' eigen-directions
    /// with the directions, best determined first.
    pub fn directions(&self) -> Vec<(f64, Vec<f64>)> {
        let n = self.layout().n;
        let (values, v) = symmetric::eigen(&self.parameter_information(&self.information), n);
        let mut out: Vec<(f64, Vec<f64>)> = (0..n)
            .map(|k| (1.0 / values[k].sqrt(), (0..n).map(|i| v[i][k]).collect()))
            .collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    }

    /// The estimates within their range and the valid parameter set.
    fn valid(&self, theta: &Vector) -> bool {
        for (i, p) in self.settings.parameters.iter().enumerate() {
            if theta[i].abs() > self.bound(p) {
                return false;
            }
        }
        let nominal = self.coords.nominal();
        let raw = self.raw_of(theta);
        if Params::new(raw, self.curve).is_err() {
            return false;
        }
        let coupling = |r: &RawParams| r.alpha * r.ms * self.curve.max_slope() / r.a;
        coupling(&raw) <= COUPLING_LIMIT.max(coupling(nominal))
    }

    /// One measurement `residual = M_meas - M_predicted` (A/m, the
    /// compensator's prediction, which has no offset) with the prediction's
    /// sensitivities `dM/dp` (per unit of each parameter, in the order of
    /// [`Estimated::ALL`]), `dt` seconds after the last one. `fresh`: the
    /// prediction is at a new point of the path (the move that led to it
    /// changed the field); else the measurement adds nothing and only the
    /// information ages. Returns the new estimator; refuses an outlier
    /// (beyond `outlier` predicted standard deviations), changing nothing.
    pub fn update(
        &self,
        residual: f64,
        sensitivity: &[f64; PARAMETER_COUNT],
        fresh: bool,
        dt: f64,
    ) -> Result<(Estimator, Update), AdaptError> {
        let layout = self.layout();
        let (n, unknowns) = (layout.n, layout.unknowns);
        let ms0 = self.coords.nominal().ms;
        let noise = self.settings.noise / ms0;
        let r = noise * noise;
        let mut next = *self;

        // Forgetting towards the prior: information older than the time
        // constant fades, and without new data the covariance tends to the
        // prior's instead of growing without bound.
        let lambda = (-dt / self.settings.time_constant).exp();
        let prior = self.prior();
        for i in 0..unknowns {
            for j in 0..unknowns {
                next.information[i][j] = lambda * self.information[i][j];
            }
            next.information[i][i] += (1.0 - lambda) * prior[i];
        }
        // The drift over the step: the fit's parameters move at their
        // rates, and the information is carried to the new time. Only
        // where the path moves: the estimator's clock runs with the data.
        if fresh && layout.rates {
            next.propagate(dt / self.settings.time_constant);
        }

        // The regressor in the unknowns' coordinates, in units of Ms0.
        let mut psi = [0.0; symmetric::MAX];
        for (i, p) in self.settings.parameters.iter().enumerate() {
            psi[i] = sensitivity[p as usize] * self.coords.jacobian(p, p.value_of(&self.raw)) / ms0;
        }
        if let Some(o) = layout.offset {
            psi[o] = 1.0;
        }
        // The residual of the fit: the compensator's prediction linearized
        // to the fit's parameters, with the fit's offset.
        let mut e = residual / ms0;
        for i in 0..n {
            e -= psi[i] * (next.fit[i] - self.theta[i]);
        }
        if let Some(o) = layout.offset {
            e -= next.fit[o];
        }
        // The residual against its predicted spread.
        let p_psi = symmetric::solve(&next.information, &psi, unknowns)
            .expect("the information stays positive definite");
        let spread2 = r + (0..unknowns).map(|i| psi[i] * p_psi[i]).sum::<f64>();
        let spread = spread2.sqrt() * ms0;
        // (A NaN residual is refused too.)
        if e.is_nan() || e.abs() > self.settings.outlier * spread2.sqrt() {
            return Err(AdaptError::Outlier {
                residual: e * ms0,
                spread,
                limit: self.settings.outlier,
            });
        }
        let mut update = Update {
            residual,
            spread,
            fresh,
            ..Update::default()
        };
        if !fresh {
            return Ok((next, update));
        }

        // Recursive least squares of every unknown: the fit.
        for i in 0..unknowns {
            for j in 0..unknowns {
                next.information[i][j] += psi[i] * psi[j] / r;
            }
        }
        // The gain J_new^-1 psi / r = J^-1 psi / (r + psi^T J^-1 psi)
        // (Sherman and Morrison), from the spread's.
        let shrink = 1.0 / spread2;
        for i in 0..unknowns {
            next.fit[i] += p_psi[i] * shrink * e;
        }
        next.clamp_fit();
        if let Some(o) = layout.offset {
            next.theta[o] = next.fit[o];
        }

        // The estimates follow the fit in the directions where it is known
        // to within the resolution, or where it lies significantly away
        // from them; elsewhere they stay.
        let (values, v) = symmetric::eigen(&next.parameter_information(&next.information), n);
        let threshold = 1.0 / (self.settings.resolution * self.settings.resolution);
        let mut step = [0.0; symmetric::MAX];
        for k in 0..n {
            let along: f64 = (0..n)
                .map(|i| v[i][k] * (next.fit[i] - self.theta[i]))
                .sum();
            let determined = values[k] >= threshold;
            let significant = along.abs() * values[k].sqrt() > self.settings.significance;
            if determined || significant {
                update.excited += 1;
                for (i, s) in step.iter_mut().enumerate().take(n) {
                    *s += v[i][k] * along;
                }
            }
        }
        let largest = step[..n].iter().fold(0.0f64, |m, s| m.max(s.abs()));
        if largest < self.settings.min_step {
            // Too small a change to set the compensator's model for (which
            // restarts its path): the estimates stay until the fit has moved
            // further from them.
            return Ok((next, update));
        }
        if largest > self.settings.max_step {
            update.bounded = true;
            let shrink = self.settings.max_step / largest;
            for s in step.iter_mut().take(n) {
                *s *= shrink;
            }
        }
        let mut theta = next.theta;
        for i in 0..n {
            theta[i] += step[i];
        }
        if !self.valid(&theta) {
            // The longest part of the step that stays valid (the present
            // estimates are).
            update.projected = true;
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                let mut t = next.theta;
                for i in 0..n {
                    t[i] += mid * step[i];
                }
                if self.valid(&t) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            theta = next.theta;
            for i in 0..n {
                theta[i] += lo * step[i];
            }
        }
        next.theta = theta;
        next.raw = self.raw_of(&theta);
        Ok((next, update))
    }

    /// The drift model over `h` time constants: `theta(t + h) = theta(t) +
    /// h*rate`, the fit moved so and the information carried to the new
    /// time, `J <- F^-T J F^-1` with `F` that transition.
    fn propagate(&mut self, h: f64) {
        let layout = self.layout();
        let (n, unknowns) = (layout.n, layout.unknowns);
        for i in 0..n {
            self.fit[i] += h * self.fit[n + i];
        }
        // F^-1 = I - h E, E the map from the rates to the parameters:
        // first J F^-1 (columns), then F^-T of that (rows).
        let j = &mut self.information;
        for row in j.iter_mut().take(unknowns) {
            for b in n..2 * n {
                row[b] -= h * row[b - n];
            }
        }
        for a in n..2 * n {
            for b in 0..unknowns {
                j[a][b] -= h * j[a - n][b];
            }
        }
        // Exactly symmetric, as the stored state must be.
        for a in 0..unknowns {
            for b in 0..a {
                j[a][b] = j[b][a];
            }
        }
    }

    /// The fit's parameters within their range (a direction the data do
    /// not determine would otherwise wander with the noise).
    fn clamp_fit(&mut self) {
        for (i, p) in self.settings.parameters.iter().enumerate() {
            let bound = self.bound(p);
            self.fit[i] = self.fit[i].clamp(-bound, bound);
        }
    }

    /// The largest |theta| of a parameter: the range (see
    /// [`AdaptSettings::range`]).
    fn bound(&self, p: Estimated) -> f64 {
        match p {
            Estimated::Ms | Estimated::A | Estimated::K => (1.0 + self.settings.range).ln(),
            Estimated::Alpha | Estimated::C => self.settings.range,
        }
    }
}

/// Where the unknowns lie in the estimator's vectors.
#[derive(Debug, Clone, Copy)]
struct Layout {
    /// The estimated parameters: indices `0..n`.
    n: usize,
    /// Their rates follow at `n..2n`.
    rates: bool,
    offset: Option<usize>,
    unknowns: usize,
}

impl Layout {
    fn of(settings: &AdaptSettings) -> Layout {
        let n = settings.parameters.len();
        let end = if settings.drift { 2 * n } else { n };
        Layout {
            n,
            rates: settings.drift,
            offset: settings.offset.then_some(end),
            unknowns: end + usize::from(settings.offset),
        }
    }

    fn rate(&self, i: usize) -> Option<usize> {
        self.rates.then_some(self.n + i)
    }
}

/// The parameter values, as a message lists them.
pub(super) fn describe(raw: &RawParams) -> String {
    format!(
        "Ms = {}, a = {}, alpha = {}, k = {}, c = {}",
        raw.ms, raw.a, raw.alpha, raw.k, raw.c
    )
}

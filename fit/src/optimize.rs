//! The fit driver: screening of starting points, then bounded Levenberg-Marquardt
//! (the `levenberg-marquardt` crate on nalgebra) from the best few, in the
//! transformed coordinates of [`Coordinates`].

use crate::data::Loop;
use crate::estimate::starting_points;
use crate::simulate::{nrms, simulate_loop, Coordinates, Target, FIT_TOLERANCE};
use ja_physics::{Curve, Model, RawParams, DEFAULT_TOLERANCE};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn};
use std::fmt;
use std::time::{Duration, Instant};

/// What to fit and how hard to try.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// The curve family (see [`crate::simulate::Coordinates`]).
    pub curve: Curve,
    /// Fixed Ms, A/m; `None` fits it.
    pub fixed_ms: Option<f64>,
    /// Number of starting points the least-squares fit is run from.
    pub restarts: usize,
    /// Integrator tolerance during the search.
    pub tolerance: f64,
    /// Largest number of residual evaluations of one least-squares run.
    pub max_evaluations: usize,
}

/// Default number of starting points: 4, or 10 for the anisotropic family,
/// whose loops depend on beta (and t) in ways the loop features do not tell
/// apart (the M130-27s steel's mixed minimum is found from the 5th-10th best
/// screened start).
pub fn default_restarts(curve: Curve) -> usize {
    match curve {
        Curve::Anisotropic { .. } => 10,
        _ => 4,
    }
}

impl FitOptions {
    pub fn new(curve: Curve) -> FitOptions {
        FitOptions {
            curve,
            fixed_ms: None,
            restarts: default_restarts(curve),
            tolerance: FIT_TOLERANCE,
            max_evaluations: 400,
        }
    }
}

/// Where the fit is, for a progress display.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// 0 while screening starting points, then 1..=runs.
    pub run: usize,
    pub runs: usize,
    /// Residual evaluations (loop simulations of all loops) so far.
    pub evaluations: usize,
    /// Best cost so far as an RMS over loops of their normalized RMS errors.
    pub best: f64,
    pub elapsed: Duration,
}

/// Result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    pub params: RawParams,
    /// The fitted curve (with its beta and t if anisotropic).
    pub curve: Curve,
    /// Ms was fixed, not fitted.
    pub ms_fixed: bool,
    /// Normalized RMS error of each loop at [`DEFAULT_TOLERANCE`].
    pub nrms: Vec<f64>,
    /// RMS of `M_fit - M_data` over all samples, over max|M_data| of all loops.
    pub nrms_overall: f64,
    /// Simulated M of each loop (second pass) at [`DEFAULT_TOLERANCE`].
    pub fitted: Vec<Vec<f64>>,
    pub evaluations: usize,
    pub seconds: f64,
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq)]
pub enum FitError {
    NoLoops,
    /// The model could not be simulated at any starting point.
    NoStart,
    /// The final parameters could not be simulated at the default tolerance.
    Final(String),
}

impl fmt::Display for FitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FitError::NoLoops => write!(f, "no loops to fit"),
            FitError::NoStart => write!(
                f,
                "the model could not be simulated from any starting point estimated from the data"
            ),
            FitError::Final(e) => write!(f, "the fitted model cannot be simulated: {e}"),
        }
    }
}

impl std::error::Error for FitError {}

fn cost(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// The least-squares problem for the `levenberg-marquardt` crate. It keeps the
/// residuals of the current point (computed once in `set_params`, reused by
/// the finite-difference Jacobian) and the best point seen.
struct Problem<'a, 'p> {
    target: &'a Target<'a>,
    x: DVector<f64>,
    r: Option<Vec<f64>>,
    best: (f64, DVector<f64>),
    evaluations: usize,
    /// Evaluations made by the Jacobian (which only has `&self`).
    jac_evaluations: std::cell::Cell<usize>,
    penalty: f64,
    progress: &'p mut dyn FnMut(usize, f64),
}

/// Forward-difference step in the coordinates (relative for the log ones).
const FD_STEP: f64 = 1e-4;

impl Problem<'_, '_> {
    fn eval(&mut self) {
        self.evaluations += 1;
        let total = self.evaluations + self.jac_evaluations.get();
        self.r = self.target.residuals(self.x.as_slice());
        if let Some(r) = &self.r {
            let c = cost(r);
            if c < self.best.0 {
                self.best = (c, self.x.clone());
            }
        }
        (self.progress)(total, self.best.0);
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
        self.eval();
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        // A point that cannot be simulated gets a cost far above any real one,
        // so the step is rejected rather than ending the run.
        Some(match &self.r {
            Some(r) => DVector::from_column_slice(r),
            None => DVector::from_element(self.target.len(), self.penalty),
        })
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let base = self.r.as_ref()?;
        let n = self.x.len();
        let m = base.len();
        let mut jac = DMatrix::zeros(m, n);
        let x0: Vec<f64> = self.x.iter().copied().collect();
        for j in 0..n {
            for step in [FD_STEP, -FD_STEP] {
                let mut x = x0.clone();
                x[j] += step;
                self.jac_evaluations.set(self.jac_evaluations.get() + 1);
                if let Some(r) = self.target.residuals(&x) {
                    for i in 0..m {
                        jac[(i, j)] = (r[i] - base[i]) / step;
                    }
                    break;
                }
            }
        }
        Some(jac)
    }
}

/// The curves a family contains, whose fits the family's search starts
/// from: the anisotropic curve contains the Langevin one (beta = 0, bit for
/// bit); the mixed one contains the anisotropic one (t = 1, and through it
/// Langevin) and, as its easy-axis limit, the Ising one (beta -> +inf).
pub fn contained(curve: Curve) -> Vec<Curve> {
    match curve {
        Curve::Anisotropic { t, .. } if t < 1.0 => {
            vec![crate::simulate::anisotropic_family(false), Curve::Ising]
        }
        Curve::Anisotropic { .. } => vec![Curve::Langevin],
        _ => Vec::new(),
    }
}

/// The fitted curve of a contained family as a curve of the containing
/// one: the same curve, or for Ising the anisotropic curve at the largest
/// beta the search evaluates (which equals it far below any fit error).
fn within(curve: Curve) -> Curve {
    match curve {
        Curve::Langevin => Curve::Anisotropic { beta: 0.0, t: 1.0 },
        Curve::Ising => Curve::Anisotropic {
            beta: crate::simulate::BETA_MAX,
            t: 1.0,
        },
        other => other,
    }
}

/// The objective of a result: the sum over loops of their squared NRMS.
pub fn objective(result: &FitResult) -> f64 {
    result.nrms.iter().map(|e| e * e).sum()
}

/// Fits one parameter set to all `loops`. `progress` is called after every
/// residual evaluation.
///
/// A family that contains others ([`contained`]) is never fitted worse
/// than they are: each contained family is fitted first (with the same
/// options), its optimum is one more start of the containing family's
/// search, and the best of the results by the objective (at the default
/// tolerance, each contained optimum evaluated as a curve of the containing
/// family: `K_an = 0`, `t = 1` or the Ising limit) is returned.
pub fn fit(
    loops: &[Loop],
    opts: &FitOptions,
    progress: &mut dyn FnMut(&Progress),
) -> Result<FitResult, FitError> {
    let inner_curves = contained(opts.curve);
    if inner_curves.is_empty() {
        return fit_from(loops, opts, &[], progress);
    }
    let mut inner = Vec::with_capacity(inner_curves.len());
    for curve in inner_curves {
        let inner_opts = FitOptions {
            curve,
            ..opts.clone()
        };
        let fitted = fit(loops, &inner_opts, progress)?;
        let curve = within(fitted.curve);
        let mut as_family = if curve == fitted.curve {
            fitted.clone()
        } else {
            evaluate(loops, fitted.params, curve).map_err(FitError::Final)?
        };
        as_family.curve = curve;
        as_family.ms_fixed = fitted.ms_fixed;
        as_family.evaluations = fitted.evaluations;
        as_family.seconds = fitted.seconds;
        inner.push(as_family);
    }
    let extra: Vec<(RawParams, Curve)> = inner.iter().map(|r| (r.params, r.curve)).collect();
    let outer = fit_from(loops, opts, &extra, progress)?;
    let evaluations = outer.evaluations + inner.iter().map(|r| r.evaluations).sum::<usize>();
    let seconds = outer.seconds + inner.iter().map(|r| r.seconds).sum::<f64>();
    let mut best = outer;
    for r in inner {
        if objective(&r) < objective(&best) {
            best = r;
        }
    }
    best.evaluations = evaluations;
    best.seconds = seconds;
    Ok(best)
}

/// [`fit`] of one family, with extra starts (parameter sets and curves of
/// the family) besides the screened ones.
fn fit_from(
    loops: &[Loop],
    opts: &FitOptions,
    extra: &[(RawParams, Curve)],
    progress: &mut dyn FnMut(&Progress),
) -> Result<FitResult, FitError> {
    if loops.is_empty() {
        return Err(FitError::NoLoops);
    }
    let t0 = Instant::now();
    let coords = Coordinates {
        curve: opts.curve,
        fixed_ms: opts.fixed_ms,
    };
    let target = Target::new(loops, coords, opts.tolerance);
    let nloops = loops.len() as f64;
    let runs = opts.restarts.max(1);
    let mut evaluations = 0usize;
    let mut best_overall = f64::INFINITY;

    // Screening: one evaluation per candidate; keep the best distinct ones.
    let mut scored: Vec<(f64, Vec<f64>)> = Vec::new();
    for (p, curve) in starting_points(loops, &coords) {
        let x = coords.from_start(&p, curve);
        evaluations += 1;
        if let Some(r) = target.residuals(&x) {
            let c = cost(&r);
            best_overall = best_overall.min(c);
            scored.push((c, x));
        }
        progress(&Progress {
            run: 0,
            runs,
            evaluations,
            best: (best_overall / nloops).sqrt(),
            elapsed: t0.elapsed(),
        });
    }
    if scored.is_empty() {
        return Err(FitError::NoStart);
    }
    scored.sort_by(|p, q| p.0.total_cmp(&q.0));
    let mut starts: Vec<Vec<f64>> = Vec::new();
    for (_, x) in &scored {
        // Distinct: differ by more than 10% in some parameter.
        let far = starts
            .iter()
            .all(|s| s.iter().zip(x).any(|(u, v)| (u - v).abs() > 0.1));
        if far {
            starts.push(x.clone());
        }
        if starts.len() == runs {
            break;
        }
    }
    for (p, curve) in extra {
        starts.push(coords.from_start(p, *curve));
    }

    let lm = LevenbergMarquardt::new()
        .with_ftol(1e-10)
        .with_xtol(1e-10)
        .with_gtol(1e-12)
        .with_patience(opts.max_evaluations.div_ceil(coords.dim() + 1).max(1));
    let mut best: Option<(f64, Vec<f64>)> = None;
    let penalty = 10.0 / (target.len() as f64).sqrt();
    for (i, x0) in starts.iter().enumerate() {
        let base_evals = evaluations;
        let best_before = best_overall;
        let mut cb = |e: usize, c: f64| {
            progress(&Progress {
                run: i + 1,
                runs: starts.len(),
                evaluations: base_evals + e,
                best: (best_before.min(c) / nloops).sqrt(),
                elapsed: t0.elapsed(),
            })
        };
        let mut problem = Problem {
            target: &target,
            x: DVector::from_column_slice(x0),
            r: None,
            best: (f64::INFINITY, DVector::from_column_slice(x0)),
            evaluations: 0,
            jac_evaluations: std::cell::Cell::new(0),
            penalty,
            progress: &mut cb,
        };
        let x = problem.x.clone();
        problem.set_params(&x);
        let (problem, _report) = lm.minimize(problem);
        evaluations += problem.evaluations + problem.jac_evaluations.get();
        let (c, x) = problem.best;
        best_overall = best_overall.min(c);
        if best.as_ref().is_none_or(|b| c < b.0) {
            best = Some((c, x.iter().copied().collect()));
        }
    }
    let Some((_, x)) = best else {
        return Err(FitError::NoStart);
    };
    let params = coords.to_raw(&x);
    let mut result = evaluate(loops, params, coords.curve_at(&x)).map_err(FitError::Final)?;
    result.ms_fixed = opts.fixed_ms.is_some();
    result.evaluations = evaluations;
    result.seconds = t0.elapsed().as_secs_f64();
    Ok(result)
}

/// Errors of a parameter set on the loops at [`DEFAULT_TOLERANCE`].
pub fn evaluate(loops: &[Loop], params: RawParams, curve: Curve) -> Result<FitResult, String> {
    let model = Model::new(params, curve).map_err(|e| e.to_string())?;
    let mut fitted = Vec::with_capacity(loops.len());
    let mut errs = Vec::with_capacity(loops.len());
    let (mut ss, mut n, mut scale) = (0.0, 0usize, 0.0f64);
    for l in loops {
        let m = simulate_loop(model, DEFAULT_TOLERANCE, &l.h).map_err(|e| e.to_string())?;
        errs.push(nrms(l, &m));
        ss +=
            l.m.iter()
                .zip(&m)
                .map(|(d, f)| (f - d) * (f - d))
                .sum::<f64>();
        n += l.m.len();
        scale = scale.max(l.m_scale());
        fitted.push(m);
    }
    Ok(FitResult {
        params,
        curve,
        ms_fixed: false,
        nrms: errs,
        nrms_overall: (ss / n.max(1) as f64).sqrt() / scale,
        fitted,
        evaluations: 0,
        seconds: 0.0,
    })
}

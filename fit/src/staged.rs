//! The fit of static, temperature and dynamic parameters, in stages
//! (docs/ja-fit.md, "Dynamic, temperature and flux-driven fits").
//!
//! 1. **static**: the five parameters (and the anisotropic curve's),
//!    independent of temperature, from the screened starting points of
//!    [`crate::estimate`], Levenberg-Marquardt from the best few;
//! 2. **+ temperature**: each static parameter linear in T (its values at
//!    the data's lowest and highest temperature), from the static optimum;
//! 3. **+ each dynamic term** in turn (`eddy`: k_e; `relaxation`: k_2 and
//!    tau; `excess`: k_x), each started from a linear least-squares fit of
//!    its coefficients to what the previous stage leaves (the dynamic field
//!    is linear in them; the relaxation time from a grid), then all
//!    parameters together;
//! 4. **+ temperature of the dynamic field** (sigma_T, k_exc_T), if asked;
//! 5. **+ energy**: the loops' energies in the objective, if asked.
//!
//! Each stage's optimum is kept, so the contribution of each term can be
//! read off the stages.
//!
//! **Residuals**: per loop and sample the response's error times the loop's
//! weight ([`Prepared::weight`]: the squares of a loop sum to its squared
//! normalized error), and with an energy weight `w_E` one more per loop,
//! `w_E (E_fit - E_data)/|E_data|`.
//!
//! **Jacobian**: a loop's response depends on the fitted coordinates only
//! through its local coordinates at its temperature (at most 7 static ones
//! and 4 dynamic ones), so it is the product of the response's derivatives
//! by the local coordinates (forward differences: one simulation per static
//! coordinate; for a flux-driven loop the dynamic coordinates cost no
//! simulation, the static part being unchanged) and the local coordinates'
//! derivatives by the fitted ones (cheap, once per temperature). Loops are
//! simulated on all the machine's cores.

use crate::data::Loop;
use crate::estimate::starting_points;
use crate::material::{Drive, Material};
use crate::parametrize::{Law, Mode, Parametrization, Slot};
use crate::predict::{Local, Prepared};
use crate::simulate::Coordinates;
use ja_physics::dynamic::{EddyGeometry, Losses};
use ja_physics::{Curve, DEFAULT_TOLERANCE};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn};
use std::collections::HashMap;
use std::time::Instant;

/// A term of the dynamic field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Term {
    /// The classical eddy-current field `k_e dB/dt`.
    Eddy,
    /// The relaxation: `G(s) = (k_e s + k_2 s^2)/(1 + tau s)`.
    Relaxation,
    /// The excess field `k_x |dB/dt|^(1/2) sign(dB/dt)`.
    Excess,
}

impl Term {
    pub fn name(self) -> &'static str {
        match self {
            Term::Eddy => "eddy",
            Term::Relaxation => "relaxation",
            Term::Excess => "excess",
        }
    }

    fn slots(self) -> &'static [Slot] {
        match self {
            Term::Eddy => &[Slot::Eddy],
            Term::Relaxation => &[Slot::Second, Slot::Tau],
            Term::Excess => &[Slot::Excess],
        }
    }
}

/// What to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct StagedOptions {
    pub drive: Drive,
    /// The curve family (see [`Coordinates`]).
    pub curve: Curve,
    pub fixed_ms: Option<f64>,
    /// Fit the static parameters' temperature coefficients.
    pub temperature: bool,
    /// The dynamic terms, in the order they are added.
    pub terms: Vec<Term>,
    /// Fit the temperature coefficients of k_e and k_x too.
    pub dynamic_temperature: bool,
    /// The weight of the loops' energies (0: not in the objective).
    pub energy_weight: f64,
    pub law: Law,
    pub eddy_size: f64,
    pub geometry: EddyGeometry,
    /// Starting points the static stage runs Levenberg-Marquardt from.
    pub restarts: usize,
    /// Integrator tolerance of the search.
    pub tolerance: f64,
    /// Largest number of residual evaluations of one stage.
    pub max_evaluations: usize,
    /// Threads the loops are simulated on.
    pub threads: usize,
    /// The static stage screens its starting points and runs its restarts
    /// on at most this many loops (evenly spread), then refines the best on
    /// all of them.
    pub search_loops: usize,
}

impl StagedOptions {
    pub fn new(drive: Drive, curve: Curve) -> StagedOptions {
        StagedOptions {
            drive,
            curve,
            fixed_ms: None,
            temperature: false,
            terms: Vec::new(),
            dynamic_temperature: false,
            energy_weight: 0.0,
            law: Law::Linear,
            eddy_size: crate::material::DEFAULT_EDDY_SIZE,
            geometry: crate::material::DEFAULT_GEOMETRY,
            restarts: 4,
            tolerance: crate::simulate::FIT_TOLERANCE,
            max_evaluations: 120,
            threads: default_threads(),
            search_loops: 400,
        }
    }
}

/// The machine's cores.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// One stage's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    /// What the stage adds (`static`, `+ temperature`, `+ eddy`, ...).
    pub name: String,
    pub parametrization: Parametrization,
    pub x: Vec<f64>,
    /// Its objective on the fitted loops (at the search tolerance).
    pub cost: f64,
    /// Residual evaluations (simulations of every loop) and Jacobians.
    pub evaluations: usize,
    pub jacobians: usize,
    pub seconds: f64,
    pub energy_weight: f64,
}

impl Stage {
    /// Number of fitted parameters.
    pub fn parameters(&self) -> usize {
        self.x.len()
    }

    /// The model at a temperature.
    pub fn local(&self, t: Option<f64>) -> Result<Local, String> {
        self.parametrization.local(&self.x, t)
    }

    /// The material (linear law only).
    pub fn material(&self) -> Result<Material, String> {
        self.parametrization.material(&self.x)
    }
}

/// The objective of a set of prepared loops under one parametrization.
pub struct Target<'a> {
    pub loops: &'a [Prepared],
    pub param: &'a Parametrization,
    pub tol: f64,
    pub energy_weight: f64,
    pub threads: usize,
}

/// A loop's response at the current point: its static part (separable
/// loops) and the whole.
#[derive(Debug, Clone)]
struct LoopEval {
    static_part: Vec<f64>,
    prediction: Vec<f64>,
    local: Local,
}

/// Maps `f` over `items` on `threads` threads, in order.
pub fn par_map<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    f: &(dyn Fn(&T) -> R + Sync),
) -> Vec<R> {
    let threads = threads.clamp(1, items.len().max(1));
    if threads == 1 {
        return items.iter().map(f).collect();
    }
    let chunk = items.len().div_ceil(threads);
    std::thread::scope(|scope| {
        let handles: Vec<_> = items
            .chunks(chunk)
            .map(|part| scope.spawn(move || part.iter().map(f).collect::<Vec<R>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| match h.join() {
                Ok(v) => v,
                Err(panic) => std::panic::resume_unwind(panic),
            })
            .collect()
    })
}

/// A key for a temperature (or none).
fn key(t: Option<f64>) -> u64 {
    t.map_or(u64::MAX, f64::to_bits)
}

/// Rounds of Levenberg-Marquardt a stage runs at most, each from the last
/// one's best point, and the relative gain of the objective below which it
/// stops.
const POLISH_ROUNDS: usize = 6;
const POLISH_GAIN: f64 = 1e-3;

/// The start of a dynamic coefficient whose linear estimate is zero, in
/// units of its natural size.
const SMALL_START: f64 = 0.02;

/// Forward-difference step in the local coordinates.
const LOCAL_STEP: f64 = 1e-4;
/// Central-difference step of the local coordinates by the fitted ones.
const MAP_STEP: f64 = 1e-6;

impl Target<'_> {
    /// Residuals per loop: its samples, and one for the energy if weighted.
    fn rows_of(&self, l: &Prepared) -> usize {
        l.len() + usize::from(self.energy_weight > 0.0)
    }

    pub fn rows(&self) -> usize {
        self.loops.iter().map(|l| self.rows_of(l)).sum()
    }

    /// The model at each distinct temperature of the loops.
    fn locals(&self, x: &[f64]) -> Option<HashMap<u64, Local>> {
        let mut out = HashMap::new();
        for l in self.loops {
            let k = key(l.temperature);
            if let std::collections::hash_map::Entry::Vacant(e) = out.entry(k) {
                e.insert(self.param.local(x, l.temperature).ok()?);
            }
        }
        Some(out)
    }

    fn eval_loop(&self, l: &Prepared, local: Local) -> Option<LoopEval> {
        let (model, losses) = local;
        let (static_part, prediction) = if l.separable() {
            let s = l.static_part(model, self.tol).ok()?;
            let mut p = s.clone();
            for (v, d) in p.iter_mut().zip(l.dynamic_part(&losses)) {
                *v += d;
            }
            (s, p)
        } else {
            (Vec::new(), l.predict(&local, self.tol).ok()?)
        };
        prediction
            .iter()
            .all(|v| v.is_finite())
            .then_some(LoopEval {
                static_part,
                prediction,
                local,
            })
    }

    fn residuals_of(&self, l: &Prepared, prediction: &[f64], out: &mut Vec<f64>) {
        for (p, d) in prediction.iter().zip(&l.target) {
            out.push((p - d) * l.weight);
        }
        if self.energy_weight > 0.0 {
            out.push(self.energy_weight * (l.energy_of(prediction) - l.energy) / l.energy.abs());
        }
    }

    /// The responses at `x`, with the residuals.
    fn evaluate(&self, x: &[f64]) -> Option<(Vec<f64>, Vec<LoopEval>)> {
        let locals = self.locals(x)?;
        let evals: Vec<Option<LoopEval>> = par_map(self.loops, self.threads, &|l| {
            self.eval_loop(l, locals[&key(l.temperature)])
        });
        let evals: Vec<LoopEval> = evals.into_iter().collect::<Option<_>>()?;
        let mut r = Vec::with_capacity(self.rows());
        for (l, e) in self.loops.iter().zip(&evals) {
            self.residuals_of(l, &e.prediction, &mut r);
        }
        Some((r, evals))
    }

    /// The residuals at `x`; `None` where a loop cannot be simulated.
    pub fn residuals(&self, x: &[f64]) -> Option<Vec<f64>> {
        self.evaluate(x).map(|(r, _)| r)
    }

    /// d(local coordinates)/d(fitted coordinates) at each temperature.
    fn local_maps(&self, x: &[f64]) -> Option<HashMap<u64, DMatrix<f64>>> {
        let mut out = HashMap::new();
        let ns = self.param.slots.len();
        for l in self.loops {
            let k = key(l.temperature);
            if out.contains_key(&k) {
                continue;
            }
            let mut m = DMatrix::zeros(ns, x.len());
            let at = |j: usize, step: f64| {
                let mut y = x.to_vec();
                y[j] += step;
                self.param.theta_at(&y, l.temperature).ok()
            };
            let here = self.param.theta_at(x, l.temperature).ok()?;
            for j in 0..x.len() {
                // Central where both sides are valid, else one-sided (a
                // coefficient at zero).
                let (tp, tm, width) = match (at(j, MAP_STEP), at(j, -MAP_STEP)) {
                    (Some(p), Some(q)) => (p, q, 2.0 * MAP_STEP),
                    (Some(p), None) => (p, here.clone(), MAP_STEP),
                    (None, Some(q)) => (here.clone(), q, MAP_STEP),
                    (None, None) => continue,
                };
                for i in 0..ns {
                    let d = (tp[i] - tm[i]) / width;
                    m[(i, j)] = if d.is_finite() { d } else { 0.0 };
                }
            }
            out.insert(k, m);
        }
        Some(out)
    }

    /// The derivatives of a loop's residual rows by its local coordinates.
    fn local_jacobian(&self, l: &Prepared, e: &LoopEval) -> DMatrix<f64> {
        let rows = self.rows_of(l);
        let ns = self.param.slots.len();
        let mut d = DMatrix::zeros(rows, ns);
        let theta: Vec<f64> = self
            .param
            .theta_of(&e.local)
            .into_iter()
            .map(|v| v.unwrap_or(-40.0))
            .collect();
        let mut base = Vec::with_capacity(rows);
        self.residuals_of(l, &e.prediction, &mut base);
        for (j, (slot, mode)) in self.param.slots.iter().enumerate() {
            if matches!(mode, Mode::Fixed(_)) {
                continue;
            }
            for step in [LOCAL_STEP, -LOCAL_STEP] {
                let mut t = theta.clone();
                t[j] += step;
                let Ok(local) = self.param.from_theta(&t) else {
                    continue;
                };
                let prediction = if l.separable() && !slot.is_static() {
                    let mut p = e.static_part.clone();
                    for (v, q) in p.iter_mut().zip(l.dynamic_part(&local.1)) {
                        *v += q;
                    }
                    Some(p)
                } else {
                    l.predict(&local, self.tol).ok()
                };
                let Some(p) = prediction else { continue };
                let mut r = Vec::with_capacity(rows);
                self.residuals_of(l, &p, &mut r);
                if r.iter().all(|v| v.is_finite()) {
                    for i in 0..rows {
                        d[(i, j)] = (r[i] - base[i]) / step;
                    }
                    break;
                }
            }
        }
        d
    }

    /// The Jacobian of the residuals at `x`, where `evals` are the responses.
    fn jacobian(&self, x: &[f64], evals: &[LoopEval]) -> Option<DMatrix<f64>> {
        let maps = self.local_maps(x)?;
        let pairs: Vec<(&Prepared, &LoopEval)> = self.loops.iter().zip(evals).collect();
        let blocks: Vec<DMatrix<f64>> = par_map(&pairs, self.threads, &|(l, e)| {
            self.local_jacobian(l, e) * &maps[&key(l.temperature)]
        });
        let mut jac = DMatrix::zeros(self.rows(), x.len());
        let mut row = 0;
        for b in blocks {
            jac.rows_mut(row, b.nrows()).copy_from(&b);
            row += b.nrows();
        }
        Some(jac)
    }
}

fn cost(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// The least-squares problem for the `levenberg-marquardt` crate, keeping
/// the responses of the current point for the Jacobian and the best point.
struct Problem<'a, 'b> {
    target: &'a Target<'b>,
    x: DVector<f64>,
    current: Option<(Vec<f64>, Vec<LoopEval>)>,
    best: (f64, Vec<f64>),
    evaluations: usize,
    jacobians: std::cell::Cell<usize>,
    penalty: f64,
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
        self.evaluations += 1;
        self.current = self.target.evaluate(self.x.as_slice());
        if std::env::var_os("JA_FIT_DEBUG").is_some() {
            eprintln!(
                "  eval {}: cost {:?} at {:?}",
                self.evaluations,
                self.current.as_ref().map(|(r, _)| cost(r)),
                self.x.as_slice()
            );
        }
        if let Some((r, _)) = &self.current {
            let c = cost(r);
            if c < self.best.0 {
                self.best = (c, self.x.iter().copied().collect());
            }
        }
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(match &self.current {
            Some((r, _)) => DVector::from_column_slice(r),
            None => DVector::from_element(self.target.rows(), self.penalty),
        })
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let (_, evals) = self.current.as_ref()?;
        self.jacobians.set(self.jacobians.get() + 1);
        self.target.jacobian(self.x.as_slice(), evals)
    }
}

/// Levenberg-Marquardt from `x0`; the best point seen, its cost, and the
/// evaluations and Jacobians it took.
pub fn minimize(
    target: &Target,
    x0: &[f64],
    max_evaluations: usize,
) -> (Vec<f64>, f64, usize, usize) {
    let n = x0.len();
    let lm = LevenbergMarquardt::new()
        .with_ftol(1e-8)
        .with_xtol(1e-8)
        .with_gtol(1e-10)
        .with_patience(max_evaluations.div_ceil(n + 1).max(1));
    let mut problem = Problem {
        target,
        x: DVector::from_column_slice(x0),
        current: None,
        best: (f64::INFINITY, x0.to_vec()),
        evaluations: 0,
        jacobians: std::cell::Cell::new(0),
        penalty: 10.0 / (target.rows().max(1) as f64).sqrt(),
    };
    let x = problem.x.clone();
    problem.set_params(&x);
    let (problem, _) = lm.minimize(problem);
    let (c, x) = problem.best;
    (x, c, problem.evaluations, problem.jacobians.get())
}

/// The static layout of a family.
fn static_layout(opts: &StagedOptions, family: Curve, temperature: bool) -> Vec<(Slot, Mode)> {
    Slot::statics(family)
        .into_iter()
        .map(|s| {
            let mode = match (s, opts.fixed_ms) {
                (Slot::Ms, Some(ms)) => Mode::Fixed(ms.ln()),
                _ if temperature && s.has_temperature_law() => Mode::Temperature,
                _ => Mode::Constant,
            };
            (s, mode)
        })
        .collect()
}

/// The temperatures of the loops: lowest and highest, if all have one.
pub fn temperature_range(loops: &[Prepared]) -> Option<(f64, f64)> {
    let mut range: Option<(f64, f64)> = None;
    for l in loops {
        let t = l.temperature?;
        range = Some(match range {
            None => (t, t),
            Some((lo, hi)) => (lo.min(t), hi.max(t)),
        });
    }
    range
}

/// The relaxation times tried when the relaxation term is added: from a
/// hundredth of the shortest period the loops resolve to ten times the
/// longest, 4 per decade.
fn tau_grid(loops: &[Prepared]) -> Vec<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for l in loops {
        if let Some((w_min, w_max)) = l.angular_band() {
            lo = lo.min(0.01 / w_max);
            hi = hi.max(10.0 / w_min);
        }
    }
    if !(lo.is_finite() && hi > lo) {
        return Vec::new();
    }
    let decades = (hi / lo).log10();
    let n = (4.0 * decades).ceil() as usize;
    (0..=n)
        .map(|i| lo * 10f64.powf(decades * i as f64 / n as f64))
        .collect()
}

/// A term's coefficient as estimated: its value and the unit of its
/// coordinate (the coefficient's natural size).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Estimate {
    slot: Slot,
    value: f64,
    unit: f64,
}

/// Starting values of the coefficients of `term` by non-negative linear
/// least squares on the flux-driven view of the loops: the measured H minus
/// the static field of `local(T)` and the dynamic terms it keeps.
fn initial_coefficients(
    flux_loops: &[Prepared],
    local: &(dyn Fn(Option<f64>) -> Result<Local, String> + Sync),
    term: Term,
    tol: f64,
    threads: usize,
) -> Vec<Estimate> {
    // What to explain, and the basis of each coefficient, weighted.
    let rest: Vec<Option<(Vec<f64>, Losses)>> = par_map(flux_loops, threads, &|l| {
        let (model, losses) = local(l.temperature).ok()?;
        let s = l.static_part(model, tol).ok()?;
        // Keep the terms not refitted: all of them but the one re-estimated.
        let kept = match term {
            Term::Excess => losses,
            Term::Eddy | Term::Relaxation => {
                Losses::from_coefficients(0.0, losses.excess()).ok()?
            }
        };
        let d = l.dynamic_part(&kept);
        let r: Vec<f64> = l
            .target
            .iter()
            .zip(s.iter().zip(&d))
            .map(|(t, (s, d))| (t - s - d) * l.weight)
            .collect();
        Some((r, losses))
    });
    let basis = |unit: &dyn Fn(&Losses) -> Option<Losses>| -> Vec<f64> {
        let mut out = Vec::new();
        for (l, r) in flux_loops.iter().zip(&rest) {
            match r.as_ref().and_then(|(_, losses)| unit(losses)) {
                Some(u) => out.extend(l.dynamic_part(&u).iter().map(|v| v * l.weight)),
                None => out.extend(std::iter::repeat_n(0.0, l.len())),
            }
        }
        out
    };
    let target: Vec<f64> = flux_loops
        .iter()
        .zip(&rest)
        .flat_map(|(l, r)| match r {
            Some((r, _)) => r.clone(),
            None => vec![0.0; l.len()],
        })
        .collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    // The coefficient of one basis, not negative, and its natural size
    // (what would explain the whole of the target).
    let one = |slot: Slot, b: &[f64]| {
        let bb = dot(b, b);
        let c = dot(b, &target) / bb;
        let size = (dot(&target, &target) / bb).sqrt();
        Estimate {
            slot,
            value: c.max(0.0),
            unit: if c > 0.0 { c } else { size },
        }
    };
    let tau_now = rest
        .iter()
        .flatten()
        .map(|(_, l)| l.tau())
        .find(|&t| t > 0.0);
    match term {
        Term::Excess => {
            let b = basis(&|_| Losses::from_coefficients(0.0, 1.0).ok());
            vec![one(Slot::Excess, &b)]
        }
        Term::Eddy => {
            let tau = tau_now.unwrap_or(0.0);
            let b = basis(&|_| Losses::with_relaxation(1.0, 0.0, 0.0, tau).ok());
            vec![one(Slot::Eddy, &b)]
        }
        Term::Relaxation => {
            let mut best: Option<(f64, f64, f64, f64)> = None;
            for tau in tau_grid(flux_loops) {
                let b1 = basis(&|_| Losses::with_relaxation(1.0, 0.0, 0.0, tau).ok());
                let b2 = basis(&|_| Losses::with_relaxation(0.0, 0.0, 1.0, tau).ok());
                let (a11, a12, a22) = (dot(&b1, &b1), dot(&b1, &b2), dot(&b2, &b2));
                let (y1, y2) = (dot(&b1, &target), dot(&b2, &target));
                let det = a11 * a22 - a12 * a12;
                let mut c = if det > 0.0 {
                    ((a22 * y1 - a12 * y2) / det, (a11 * y2 - a12 * y1) / det)
                } else {
                    (y1 / a11, 0.0)
                };
                // Non-negative: one of them alone where the pair is not.
                if c.0 <= 0.0 || c.1 <= 0.0 {
                    let only1 = (y1 / a11).max(0.0);
                    let only2 = (y2 / a22).max(0.0);
                    c = if only1 * y1 >= only2 * y2 {
                        (only1, 0.0)
                    } else {
                        (0.0, only2)
                    };
                }
                let fit = |c: (f64, f64)| {
                    dot(&target, &target) - 2.0 * (c.0 * y1 + c.1 * y2)
                        + c.0 * c.0 * a11
                        + 2.0 * c.0 * c.1 * a12
                        + c.1 * c.1 * a22
                };
                let residual = fit(c);
                if best.is_none_or(|b| residual < b.0) {
                    best = Some((residual, c.0, c.1, tau));
                }
            }
            match best {
                Some((_, ke, k2, tau)) => {
                    // The units: each value, or the other's equivalent.
                    let unit = |v: f64, other: f64| if v > 0.0 { v } else { other };
                    vec![
                        Estimate {
                            slot: Slot::Eddy,
                            value: ke,
                            unit: unit(ke, k2 / tau),
                        },
                        Estimate {
                            slot: Slot::Second,
                            value: k2,
                            unit: unit(k2, ke * tau),
                        },
                        Estimate {
                            slot: Slot::Tau,
                            value: tau,
                            unit: 1.0,
                        },
                    ]
                }
                None => Vec::new(),
            }
        }
    }
}

/// Why a staged fit failed.
#[derive(Debug, Clone, PartialEq)]
pub struct StagedError(pub String);

impl std::fmt::Display for StagedError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for StagedError {}

/// Progress of a staged fit: the stage that has just ended.
pub type StageProgress<'a> = &'a mut dyn FnMut(&Stage);

/// Fits `loops` in stages; returns every stage (the last is the result).
pub fn fit_staged(
    loops: &[Loop],
    opts: &StagedOptions,
    progress: StageProgress,
) -> Result<Vec<Stage>, StagedError> {
    if loops.is_empty() {
        return Err(StagedError("no loops to fit".into()));
    }
    let err = |e: String| StagedError(e);
    let dynamic = !opts.terms.is_empty();
    let prepared: Vec<Prepared> = loops
        .iter()
        .map(|l| Prepared::new(l, opts.drive, dynamic))
        .collect::<Result<_, _>>()
        .map_err(err)?;
    // The flux-driven view the dynamic terms are estimated on.
    let flux_view: Vec<Prepared> = if opts.drive == Drive::Flux {
        prepared.clone()
    } else if dynamic {
        loops
            .iter()
            .map(|l| Prepared::new(l, Drive::Flux, true))
            .collect::<Result<_, _>>()
            .map_err(err)?
    } else {
        Vec::new()
    };
    if opts.drive == Drive::Field && opts.terms.contains(&Term::Relaxation) {
        return Err(StagedError(
            "the relaxation of the dynamic field is fitted driven by the flux only (--drive flux): the field-driven actuator has no relaxation".into(),
        ));
    }
    if opts.energy_weight > 0.0 && opts.drive != Drive::Flux {
        return Err(StagedError(
            "the energy term of the objective needs --drive flux (the energy is that of the predicted H over the measured B)".into(),
        ));
    }
    let range = temperature_range(&prepared);
    let temperature = opts.temperature && matches!(range, Some((lo, hi)) if hi > lo);
    let base = Parametrization {
        family: opts.curve,
        slots: static_layout(opts, opts.curve, false),
        law: opts.law,
        range,
        eddy_size: opts.eddy_size,
        geometry: opts.geometry,
        scales: Vec::new(),
    };
    // The loops the static stage searches on.
    let stride = prepared.len().div_ceil(opts.search_loops.max(1));
    let searched: Vec<Prepared> = prepared.iter().step_by(stride).cloned().collect();
    let run_on = |loops: &[Prepared],
                  param: &Parametrization,
                  energy_weight: f64,
                  x0: &[f64],
                  name: &str|
     -> Stage {
        let t0 = Instant::now();
        let target = Target {
            loops,
            param,
            tol: opts.tolerance,
            energy_weight,
            threads: opts.threads,
        };
        let mut start = x0.to_vec();
        param.sanitize(&mut start);
        let (mut x, mut c, mut evaluations, mut jacobians) =
            minimize(&target, &start, opts.max_evaluations);
        // Levenberg-Marquardt stops where a step along the difference
        // Jacobian fails to descend; a fresh start (a new damping) from
        // its best point often goes on. Until a round gains little.
        for _ in 1..POLISH_ROUNDS {
            let mut again = x.clone();
            param.sanitize(&mut again);
            let (y, d, e, j) = minimize(&target, &again, opts.max_evaluations);
            evaluations += e;
            jacobians += j;
            let gain = c - d;
            if d < c {
                x = y;
                c = d;
            }
            if gain.is_nan() || gain <= POLISH_GAIN * c {
                break;
            }
        }
        Stage {
            name: name.to_string(),
            parametrization: param.clone(),
            x,
            cost: c,
            evaluations,
            jacobians,
            seconds: t0.elapsed().as_secs_f64(),
            energy_weight,
        }
    };
    let run = |param: &Parametrization, energy_weight: f64, x0: &[f64], name: &str| {
        run_on(&prepared, param, energy_weight, x0, name)
    };
    let mut stages = Vec::new();

    // 1. Static: screened starting points, then the best few.
    let t0 = Instant::now();
    base.check().map_err(err)?;
    let coords = Coordinates {
        curve: opts.curve,
        fixed_ms: opts.fixed_ms,
    };
    let screen = Target {
        loops: &searched,
        param: &base,
        tol: opts.tolerance,
        energy_weight: 0.0,
        threads: opts.threads,
    };
    let mut scored: Vec<(f64, Vec<f64>)> = Vec::new();
    for (p, curve) in starting_points(loops, &coords) {
        let Ok(model) = ja_physics::Model::new(p, curve) else {
            continue;
        };
        let local = (model, Losses::NONE);
        let Ok(x) = base.start(&|_| Ok(local), &[]) else {
            continue;
        };
        if let Some(r) = screen.residuals(&x) {
            scored.push((cost(&r), x));
        }
    }
    if scored.is_empty() {
        return Err(StagedError(
            "the model could not be simulated from any starting point estimated from the data"
                .into(),
        ));
    }
    scored.sort_by(|p, q| p.0.total_cmp(&q.0));
    let mut starts: Vec<Vec<f64>> = Vec::new();
    for (_, x) in &scored {
        if starts
            .iter()
            .all(|s| s.iter().zip(x).any(|(u, v)| (u - v).abs() > 0.1))
        {
            starts.push(x.clone());
        }
        if starts.len() == opts.restarts.max(1) {
            break;
        }
    }
    let mut best: Option<Stage> = None;
    let mut evaluations = scored.len();
    let mut jacobians = 0;
    for x0 in &starts {
        let s = run_on(&searched, &base, 0.0, x0, "static");
        evaluations += s.evaluations;
        jacobians += s.jacobians;
        if best.as_ref().is_none_or(|b| s.cost < b.cost) {
            best = Some(s);
        }
    }
    let Some(mut stage) = best else {
        return Err(StagedError("no starting point".into()));
    };
    if searched.len() < prepared.len() {
        let all = run(&base, 0.0, &stage.x, "static");
        evaluations += all.evaluations;
        jacobians += all.jacobians;
        stage = all;
    }
    stage.evaluations = evaluations;
    stage.jacobians = jacobians;
    stage.seconds = t0.elapsed().as_secs_f64();
    progress(&stage);
    stages.push(stage);

    // 2. Temperature.
    let mut layout = base.clone();
    if temperature {
        layout.slots = static_layout(opts, opts.curve, true);
        layout.check().map_err(err)?;
        let prev = stages[stages.len() - 1].clone();
        let x0 = layout.start(&|t| prev.local(t), &[]).map_err(err)?;
        let s = run(&layout, 0.0, &x0, "+ temperature");
        progress(&s);
        stages.push(s);
    }

    // 3. The dynamic terms.
    for &term in &opts.terms {
        for &slot in term.slots() {
            if !layout.has(slot) {
                layout.slots.push((slot, Mode::Constant));
            }
        }
        if term == Term::Relaxation && !layout.has(Slot::Eddy) {
            layout.slots.push((Slot::Eddy, Mode::Constant));
        }
        layout.check().map_err(err)?;
        let prev = stages[stages.len() - 1].clone();
        let estimates = initial_coefficients(
            &flux_view,
            &|t| prev.local(t),
            term,
            opts.tolerance,
            opts.threads,
        );
        // The previous stage's values, with the estimated coefficients in
        // the units of their estimates.
        for e in &estimates {
            if e.slot != Slot::Tau && e.unit > 0.0 && e.unit.is_finite() {
                layout.scales.retain(|(s, _)| *s != e.slot);
                layout.scales.push((e.slot, e.unit));
            }
        }
        let values: Vec<(Slot, f64)> = estimates
            .iter()
            .map(|e| {
                let v = if e.slot == Slot::Tau {
                    e.value.ln()
                } else {
                    // A coefficient the linear estimate puts at zero starts
                    // at a small share of its natural size.
                    let y = (e.value / layout.scale(e.slot)).max(SMALL_START);
                    crate::parametrize::coefficient_coordinate(y).unwrap_or(0.0)
                };
                (e.slot, v)
            })
            .collect();
        let mut x0 = layout.start(&|t| prev.local(t), &values).map_err(err)?;
        force(&layout, &mut x0, &values);
        let s = run(&layout, 0.0, &x0, &format!("+ {}", term.name()));
        progress(&s);
        stages.push(s);
    }

    // 4. The dynamic field's temperature coefficients.
    if opts.dynamic_temperature && temperature && dynamic {
        for (slot, mode) in layout.slots.iter_mut() {
            if matches!(slot, Slot::Eddy | Slot::Excess) {
                *mode = Mode::Temperature;
            }
        }
        layout.check().map_err(err)?;
        let prev = stages[stages.len() - 1].clone();
        let x0 = layout.start(&|t| prev.local(t), &[]).map_err(err)?;
        let s = run(&layout, 0.0, &x0, "+ temperature of the dynamic field");
        progress(&s);
        stages.push(s);
    }

    // 5. The energy.
    if opts.energy_weight > 0.0 {
        let prev = stages[stages.len() - 1].clone();
        let s = run(
            &layout,
            opts.energy_weight,
            &prev.x,
            "+ energy in the objective",
        );
        progress(&s);
        stages.push(s);
    }
    Ok(stages)
}

/// Sets the coordinates of the slots `values` names (both anchors of a
/// temperature-dependent one) to their values.
fn force(param: &Parametrization, x: &mut [f64], values: &[(Slot, f64)]) {
    let mut i = 0;
    for (slot, mode) in &param.slots {
        let width = match mode {
            Mode::Fixed(_) => 0,
            Mode::Constant => 1,
            Mode::Temperature => 2,
        };
        if let Some((_, v)) = values.iter().find(|(s, _)| s == slot) {
            x[i..i + width].fill(*v);
        }
        i += width;
    }
}

/// A stage's responses on `loops` at the default tolerance (each loop at
/// its temperature), in the drive of `drive`.
pub fn predict_loops(
    stage: &Stage,
    loops: &[Loop],
    drive: Drive,
    threads: usize,
) -> Result<Vec<Vec<f64>>, String> {
    let dynamic = stage
        .parametrization
        .slots
        .iter()
        .any(|(s, _)| !s.is_static());
    let prepared: Vec<Prepared> = loops
        .iter()
        .map(|l| Prepared::new(l, drive, dynamic))
        .collect::<Result<_, _>>()?;
    let out: Vec<Result<Vec<f64>, String>> = par_map(&prepared, threads, &|l| {
        let local = stage.local(l.temperature)?;
        l.predict(&local, DEFAULT_TOLERANCE)
    });
    out.into_iter().collect()
}

/// The errors of predictions of loops: per loop and overall.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopErrors {
    /// `NRMS` (field drive: the RMS of M's error over max|M_data|) or `SRE`
    /// (flux drive: the RMS of H's error over RMS(H_data)).
    pub name: &'static str,
    pub definition: &'static str,
    pub per_loop: Vec<f64>,
    /// Over all samples: the RMS of the errors over the largest max|M_data|
    /// (field) or over the RMS of all H_data (flux).
    pub overall: f64,
}

/// The errors of `predictions` of `loops` driven by `drive`.
pub fn loop_errors(loops: &[Loop], predictions: &[Vec<f64>], drive: Drive) -> LoopErrors {
    let mut per_loop = Vec::with_capacity(loops.len());
    let (mut ss, mut n, mut scale, mut data_ss) = (0.0, 0usize, 0.0f64, 0.0);
    for (l, p) in loops.iter().zip(predictions) {
        let data = match drive {
            Drive::Field => &l.m,
            Drive::Flux => &l.h,
        };
        let e: f64 = data.iter().zip(p).map(|(d, f)| (f - d) * (f - d)).sum();
        let d2: f64 = data.iter().map(|d| d * d).sum();
        per_loop.push(match drive {
            Drive::Field => (e / data.len() as f64).sqrt() / l.m_scale(),
            Drive::Flux => (e / d2).sqrt(),
        });
        ss += e;
        n += data.len();
        data_ss += d2;
        scale = scale.max(l.m_scale());
    }
    let (name, definition, overall) = match drive {
        Drive::Field => (
            "NRMS",
            "RMS of M_fit - M_data over max|M_data|; overall: over all samples and the largest max|M_data|",
            (ss / n.max(1) as f64).sqrt() / scale,
        ),
        Drive::Flux => (
            "SRE",
            "RMS of H_fit - H_data over RMS(H_data) (driven by the measured B); overall: over all samples",
            (ss / data_ss).sqrt(),
        ),
    };
    LoopErrors {
        name,
        definition,
        per_loop,
        overall,
    }
}

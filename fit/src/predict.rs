//! The model's response along a measured loop, for every combination of
//! drive and timing the fitter takes (docs/ja-fit.md, "Dynamic,
//! temperature and flux-driven fits"):
//!
//! | drive | timing | path | response |
//! |---|---|---|---|
//! | field | none | [`ja_physics::Forward`] along the samples | M |
//! | field | times | [`DynamicForward`] along the lines between the samples | M |
//! | flux | none | [`ja_physics::FluxDriven`] along the samples | H |
//! | flux | times | the same, with the dynamic field of the lines' rates | H |
//! | flux | one period (frequency) | [`PeriodicFlux`]: periodic steady state | H |
//!
//! Except in periodic steady state, each loop is run twice from the
//! demagnetized state and the second pass is the prediction (the protocol of
//! [`crate::simulate`]); between the passes the input jumps from the last
//! sample to the first in no time: the static model moves, the dynamic
//! field's state holds, and the first sample of the second pass takes the
//! rate of the last line (for a closed loop, whose last sample repeats the
//! first, the motion arriving there). Driven by the flux, the response is
//! the static model's field plus the dynamic field, which do not depend on
//! each other; the fitter uses that to vary the dynamic parameters without
//! simulating the static model again.

use crate::data::Loop;
use crate::material::Drive;
use crate::periodic::{excess_field, flux_operator, PeriodicFlux};
use crate::simulate::simulate_into;
use ja_physics::dynamic::actuator::DynamicForward;
use ja_physics::dynamic::Losses;
use ja_physics::{Model, MU0};

/// How a loop is simulated.
#[derive(Debug, Clone, PartialEq)]
enum Path {
    /// The static actuator along the field.
    FieldStatic { h: Vec<f64> },
    /// The dynamic actuator along the lines between the field's samples,
    /// `dt[i]` the duration of the line arriving at sample `i` (`dt[0]`:
    /// the jump from the last sample, 0).
    FieldTimed { h: Vec<f64>, dt: Vec<f64> },
    /// The flux-driven operator along the flux's samples (`y = B/mu0`).
    FluxStatic { y: Vec<f64> },
    /// As `FluxStatic`, with the dynamic field of the lines' rates.
    FluxTimed {
        y: Vec<f64>,
        dt: Vec<f64>,
        rate: Vec<f64>,
    },
    /// One period in periodic steady state.
    FluxPeriodic(PeriodicFlux),
}

/// A loop prepared for the fit: its path, the measured response and its
/// weight.
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    pub id: String,
    pub drive: Drive,
    path: Path,
    /// The measured response: M (field drive) or H (flux drive), A/m.
    pub target: Vec<f64>,
    /// The measured flux density at the samples, T.
    pub b: Vec<f64>,
    /// Temperature, K.
    pub temperature: Option<f64>,
    /// `1/(scale sqrt(n))`: the weight that makes a loop's squared
    /// residuals sum to its squared normalized error.
    pub weight: f64,
    /// The measured loop's energy `sum 0.5 (H_i + H_(i+1)) (B_(i+1) - B_i)`
    /// (closed over the samples), J/m^3.
    pub energy: f64,
}

/// A model with the dynamic field it is run with.
pub type Local = (Model, Losses);

impl Prepared {
    /// Prepares `lp` for a fit driven by `drive`; `dynamic`: whether the
    /// dynamic field is fitted (it needs a time or a frequency).
    pub fn new(lp: &Loop, drive: Drive, dynamic: bool) -> Result<Prepared, String> {
        let b = lp.b();
        let n = lp.h.len();
        let dt = lp.intervals();
        let path = match (drive, &lp.frequency, dt) {
            (Drive::Field, _, Some(dt)) if dynamic => Path::FieldTimed {
                h: lp.h.clone(),
                dt,
            },
            (Drive::Field, _, _) => Path::FieldStatic { h: lp.h.clone() },
            (Drive::Flux, Some(f), _) => Path::FluxPeriodic(
                PeriodicFlux::new(&b, *f).map_err(|e| format!("loop {}: {e}", lp.id))?,
            ),
            (Drive::Flux, None, Some(dt)) => {
                let mut rate = vec![0.0; n];
                for i in 1..n {
                    rate[i] = (b[i] - b[i - 1]) / dt[i];
                }
                // The line back to the first sample, or a jump there, which
                // takes the last line's rate.
                rate[0] = if dt[0] > 0.0 {
                    (b[0] - b[n - 1]) / dt[0]
                } else {
                    rate[n - 1]
                };
                Path::FluxTimed {
                    y: b.iter().map(|v| v / MU0).collect(),
                    dt,
                    rate,
                }
            }
            (Drive::Flux, None, None) => Path::FluxStatic {
                y: b.iter().map(|v| v / MU0).collect(),
            },
        };
        if dynamic && matches!(path, Path::FieldStatic { .. } | Path::FluxStatic { .. }) {
            return Err(format!(
                "loop {}: the dynamic field needs the samples' times or the loop's frequency (--time-column or --frequency-column)",
                lp.id
            ));
        }
        let target = match drive {
            Drive::Field => lp.m.clone(),
            Drive::Flux => lp.h.clone(),
        };
        let scale = match drive {
            Drive::Field => lp.m_scale(),
            Drive::Flux => (target.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt(),
        };
        if scale.is_nan() || scale <= 0.0 {
            return Err(format!("loop {}: the response is zero everywhere", lp.id));
        }
        let energy = crate::magnet::loop_energy(&b, &lp.h);
        Ok(Prepared {
            id: lp.id.clone(),
            drive,
            path,
            target,
            b,
            temperature: lp.temperature,
            weight: 1.0 / (scale * (n as f64).sqrt()),
            energy,
        })
    }

    pub fn len(&self) -> usize {
        self.target.len()
    }

    pub fn is_empty(&self) -> bool {
        self.target.is_empty()
    }

    /// The response is the static part plus a dynamic part that does not
    /// depend on the static model (driven by the flux).
    pub fn separable(&self) -> bool {
        self.drive == Drive::Flux
    }

    /// The frequencies (rad/s) the loop's dynamic field acts at: the
    /// fundamental and the highest harmonic (periodic), or the loop's span
    /// and its shortest line (timed); `None` without timing.
    pub fn angular_band(&self) -> Option<(f64, f64)> {
        match &self.path {
            Path::FluxPeriodic(p) => {
                let w = std::f64::consts::TAU * p.frequency();
                Some((w, w * crate::periodic::highest_harmonic(p.len()) as f64))
            }
            Path::FieldTimed { dt, .. } | Path::FluxTimed { dt, .. } => {
                let span: f64 = dt.iter().sum();
                let shortest = dt
                    .iter()
                    .copied()
                    .filter(|&d| d > 0.0)
                    .fold(f64::INFINITY, f64::min);
                if span > 0.0 && shortest.is_finite() {
                    Some((
                        std::f64::consts::TAU / span,
                        std::f64::consts::PI / shortest,
                    ))
                } else {
                    None
                }
            }
            _ => None,
        }
    }

    /// The static part of the response (separable loops), or the whole
    /// response of a static model.
    pub fn static_part(&self, model: Model, tol: f64) -> Result<Vec<f64>, String> {
        let mut out = Vec::with_capacity(self.len());
        match &self.path {
            Path::FieldStatic { h } | Path::FieldTimed { h, .. } => {
                simulate_into(model, tol, h, &mut out).map_err(|e| e.to_string())?
            }
            Path::FluxStatic { y } | Path::FluxTimed { y, .. } => {
                let mut op = flux_operator(model, tol);
                for &v in y {
                    op.step(v).map_err(|e| e.to_string())?;
                }
                for &v in y {
                    out.push(op.step(v).map_err(|e| e.to_string())?);
                }
            }
            Path::FluxPeriodic(p) => {
                out.resize(p.len(), 0.0);
                p.static_field_into(model, tol, &mut out)?;
            }
        }
        Ok(out)
    }

    /// The dynamic part of a separable loop's response (zeros otherwise).
    pub fn dynamic_part(&self, losses: &Losses) -> Vec<f64> {
        if losses.is_static() {
            return vec![0.0; self.len()];
        }
        match &self.path {
            Path::FluxPeriodic(p) => {
                let mut out = p.linear_field(losses);
                for (o, x) in out.iter_mut().zip(p.excess_field(losses)) {
                    *o += x;
                }
                out
            }
            Path::FluxTimed { dt, rate, .. } => {
                let n = rate.len();
                let excess = excess_field(losses, rate);
                let mut w = 0.0;
                // First pass: the state settles.
                for i in 1..n {
                    w = losses.relaxed(w, rate[i], dt[i]);
                }
                let mut out = Vec::with_capacity(n);
                for i in 0..n {
                    w = losses.relaxed(w, rate[i], dt[i]);
                    out.push(losses.linear_field(rate[i], w) + excess[i]);
                }
                out
            }
            _ => vec![0.0; self.len()],
        }
    }

    /// The model's response along the loop.
    pub fn predict(&self, local: &Local, tol: f64) -> Result<Vec<f64>, String> {
        let (model, losses) = local;
        match &self.path {
            Path::FieldTimed { h, dt } if !losses.is_static() => {
                field_timed(*model, *losses, tol, h, dt)
            }
            _ => {
                let mut out = self.static_part(*model, tol)?;
                if self.separable() {
                    for (o, d) in out.iter_mut().zip(self.dynamic_part(losses)) {
                        *o += d;
                    }
                }
                Ok(out)
            }
        }
    }

    /// The energy of a predicted response over the measured flux (flux
    /// drive: the predicted H).
    pub fn energy_of(&self, prediction: &[f64]) -> f64 {
        crate::magnet::loop_energy(&self.b, prediction)
    }
}

/// The dynamic actuator along the lines between the samples of `h`, twice;
/// M at the samples of the second pass.
fn field_timed(
    model: Model,
    losses: Losses,
    tol: f64,
    h: &[f64],
    dt: &[f64],
) -> Result<Vec<f64>, String> {
    let mut op = DynamicForward::new(model, losses, tol);
    let n = h.len();
    let mut out = Vec::with_capacity(n);
    for pass in 0..2 {
        for i in 0..n {
            // Sample 0 of the first pass is the start; of the second, the
            // line from the last sample, or a jump there, which takes no time.
            if (i > 0 || pass > 0) && dt[i] > 0.0 {
                let start = h[(i + n - 1) % n];
                let rate = (h[i] - start) / dt[i];
                let field = move |tau: f64| (start + rate * tau, rate);
                let e = op.evaluate(&field, dt[i]).map_err(|e| e.to_string())?;
                op.commit(&e);
            }
            if pass == 1 {
                out.push(op.m());
            }
        }
    }
    Ok(out)
}

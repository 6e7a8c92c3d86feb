//! A loop of the flux density sampled equally over one period of a periodic
//! steady state, driven by the flux: its band-limited flux path, the static
//! field in periodic steady state and the dynamic field, each exact.
//!
//! * **The flux between the samples** is the samples' Fourier series, the
//!   harmonics `0..=K` with `K = (n - 1)/2` (for an even `n` the Nyquist bin
//!   is left out: it has no rate). So the flux's extrema between the samples
//!   are where that series' derivative vanishes; they are located once per
//!   loop.
//! * **The static field** ([`ja_physics::FluxDriven`], exact and
//!   rate-independent) depends only on the sequence of the flux's levels
//!   between its turns, so it is driven through the samples and the exact
//!   extrema between them, nothing else. From the demagnetized state it
//!   follows the virgin curve to the first sample, runs two periods, and
//!   starts the scored period from the Aitken extrapolation of the field at
//!   the first sample after each of them: the hysteresis state at a given
//!   flux and direction is that one number, and the period map contracts it
//!   (by a factor of about 4 per period on ferrite loops), so the
//!   extrapolation is closer to its fixed point than the periods it costs
//!   would bring it, and far below any fit error (measured in
//!   `tests::aitken_reaches_the_periodic_state`).
//! * **The linear dynamic field** `G(s) B` is exact per harmonic in periodic
//!   steady state: `sum_n 2 Re(G(j n w) B_n e^(j n w t))`
//!   ([`Losses::linear_response`]).
//! * **The excess field** `k_x |dB/dt|^(1/2) sign(dB/dt)` takes the series'
//!   derivative at the sample.

use ja_physics::dynamic::Losses;
use ja_physics::{FluxDriven, InverseMemory, Model, PathError, MU0};

/// The field limit of the flux-driven operator: far beyond any material's.
pub const FLUX_FIELD_LIMIT: f64 = 1e15;

/// Points per sample interval at which the sign of the rate is read to find
/// the flux's extrema.
const EXTREMUM_SCAN: usize = 8;

/// Periods run before the extrapolation to the periodic state.
const SETTLING_PERIODS: usize = 2;

/// Largest contraction of the period map the extrapolation is trusted at;
/// beyond it (or for an expanding or oscillating map) the state after the
/// settling periods is kept.
const MAX_CONTRACTION: f64 = 0.95;

/// One level of the flux path: `B/mu0`, and the sample it is (`None` for an
/// extremum between samples).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Level {
    y: f64,
    sample: Option<usize>,
}

/// A loop of the flux density, one period of `n` equal intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicFlux {
    frequency: f64,
    /// `B_n` for `n = 0..=K`, as (re, im): `B(t) = B_0 + sum 2 Re(B_n e^(j n w t))`.
    harmonics: Vec<(f64, f64)>,
    /// The band-limited flux at the samples, T.
    b: Vec<f64>,
    /// `dB/dt` at the samples, T/s.
    rate: Vec<f64>,
    /// One period of levels from sample 0 (inclusive) to the next period's
    /// sample 0 (exclusive).
    path: Vec<Level>,
}

/// The number of harmonics beyond the mean a loop of `n` samples carries.
pub fn highest_harmonic(n: usize) -> usize {
    (n.max(1) - 1) / 2
}

impl PeriodicFlux {
    /// From the flux density `b` (T) at `n >= 3` equally spaced instants
    /// over one period of `frequency` (Hz, > 0).
    pub fn new(b: &[f64], frequency: f64) -> Result<PeriodicFlux, String> {
        let n = b.len();
        if n < 3 {
            return Err(format!(
                "a periodic loop needs at least 3 samples, this one has {n}"
            ));
        }
        if !(frequency.is_finite() && frequency > 0.0) {
            return Err(format!("frequency {frequency} Hz: must be finite and > 0"));
        }
        let k_max = highest_harmonic(n);
        let harmonics: Vec<(f64, f64)> = (0..=k_max)
            .map(|k| {
                let (mut re, mut im) = (0.0, 0.0);
                for (i, &v) in b.iter().enumerate() {
                    let phase = std::f64::consts::TAU * ((k * i) % n) as f64 / n as f64;
                    re += v * phase.cos();
                    im -= v * phase.sin();
                }
                (re / n as f64, im / n as f64)
            })
            .collect();
        let mut flux = PeriodicFlux {
            frequency,
            harmonics,
            b: Vec::with_capacity(n),
            rate: Vec::with_capacity(n),
            path: Vec::new(),
        };
        let period = 1.0 / frequency;
        let at = |i: usize| i as f64 / n as f64 * period;
        for i in 0..n {
            flux.b.push(flux.flux(at(i)));
            flux.rate.push(flux.flux_rate(at(i)));
        }
        for i in 0..n {
            flux.path.push(Level {
                y: flux.b[i] / MU0,
                sample: Some(i),
            });
            let (t0, t1) = (at(i), at(i + 1));
            let mut prev_t = t0;
            let mut prev_r = flux.rate[i];
            for j in 1..=EXTREMUM_SCAN {
                let t = t0 + (t1 - t0) * j as f64 / EXTREMUM_SCAN as f64;
                let r = flux.flux_rate(t);
                // A sign change strictly inside (an extremum exactly at a
                // sample is that sample's level).
                if prev_r * r < 0.0 {
                    let te = flux.rate_root(prev_t, prev_r, t, r);
                    if te > t0 && te < t1 {
                        flux.path.push(Level {
                            y: flux.flux(te) / MU0,
                            sample: None,
                        });
                    }
                }
                prev_t = t;
                prev_r = r;
            }
        }
        Ok(flux)
    }

    /// Samples per period.
    pub fn len(&self) -> usize {
        self.b.len()
    }

    pub fn is_empty(&self) -> bool {
        self.b.is_empty()
    }

    pub fn frequency(&self) -> f64 {
        self.frequency
    }

    /// The band-limited flux at the samples, T.
    pub fn flux_at_samples(&self) -> &[f64] {
        &self.b
    }

    /// `dB/dt` at the samples, T/s.
    pub fn rate_at_samples(&self) -> &[f64] {
        &self.rate
    }

    /// Extrema of the flux between samples, per period.
    pub fn extrema(&self) -> usize {
        self.path.iter().filter(|l| l.sample.is_none()).count()
    }

    /// `B(t)`.
    pub fn flux(&self, t: f64) -> f64 {
        let w = std::f64::consts::TAU * self.frequency;
        let mut v = self.harmonics[0].0;
        for (k, &(re, im)) in self.harmonics.iter().enumerate().skip(1) {
            let (s, c) = (w * k as f64 * t).sin_cos();
            v += 2.0 * (re * c - im * s);
        }
        v
    }

    /// `dB/dt (t)`.
    pub fn flux_rate(&self, t: f64) -> f64 {
        let w = std::f64::consts::TAU * self.frequency;
        let mut v = 0.0;
        for (k, &(re, im)) in self.harmonics.iter().enumerate().skip(1) {
            let kw = w * k as f64;
            let (s, c) = (kw * t).sin_cos();
            v -= 2.0 * kw * (re * s + im * c);
        }
        v
    }

    /// The root of the rate between `(t0, r0)` and `(t1, r1)` of opposite signs.
    fn rate_root(&self, t0: f64, r0: f64, t1: f64, r1: f64) -> f64 {
        let tol = 1e-13 / self.frequency;
        let root: Result<f64, std::convert::Infallible> = ja_physics::roots::illinois(
            |t| Ok(self.flux_rate(t)),
            (t0, r0),
            (t1, r1),
            |_, _, a, b| (b - a).abs() <= tol,
            200,
        );
        root.unwrap_or_else(|never| match never {})
    }

    /// The static model's field at the samples in periodic steady state.
    pub fn static_field(&self, model: Model, tol: f64) -> Result<Vec<f64>, String> {
        let mut out = vec![0.0; self.len()];
        self.static_field_into(model, tol, &mut out)?;
        Ok(out)
    }

    /// [`PeriodicFlux::static_field`] into `out` (of the loop's length).
    pub fn static_field_into(&self, model: Model, tol: f64, out: &mut [f64]) -> Result<(), String> {
        let mut op = self
            .settled(model, tol, SETTLING_PERIODS)
            .map_err(|e| e.to_string())?;
        for level in &self.path {
            let h = op.step(level.y).map_err(|e| e.to_string())?;
            if let Some(i) = level.sample {
                out[i] = h;
            }
        }
        Ok(())
    }

    /// The operator at the first sample after `periods` periods from the
    /// demagnetized state, then extrapolated to the periodic state.
    fn settled(&self, model: Model, tol: f64, periods: usize) -> Result<FluxDriven, PathError> {
        let mut op = flux_operator(model, tol);
        let y0 = self.path[0].y;
        let mut starts = Vec::with_capacity(periods + 1);
        starts.push(op.step(y0)?);
        for _ in 0..periods {
            for level in &self.path[1..] {
                op.step(level.y)?;
            }
            starts.push(op.step(y0)?);
        }
        if let [.., h1, h2, h3] = starts[..] {
            let (d1, d2) = (h2 - h1, h3 - h2);
            if d1 != 0.0 {
                let ratio = d2 / d1;
                if ratio > 0.0 && ratio < MAX_CONTRACTION {
                    let fixed = h3 + d2 * ratio / (1.0 - ratio);
                    let memory = InverseMemory {
                        v: fixed,
                        m: y0,
                        saturated: false,
                        path: None,
                        ..op.memory()
                    };
                    if let Ok(moved) = FluxDriven::from_memory(&memory) {
                        op = moved;
                    }
                }
            }
        }
        Ok(op)
    }

    /// The static field at the samples after `periods` plain periods from
    /// the demagnetized state (no extrapolation): the reference the
    /// extrapolation is measured against.
    pub fn static_field_after(
        &self,
        model: Model,
        tol: f64,
        periods: usize,
    ) -> Result<Vec<f64>, PathError> {
        let mut op = flux_operator(model, tol);
        op.step(self.path[0].y)?;
        for _ in 0..periods {
            for level in self.path[1..].iter().chain(&self.path[..1]) {
                op.step(level.y)?;
            }
        }
        let mut out = vec![0.0; self.len()];
        out[0] = op.v();
        for level in &self.path[1..] {
            let h = op.step(level.y)?;
            if let Some(i) = level.sample {
                out[i] = h;
            }
        }
        Ok(out)
    }

    /// The linear dynamic field `G(s) B` at the samples, exact per harmonic.
    pub fn linear_field(&self, losses: &Losses) -> Vec<f64> {
        let n = self.len();
        let w = std::f64::consts::TAU * self.frequency;
        let mut out = vec![0.0; n];
        for (k, &(re, im)) in self.harmonics.iter().enumerate().skip(1) {
            let (g_re, g_im) = losses.linear_response(w * k as f64);
            // G B_k, then 2 Re(G B_k e^(j k w t_i)).
            let (p_re, p_im) = (g_re * re - g_im * im, g_re * im + g_im * re);
            for (i, o) in out.iter_mut().enumerate() {
                let phase = std::f64::consts::TAU * ((k * i) % n) as f64 / n as f64;
                let (s, c) = phase.sin_cos();
                *o += 2.0 * (p_re * c - p_im * s);
            }
        }
        out
    }

    /// The excess field at the samples: [`Losses::field`] of the excess
    /// coefficient alone at the rate there.
    pub fn excess_field(&self, losses: &Losses) -> Vec<f64> {
        excess_field(losses, &self.rate)
    }
}

/// The excess part of the dynamic field at each rate (T/s).
pub fn excess_field(losses: &Losses, rates: &[f64]) -> Vec<f64> {
    match Losses::from_coefficients(0.0, losses.excess()) {
        Ok(excess) if losses.excess() > 0.0 => rates.iter().map(|&r| excess.field(r)).collect(),
        _ => vec![0.0; rates.len()],
    }
}

/// The flux-driven operator, demagnetized, with [`FLUX_FIELD_LIMIT`].
pub fn flux_operator(model: Model, tol: f64) -> FluxDriven {
    match FluxDriven::new(model, tol, FLUX_FIELD_LIMIT) {
        Ok(op) => op,
        // The limit is a finite positive constant, which the constructor
        // always accepts.
        Err(_) => unreachable!("the flux operator's field limit is valid"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ja_physics::{Curve, RawParams};

    fn ferrite() -> Model {
        let raw = RawParams {
            ms: 3.8e5,
            a: 20.0,
            alpha: 0.95 * 20.0 / 3.8e5,
            k: 15.0,
            c: 0.4,
        };
        Model::new(raw, Curve::Ising).expect("valid")
    }

    /// A triangle-like flux with harmonics, 24 samples.
    fn samples(amp: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let x = std::f64::consts::TAU * i as f64 / n as f64;
                amp * (x.sin() + 0.2 * (3.0 * x).sin() + 0.05 * (5.0 * x + 0.3).cos())
            })
            .collect()
    }

    #[test]
    fn the_series_passes_through_odd_sample_counts_and_finds_the_extrema() {
        let b = samples(0.1, 25);
        let p = PeriodicFlux::new(&b, 1e5).unwrap();
        for (u, v) in b.iter().zip(p.flux_at_samples()) {
            assert!((u - v).abs() < 1e-14, "{u} {v}");
        }
        // The extrema found are where a fine scan of the series turns.
        let fine = 100_000;
        let series: Vec<f64> = (0..fine)
            .map(|j| p.flux(j as f64 / fine as f64 * 1e-5))
            .collect();
        let turns = (0..fine)
            .filter(|&j| {
                let (a, b, c) = (
                    series[(j + fine - 1) % fine],
                    series[j],
                    series[(j + 1) % fine],
                );
                (b - a) * (c - b) < 0.0
            })
            .count();
        assert_eq!(p.extrema(), turns);
        // The rate is the series' derivative.
        let t = 0.37e-5;
        let dt = 1e-12;
        let fd = (p.flux(t + dt) - p.flux(t - dt)) / (2.0 * dt);
        assert!((fd / p.flux_rate(t) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn aitken_reaches_the_periodic_state() {
        let model = ferrite();
        for amp in [0.02, 0.1, 0.3] {
            let p = PeriodicFlux::new(&samples(amp, 24), 1e5).unwrap();
            let fast = p.static_field(model, 1e-10).unwrap();
            let long = p.static_field_after(model, 1e-10, 40).unwrap();
            let plain = p.static_field_after(model, 1e-10, 3).unwrap();
            let rms = (long.iter().map(|v| v * v).sum::<f64>() / 24.0).sqrt();
            let dev = |x: &[f64]| {
                x.iter()
                    .zip(&long)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                    / rms
            };
            println!(
                "amp {amp}: extrapolated {:.2e}, 3 periods {:.2e}",
                dev(&fast),
                dev(&plain)
            );
            // Closer than the three periods it costs (where those are not
            // already at the integrator's level), and far below any fit
            // error.
            assert!(
                dev(&fast) < 2e-4 && dev(&fast) < dev(&plain).max(1e-8),
                "amp {amp}: {:.3e} (3 periods {:.3e})",
                dev(&fast),
                dev(&plain)
            );
        }
    }
}

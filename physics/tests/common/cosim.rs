//! The co-simulation of the adaptive compensator with an actuator of its own
//! parameters, wired as two FMU instances are: at step k the compensator
//! receives the demand u_d(t_k) and the measurement of the actuator's
//! response to its previous command, and computes v_k; the actuator, its
//! parameters those at t_k, moves to v_k (held over the step); its M plus
//! Gaussian sensor noise is the next step's measurement. The tracking error
//! of step k is the actuator's M after v_k against u_d(t_k) (the one step
//! of co-simulation delay is not counted: it is the master's, not the
//! compensator's).

use ja_physics::adaptive::{AdaptSettings, Adaptive, Estimated};
use ja_physics::{Curve, Forward, Inverse, Model, RawParams, DEFAULT_FIELD_LIMIT};

/// A fixed-seed source of standard normal numbers: splitmix64 and the
/// Box-Muller transform, written here so that runs repeat on every platform.
pub struct Gaussian {
    state: u64,
    spare: Option<f64>,
}

impl Gaussian {
    pub fn new(seed: u64) -> Gaussian {
        Gaussian {
            state: seed,
            spare: None,
        }
    }

    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        // (0, 1]: 53 random bits, never 0 (the logarithm below).
        ((z >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    pub fn next(&mut self) -> f64 {
        if let Some(x) = self.spare.take() {
            return x;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let phi = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(r * phi.sin());
        r * phi.cos()
    }
}

/// The demand's waveform, of period 1 s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Wave {
    /// Starting at 0, up first.
    Triangle,
    Sine,
}

impl Wave {
    pub fn name(self) -> &'static str {
        match self {
            Wave::Triangle => "triangle",
            Wave::Sine => "sine",
        }
    }

    /// The unit waveform at time `t` (s).
    pub fn at(self, t: f64) -> f64 {
        let phase = t - t.floor();
        match self {
            Wave::Triangle => {
                if phase < 0.25 {
                    4.0 * phase
                } else if phase < 0.75 {
                    2.0 - 4.0 * phase
                } else {
                    4.0 * phase - 4.0
                }
            }
            Wave::Sine => (2.0 * std::f64::consts::PI * phase).sin(),
        }
    }
}

/// One co-simulation run.
pub struct Run {
    pub curve: Curve,
    /// The compensator's nominal parameters.
    pub nominal: RawParams,
    /// The actuator's parameters at time t.
    pub actuator: Box<dyn Fn(f64) -> RawParams>,
    /// The demand at time t, A/m.
    pub demand: Box<dyn Fn(f64) -> f64>,
    pub steps_per_second: usize,
    pub seconds: usize,
    /// Standard deviation of the sensor noise, A/m.
    pub noise: f64,
    /// The sensor's zero error, A/m, added to every measurement.
    pub offset: f64,
    pub seed: u64,
    pub tolerance: f64,
    /// `None`: the compensator without adaptation.
    pub adapt: Option<AdaptSettings>,
}

/// What one step of a run gave.
#[derive(Debug, Clone, Copy)]
pub struct Record {
    pub u_d: f64,
    pub v: f64,
    /// The actuator's M after v.
    pub m: f64,
    pub estimates: RawParams,
    /// The actuator's parameters over the step.
    pub truth: RawParams,
}

impl Run {
    pub fn run(&self) -> Vec<Record> {
        self.run_with(|_, _| {})
    }

    /// The run, calling `watch` with the compensator after each step.
    pub fn run_with(&self, mut watch: impl FnMut(usize, &Adaptive)) -> Vec<Record> {
        let model = |raw: RawParams| Model::new(raw, self.curve).expect("valid parameters");
        let inverse = Inverse::new(model(self.nominal), self.tolerance, DEFAULT_FIELD_LIMIT)
            .expect("a valid limit");
        let settings = self
            .adapt
            .unwrap_or_else(|| AdaptSettings::new(self.nominal.ms));
        let mut compensator = Adaptive::new(inverse, settings).expect("valid settings");
        compensator
            .set_adapt(self.adapt.is_some())
            .expect("a curve to adapt on");
        let mut actuator = Forward::new(model((self.actuator)(0.0)), self.tolerance);
        let mut noise = Gaussian::new(self.seed);
        let dt = 1.0 / self.steps_per_second as f64;
        let mut m_meas = actuator.m() + self.offset + self.noise * noise.next();
        let n = self.steps_per_second * self.seconds;
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            let t = k as f64 * dt;
            let u_d = (self.demand)(t);
            let v = compensator
                .step(u_d, m_meas, dt)
                .unwrap_or_else(|e| panic!("step {k}, t = {t}: {e}"));
            let truth = (self.actuator)(t);
            actuator.set_model(model(truth));
            let m = actuator.step(v).expect("an actuator step");
            m_meas = m + self.offset + self.noise * noise.next();
            out.push(Record {
                u_d,
                v,
                m,
                estimates: compensator.estimates(),
                truth,
            });
            watch(k, &compensator);
        }
        out
    }
}

/// The largest |M - u_d| of each period (of `per_period` steps), as a
/// fraction of `amplitude`.
pub fn errors_per_period(records: &[Record], per_period: usize, amplitude: f64) -> Vec<f64> {
    records
        .chunks(per_period)
        .map(|c| c.iter().map(|r| (r.m - r.u_d).abs()).fold(0.0, f64::max) / amplitude)
        .collect()
}

/// The largest relative error of each listed estimate against the
/// actuator's value, per period (of `per_period` steps).
pub fn estimate_errors(
    records: &[Record],
    per_period: usize,
    parameters: &[Estimated],
) -> Vec<Vec<f64>> {
    records
        .chunks(per_period)
        .map(|c| {
            parameters
                .iter()
                .map(|p| {
                    c.iter()
                        .map(|r| (p.value_of(&r.estimates) / p.value_of(&r.truth) - 1.0).abs())
                        .fold(0.0, f64::max)
                })
                .collect()
        })
        .collect()
}

/// The first period from which every error of `errors` (per period) stays
/// within `bound`; `None` if the last one is not.
pub fn within_from(errors: &[Vec<f64>], bound: f64) -> Option<usize> {
    match errors.iter().rposition(|e| e.iter().any(|&x| x > bound)) {
        None => Some(0),
        Some(i) if i + 1 < errors.len() => Some(i + 1),
        Some(_) => None,
    }
}

//! The settings of the adaptation, validated.

use super::parameters::ParameterSet;
use std::fmt;

/// How the compensator adapts. Build with [`AdaptSettings::new`] (the
/// defaults for a nominal Ms) and change fields; [`AdaptSettings::check`]
/// validates them (the adaptive compensator does on construction).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptSettings {
    /// The parameters estimated (default Ms and a).
    pub parameters: ParameterSet,
    /// The forgetting time constant, s: information older than this fades
    /// (by `exp(-age/time_constant)`), so the estimates follow parameters
    /// that drift on longer time scales. Default 20 s.
    pub time_constant: f64,
    /// The standard deviation of the measurement noise on `M_meas`, A/m.
    /// Default 0.5 % of the nominal Ms.
    pub noise: f64,
    /// The largest change of an estimate per measurement, in the
    /// estimator's coordinates (relative to the nominal value: 1e-3 is
    /// 0.1 %). Default 1e-3.
    pub max_step: f64,
    /// The estimates change by at least this much at a time (in the same
    /// coordinates; smaller steps wait until the fit has moved further):
    /// each change sets the compensator's model, which restarts its
    /// integration. Default 2e-5.
    pub min_step: f64,
    /// Each estimate stays within `nominal*(1 + range)^(+-1)` (Ms, a, k) or
    /// `nominal +- range*|nominal|` (alpha, c). Default 0.5.
    pub range: f64,
    /// The estimates move in the directions the data determine to within
    /// this relative standard deviation (and elsewhere only where the data
    /// differ significantly from them). Default 1e-4.
    pub resolution: f64,
    /// A direction of the estimates known worse than the resolution still
    /// moves where the data place it further than this many of its
    /// standard deviations from the estimates (a wrong start, a drift).
    /// Default 4.
    pub significance: f64,
    /// A measurement further from the prediction than this many of its
    /// predicted standard deviations is refused. Default 20.
    pub outlier: f64,
    /// The prior relative standard deviation of the estimates around the
    /// nominal parameters (what the estimator forgets towards). Default 0.1.
    pub prior: f64,
    /// Model drift: the parameters' rates are estimated too, and the fit
    /// moves with them, so that a parameter drifting steadily is followed
    /// without the lag of the memory. Default true.
    pub drift: bool,
    /// The prior standard deviation of each parameter's rate, relative per
    /// second: how fast the parameters may be expected to drift. Default
    /// 3e-4 (0.03 % per second).
    pub drift_rate: f64,
    /// Estimate an offset of the measurement beside the parameters (a
    /// sensor's zero error, or a lasting difference of the memories), which
    /// the parameters then need not explain. Default true.
    pub offset: bool,
}

/// A setting outside its range: names it, its value and the condition, in
/// the form of the parameters' errors.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingError {
    pub name: &'static str,
    pub value: f64,
    pub condition: &'static str,
}

impl fmt::Display for SettingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid parameter {} = {}: must satisfy {}",
            self.name, self.value, self.condition
        )
    }
}

impl std::error::Error for SettingError {}

impl AdaptSettings {
    /// The defaults, with the noise level for a nominal Ms (A/m).
    pub fn new(ms: f64) -> AdaptSettings {
        AdaptSettings {
            parameters: ParameterSet::MS_A,
            time_constant: 20.0,
            noise: 5e-3 * ms,
            max_step: 1e-3,
            min_step: 2e-5,
            range: 0.5,
            resolution: 1e-4,
            significance: 4.0,
            outlier: 20.0,
            prior: 0.1,
            drift: true,
            drift_rate: 3e-4,
            offset: true,
        }
    }

    /// Every setting in its range.
    pub fn check(&self) -> Result<(), SettingError> {
        let err = |name, value, condition| {
            Err(SettingError {
                name,
                value,
                condition,
            })
        };
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if self.parameters.is_empty() {
            return err("parameters", 0.0, "at least one parameter estimated");
        }
        if !positive(self.time_constant) {
            return err(
                "time_constant",
                self.time_constant,
                "finite and time_constant > 0",
            );
        }
        if !positive(self.noise) {
            return err("noise", self.noise, "finite and noise > 0");
        }
        if !positive(self.max_step) {
            return err("max_step", self.max_step, "finite and max_step > 0");
        }
        if !(self.min_step.is_finite() && self.min_step >= 0.0 && self.min_step < self.max_step) {
            return err(
                "min_step",
                self.min_step,
                "finite and 0 <= min_step < max_step",
            );
        }
        if !(self.range > 0.0 && self.range < 1.0) {
            return err("range", self.range, "0 < range < 1");
        }
        if !positive(self.resolution) {
            return err("resolution", self.resolution, "finite and resolution > 0");
        }
        if !(self.significance.is_finite() && self.significance >= 1.0) {
            return err(
                "significance",
                self.significance,
                "finite and significance >= 1",
            );
        }
        if !positive(self.drift_rate) {
            return err("drift_rate", self.drift_rate, "finite and drift_rate > 0");
        }
        if !(self.outlier.is_finite() && self.outlier >= 1.0) {
            return err("outlier", self.outlier, "finite and outlier >= 1");
        }
        if !positive(self.prior) {
            return err("prior", self.prior, "finite and prior > 0");
        }
        Ok(())
    }
}

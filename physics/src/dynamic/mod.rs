//! Hysteresis at the operating frequency: the field separation of
//! classical eddy-current and excess losses on top of the static model
//! (docs/model.md, "Dynamic field").
//!
//! The applied field is the static model's field for the flux density plus
//! a field that grows with the rate of the flux:
//! `H = H_hyst(B) + H_lin + k_x |dB/dt|^(1/2) sign(dB/dt)`, with
//! `B = mu0 (H_hyst + M)` and `M` the static model's magnetization at
//! `H_hyst`. `H_lin` is linear in B: `H_lin = k_e dB/dt` with
//! `k_e = sigma d^2 / 12` for laminations of thickness `d` and conductivity
//! `sigma` (`sigma r^2 / 8` for a round rod of radius `r`) and `k_x` the
//! excess coefficient (Bertotti; the terms of Jiles' 1994 frequency-dependent
//! model); with a relaxation time `tau > 0` and the second-order term of the
//! lamination's expansion `k_2 = epsilon d^2 / 12` (the permittivity
//! `epsilon`, which makes the high-permeability ferrites' dimensional
//! resonance), `H_lin = G(s) B`, `G(s) = (k_e s + k_2 s^2) / (1 + tau s)`
//! (docs/model.md, "The dynamic field"). All zero: the static model.
//!
//! Driven by the flux ([`flux`]) or by the desired magnetization (the
//! compensator, [`compensator`]) the dynamic field is explicit: the static
//! operator gives `H_hyst`, the input's path its rate. Driven by the field
//! (the actuator, [`actuator`]) it is an ODE in time for `H_hyst`, which
//! [`rosenbrock`] integrates with error control, stiff or not.

pub mod actuator;
pub mod compensator;
pub mod flux;
pub mod rosenbrock;

use crate::integrator::exponential::phi_1_to_4;
use crate::params::{ParamError, ParamName};

/// An input over one step: from `start`, moving at `rate` per second, for
/// `duration` seconds (`duration >= 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    pub start: f64,
    pub rate: f64,
    pub duration: f64,
}

impl Ramp {
    /// The line from `from` to `to` over `duration` (a held input where they
    /// are equal; no rate over a zero duration).
    pub fn between(from: f64, to: f64, duration: f64) -> Ramp {
        let rate = if duration > 0.0 {
            (to - from) / duration
        } else {
            0.0
        };
        Ramp {
            start: from,
            rate,
            duration,
        }
    }

    /// The value after `tau` seconds.
    #[inline]
    pub fn at(&self, tau: f64) -> f64 {
        self.start + self.rate * tau
    }

    /// The value at the end.
    #[inline]
    pub fn end(&self) -> f64 {
        self.at(self.duration)
    }
}

/// The eddy-current field's geometry: the cross-section its currents
/// circulate in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EddyGeometry {
    /// Laminations of thickness `d`: `k_e = sigma d^2 / 12`.
    Lamination,
    /// A round rod of radius `d`: `k_e = sigma d^2 / 8`.
    Rod,
}

impl EddyGeometry {
    /// `k_e` for conductivity `sigma` (S/m) and size `d` (m), in A s/(m T).
    pub fn coefficient(self, sigma: f64, d: f64) -> f64 {
        let factor = match self {
            EddyGeometry::Lamination => 1.0 / 12.0,
            EddyGeometry::Rod => 1.0 / 8.0,
        };
        sigma * (d * d) * factor
    }
}

/// The dynamic field's parameters as given (unchecked): conductivity
/// `sigma` (S/m), the size `d` (m) of the eddy currents' `geometry`, and the
/// excess coefficient `k_exc` (A/m per (T/s)^(1/2)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicParams {
    pub sigma: f64,
    pub d: f64,
    pub geometry: EddyGeometry,
    pub k_exc: f64,
    /// The permittivity of the second-order term, F/m.
    pub epsilon: f64,
    /// The relaxation time of the linear dynamic field, s.
    pub tau: f64,
}

impl DynamicParams {
    /// No dynamic field, 1 mm laminations.
    pub const NONE: DynamicParams = DynamicParams {
        sigma: 0.0,
        d: 1e-3,
        geometry: EddyGeometry::Lamination,
        k_exc: 0.0,
        epsilon: 0.0,
        tau: 0.0,
    };

    /// The coefficients, checked.
    pub fn losses(&self) -> Result<Losses, ParamError> {
        let err = |name, value, condition| {
            Err(ParamError {
                name,
                value,
                condition,
            })
        };
        if !(self.epsilon.is_finite() && self.epsilon >= 0.0) {
            return err(ParamName::Epsilon, self.epsilon, "finite and epsilon >= 0");
        }
        if !(self.tau.is_finite() && self.tau >= 0.0) {
            return err(ParamName::Tau, self.tau, "finite and tau >= 0");
        }
        if self.epsilon > 0.0 && self.tau == 0.0 {
            return err(
                ParamName::Epsilon,
                self.epsilon,
                "epsilon = 0 where tau = 0 (the second-order term acts through the relaxation)",
            );
        }
        let losses = Losses::new(self.sigma, self.d, self.geometry, self.k_exc)?;
        let second = self.geometry.coefficient(self.epsilon, self.d);
        if !second.is_finite() {
            return err(ParamName::Epsilon, self.epsilon, "epsilon*d^2 finite");
        }
        Ok(Losses {
            second,
            tau: self.tau,
            ..losses
        })
    }
}

/// The coefficients of the dynamic field, checked: finite and `>= 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Losses {
    /// `k_e`, A s/(m T): the classical eddy-current field per unit of dB/dt.
    eddy: f64,
    /// `k_x`, A/m per (T/s)^(1/2): the excess field.
    excess: f64,
    /// `k_2`, A s^2/(m T): the second-order term (with `tau > 0` only).
    second: f64,
    /// `tau`, s: the linear field's relaxation time (0: none).
    tau: f64,
}

/// The loss power density `H dB/dt` (W/m^3) split into its parts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Power {
    /// `H_hyst dB/dt`: the static model's (its cycle integral is the
    /// hysteresis loss; within a cycle it also carries the stored energy).
    pub hysteresis: f64,
    /// `k_e (dB/dt)^2`.
    pub eddy: f64,
    /// `k_x |dB/dt|^(3/2)`.
    pub excess: f64,
}

impl Power {
    pub fn total(&self) -> f64 {
        self.hysteresis + self.eddy + self.excess
    }
}

impl Losses {
    /// No dynamic field: the static model.
    pub const NONE: Losses = Losses {
        eddy: 0.0,
        excess: 0.0,
        second: 0.0,
        tau: 0.0,
    };

    /// From the conductivity `sigma` (S/m), the size `d` (m) of `geometry`
    /// and the excess coefficient `k_exc` (A/m per (T/s)^(1/2)).
    pub fn new(
        sigma: f64,
        d: f64,
        geometry: EddyGeometry,
        k_exc: f64,
    ) -> Result<Losses, ParamError> {
        let err = |name, value, condition| {
            Err(ParamError {
                name,
                value,
                condition,
            })
        };
        if !(sigma.is_finite() && sigma >= 0.0) {
            return err(ParamName::Sigma, sigma, "finite and sigma >= 0");
        }
        if !(d.is_finite() && d > 0.0) {
            return err(ParamName::Thickness, d, "finite and d > 0");
        }
        if !(k_exc.is_finite() && k_exc >= 0.0) {
            return err(ParamName::Excess, k_exc, "finite and k_exc >= 0");
        }
        let eddy = geometry.coefficient(sigma, d);
        if !eddy.is_finite() {
            return err(ParamName::Sigma, sigma, "sigma*d^2 finite");
        }
        Ok(Losses {
            eddy,
            excess: k_exc,
            second: 0.0,
            tau: 0.0,
        })
    }

    /// From the coefficients themselves (`k_e` in A s/(m T), `k_x`).
    pub fn from_coefficients(k_e: f64, k_x: f64) -> Result<Losses, ParamError> {
        Losses::new(k_e, 1.0, EddyGeometry::Lamination, k_x).map(|_| Losses {
            eddy: k_e,
            excess: k_x,
            second: 0.0,
            tau: 0.0,
        })
    }

    /// With the relaxation: `k_2` (A s^2/(m T)) and `tau` (s) beside `k_e`
    /// and `k_x` (checked as [`DynamicParams::losses`] does).
    pub fn with_relaxation(k_e: f64, k_x: f64, k_2: f64, tau: f64) -> Result<Losses, ParamError> {
        DynamicParams {
            sigma: k_e,
            d: 1.0,
            geometry: EddyGeometry::Lamination,
            k_exc: k_x,
            epsilon: k_2,
            tau,
        }
        .losses()
        .map(|_| Losses {
            eddy: k_e,
            excess: k_x,
            second: k_2,
            tau,
        })
    }

    pub fn second(&self) -> f64 {
        self.second
    }

    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// The linear field relaxes (`tau > 0`): it has a state.
    pub fn relaxes(&self) -> bool {
        self.tau > 0.0
    }

    /// `G(j omega)` as `(re, im)`: the linear dynamic field of a flux
    /// `B = Re(b e^(j omega t))` is `Re(G(j omega) b e^(j omega t))`.
    pub fn linear_response(&self, omega: f64) -> (f64, f64) {
        let (ke, k2, tau) = (self.eddy, self.second, self.tau);
        let w2 = omega * omega;
        let den = 1.0 + tau * tau * w2;
        (
            (ke * tau - k2) * w2 / den,
            (ke * omega + k2 * tau * w2 * omega) / den,
        )
    }

    /// The linear field's state after `duration` of a flux rate `rate`
    /// (T/s) from the state `w`: `tau dw/dt = rate - w`, exactly (the rate
    /// without a relaxation).
    pub fn relaxed(&self, w: f64, rate: f64, duration: f64) -> f64 {
        if self.tau > 0.0 {
            rate + (w - rate) * (-duration / self.tau).exp()
        } else {
            rate
        }
    }

    /// The linear field's state after `duration` from the state `w` along a
    /// flux rate given at four equally spaced times of the interval (its
    /// start, a third, two thirds, its end): exact for the cubic through them
    /// (the integral of the cubic against the relaxation's exponential, by
    /// the phi functions).
    pub fn relaxed_along(&self, w: f64, rates: [f64; 4], duration: f64) -> f64 {
        if self.tau <= 0.0 {
            return rates[3];
        }
        let [r0, r1, r2, r3] = rates;
        // The cubic in the interval's fraction, from its forward differences.
        let (d1, d2, d3) = (r1 - r0, r2 - 2.0 * r1 + r0, r3 - 3.0 * r2 + 3.0 * r1 - r0);
        let c = [r0, 3.0 * d1 - 1.5 * d2 + d3, 4.5 * d2 - 4.5 * d3, 4.5 * d3];
        // w(h) = e^-x w + sum_k c_k x k! phi_(k+1)(-x), x = h/tau.
        let x = duration / self.tau;
        let phi = phi_1_to_4(-x);
        let factorial = [1.0, 1.0, 2.0, 6.0];
        let forced: f64 = (0..4).map(|k| c[k] * x * factorial[k] * phi[k]).sum();
        (-x).exp() * w + forced
    }

    /// The linear field at the flux rate `rate` with the state `w`:
    /// `G(s) = k_2/tau s + (k_e - k_2/tau) s/(1 + tau s)`.
    #[inline]
    pub fn linear_field(&self, rate: f64, w: f64) -> f64 {
        if self.tau > 0.0 {
            let instant = self.second / self.tau;
            instant * rate + (self.eddy - instant) * w
        } else {
            self.eddy * rate
        }
    }

    pub fn eddy(&self) -> f64 {
        self.eddy
    }

    pub fn excess(&self) -> f64 {
        self.excess
    }

    /// Both coefficients zero: the static model, which the operators then
    /// run as they do without this module.
    #[inline]
    pub fn is_static(&self) -> bool {
        self.eddy == 0.0 && self.excess == 0.0 && self.second == 0.0
    }

    /// The dynamic field `R(b_rate)` at the flux rate `b_rate` (T/s), in the
    /// steady state of the linear field's relaxation.
    #[inline]
    pub fn field(&self, b_rate: f64) -> f64 {
        self.eddy * b_rate + self.excess * b_rate.abs().sqrt().copysign(b_rate)
    }

    /// The dynamic field at the flux rate `b_rate` with the linear field's
    /// state `w` (the rate itself without a relaxation).
    #[inline]
    pub fn field_with(&self, b_rate: f64, w: f64) -> f64 {
        if self.tau > 0.0 {
            self.linear_field(b_rate, w) + self.excess * b_rate.abs().sqrt().copysign(b_rate)
        } else {
            self.field(b_rate)
        }
    }

    /// The part of the dynamic field that answers the rate at an instant:
    /// `k_2/tau` with a relaxation, else `k_e` (the rest follows the state).
    #[inline]
    fn instant(&self) -> f64 {
        if self.tau > 0.0 {
            self.second / self.tau
        } else {
            self.eddy
        }
    }

    /// The field can drive the flux at a finite rate: its dynamic field has
    /// a part that answers the rate at an instant (or there is none at all).
    pub fn can_be_driven_by_field(&self) -> bool {
        self.is_static() || self.instant() > 0.0 || self.excess > 0.0
    }

    /// As [`Losses::rate`], where the linear field's state is `w`: the rate
    /// at which the dynamic field is `g`, and its derivative by `g`.
    #[inline]
    pub fn rate_with(&self, g: f64, w: f64) -> (f64, f64) {
        if self.tau > 0.0 {
            let ke = self.instant();
            let g = g - (self.eddy - ke) * w;
            invert(ke, self.excess, g)
        } else {
            self.rate(g)
        }
    }

    /// `d(rate)/dw` per `d(rate)/dg` in [`Losses::rate_with`]: the rate
    /// moves with the state as with `-(k_e - k_2/tau) w`.
    pub fn state_weight(&self) -> f64 {
        if self.tau > 0.0 {
            self.eddy - self.instant()
        } else {
            0.0
        }
    }

    /// The flux rate at which the dynamic field is `g`, `R^-1(g)`, and its
    /// derivative `dR^-1/dg` (`R` is increasing and unbounded, so both are
    /// defined for every `g` where a coefficient is nonzero). With `s` the
    /// rate's square root, `k_e s^2 + k_x s = |g|`, solved without
    /// cancellation.
    #[inline]
    pub fn rate(&self, g: f64) -> (f64, f64) {
        invert(self.eddy, self.excess, g)
    }

    /// The loss power at the static field `h_hyst`, flux rate `b_rate` and
    /// the linear field's state `w` (its eddy part is the linear field's).
    pub fn power_with(&self, h_hyst: f64, b_rate: f64, w: f64) -> Power {
        if self.tau > 0.0 {
            Power {
                eddy: self.linear_field(b_rate, w) * b_rate,
                ..self.power(h_hyst, b_rate)
            }
        } else {
            self.power(h_hyst, b_rate)
        }
    }

    /// The loss power at the static field `h_hyst` and flux rate `b_rate`.
    pub fn power(&self, h_hyst: f64, b_rate: f64) -> Power {
        Power {
            hysteresis: h_hyst * b_rate,
            eddy: self.eddy * b_rate * b_rate,
            excess: self.excess * b_rate.abs() * b_rate.abs().sqrt(),
        }
    }
}

/// The rate `x` at which `k_e x + k_x |x|^(1/2) sign(x) = g`, and `dx/dg`.
#[inline]
fn invert(ke: f64, kx: f64, g: f64) -> (f64, f64) {
    if g == 0.0 {
        // At rest: the slope is 1/k_e without excess, 0 with it.
        return (0.0, if kx > 0.0 { 0.0 } else { 1.0 / ke });
    }
    let s = 2.0 * g.abs() / (kx + (kx * kx + 4.0 * ke * g.abs()).sqrt());
    let rate = (s * s).copysign(g);
    // dR/dx = k_e + k_x / (2 s): its reciprocal, 2s / (2 k_e s + k_x).
    let slope = 2.0 * s / (2.0 * ke * s + kx);
    (rate, slope)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_inverts_the_dynamic_field() {
        for (ke, kx) in [(1e-3, 0.0), (0.0, 0.3), (2e-4, 0.05), (1e-9, 1e-6)] {
            let l = Losses::from_coefficients(ke, kx).unwrap();
            for x in [-1e6, -3.0, -1e-9, 0.0, 1e-12, 0.5, 7.0, 2e5] {
                let g = l.field(x);
                let (back, slope) = l.rate(g);
                assert!(
                    (back - x).abs() <= 1e-12 * x.abs(),
                    "{ke} {kx}: {x} -> {g} -> {back}"
                );
                // The slope against a central difference of R^-1.
                if x != 0.0 {
                    let dg = 1e-6 * g.abs();
                    let fd = (l.rate(g + dg).0 - l.rate(g - dg).0) / (2.0 * dg);
                    assert!(
                        (slope / fd - 1.0).abs() < 1e-5,
                        "{ke} {kx} at {x}: {slope} vs {fd}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_relaxing_linear_field_is_its_transfer_function() {
        // A sine of B through the time-domain state (exact per step for a
        // piecewise-linear flux, fine steps here) against G(j omega):
        // the steady state's amplitude and phase.
        let l = Losses::with_relaxation(0.2, 0.0, 3e-7, 2e-6).unwrap();
        let omega = 2.0 * std::f64::consts::PI * 2e5;
        let n = 20_000usize;
        let period = 2.0 * std::f64::consts::PI / omega;
        let dt = period / n as f64;
        let mut w = 0.0;
        let mut b_prev = 0.0f64;
        let mut h = vec![];
        for i in 1..=5 * n {
            let b = (omega * i as f64 * dt).sin();
            let rate = (b - b_prev) / dt;
            w = l.relaxed(w, rate, dt);
            if i > 4 * n {
                h.push(l.linear_field(rate, w));
            }
            b_prev = b;
        }
        let (re, im) = l.linear_response(omega);
        let mut worst: f64 = 0.0;
        for (k, hk) in h.iter().enumerate() {
            // The rate over a step is that of its midpoint.
            let t = (4 * n + k + 1) as f64 * dt - 0.5 * dt;
            let want = re * (omega * t).sin() + im * (omega * t).cos();
            worst = worst.max((hk - want).abs());
        }
        let scale = (re * re + im * im).sqrt();
        assert!(worst < 1e-3 * scale, "{worst:e} of {scale:e}");
        // Without a relaxation: the classical eddy field.
        let plain = Losses::from_coefficients(0.2, 0.0).unwrap();
        assert_eq!(plain.linear_response(omega), (0.0, 0.2 * omega));
        assert_eq!(plain.linear_field(3.0, 7.0), 0.2 * 3.0);
    }

    #[test]
    fn the_state_relaxes_along_a_cubic_rate_exactly() {
        // tau dw/dt = r(t) - w with a cubic r, against a fine RK4 integration,
        // for intervals short and long against tau.
        let l = Losses::with_relaxation(0.1, 0.0, 1e-7, 1e-6).unwrap();
        let r = |t: f64| 3.0 + 2e6 * t - 4e12 * t * t + 1e18 * t * t * t;
        for h in [1e-8, 3e-7, 1e-6, 2e-5] {
            let rates = [r(0.0), r(h / 3.0), r(2.0 * h / 3.0), r(h)];
            let got = l.relaxed_along(0.5, rates, h);
            let n = 200_000;
            let d = h / n as f64;
            let f = |t: f64, w: f64| (r(t) - w) / 1e-6;
            let mut w = 0.5;
            for i in 0..n {
                let t = i as f64 * d;
                let k1 = f(t, w);
                let k2 = f(t + 0.5 * d, w + 0.5 * d * k1);
                let k3 = f(t + 0.5 * d, w + 0.5 * d * k2);
                let k4 = f(t + d, w + d * k3);
                w += d / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
            assert!(
                (got - w).abs() <= 1e-9 * w.abs().max(1.0),
                "h {h}: {got} vs {w}"
            );
        }
        // A constant rate: the closed form.
        let got = l.relaxed_along(0.0, [2.0; 4], 1e-6);
        assert!((got - 2.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-15);
    }

    #[test]
    fn a_second_order_term_needs_a_relaxation() {
        let mut p = DynamicParams::NONE;
        p.epsilon = 1e-6;
        assert!(p
            .losses()
            .unwrap_err()
            .to_string()
            .contains("where tau = 0"));
        p.tau = 1e-6;
        assert!(!p.losses().unwrap().is_static());
        p.tau = -1.0;
        assert!(p
            .losses()
            .unwrap_err()
            .to_string()
            .contains("invalid parameter tau"));
    }

    #[test]
    fn invalid_coefficients_are_refused_with_their_names() {
        let err = |r: Result<Losses, ParamError>| r.unwrap_err().to_string();
        assert!(err(Losses::new(-1.0, 1e-3, EddyGeometry::Lamination, 0.0)).contains("sigma"));
        assert!(err(Losses::new(1.0, 0.0, EddyGeometry::Rod, 0.0)).contains("invalid parameter d"));
        assert!(err(Losses::new(1.0, 1e-3, EddyGeometry::Rod, f64::NAN)).contains("k_exc"));
        assert!(err(Losses::new(1e300, 1e200, EddyGeometry::Rod, 0.0)).contains("sigma*d^2"));
        assert!(Losses::new(0.0, 1.0, EddyGeometry::Lamination, 0.0)
            .unwrap()
            .is_static());
    }

    #[test]
    fn the_eddy_coefficients_are_the_classical_losses() {
        // The classical loss of a lamination under a uniform dB/dt, from its
        // current density J = sigma x dB/dt (x from the midplane): the mean
        // of sigma (x dB/dt)^2 over the thickness is sigma d^2 (dB/dt)^2/12;
        // of a rod (J = sigma (rho/2) dB/dt), over its section, sigma r^2
        // (dB/dt)^2 / 8. The field is the power over dB/dt.
        let (sigma, d, rate) = (2.0e6, 3e-4, 1.5e3);
        let n = 200_000;
        let lamination: f64 = (0..n)
            .map(|i| {
                let x = d * ((i as f64 + 0.5) / n as f64 - 0.5);
                sigma * (x * rate).powi(2)
            })
            .sum::<f64>()
            / n as f64;
        let rod: f64 = (0..n)
            .map(|i| {
                let rho = d * (i as f64 + 0.5) / n as f64;
                sigma * (0.5 * rho * rate).powi(2) * 2.0 * rho / (d * d)
            })
            .sum::<f64>()
            * (d / n as f64);
        for (geometry, power) in [
            (EddyGeometry::Lamination, lamination),
            (EddyGeometry::Rod, rod),
        ] {
            let l = Losses::new(sigma, d, geometry, 0.0).unwrap();
            assert!(
                (l.field(rate) * rate / power - 1.0).abs() < 1e-8,
                "{geometry:?}"
            );
            assert!((l.power(0.0, rate).eddy / power - 1.0).abs() < 1e-8);
        }
    }
}

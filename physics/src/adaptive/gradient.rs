//! `F(H, M; delta)` with its partial derivatives in M and in the five
//! parameters, on one branch of the pinning switch: the coefficients of the
//! sensitivity equation `dS/dH = F_M S + F_p` (docs/adaptive.md).

use super::parameters::{Estimated, PARAMETER_COUNT};
use crate::direction::Direction;
use crate::susceptibility::{Model, POLE_FLOOR};

/// `F` and its partial derivatives at one point (H fixed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gradient {
    pub f: f64,
    /// `dF/dM` at fixed H and parameters.
    pub df_dm: f64,
    /// `dF/dp` at fixed (H, M), in the order of [`Estimated::ALL`].
    pub df_dp: [f64; PARAMETER_COUNT],
    /// `delta*(Man - M)`: the pinning switch (dtilde = 1 where it is > 0).
    pub switch: f64,
}

/// The index of a derivative in the chain below: M first, then the
/// parameters in the order of [`Estimated::ALL`].
const M: usize = 0;
const VARIABLES: usize = 1 + PARAMETER_COUNT;

const fn variable(p: Estimated) -> usize {
    1 + p as usize
}

/// `delta*(Man - M)` with the arithmetic of [`gradient`]'s `switch`: the
/// pinning switch (dtilde = 1 where it is > 0).
#[inline]
pub fn switch(model: &Model, h: f64, m: f64, dir: Direction) -> f64 {
    let p = &model.params;
    let z = (h + p.alpha() * m) * (1.0 / p.a());
    dir.sign() * (p.ms() * model.curve.eval(z).value - m)
}

/// `F` and its partial derivatives on the branch `irreversible` (dtilde = 1
/// if true) when given, else on the point's own (`delta*(Man - M) > 0`), with
/// the pole rule: where it floors the pinning denominator at
/// `POLE_FLOOR*k`, that denominator depends on k alone. `None` for a curve
/// without its second derivative in closed form (the anisotropic curve).
///
/// The formula of docs/model.md differentiated by the chain rule:
/// `He = H + alpha M`, `z = He/a`, `Man = Ms f(z)`, `Man' = (Ms/a) f'(z)`,
/// `Man'' = (Ms/a^2) f''(z)`; `s = delta (Man - M)`,
/// `P = k - alpha/(1-c) s`, `N = s/P + c Man'` (`s/P` only where dtilde =
/// 1), `Q = 1 - c alpha Man'`, `F = N/Q`.
pub fn gradient(
    model: &Model,
    h: f64,
    m: f64,
    dir: Direction,
    irreversible: Option<bool>,
) -> Option<Gradient> {
    let p = &model.params;
    let (ms, a, alpha, k, c) = (p.ms(), p.a(), p.alpha(), p.k(), p.c());
    let z = (h + alpha * m) * (1.0 / a);
    let (q, curvature) = model.curve.with_curvature(z)?;
    let delta = dir.sign();
    let man = ms * q.value;
    let man1 = ms / a * q.slope;
    let man2 = ms / (a * a) * curvature;

    // Derivatives of Man and Man' in (M, Ms, a, alpha, k, c): through z
    // (dz/dM = alpha/a, dz/da = -z/a, dz/dalpha = M/a) and the explicit
    // factors Ms and 1/a.
    let mut d_man = [0.0; VARIABLES];
    let mut d_man1 = [0.0; VARIABLES];
    d_man[M] = alpha * man1;
    d_man1[M] = alpha * man2;
    d_man[variable(Estimated::Ms)] = q.value;
    d_man1[variable(Estimated::Ms)] = man1 / ms;
    d_man[variable(Estimated::A)] = -man1 * z;
    d_man1[variable(Estimated::A)] = -man1 / a - man2 * z;
    d_man[variable(Estimated::Alpha)] = man1 * m;
    d_man1[variable(Estimated::Alpha)] = man2 * m;

    let s = delta * (man - m);
    let mut d_s = [0.0; VARIABLES];
    for i in 0..VARIABLES {
        d_s[i] = delta * d_man[i];
    }
    d_s[M] -= delta;

    let mut irr = 0.0;
    let mut d_irr = [0.0; VARIABLES];
    if irreversible.unwrap_or(s > 0.0) {
        let one_minus_c = 1.0 - c;
        let alphat = alpha / one_minus_c;
        let pinning = k - alphat * s;
        let floor = POLE_FLOOR * k;
        let mut d_pin = [0.0; VARIABLES];
        let pin = if pinning < floor {
            d_pin[variable(Estimated::K)] = POLE_FLOOR;
            floor
        } else {
            for i in 0..VARIABLES {
                d_pin[i] = -alphat * d_s[i];
            }
            d_pin[variable(Estimated::K)] += 1.0;
            d_pin[variable(Estimated::Alpha)] -= s / one_minus_c;
            d_pin[variable(Estimated::C)] -= alphat / one_minus_c * s;
            pinning
        };
        let inv = 1.0 / pin;
        irr = s * inv;
        for i in 0..VARIABLES {
            d_irr[i] = (d_s[i] - irr * d_pin[i]) * inv;
        }
    }

    let num = irr + c * man1;
    let den = 1.0 - c * alpha * man1;
    let f = num / den;
    let mut d_f = [0.0; VARIABLES];
    for i in 0..VARIABLES {
        let mut d_num = d_irr[i] + c * d_man1[i];
        let mut d_den = -c * alpha * d_man1[i];
        if i == variable(Estimated::C) {
            d_num += man1;
            d_den -= alpha * man1;
        }
        if i == variable(Estimated::Alpha) {
            d_den -= c * man1;
        }
        d_f[i] = (d_num - f * d_den) / den;
    }
    let mut df_dp = [0.0; PARAMETER_COUNT];
    df_dp.copy_from_slice(&d_f[1..]);
    Some(Gradient {
        f,
        df_dm: d_f[M],
        df_dp,
        switch: s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Curve, RawParams, PAPER};

    fn with(raw: RawParams, p: Estimated, value: f64) -> RawParams {
        let mut r = raw;
        p.set_in(&mut r, value);
        r
    }

    /// F on a fixed branch by the model's own fraction (a different
    /// arrangement of the same formula).
    fn f_of(raw: RawParams, curve: Curve, h: f64, m: f64, dir: Direction, irr: bool) -> f64 {
        let model = Model::new(raw, curve).expect("valid parameters");
        let f = model.fraction_on(h, m, dir, Some(irr));
        f.num / f.den
    }

    #[test]
    fn derivatives_are_the_central_differences_of_f() {
        // Both branches, both directions, fields through saturation and
        // offsets past the pole (|D| > k/alphat): against central differences
        // of the model's fraction, away from the pole floor's kink.
        let mut checked = 0;
        for curve in [Curve::Ising, Curve::Langevin] {
            let model = Model::new(PAPER, curve).expect("the paper's parameters");
            for i in -12..=12 {
                let h = i as f64 * 2.5e4 + 1234.5;
                for j in -10..=10 {
                    let m = model.anhysteretic(h).0 + j as f64 * 1.5e4 + 17.0;
                    for dir in [Direction::Up, Direction::Down] {
                        for irr in [false, true] {
                            let g = gradient(&model, h, m, dir, Some(irr)).expect("a closed form");
                            let f = f_of(PAPER, curve, h, m, dir, irr);
                            // Past the switch the irreversible term cancels the
                            // reversible one in part: rounding of the terms.
                            let reversible = f_of(PAPER, curve, h, m, dir, false);
                            let bound = 1e-13 * (f.abs() + 2.0 * reversible.abs())
                                + 1e-15 * m.abs() / PAPER.k;
                            assert!((g.f - f).abs() <= bound, "{h} {m}: {} {f}", g.f);
                            let l = model
                                .linearization_on(h, m, dir, Some(irr))
                                .expect("closed");
                            assert!((g.df_dm - l.df_dm).abs() <= 1e-12 * l.df_dm.abs() + 1e-18);
                            // Skip points whose neighbourhood crosses the floor.
                            let pin = PAPER.k - PAPER.alpha / (1.0 - PAPER.c) * g.switch;
                            if irr && (pin - POLE_FLOOR * PAPER.k).abs() < 0.05 * PAPER.k {
                                continue;
                            }
                            for p in Estimated::ALL {
                                let x = p.value_of(&PAPER);
                                // Richardson's extrapolation of two central
                                // differences: truncation ~ e^4 (near the pole
                                // floor F is far from linear in the parameters).
                                let central = |e: f64| {
                                    let up = f_of(with(PAPER, p, x + e), curve, h, m, dir, irr);
                                    let down = f_of(with(PAPER, p, x - e), curve, h, m, dir, irr);
                                    (up - down) / (2.0 * e)
                                };
                                let e = 1e-4 * x.abs();
                                let fd = (4.0 * central(0.5 * e) - central(e)) / 3.0;
                                let d = g.df_dp[p as usize];
                                // Rounding ~ 1e-16 F / e.
                                let bound = 1e-7 * d.abs() + 1e-9 * f.abs() / x.abs();
                                assert!(
                                    (d - fd).abs() <= bound,
                                    "{curve:?} {p:?} H {h} M {m} {dir:?} irr {irr}: {d} {fd}"
                                );
                                checked += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(checked > 15000, "{checked}");
    }

    #[test]
    fn the_anisotropic_curve_has_no_gradient() {
        let curve = Curve::Anisotropic { beta: 1.0, t: 1.0 };
        let model = Model::new(PAPER, curve).expect("valid");
        assert!(gradient(&model, 1e4, 0.0, Direction::Up, None).is_none());
    }
}

//! The uncondensed Jiles-Atherton model, as an independent reference.
//!
//! State `Mirr`, with `dMirr/dH = dtilde*(Man - Mirr)/(k*delta - alpha*(Man - Mirr))`
//! (paper eq. 3 as corrected in docs/model.md) and M solved implicitly at every
//! point from `M = c*Man(H + alpha*M) + (1-c)*Mirr` (eqs. 4, 5). Integrated by
//! classical fixed-step RK4 with the dtilde switch located by bisection of the
//! step length. It shares nothing with the crate except the parameter values
//! and the Langevin/tanh functions written out again here; the anisotropic
//! curve is the energy average over the angle of energy_average.rs.

use super::energy_average::energy_average_fixed;

#[derive(Clone, Copy, Debug)]
pub enum RefCurve {
    Ising,
    Langevin,
    /// `t*<cos theta> + (1-t)*L(z)` with `kappa = K_an/(mu0 Ms a)` and the
    /// easy-axis angle psi, as published (Ramesh, Jiles and Bi).
    Anisotropic {
        kappa: f64,
        psi: f64,
        t: f64,
    },
}

#[derive(Clone, Copy, Debug)]
pub struct RefParams {
    pub ms: f64,
    pub a: f64,
    pub alpha: f64,
    pub k: f64,
    pub c: f64,
    pub curve: RefCurve,
}

fn langevin(z: f64) -> f64 {
    if z.abs() < 1e-2 {
        let w = z * z;
        z * (1.0 / 3.0 - w / 45.0 + 2.0 * w * w / 945.0 - w * w * w / 4725.0)
    } else {
        1.0 / z.tanh() - 1.0 / z
    }
}

impl RefParams {
    /// The parameter values of `raw` with the reference's own curve.
    pub fn of(raw: ja_physics::RawParams, curve: RefCurve) -> RefParams {
        RefParams {
            ms: raw.ms,
            a: raw.a,
            alpha: raw.alpha,
            k: raw.k,
            c: raw.c,
            curve,
        }
    }

    pub fn man(&self, he: f64) -> f64 {
        let z = he / self.a;
        self.ms
            * match self.curve {
                RefCurve::Ising => z.tanh(),
                RefCurve::Langevin => langevin(z),
                RefCurve::Anisotropic { kappa, psi, t } => {
                    t * energy_average_fixed(z, kappa, psi) + (1.0 - t) * langevin(z)
                }
            }
    }

    /// dMan/dHe by a central difference (the reference needs no closed form).
    fn dman(&self, he: f64) -> f64 {
        let d = 1e-4 * self.a;
        (self.man(he + d) - self.man(he - d)) / (2.0 * d)
    }

    /// M from `M = c*Man(H + alpha*M) + (1-c)*Mirr` by Newton's method.
    pub fn total(&self, h: f64, mirr: f64, guess: f64) -> f64 {
        if self.c == 0.0 {
            return mirr;
        }
        let mut m = guess;
        for _ in 0..60 {
            let he = h + self.alpha * m;
            let phi = m - self.c * self.man(he) - (1.0 - self.c) * mirr;
            let dphi = 1.0 - self.c * self.alpha * self.dman(he);
            let step = phi / dphi;
            m -= step;
            if step.abs() <= 1e-15 * self.ms {
                break;
            }
        }
        m
    }

    /// `Man - Mirr` at (H, Mirr).
    fn gap(&self, h: f64, mirr: f64, m: f64) -> f64 {
        self.man(h + self.alpha * m) - mirr
    }

    fn dmirr(&self, h: f64, mirr: f64, delta: f64, guess: f64) -> (f64, f64) {
        let m = self.total(h, mirr, guess);
        let g = self.gap(h, mirr, m);
        let rate = if delta * g > 0.0 {
            // The project's pole rule: pinning k - alpha*|Man - Mirr| floored at 1% of k.
            let pinning = (self.k - self.alpha * g.abs()).max(0.01 * self.k);
            // g/(k*delta - alpha*g) with sign(g) = delta: |g|/(k - alpha*|g|) >= 0.
            g.abs() / pinning
        } else {
            0.0
        };
        (rate, m)
    }
}

/// The reference state: H, Mirr, and M (kept as Newton's starting guess).
#[derive(Clone, Copy, Debug)]
pub struct Reference {
    pub p: RefParams,
    pub h: f64,
    pub mirr: f64,
    pub m: f64,
    /// Fixed RK4 step length, A/m.
    pub dh: f64,
}

impl Reference {
    pub fn new(p: RefParams, dh: f64) -> Reference {
        Reference {
            p,
            h: 0.0,
            mirr: 0.0,
            m: 0.0,
            dh,
        }
    }

    fn rk4(&self, h0: f64, mirr: f64, m: f64, step: f64, delta: f64) -> (f64, f64) {
        let p = &self.p;
        let (k1, m1) = p.dmirr(h0, mirr, delta, m);
        let (k2, m2) = p.dmirr(h0 + step / 2.0, mirr + step / 2.0 * k1, delta, m1);
        let (k3, m3) = p.dmirr(h0 + step / 2.0, mirr + step / 2.0 * k2, delta, m2);
        let (k4, _) = p.dmirr(h0 + step, mirr + step * k3, delta, m3);
        let mirr1 = mirr + step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        (mirr1, p.total(h0 + step, mirr1, m3))
    }

    /// Moves monotonically to `h`, returns M there.
    pub fn go(&mut self, h: f64) -> f64 {
        let delta = (h - self.h).signum();
        if h == self.h {
            return self.m;
        }
        while (h - self.h) * delta > 0.0 {
            let step = delta * self.dh.min((h - self.h).abs());
            let side =
                |r: &Reference, mirr: f64, m: f64, hh: f64| delta * r.p.gap(hh, mirr, m) > 0.0;
            let before = side(self, self.mirr, self.m, self.h);
            let (mirr1, m1) = self.rk4(self.h, self.mirr, self.m, step, delta);
            if side(self, mirr1, m1, self.h + step) != before {
                // Bisect the step length to land on the switch, then step there.
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    let (mi, mm) = self.rk4(self.h, self.mirr, self.m, mid * step, delta);
                    if side(self, mi, mm, self.h + mid * step) == before {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let (mi, mm) = self.rk4(self.h, self.mirr, self.m, hi * step, delta);
                self.h += hi * step;
                self.mirr = mi;
                self.m = mm;
                if hi * step.abs() > 0.0 {
                    continue;
                }
            }
            self.h += step;
            self.mirr = mirr1;
            self.m = m1;
        }
        self.h = h;
        self.m
    }
}

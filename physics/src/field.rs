//! The field path the operators integrate: `dM/dH = F(H, M; delta)` as a
//! system of the path integrator (`FieldOde`), with the series step where
//! the curve has one, and how it is integrated at a tolerance; and the same
//! path read in the flux, `y = H + M = B/mu0` (`FluxOde`).

use crate::direction::Direction;
use crate::integrator::{
    Branch, EndPoint, Linear, Linearized, PathOde, SeriesStep, Settings, StepStart,
};
use crate::series;
use crate::susceptibility::Model;

/// `dM/dH = F(H, M; delta)` along a monotone field path, switching on
/// `delta*(Man - M)`. Step ends where the pole rule acts are flagged.
pub struct FieldOde<'a> {
    pub model: &'a Model,
    pub dir: Direction,
}

impl PathOde for FieldOde<'_> {
    #[inline]
    fn rhs(&self, h: f64, m: f64) -> f64 {
        self.rhs_on(h, m, Branch::Own)
    }
    #[inline]
    fn rhs_on(&self, h: f64, m: f64, branch: Branch) -> f64 {
        let f = self
            .model
            .fraction_on(h, m, self.dir, branch.irreversible());
        f.num / f.den
    }
    #[inline]
    fn switch(&self, h: f64, m: f64) -> f64 {
        self.model.switch(h, m, self.dir)
    }
    #[inline]
    fn end_point(&self, h: f64, m: f64, branch: Branch) -> EndPoint {
        let f = self
            .model
            .fraction_on(h, m, self.dir, branch.irreversible());
        EndPoint {
            rhs: f.num / f.den,
            switch: f.switch,
            flagged: f.pole,
        }
    }
    #[inline]
    fn linearize(&self, h: f64, m: f64, branch: Branch) -> Option<Linearized> {
        let l = self
            .model
            .linearization_on(h, m, self.dir, branch.irreversible())?;
        Some(Linearized {
            lin: Linear {
                f: l.f,
                dy: l.df_dm,
                dx: l.df_dh,
            },
            switch: l.switch,
            flagged: l.pole,
        })
    }
    #[inline]
    fn series_step(
        &self,
        h: f64,
        m: f64,
        above: bool,
        atol: f64,
        max_len: f64,
        start: StepStart,
    ) -> Option<SeriesStep> {
        // Above the switch (delta*D > 0) is the irreversible branch.
        series::field_step(self.model, (h, m), self.dir, above, atol, max_len, start)
    }
}

/// How the field path `dM/dH = F` is integrated at tolerance `tol` (of Ms),
/// for either operator.
pub fn field_settings(model: &Model, tol: f64) -> Settings {
    let p = &model.params;
    Settings {
        atol: tol * p.ms(),
        // Steps longer than the anhysteretic width gain nothing.
        step_scale: 2.0 * p.a(),
    }
}

/// The first trial step of a stretch of the field path: a scale of the
/// material, not of the sampling.
pub fn first_field_step(model: &Model) -> f64 {
    1e-3 * model.params.a()
}

/// The field path in the flux: `y = H + M` (that is `B/mu0`) along a
/// monotone field path, `dy/dH = 1 + F(H, y - H; delta)`, on the same
/// branches and with the same switch as [`FieldOde`]. `y` is monotone in H
/// (its slope is at least 1), so a move to a level of `y` finds the field
/// that a flux density demands as the compensator finds the field of a
/// magnetization, on the same steps: the series' terms of order 2 and up are
/// M's, so its steps are the field path's.
pub struct FluxOde<'a> {
    pub model: &'a Model,
    pub dir: Direction,
}

impl FluxOde<'_> {
    #[inline(always)]
    fn field(&self) -> FieldOde<'_> {
        FieldOde {
            model: self.model,
            dir: self.dir,
        }
    }
}

impl PathOde for FluxOde<'_> {
    #[inline]
    fn rhs(&self, h: f64, y: f64) -> f64 {
        1.0 + self.field().rhs(h, y - h)
    }
    #[inline]
    fn rhs_on(&self, h: f64, y: f64, branch: Branch) -> f64 {
        1.0 + self.field().rhs_on(h, y - h, branch)
    }
    #[inline]
    fn switch(&self, h: f64, y: f64) -> f64 {
        self.model.switch(h, y - h, self.dir)
    }
    #[inline]
    fn end_point(&self, h: f64, y: f64, branch: Branch) -> EndPoint {
        let end = self.field().end_point(h, y - h, branch);
        EndPoint {
            rhs: 1.0 + end.rhs,
            ..end
        }
    }
    #[inline]
    fn linearize(&self, h: f64, y: f64, branch: Branch) -> Option<Linearized> {
        // d/dy = d/dM; d/dH at fixed y = d/dH - d/dM at fixed M.
        let l = self.field().linearize(h, y - h, branch)?;
        Some(Linearized {
            lin: Linear {
                f: 1.0 + l.lin.f,
                dy: l.lin.dy,
                dx: l.lin.dx - l.lin.dy,
            },
            ..l
        })
    }
    #[inline]
    fn series_step(
        &self,
        h: f64,
        y: f64,
        above: bool,
        atol: f64,
        max_len: f64,
        start: StepStart,
    ) -> Option<SeriesStep> {
        let mut step = self
            .field()
            .series_step(h, y - h, above, atol, max_len, start)?;
        // y(H0 + s) = H0 + s + M(H0 + s), from the point's own y.
        step.y[0] = y;
        step.y[1] += 1.0;
        Some(step)
    }
}

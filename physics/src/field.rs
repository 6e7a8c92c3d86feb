//! The field path both operators integrate: `dM/dH = F(H, M; delta)` as a
//! system of the path integrator (`FieldOde`), with the series step where
//! the curve has one, and how it is integrated at a tolerance.

use crate::direction::Direction;
use crate::integrator::{
    Branch, EndPoint, Linear, Linearized, PathOde, SeriesStep, Settings, StepStart,
};
use crate::series;
use crate::susceptibility::Model;

/// `dM/dH = F(H, M; delta)` along a monotone field path, switching on
/// `delta*(Man - M)`. Step ends where the pole rule acts are flagged.
pub(crate) struct FieldOde<'a> {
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
pub(crate) fn field_settings(model: &Model, tol: f64) -> Settings {
    let p = &model.params;
    Settings {
        atol: tol * p.ms(),
        // Steps longer than the anhysteretic width gain nothing.
        step_scale: 2.0 * p.a(),
    }
}

/// The first trial step of a stretch of the field path: a scale of the
/// material, not of the sampling.
pub(crate) fn first_field_step(model: &Model) -> f64 {
    1e-3 * model.params.a()
}

//! The committed hysteresis memory: the operators' state at the end of the
//! last step (none before initialization), and whether the compensator was
//! saturated and the pole rule in use there, so that each excursion is
//! reported once. Only a commit changes it (and a parameter change, which the
//! operators take over); everything else evaluates from it, so a master that
//! sets inputs and reads outputs without a step never accumulates hysteresis.
//!
//! Its section of the serialized state ([`super::state_format`]):
//!
//! | field | encoding |
//! |---|---|
//! | saturated, pole rule in use | bool, bool |
//! | initialized | bool; if 1: compensator, then actuator |
//!
//! compensator: model, tolerance, v_max, v, M (f64), direction (u8: 0 up,
//! 1 down), saturated (bool), path. actuator: model, tolerance, H, M (f64),
//! direction, path. path: present (bool); if 1: x0, x1, the 5 dense-output
//! coefficients (f64 each), the last coefficient (optional f64), f(x1), next
//! step (f64 each), direction, above the switch (bool), the Taylor series of
//! a series step (bool present; if 1: its 13 coefficients, f64 each).
//!
//! The compensator's path, like the actuator's, is a step of the field path:
//! x is the field, y the magnetization.

use super::inputs::RealInputs;
use super::notices::{Excursions, Notices};
use super::operators::{Evaluation, Operators};
use super::parameters::{check_model, tolerance_in_range, Parameters};
use super::state_format::{Reader, Section, Writer};
use ja_physics::series::SERIES_TERMS;
use ja_physics::{
    check_field_limit, Direction, Forward, ForwardMemory, Inverse, InverseMemory, PathMemory,
};

#[derive(Debug, Clone)]
pub struct Memory {
    /// `None` until initialization mode is left.
    operators: Option<Operators>,
    /// Those of the last commit.
    excursions: Excursions,
}

impl Memory {
    /// Before initialization.
    pub(super) fn uninitialized() -> Memory {
        Memory {
            operators: None,
            excursions: Excursions::default(),
        }
    }

    #[inline(always)]
    pub(super) fn operators(&self) -> Option<&Operators> {
        self.operators.as_ref()
    }

    pub(super) fn is_initialized(&self) -> bool {
        self.operators.is_some()
    }

    /// Makes fresh operators of `parameters` the committed ones and moves
    /// them along their virgin curves to `inputs` into `slot`, for the commit
    /// that ends initialization. After an error there are none (not
    /// initialized).
    pub(super) fn initialize(
        &mut self,
        parameters: &Parameters,
        inputs: RealInputs,
        slot: &mut Evaluation,
    ) -> Result<(), String> {
        self.operators = None;
        let operators = Operators::fresh(parameters)?;
        operators.evaluate_into(parameters.series(), inputs, slot)?;
        self.operators = Some(operators);
        Ok(())
    }

    /// Both operators moved from the committed state (fresh ones before
    /// initialization) to `inputs`; nothing is committed.
    pub(super) fn evaluate_at(
        &self,
        parameters: &Parameters,
        inputs: RealInputs,
    ) -> Result<Evaluation, String> {
        let mut eval = Evaluation::EMPTY;
        let series = parameters.series();
        match &self.operators {
            Some(ops) => ops.evaluate_into(series, inputs, &mut eval)?,
            None => Operators::fresh(parameters)?.evaluate_into(series, inputs, &mut eval)?,
        }
        Ok(eval)
    }

    /// Replaces the committed operators by `operators` (a step along a line
    /// commits its first leg so), keeping what the last commit reported.
    pub(super) fn replace_operators(&mut self, operators: Operators) {
        self.operators = Some(operators);
    }

    /// Makes `eval`, an evaluation from the committed operators, the
    /// committed state; returns which excursions began or ended.
    #[inline(always)]
    pub(super) fn commit(&mut self, eval: &Evaluation) -> Notices {
        let excursions = Excursions {
            saturated: eval.inverse.saturated,
            pole: eval.inverse.pole || eval.forward.pole,
        };
        if let Some(ops) = &mut self.operators {
            ops.commit(eval);
        }
        let notices = Notices::between(self.excursions, excursions);
        self.excursions = excursions;
        notices
    }

    /// The committed operators take the parameters `new`, which replace
    /// `old`.
    pub(super) fn retune(&mut self, old: &Parameters, new: &Parameters) -> Result<(), String> {
        match &mut self.operators {
            Some(ops) => ops.retune(new, new.v_max() != old.v_max()),
            None => Ok(()),
        }
    }
}

fn write_direction(w: &mut Writer, d: Direction) {
    w.u8(match d {
        Direction::Up => 0,
        Direction::Down => 1,
    });
}

fn read_direction(r: &mut Reader, what: &str) -> Result<Direction, String> {
    match r.u8(what)? {
        0 => Ok(Direction::Up),
        1 => Ok(Direction::Down),
        x => Err(format!("{what}: {x} is not a direction (0 up, 1 down)")),
    }
}

fn write_path(w: &mut Writer, p: &Option<PathMemory>) {
    w.bool(p.is_some());
    if let Some(p) = p {
        for x in [p.x0, p.x1] {
            w.f64(x);
        }
        for x in p.dense {
            w.f64(x);
        }
        w.optional_f64(p.interpolant);
        w.f64(p.f1);
        w.f64(p.step);
        write_direction(w, p.dir);
        w.bool(p.above);
        w.bool(p.series.is_some());
        for x in p.series.iter().flatten() {
            w.f64(*x);
        }
    }
}

fn read_path(r: &mut Reader, what: &str) -> Result<Option<PathMemory>, String> {
    if !r.bool(what)? {
        return Ok(None);
    }
    let x0 = r.f64(what)?;
    let x1 = r.f64(what)?;
    let mut dense = [0.0; 5];
    for d in &mut dense {
        *d = r.f64(what)?;
    }
    let interpolant = r.optional_f64(what)?;
    let f1 = r.f64(what)?;
    let step = r.f64(what)?;
    let dir = read_direction(r, what)?;
    let above = r.bool(what)?;
    let series = if r.bool(what)? {
        let mut terms = [0.0; SERIES_TERMS];
        for x in &mut terms {
            *x = r.f64(what)?;
        }
        Some(terms)
    } else {
        None
    };
    Ok(Some(PathMemory {
        x0,
        x1,
        dense,
        interpolant,
        f1,
        step,
        dir,
        above,
        series,
    }))
}

fn write_operators(w: &mut Writer, ops: &Operators) {
    let inv = ops.inverse.memory();
    w.model(&inv.model);
    for x in [inv.tolerance, inv.v_max, inv.v, inv.m] {
        w.f64(x);
    }
    write_direction(w, inv.dir);
    w.bool(inv.saturated);
    write_path(w, &inv.path);
    let fwd = ops.forward.memory();
    w.model(&fwd.model);
    for x in [fwd.tolerance, fwd.h, fwd.m] {
        w.f64(x);
    }
    write_direction(w, fwd.dir);
    write_path(w, &fwd.path);
}

fn read_operators(r: &mut Reader) -> Result<Operators, String> {
    let what = "the compensator";
    let inverse = InverseMemory {
        model: r.model(what)?,
        tolerance: r.f64(what)?,
        v_max: r.f64(what)?,
        v: r.f64(what)?,
        m: r.f64(what)?,
        dir: read_direction(r, what)?,
        saturated: r.bool(what)?,
        path: read_path(r, what)?,
    };
    let what = "the actuator";
    let forward = ForwardMemory {
        model: r.model(what)?,
        tolerance: r.f64(what)?,
        h: r.f64(what)?,
        m: r.f64(what)?,
        dir: read_direction(r, what)?,
        path: read_path(r, what)?,
    };
    Ok(Operators {
        inverse: Inverse::from_memory(&inverse).map_err(|e| format!("the compensator: {e}"))?,
        forward: Forward::from_memory(&forward).map_err(|e| format!("the actuator: {e}"))?,
    })
}

impl Section for Memory {
    fn write(&self, w: &mut Writer) {
        w.bool(self.excursions.saturated);
        w.bool(self.excursions.pole);
        w.bool(self.operators.is_some());
        if let Some(ops) = &self.operators {
            write_operators(w, ops);
        }
    }

    fn read(r: &mut Reader) -> Result<Memory, String> {
        let excursions = Excursions {
            saturated: r.bool("saturated")?,
            pole: r.bool("the pole rule's flag")?,
        };
        let operators = if r.bool("initialized")? {
            Some(read_operators(r)?)
        } else {
            None
        };
        Ok(Memory {
            operators,
            excursions,
        })
    }

    fn validate(&self) -> Result<(), String> {
        let Some(ops) = &self.operators else {
            return Ok(());
        };
        check_model(ops.inverse.model(), "compensator parameters")?;
        check_model(ops.forward.model(), "actuator parameters")?;
        check_field_limit(ops.inverse.field_limit()).map_err(|e| e.to_string())?;
        let state = [
            ops.inverse.v(),
            ops.inverse.m(),
            ops.forward.h(),
            ops.forward.m(),
            ops.inverse.tolerance(),
            ops.forward.tolerance(),
        ];
        if state.iter().any(|x| !x.is_finite()) {
            return Err("the hysteresis state is not finite".into());
        }
        if !(tolerance_in_range(ops.inverse.tolerance())
            && tolerance_in_range(ops.forward.tolerance()))
        {
            return Err("a tolerance is out of range".into());
        }
        Ok(())
    }
}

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
//! | initialized | bool; if 1: the operators |
//!
//! The operators: the compensator, its command, its linear field's relaxation
//! state and the temperature of the commit (f64 each), the dynamic field's
//! coefficients k_e, k_x, k_2, tau (f64 each), the actuator (u8: 1 field-driven, 2
//! flux-driven, then its operator), the actuator's outputs.
//!
//! compensator: model, tolerance, v_max, v, M (f64), direction (u8: 0 up,
//! 1 down), saturated (bool), path. field-driven actuator: model, tolerance,
//! H (the static field), M (f64), direction, path, the next time step (f64).
//! flux-driven actuator: as the compensator, with H + M for M. path: present
//! (bool); if 1: x0, x1, the 5 dense-output coefficients (f64 each), the last
//! coefficient (optional f64), f(x1), next step (f64 each), direction, above
//! the switch (bool), the Taylor series of a series step (bool present; if 1:
//! its 13 coefficients, f64 each). The actuator's outputs: applied field, M,
//! B, dB/dt, the relaxation state, the three loss powers, the energy since the last maximum and of
//! the last cycle (f64 each), rising, a maximum passed (bool each).
//!
//! Every path is a step of the field path: x is the field, y the
//! magnetization (for the flux-driven actuator `H + M`).

use super::codec::{Reader, Section, Writer};
use super::inputs::{Ramps, RealInputs};
use super::notices::{Excursions, Notices};
use super::operators::{Actuator, Element, Energy, Evaluation, Operators};
use super::parameters::{check_model, tolerance_in_range, Parameters};
use ja_physics::dynamic::{Losses, Power};
use ja_physics::series::SERIES_TERMS;
use ja_physics::{
    check_field_limit, Direction, FluxDriven, Forward, ForwardMemory, Inverse, InverseMemory,
    PathMemory,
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
        let operators = Operators::fresh(parameters, inputs.t)?;
        operators.evaluate_into(parameters.series(), inputs, &Ramps::at_rest(inputs), slot)?;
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
        let ramps = Ramps::at_rest(inputs);
        match &self.operators {
            Some(ops) => ops.evaluate_into(series, inputs, &ramps, &mut eval)?,
            None => Operators::fresh(parameters, inputs.t)?
                .evaluate_into(series, inputs, &ramps, &mut eval)?,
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
            saturated: eval.command.saturated,
            pole: eval.pole,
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

fn write_level(w: &mut Writer, m: &InverseMemory) {
    w.model(&m.model);
    for x in [m.tolerance, m.v_max, m.v, m.m] {
        w.f64(x);
    }
    write_direction(w, m.dir);
    w.bool(m.saturated);
    write_path(w, &m.path);
}

fn read_level(r: &mut Reader, what: &str) -> Result<InverseMemory, String> {
    Ok(InverseMemory {
        model: r.model(what)?,
        tolerance: r.f64(what)?,
        v_max: r.f64(what)?,
        v: r.f64(what)?,
        m: r.f64(what)?,
        dir: read_direction(r, what)?,
        saturated: r.bool(what)?,
        path: read_path(r, what)?,
    })
}

fn write_element(w: &mut Writer, e: &Element) {
    let p = e.power;
    let n = e.energy;
    for x in [
        e.h,
        e.m,
        e.b,
        e.b_rate,
        e.w,
        p.hysteresis,
        p.eddy,
        p.excess,
        n.since_peak,
        n.last_cycle,
    ] {
        w.f64(x);
    }
    w.bool(n.rising);
    w.bool(n.peaked);
}

fn read_element(r: &mut Reader) -> Result<Element, String> {
    let what = "the actuator's outputs";
    let mut x = [0.0; 10];
    for v in &mut x {
        *v = r.f64(what)?;
    }
    Ok(Element {
        h: x[0],
        m: x[1],
        b: x[2],
        b_rate: x[3],
        w: x[4],
        power: Power {
            hysteresis: x[5],
            eddy: x[6],
            excess: x[7],
        },
        energy: Energy {
            since_peak: x[8],
            last_cycle: x[9],
            rising: r.bool(what)?,
            peaked: r.bool(what)?,
        },
    })
}

fn write_operators(w: &mut Writer, ops: &Operators) {
    write_level(w, &ops.inverse.memory());
    w.f64(ops.command);
    w.f64(ops.command_w);
    w.f64(ops.temperature);
    for x in [
        ops.losses.eddy(),
        ops.losses.excess(),
        ops.losses.second(),
        ops.losses.tau(),
    ] {
        w.f64(x);
    }
    match &ops.actuator {
        Actuator::Field { forward, time_step } => {
            w.u8(1);
            let fwd = forward.memory();
            w.model(&fwd.model);
            for x in [fwd.tolerance, fwd.h, fwd.m] {
                w.f64(x);
            }
            write_direction(w, fwd.dir);
            write_path(w, &fwd.path);
            w.f64(*time_step);
        }
        Actuator::Flux { flux } => {
            w.u8(2);
            write_level(w, &flux.memory());
        }
    }
    write_element(w, &ops.element);
}

fn read_operators(r: &mut Reader) -> Result<Operators, String> {
    let inverse = read_level(r, "the compensator")?;
    let command = r.f64("the compensator's command")?;
    let command_w = r.f64("the compensator's relaxation")?;
    let temperature = r.f64("the temperature")?;
    let what = "the dynamic field";
    let (eddy, excess) = (r.f64(what)?, r.f64(what)?);
    let (second, tau) = (r.f64(what)?, r.f64(what)?);
    let losses =
        Losses::with_relaxation(eddy, excess, second, tau).map_err(|e| format!("{what}: {e}"))?;
    let actuator = match r.u8("the actuator's drive")? {
        1 => {
            let what = "the actuator";
            let forward = ForwardMemory {
                model: r.model(what)?,
                tolerance: r.f64(what)?,
                h: r.f64(what)?,
                m: r.f64(what)?,
                dir: read_direction(r, what)?,
                path: read_path(r, what)?,
            };
            let time_step = r.f64(what)?;
            Actuator::Field {
                forward: Forward::from_memory(&forward).map_err(|e| format!("{what}: {e}"))?,
                time_step,
            }
        }
        2 => {
            let what = "the flux-driven actuator";
            let flux = read_level(r, what)?;
            Actuator::Flux {
                flux: FluxDriven::from_memory(&flux).map_err(|e| format!("{what}: {e}"))?,
            }
        }
        x => {
            return Err(format!(
                "the actuator's drive: {x} is none (1 field, 2 flux)"
            ))
        }
    };
    let element = read_element(r)?;
    Ok(Operators {
        inverse: Inverse::from_memory(&inverse).map_err(|e| format!("the compensator: {e}"))?,
        command,
        command_w,
        actuator,
        element,
        losses,
        temperature,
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
        check_field_limit(ops.inverse.field_limit()).map_err(|e| e.to_string())?;
        let (actuator_model, h, m, tolerance, step) = match &ops.actuator {
            Actuator::Field { forward, time_step } => (
                forward.model(),
                forward.h(),
                forward.m(),
                forward.tolerance(),
                *time_step,
            ),
            Actuator::Flux { flux } => (
                flux.model(),
                flux.v(),
                flux.magnetization(),
                flux.tolerance(),
                f64::INFINITY,
            ),
        };
        check_model(actuator_model, "actuator parameters")?;
        let e = &ops.element;
        let state = [
            ops.inverse.v(),
            ops.inverse.m(),
            ops.command,
            ops.command_w,
            h,
            m,
            ops.inverse.tolerance(),
            tolerance,
            ops.temperature,
            e.h,
            e.m,
            e.b,
            e.b_rate,
            e.w,
            e.power.total(),
            e.energy.since_peak,
            e.energy.last_cycle,
        ];
        if state.iter().any(|x| !x.is_finite()) {
            return Err("the hysteresis state is not finite".into());
        }
        if step.is_nan() || step <= 0.0 {
            return Err("the actuator's time step is not > 0".into());
        }
        if !(tolerance_in_range(ops.inverse.tolerance()) && tolerance_in_range(tolerance)) {
            return Err("a tolerance is out of range".into());
        }
        Ok(())
    }
}

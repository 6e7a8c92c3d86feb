//! FMU states and their serialized format, the same for both ABIs and every
//! platform: an explicit layout of little-endian, fixed-width fields, written
//! and read field by field here, so that no change of an internal type can
//! change what a serialized state means without changing this file (and its
//! version, and the checked-in state of `tests/state_format.rs`).
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `JAFMUST\0` |
//! | 4 | format version (u32) |
//! | 38 | the GUID of the model description, ASCII, space-padded |
//! | 8 | payload length (u64) |
//! | 4 | CRC-32 of the payload (u32) |
//! | n | payload |
//!
//! The payload, version 5, in order (`f64` IEEE 754 binary64, `u8` codes;
//! booleans are 0 or 1, anything else is refused):
//!
//! | field | encoding |
//! |---|---|
//! | call state | u8: 0 instantiated, 1 initialization mode, 2 step mode, 3 step failed, 4 terminated, 5 error |
//! | parameters | model (below) |
//! | anhysteretic, K_an, psi, t | u8 (1, 2, 3), f64, f64, f64 |
//! | v_max, series, the parameter tolerance | f64, bool, f64 |
//! | the importer's tolerance | bool present; if 1: f64 |
//! | u_d, H | f64, f64 |
//! | du_d/dt, dH/dt for the next step, and whether they were set | f64, f64, bool |
//! | du_d/dt, dH/dt of the last step | f64, f64 |
//! | start time | f64 |
//! | stop time | bool present; if 1: f64 |
//! | time | f64 |
//! | saturated, pole rule in use | bool, bool |
//! | initialized | bool; if 1: compensator, then actuator (below) |
//!
//! model: Ms, a, alpha, k, c (f64 each), the curve (u8: 1 Ising, 2 Langevin,
//! 3 anisotropic; for 3 then beta and t, f64).
//! compensator: model, tolerance, v_max, v, M (f64), direction (u8: 0 up,
//! 1 down), saturated (bool), path. actuator: model, tolerance, H, M (f64),
//! direction, path. path: present (bool); if 1: x0, x1, the 5 dense-output
//! coefficients (f64 each), the last coefficient (bool present; if 1: f64),
//! f(x1), next step (f64 each), direction, above the switch (bool), the
//! Taylor series of a series step (bool present; if 1: its 13 coefficients,
//! f64 each).
//!
//! The compensator's path, like the actuator's, is a step of the field path:
//! x is the field, y the magnetization. Version 5 added the series step (the
//! Ising curve's steps are its Taylor series, whose polynomial is the dense
//! output). Version 4 made the compensator's path a step of the field path (the
//! compensator integrated in the magnetization before, with x and y the other
//! way round); version 3 added the dense output's last coefficient (the
//! exponential step's Hermite interpolant cannot be recomputed from its ends
//! where a step ends at the switch). States of earlier versions are refused.
//!
//! A buffer that is truncated, corrupt, of another format version or of
//! another model interface is refused with a message; every value is checked
//! as the constructors would, and the f64 are their 8 bytes, so a restored
//! state continues bit-identically.

use super::interface::GUID;
use super::lifecycle::State;
use super::simulation::{CurveChoice, Inputs, Operators, Simulation};
use ja_physics::series::SERIES_TERMS;
use ja_physics::{
    Anisotropy, Curve, Direction, Forward, ForwardMemory, Inverse, InverseMemory, Model,
    PathMemory, RawParams,
};

/// Everything an instance needs to continue from a point.
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub state: State,
    pub simulation: Simulation,
}

const MAGIC: [u8; 8] = *b"JAFMUST\0";
pub const FORMAT_VERSION: u32 = 5;
const GUID_LEN: usize = 38;
pub const HEADER_LEN: usize = 8 + 4 + GUID_LEN + 8 + 4;

/// The call states a serialized state may be in, by code (fatal never).
const STATES: [State; 6] = [
    State::Instantiated,
    State::InitializationMode,
    State::StepMode,
    State::StepFailed,
    State::Terminated,
    State::Error,
];

fn guid_bytes() -> [u8; GUID_LEN] {
    let mut b = [b' '; GUID_LEN];
    let g = GUID.as_bytes();
    let n = g.len().min(GUID_LEN);
    b[..n].copy_from_slice(&g[..n]);
    b
}

/// Appends fields in the payload's encoding.
struct Writer(Vec<u8>);

impl Writer {
    fn f64(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    fn bool(&mut self, b: bool) {
        self.u8(u8::from(b));
    }
    fn direction(&mut self, d: Direction) {
        self.u8(match d {
            Direction::Up => 0,
            Direction::Down => 1,
        });
    }
    fn model(&mut self, m: &Model) {
        let p = m.params;
        for x in [p.ms(), p.a(), p.alpha(), p.k(), p.c()] {
            self.f64(x);
        }
        match m.curve {
            Curve::Ising => self.u8(1),
            Curve::Langevin => self.u8(2),
            Curve::Anisotropic { beta, t } => {
                self.u8(3);
                self.f64(beta);
                self.f64(t);
            }
        }
    }
    fn optional_f64(&mut self, x: Option<f64>) {
        self.bool(x.is_some());
        if let Some(x) = x {
            self.f64(x);
        }
    }
    fn path(&mut self, p: &Option<PathMemory>) {
        self.bool(p.is_some());
        if let Some(p) = p {
            for x in [p.x0, p.x1] {
                self.f64(x);
            }
            for x in p.dense {
                self.f64(x);
            }
            self.optional_f64(p.interpolant);
            self.f64(p.f1);
            self.f64(p.step);
            self.direction(p.dir);
            self.bool(p.above);
            self.bool(p.series.is_some());
            for x in p.series.iter().flatten() {
                self.f64(*x);
            }
        }
    }
}

/// Reads fields in the payload's encoding; every error names the field.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let Some(end) = end else {
            return Err(format!(
                "serialized state ends inside {what} (byte {} of {})",
                self.at,
                self.bytes.len()
            ));
        };
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn f64(&mut self, what: &str) -> Result<f64, String> {
        let b = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(f64::from_le_bytes(a))
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    fn bool(&mut self, what: &str) -> Result<bool, String> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            x => Err(format!("{what}: {x} is not a boolean (0 or 1)")),
        }
    }
    fn direction(&mut self, what: &str) -> Result<Direction, String> {
        match self.u8(what)? {
            0 => Ok(Direction::Up),
            1 => Ok(Direction::Down),
            x => Err(format!("{what}: {x} is not a direction (0 up, 1 down)")),
        }
    }
    fn model(&mut self, what: &str) -> Result<Model, String> {
        let raw = RawParams {
            ms: self.f64(what)?,
            a: self.f64(what)?,
            alpha: self.f64(what)?,
            k: self.f64(what)?,
            c: self.f64(what)?,
        };
        let curve = match self.u8(what)? {
            1 => Curve::Ising,
            2 => Curve::Langevin,
            x => {
                return Err(format!(
                    "{what}: anhysteretic {x} is no curve (1 Ising, 2 Langevin)"
                ))
            }
        };
        Model::new(raw, curve).map_err(|e| format!("{what}: {e}"))
    }
    fn path(&mut self, what: &str) -> Result<Option<PathMemory>, String> {
        if !self.bool(what)? {
            return Ok(None);
        }
        let x0 = self.f64(what)?;
        let x1 = self.f64(what)?;
        let mut dense = [0.0; 5];
        for d in &mut dense {
            *d = self.f64(what)?;
        }
        Ok(Some(PathMemory {
            x0,
            x1,
            dense,
            interpolant: self.optional_f64(what)?,
            f1: self.f64(what)?,
            step: self.f64(what)?,
            dir: self.direction(what)?,
            above: self.bool(what)?,
            series: self.series(what)?,
        }))
    }
    fn series(&mut self, what: &str) -> Result<Option<[f64; SERIES_TERMS]>, String> {
        if !self.bool(what)? {
            return Ok(None);
        }
        let mut b = [0.0; SERIES_TERMS];
        for x in &mut b {
            *x = self.f64(what)?;
        }
        Ok(Some(b))
    }
    fn optional_f64(&mut self, what: &str) -> Result<Option<f64>, String> {
        if self.bool(what)? {
            Ok(Some(self.f64(what)?))
        } else {
            Ok(None)
        }
    }
    fn inputs(&mut self, what: &str) -> Result<Inputs, String> {
        Ok(Inputs {
            u_d: self.f64(what)?,
            h: self.f64(what)?,
        })
    }
}

fn encode(s: &Snapshot) -> Result<Vec<u8>, String> {
    let mut w = Writer(Vec::with_capacity(512));
    let code = STATES
        .iter()
        .position(|&x| x == s.state)
        .ok_or("an instance in state fatal has no state to save")?;
    w.u8(code as u8);
    let sim = &s.simulation;
    w.model(&sim.model);
    w.u8(sim.choice.item() as u8);
    for x in [sim.anisotropy.k_an, sim.anisotropy.psi, sim.anisotropy.t] {
        w.f64(x);
    }
    w.f64(sim.v_max);
    w.bool(sim.series);
    w.f64(sim.tolerance);
    w.optional_f64(sim.importer_tolerance);
    for i in [sim.inputs, sim.derivatives] {
        w.f64(i.u_d);
        w.f64(i.h);
    }
    w.bool(sim.derivatives_pending);
    w.f64(sim.last_derivatives.u_d);
    w.f64(sim.last_derivatives.h);
    w.f64(sim.start_time);
    w.optional_f64(sim.stop_time);
    w.f64(sim.time);
    w.bool(sim.saturated);
    w.bool(sim.pole);
    w.bool(sim.committed.is_some());
    if let Some(ops) = &sim.committed {
        let inv = ops.inverse.memory();
        w.model(&inv.model);
        for x in [inv.tolerance, inv.v_max, inv.v, inv.m] {
            w.f64(x);
        }
        w.direction(inv.dir);
        w.bool(inv.saturated);
        w.path(&inv.path);
        let fwd = ops.forward.memory();
        w.model(&fwd.model);
        for x in [fwd.tolerance, fwd.h, fwd.m] {
            w.f64(x);
        }
        w.direction(fwd.dir);
        w.path(&fwd.path);
    }
    Ok(w.0)
}

fn decode(payload: &[u8]) -> Result<Snapshot, String> {
    let mut r = Reader {
        bytes: payload,
        at: 0,
    };
    let code = r.u8("the call state")?;
    let state = *STATES.get(usize::from(code)).ok_or_else(|| match code {
        6 => "serialized state is in state fatal".to_string(),
        _ => format!("the call state {code} is not a state (0..=5)"),
    })?;
    let mut sim = Simulation::new()?;
    sim.model = r.model("the parameters")?;
    let item = r.u8("anhysteretic")?;
    sim.choice = CurveChoice::of_item(i32::from(item))
        .ok_or_else(|| format!("anhysteretic {item} is no item (1, 2, 3)"))?;
    sim.anisotropy = Anisotropy {
        k_an: r.f64("K_an")?,
        psi: r.f64("psi")?,
        t: r.f64("t")?,
    };
    sim.v_max = r.f64("v_max")?;
    sim.series = r.bool("series")?;
    sim.tolerance = r.f64("the tolerance")?;
    sim.importer_tolerance = r.optional_f64("the importer's tolerance")?;
    sim.inputs = r.inputs("the inputs")?;
    sim.derivatives = r.inputs("the input derivatives")?;
    sim.derivatives_pending = r.bool("the input derivatives' flag")?;
    sim.last_derivatives = r.inputs("the last input derivatives")?;
    sim.start_time = r.f64("the start time")?;
    sim.stop_time = r.optional_f64("the stop time")?;
    sim.time = r.f64("the time")?;
    sim.saturated = r.bool("saturated")?;
    sim.pole = r.bool("the pole rule's flag")?;
    if r.bool("initialized")? {
        let what = "the compensator";
        let inverse = InverseMemory {
            model: r.model(what)?,
            tolerance: r.f64(what)?,
            v_max: r.f64(what)?,
            v: r.f64(what)?,
            m: r.f64(what)?,
            dir: r.direction(what)?,
            saturated: r.bool(what)?,
            path: r.path(what)?,
        };
        let what = "the actuator";
        let forward = ForwardMemory {
            model: r.model(what)?,
            tolerance: r.f64(what)?,
            h: r.f64(what)?,
            m: r.f64(what)?,
            dir: r.direction(what)?,
            path: r.path(what)?,
        };
        sim.committed = Some(Operators {
            inverse: Inverse::from_memory(&inverse).map_err(|e| format!("the compensator: {e}"))?,
            forward: Forward::from_memory(&forward).map_err(|e| format!("the actuator: {e}"))?,
        });
    }
    if r.at != payload.len() {
        return Err(format!(
            "serialized state has {} bytes after its payload",
            payload.len() - r.at
        ));
    }
    Ok(Snapshot {
        state,
        simulation: sim,
    })
}

impl Snapshot {
    pub fn serialize(&self) -> Result<Vec<u8>, String> {
        let payload = encode(self)?;
        let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&guid_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
        out.extend_from_slice(&payload);
        Ok(out)
    }

    pub fn deserialize(bytes: &[u8]) -> Result<Snapshot, String> {
        if bytes.len() < HEADER_LEN {
            return Err(format!(
                "serialized state too short: {} bytes, the header alone is {HEADER_LEN}",
                bytes.len()
            ));
        }
        let (magic, rest) = bytes.split_at(8);
        if magic != MAGIC {
            return Err("not a serialized state of this FMU (wrong magic bytes)".into());
        }
        let (version, rest) = rest.split_at(4);
        let version = u32::from_le_bytes(version.try_into().map_err(|_| "header")?);
        if version != FORMAT_VERSION {
            return Err(format!(
                "serialized state has format version {version}, this FMU reads version {FORMAT_VERSION}"
            ));
        }
        let (guid, rest) = rest.split_at(GUID_LEN);
        if guid != guid_bytes() {
            return Err(format!(
                "serialized state belongs to model {}, this FMU is {GUID}",
                String::from_utf8_lossy(guid).trim()
            ));
        }
        let (len, rest) = rest.split_at(8);
        let len = u64::from_le_bytes(len.try_into().map_err(|_| "header")?);
        let (crc, payload) = rest.split_at(4);
        let crc = u32::from_le_bytes(crc.try_into().map_err(|_| "header")?);
        if len != payload.len() as u64 {
            return Err(format!(
                "serialized state is truncated or padded: payload has {} bytes, header says {len}",
                payload.len()
            ));
        }
        if crc32fast::hash(payload) != crc {
            return Err("serialized state is corrupt (checksum mismatch)".into());
        }
        let snapshot = decode(payload).map_err(|e| {
            if e.starts_with("serialized state") {
                e
            } else {
                format!("serialized state is invalid: {e}")
            }
        })?;
        snapshot
            .simulation
            .validate()
            .map_err(|e| format!("serialized state is invalid: {e}"))?;
        Ok(snapshot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<u8> {
        Snapshot {
            state: State::Instantiated,
            simulation: Simulation::new().expect("start values are valid"),
        }
        .serialize()
        .expect("encodes")
    }

    #[test]
    fn round_trip() {
        let b = sample();
        let s = Snapshot::deserialize(&b).expect("decodes");
        assert_eq!(s.serialize().expect("encodes"), b);
    }

    #[test]
    fn every_truncation_and_bit_flip_is_refused() {
        let b = sample();
        for n in 0..b.len() {
            assert!(Snapshot::deserialize(&b[..n]).is_err(), "truncated at {n}");
        }
        for i in 0..b.len() {
            for bit in 0..8 {
                let mut c = b.clone();
                c[i] ^= 1 << bit;
                assert!(
                    Snapshot::deserialize(&c).is_err(),
                    "flip byte {i} bit {bit}"
                );
            }
        }
    }
}

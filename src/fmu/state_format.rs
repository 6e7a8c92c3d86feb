//! FMU states and their serialized format, the same for both ABIs and every
//! platform: an explicit layout of little-endian, fixed-width fields, written
//! and read field by field (the header here, each part of the simulation in
//! its own module), so that no change of an internal type can change what a
//! serialized state means without changing an encoder (and the format's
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
//! The payload, version 6: the call state, then each part of the simulation
//! in a section of its own, which the part writes, reads and checks itself
//! ([`Section`]; each part's module documents its fields, the encoding is [`super::codec`]'s):
//!
//! | section | content |
//! |---|---|
//! | call state | u8: 0 instantiated, 1 initialization mode, 2 step mode, 3 step failed, 4 terminated, 5 error, 7 event mode (6 is fatal, which has no state to save) |
//! | [`Parameters`] | the model's parameters and curve, v_max, series, the tolerances, the drive, the dynamic field's parameters, the temperature law |
//! | [`Inputs`] | the inputs, where they were at the end of the last step, and their derivatives |
//! | [`Experiment`] | start, stop and current time |
//! | [`Memory`] | the committed hysteresis memory: the operators' state |
//!
//! What an instance keeps only to save work ([`super::scratch`]) is not
//! serialized. The encodings the sections share: `f64` IEEE 754 binary64,
//! `u8` codes; booleans are 0 or 1, anything else is refused; an optional f64
//! is a bool (present) followed, if 1, by the f64; a model is Ms, a, alpha,
//! k, c (f64 each) and the curve (u8: 1 Ising, 2 Langevin, 3 anisotropic; for
//! 3 then beta and t, f64).
//!
//! Version 6 added the flux-driven actuator, the dynamic field, the
//! temperature and the actuator's loss outputs. Version 5 added the series step (the Ising curve's steps are its Taylor
//! series, whose polynomial is the dense output). Version 4 made the
//! compensator's path a step of the field path (the compensator integrated in
//! the magnetization before, with x and y the other way round); version 3
//! added the dense output's last coefficient (the exponential step's Hermite
//! interpolant cannot be recomputed from its ends where a step ends at the
//! switch). States of earlier versions are refused.
//!
//! A buffer that is truncated, corrupt, of another format version or of
//! another model interface is refused with a message; every value is checked
//! as the constructors would, and the f64 are their 8 bytes, so a restored
//! state continues bit-identically.

use super::codec::{Reader, Section, Writer};
use super::experiment::Experiment;
use super::inputs::Inputs;
use super::interface::GUID;
use super::lifecycle::State;
use super::memory::Memory;
use super::parameters::Parameters;
use super::simulation::Simulation;

/// Everything an instance needs to continue from a point.
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub state: State,
    pub simulation: Simulation,
}

const MAGIC: [u8; 8] = *b"JAFMUST\0";
pub const FORMAT_VERSION: u32 = 6;
const GUID_LEN: usize = 38;
pub const HEADER_LEN: usize = 8 + 4 + GUID_LEN + 8 + 4;

/// The call states a serialized state may be in, and their codes (fatal
/// never).
const STATES: [(u8, State); 7] = [
    (0, State::Instantiated),
    (1, State::InitializationMode),
    (2, State::StepMode),
    (3, State::StepFailed),
    (4, State::Terminated),
    (5, State::Error),
    (7, State::EventMode),
];
/// The code of fatal, refused with a message of its own.
const FATAL: u8 = 6;

fn guid_bytes() -> [u8; GUID_LEN] {
    let mut b = [b' '; GUID_LEN];
    let g = GUID.as_bytes();
    let n = g.len().min(GUID_LEN);
    b[..n].copy_from_slice(&g[..n]);
    b
}

fn encode(s: &Snapshot) -> Result<Vec<u8>, String> {
    let mut w = Writer::with_capacity(512);
    let (code, _) = STATES
        .iter()
        .find(|&&(_, x)| x == s.state)
        .ok_or("an instance in state fatal has no state to save")?;
    w.u8(*code);
    let sim = &s.simulation;
    sim.parameters.write(&mut w);
    sim.inputs.write(&mut w);
    sim.experiment.write(&mut w);
    sim.memory.write(&mut w);
    Ok(w.into_bytes())
}

fn decode(payload: &[u8]) -> Result<Snapshot, String> {
    let mut r = Reader::new(payload);
    let code = r.u8("the call state")?;
    let (_, state) = *STATES
        .iter()
        .find(|&&(c, _)| c == code)
        .ok_or_else(|| match code {
            FATAL => "serialized state is in state fatal".to_string(),
            _ => format!("the call state {code} is not a state (0..=5 or 7)"),
        })?;
    let parameters = Parameters::read(&mut r)?;
    let inputs = Inputs::read(&mut r)?;
    let experiment = Experiment::read(&mut r)?;
    let memory = Memory::read(&mut r)?;
    if r.remaining() != 0 {
        return Err(format!(
            "serialized state has {} bytes after its payload",
            r.remaining()
        ));
    }
    Ok(Snapshot {
        state,
        simulation: Simulation::of_parts(parameters, inputs, experiment, memory),
    })
}

/// Checks each section of a decoded state, in the payload's order.
fn validate(sim: &Simulation) -> Result<(), String> {
    sim.parameters.validate()?;
    sim.inputs.validate()?;
    sim.experiment.validate()?;
    sim.memory.validate()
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
        validate(&snapshot.simulation).map_err(|e| format!("serialized state is invalid: {e}"))?;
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

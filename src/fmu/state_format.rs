//! FMU states and their serialized form.
//!
//! Format, all integers little-endian:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `JAFMUST\0` |
//! | 4 | format version (1) |
//! | 38 | the GUID of the model description, ASCII |
//! | 8 | payload length |
//! | 4 | CRC-32 of the payload |
//! | n | payload: postcard encoding of [`Snapshot`] |
//!
//! A buffer that is truncated, corrupt, of another format version or of
//! another model interface is refused with a message; postcard stores f64 as
//! their 8 bytes, so a restored state continues bit-identically.

use super::interface::GUID;
use super::lifecycle::State;
use super::simulation::Simulation;
use serde::{Deserialize, Serialize};

/// Everything an instance needs to continue from a point.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Snapshot {
    pub state: State,
    pub simulation: Simulation,
}

const MAGIC: [u8; 8] = *b"JAFMUST\0";
const FORMAT_VERSION: u32 = 1;
const GUID_LEN: usize = 38;
const HEADER_LEN: usize = 8 + 4 + GUID_LEN + 8 + 4;

fn guid_bytes() -> [u8; GUID_LEN] {
    let mut b = [b' '; GUID_LEN];
    let g = GUID.as_bytes();
    let n = g.len().min(GUID_LEN);
    b[..n].copy_from_slice(&g[..n]);
    b
}

impl Snapshot {
    pub fn serialize(&self) -> Result<Vec<u8>, String> {
        let payload =
            postcard::to_allocvec(self).map_err(|e| format!("cannot encode the state: {e}"))?;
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
        let (snapshot, rest): (Snapshot, &[u8]) = postcard::take_from_bytes(payload)
            .map_err(|e| format!("serialized state does not decode: {e}"))?;
        if !rest.is_empty() {
            return Err(format!(
                "serialized state has {} bytes after its payload",
                rest.len()
            ));
        }
        snapshot
            .simulation
            .validate()
            .map_err(|e| format!("serialized state is invalid: {e}"))?;
        if snapshot.state == State::Fatal {
            return Err("serialized state is in state fatal".into());
        }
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

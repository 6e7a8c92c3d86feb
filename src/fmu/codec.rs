//! The encoding of the serialized state's payload (the layout and the
//! sections are [`super::state_format`]'s): fixed-width little-endian fields
//! written and read one at a time, each read naming the field it was reading
//! when it fails, and the [`Section`] each part of the simulation implements.
//! Kept apart from the state's assembly so that the parts can encode
//! themselves without depending on the whole they are assembled into.

use ja_physics::{Curve, Model, RawParams};

/// A part of the simulation that is a section of the payload of its own: it
/// writes, reads and checks its fields itself. A change of what a section
/// writes is a new format version (and a new checked-in state for
/// `tests/state_format.rs`).
pub(super) trait Section: Sized {
    fn write(&self, w: &mut Writer);
    /// Refuses what is not a value of the encoding (a truncated section, a
    /// boolean that is not 0 or 1, a model its constructor refuses).
    fn read(r: &mut Reader) -> Result<Self, String>;
    /// Everything the part's constructors and setters would have guaranteed,
    /// since reading bypasses them; after the whole payload is read.
    fn validate(&self) -> Result<(), String>;
}

/// The refusal of a non-finite input, input derivative or time.
pub(super) const NOT_FINITE: &str = "a time, input or tolerance is not finite";

/// Appends fields in the payload's encoding.
pub(super) struct Writer(Vec<u8>);

impl Writer {
    pub(super) fn with_capacity(n: usize) -> Self {
        Writer(Vec::with_capacity(n))
    }
    pub(super) fn into_bytes(self) -> Vec<u8> {
        self.0
    }
    pub(super) fn f64(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    pub(super) fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    pub(super) fn bool(&mut self, b: bool) {
        self.u8(u8::from(b));
    }
    pub(super) fn optional_f64(&mut self, x: Option<f64>) {
        self.bool(x.is_some());
        if let Some(x) = x {
            self.f64(x);
        }
    }
    pub(super) fn model(&mut self, m: &Model) {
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
}

/// Reads fields in the payload's encoding; every error names the field.
pub(super) struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    pub(super) fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes, at: 0 }
    }
    /// The bytes not read yet.
    pub(super) fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }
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
    pub(super) fn f64(&mut self, what: &str) -> Result<f64, String> {
        let b = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(f64::from_le_bytes(a))
    }
    pub(super) fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    pub(super) fn bool(&mut self, what: &str) -> Result<bool, String> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            x => Err(format!("{what}: {x} is not a boolean (0 or 1)")),
        }
    }
    pub(super) fn optional_f64(&mut self, what: &str) -> Result<Option<f64>, String> {
        if self.bool(what)? {
            Ok(Some(self.f64(what)?))
        } else {
            Ok(None)
        }
    }
    pub(super) fn model(&mut self, what: &str) -> Result<Model, String> {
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
            3 => Curve::Anisotropic {
                beta: self.f64(what)?,
                t: self.f64(what)?,
            },
            x => {
                return Err(format!(
                    "{what}: anhysteretic {x} is no curve (1 Ising, 2 Langevin, 3 anisotropic)"
                ))
            }
        };
        Model::new(raw, curve).map_err(|e| format!("{what}: {e}"))
    }
}

//! Shared by the fuzz targets: a reader of fuzz bytes. The FMU instance and
//! its recording logger are the test suites' driver (tests/common).
#![allow(dead_code)]

/// Consumes fuzz bytes; yields zeros when they run out.
pub struct Bytes<'a>(pub &'a [u8]);

/// Values that sit on the edges of the model's ranges.
const SPECIAL: [f64; 24] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    1e-3,
    3e5,
    -3e5,
    1e6,
    -1e6,
    7.65e5,
    1.5e5,
    0.032,
    5000.0,
    0.18,
    0.999_999,
    1e-300,
    1e300,
];

impl Bytes<'_> {
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }

    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    pub fn u64(&mut self) -> u64 {
        (self.u32() as u64) | ((self.u32() as u64) << 32)
    }

    pub fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// Mostly special or moderate values, sometimes any bit pattern.
    pub fn f64(&mut self) -> f64 {
        let b = self.u8();
        match b {
            0..=95 => SPECIAL[b as usize % SPECIAL.len()],
            96..=223 => (self.u32() as i32) as f64 * 10.0,
            _ => f64::from_bits(self.u64()),
        }
    }

    pub fn take(&mut self, n: usize) -> &[u8] {
        let n = n.min(self.0.len());
        let (a, rest) = self.0.split_at(n);
        self.0 = rest;
        a
    }
}

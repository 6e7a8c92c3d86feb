//! The flux-driven dynamic field: `H = H_hyst(B) + R(dB/dt)`, the static
//! field from the flux-driven operator ([`crate::FluxDriven`]) and the rate
//! from the flux's path, explicit.

use super::{Losses, Power};

/// The applied field and the loss power of a flux `B` moving at `b_rate`
/// (T/s) where the static model's field is `h_hyst`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluxField {
    /// `H_hyst + R(dB/dt)`.
    pub h: f64,
    pub power: Power,
}

/// See [`FluxField`].
pub fn field(losses: &Losses, h_hyst: f64, b_rate: f64) -> FluxField {
    FluxField {
        h: h_hyst + losses.field(b_rate),
        power: losses.power(h_hyst, b_rate),
    }
}

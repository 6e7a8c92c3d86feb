//! Jiles-Atherton hysteresis and its inverse compensator, packaged as an FMI
//! co-simulation FMU. The model itself is the `ja-physics` crate, which knows
//! nothing of FMI; [`fmi`] is the layer that exports it through the C ABI.

pub mod fmi;

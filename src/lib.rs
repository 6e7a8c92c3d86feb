//! Jiles-Atherton hysteresis and its inverse compensator, packaged as an FMI 2.0
//! co-simulation FMU.
//!
//! * [`physics`] is the model: pure, safe Rust that knows nothing of FMI.
//! * [`fmi`] is the thin C ABI layer on top of it.
//! * [`fit`] identifies the parameters from measured loops (the `ja-fit` CLI).

pub mod fit;
pub mod fmi;
pub mod physics;

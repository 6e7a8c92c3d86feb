//! Test support: the independent uncondensed reference model, the energy
//! average of the anisotropic curve, and field paths.
#![allow(dead_code)]

pub mod cosim;
pub mod energy_average;
pub mod uncondensed;

#[allow(unused_imports)]
pub use ja_physics::sampling::piecewise;

/// Major loop from the demagnetized state with nested minor loops (A/m).
pub const MAJOR_AND_MINOR: [f64; 11] = [0.0, 3e5, -3e5, 3e5, 5e4, 1.5e5, -1e5, 2e5, 1e5, -2e5, 3e5];

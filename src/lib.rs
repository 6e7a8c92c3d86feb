//! Jiles-Atherton hysteresis and its inverse compensator, packaged as an FMI
//! co-simulation FMU. The model itself is the `ja-physics` crate, which knows
//! nothing of FMI.
//!
//! * [`fmu`]: the FMU whatever the ABI: instance, lifecycle, variables,
//!   stepping, derivatives, FMU states.
//! * [`guard`]: what every exported function does first: catch panics, check
//!   the instance pointer and the call state, read the arguments.
//! * [`fmi2`], [`fmi3`]: the FMI 2.0 and FMI 3.0 ABIs, shells of exported
//!   functions over the core.

pub mod fmi2;
pub mod fmi3;
pub mod fmu;
pub mod guard;

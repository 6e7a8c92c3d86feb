//! Parameter identification from measured M-H loops (the `ja-fit` tool).
//!
//! * [`data`]: reading and validating measured loops.
//! * [`estimate`]: initial estimates from loop features.
//! * [`simulate`]: the loop simulation with the forward operator, the fit's
//!   coordinates and residuals.
//! * [`optimize`]: the driver (screening, restarts, Levenberg-Marquardt).
//! * [`report`]: the JSON parameter file and the PNG plot.

pub mod data;
pub mod estimate;
pub mod magnet;
pub mod material;
pub mod optimize;
pub mod parametrize;
pub mod periodic;
pub mod predict;
pub mod report;
pub mod simulate;
pub mod staged;

pub use data::{load_csv, load_reader, DataError, LoadOptions, Loop, LoopSplit, Response};
pub use optimize::{default_restarts, evaluate, fit, FitError, FitOptions, FitResult, Progress};
pub use simulate::{anisotropic_family, nrms, simulate_loop, Coordinates, FIT_TOLERANCE};

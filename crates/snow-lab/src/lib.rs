//! # snow-lab
//!
//! The lab above the engine: snow samples ([`sample`]), the experiments
//! they are put through ([`rig`]: unconfined compression), the laws they
//! take ([`laws`]: bundles of contact and bond laws, named in scene files), measurements
//! through the engine's public view of its interactions ([`measure`]:
//! the Love–Weber stress), scene files ([`scene`]), output
//! ([`output`]: CSV, VTK, plots) and open calibration of the parameters
//! the literature leaves open ([`calibrate`]), studies of speed against
//! accuracy ([`study`]) and the model advisor ([`advisor`]). SI units throughout.

pub mod advisor;
pub mod calibrate;
pub mod checkpoint;
pub mod laws;
pub mod measure;
pub mod output;
pub mod rig;
pub mod sample;
pub mod scene;
pub mod study;

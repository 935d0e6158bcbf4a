//! # snow-sim
//!
//! The [`Simulation`] that composes grains, walls, a contact model and an
//! integrator, built and validated by [`SimulationBuilder`]; its step loop,
//! contact bookkeeping with history carried across neighbour rebuilds,
//! bonds (forces, rupture, formation) from a [`snow_bond::BondModel`],
//! deterministic parallel force computation, energy bookkeeping
//! ([`EnergyReport`]) and output ([`output`]: CSV and VTK). Scene helpers
//! live in [`scene`].

mod bonds;
mod builder;
pub mod compression;
mod energy;
mod engine;
mod error;
pub mod output;
mod pool;
pub mod sample;
pub mod scene;
mod simulation;
pub mod stress;

pub use bonds::BondStats;
pub use builder::{SimulationBuilder, TimeStep};
pub use energy::EnergyReport;
pub use engine::{ForceStats, CHUNK};
pub use error::{RunError, SetupError};
pub use simulation::{PointLoad, Simulation};

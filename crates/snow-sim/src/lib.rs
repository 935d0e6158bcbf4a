//! # snow-sim
//!
//! The engine: the [`Simulation`] that composes grains, walls, a contact
//! model, a bond model and an integrator, built and validated by
//! [`SimulationBuilder`]; its step loop, contact bookkeeping with history
//! carried across neighbour rebuilds, the scheduling of the bond chain of
//! a [`snow_bond::BondModel`], deterministic parallel force computation,
//! energy bookkeeping ([`EnergyReport`]) and a public view of its
//! interactions ([`Interaction`]). Experiments, samples, measurements and
//! output live above it, in `snow-lab`.

mod bonds;
mod builder;
mod energy;
mod engine;
mod error;
mod interaction;
mod pool;
mod simulation;

pub use bonds::BondStats;
pub use builder::{SimulationBuilder, TimeStep};
pub use energy::EnergyReport;
pub use engine::{ForceStats, CHUNK};
pub use error::{ObserverError, RunError, SetupError};
pub use interaction::Interaction;
pub use simulation::{PointLoad, Simulation};
#[cfg(feature = "serde")]
pub use simulation::{RestoreError, SimulationState};

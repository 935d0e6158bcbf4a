//! # snow-integrate
//!
//! Time integration of grains: the object-safe [`Integrator`] trait with
//! [`VelocityVerlet`] and [`SymplecticEuler`] (and [`PerGrainStep`], their
//! half steps range by range), exact quaternion rotation
//! ([`rotation::rotate`]), the [`CriticalTimeStep`] estimate, the
//! [`StabilityMonitor`] that stops a diverging run with an
//! [`InstabilityError`], and Cundall's [`LocalDamping`].

pub mod damping;
pub mod integrator;
pub mod rotation;
pub mod stability;
pub mod timestep;

pub use damping::LocalDamping;
pub use integrator::{Integrator, PerGrainStep, SymplecticEuler, VelocityVerlet};
pub use stability::{GrainMotion, GrainProblem, InstabilityError, StabilityMonitor};
pub use timestep::CriticalTimeStep;

//! Helpers shared by the verification tests.
#![allow(dead_code)]

use snow_contact::{ContactModel, NormalLaw, TangentialLaw};
use snow_core::{Material, MaterialTable, ParticleSpec, ParticleTag, Particles, Wall};
use snow_integrate::StabilityMonitor;
use snow_sim::{Simulation, SimulationBuilder, TimeStep};

pub use glam::DVec3;

/// A material with the given density, modulus and Poisson ratio.
pub fn material(density: f64, e: f64, nu: f64) -> Material {
    Material {
        density,
        youngs_modulus: e,
        poisson_ratio: nu,
        friction: 0.3,
        restitution: 1.0,
    }
}

/// A scene of the given grains and walls, no gravity, fixed step, checked every step.
pub fn scene(
    grains: &[ParticleSpec],
    mat: Material,
    walls: &[Wall],
    normal: Box<dyn NormalLaw>,
    tangential: Box<dyn TangentialLaw>,
    dt: f64,
) -> Simulation {
    let materials = MaterialTable::single(mat).expect("valid material");
    let mut p = Particles::new();
    for g in grains {
        p.add(*g, &materials).expect("valid grain");
    }
    SimulationBuilder::new(p, materials, ContactModel::new(normal, tangential))
        .walls(walls.iter().copied())
        .time_step(TimeStep::Fixed(dt))
        .stability(StabilityMonitor::default(), 1)
        .build()
        .expect("valid scene")
}

/// Index of the grain with tag `t`.
pub fn idx(sim: &Simulation, t: u32) -> usize {
    sim.particles().index_of(ParticleTag(t)).expect("grain exists")
}

/// Position, velocity and angular velocity of grain `t`.
pub fn state(sim: &Simulation, t: u32) -> (DVec3, DVec3, DVec3) {
    let i = idx(sim, t);
    let p = sim.particles();
    (p.position[i], p.velocity[i], p.angular_velocity[i])
}

/// Relative error.
pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

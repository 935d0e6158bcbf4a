//! The state of a simulation, saved whole and restored into a simulation
//! built from the same scene: the run goes on bitwise as if it had never
//! stopped.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::*;
use crate::bonds::SavedBonds;

/// Everything of a [`Simulation`] that a run changes: the grains (in their
/// current order, with the forces of the last step, which the next step's
/// first half uses), the walls and their forces, the time step, time and
/// step count, the neighbour grid and its reference positions, the contact
/// and grain–wall pairs with their histories and the partitions of the
/// force pass, the bonds with their histories, the rupture log and the
/// slow laws' clocks, the energy bookkeeping, the point loads and the
/// environment. What a scene sets once (materials, laws, integrator,
/// damping, domain, thread count) is not in it: it is restored into a
/// simulation built from the same scene ([`Simulation::restore`]).
///
/// With serde (feature `serde`), in any format that keeps an `f64`
/// exactly (a binary one such as bincode).
#[derive(Debug, Serialize, Deserialize)]
pub struct SimulationState {
    particles: Particles,
    walls: Vec<Wall>,
    wall_force: Vec<DVec3>,
    wall_reference: Vec<DVec3>,
    gravity: DVec3,
    dt: f64,
    critical_dt: f64,
    time: f64,
    step: u64,
    physical_time: f64,
    environment: Environment,
    grid: NeighbourGrid,
    squared_displacement: f64,
    engine: ContactEngine,
    stats: ForceStats,
    wall_work: f64,
    initial_energy: f64,
    rebuilds: u64,
    lost_history: usize,
    bonds: Option<SavedBonds>,
    bond_stats: BondStats,
    loads: Vec<PointLoad>,
}

impl SimulationState {
    /// Steps the saved simulation had taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Grains of the saved simulation.
    pub fn grains(&self) -> usize {
        self.particles.len()
    }
}

/// A saved state that does not fit the simulation it is restored into.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("the saved state does not fit this simulation: it holds {what}")]
pub struct RestoreError {
    /// What does not fit.
    pub what: String,
}

impl Simulation {
    /// A copy of the state (see [`SimulationState`]), taken between two
    /// calls of the stepping methods.
    pub fn state(&self) -> SimulationState {
        debug_assert_eq!(self.pending, Pending::Nothing);
        SimulationState {
            particles: self.particles.clone(),
            walls: self.walls.clone(),
            wall_force: self.wall_force.clone(),
            wall_reference: self.wall_reference.clone(),
            gravity: self.gravity,
            dt: self.dt,
            critical_dt: self.critical_dt,
            time: self.time,
            step: self.step,
            physical_time: self.physical_time,
            environment: self.environment,
            grid: self.grid.clone(),
            squared_displacement: self.squared_displacement,
            engine: self.engine.saved(),
            stats: self.stats,
            wall_work: self.wall_work,
            initial_energy: self.initial_energy,
            rebuilds: self.rebuilds,
            lost_history: self.lost_history,
            bonds: self.bonds.as_ref().map(BondEngine::saved),
            bond_stats: self.bond_stats,
            loads: self.loads.clone(),
        }
    }

    /// Continues from `state`, saved from a simulation of the same scene
    /// (the same grains, walls, materials and laws): every later step is
    /// bitwise that of the saved simulation. A state that does not fit
    /// (another number of grains or walls, another history layout, an
    /// index out of range) is refused and the simulation left as it was.
    pub fn restore(&mut self, s: SimulationState) -> Result<(), RestoreError> {
        self.check_restorable(&s).map_err(|what| RestoreError { what })?;
        if let (Some(engine), Some(saved)) = (&mut self.bonds, s.bonds) {
            engine
                .restore(saved, s.particles.len())
                .map_err(|what| RestoreError { what })?;
        }
        self.particles = s.particles;
        self.walls = s.walls;
        self.wall_force = s.wall_force;
        self.wall_reference = s.wall_reference;
        self.gravity = s.gravity;
        self.dt = s.dt;
        self.critical_dt = s.critical_dt;
        self.time = s.time;
        self.step = s.step;
        self.physical_time = s.physical_time;
        self.environment = s.environment;
        self.grid = s.grid;
        self.squared_displacement = s.squared_displacement;
        self.engine = s.engine;
        self.stats = s.stats;
        self.wall_work = s.wall_work;
        self.initial_energy = s.initial_energy;
        self.rebuilds = s.rebuilds;
        self.lost_history = s.lost_history;
        self.bond_stats = s.bond_stats;
        self.loads = s.loads;
        self.pending = Pending::Nothing;
        Ok(())
    }

    /// What of `s` does not fit this simulation, if anything.
    fn check_restorable(&self, s: &SimulationState) -> Result<(), String> {
        let (grains, walls) = (s.particles.len(), s.walls.len());
        if grains != self.particles.len() || walls != self.walls.len() {
            return Err(format!(
                "{grains} grains and {walls} walls where the scene has {} and {}",
                self.particles.len(),
                self.walls.len()
            ));
        }
        s.particles.check_consistent()?;
        if s.particles
            .material()
            .iter()
            .any(|&m| m as usize >= self.materials.len())
        {
            return Err(format!(
                "a grain material outside the {} of the scene",
                self.materials.len()
            ));
        }
        if s.walls.iter().any(|w| w.material as usize >= self.materials.len()) {
            return Err(format!(
                "a wall material outside the {} of the scene",
                self.materials.len()
            ));
        }
        if s.wall_force.len() != walls || s.wall_reference.len() != walls {
            return Err("wall forces or references of another number of walls".into());
        }
        if s.bonds.is_some() != self.bonds.is_some() {
            return Err(format!(
                "{} where the scene has {}",
                if s.bonds.is_some() { "bonds" } else { "no bonds" },
                if self.bonds.is_some() { "bond laws" } else { "none" }
            ));
        }
        if s.grid.skin() != self.grid.skin() {
            return Err(format!(
                "a skin of {} m where the scene has {} m",
                s.grid.skin(),
                self.grid.skin()
            ));
        }
        if s.loads.iter().any(|l| s.particles.index_of(l.grain).is_none()) {
            return Err("a point load on a grain that is not there".into());
        }
        let material_pairs = self.materials.len() * self.materials.len();
        self.engine.check_restored(&s.engine, grains, walls, material_pairs)
    }
}

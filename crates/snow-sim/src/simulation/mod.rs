//! The simulation and its step loop.

use glam::DVec3;
use snow_bond::{BondModel, BondStore, BondStress, ContactState, RuptureEvent};
use snow_contact::ContactModel;
use snow_core::tasks::{map_ranges, map_tasks};
use snow_core::{
    Domain, Environment, KinematicsMut, MaterialTable, MergeReport, MotionKind, NeighbourGrid, PairKey, PairStore,
    ParamError, ParticleTag, Particles, StepContext, Wall,
};
use snow_integrate::{GrainMotion, GrainProblem, InstabilityError, Integrator, LocalDamping, StabilityMonitor};

use crate::bonds::{BondEngine, BondStats};
use crate::energy::EnergyReport;
use crate::engine::{ContactEngine, Finish, ForceStats};
use crate::error::{ObserverError, RunError};
use crate::pool::WorkerPool;

mod checks;
mod edit;
#[cfg(feature = "serde")]
mod state;
mod step;

#[cfg(feature = "serde")]
pub use state::{RestoreError, SimulationState};

/// A DEM simulation: grains, walls, the contact model and the integrator,
/// composed from boxed laws by [`crate::SimulationBuilder`].
///
/// # The step
/// 1. integrator, first half (kick, drift, orientation); walls move;
/// 2. neighbour grid rebuilt if a grain or wall moved more than half the
///    skin (grains reordered in cell order, pair history carried over by key);
/// 3. external loads (gravity, point loads), contact forces of the unbonded
///    pairs, bond forces;
/// 4. lifecycle: broken bonds removed (their pairs fall back to the contact
///    law), new bonds formed from sustained contacts;
/// 5. optional local damping; integrator, second half;
/// 6. stability monitor, wall work and energy bookkeeping.
///
/// Within [`Simulation::run`], the second half of step 5 is left to the
/// next step's first half, done in the same pass over the grains (with the
/// displacement check of step 2). In a scene whose contact pass completes
/// the forces (no bonds, point loads or damping), step 5 is done inside
/// the parallel force pass, partition by partition, as soon as a
/// partition's forces are complete: within a run together with the next
/// step's first half and displacement check, and at a step the stability
/// monitor checks together with the checks of step 6. The results are
/// bitwise those of single steps, and a run stopped by the checks stops in
/// the state of the end of the step that failed them.
#[derive(Debug)]
pub struct Simulation {
    pub(crate) particles: Particles,
    pub(crate) materials: MaterialTable,
    pub(crate) walls: Vec<Wall>,
    pub(crate) wall_force: Vec<DVec3>,
    pub(crate) wall_reference: Vec<DVec3>,
    pub(crate) gravity: DVec3,
    pub(crate) dt: f64,
    pub(crate) critical_dt: f64,
    /// Fraction of the critical step kept by an automatic time step.
    pub(crate) auto_safety: Option<f64>,
    pub(crate) time: f64,
    pub(crate) step: u64,
    pub(crate) model: ContactModel,
    pub(crate) integrator: Box<dyn Integrator>,
    pub(crate) monitor: StabilityMonitor,
    pub(crate) monitor_every: u64,
    /// What the last step left for the next one (see `step_inner`);
    /// nothing between calls of the public stepping methods.
    pub(crate) pending: Pending,
    pub(crate) damping: Option<LocalDamping>,
    pub(crate) domain: Option<Domain>,
    pub(crate) grid: NeighbourGrid,
    /// Largest squared distance of a grain from where it was at the last
    /// rebuild, for the positions of the next force pass, m².
    pub(crate) squared_displacement: f64,
    pub(crate) engine: ContactEngine,
    pub(crate) pool: Option<WorkerPool>,
    pub(crate) stats: ForceStats,
    pub(crate) wall_work: f64,
    pub(crate) initial_energy: f64,
    pub(crate) reorder: bool,
    pub(crate) rebuilds: u64,
    pub(crate) lost_history: usize,
    pub(crate) bonds: Option<BondEngine>,
    pub(crate) bond_stats: BondStats,
    pub(crate) loads: Vec<PointLoad>,
    pub(crate) sustained: Vec<(usize, ContactState)>,
    pub(crate) environment: Environment,
    pub(crate) physical_time: f64,
}

/// What a step inside a run leaves for the next step to finish.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Pending {
    /// Nothing: the state is that of the end of the step.
    Nothing,
    /// The closing kick of the step, of this length (s).
    Correct(f64),
    /// The closing kick and the next step's first half, both done in the
    /// force pass, which also measured how far the grains then are from
    /// where they were at the last rebuild.
    Predicted {
        /// Length of the next step, whose first half is done (s).
        dt: f64,
        /// Largest squared distance of a grain from where it was at the
        /// last rebuild, m².
        squared_displacement: f64,
    },
}

/// A constant external force and moment on one grain.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PointLoad {
    /// The grain.
    pub grain: ParticleTag,
    /// Force, N.
    pub force: DVec3,
    /// Moment, N m.
    pub torque: DVec3,
}

impl Simulation {
    /// Grains.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// Grains, mutable (e.g. to set velocities between runs). Changing
    /// positions by more than half the skin, or the motion kind of a grain,
    /// requires [`Simulation::refresh`] (pairs of two grains that are not
    /// free are left out of the contact lists when they are built).
    pub fn particles_mut(&mut self) -> &mut Particles {
        &mut self.particles
    }

    /// Material table.
    pub fn materials(&self) -> &MaterialTable {
        &self.materials
    }

    /// Walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// Wall `w`, mutable (e.g. to change its velocity).
    pub fn wall_mut(&mut self, w: usize) -> Option<&mut Wall> {
        self.walls.get_mut(w)
    }

    /// Force the grains exert on wall `w` in the last step, N.
    pub fn wall_force(&self, w: usize) -> Option<DVec3> {
        self.wall_force.get(w).copied()
    }

    /// Time step, s. An automatic step ([`crate::TimeStep::Auto`]) shrinks
    /// with the critical step when bonds formed or grown during the run
    /// stiffen the scene; a fixed one stops the run instead.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Critical time step estimate (safety factor 1), s.
    pub fn critical_dt(&self) -> f64 {
        self.critical_dt
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Physical time Σ S Δt: simulated time with each step counted S times
    /// under time scaling, s.
    pub fn physical_time(&self) -> f64 {
        self.physical_time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Temperature and time scaling the laws see.
    pub fn environment(&self) -> Environment {
        self.environment
    }

    /// Changes the temperature or time scaling from the next step on.
    pub fn set_environment(&mut self, environment: Environment) {
        self.environment = environment;
    }

    /// Gravity, m/s².
    pub fn gravity(&self) -> DVec3 {
        self.gravity
    }

    /// The contact model.
    pub fn contact_model(&self) -> &ContactModel {
        &self.model
    }

    /// Grain–grain candidate pairs with their history.
    pub fn pairs(&self) -> &PairStore {
        self.engine.pairs()
    }

    /// Grain–wall candidate pairs (first = grain index, second = wall index).
    pub fn wall_pairs(&self) -> &PairStore {
        self.engine.walls()
    }

    /// Statistics of the last force pass.
    pub fn force_stats(&self) -> &ForceStats {
        &self.stats
    }

    /// Neighbour rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Candidate grain pairs the last force pass tested for contact: those
    /// that were close enough at the last rebuild to touch by now, given
    /// how far the grains have moved since (at most [`Self::pairs`]' count).
    pub fn tested_pairs(&self) -> usize {
        self.engine.tested_pairs()
    }

    /// Pairs dropped by rebuilds while still carrying history (0 unless
    /// grains moved further than the skin allows between rebuilds).
    pub fn lost_history(&self) -> usize {
        self.lost_history
    }

    /// Mean number of touching grain–grain contacts per grain (each contact
    /// counted for both grains).
    pub fn contacts_per_grain(&self) -> f64 {
        if self.particles.is_empty() {
            0.0
        } else {
            2.0 * self.stats.grain_contacts as f64 / self.particles.len() as f64
        }
    }

    /// The bonds, if the simulation has a bond model.
    pub fn bonds(&self) -> Option<&BondStore> {
        self.bonds.as_ref().map(|b| b.store())
    }

    /// The bond model, if any.
    pub fn bond_model(&self) -> Option<&BondModel> {
        self.bonds.as_ref().map(|b| b.model())
    }

    /// Peak rim stresses of each bond in the last force pass, in the order
    /// of [`Simulation::bonds`], Pa.
    pub fn bond_stresses(&self) -> &[BondStress] {
        self.bonds.as_ref().map_or(&[], |b| b.store().stresses())
    }

    /// Statistics of the last bond pass.
    pub fn bond_stats(&self) -> &BondStats {
        &self.bond_stats
    }

    /// Every bond rupture so far, in order.
    pub fn ruptures(&self) -> &[RuptureEvent] {
        self.bonds.as_ref().map_or(&[], |b| b.store().ruptures())
    }

    /// Bonds formed from sustained contacts during the run so far.
    pub fn bonds_formed(&self) -> usize {
        self.bonds.as_ref().map_or(0, |b| b.formed())
    }

    /// What the laws are told about the current step: its length, the
    /// time, the physical time and the environment.
    pub fn step_context(&self) -> StepContext {
        StepContext::new(self.dt, self.time)
            .in_environment(self.environment)
            .at_physical_time(self.physical_time)
    }

    /// Energies now (see [`EnergyReport`]).
    pub fn energies(&self) -> EnergyReport {
        EnergyReport::measure(
            &self.particles,
            self.gravity,
            self.stats.stored_energy + self.bond_stats.stored_energy,
            self.wall_work,
            self.initial_energy,
        )
    }
}

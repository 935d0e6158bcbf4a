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
use crate::error::RunError;
use crate::pool::WorkerPool;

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

    /// Bonds the grains `a` and `b` (tags) with a neck of radius `radius`
    /// (m), at rest in their current state. Returns false if they were
    /// bonded already. The critical step is lowered to include the new bond;
    /// if the time step exceeds it, the next step stops with
    /// [`RunError::Unstable`].
    pub fn bond(&mut self, a: ParticleTag, b: ParticleTag, radius: f64) -> Result<bool, ParamError> {
        let Some(engine) = self.bonds.as_mut() else {
            return Err(ParamError::Inconsistent(
                "this simulation has no bond model; give one to the builder (SimulationBuilder::bonds)".into(),
            ));
        };
        let added = engine.bond(&self.particles, a, b, radius, self.time)?;
        if let Some(pair) = self.engine.pairs().find(PairKey::of_tags(a, b)) {
            self.engine.mark_bonded(pair);
        }
        self.include_bonds_in_critical_step();
        Ok(added)
    }

    /// Ages the bonds at rest: every neck grows by the bond model's
    /// sintering law over `duration` (s of physical time) at the current
    /// temperature, as if the sample had rested that long (sintering laws
    /// integrate exactly, so one call equals any number of steps). Lowers the
    /// critical step for the thicker necks. Returns how many necks grew; an
    /// error if `duration` is negative or not finite or the model has no
    /// sintering law.
    pub fn age_bonds(&mut self, duration: f64) -> Result<usize, ParamError> {
        snow_core::error::check_non_negative("ageing time", duration, "s")?;
        let temperature = self.environment.temperature_k();
        let Some(engine) = self.bonds.as_mut() else {
            return Err(ParamError::Inconsistent(
                "this simulation has no bond model to age".into(),
            ));
        };
        if engine.model().sintering().is_none() {
            return Err(ParamError::Inconsistent(
                "the bond model has no sintering law (BondModel::with_sintering) to age the bonds with".into(),
            ));
        }
        let grew = engine.age(&self.particles, temperature, duration);
        self.include_bonds_in_critical_step();
        Ok(grew)
    }

    /// Applies a constant force `force` (N) and moment `torque` (N m) to
    /// grain `grain` from now on, replacing any load it had.
    pub fn set_load(&mut self, grain: ParticleTag, force: DVec3, torque: DVec3) -> Result<(), ParamError> {
        if self.particles.index_of(grain).is_none() {
            return Err(ParamError::BadIndex {
                field: "grain tag of a point load",
                value: grain.0 as usize,
                valid: format!("0..{}", self.particles.len()),
            });
        }
        snow_core::error::check_finite_vec("point load force", force)?;
        snow_core::error::check_finite_vec("point load moment", torque)?;
        self.loads.retain(|l| l.grain != grain);
        self.loads.push(PointLoad { grain, force, torque });
        Ok(())
    }

    /// Removes all point loads.
    pub fn clear_loads(&mut self) {
        self.loads.clear();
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

    fn run_in_pool<R: Send>(&mut self, f: impl FnOnce(&mut Self) -> R + Send) -> R {
        match self.pool.clone() {
            Some(pool) => pool.install(|| f(self)),
            None => f(self),
        }
    }

    /// Rebuilds the neighbour lists now and recomputes forces (after
    /// changing positions by hand).
    pub fn refresh(&mut self) {
        self.run_in_pool(|s| {
            s.rebuild();
            s.compute_forces();
        });
    }

    pub(crate) fn rebuild(&mut self) {
        let n = self.particles.len();
        if self.reorder && n > 1 {
            self.grid.build(&self.particles.position, self.particles.radius());
            let order = self.grid.cell_order().to_vec();
            if let Err(e) = self.particles.permute(&order) {
                // the grid always yields a permutation of the grains
                unreachable!("grid cell order is not a permutation: {e}");
            }
            if let Some(b) = &mut self.bonds {
                b.remap(&self.particles);
            }
        }
        self.grid.build(&self.particles.position, self.particles.radius());
        let bonds = &self.bonds;
        let bonded = |k| bonds.as_ref().is_some_and(|b| b.store().contains(k));
        let (pairs, walls): (MergeReport, MergeReport) =
            self.engine
                .rebuild(&self.particles, &self.grid, &self.walls, &self.materials, bonded);
        self.lost_history += pairs.dropped_with_history + walls.dropped_with_history;
        for (r, w) in self.wall_reference.iter_mut().zip(&self.walls) {
            *r = w.point();
        }
        self.squared_displacement = 0.0;
        self.rebuilds += 1;
    }

    /// True if a wall has moved more than half the skin since the last
    /// rebuild, or the grid is not yet built for these grains.
    fn walls_need_rebuild(&self) -> bool {
        let half = 0.5 * self.grid.skin();
        let wall_moved = self
            .walls
            .iter()
            .zip(&self.wall_reference)
            .any(|(w, r)| (w.point() - *r).length_squared() > half * half);
        wall_moved || self.grid.builds() == 0 || self.particles.len() != self.grid.reference_positions().len()
    }

    /// Opens the step of `dt` (s): the integrator's first half, after the
    /// closing kick of the step of `ending` (s) if that was left to it.
    /// Returns the largest squared distance of a grain from where it was
    /// at the last rebuild, m², measured in the same pass over the grains
    /// when the scheme has a per-grain step.
    fn open_step(&mut self, ending: Option<f64>, dt: f64) -> f64 {
        let Some(scheme) = self.integrator.per_grain() else {
            match ending {
                Some(ending) => self.integrator.correct_and_predict(&mut self.particles, ending, dt),
                None => self.integrator.predict(&mut self.particles, dt),
            }
            let x = &self.particles.position;
            return map_ranges(x.len(), |range| {
                self.grid.largest_squared_displacement(&x[range.clone()], range.start)
            })
            .into_iter()
            .fold(0.0, f64::max);
        };
        let grid = &self.grid;
        let open = |first: usize, mut grains: KinematicsMut<'_>| {
            match ending {
                Some(ending) => scheme.correct_and_predict_range(grains.reborrow(), ending, dt),
                None => scheme.predict_range(grains.reborrow(), dt),
            }
            grid.largest_squared_displacement(grains.position, first)
        };
        map_tasks(self.particles.kinematics_mut(), open)
            .into_iter()
            .fold(0.0, f64::max)
    }

    pub(crate) fn compute_forces(&mut self) {
        self.compute_forces_and_end(None, true);
    }

    /// Computes all forces. With an `end` (only for a scene without bonds, point loads or damping, whose
    /// forces the contact pass completes, and a scheme with a per-grain
    /// step, [`Integrator::per_grain`]), each partition's grains are then
    /// brought to the end of the step (and on) within the pass; the result
    /// holds what that found, one entry per partition in store order.
    /// The contacts' stored energy is reported if `energy` (else
    /// [`ForceStats::stored_energy`] of the pass is zero: a step whose
    /// end is left to the next one cannot be read).
    fn compute_forces_and_end(&mut self, end: Option<StepEnd>, energy: bool) -> Vec<PartitionEnd> {
        self.wall_force.iter_mut().for_each(|f| *f = DVec3::ZERO);
        let mut ctx = StepContext::new(self.dt, self.time)
            .in_environment(self.environment)
            .at_physical_time(self.physical_time);
        ctx.energy = energy;
        let grid = &self.grid;
        let checks = self.grain_checks();
        let scheme = self.integrator.per_grain();
        let finish = end.zip(scheme).map(|(end, scheme)| {
            move |mut grains: KinematicsMut<'_>, first: usize| match end {
                StepEnd::Close { dt, check } => {
                    scheme.correct_range(grains.reborrow(), dt);
                    PartitionEnd {
                        checked: check.then(|| checks.first_problems(GrainMotion::of_range(&grains), first)),
                        ..PartitionEnd::default()
                    }
                }
                StepEnd::CloseAndOpen { dt } => {
                    scheme.correct_and_predict_range(grains.reborrow(), dt, dt);
                    PartitionEnd {
                        squared_displacement: grid.largest_squared_displacement(grains.position, first),
                        ..PartitionEnd::default()
                    }
                }
            }
        });
        let (stats, ends) = self.engine.compute(
            &self.model,
            &ctx,
            &mut self.particles,
            self.gravity,
            &self.walls,
            &mut self.wall_force,
            self.squared_displacement.sqrt(),
            finish.as_ref().map(|f| f as &Finish<'_, PartitionEnd>),
        );
        self.stats = stats;
        if let Some(b) = &mut self.bonds {
            self.bond_stats = b.compute(&ctx, &mut self.particles.kinematics_mut());
            if self.bond_stats.grew > 0 {
                // thicker necks are stiffer
                self.include_bonds_in_critical_step();
            }
        }
        for l in &self.loads {
            if let Some(i) = self.particles.index_of(l.grain) {
                let k = self.particles.kinematics_mut();
                k.force[i] += l.force;
                k.torque[i] += l.torque;
            }
        }
        ends
    }

    /// Removes broken bonds and forms new ones.
    fn bond_lifecycle(&mut self) {
        let Some(b) = &mut self.bonds else {
            return;
        };
        let material = self.particles.material();
        let (x, radius) = (&self.particles.position, self.particles.radius());
        for (key, [a, c]) in b.remove_broken() {
            let (i, j) = (a as usize, c as usize);
            let pair = self.materials.pair_index(material[i], material[j]);
            let overlap = radius[i] + radius[j] - (x[j] - x[i]).length();
            self.engine.add_candidate(&self.model, key, [a, c], pair, overlap);
        }
        if let Some(rule) = b.model().formation() {
            let min = rule.min_duration();
            self.engine
                .sustained_contacts(&self.particles, min, &mut self.sustained);
            if !self.sustained.is_empty() {
                let formed = b.form(&self.particles, &self.sustained, self.time);
                for &pair in &formed {
                    self.engine.mark_bonded(pair);
                }
                if !formed.is_empty() {
                    self.include_bonds_in_critical_step();
                }
            }
        }
    }

    /// Lowers the critical step to what the bonds allow (after bonds were
    /// added during the run); the next step refuses to run if the time step
    /// now exceeds it.
    fn include_bonds_in_critical_step(&mut self) {
        if let Some(b) = &self.bonds {
            let (translational, rotational) = b.critical_time_step(&self.particles);
            self.critical_dt = self.critical_dt.min(translational).min(rotational);
            if let Some(safety) = self.auto_safety {
                // an automatic step stays the same fraction of the critical one
                self.dt = self.dt.min(safety * self.critical_dt);
            }
        }
    }

    /// Advances by one step.
    pub fn step(&mut self) -> Result<(), RunError> {
        self.run_in_pool(|s| s.step_inner(false))
    }

    /// Advances by `steps` steps, stopping at the first error.
    pub fn run(&mut self, steps: u64) -> Result<(), RunError> {
        self.run_in_pool(|s| {
            for k in 1..=steps {
                // within the run, a step's closing kick joins the next one's drift
                s.step_inner(k < steps)?;
            }
            Ok(())
        })
    }

    /// Advances by `steps` steps and calls `observe` every `every` steps
    /// (and after the last). The state is checked by the stability monitor
    /// before each call, so no diverged state reaches an observer.
    pub fn run_observed(
        &mut self,
        steps: u64,
        every: u64,
        observe: &mut (dyn FnMut(&Simulation) -> Result<(), String> + Send),
    ) -> Result<(), RunError> {
        let every = every.max(1);
        self.run_in_pool(|s| {
            for k in 1..=steps {
                let observed = k % every == 0 || k == steps;
                s.step_inner(!observed)?;
                if observed {
                    s.check_stability()?;
                    observe(s).map_err(|message| RunError::Observer { step: s.step, message })?;
                }
            }
            Ok(())
        })
    }

    /// One step. With `defer`, the closing kick (`correct`) is left to the
    /// next step, which does it in one pass with its own drift; the state
    /// between the two is then not for reading, so only `run` defers, and
    /// never at a step the stability monitor checks. Where the contact
    /// pass completes the forces (no bonds, point loads or damping) and the
    /// scheme has a per-grain step ([`Integrator::per_grain`]), both are
    /// done within the force pass instead, range by range as the forces are
    /// complete, with the check whether a grain has moved far enough for a
    /// rebuild; the result is the same bits. Such a scene ends a step that
    /// is not deferred within the force pass too, with the checks of each
    /// grain if the monitor checks the step ([`StepEnd::Close`]).
    fn step_inner(&mut self, defer: bool) -> Result<(), RunError> {
        // a step whose first half is done has the length it was begun with
        let dt = match self.pending {
            Pending::Predicted { dt, .. } => dt,
            _ => self.dt,
        };
        if dt > self.critical_dt {
            // a step that advanced within the force pass had no bonds,
            // which alone lower the critical step, so only a kick can wait
            if let Pending::Correct(ending) = self.pending {
                self.integrator.correct(&mut self.particles, ending);
                self.pending = Pending::Nothing;
            }
            // only bonds added during the run can lower the critical step
            return Err(RunError::Unstable(InstabilityError {
                step: self.step,
                grain: 0,
                quantity: "time step / critical step (a bond added during the run is too stiff for the step)",
                value: dt / self.critical_dt,
                dt,
                suggested_dt: 0.2 * self.critical_dt,
            }));
        }
        self.squared_displacement = match std::mem::replace(&mut self.pending, Pending::Nothing) {
            Pending::Nothing => self.open_step(None, dt),
            Pending::Correct(ending) => self.open_step(Some(ending), dt),
            Pending::Predicted {
                squared_displacement, ..
            } => squared_displacement,
        };
        for w in &mut self.walls {
            w.advance(dt);
        }
        self.time += dt;
        self.physical_time += self.environment.time_scale() * dt;
        self.step += 1;
        let rebuild = self.walls_need_rebuild() || self.grid.beyond_half_skin(self.squared_displacement);
        if rebuild {
            // a state that is running away must not reach the grid
            self.check_stability()?;
            self.rebuild();
        }
        let monitored = self.step % self.monitor_every == 0;
        let defer = defer && !monitored;
        let contacts_only = self.bonds.is_none() && self.loads.is_empty() && self.damping.is_none();
        let mut checked = None;
        if contacts_only && self.integrator.per_grain().is_some() {
            // the force pass ends the step (and, deferred, opens the next)
            let end = if defer {
                StepEnd::CloseAndOpen { dt }
            } else {
                StepEnd::Close { dt, check: monitored }
            };
            let ends = self.compute_forces_and_end(Some(end), !defer);
            if defer {
                self.pending = Pending::Predicted {
                    dt,
                    squared_displacement: ends.iter().map(|e| e.squared_displacement).fold(0.0, f64::max),
                };
            } else if monitored {
                checked = Some(
                    ends.iter()
                        .filter_map(|e| e.checked)
                        .fold(GrainCheck::default(), GrainCheck::then),
                );
            }
        } else {
            self.compute_forces_and_end(None, !defer);
            self.bond_lifecycle();
            if let Some(d) = &self.damping {
                d.apply(&mut self.particles);
            }
            if defer {
                self.pending = Pending::Correct(dt);
            } else {
                self.integrator.correct(&mut self.particles, dt);
            }
        }
        for (w, f) in self.walls.iter().zip(&self.wall_force) {
            // power delivered to the grains: their force (−f) times wall velocity
            self.wall_work -= f.dot(w.velocity) * dt;
        }
        if monitored {
            match checked {
                Some(found) => self.verdict(found)?,
                None => self.check_stability()?,
            }
        }
        Ok(())
    }

    /// Runs the stability monitor and the domain check now.
    pub fn check_stability(&self) -> Result<(), RunError> {
        let checks = self.grain_checks();
        let grains = GrainMotion::of(&self.particles);
        let found = map_ranges(self.particles.len(), |range| {
            checks.first_problems(grains.range(range.clone()), range.start)
        });
        self.verdict(found.into_iter().fold(GrainCheck::default(), GrainCheck::then))
    }

    /// The checks of each grain now.
    fn grain_checks(&self) -> GrainChecks {
        GrainChecks {
            monitor: self.monitor,
            domain: self.domain,
            dt: self.dt,
            stable_dt: 0.2 * self.critical_dt,
        }
    }

    /// The error, if any, given what the checks of each grain `found` and
    /// the contact overlaps of the last force pass: first an unstable
    /// grain, then too deep an overlap, then a grain outside the domain.
    fn verdict(&self, found: GrainCheck) -> Result<(), RunError> {
        let checks = self.grain_checks();
        let tag = |i: usize| self.particles.tag().get(i).map_or(0, |t| t.0);
        if let Some(problem) = found.unstable {
            return Err(RunError::Unstable(problem.error(
                self.step,
                tag(problem.grain),
                checks.dt,
            )));
        }
        if self.stats.worst_overlap > 0.5 {
            let i = self.stats.worst_grain as usize;
            return Err(RunError::Unstable(InstabilityError {
                step: self.step,
                grain: tag(i),
                quantity: "contact overlap / effective radius",
                value: self.stats.worst_overlap,
                dt: checks.dt,
                suggested_dt: checks.stable_dt.min(0.5 * checks.dt),
            }));
        }
        if let Some(i) = found.outside {
            return Err(RunError::LeftDomain {
                step: self.step,
                grain: tag(i),
                position: self.particles.position[i],
            });
        }
        Ok(())
    }
}

/// What the force pass does with each partition's grains once their
/// forces are complete (nothing, `None`, where the step is ended after
/// the pass).
#[derive(Debug, Clone, Copy, PartialEq)]
enum StepEnd {
    /// The closing kick of the step of `dt` (s); with `check`, then the
    /// checks of each grain ([`GrainChecks`]).
    Close { dt: f64, check: bool },
    /// The closing kick of the step of `dt` (s) and the first half of the
    /// next, of the same length, then the largest squared displacement.
    CloseAndOpen { dt: f64 },
}

/// What ending the step found for one partition's grains.
#[derive(Debug, Clone, Copy, Default)]
struct PartitionEnd {
    /// Largest squared distance of a grain from where it was at the last
    /// rebuild, m² ([`StepEnd::CloseAndOpen`]).
    squared_displacement: f64,
    /// The checks of the grains ([`StepEnd::Close`] with `check`).
    checked: Option<GrainCheck>,
}

/// What is checked of each grain at the end of a monitored step: the
/// stability monitor, and that a grain that is not fixed is in the domain.
#[derive(Debug, Clone, Copy)]
struct GrainChecks {
    monitor: StabilityMonitor,
    domain: Option<Domain>,
    /// The time step, s.
    dt: f64,
    /// The time step to suggest, s.
    stable_dt: f64,
}

impl GrainChecks {
    /// The first problems of `grains`, the grains from store index `first` on.
    fn first_problems(&self, grains: GrainMotion<'_>, first: usize) -> GrainCheck {
        let unstable = self.monitor.first_problem(grains, self.dt, self.stable_dt);
        let outside = self.domain.and_then(|d| {
            let inside = |(x, motion): (&DVec3, &MotionKind)| *motion == MotionKind::Fixed || d.contains(*x);
            grains.position.iter().zip(grains.motion).position(|g| !inside(g))
        });
        GrainCheck {
            unstable: unstable.map(|p| p.offset(first)),
            outside: outside.map(|i| i + first),
        }
    }
}

/// The first problems found among grains, by store index.
#[derive(Debug, Clone, Copy, Default)]
struct GrainCheck {
    /// The first grain the stability monitor rejects.
    unstable: Option<GrainProblem>,
    /// The first grain outside the domain.
    outside: Option<usize>,
}

impl GrainCheck {
    /// The first problems of these grains and then `later` ones.
    fn then(self, later: GrainCheck) -> GrainCheck {
        GrainCheck {
            unstable: self.unstable.or(later.unstable),
            outside: self.outside.or(later.outside),
        }
    }
}

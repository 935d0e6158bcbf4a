//! The step: its halves, the force passes, the bond lifecycle and the
//! runs of many steps.

use super::checks::GrainCheck;
use super::*;

impl Simulation {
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
        let mut ctx = self.step_context();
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
        let look = self.slow_laws_due();
        if let Some(b) = &mut self.bonds {
            self.bond_stats = b.compute(&ctx, &mut self.particles.kinematics_mut(), look);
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

    /// Whether this step looks at the slow laws (creep, sintering, bond
    /// formation): every [`BondModel::slow_interval`]-th step.
    ///
    /// [`BondModel::slow_interval`]: snow_bond::BondModel::slow_interval
    fn slow_laws_due(&self) -> bool {
        self.bonds
            .as_ref()
            .is_some_and(|b| self.step % b.model().slow_interval() == 0)
    }

    /// Removes broken bonds and, when the slow laws are due, forms new
    /// ones.
    fn bond_lifecycle(&mut self) {
        let due = self.slow_laws_due();
        let ctx = self.step_context();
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
        if let Some(rule) = b.model().formation().filter(|_| due) {
            let min = rule.min_duration();
            self.engine
                .sustained_contacts(&self.particles, min, &mut self.sustained);
            if !self.sustained.is_empty() {
                let formed = b.form(&self.particles, &self.sustained, &ctx);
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
    pub(super) fn include_bonds_in_critical_step(&mut self) {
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
        observe: &mut (dyn FnMut(&Simulation) -> Result<(), ObserverError> + Send),
    ) -> Result<(), RunError> {
        let every = every.max(1);
        self.run_in_pool(|s| {
            for k in 1..=steps {
                let observed = k % every == 0 || k == steps;
                s.step_inner(!observed)?;
                if observed {
                    s.check_stability()?;
                    observe(s).map_err(|source| RunError::Observer { step: s.step, source })?;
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
        self.check_step_length(dt)?;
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
        let checked = self.forces_and_step_end(dt, defer, monitored);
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

    /// Refuses a step of `dt` (s) above the critical step (which only a
    /// bond added during the run can lower), closing a pending kick first.
    fn check_step_length(&mut self, dt: f64) -> Result<(), RunError> {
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
        Ok(())
    }

    /// The forces of the step and its end: within the force pass where
    /// the contact pass completes the forces and the scheme has a per-grain
    /// step, else after the bond lifecycle and damping. With `defer` the
    /// closing kick waits for the next step. Returns the grain checks made
    /// within the pass when the step is `monitored` there.
    fn forces_and_step_end(&mut self, dt: f64, defer: bool, monitored: bool) -> Option<GrainCheck> {
        let contacts_only = self.bonds.is_none() && self.loads.is_empty() && self.damping.is_none();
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
                return Some(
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
        None
    }
}

/// What the force pass does with each partition's grains once their
/// forces are complete (nothing, `None`, where the step is ended after
/// the pass).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum StepEnd {
    /// The closing kick of the step of `dt` (s); with `check`, then the
    /// checks of each grain ([`GrainChecks`]).
    Close { dt: f64, check: bool },
    /// The closing kick of the step of `dt` (s) and the first half of the
    /// next, of the same length, then the largest squared displacement.
    CloseAndOpen { dt: f64 },
}

/// What ending the step found for one partition's grains.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct PartitionEnd {
    /// Largest squared distance of a grain from where it was at the last
    /// rebuild, m² ([`StepEnd::CloseAndOpen`]).
    squared_displacement: f64,
    /// The checks of the grains ([`StepEnd::Close`] with `check`).
    checked: Option<GrainCheck>,
}

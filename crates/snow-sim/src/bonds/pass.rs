//! The bond force pass: groups of chunks in parallel, then the loads
//! and outcomes merged in store order.

use super::*;

/// The clocks of the slow laws.
///
/// Creep and sintering are slow against the step: they are applied only
/// once their effect has grown to [`SLOW_STEP`] (backward-Euler creep and
/// exact sintering are stable and accurate for such steps), which keeps
/// their cost off the steps in which they would change nothing. Creep
/// keeps a clock per bond (the store's pending creep time), because its
/// rate varies as σ^(n−1) from bond to bond; sintering one clock for the
/// thinnest neck. Both are looked at only in the passes the simulation
/// says (every [`BondModel::slow_interval`]-th step), and then act over the
/// scaled time since they were last looked at.
#[derive(Debug, Clone, Copy, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(super) struct SlowClocks {
    /// Scaled time since creep was last looked at, s.
    creep: f64,
    /// Scaled time since sintering was last applied, s.
    sintering: f64,
    /// Thinnest neck and its grain radius at the last sintering, m.
    thinnest: Option<(f64, f64)>,
}

impl SlowClocks {
    /// The slow laws of this pass: none unless it is a `look`; at a look,
    /// creep with the law's moduli over the time since the last look (each
    /// bond keeps its own clock), and sintering when the thinnest neck
    /// would grow by a relative [`SLOW_STEP`] over the scaled time since
    /// it was last applied (which then starts anew).
    fn laws<'a>(&mut self, model: &'a BondModel, ctx: &StepContext, look: bool) -> SlowLaws<'a> {
        let law = model.law();
        let slow = self;
        slow.creep += ctx.rate_dt();
        slow.sintering += ctx.rate_dt();
        if !look {
            return SlowLaws::default();
        }
        let elapsed = std::mem::take(&mut slow.creep);
        let creep = model.creep().and_then(|(c, scheme)| {
            law.moduli().map(|moduli| CreepPass {
                law: c,
                scheme,
                moduli,
                elapsed,
            })
        });
        let sintering = model.sintering().filter(|law| match slow.thinnest {
            None => true,
            Some((x, r)) => {
                let neck = Neck::new(x, r, 0.5 * r, 0.0);
                law.grow(&neck, ctx, slow.sintering) >= x * (1.0 + SLOW_STEP)
            }
        });
        let sinter_dt = slow.sintering;
        if sintering.is_some() {
            slow.sintering = 0.0;
            slow.thinnest = None;
        }
        SlowLaws {
            creep,
            sintering: sintering.map(|law| (law, sinter_dt)),
        }
    }
}

/// Bonds per group of chunks: the unit of parallel work of the bond pass.
const GROUP: usize = 16 * BATCH;

/// Fewest bonds for which the bond pass runs in parallel: with fewer, what
/// it takes to wake a second thread and keep the loads for the serial
/// addition costs more than the second thread saves (the compression
/// sample of the README, measured on one and two threads).
const PARALLEL_BONDS: usize = 8 * GROUP;

/// The grain state the bond pass reads.
#[derive(Clone, Copy)]
struct Grains<'a> {
    position: &'a [DVec3],
    orientation: &'a [DQuat],
    velocity: &'a [DVec3],
    angular_velocity: &'a [DVec3],
    radius: &'a [f64],
}

/// What an intact bond transmits to its grains in this pass.
#[derive(Debug, Clone, Copy)]
struct Transmitted {
    ends: [u32; 2],
    /// On grain j (grain i receives its opposite), N.
    force: DVec3,
    torque_i: DVec3,
    torque_j: DVec3,
}

impl Transmitted {
    /// Adds the loads to the grains' forces and torques.
    #[inline(always)]
    fn apply(&self, force: &mut [DVec3], torque: &mut [DVec3]) {
        let (i, j) = (self.ends[0] as usize, self.ends[1] as usize);
        force[i] -= self.force;
        force[j] += self.force;
        torque[i] += self.torque_i;
        torque[j] += self.torque_j;
    }
}

/// What a group of chunks found, for the serial merge; with its scratch.
#[derive(Debug, Default)]
pub(super) struct GroupOut {
    /// What the intact bonds transmit, when the grains receive it later.
    transmitted: Vec<Transmitted>,
    outcome: ChunkOutcome,
    scratch: ChunkScratch,
}

/// The laws and state shared by the groups of one bond pass.
struct GroupPass<'a> {
    model: &'a BondModel,
    ctx: &'a StepContext,
    slow: SlowLaws<'a>,
    grains: Grains<'a>,
}

impl GroupPass<'_> {
    /// Forces, creep, stresses, ruptures and growth of one group's bonds,
    /// chunk by chunk, in store order ([`BondModel::compute_chunk`]);
    /// `transmit` receives what each intact bond transmits, in store order.
    #[inline(always)]
    fn run(
        &self,
        mut group: BondChunk<'_>,
        out: &mut GroupOut,
        mut transmit: impl FnMut(&mut Vec<Transmitted>, Transmitted),
    ) {
        let law = self.model.law();
        let w = law.history_len();
        let velocities = law.uses_velocities();
        let k = &self.grains;
        let GroupOut {
            transmitted,
            outcome,
            scratch,
        } = out;
        transmitted.clear();
        outcome.clear();
        while !group.is_empty() {
            let chunk = group.split_front(BATCH, w);
            k.gather(chunk.ends, velocities, &mut scratch.kinematics);
            self.model.compute_chunk(
                chunk,
                k.radius,
                &self.slow,
                self.ctx,
                scratch,
                outcome,
                #[inline(always)]
                |[i, j], loads: &ForceBatch, b| {
                    let lanes = |v: &[[f64; BATCH]; 3]| DVec3::new(v[0][b], v[1][b], v[2][b]);
                    let t = Transmitted {
                        ends: [i, j],
                        force: lanes(&loads.force),
                        torque_i: lanes(&loads.torque_i),
                        torque_j: lanes(&loads.torque_j),
                    };
                    transmit(transmitted, t);
                },
            );
        }
    }
}

impl Grains<'_> {
    /// Gathers the kinematics of the bonds `ends` into `kinematics`.
    #[inline(always)]
    fn gather(&self, ends: &[[u32; 2]], velocities: bool, kinematics: &mut snow_bond::batch::KinematicsBatch) {
        kinematics.set_len(ends.len());
        for (b, &[i, j]) in ends.iter().enumerate() {
            for (g, set_i) in [(i as usize, true), (j as usize, false)] {
                let end = BondEnd::new(
                    self.position[g],
                    self.orientation[g],
                    self.velocity[g],
                    self.angular_velocity[g],
                );
                if set_i {
                    kinematics.set_i(b, &end, velocities);
                } else {
                    kinematics.set_j(b, &end, velocities);
                }
            }
        }
    }
}

impl BondEngine {
    /// Adds every bond's force and moments to the grains, and marks the
    /// bonds that break; the slow laws are looked at if `look`.
    pub(crate) fn compute(&mut self, ctx: &StepContext, k: &mut KinematicsMut<'_>, look: bool) -> BondStats {
        self.broken.clear();
        let slow = self.slow.laws(&self.model, ctx, look);
        let pass = GroupPass {
            model: &self.model,
            ctx,
            slow,
            grains: Grains {
                position: &*k.position,
                orientation: &*k.orientation,
                velocity: &*k.velocity,
                angular_velocity: &*k.angular_velocity,
                radius: k.radius,
            },
        };
        let (force, torque) = (&mut *k.force, &mut *k.torque);
        let w = self.store.width();
        let columns = self.store.columns_mut();
        let n = columns.bonds.len();
        // phase 1: groups of chunks, each on its own (in parallel)
        let groups = n.div_ceil(GROUP);
        self.groups
            .resize_with(groups.max(self.groups.len()), GroupOut::default);
        let mut tasks = Vec::with_capacity(groups);
        let mut rest = BondChunk::of(0, columns);
        for out in self.groups[..groups].iter_mut() {
            tasks.push((rest.split_front(GROUP, w), out));
        }
        if rayon::current_num_threads() > 1 && n >= PARALLEL_BONDS {
            use rayon::prelude::*;
            let keep = |kept: &mut Vec<Transmitted>, t| kept.push(t);
            tasks
                .into_par_iter()
                .for_each(|(group, out)| pass.run(group, out, keep));
            // phase 2: the loads added to the grains in store order
            for out in &self.groups[..groups] {
                for t in &out.transmitted {
                    t.apply(force, torque);
                }
            }
        } else {
            // one thread: the loads go to the grains as they come, in the
            // same order
            for (group, out) in tasks {
                pass.run(group, out, |_, t| t.apply(force, torque));
            }
        }
        self.merge_groups(groups, n)
    }

    /// Merges the outcomes of the first `groups` groups in store order:
    /// the statistics of the `bonds` bonds, the broken bonds, and the rest
    /// states moved after the pass (a broken bond's is dropped anyway;
    /// necks grown by sintering are deposited without stress).
    fn merge_groups(&mut self, groups: usize, bonds: usize) -> BondStats {
        let mut stats = BondStats {
            bonds,
            ..BondStats::default()
        };
        let rest = self.store.bonds_mut();
        for GroupOut { outcome: out, .. } in &mut self.groups[..groups] {
            stats.stored_energy += out.energy;
            stats.max_tensile_stress = stats.max_tensile_stress.max(out.max_stress.0);
            stats.max_shear_stress = stats.max_shear_stress.max(out.max_stress.1);
            self.broken.append(&mut out.broken);
            for &(b, relaxed) in &out.crept {
                rest[b] = relaxed;
            }
            for &(b, thicker) in &out.grown {
                rest[b] = thicker;
            }
            stats.crept += out.crept.len();
            stats.grew += out.grown.len();
            if let Some(neck) = out.thinnest {
                keep_thinnest(&mut self.slow.thinnest, neck);
            }
        }
        stats.broke = self.broken.len();
        stats
    }
}

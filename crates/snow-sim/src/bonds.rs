//! Bond bookkeeping and the bond force pass.
//!
//! Bonds live in a [`BondStore`], independent of the neighbour lists: a
//! bond is never dropped by a rebuild, however far its grains move, and
//! [`BondEngine::remap`] refreshes its grain indices after the grains are
//! reordered (and puts the bonds in the order of their grains). Bonded pairs
//! are no contact candidates; a broken bond's pair becomes one again.
//!
//! The force pass runs over chunks of [`BATCH`] bonds with one virtual call
//! of the bond law per chunk, in two phases:
//!
//! 1. groups of chunks ([`GROUP`] bonds), in parallel: kinematics, law,
//!    creep, stresses, rupture check and neck growth of each bond, whose
//!    results (what it transmits, its new rest state) stay with the group;
//! 2. in store order, on one thread: the loads added to the grains, the
//!    rest states moved, the events and statistics merged.
//!
//! On one thread the loads are added as phase 1 yields them, which saves
//! keeping them. Every sum runs in store order either way, so the result is
//! bitwise the same for any thread count. A bond whose stresses reach the
//! rupture criterion transmits nothing in that step and is removed by the
//! lifecycle pass that follows, with its event logged.

use glam::{DQuat, DVec3};
use snow_bond::batch::{measure, DeformationBatch, ForceBatch, KinematicsBatch, BATCH};
use snow_bond::creep::{relax_bond, CreepLaw, CreepScheme};
use snow_bond::{
    Bond, BondEnd, BondKinematics, BondModel, BondOrigin, BondStiffness, BondStore, BondStress, ContactState, Neck,
    RuptureEvent, RuptureMode, SinteringLaw,
};
use snow_core::error::check_finite;
use snow_core::{KinematicsMut, PairKey, ParamError, ParticleTag, Particles, StepContext};

/// What the last bond pass found.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BondStats {
    /// Intact bonds before the pass.
    pub bonds: usize,
    /// Elastic energy stored in the bonds, J.
    pub stored_energy: f64,
    /// Bonds that broke in this pass.
    pub broke: usize,
    /// Largest peak tensile stress σ_max of an intact bond, Pa.
    pub max_tensile_stress: f64,
    /// Largest peak shear stress τ_max of an intact bond, Pa.
    pub max_shear_stress: f64,
    /// Bonds whose neck grew in this pass (sintering).
    pub grew: usize,
    /// Bonds that crept in this pass.
    pub crept: usize,
}

/// The arrays a chunk of bonds is computed in (boxed: they are a few kB).
#[derive(Debug, Default)]
struct BondScratch {
    kinematics: Box<KinematicsBatch>,
    out: Box<ForceBatch>,
    broken: Vec<(usize, RuptureMode)>,
    deformation: Box<DeformationBatch>,
    /// Bonds of a chunk whose creep is due.
    due: Vec<usize>,
}

/// The bonds of a simulation with their laws.
#[derive(Debug)]
pub(crate) struct BondEngine {
    model: BondModel,
    store: BondStore,
    broken: Vec<(usize, RuptureEvent)>,
    /// Results and scratch of each group of the force pass.
    groups: Vec<GroupOut>,
    formed: usize,
    slow: SlowClocks,
}

/// Scaled time accumulated since sintering was last applied.
///
/// Creep and sintering are slow against the step: they are applied only
/// once their effect has grown to [`SLOW_STEP`] (backward-Euler creep and
/// exact sintering are stable and accurate for such steps), which keeps
/// their cost off the steps in which they would change nothing. Creep
/// keeps a clock per bond (the store's pending creep time), because its
/// rate varies as σ^(n−1) from bond to bond; sintering one clock for the
/// thinnest neck.
#[derive(Debug, Clone, Copy, Default)]
struct SlowClocks {
    sintering: f64,
    /// Thinnest neck and its grain radius at the last sintering, m.
    thinnest: Option<(f64, f64)>,
}

/// Largest relative change a slow process makes in one application.
const SLOW_STEP: f64 = 1e-3;

/// Bonds per group of chunks: the unit of parallel work of the bond pass.
const GROUP: usize = 16 * BATCH;

/// Fewest bonds for which the bond pass runs in parallel: with fewer, what
/// it takes to wake a second thread and keep the loads for the serial
/// addition costs more than the second thread saves (4,000 bonds of a
/// 2,000-grain sample: 92 s on two threads against 86 s on one).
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

/// One group's share of the bond store (bonds `first..first + len`).
struct GroupColumns<'a> {
    first: usize,
    keys: &'a [PairKey],
    ends: &'a [[u32; 2]],
    bonds: &'a [Bond],
    history: &'a mut [f64],
    stress: &'a mut [BondStress],
    pending_creep: &'a mut [f64],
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
struct GroupOut {
    /// What the intact bonds transmit, when the grains receive it later.
    transmitted: Vec<Transmitted>,
    /// Elastic energy of the group's intact bonds, J.
    energy: f64,
    /// Largest peak tensile and shear stress of an intact bond, Pa.
    max_stress: (f64, f64),
    broken: Vec<(usize, RuptureEvent)>,
    crept: Vec<(usize, Bond)>,
    grown: Vec<(usize, Bond)>,
    /// Thinnest neck after sintering and its grain radius, m.
    thinnest: Option<(f64, f64)>,
    scratch: BondScratch,
}

/// Keeps in `thinnest` the thinner of it and `neck` (radius and grain
/// radius, m); of equal ones, the first.
fn keep_thinnest(thinnest: &mut Option<(f64, f64)>, neck: (f64, f64)) {
    match thinnest {
        None => *thinnest = Some(neck),
        Some(t) if neck.0 < t.0 => *t = neck,
        Some(_) => {}
    }
}

/// The laws and state shared by the groups of one bond pass.
struct GroupPass<'a> {
    model: &'a BondModel,
    ctx: &'a StepContext,
    creep: Option<(&'a dyn CreepLaw, CreepScheme, (f64, f64))>,
    /// The sintering law and the scaled time it is applied over, s.
    sintering: Option<(&'a dyn SinteringLaw, f64)>,
    grains: Grains<'a>,
}

impl GroupPass<'_> {
    /// Forces, creep, stresses, ruptures and growth of one group's bonds,
    /// chunk by chunk, in store order; `transmit` receives what each
    /// intact bond transmits, in store order.
    fn run(
        &self,
        group: GroupColumns<'_>,
        out: &mut GroupOut,
        mut transmit: impl FnMut(&mut Vec<Transmitted>, Transmitted),
    ) {
        let law = self.model.law();
        let rupture = self.model.rupture();
        let ctx = self.ctx;
        let (temperature, rate_dt) = (ctx.environment.temperature_k(), ctx.rate_dt());
        let w = law.history_len();
        let velocities = law.uses_velocities();
        let k = &self.grains;
        let GroupOut {
            transmitted,
            energy,
            max_stress,
            broken: ruptured,
            crept,
            grown,
            thinnest,
            scratch,
        } = out;
        transmitted.clear();
        (*energy, *max_stress) = (0.0, (0.0, 0.0));
        ruptured.clear();
        crept.clear();
        grown.clear();
        *thinnest = None;
        let BondScratch {
            kinematics,
            out: loads,
            broken,
            deformation,
            due,
        } = scratch;
        let mut history_rest: &mut [f64] = group.history;
        for (c, (bonds, ends)) in group.bonds.chunks(BATCH).zip(group.ends.chunks(BATCH)).enumerate() {
            let n = bonds.len();
            let (history, rest) = std::mem::take(&mut history_rest).split_at_mut(n * w);
            history_rest = rest;
            kinematics.set_len(n);
            for (b, &[i, j]) in ends.iter().enumerate() {
                for (g, set_i) in [(i as usize, true), (j as usize, false)] {
                    let end = BondEnd {
                        position: k.position[g],
                        orientation: k.orientation[g],
                        velocity: k.velocity[g],
                        angular_velocity: k.angular_velocity[g],
                    };
                    if set_i {
                        kinematics.set_i(b, &end, velocities);
                    } else {
                        kinematics.set_j(b, &end, velocities);
                    }
                }
            }
            law.force_batch(bonds, kinematics, history, ctx, loads);
            // index in the group and in the store
            let base = c * BATCH;
            let global = group.first + base;
            if let Some((creep_law, scheme, (youngs, shear))) = self.creep {
                // a bond creeps once its relaxation has grown to SLOW_STEP:
                // E b t σ_eq^(n−1) with t its pending (scaled) time
                let rate = creep_law.uniaxial_coefficient(temperature);
                let exponent = creep_law.exponent();
                let stiffest = youngs.max(3.0 * shear);
                let pending = &mut group.pending_creep[base..base + n];
                due.clear();
                for (b, (t, bond)) in pending.iter_mut().zip(bonds).enumerate() {
                    *t += rate_dt;
                    let (normal, shear_stress) = loads.load(b).creep_stress(bond.radius());
                    let squared = normal * normal + 3.0 * shear_stress * shear_stress;
                    let power = if exponent == 3.0 {
                        squared
                    } else {
                        squared.powf(0.5 * (exponent - 1.0))
                    };
                    if stiffest * rate * *t * power >= SLOW_STEP {
                        due.push(b);
                    }
                }
                if !due.is_empty() {
                    // backward Euler: the loads of this step are the relaxed ones
                    measure(bonds, kinematics, deformation);
                }
                for &b in due.iter() {
                    let bond = &bonds[b];
                    let (normal, shear_stress) = loads.load(b).creep_stress(bond.radius());
                    let f = relax_bond(scheme, normal, shear_stress, youngs, shear, rate, exponent, pending[b]);
                    pending[b] = 0.0;
                    if f.normal < 1.0 || f.twist < 1.0 {
                        scale_loads(loads, b, &deformation.get(b).axis, f.normal, f.twist);
                        let mut relaxed = *bond;
                        relaxed.relax(&kinematics.get(b), &deformation.get(b), f.normal, f.twist);
                        crept.push((global + b, relaxed));
                    }
                }
            }
            let stress = &mut group.stress[base..base + n];
            for (b, (s, bond)) in stress.iter_mut().zip(bonds).enumerate() {
                *s = bond.stress(&loads.load(b));
            }
            broken.clear();
            rupture.check_batch(bonds, loads, stress, broken);
            let mut next_broken = broken.iter().peekable();
            for (b, &[i, j]) in ends.iter().enumerate() {
                if let Some(&(_, mode)) = next_broken.next_if(|(k, _)| *k == b) {
                    let key = group.keys[base + b];
                    ruptured.push((
                        global + b,
                        RuptureEvent {
                            time: ctx.time,
                            key,
                            grains: [ParticleTag(key.first()), ParticleTag(key.second())],
                            mode,
                            stress: stress[b],
                            load: loads.load(b),
                        },
                    ));
                    continue;
                }
                let lanes = |v: &[[f64; BATCH]; 3]| DVec3::new(v[0][b], v[1][b], v[2][b]);
                let t = Transmitted {
                    ends: [i, j],
                    force: lanes(&loads.force),
                    torque_i: lanes(&loads.torque_i),
                    torque_j: lanes(&loads.torque_j),
                };
                transmit(transmitted, t);
                *energy += loads.energy[b];
                max_stress.0 = max_stress.0.max(stress[b].tensile);
                max_stress.1 = max_stress.1.max(stress[b].shear);
                if let Some((sinter, sinter_dt)) = self.sintering {
                    let (ri, rj) = (k.radius[i as usize], k.radius[j as usize]);
                    let bond = &bonds[b];
                    let neck = Neck {
                        radius: bond.radius(),
                        grain_radius: ri.min(rj),
                        effective_radius: ri * rj / (ri + rj),
                        compression: (-loads.axial[b]).max(0.0),
                    };
                    let r = sinter.grow(&neck, temperature, sinter_dt);
                    if r > neck.radius {
                        // grow the crept rest state if the bond crept in this pass
                        let now = match crept.last() {
                            Some(&(k, relaxed)) if k == global + b => relaxed,
                            _ => *bond,
                        };
                        if let Ok(thicker) = law.grown(&now, &kinematics.get(b), r) {
                            grown.push((global + b, thicker));
                        }
                    }
                    keep_thinnest(thinnest, (r, neck.grain_radius));
                }
            }
        }
    }
}

/// Effective mass and moment of inertia of grains `a` and `b`.
fn pair_inertia(p: &Particles, a: usize, b: usize) -> (f64, f64) {
    let (ma, mb) = (p.mass()[a], p.mass()[b]);
    let (ia, ib) = (p.inertia()[a], p.inertia()[b]);
    (ma * mb / (ma + mb), ia * ib / (ia + ib))
}

/// The kinematics of grains `a` (lower tag) and `b`.
fn pair_kinematics(p: &Particles, a: usize, b: usize) -> BondKinematics {
    let end = |i: usize| BondEnd {
        position: p.position[i],
        orientation: p.orientation[i],
        velocity: p.velocity[i],
        angular_velocity: p.angular_velocity[i],
    };
    BondKinematics { i: end(a), j: end(b) }
}

impl BondEngine {
    pub(crate) fn new(model: BondModel) -> Self {
        let width = model.law().history_len();
        Self {
            model,
            store: BondStore::new(width),
            broken: Vec::new(),
            groups: Vec::new(),
            formed: 0,
            slow: SlowClocks::default(),
        }
    }

    pub(crate) fn model(&self) -> &BondModel {
        &self.model
    }

    pub(crate) fn store(&self) -> &BondStore {
        &self.store
    }

    /// Bonds formed during the run so far.
    pub(crate) fn formed(&self) -> usize {
        self.formed
    }

    /// A bond between the grains with tags `a` and `b`, at rest in their
    /// current state, with neck radius `radius` (m). Returns false if the
    /// pair is already bonded.
    pub(crate) fn bond(
        &mut self,
        p: &Particles,
        a: ParticleTag,
        b: ParticleTag,
        radius: f64,
        time: f64,
    ) -> Result<bool, ParamError> {
        let (key, ends, bond, origin) = self.make(p, a, b, radius, time)?;
        Ok(self.store.insert(key, ends, bond, origin))
    }

    /// Many bonds at once (see [`BondEngine::bond`]); returns how many
    /// were added.
    pub(crate) fn bond_all(
        &mut self,
        p: &Particles,
        pairs: &[(ParticleTag, ParticleTag, f64)],
        time: f64,
    ) -> Result<usize, ParamError> {
        let mut new = Vec::with_capacity(pairs.len());
        for &(a, b, r) in pairs {
            new.push(self.make(p, a, b, r, time)?);
        }
        Ok(self.store.extend(new))
    }

    fn make(
        &self,
        p: &Particles,
        a: ParticleTag,
        b: ParticleTag,
        radius: f64,
        time: f64,
    ) -> Result<(PairKey, [u32; 2], Bond, BondOrigin), ParamError> {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        if a == b {
            return Err(ParamError::Inconsistent(format!("grain {} cannot bond to itself", a.0)));
        }
        let index = |t: ParticleTag| {
            p.index_of(t).ok_or_else(|| ParamError::BadIndex {
                field: "grain tag of a bond",
                value: t.0 as usize,
                valid: format!("0..{}", p.len()),
            })
        };
        let (ia, ib) = (index(a)?, index(b)?);
        let (m, i) = pair_inertia(p, ia, ib);
        let kinematics = pair_kinematics(p, ia, ib);
        let bond = Bond::at_rest(&kinematics, radius, m, i)?;
        check_finite("bond birth time", time)?;
        let origin = BondOrigin::of(&kinematics, time);
        Ok((PairKey::of_tags(a, b), [ia as u32, ib as u32], bond, origin))
    }

    /// Refreshes grain indices after the grains were reordered.
    pub(crate) fn remap(&mut self, p: &Particles) {
        self.store.remap(|t| p.index_of(t));
    }

    /// Largest stiffness any bond presents, for the critical time step:
    /// the binding √(m/k) and √(I/k_r) over all bonds.
    pub(crate) fn critical_time_step(&self, p: &Particles) -> (f64, f64) {
        let law = self.model.law();
        let (mut trans, mut rot) = (f64::INFINITY, f64::INFINITY);
        for (b, &[i, j]) in self.store.bonds().iter().zip(self.store.ends()) {
            let BondStiffness {
                translational,
                rotational,
            } = law.stiffness(b);
            let (i, j) = (i as usize, j as usize);
            let m = p.mass()[i].min(p.mass()[j]);
            let inertia = p.inertia()[i].min(p.inertia()[j]);
            if translational > 0.0 {
                trans = trans.min((m / translational).sqrt());
            }
            if rotational > 0.0 {
                rot = rot.min((inertia / rotational).sqrt());
            }
        }
        (trans, rot)
    }

    /// Adds every bond's force and moments to the grains, and marks the
    /// bonds that break.
    pub(crate) fn compute(&mut self, ctx: &StepContext, k: &mut KinematicsMut<'_>) -> BondStats {
        let law = self.model.law();
        let w = self.store.width();
        let columns = self.store.columns_mut();
        let mut stats = BondStats {
            bonds: columns.bonds.len(),
            ..BondStats::default()
        };
        self.broken.clear();
        // creep needs the law's moduli; each bond keeps its own clock
        let temperature = ctx.environment.temperature_k();
        let slow = &mut self.slow;
        let creep = self
            .model
            .creep()
            .and_then(|(c, scheme)| law.moduli().map(|m| (c, scheme, m)));
        // sintering, when the thinnest neck would grow by a relative SLOW_STEP
        slow.sintering += ctx.rate_dt();
        let sintering = self.model.sintering().filter(|law| match slow.thinnest {
            None => true,
            Some((x, r)) => {
                let neck = Neck {
                    radius: x,
                    grain_radius: r,
                    effective_radius: 0.5 * r,
                    compression: 0.0,
                };
                law.grow(&neck, temperature, slow.sintering) >= x * (1.0 + SLOW_STEP)
            }
        });
        let sinter_dt = slow.sintering;
        if sintering.is_some() {
            slow.sintering = 0.0;
            slow.thinnest = None;
        }
        let pass = GroupPass {
            model: &self.model,
            ctx,
            creep,
            sintering: sintering.map(|law| (law, sinter_dt)),
            grains: Grains {
                position: &*k.position,
                orientation: &*k.orientation,
                velocity: &*k.velocity,
                angular_velocity: &*k.angular_velocity,
                radius: k.radius,
            },
        };
        let (force, torque) = (&mut *k.force, &mut *k.torque);

        // phase 1: groups of chunks, each on its own (in parallel)
        let n = columns.bonds.len();
        let groups = n.div_ceil(GROUP);
        self.groups
            .resize_with(groups.max(self.groups.len()), GroupOut::default);
        let mut tasks = Vec::with_capacity(groups);
        let (mut history, mut stress, mut pending) = (columns.history, columns.stress, columns.pending_creep);
        for (g, out) in self.groups[..groups].iter_mut().enumerate() {
            let r = g * GROUP..((g + 1) * GROUP).min(n);
            let (h, h_rest) = std::mem::take(&mut history).split_at_mut(r.len() * w);
            let (s, s_rest) = std::mem::take(&mut stress).split_at_mut(r.len());
            let (c, c_rest) = std::mem::take(&mut pending).split_at_mut(r.len());
            (history, stress, pending) = (h_rest, s_rest, c_rest);
            let group = GroupColumns {
                first: r.start,
                keys: &columns.keys[r.clone()],
                ends: &columns.ends[r.clone()],
                bonds: &columns.bonds[r],
                history: h,
                stress: s,
                pending_creep: c,
            };
            tasks.push((group, out));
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

        // the groups' results merged in store order
        let (mut crept, mut grown) = (0, 0);
        let bonds = self.store.bonds_mut();
        for out in &mut self.groups[..groups] {
            stats.stored_energy += out.energy;
            stats.max_tensile_stress = stats.max_tensile_stress.max(out.max_stress.0);
            stats.max_shear_stress = stats.max_shear_stress.max(out.max_stress.1);
            self.broken.append(&mut out.broken);
            // the rest states move after the pass (a broken bond's is
            // dropped anyway); necks grown by sintering are deposited
            // without stress
            for &(b, relaxed) in &out.crept {
                bonds[b] = relaxed;
            }
            for &(b, thicker) in &out.grown {
                bonds[b] = thicker;
            }
            (crept, grown) = (crept + out.crept.len(), grown + out.grown.len());
            if let Some(neck) = out.thinnest {
                keep_thinnest(&mut slow.thinnest, neck);
            }
        }
        stats.crept = crept;
        stats.grew = grown;
        stats.broke = self.broken.len();
        stats
    }

    /// Calls `visit(i, j, load)` for every bond, with the load its law
    /// gives in the current state (on copies of the history).
    pub(crate) fn visit_forces(
        &self,
        ctx: &StepContext,
        p: &Particles,
        visit: &mut dyn FnMut(usize, usize, &snow_bond::BondForce),
    ) {
        let law = self.model.law();
        let mut history = vec![0.0; self.store.width()];
        for (b, (bond, &[i, j])) in self.store.bonds().iter().zip(self.store.ends()).enumerate() {
            history.copy_from_slice(self.store.history_of(b));
            let (i, j) = (i as usize, j as usize);
            visit(i, j, &law.force(bond, &pair_kinematics(p, i, j), &mut history, ctx));
        }
    }

    /// Grows every bond's neck by the sintering law over `duration` (s of
    /// scaled time) at `temperature_k` (K), without load (ageing a sample
    /// at rest). Returns how many necks grew.
    pub(crate) fn age(&mut self, p: &Particles, temperature_k: f64, duration: f64) -> usize {
        let Some(law) = self.model.sintering() else {
            return 0;
        };
        let radius = p.radius();
        let (ends, bonds) = (self.store.ends().to_vec(), self.store.bonds_mut());
        let mut grew = 0;
        for (bond, &[i, j]) in bonds.iter_mut().zip(&ends) {
            let (ri, rj) = (radius[i as usize], radius[j as usize]);
            let neck = Neck {
                radius: bond.radius(),
                grain_radius: ri.min(rj),
                effective_radius: ri * rj / (ri + rj),
                compression: 0.0,
            };
            let r = law.grow(&neck, temperature_k, duration);
            if r > neck.radius && bond.set_radius(r).is_ok() {
                grew += 1;
            }
        }
        grew
    }

    /// Removes the bonds that broke in the last pass and returns their keys
    /// with the dense indices of their grains (lower tag first).
    pub(crate) fn remove_broken(&mut self) -> Vec<(PairKey, [u32; 2])> {
        if self.broken.is_empty() {
            return Vec::new();
        }
        let ends = self.store.ends();
        let removed = self.broken.iter().map(|(b, e)| (e.key, ends[*b])).collect();
        self.store.remove(&self.broken);
        self.broken.clear();
        removed
    }

    /// Asks the formation rule about each sustained contact (with its
    /// candidate index) and bonds the pairs it accepts. Returns the candidate
    /// indices of the new bonds.
    pub(crate) fn form(&mut self, p: &Particles, contacts: &[(usize, ContactState)], time: f64) -> Vec<usize> {
        let Some(rule) = self.model.formation() else {
            return Vec::new();
        };
        let mut formed = Vec::new();
        let mut new = Vec::new();
        for (pair, c) in contacts {
            if self.store.contains(c.key) {
                continue;
            }
            if let Some(r) = rule.bond_radius(c) {
                let (a, b) = (ParticleTag(c.key.first()), ParticleTag(c.key.second()));
                if let Ok(made) = self.make(p, a, b, r, time) {
                    new.push(made);
                    formed.push(*pair);
                }
            }
        }
        if !new.is_empty() {
            self.formed += self.store.extend(new);
        }
        formed
    }
}

/// Scales the loads of bond `b` in `out` to what creep leaves: the force
/// and the bending moments by `normal`, the twisting moment (the part of
/// the moments along `axis`) by `twist`, the stored energy by the larger
/// square. Balance is kept: the bending moments and the force scale
/// together, the twisting moments cancel on their own.
fn scale_loads(out: &mut ForceBatch, b: usize, axis: &DVec3, normal: f64, twist: f64) {
    let get = |a: &[[f64; BATCH]; 3]| DVec3::new(a[0][b], a[1][b], a[2][b]);
    let set = |a: &mut [[f64; BATCH]; 3], v: DVec3| {
        a[0][b] = v.x;
        a[1][b] = v.y;
        a[2][b] = v.z;
    };
    let split = |t: DVec3| {
        let along = t.dot(*axis) * *axis;
        normal * (t - along) + twist * along
    };
    let (f, ti, tj) = (get(&out.force), get(&out.torque_i), get(&out.torque_j));
    set(&mut out.force, normal * f);
    set(&mut out.torque_i, split(ti));
    set(&mut out.torque_j, split(tj));
    out.axial[b] *= normal;
    out.shear[b] *= normal;
    out.bending[b] *= normal;
    out.twisting[b] *= twist;
    let keep = normal.abs().max(twist.abs());
    out.energy[b] *= keep * keep;
}

//! The per-bond chain of one step, for a chunk of up to [`BATCH`] bonds:
//! the law's loads, creep of the bonds whose relaxation is due, the
//! stresses, the rupture check and the growth of the necks by sintering.
//!
//! An engine schedules the chunks (in parallel or not) and hands each one
//! to [`BondModel::compute_chunk`] with its kinematics gathered; what an
//! intact bond transmits goes to a callback in store order, everything
//! else (ruptures, relaxed and grown rest states) to a [`ChunkOutcome`]
//! that the engine merges once the pass is done, so that the chunks are
//! independent and the result is the same for any schedule.

use glam::DVec3;
use snow_core::{PairKey, ParticleTag, StepContext};

use crate::batch::{measure, DeformationBatch, ForceBatch, KinematicsBatch, BATCH};
use crate::creep::{BondFlow, CreepLaw, CreepScheme};
use crate::sintering::lens_radius;
use crate::{Bond, BondColumns, BondModel, BondStress, Neck, RuptureEvent, RuptureMode, SinteringLaw};

/// Largest relative change a slow process (creep, sintering) makes in one
/// application: a bond creeps once E b t σ_eq^(n−1) reaches it, with t
/// its pending (scaled) time; the engine applies sintering once the
/// thinnest neck would grow by this fraction.
pub const SLOW_STEP: f64 = 1e-3;

/// Creep as a pass applies it: the law, its scheme and the bond law's
/// moduli.
#[derive(Debug, Clone, Copy)]
pub struct CreepPass<'a> {
    /// The flow law.
    pub law: &'a dyn CreepLaw,
    /// The update of a creeping degree of freedom.
    pub scheme: CreepScheme,
    /// Young's and shear modulus of the bond law (E, G), Pa.
    pub moduli: (f64, f64),
    /// Scaled time since the last creep pass, s: the step's
    /// [`StepContext::rate_dt`] when creep is looked at every step.
    pub elapsed: f64,
}

/// The slow laws one pass applies, decided once per pass by the engine.
#[derive(Debug, Clone, Copy, Default)]
pub struct SlowLaws<'a> {
    /// Creep, when the model has it and the bond law has moduli.
    pub creep: Option<CreepPass<'a>>,
    /// Sintering and the scaled time it is applied over (s), when due.
    pub sintering: Option<(&'a dyn SinteringLaw, f64)>,
}

/// Consecutive bonds of a store, with the columns the chain reads and
/// writes: a piece of parallel work, or a chunk of up to [`BATCH`] bonds
/// for [`BondModel::compute_chunk`], cut from it by
/// [`BondChunk::split_front`].
#[derive(Debug)]
pub struct BondChunk<'a> {
    /// Store index of the chunk's first bond.
    pub first: usize,
    /// The bonds' keys.
    pub keys: &'a [PairKey],
    /// Dense indices of each bond's grains (lower tag first).
    pub ends: &'a [[u32; 2]],
    /// The bonds' rest states.
    pub bonds: &'a [Bond],
    /// The law's history, [`crate::BondLaw::history_len`] values a bond.
    pub history: &'a mut [f64],
    /// Each bond's stresses at this pass (written).
    pub stress: &'a mut [BondStress],
    /// Each bond's scaled time since it last crept, s.
    pub pending_creep: &'a mut [f64],
    /// The creep law's state, `creep_width` values a bond (none for a law
    /// without state).
    pub creep_state: &'a mut [f64],
    /// Creep state values per bond ([`CreepLaw::state_len`]).
    pub creep_width: usize,
}

impl<'a> BondChunk<'a> {
    /// All bonds of `columns`, the first of store index `first`.
    pub fn of(first: usize, columns: BondColumns<'a>) -> Self {
        Self {
            first,
            keys: columns.keys,
            ends: columns.ends,
            bonds: columns.bonds,
            history: columns.history,
            stress: columns.stress,
            pending_creep: columns.pending_creep,
            creep_state: columns.creep_state,
            creep_width: columns.creep_width,
        }
    }

    /// Number of bonds.
    pub fn len(&self) -> usize {
        self.bonds.len()
    }

    /// True if it holds no bond.
    pub fn is_empty(&self) -> bool {
        self.bonds.is_empty()
    }

    /// Cuts off its first `n` bonds (all, if it holds fewer), with `width`
    /// history values a bond (and its `creep_width` creep state values),
    /// and keeps the rest.
    #[inline]
    pub fn split_front(&mut self, n: usize, width: usize) -> BondChunk<'a> {
        let n = n.min(self.len());
        let (keys, ends, bonds) = (self.keys.split_at(n), self.ends.split_at(n), self.bonds.split_at(n));
        let history = std::mem::take(&mut self.history).split_at_mut(n * width);
        let stress = std::mem::take(&mut self.stress).split_at_mut(n);
        let pending_creep = std::mem::take(&mut self.pending_creep).split_at_mut(n);
        let creep_state = std::mem::take(&mut self.creep_state).split_at_mut(n * self.creep_width);
        let front = BondChunk {
            first: self.first,
            keys: keys.0,
            ends: ends.0,
            bonds: bonds.0,
            history: history.0,
            stress: stress.0,
            pending_creep: pending_creep.0,
            creep_state: creep_state.0,
            creep_width: self.creep_width,
        };
        (self.keys, self.ends, self.bonds) = (keys.1, ends.1, bonds.1);
        (self.history, self.stress, self.pending_creep) = (history.1, stress.1, pending_creep.1);
        self.creep_state = creep_state.1;
        self.first += n;
        front
    }
}

/// What the chain found for the chunks of one piece of work, for the
/// engine to merge in store order. Indices are store indices.
#[derive(Debug, Default)]
pub struct ChunkOutcome {
    /// Elastic energy of the intact bonds, J.
    pub energy: f64,
    /// Largest peak tensile and shear stress of an intact bond, Pa.
    pub max_stress: (f64, f64),
    /// The bonds that broke, with their events.
    pub broken: Vec<(usize, RuptureEvent)>,
    /// The rest states of the bonds that crept.
    pub crept: Vec<(usize, Bond)>,
    /// The rest states of the bonds whose neck grew.
    pub grown: Vec<(usize, Bond)>,
    /// Thinnest neck after sintering and its grain radius, m.
    pub thinnest: Option<(f64, f64)>,
}

impl ChunkOutcome {
    /// Empties it for a new pass.
    pub fn clear(&mut self) {
        (self.energy, self.max_stress) = (0.0, (0.0, 0.0));
        self.broken.clear();
        self.crept.clear();
        self.grown.clear();
        self.thinnest = None;
    }
}

/// Keeps in `thinnest` the thinner of it and `neck` (radius and grain
/// radius, m); of equal ones, the first.
pub fn keep_thinnest(thinnest: &mut Option<(f64, f64)>, neck: (f64, f64)) {
    match thinnest {
        None => *thinnest = Some(neck),
        Some(t) if neck.0 < t.0 => *t = neck,
        Some(_) => {}
    }
}

/// The arrays a chunk is computed in (boxed: they are a few kB); reused
/// from chunk to chunk.
#[derive(Debug, Default)]
pub struct ChunkScratch {
    /// The chunk's kinematics, gathered by the engine before
    /// [`BondModel::compute_chunk`].
    pub kinematics: Box<KinematicsBatch>,
    loads: Box<ForceBatch>,
    broken: Vec<(usize, RuptureMode)>,
    deformation: Box<DeformationBatch>,
    /// Bonds of a chunk whose creep is due.
    due: Vec<usize>,
}

impl BondModel {
    /// The chain of one step for `chunk`, whose kinematics are in
    /// `scratch.kinematics`: loads, creep, stresses, rupture, growth.
    /// `grain_radius` holds every grain's radius (m, by dense index).
    /// `transmit(ends, loads, b)` receives each intact bond, in order, with
    /// the chunk's loads and its lane `b`; a bond that breaks transmits
    /// nothing and is logged in `outcome`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn compute_chunk(
        &self,
        mut chunk: BondChunk<'_>,
        grain_radius: &[f64],
        slow: &SlowLaws<'_>,
        ctx: &StepContext,
        scratch: &mut ChunkScratch,
        outcome: &mut ChunkOutcome,
        mut transmit: impl FnMut([u32; 2], &ForceBatch, usize),
    ) {
        let law = self.law();
        debug_assert_eq!(scratch.kinematics.len(), chunk.bonds.len());
        law.force_batch(chunk.bonds, &scratch.kinematics, chunk.history, ctx, &mut scratch.loads);
        if let Some(creep) = slow.creep {
            creep_chunk(&creep, &mut chunk, ctx, scratch, &mut outcome.crept);
        }
        let loads = &*scratch.loads;
        for (b, (s, bond)) in chunk.stress.iter_mut().zip(chunk.bonds).enumerate() {
            *s = bond.stress(&loads.load(b));
        }
        scratch.broken.clear();
        self.rupture()
            .check_batch(chunk.bonds, loads, chunk.stress, ctx, &mut scratch.broken);
        let mut next_broken = scratch.broken.iter().peekable();
        for (b, &ends) in chunk.ends.iter().enumerate() {
            if let Some(&(_, mode)) = next_broken.next_if(|(k, _)| *k == b) {
                outcome
                    .broken
                    .push((chunk.first + b, rupture_event(&chunk, loads, b, mode, ctx)));
                continue;
            }
            transmit(ends, loads, b);
            outcome.energy += loads.energy[b];
            let stress = &chunk.stress[b];
            outcome.max_stress.0 = outcome.max_stress.0.max(stress.tensile);
            outcome.max_stress.1 = outcome.max_stress.1.max(stress.shear);
            if let Some((sinter, sinter_dt)) = slow.sintering {
                self.sinter_bond(&chunk, grain_radius, (sinter, sinter_dt), scratch, b, ctx, outcome);
            }
        }
    }

    /// Grows the neck of intact bond `b` of the chunk by `sinter` over
    /// `sinter_dt` (s of scaled time), and at least to the lens in which
    /// its grains intersect ([`lens_radius`]), from its crept rest state
    /// if it crept in this pass. A neck the bond law refuses to grow
    /// ([`crate::BondLaw::grown`] returns an error, e.g. a radius beyond
    /// its grain's) keeps its rest state.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn sinter_bond(
        &self,
        chunk: &BondChunk<'_>,
        grain_radius: &[f64],
        (sinter, sinter_dt): (&dyn SinteringLaw, f64),
        scratch: &ChunkScratch,
        b: usize,
        ctx: &StepContext,
        outcome: &mut ChunkOutcome,
    ) {
        let [i, j] = chunk.ends[b];
        let (ri, rj) = (grain_radius[i as usize], grain_radius[j as usize]);
        let bond = &chunk.bonds[b];
        let neck = Neck {
            radius: bond.radius(),
            grain_radius: ri.min(rj),
            effective_radius: ri * rj / (ri + rj),
            compression: (-scratch.loads.axial[b]).max(0.0),
        };
        // sintered, and never narrower than the lens of the two grains
        let kinematics = scratch.kinematics.get(b);
        let lens = lens_radius(ri, rj, kinematics.separation().length());
        let r = sinter.grow(&neck, ctx, sinter_dt).max(lens);
        if r > neck.radius {
            let global = chunk.first + b;
            let now = match outcome.crept.last() {
                Some(&(k, relaxed)) if k == global => relaxed,
                _ => *bond,
            };
            if let Ok(thicker) = self.law().grown(&now, &kinematics, r) {
                outcome.grown.push((global, thicker));
            }
        }
        keep_thinnest(&mut outcome.thinnest, (r, neck.grain_radius));
    }
}

/// The event of bond `b` of the chunk breaking in `mode` at this pass.
fn rupture_event(
    chunk: &BondChunk<'_>,
    loads: &ForceBatch,
    b: usize,
    mode: RuptureMode,
    ctx: &StepContext,
) -> RuptureEvent {
    let key = chunk.keys[b];
    RuptureEvent {
        time: ctx.time,
        key,
        grains: [ParticleTag(key.first()), ParticleTag(key.second())],
        mode,
        stress: chunk.stress[b],
        load: loads.load(b),
    }
}

/// Creep of the chunk's bonds whose relaxation has grown to [`SLOW_STEP`]
/// (E φ(σ_eq) t with φ = ε̇/σ the law's fluidity, E b t σ_eq^(n−1) for a
/// power law, with t the bond's pending scaled time): by the scheme of the
/// pass (the closed form of a power law, else the general solve of
/// [`relax_bond_with_law`](crate::creep::relax_bond_with_law)) the loads of
/// this step become the relaxed ones and the relaxed rest states go to
/// `crept`.
#[inline]
fn creep_chunk(
    creep: &CreepPass<'_>,
    chunk: &mut BondChunk<'_>,
    ctx: &StepContext,
    scratch: &mut ChunkScratch,
    crept: &mut Vec<(usize, Bond)>,
) {
    let (youngs, shear) = creep.moduli;
    let flow = BondFlow::of(creep.law, ctx.environment.temperature_k());
    let elapsed = creep.elapsed;
    let width = chunk.creep_width;
    let state_of = |b: usize| b * width..(b + 1) * width;
    let ChunkScratch {
        kinematics,
        loads,
        deformation,
        due,
        ..
    } = scratch;
    let pending = &mut *chunk.pending_creep;
    due.clear();
    for (b, (t, bond)) in pending.iter_mut().zip(chunk.bonds).enumerate() {
        *t += elapsed;
        let stresses = signed_creep_stress(loads, b, bond);
        let state = &chunk.creep_state[state_of(b)];
        if flow.progress_of(stresses, creep.moduli, *t, state) >= SLOW_STEP {
            due.push(b);
        }
    }
    if due.is_empty() {
        return;
    }
    measure(chunk.bonds, kinematics, deformation);
    for &b in due.iter() {
        let bond = &chunk.bonds[b];
        let (normal, shear_stress) = signed_creep_stress(loads, b, bond);
        let state = &mut chunk.creep_state[state_of(b)];
        let f = flow.relax(creep.scheme, state, normal, shear_stress, youngs, shear, pending[b]);
        pending[b] = 0.0;
        if f.normal != 1.0 || f.twist != 1.0 {
            scale_loads(loads, b, &deformation.get(b).axis, f.normal, f.twist);
            let mut relaxed = *bond;
            relaxed.relax(&kinematics.get(b), &deformation.get(b), f.normal, f.twist);
            crept.push((chunk.first + b, relaxed));
        }
    }
}

/// The rim stresses that drive the creep of bond `b` (Pa): those of
/// [`crate::BondLoad::creep_stress`], the normal one with the sign of the
/// axial force (negative in compression; the laws without state use its
/// magnitude).
#[inline(always)]
fn signed_creep_stress(loads: &ForceBatch, b: usize, bond: &Bond) -> (f64, f64) {
    let (normal, shear) = loads.load(b).creep_stress(bond.radius());
    if loads.axial[b] < 0.0 {
        (-normal, shear)
    } else {
        (normal, shear)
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
    // the magnitudes scale by the fractions' sizes (a fraction below 0,
    // from the recovery of a delayed strain, turns the load round)
    out.axial[b] *= normal;
    out.shear[b] *= normal.abs();
    out.bending[b] *= normal.abs();
    out.twisting[b] *= twist.abs();
    let keep = normal.abs().max(twist.abs());
    out.energy[b] *= keep * keep;
}

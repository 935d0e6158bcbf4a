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
use snow_bond::batch::{ForceBatch, BATCH};
use snow_bond::chunk::{keep_thinnest, SLOW_STEP};
use snow_bond::{
    Bond, BondChunk, BondEnd, BondKinematics, BondModel, BondOrigin, BondStiffness, BondStore, ChunkOutcome,
    ChunkScratch, ContactState, CreepPass, Neck, RuptureEvent, SlowLaws,
};
use snow_core::error::check_finite;
use snow_core::{KinematicsMut, PairKey, ParamError, ParticleTag, Particles, StepContext};

mod lifecycle;
mod pass;
#[cfg(feature = "serde")]
mod saved;

use pass::{GroupOut, SlowClocks};
#[cfg(feature = "serde")]
pub(crate) use saved::SavedBonds;

/// What the last bond pass found.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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

/// Effective mass and moment of inertia of grains `a` and `b`.
fn pair_inertia(p: &Particles, a: usize, b: usize) -> (f64, f64) {
    let (ma, mb) = (p.mass()[a], p.mass()[b]);
    let (ia, ib) = (p.inertia()[a], p.inertia()[b]);
    (ma * mb / (ma + mb), ia * ib / (ia + ib))
}

/// The kinematics of grains `a` (lower tag) and `b`.
fn pair_kinematics(p: &Particles, a: usize, b: usize) -> BondKinematics {
    let end = |i: usize| BondEnd::new(p.position[i], p.orientation[i], p.velocity[i], p.angular_velocity[i]);
    BondKinematics::new(end(a), end(b))
}

impl BondEngine {
    pub(crate) fn new(model: BondModel) -> Self {
        let width = model.law().history_len();
        let creep_width = model.creep().map_or(0, |(law, _)| law.state_len());
        Self {
            model,
            store: BondStore::new(width).with_creep_state(creep_width),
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
                ..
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
}

//! Contact bookkeeping and force computation: the calculate and
//! consolidate halves of the step.
//!
//! Candidates are tested in chunks of [`CHUNK`]; the touching ones are
//! collected into batches of [`BATCH`] contacts (geometry and each law's
//! history as structures of arrays), the contact model is called once per
//! sub-law and batch, and the history is written back ([`process_pairs`]).
//!
//! Determinism without atomics: the grains are split into a fixed number of
//! partitions (contiguous index ranges of about equal work, chosen at each
//! rebuild from the grains and their candidate pairs, never from the thread
//! count), and every pair belongs to the partition of its lower-index member
//! (a grain–wall pair to that of its grain).
//! Partitions run in parallel; each adds its pairs' forces directly to the
//! grains it owns, in pair order, and queues the contributions to grains of
//! other partitions, one queue per receiver. Then each partition adds what
//! is queued for it, sender by sender in partition order. Every grain
//! therefore receives the same additions in the same order whatever the
//! number of threads, so trajectories are bitwise identical for 1, 2 or any
//! number of threads. Grains are kept in cell order, so partitions are
//! spatial slabs and few pairs cross them. Once a partition has received
//! its share, its forces are complete; a caller may then finish the step
//! for its grains within the same parallel pass ([`Finish`]).
//!
//! Each partition tests only its *near* pairs: those whose gap at the last
//! rebuild was small enough for them to touch by now, given how far the
//! grains have moved since (see [`ContactEngine::compute`]). A pair left
//! out cannot touch, so the bits are those of testing every candidate.

use glam::DVec3;
use snow_bond::ContactState;
use snow_contact::{
    Body, ContactGeometry, ContactModel, ContactScratch, GeometryBatch, Lanes, PairForce, PairForceBatch, BATCH,
};
use snow_core::{
    KinematicsMut, MaterialTable, MergeReport, MotionKind, NeighbourGrid, PairKey, PairStore, Particles, StepContext,
    Wall,
};

mod batch;
mod bodies;
mod compute;
mod near;
mod partition;
mod rebuild;
#[cfg(feature = "serde")]
mod saved;
mod visit;

#[cfg(test)]
mod tests;

/// What a grain touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Partner {
    /// The grain of this index.
    Grain(usize),
    /// The wall of this index.
    Wall(usize),
}

/// Candidate pairs per chunk: one batch of the contact laws.
pub const CHUNK: usize = BATCH;

/// What one force pass found.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ForceStats {
    /// Elastic energy stored in all contacts, J (zero after a pass that
    /// did not ask for it, [`StepContext::energy`]: the steps inside a run
    /// whose end is left to the next step; after any public call the
    /// last pass has it).
    pub stored_energy: f64,
    /// Touching grain–grain pairs.
    pub grain_contacts: usize,
    /// Touching grain–wall pairs.
    pub wall_contacts: usize,
    /// Largest elastic overlap / effective radius of any contact (the
    /// permanent overlap left out, [`ContactModel::elastic_overlap`]).
    pub worst_overlap: f64,
    /// Dense index of a grain in that contact.
    pub worst_grain: u32,
}

impl ForceStats {
    fn merge(&mut self, other: &ForceStats) {
        self.stored_energy += other.stored_energy;
        self.grain_contacts += other.grain_contacts;
        self.wall_contacts += other.wall_contacts;
        if other.worst_overlap > self.worst_overlap {
            self.worst_overlap = other.worst_overlap;
            self.worst_grain = other.worst_grain;
        }
    }

    fn add(&mut self, c: &ChunkStats) {
        self.stored_energy += c.energy;
        if c.worst_ratio > self.worst_overlap {
            self.worst_overlap = c.worst_ratio;
            self.worst_grain = c.worst_first;
        }
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct ChunkStats {
    energy: f64,
    active: usize,
    worst_ratio: f64,
    /// First member of the contact of the largest overlap ratio.
    worst_first: u32,
}

/// Reusable buffers of the force pass: the touching flags of a chunk of
/// candidates, and the batch of touching candidates being filled.
#[derive(Debug, Default)]
struct ChunkScratch {
    touching: Vec<bool>,
    local: Vec<u32>,
    batch: BatchScratch,
}

/// A batch of touching contacts: kinematics, history and results, one
/// array per component.
#[derive(Debug, Default)]
struct BatchScratch {
    geometry: Box<GeometryBatch>,
    /// The normal law's history fields, then the tangential law's.
    history: Vec<Lanes>,
    contact: ContactScratch,
    forces: Box<PairForceBatch>,
}

/// History layout of one pair: the normal law's values, then the
/// tangential law's, then (if bonds may form) the time in contact, padded
/// to at least one value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct Layout {
    width: usize,
    normal: usize,
    tangential: usize,
    age: Option<usize>,
}

/// A candidate grain pair the force pass tests: its members, its row in
/// the history of its partition's pairs and its material pair (kept here,
/// so that the pass reads one array per pair, sixteen bytes a pair).
#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct NearPair {
    first: u32,
    second: u32,
    row: u32,
    material: u32,
}

/// The history rows of a range of pairs and their touched flags.
struct PairRows<'a> {
    history: &'a mut [f64],
    touched: &'a mut [bool],
}

/// Work on one partition's grains, given once their forces are complete
/// during [`ContactEngine::compute`]: their kinematics and the store index
/// of the first; what it answers for each partition is returned, in
/// partition order (which is store order).
pub(crate) type Finish<'a, T> = dyn Fn(KinematicsMut<'_>, usize) -> T + Sync + 'a;

/// A contribution to a grain of another partition.
#[derive(Debug, Clone, Copy)]
struct Foreign {
    grain: u32,
    force: DVec3,
    torque: DVec3,
}

/// One partition: the grains it owns and the pairs it computes.
#[derive(Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct Partition {
    grains: std::ops::Range<usize>,
    pairs: std::ops::Range<usize>,
    /// The grain–wall pairs of the partition's grains.
    walls: std::ops::Range<usize>,
    /// The partition's unbonded pairs of a gap at the last rebuild below
    /// the engine's bound ([`ContactEngine::near_gap`]), in store order.
    near: Vec<NearPair>,
    /// Per near pair: false if its history is known to be zero (it did
    /// not touch at the last force pass).
    near_touched: Vec<bool>,
    /// Contributions to the grains of each partition other than this one
    /// (indexed by the receiving partition).
    #[cfg_attr(feature = "serde", serde(skip))]
    foreign: Vec<Vec<Foreign>>,
    /// Force of the partition's grains on each wall, N.
    #[cfg_attr(feature = "serde", serde(skip))]
    wall_force: Vec<DVec3>,
    #[cfg_attr(feature = "serde", serde(skip))]
    scratch: ChunkScratch,
    stats: ForceStats,
}

/// The contact lists of a simulation and the buffers of the force pass.
#[derive(Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct ContactEngine {
    pairs: PairStore,
    pair_material: Vec<u32>,
    walls: PairStore,
    wall_material: Vec<u32>,
    layout: Layout,
    /// Per pair: true while the pair is bonded (its contact law is off).
    bonded: Vec<bool>,
    /// Per grain pair: distance of the centres less the sum of the radii
    /// at the last rebuild, m (−∞ for a pair added since).
    gap: Vec<f64>,
    /// The partitions' near lists hold the unbonded pairs of a gap below
    /// this, m (+∞: all of them); `None` once they are out of date. A pair
    /// of a larger gap cannot touch while twice the largest displacement
    /// since the rebuild stays below the bound, so the force pass skips it.
    near_gap: Option<f64>,
    /// Verlet skin of the last rebuild, m.
    skin: f64,
    /// Per grain–wall pair: false if its history is known to be zero (it
    /// did not touch at the last force pass).
    wall_touched: Vec<bool>,
    partitions: Vec<Partition>,
    #[cfg_attr(feature = "serde", serde(skip))]
    candidates: Vec<[u32; 2]>,
    /// Work of each grain's pairs at the last rebuild (scratch).
    #[cfg_attr(feature = "serde", serde(skip))]
    work: Vec<u32>,
}

impl ContactEngine {
    /// Buffers for `model`; `track_age` keeps each pair's time in contact
    /// (for bond formation).
    pub(crate) fn new(model: &ContactModel, track_age: bool) -> Self {
        let (wn, wt) = (model.normal_history_len(), model.tangential_history_len());
        let age = track_age.then_some(wn + wt);
        let width = (wn + wt + usize::from(track_age)).max(1);
        Self {
            pairs: PairStore::new(width),
            pair_material: Vec::new(),
            walls: PairStore::new(width),
            wall_material: Vec::new(),
            layout: Layout {
                width,
                normal: wn,
                tangential: wt,
                age,
            },
            bonded: Vec::new(),
            gap: Vec::new(),
            near_gap: None,
            skin: 0.0,
            wall_touched: Vec::new(),
            partitions: Vec::new(),
            candidates: Vec::new(),
            work: Vec::new(),
        }
    }

    /// Grain pairs the last force pass tested for contact (the near lists
    /// of the partitions).
    pub(crate) fn tested_pairs(&self) -> usize {
        self.partitions.iter().map(|p| p.near.len()).sum()
    }

    /// Grain–grain candidate pairs.
    pub(crate) fn pairs(&self) -> &PairStore {
        &self.pairs
    }

    /// Grain–wall candidate pairs (first = grain index, second = wall index).
    pub(crate) fn walls(&self) -> &PairStore {
        &self.walls
    }

    /// Switches the contact law off for the candidate `pair` (just bonded)
    /// until the next rebuild leaves it out; its contact history is cleared.
    pub(crate) fn mark_bonded(&mut self, pair: usize) {
        let w = self.layout.width;
        if let Some(flag) = self.bonded.get_mut(pair) {
            *flag = true;
            self.pairs.history_mut()[pair * w..(pair + 1) * w].fill(0.0);
            self.near_gap = None;
        }
    }

    /// Makes the grains at dense indices `a` (lower tag) and `b` a contact
    /// candidate again (after their bond broke), with fresh history; if they
    /// overlap by `overlap` (m) (a creeping bond pressed them together), the
    /// overlap is permanent where the normal law allows it
    /// ([`ContactModel::start_history`]).
    pub(crate) fn add_candidate(
        &mut self,
        model: &ContactModel,
        key: PairKey,
        [a, b]: [u32; 2],
        material: u32,
        overlap: f64,
    ) {
        self.pairs.push(key, a, b);
        if overlap > 0.0 {
            let w = self.layout.width;
            let k = self.pairs.len() - 1;
            model.start_history(
                overlap,
                &mut self.pairs.history_mut()[k * w..k * w + self.layout.normal + self.layout.tangential],
            );
        }
        self.pair_material.push(material);
        self.bonded.push(false);
        self.gap.push(f64::NEG_INFINITY);
        self.near_gap = None;
        if let Some(last) = self.partitions.last_mut() {
            last.pairs.end = self.pairs.len();
        }
    }

    /// The touching, unbonded grain pairs that have been in contact for at
    /// least `min_duration` s (empty unless contact ages are kept), with
    /// their candidate index.
    pub(crate) fn sustained_contacts(&self, p: &Particles, min_duration: f64, out: &mut Vec<(usize, ContactState)>) {
        out.clear();
        let Some(age) = self.layout.age else {
            return;
        };
        let w = self.layout.width;
        let rows = self.pairs.history().chunks(w);
        for (k, row) in rows.enumerate() {
            let duration = row[age];
            if duration <= 0.0 || duration < min_duration || self.bonded[k] {
                continue;
            }
            let (i, j) = (self.pairs.first()[k] as usize, self.pairs.second()[k] as usize);
            let (ri, rj) = (p.radius()[i], p.radius()[j]);
            let distance = (p.position[j] - p.position[i]).length();
            out.push((
                k,
                ContactState::new(self.pairs.keys()[k], [ri, rj], distance, ri + rj - distance, duration),
            ));
        }
    }
}

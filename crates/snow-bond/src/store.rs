//! All bonds of a scene, as a structure of arrays.

use snow_core::{PairKey, ParticleTag};

use crate::bond::{Bond, BondOrigin};
use crate::law::BondStress;
use crate::rupture::RuptureEvent;

/// The columns of a [`BondStore`] a force pass reads, with the history and
/// stresses it writes.
#[derive(Debug)]
pub struct BondColumns<'a> {
    /// Pair keys.
    pub keys: &'a [PairKey],
    /// Dense indices of grain i and j of each bond.
    pub ends: &'a [[u32; 2]],
    /// Rest state of each bond.
    pub bonds: &'a [Bond],
    /// History, `width` values per bond.
    pub history: &'a mut [f64],
    /// Peak rim stresses of each bond in the last force pass, Pa.
    pub stress: &'a mut [BondStress],
    /// Scaled time of creep not yet applied to each bond, s.
    pub pending_creep: &'a mut [f64],
    /// State of the creep law, `creep_width` values per bond.
    pub creep_state: &'a mut [f64],
    /// Creep state values per bond.
    pub creep_width: usize,
}

/// The bonds of a scene: keys, the dense indices of both grains, each
/// bond's rest state, the bond law's history columns, the creep law's
/// state columns, the last stresses, and the log of ruptures.
///
/// Keys hold grain tags, so the store survives any reordering of the
/// grains: [`BondStore::remap`] refreshes the dense indices afterwards and
/// puts the bonds in the order of their grains, so that a force pass walks
/// the grain arrays nearly in sequence. Lookup by key goes through a
/// key-sorted index.
#[derive(Debug, Clone, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BondStore {
    keys: Vec<PairKey>,
    ends: Vec<[u32; 2]>,
    bonds: Vec<Bond>,
    origins: Vec<BondOrigin>,
    history: Vec<f64>,
    stress: Vec<BondStress>,
    pending_creep: Vec<f64>,
    creep_state: Vec<f64>,
    width: usize,
    creep_width: usize,
    by_key: Vec<u32>,
    ruptures: Vec<RuptureEvent>,
}

impl BondStore {
    /// An empty store whose law keeps `width` history values per bond.
    pub fn new(width: usize) -> Self {
        Self {
            width,
            ..Self::default()
        }
    }

    /// Number of bonds.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// True if there are no bonds.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// The same empty store with `creep_width` creep state values per
    /// bond ([`crate::creep::CreepLaw::state_len`]), zero when a bond
    /// forms. Call it before any bond is added.
    pub fn with_creep_state(mut self, creep_width: usize) -> Self {
        self.creep_width = creep_width;
        self.creep_state = vec![0.0; self.len() * creep_width];
        self
    }

    /// History values per bond.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Creep state values per bond.
    pub fn creep_width(&self) -> usize {
        self.creep_width
    }

    /// Creep state of bond `k` (`creep_width()` values).
    pub fn creep_state_of(&self, k: usize) -> &[f64] {
        &self.creep_state[k * self.creep_width..(k + 1) * self.creep_width]
    }

    /// Pair keys, in store order.
    pub fn keys(&self) -> &[PairKey] {
        &self.keys
    }

    /// Dense indices of grain i (lower tag) and j of each bond.
    pub fn ends(&self) -> &[[u32; 2]] {
        &self.ends
    }

    /// Rest state of each bond.
    pub fn bonds(&self) -> &[Bond] {
        &self.bonds
    }

    /// Rest state of each bond, mutable (sintering and creep change radius
    /// and rest length).
    pub fn bonds_mut(&mut self) -> &mut [Bond] {
        &mut self.bonds
    }

    /// Where and when each bond was born (rest axis, rest orientations, time).
    pub fn origins(&self) -> &[BondOrigin] {
        &self.origins
    }

    /// History of all bonds, `width()` values each.
    pub fn history(&self) -> &[f64] {
        &self.history
    }

    /// History of bond `k`.
    pub fn history_of(&self, k: usize) -> &[f64] {
        &self.history[k * self.width..(k + 1) * self.width]
    }

    /// Peak rim stresses of each bond in the last force pass, Pa.
    pub fn stresses(&self) -> &[BondStress] {
        &self.stress
    }

    /// Disjoint borrows for a force pass.
    pub fn columns_mut(&mut self) -> BondColumns<'_> {
        BondColumns {
            keys: &self.keys,
            ends: &self.ends,
            bonds: &self.bonds,
            history: &mut self.history,
            stress: &mut self.stress,
            pending_creep: &mut self.pending_creep,
            creep_state: &mut self.creep_state,
            creep_width: self.creep_width,
        }
    }

    /// Whether the store is whole (for a store read from a saved state):
    /// every column as long as the store, the key index a permutation in
    /// key order, every grain index below `grains`. Says what is not.
    pub fn check_consistent(&self, grains: usize) -> Result<(), String> {
        let n = self.len();
        let columns = [
            self.ends.len(),
            self.bonds.len(),
            self.origins.len(),
            self.stress.len(),
            self.pending_creep.len(),
            self.by_key.len(),
        ];
        let whole = columns.iter().all(|&c| c == n)
            && self.history.len() == n * self.width
            && self.creep_state.len() == n * self.creep_width;
        if !whole {
            return Err(format!(
                "bond store columns of lengths {columns:?}, {} history and {} creep values for {n} bonds",
                self.history.len(),
                self.creep_state.len()
            ));
        }
        if self.ends.iter().flatten().any(|&i| i as usize >= grains) {
            return Err(format!("a bond end outside the {grains} grains"));
        }
        let ordered = self.by_key.iter().all(|&k| (k as usize) < n)
            && self
                .by_key
                .windows(2)
                .all(|w| self.keys[w[0] as usize] < self.keys[w[1] as usize]);
        if !ordered {
            return Err("a bond key index out of key order".into());
        }
        Ok(())
    }

    /// Index of the bond with `key` (binary search).
    pub fn find(&self, key: PairKey) -> Option<usize> {
        self.by_key
            .binary_search_by_key(&key, |&k| self.keys[k as usize])
            .ok()
            .map(|p| self.by_key[p] as usize)
    }

    /// True if the pair `key` is bonded.
    pub fn contains(&self, key: PairKey) -> bool {
        self.find(key).is_some()
    }

    fn reindex(&mut self) {
        let keys = &self.keys;
        self.by_key = (0..keys.len() as u32).collect();
        self.by_key.sort_unstable_by_key(|&k| keys[k as usize]);
    }

    /// Adds `bond` (born at `origin`) for `key` between the grains at dense
    /// indices `ends` (lower tag first) with zeroed history. Returns false,
    /// changing nothing, if the pair is already bonded.
    pub fn insert(&mut self, key: PairKey, ends: [u32; 2], bond: Bond, origin: BondOrigin) -> bool {
        self.extend([(key, ends, bond, origin)]) == 1
    }

    /// Adds many bonds at once, each with zeroed history and creep state; pairs already
    /// bonded (or repeated) are skipped. Returns how many were added.
    pub fn extend(&mut self, new: impl IntoIterator<Item = (PairKey, [u32; 2], Bond, BondOrigin)>) -> usize {
        let before = self.len();
        let mut seen: Vec<PairKey> = Vec::new();
        for (key, ends, bond, origin) in new {
            if self.contains(key) {
                continue;
            }
            seen.push(key);
            self.keys.push(key);
            self.ends.push(ends);
            self.bonds.push(bond);
            self.origins.push(origin);
            self.history.extend(std::iter::repeat(0.0).take(self.width));
            self.stress.push(BondStress::default());
            self.pending_creep.push(0.0);
            self.creep_state.extend(std::iter::repeat(0.0).take(self.creep_width));
        }
        // duplicates within `new`: keep the first
        seen.sort_unstable();
        let repeated = seen.windows(2).any(|w| w[0] == w[1]);
        if repeated {
            let mut first = std::collections::HashSet::new();
            let keep: Vec<bool> = (0..self.len())
                .map(|k| k < before || first.insert(self.keys[k]))
                .collect();
            self.retain(&keep);
        }
        self.reindex();
        self.len() - before
    }

    fn retain(&mut self, keep: &[bool]) {
        fn filter<T: Copy>(v: &mut Vec<T>, keep: &[bool], width: usize) {
            let mut k = 0;
            v.retain(|_| {
                k += 1;
                keep[(k - 1) / width]
            });
        }
        filter(&mut self.keys, keep, 1);
        filter(&mut self.ends, keep, 1);
        filter(&mut self.bonds, keep, 1);
        filter(&mut self.origins, keep, 1);
        filter(&mut self.stress, keep, 1);
        filter(&mut self.pending_creep, keep, 1);
        if self.width > 0 {
            filter(&mut self.history, keep, self.width);
        }
        if self.creep_width > 0 {
            filter(&mut self.creep_state, keep, self.creep_width);
        }
    }

    /// Removes the bonds at the indices `broken`, logging each with its event.
    pub fn remove(&mut self, broken: &[(usize, RuptureEvent)]) {
        if broken.is_empty() {
            return;
        }
        let mut keep = vec![true; self.len()];
        for (k, event) in broken {
            keep[*k] = false;
            self.ruptures.push(*event);
        }
        self.retain(&keep);
        self.reindex();
    }

    /// Refreshes the dense indices after the grains were reordered
    /// (`index_of(tag)` gives a grain's new index) and puts the bonds in the
    /// order of their lower grain index.
    pub fn remap(&mut self, index_of: impl Fn(ParticleTag) -> Option<usize>) {
        for (key, ends) in self.keys.iter().zip(self.ends.iter_mut()) {
            if let (Some(a), Some(b)) = (index_of(ParticleTag(key.first())), index_of(ParticleTag(key.second()))) {
                *ends = [a as u32, b as u32];
            }
        }
        let mut order: Vec<u32> = (0..self.len() as u32).collect();
        let ends = &self.ends;
        order.sort_by_key(|&k| {
            let [a, b] = ends[k as usize];
            (a.min(b), a.max(b))
        });
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            *v = order.iter().map(|&o| v[o as usize]).collect();
        }
        apply(&mut self.keys, &order);
        apply(&mut self.ends, &order);
        apply(&mut self.bonds, &order);
        apply(&mut self.origins, &order);
        apply(&mut self.stress, &order);
        apply(&mut self.pending_creep, &order);
        let w = self.width;
        self.history = order
            .iter()
            .flat_map(|&o| self.history[o as usize * w..(o as usize + 1) * w].iter().copied())
            .collect();
        let c = self.creep_width;
        if c > 0 {
            self.creep_state = order
                .iter()
                .flat_map(|&o| self.creep_state[o as usize * c..(o as usize + 1) * c].iter().copied())
                .collect();
        }
        self.reindex();
    }

    /// Every rupture so far, in order.
    pub fn ruptures(&self) -> &[RuptureEvent] {
        &self.ruptures
    }
}

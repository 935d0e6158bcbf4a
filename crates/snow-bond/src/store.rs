//! All bonds of a scene, as a structure of arrays kept in pair-key order.

use snow_core::{PairKey, ParticleTag};

use crate::bond::Bond;
use crate::rupture::RuptureEvent;

/// The columns of a [`BondStore`] a force pass reads, with the history it
/// writes.
#[derive(Debug)]
pub struct BondColumns<'a> {
    /// Pair keys, ascending.
    pub keys: &'a [PairKey],
    /// Dense indices of grain i and j of each bond.
    pub ends: &'a [[u32; 2]],
    /// Rest state of each bond.
    pub bonds: &'a [Bond],
    /// History, `width` values per bond.
    pub history: &'a mut [f64],
}

/// The bonds of a scene: keys (sorted), the dense indices of both grains,
/// each bond's rest state, the bond law's history columns, and the log of
/// ruptures.
///
/// Keys hold grain tags, so the store survives any reordering of the
/// grains: [`BondStore::remap`] refreshes the dense indices afterwards.
#[derive(Debug, Clone, Default)]
pub struct BondStore {
    keys: Vec<PairKey>,
    ends: Vec<[u32; 2]>,
    bonds: Vec<Bond>,
    history: Vec<f64>,
    width: usize,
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

    /// History values per bond.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Pair keys, ascending.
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

    /// History of all bonds, `width()` values each.
    pub fn history(&self) -> &[f64] {
        &self.history
    }

    /// History of bond `k`.
    pub fn history_of(&self, k: usize) -> &[f64] {
        &self.history[k * self.width..(k + 1) * self.width]
    }

    /// Disjoint borrows for a force pass.
    pub fn columns_mut(&mut self) -> BondColumns<'_> {
        BondColumns {
            keys: &self.keys,
            ends: &self.ends,
            bonds: &self.bonds,
            history: &mut self.history,
        }
    }

    /// Index of the bond with `key` (binary search).
    pub fn find(&self, key: PairKey) -> Option<usize> {
        self.keys.binary_search(&key).ok()
    }

    /// Adds `bond` for `key` between the grains at dense indices `ends`
    /// (lower tag first) with zeroed history. Returns false, changing
    /// nothing, if the pair is already bonded.
    pub fn insert(&mut self, key: PairKey, ends: [u32; 2], bond: Bond) -> bool {
        match self.keys.binary_search(&key) {
            Ok(_) => false,
            Err(at) => {
                self.keys.insert(at, key);
                self.ends.insert(at, ends);
                self.bonds.insert(at, bond);
                let w = self.width;
                self.history.splice(at * w..at * w, std::iter::repeat(0.0).take(w));
                true
            }
        }
    }

    /// Adds many bonds at once (sorted by key afterwards; pairs already
    /// bonded are skipped). Returns how many were added.
    pub fn extend(&mut self, new: impl IntoIterator<Item = (PairKey, [u32; 2], Bond)>) -> usize {
        let before = self.len();
        let mut rows: Vec<(PairKey, [u32; 2], Bond, Vec<f64>)> = (0..self.len())
            .map(|k| (self.keys[k], self.ends[k], self.bonds[k], self.history_of(k).to_vec()))
            .collect();
        let w = self.width;
        rows.extend(new.into_iter().map(|(k, e, b)| (k, e, b, vec![0.0; w])));
        // stable: an existing bond comes before a new one with its key
        rows.sort_by_key(|r| r.0);
        rows.dedup_by_key(|r| r.0);
        self.keys = rows.iter().map(|r| r.0).collect();
        self.ends = rows.iter().map(|r| r.1).collect();
        self.bonds = rows.iter().map(|r| r.2).collect();
        self.history = rows.iter().flat_map(|r| r.3.iter().copied()).collect();
        self.len() - before
    }

    /// Removes the bonds at the indices `broken` (ascending), logging each
    /// with its event.
    pub fn remove(&mut self, broken: &[(usize, RuptureEvent)]) {
        if broken.is_empty() {
            return;
        }
        let mut drop = vec![false; self.len()];
        for (k, event) in broken {
            drop[*k] = true;
            self.ruptures.push(*event);
        }
        let w = self.width;
        let mut k = 0;
        self.keys.retain(|_| {
            k += 1;
            !drop[k - 1]
        });
        let mut k = 0;
        self.ends.retain(|_| {
            k += 1;
            !drop[k - 1]
        });
        let mut k = 0;
        self.bonds.retain(|_| {
            k += 1;
            !drop[k - 1]
        });
        let mut v = 0;
        self.history.retain(|_| {
            v += 1;
            !drop[(v - 1) / w.max(1)]
        });
    }

    /// Refreshes the dense indices after the grains were reordered;
    /// `index_of(tag)` gives a grain's new index.
    pub fn remap(&mut self, index_of: impl Fn(ParticleTag) -> Option<usize>) {
        for (key, ends) in self.keys.iter().zip(self.ends.iter_mut()) {
            if let (Some(a), Some(b)) = (index_of(ParticleTag(key.first())), index_of(ParticleTag(key.second()))) {
                *ends = [a as u32, b as u32];
            }
        }
    }

    /// Every rupture so far, in order.
    pub fn ruptures(&self) -> &[RuptureEvent] {
        &self.ruptures
    }
}

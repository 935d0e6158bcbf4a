//! Pair keys and pair stores with per-pair history.
//!
//! A pair is keyed by the tags of its two members, lower tag first, so a
//! key survives any reordering of the particle store. History is kept in
//! the frame of the lower-tag member, so no sign flips are ever needed.

use crate::particles::ParticleTag;

/// Identity of an unordered pair: the lower of two 32-bit ids in the high
/// half, the higher in the low half. Sorting keys sorts by lower id first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PairKey(pub u64);

impl PairKey {
    /// Key of two grains, in either order.
    #[inline]
    pub fn of_tags(a: ParticleTag, b: ParticleTag) -> Self {
        let (lo, hi) = if a.0 <= b.0 { (a.0, b.0) } else { (b.0, a.0) };
        PairKey(((lo as u64) << 32) | hi as u64)
    }

    /// Key of a grain and a wall (wall index first; wall and grain ids live
    /// in separate stores, so they never collide).
    #[inline]
    pub fn of_wall(wall: usize, grain: ParticleTag) -> Self {
        PairKey(((wall as u64) << 32) | grain.0 as u64)
    }

    /// The first (lower) id.
    #[inline]
    pub fn first(self) -> u32 {
        (self.0 >> 32) as u32
    }

    /// The second (higher) id.
    #[inline]
    pub fn second(self) -> u32 {
        self.0 as u32
    }
}

/// Name and SI unit of one per-pair history value, declared by a law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HistoryField {
    /// Name, e.g. `"max_overlap"`.
    pub name: &'static str,
    /// SI unit, e.g. `"m"`.
    pub unit: &'static str,
}

impl HistoryField {
    /// A field with name and unit.
    pub const fn new(name: &'static str, unit: &'static str) -> Self {
        Self { name, unit }
    }
}

/// What a merge did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MergeReport {
    /// Pairs present before and after, history carried over.
    pub kept: usize,
    /// Pairs that are new, history zeroed.
    pub added: usize,
    /// Pairs that were dropped.
    pub dropped: usize,
    /// Dropped pairs whose history was not all zero (a contact lost while
    /// still carrying state: should stay 0 when the skin is respected).
    pub dropped_with_history: usize,
}

/// Candidate pairs with their dense indices and a flat history of `width`
/// f64 per pair (`history[k * width .. (k + 1) * width]` belongs to pair k).
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PairStore {
    keys: Vec<PairKey>,
    first: Vec<u32>,
    second: Vec<u32>,
    width: usize,
    history: Vec<f64>,
    scratch_order: Vec<u32>,
}

impl PairStore {
    /// An empty store whose pairs carry `width` history values each.
    pub fn new(width: usize) -> Self {
        Self {
            width,
            ..Self::default()
        }
    }

    /// Number of pairs.
    #[inline]
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// True if there are no pairs.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// History values per pair.
    #[inline]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Keys, in store order.
    #[inline]
    pub fn keys(&self) -> &[PairKey] {
        &self.keys
    }

    /// Dense index of each pair's first member (the one with the key's first id).
    #[inline]
    pub fn first(&self) -> &[u32] {
        &self.first
    }

    /// Dense index of each pair's second member.
    #[inline]
    pub fn second(&self) -> &[u32] {
        &self.second
    }

    /// Flat history.
    #[inline]
    pub fn history(&self) -> &[f64] {
        &self.history
    }

    /// Flat history, mutable.
    #[inline]
    pub fn history_mut(&mut self) -> &mut [f64] {
        &mut self.history
    }

    /// Keys, first and second members (read) and the history (mutable), at once.
    #[inline]
    pub fn split_mut(&mut self) -> (&[PairKey], &[u32], &[u32], &mut [f64]) {
        (&self.keys, &self.first, &self.second, &mut self.history)
    }

    /// History of pair `k`.
    #[inline]
    pub fn history_of(&self, k: usize) -> &[f64] {
        &self.history[k * self.width..(k + 1) * self.width]
    }

    /// Appends a pair with zeroed history (the caller keeps keys unique).
    pub fn push(&mut self, key: PairKey, first: u32, second: u32) {
        self.keys.push(key);
        self.first.push(first);
        self.second.push(second);
        self.history.extend(std::iter::repeat(0.0).take(self.width));
    }

    /// Index of the pair with `key`, if present (linear in the number of
    /// pairs; meant for tests and observers, not the step loop).
    pub fn find(&self, key: PairKey) -> Option<usize> {
        self.keys.iter().position(|&k| k == key)
    }

    /// Replaces the pairs by `candidates` (each a key with the dense indices
    /// of its first and second member), keeping the history of every pair
    /// whose key was present before. The new store order is the order of
    /// `candidates`; duplicate keys are an error of the caller and are kept once.
    pub fn merge(&mut self, candidates: &[(PairKey, u32, u32)]) -> MergeReport {
        let w = self.width;
        // sort the old pairs by key for lookup
        let mut order = std::mem::take(&mut self.scratch_order);
        order.clear();
        order.extend(0..self.keys.len() as u32);
        let old_keys = &self.keys;
        order.sort_unstable_by_key(|&k| old_keys[k as usize]);
        let mut used = vec![false; self.keys.len()];
        let mut keys = Vec::with_capacity(candidates.len());
        let mut first = Vec::with_capacity(candidates.len());
        let mut second = Vec::with_capacity(candidates.len());
        let mut history = vec![0.0; candidates.len() * w];
        let mut report = MergeReport::default();
        for &(key, a, b) in candidates {
            let found = order.binary_search_by_key(&key, |&k| old_keys[k as usize]).ok();
            let slot = keys.len();
            match found {
                Some(pos) => {
                    let old = order[pos] as usize;
                    if used[old] {
                        continue;
                    }
                    used[old] = true;
                    history[slot * w..(slot + 1) * w].copy_from_slice(&self.history[old * w..(old + 1) * w]);
                    report.kept += 1;
                }
                None => report.added += 1,
            }
            keys.push(key);
            first.push(a);
            second.push(b);
        }
        history.truncate(keys.len() * w);
        for (old, &u) in used.iter().enumerate() {
            if !u {
                report.dropped += 1;
                if self.history[old * w..(old + 1) * w].iter().any(|&h| h != 0.0) {
                    report.dropped_with_history += 1;
                }
            }
        }
        self.keys = keys;
        self.first = first;
        self.second = second;
        self.history = history;
        self.scratch_order = order;
        report
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_is_symmetric_and_lower_first() {
        let k = PairKey::of_tags(ParticleTag(7), ParticleTag(3));
        assert_eq!(k, PairKey::of_tags(ParticleTag(3), ParticleTag(7)));
        assert_eq!((k.first(), k.second()), (3, 7));
    }

    #[test]
    fn merge_keeps_history_of_surviving_pairs() {
        let mut s = PairStore::new(2);
        let k = |a, b| PairKey::of_tags(ParticleTag(a), ParticleTag(b));
        s.merge(&[(k(0, 1), 0, 1), (k(1, 2), 1, 2)]);
        s.history_mut().copy_from_slice(&[1.0, 2.0, 3.0, 4.0]);
        let r = s.merge(&[(k(2, 3), 5, 6), (k(1, 2), 9, 8)]);
        assert_eq!(
            r,
            MergeReport {
                kept: 1,
                added: 1,
                dropped: 1,
                dropped_with_history: 1
            }
        );
        assert_eq!(s.history_of(0), &[0.0, 0.0]);
        assert_eq!(s.history_of(1), &[3.0, 4.0]);
        assert_eq!((s.first()[1], s.second()[1]), (9, 8));
    }
}

//! The neighbour grid finds exactly the brute-force pair set, and pair-store
//! merges keep exactly the history of surviving keys.

use std::collections::{BTreeSet, HashMap};

use glam::DVec3;
use proptest::prelude::*;
use snow_core::{NeighbourGrid, PairKey, PairStore, ParticleTag};

proptest! {
    #[test]
    fn grid_matches_brute_force_for_polydisperse_grains(
        grains in prop::collection::vec((prop::array::uniform3(0.0f64..0.01), 1.0e-4f64..1.0e-3), 1..300),
        skin in 1.0e-5f64..5.0e-4,
        far in any::<bool>(),
    ) {
        let mut x: Vec<DVec3> = grains.iter().map(|g| DVec3::from(g.0)).collect();
        let r: Vec<f64> = grains.iter().map(|g| g.1).collect();
        if far {
            // an outlier must neither be lost nor blow up the cell count
            x[0] = DVec3::splat(1.0e3);
        }
        let mut grid = NeighbourGrid::new(skin).expect("valid");
        grid.build(&x, &r);
        let mut found = Vec::new();
        grid.candidate_pairs(&x, &r, &mut found);
        let set: BTreeSet<(u32, u32)> = found.iter().map(|&[i, j]| (i.min(j), i.max(j))).collect();
        prop_assert_eq!(set.len(), found.len(), "a pair was listed twice");
        let mut brute = BTreeSet::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let reach = r[i] + r[j] + skin;
                if (x[i] - x[j]).length_squared() < reach * reach {
                    brute.insert((i as u32, j as u32));
                }
            }
        }
        prop_assert_eq!(set, brute);
        let mut order = grid.cell_order().to_vec();
        order.sort_unstable();
        prop_assert_eq!(order, (0..x.len() as u32).collect::<Vec<_>>());
    }

    #[test]
    fn merge_keeps_history_of_exactly_the_surviving_pairs(
        old in prop::collection::btree_set((0u32..50, 0u32..50), 0..100),
        new in prop::collection::btree_set((0u32..50, 0u32..50), 0..100),
    ) {
        let keyed = |s: &BTreeSet<(u32, u32)>| -> Vec<(PairKey, u32, u32)> {
            let keys: BTreeSet<PairKey> =
                s.iter().filter(|p| p.0 != p.1).map(|&(a, b)| PairKey::of_tags(ParticleTag(a), ParticleTag(b))).collect();
            keys.into_iter().map(|k| (k, k.first(), k.second())).collect()
        };
        let mut store = PairStore::new(2);
        store.merge(&keyed(&old));
        let mut expected = HashMap::new();
        for (k, key) in store.keys().to_vec().into_iter().enumerate() {
            let v = [key.0 as f64, 1.0 + k as f64];
            store.history_mut()[2 * k..2 * k + 2].copy_from_slice(&v);
            expected.insert(key, v);
        }
        let report = store.merge(&keyed(&new));
        prop_assert_eq!(report.kept + report.added, store.len());
        for (k, key) in store.keys().iter().enumerate() {
            match expected.get(key) {
                Some(v) => prop_assert_eq!(store.history_of(k), &v[..]),
                None => prop_assert_eq!(store.history_of(k), &[0.0, 0.0][..]),
            }
        }
        prop_assert_eq!(report.dropped, expected.len() - report.kept);
    }
}

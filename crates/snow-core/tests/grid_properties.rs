//! The neighbour grid finds exactly the brute-force pair set and tells, for
//! the whole store or range by range, whether a grain has moved more than
//! half the skin; pair-store merges keep exactly the history of surviving
//! keys.

use std::collections::{BTreeSet, HashMap};

use glam::DVec3;
use proptest::prelude::*;
use snow_core::{NeighbourGrid, PairKey, PairStore, ParticleTag};

proptest! {
    #[test]
    fn the_rebuild_check_by_ranges_agrees_with_the_brute_force_check(
        start in prop::collection::vec(prop::array::uniform3(0.0f64..0.01), 1..200),
        moves in prop::collection::vec(prop::array::uniform3(-1.0e-4f64..1.0e-4), 200),
        skin in 1.0e-5f64..2.0e-4,
        cut in 0usize..200,
    ) {
        let x0: Vec<DVec3> = start.iter().map(|&a| DVec3::from(a)).collect();
        let r = vec![1.0e-4; x0.len()];
        let mut grid = NeighbourGrid::new(skin).expect("valid");
        grid.build(&x0, &r);
        let x: Vec<DVec3> = x0.iter().zip(&moves).map(|(&x, &d)| x + DVec3::from(d)).collect();
        let brute = x.iter().zip(&x0).any(|(a, b)| a.distance(*b) > 0.5 * skin);
        let cut = cut.min(x.len());
        let by_ranges = grid.moved_beyond_half_skin(&x[..cut], 0) || grid.moved_beyond_half_skin(&x[cut..], cut);
        prop_assert_eq!(grid.needs_rebuild(&x), brute);
        prop_assert_eq!(by_ranges, brute);
        // a range past the last build compares nothing
        prop_assert!(!grid.moved_beyond_half_skin(&x, x.len()));
    }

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
        let candidates = keyed(&new);
        let report = store.merge(&candidates);
        prop_assert_eq!(report.kept + report.added, store.len());
        // exactly the candidates, in their order, with their grain indices
        prop_assert_eq!(store.keys(), &candidates.iter().map(|c| c.0).collect::<Vec<_>>()[..]);
        prop_assert_eq!(store.first(), &candidates.iter().map(|c| c.1).collect::<Vec<_>>()[..]);
        let kept = candidates.iter().filter(|c| expected.contains_key(&c.0)).count();
        prop_assert_eq!(report.kept, kept);
        for (k, key) in store.keys().iter().enumerate() {
            match expected.get(key) {
                Some(v) => prop_assert_eq!(store.history_of(k), &v[..]),
                None => prop_assert_eq!(store.history_of(k), &[0.0, 0.0][..]),
            }
        }
        prop_assert_eq!(report.dropped, expected.len() - report.kept);
    }
}

//! The engine's lasting state, copied for a saved simulation state and
//! checked when one is restored: the pair stores with their histories,
//! the partitions and their near lists; the force pass's buffers are left
//! out (each pass sizes them anew).

use super::*;

impl ContactEngine {
    /// A copy of the lasting state, with empty buffers.
    pub(crate) fn saved(&self) -> Self {
        let partitions = self
            .partitions
            .iter()
            .map(|p| Partition {
                grains: p.grains.clone(),
                pairs: p.pairs.clone(),
                walls: p.walls.clone(),
                near: p.near.clone(),
                near_touched: p.near_touched.clone(),
                stats: p.stats,
                ..Partition::default()
            })
            .collect();
        Self {
            pairs: self.pairs.clone(),
            pair_material: self.pair_material.clone(),
            walls: self.walls.clone(),
            wall_material: self.wall_material.clone(),
            layout: self.layout,
            bonded: self.bonded.clone(),
            gap: self.gap.clone(),
            near_gap: self.near_gap,
            skin: self.skin,
            wall_touched: self.wall_touched.clone(),
            partitions,
            candidates: Vec::new(),
            work: Vec::new(),
        }
    }

    /// Whether `restored`, read from a saved state, fits this engine (the
    /// same history layout) and a scene of `grains` grains, `walls` walls
    /// and `material_pairs` material pairs: every index in range, every
    /// per-pair column as long as its store. Says what does not fit.
    pub(crate) fn check_restored(
        &self,
        restored: &ContactEngine,
        grains: usize,
        walls: usize,
        material_pairs: usize,
    ) -> Result<(), String> {
        let (l, r) = (self.layout, restored.layout);
        if l != r {
            return Err(format!(
                "pair history of {} values ({} normal, {} tangential, age {:?}) where the laws keep {} ({}, {}, {:?})",
                r.width, r.normal, r.tangential, r.age, l.width, l.normal, l.tangential, l.age
            ));
        }
        let (pairs, wall_pairs) = (&restored.pairs, &restored.walls);
        let fits = |store: &PairStore, second_bound: usize| {
            store.width() == l.width
                && store.history().len() == store.len() * l.width
                && store.first().len() == store.len()
                && store.second().len() == store.len()
                && store.first().iter().all(|&i| (i as usize) < grains)
                && store.second().iter().all(|&j| (j as usize) < second_bound)
        };
        let columns = [restored.pair_material.len(), restored.bonded.len(), restored.gap.len()];
        if !fits(pairs, grains) || columns.iter().any(|&n| n != pairs.len()) {
            return Err(format!("grain pairs that do not fit {grains} grains"));
        }
        if !fits(wall_pairs, walls)
            || restored.wall_material.len() != wall_pairs.len()
            || restored.wall_touched.len() != wall_pairs.len()
        {
            return Err(format!(
                "grain–wall pairs that do not fit {grains} grains and {walls} walls"
            ));
        }
        let materials = restored.pair_material.iter().chain(&restored.wall_material);
        if materials.into_iter().any(|&m| m as usize >= material_pairs) {
            return Err(format!("a material pair outside the {material_pairs} of the scene"));
        }
        restored.check_partitions(grains, material_pairs)
    }

    /// Whether the restored partitions cover the grains and the pairs in
    /// order, and their near lists point into them.
    fn check_partitions(&self, grains: usize, material_pairs: usize) -> Result<(), String> {
        let mut ends = [0usize; 3];
        for part in &self.partitions {
            let ranges = [&part.grains, &part.pairs, &part.walls];
            if ranges
                .iter()
                .zip(ends)
                .any(|(r, end)| r.start != end || r.end < r.start)
            {
                return Err("partitions that do not follow each other".into());
            }
            ends = [part.grains.end, part.pairs.end, part.walls.end];
            let rows = part.pairs.len();
            let near_fits = part.near_touched.len() == part.near.len()
                && part.near.iter().all(|n| {
                    (n.first as usize) < grains
                        && (n.second as usize) < grains
                        && (n.row as usize) < rows
                        && (n.material as usize) < material_pairs
                });
            if !near_fits {
                return Err("a near list that points outside its partition".into());
            }
        }
        if !self.partitions.is_empty() && ends != [grains, self.pairs.len(), self.walls.len()] {
            return Err(format!("partitions that cover {} of {grains} grains", ends[0]));
        }
        Ok(())
    }
}

//! Uniform cell list with a Verlet skin.

use glam::DVec3;

use crate::error::{check_positive, ParamError};

/// Uniform cell list over the bounding box of the grains, with a Verlet
/// skin: it lists every pair closer than `r_i + r_j + skin` and has to be
/// rebuilt only once some grain has moved more than half the skin since the
/// last build (two grains moving towards each other then close at most one
/// skin, so no contact is missed).
///
/// The cell edge is `2 r_max + skin`, so polydisperse grains are handled by
/// searching the 27 neighbouring cells (13 forward neighbours and the own
/// cell per grain). The box is sized from the grains at every build, so no
/// grain is ever outside the grid; if the box is very elongated or sparse,
/// the cell edge grows so that there are at most `4 N + 64` cells. Build is
/// O(N) (counting sort).
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NeighbourGrid {
    skin: f64,
    cell_size: f64,
    origin: DVec3,
    dims: [usize; 3],
    cell_start: Vec<u32>,
    items: Vec<u32>,
    cell_of: Vec<u32>,
    reference: Vec<DVec3>,
    builds: u64,
}

impl NeighbourGrid {
    /// A grid with Verlet skin `skin` (m, > 0).
    pub fn new(skin: f64) -> Result<Self, ParamError> {
        check_positive("skin", skin, "m")?;
        Ok(Self {
            skin,
            cell_size: 0.0,
            origin: DVec3::ZERO,
            dims: [0; 3],
            cell_start: Vec::new(),
            items: Vec::new(),
            cell_of: Vec::new(),
            reference: Vec::new(),
            builds: 0,
        })
    }

    /// Verlet skin, m.
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// Number of builds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Cell edge of the last build, m.
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }

    /// True if the grid was never built for this many grains, or some grain
    /// has moved more than half the skin since the last build.
    pub fn needs_rebuild(&self, positions: &[DVec3]) -> bool {
        if positions.len() != self.reference.len() || self.builds == 0 {
            return true;
        }
        self.moved_beyond_half_skin(positions, 0)
    }

    /// True if one of the grains `first..first + positions.len()` (dense
    /// indices of the last build) is more than half the skin from where it
    /// was at the last build; the grains past the last build's count are
    /// not compared. For callers that check the store range by range.
    pub fn moved_beyond_half_skin(&self, positions: &[DVec3], first: usize) -> bool {
        self.beyond_half_skin(self.largest_squared_displacement(positions, first))
    }

    /// The largest squared distance of one of the grains
    /// `first..first + positions.len()` (dense indices of the last build)
    /// from where it was at the last build, m²; zero for grains past the
    /// last build's count. For callers that check the store range by range
    /// and bound how far grains have moved ([`Self::beyond_half_skin`]).
    pub fn largest_squared_displacement(&self, positions: &[DVec3], first: usize) -> f64 {
        let reference = self.reference.get(first..).unwrap_or_default();
        positions
            .iter()
            .zip(reference)
            .map(|(x, r)| (*x - *r).length_squared())
            .fold(0.0, f64::max)
    }

    /// True if a squared displacement (m²) exceeds the square of half the
    /// skin: a grain that has moved this far needs a rebuild.
    pub fn beyond_half_skin(&self, squared_displacement: f64) -> bool {
        squared_displacement > 0.25 * self.skin * self.skin
    }

    /// Positions at the last build (by dense index), m.
    pub fn reference_positions(&self) -> &[DVec3] {
        &self.reference
    }

    /// Largest displacement since the last build, m.
    pub fn max_displacement(&self, positions: &[DVec3]) -> f64 {
        positions
            .iter()
            .zip(&self.reference)
            .map(|(x, r)| (*x - *r).length_squared())
            .fold(0.0, f64::max)
            .sqrt()
    }

    /// Sorts the grains into cells. Positions must be finite.
    pub fn build(&mut self, positions: &[DVec3], radii: &[f64]) {
        let n = positions.len();
        self.builds += 1;
        self.reference.clear();
        self.reference.extend_from_slice(positions);
        if n == 0 {
            self.dims = [0; 3];
            self.cell_start.clear();
            self.items.clear();
            self.cell_of.clear();
            return;
        }
        let (mut lo, mut hi) = (positions[0], positions[0]);
        for x in positions {
            lo = lo.min(*x);
            hi = hi.max(*x);
        }
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        let mut cell = 2.0 * r_max + self.skin;
        let extent = (hi - lo).max(DVec3::splat(0.0));
        let max_cells = 4 * n + 64;
        // positions must be finite; should they not be, one cell holds all
        let finite = extent.is_finite() && cell.is_finite() && cell > 0.0;
        let dims = loop {
            if !finite {
                break [1, 1, 1];
            }
            let d = |e: f64| ((e / cell).floor() as usize).saturating_add(1);
            let dims = [d(extent.x), d(extent.y), d(extent.z)];
            let total = dims[0].saturating_mul(dims[1]).saturating_mul(dims[2]);
            if total <= max_cells {
                break dims;
            }
            cell *= 1.25;
        };
        self.cell_size = cell;
        self.origin = lo;
        self.dims = dims;
        let ncell = dims[0] * dims[1] * dims[2];
        let mut cell_of = std::mem::take(&mut self.cell_of);
        cell_of.clear();
        cell_of.extend(positions.iter().map(|x| self.cell_index(*x) as u32));
        self.cell_of = cell_of;
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.items.clear();
        self.items.resize(n, 0);
        let mut fill: Vec<u32> = self.cell_start[..ncell].to_vec();
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.items[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
    }

    #[inline]
    fn cell_coords(&self, x: DVec3) -> [usize; 3] {
        let r = (x - self.origin) / self.cell_size;
        [
            (r.x.max(0.0) as usize).min(self.dims[0] - 1),
            (r.y.max(0.0) as usize).min(self.dims[1] - 1),
            (r.z.max(0.0) as usize).min(self.dims[2] - 1),
        ]
    }

    #[inline]
    fn cell_index(&self, x: DVec3) -> usize {
        let [a, b, c] = self.cell_coords(x);
        (c * self.dims[1] + b) * self.dims[0] + a
    }

    /// The grains in cell order: a permutation that puts spatial neighbours
    /// next to each other in memory (for [`crate::Particles::permute`]).
    pub fn cell_order(&self) -> &[u32] {
        &self.items
    }

    /// Appends to `out` every pair (i, j), i ≠ j, with centre distance below
    /// `r_i + r_j + skin`, each pair once. The order is fixed by the cell
    /// layout (deterministic for given positions).
    pub fn candidate_pairs(&self, positions: &[DVec3], radii: &[f64], out: &mut Vec<[u32; 2]>) {
        if positions.is_empty() {
            return;
        }
        let [nx, ny, nz] = self.dims;
        // 13 forward neighbours: half of the 26 around a cell
        const FORWARD: [[i64; 3]; 13] = [
            [1, 0, 0],
            [-1, 1, 0],
            [0, 1, 0],
            [1, 1, 0],
            [-1, -1, 1],
            [0, -1, 1],
            [1, -1, 1],
            [-1, 0, 1],
            [0, 0, 1],
            [1, 0, 1],
            [-1, 1, 1],
            [0, 1, 1],
            [1, 1, 1],
        ];
        let skin = self.skin;
        let near = |i: u32, j: u32| {
            let (i, j) = (i as usize, j as usize);
            let reach = radii[i] + radii[j] + skin;
            (positions[i] - positions[j]).length_squared() < reach * reach
        };
        for cz in 0..nz {
            for cy in 0..ny {
                for cx in 0..nx {
                    let c = (cz * ny + cy) * nx + cx;
                    let own = &self.items[self.cell_start[c] as usize..self.cell_start[c + 1] as usize];
                    if own.is_empty() {
                        continue;
                    }
                    for (a, &i) in own.iter().enumerate() {
                        for &j in &own[a + 1..] {
                            if near(i, j) {
                                out.push([i, j]);
                            }
                        }
                    }
                    for d in FORWARD {
                        let (x, y, z) = (cx as i64 + d[0], cy as i64 + d[1], cz as i64 + d[2]);
                        if x < 0 || y < 0 || z < 0 || x >= nx as i64 || y >= ny as i64 || z >= nz as i64 {
                            continue;
                        }
                        let o = (z as usize * ny + y as usize) * nx + x as usize;
                        let other = &self.items[self.cell_start[o] as usize..self.cell_start[o + 1] as usize];
                        for &i in own {
                            for &j in other {
                                if near(i, j) {
                                    out.push([i, j]);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_skin_is_rejected() {
        assert!(NeighbourGrid::new(-1.0).is_err());
        assert!(NeighbourGrid::new(f64::NAN).is_err());
    }

    #[test]
    fn rebuild_is_needed_only_past_half_the_skin() {
        let mut g = NeighbourGrid::new(0.2).expect("valid");
        let mut x = vec![DVec3::ZERO, DVec3::X];
        assert!(g.needs_rebuild(&x));
        g.build(&x, &[0.5, 0.5]);
        assert!(!g.needs_rebuild(&x));
        x[1].x += 0.099;
        assert!(!g.needs_rebuild(&x));
        x[1].x += 0.002;
        assert!(g.needs_rebuild(&x));
    }

    #[test]
    fn far_away_grain_is_kept_and_cells_are_bounded() {
        let mut g = NeighbourGrid::new(0.1).expect("valid");
        let x = vec![DVec3::ZERO, DVec3::new(0.5, 0.0, 0.0), DVec3::splat(1.0e6)];
        let r = [0.3; 3];
        g.build(&x, &r);
        let mut out = Vec::new();
        g.candidate_pairs(&x, &r, &mut out);
        assert_eq!(out, vec![[0, 1]]);
        assert_eq!(g.cell_order().len(), 3);
    }
}

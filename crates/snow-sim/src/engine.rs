//! Contact bookkeeping and force computation: the calculate and
//! consolidate halves of the step.
//!
//! Pairs are processed in chunks of [`CHUNK`] candidates. For each chunk the
//! touching pairs are gathered (geometry plus a compact copy of each law's
//! history), the contact model is called once per sub-law, and the history
//! is written back. With one thread the resulting pair forces are added to
//! the grains at once, in pair order. With more threads every chunk writes
//! its pair forces into a buffer, and each grain then gathers its pairs in
//! ascending pair order through an adjacency list. Both paths add the same
//! numbers in the same order to every grain, so trajectories are
//! bitwise identical for any thread count, without atomics.

use glam::DVec3;
use rayon::prelude::*;
use snow_contact::{Body, ContactGeometry, ContactModel, ContactScratch, PairForce};
use snow_core::{KinematicsMut, MaterialTable, MergeReport, MotionKind, NeighbourGrid, PairKey, PairStore, Particles, StepContext, Wall};

/// Candidate pairs per chunk.
pub const CHUNK: usize = 64;

/// What one force pass found.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForceStats {
    /// Elastic energy stored in all contacts, J.
    pub stored_energy: f64,
    /// Touching grain–grain pairs.
    pub grain_contacts: usize,
    /// Touching grain–wall pairs.
    pub wall_contacts: usize,
    /// Largest overlap / effective radius of any contact.
    pub worst_overlap: f64,
    /// Dense index of a grain in that contact.
    pub worst_grain: u32,
}

impl ForceStats {
    fn add(&mut self, c: &ChunkStats, grain: u32) {
        self.stored_energy += c.energy;
        if c.worst_ratio > self.worst_overlap {
            self.worst_overlap = c.worst_ratio;
            self.worst_grain = grain;
        }
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct ChunkStats {
    energy: f64,
    active: usize,
    worst_ratio: f64,
    worst_local: usize,
}

#[derive(Debug, Default)]
struct ChunkScratch {
    geometry: Vec<ContactGeometry>,
    local: Vec<u32>,
    normal_history: Vec<f64>,
    tangential_history: Vec<f64>,
    out: Vec<PairForce>,
    contact: ContactScratch,
}

/// History layout of one pair: the normal law's values, then the
/// tangential law's, padded to at least one value.
#[derive(Debug, Clone, Copy)]
struct Layout {
    width: usize,
    normal: usize,
    tangential: usize,
}

/// Computes one chunk of `n` candidates whose history rows are `history`.
/// `geometry_of(k)` gives the kinematics of local candidate k if it touches;
/// `sink(k, force)` receives the force of each touching candidate in order.
#[allow(clippy::too_many_arguments)]
#[inline]
fn process_chunk(
    model: &ContactModel,
    ctx: &StepContext,
    layout: Layout,
    n: usize,
    history: &mut [f64],
    geometry_of: impl Fn(usize) -> Option<ContactGeometry>,
    scratch: &mut ChunkScratch,
    mut sink: impl FnMut(usize, &PairForce),
) -> ChunkStats {
    let Layout { width, normal: wn, tangential: wt } = layout;
    scratch.geometry.clear();
    scratch.local.clear();
    scratch.normal_history.clear();
    scratch.tangential_history.clear();
    for k in 0..n {
        let row = &mut history[k * width..(k + 1) * width];
        match geometry_of(k) {
            Some(g) => {
                scratch.geometry.push(g);
                scratch.local.push(k as u32);
                scratch.normal_history.extend_from_slice(&row[..wn]);
                scratch.tangential_history.extend_from_slice(&row[wn..wn + wt]);
            }
            None => row.fill(0.0),
        }
    }
    let m = scratch.geometry.len();
    if m == 0 {
        return ChunkStats::default();
    }
    scratch.out.resize(m, PairForce::default());
    let energy = model.evaluate(
        &scratch.geometry,
        &mut scratch.normal_history,
        &mut scratch.tangential_history,
        ctx,
        &mut scratch.contact,
        &mut scratch.out,
    );
    let mut stats = ChunkStats { energy, active: m, ..ChunkStats::default() };
    for (a, &k) in scratch.local.iter().enumerate() {
        let k = k as usize;
        let row = &mut history[k * width..(k + 1) * width];
        row[..wn].copy_from_slice(&scratch.normal_history[a * wn..(a + 1) * wn]);
        row[wn..wn + wt].copy_from_slice(&scratch.tangential_history[a * wt..(a + 1) * wt]);
        let g = &scratch.geometry[a];
        let ratio = g.overlap / g.effective_radius;
        if ratio > stats.worst_ratio {
            stats.worst_ratio = ratio;
            stats.worst_local = k;
        }
        sink(k, &scratch.out[a]);
    }
    stats
}

/// Read-only view of what contact kinematics needs.
#[derive(Clone, Copy)]
struct Bodies<'a> {
    position: &'a [DVec3],
    velocity: &'a [DVec3],
    angular_velocity: &'a [DVec3],
    radius: &'a [f64],
    inv_mass: &'a [f64],
}

impl Bodies<'_> {
    #[inline(always)]
    fn get(&self, i: usize) -> Body {
        Body {
            position: self.position[i],
            velocity: self.velocity[i],
            angular_velocity: self.angular_velocity[i],
            radius: self.radius[i],
            inv_mass: self.inv_mass[i],
        }
    }

    #[inline(always)]
    fn pair(&self, i: u32, j: u32, material: u32) -> Option<ContactGeometry> {
        let (i, j) = (i as usize, j as usize);
        if self.inv_mass[i] == 0.0 && self.inv_mass[j] == 0.0 {
            return None;
        }
        ContactGeometry::sphere_sphere(&self.get(i), &self.get(j), material)
    }
}

/// The contact lists of a simulation and the buffers of the force pass.
#[derive(Debug)]
pub(crate) struct ContactEngine {
    pairs: PairStore,
    pair_material: Vec<u32>,
    walls: PairStore,
    wall_material: Vec<u32>,
    layout: Layout,
    adjacency_start: Vec<u32>,
    adjacency: Vec<u32>,
    buffer: Vec<PairForce>,
    active: Vec<u8>,
    scratch: ChunkScratch,
    candidates: Vec<[u32; 2]>,
}

impl ContactEngine {
    pub(crate) fn new(model: &ContactModel) -> Self {
        let (wn, wt) = (model.normal_history_len(), model.tangential_history_len());
        let width = (wn + wt).max(1);
        Self {
            pairs: PairStore::new(width),
            pair_material: Vec::new(),
            walls: PairStore::new(width),
            wall_material: Vec::new(),
            layout: Layout { width, normal: wn, tangential: wt },
            adjacency_start: Vec::new(),
            adjacency: Vec::new(),
            buffer: Vec::new(),
            active: Vec::new(),
            scratch: ChunkScratch::default(),
            candidates: Vec::new(),
        }
    }

    /// Grain–grain candidate pairs.
    pub(crate) fn pairs(&self) -> &PairStore {
        &self.pairs
    }

    /// Grain–wall candidate pairs (first = grain index, second = wall index).
    pub(crate) fn walls(&self) -> &PairStore {
        &self.walls
    }

    /// Refreshes the candidate lists from a freshly built grid, keeping the
    /// history of every pair that stays a candidate.
    pub(crate) fn rebuild(
        &mut self,
        particles: &Particles,
        grid: &NeighbourGrid,
        walls: &[Wall],
        materials: &MaterialTable,
    ) -> (MergeReport, MergeReport) {
        let tags = particles.tag();
        let mat = particles.material();
        self.candidates.clear();
        grid.candidate_pairs(&particles.position, particles.radius(), &mut self.candidates);
        let keyed: Vec<(PairKey, u32, u32)> = self
            .candidates
            .iter()
            .map(|&[i, j]| {
                let (a, b) = if tags[i as usize] <= tags[j as usize] { (i, j) } else { (j, i) };
                (PairKey::of_tags(tags[a as usize], tags[b as usize]), a, b)
            })
            .collect();
        let report = self.pairs.merge(&keyed);
        self.pair_material = self
            .pairs
            .first()
            .iter()
            .zip(self.pairs.second())
            .map(|(&a, &b)| materials.pair_index(mat[a as usize], mat[b as usize]))
            .collect();

        let skin = grid.skin();
        let mut wall_candidates = Vec::new();
        for (w, wall) in walls.iter().enumerate() {
            for i in 0..particles.len() {
                if particles.motion()[i] == MotionKind::Free
                    && wall.distance(particles.position[i]) < particles.radius()[i] + skin
                {
                    wall_candidates.push((PairKey::of_wall(w, tags[i]), i as u32, w as u32));
                }
            }
        }
        let wall_report = self.walls.merge(&wall_candidates);
        self.wall_material = self
            .walls
            .first()
            .iter()
            .zip(self.walls.second())
            .map(|(&i, &w)| materials.pair_index(mat[i as usize], walls[w as usize].material))
            .collect();

        // adjacency: for each grain its pairs in ascending order, low bit = side
        let n = particles.len();
        self.adjacency_start.clear();
        self.adjacency_start.resize(n + 1, 0);
        for (&a, &b) in self.pairs.first().iter().zip(self.pairs.second()) {
            self.adjacency_start[a as usize + 1] += 1;
            self.adjacency_start[b as usize + 1] += 1;
        }
        for p in 0..n {
            self.adjacency_start[p + 1] += self.adjacency_start[p];
        }
        let mut fill = self.adjacency_start[..n].to_vec();
        self.adjacency.clear();
        self.adjacency.resize(2 * self.pairs.len(), 0);
        for (k, (&a, &b)) in self.pairs.first().iter().zip(self.pairs.second()).enumerate() {
            self.adjacency[fill[a as usize] as usize] = (k as u32) << 1;
            fill[a as usize] += 1;
            self.adjacency[fill[b as usize] as usize] = ((k as u32) << 1) | 1;
            fill[b as usize] += 1;
        }
        self.buffer.resize(self.pairs.len(), PairForce::default());
        self.active.resize(self.pairs.len(), 0);
        (report, wall_report)
    }

    /// Adds all contact forces and torques to the grains (whose force and
    /// torque must hold the external loads already) and the wall reactions
    /// to `wall_force`.
    pub(crate) fn compute(
        &mut self,
        model: &ContactModel,
        ctx: &StepContext,
        particles: &mut Particles,
        walls: &[Wall],
        wall_force: &mut [DVec3],
    ) -> ForceStats {
        let KinematicsMut { position, velocity, angular_velocity, force, torque, radius, inv_mass, .. } =
            particles.kinematics_mut();
        let bodies = Bodies { position, velocity, angular_velocity, radius, inv_mass };
        let layout = self.layout;
        let chunk_rows = CHUNK * layout.width;
        let mut stats = ForceStats::default();
        let (_, first, second, history) = self.pairs.split_mut();
        let material = &self.pair_material;
        let threads = rayon::current_num_threads();

        if threads <= 1 {
            for (c, h) in history.chunks_mut(chunk_rows).enumerate() {
                let base = c * CHUNK;
                let n = h.len() / layout.width;
                let s = process_chunk(
                    model,
                    ctx,
                    layout,
                    n,
                    h,
                    |k| bodies.pair(first[base + k], second[base + k], material[base + k]),
                    &mut self.scratch,
                    |k, pf| {
                        let (i, j) = (first[base + k] as usize, second[base + k] as usize);
                        force[i] -= pf.force;
                        force[j] += pf.force;
                        torque[i] += pf.torque_first;
                        torque[j] += pf.torque_second;
                    },
                );
                stats.grain_contacts += s.active;
                stats.add(&s, first[base + s.worst_local]);
            }
        } else {
            let chunk_stats: Vec<ChunkStats> = history
                .par_chunks_mut(chunk_rows)
                .zip(self.buffer.par_chunks_mut(CHUNK))
                .zip(self.active.par_chunks_mut(CHUNK))
                .enumerate()
                .map_init(ChunkScratch::default, |scratch, (c, ((h, buf), act))| {
                    let base = c * CHUNK;
                    act.fill(0);
                    process_chunk(
                        model,
                        ctx,
                        layout,
                        buf.len(),
                        h,
                        |k| bodies.pair(first[base + k], second[base + k], material[base + k]),
                        scratch,
                        |k, pf| {
                            buf[k] = *pf;
                            act[k] = 1;
                        },
                    )
                })
                .collect();
            for (c, s) in chunk_stats.iter().enumerate() {
                stats.grain_contacts += s.active;
                stats.add(s, first[(c * CHUNK + s.worst_local).min(first.len().saturating_sub(1))]);
            }
            let (start, adjacency, buffer, active) =
                (&self.adjacency_start, &self.adjacency, &self.buffer, &self.active);
            force.par_iter_mut().zip(torque.par_iter_mut()).enumerate().with_min_len(256).for_each(|(p, (f, t))| {
                for &e in &adjacency[start[p] as usize..start[p + 1] as usize] {
                    let k = (e >> 1) as usize;
                    if active[k] == 0 {
                        continue;
                    }
                    let pf = &buffer[k];
                    if e & 1 == 0 {
                        *f -= pf.force;
                        *t += pf.torque_first;
                    } else {
                        *f += pf.force;
                        *t += pf.torque_second;
                    }
                }
            });
        }

        // walls: few contacts, always in store order on this thread
        let (_, grains, wall_of, history) = self.walls.split_mut();
        let material = &self.wall_material;
        for (c, h) in history.chunks_mut(chunk_rows).enumerate() {
            let base = c * CHUNK;
            let n = h.len() / layout.width;
            let s = process_chunk(
                model,
                ctx,
                layout,
                n,
                h,
                |k| {
                    let i = grains[base + k] as usize;
                    ContactGeometry::sphere_wall(&bodies.get(i), &walls[wall_of[base + k] as usize], material[base + k])
                },
                &mut self.scratch,
                |k, pf| {
                    let i = grains[base + k] as usize;
                    force[i] -= pf.force;
                    torque[i] += pf.torque_first;
                    wall_force[wall_of[base + k] as usize] += pf.force;
                },
            );
            stats.wall_contacts += s.active;
            if s.active > 0 {
                stats.add(&s, grains[base + s.worst_local]);
            }
        }
        stats
    }
}

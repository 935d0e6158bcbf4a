//! Chunks of contacts as structures of arrays, for vectorised contact laws.
//!
//! The engine hands a law up to [`BATCH`] touching contacts at once: their
//! kinematics as one `f64` array per component ([`GeometryBatch`]), their
//! history as one array per history field, and takes the results back the
//! same way ([`NormalBatch`], [`TangentialBatch`]). Contact `k` of a batch is
//! lane `k` of every array. Plain arrays let the compiler run the
//! arithmetic of several contacts per instruction; a law that only
//! implements the per-contact method gets a provided batch method that
//! calls it lane by lane ([`for_each_lane`]).

use glam::DVec3;

use crate::geometry::ContactGeometry;
use crate::law::{NormalForce, PairForce, TangentialForce};

/// Contacts per batch.
pub const BATCH: usize = 64;

/// One value per contact of a batch (lane `k` is contact `k`).
pub type Lanes = [f64; BATCH];

/// Three components of a vector per contact: `v[0][k], v[1][k], v[2][k]`.
pub type VectorLanes = [Lanes; 3];

#[inline(always)]
fn get3(v: &VectorLanes, k: usize) -> DVec3 {
    DVec3::new(v[0][k], v[1][k], v[2][k])
}

#[inline(always)]
fn set3(v: &mut VectorLanes, k: usize, x: DVec3) {
    v[0][k] = x.x;
    v[1][k] = x.y;
    v[2][k] = x.z;
}

/// Kinematics of up to [`BATCH`] touching contacts, one array per
/// component of [`ContactGeometry`] (same fields, same units).
#[derive(Debug, Clone)]
pub struct GeometryBatch {
    len: usize,
    /// Unit normal from i to j.
    pub normal: VectorLanes,
    /// Overlap δ, m.
    pub overlap: Lanes,
    /// Distances from the centres of i and j to the contact point, m.
    pub lever: [Lanes; 2],
    /// Rate of growth of the overlap, m/s.
    pub approach_velocity: Lanes,
    /// Tangential velocity of j relative to i at the contact point, m/s.
    pub tangential_velocity: VectorLanes,
    /// Effective radius R*, m.
    pub effective_radius: Lanes,
    /// Effective mass m*, kg.
    pub effective_mass: Lanes,
    /// Index of the material pair.
    pub material_pair: [u32; BATCH],
}

impl Default for GeometryBatch {
    fn default() -> Self {
        let z = [0.0; BATCH];
        Self {
            len: 0,
            normal: [z; 3],
            overlap: z,
            lever: [z; 2],
            approach_velocity: z,
            tangential_velocity: [z; 3],
            effective_radius: z,
            effective_mass: z,
            material_pair: [0; BATCH],
        }
    }
}

impl GeometryBatch {
    /// An empty batch.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of contacts in the batch (at most [`BATCH`]).
    #[inline(always)]
    pub fn len(&self) -> usize {
        // never above BATCH; saying so lets loops to len() index unchecked
        self.len.min(BATCH)
    }

    /// True if the batch is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Sets the number of contacts (at most [`BATCH`]).
    #[inline(always)]
    pub fn set_len(&mut self, len: usize) {
        self.len = len.min(BATCH);
    }

    /// Writes contact `k` (`k < BATCH`) without changing the length.
    #[inline(always)]
    pub fn write(&mut self, k: usize, g: &ContactGeometry) {
        set3(&mut self.normal, k, g.normal);
        self.overlap[k] = g.overlap;
        self.lever[0][k] = g.lever[0];
        self.lever[1][k] = g.lever[1];
        self.approach_velocity[k] = g.approach_velocity;
        set3(&mut self.tangential_velocity, k, g.tangential_velocity);
        self.effective_radius[k] = g.effective_radius;
        self.effective_mass[k] = g.effective_mass;
        self.material_pair[k] = g.material_pair;
    }

    /// Sets contact `k` (`k < BATCH`), growing the batch to hold it.
    pub fn set(&mut self, k: usize, g: &ContactGeometry) {
        self.write(k, g);
        self.len = self.len.max(k + 1);
    }

    /// Builds a batch of the given contacts (at most [`BATCH`]; the rest
    /// are left out).
    pub fn from_contacts(contacts: &[ContactGeometry]) -> Self {
        let mut b = Self::new();
        for (k, g) in contacts.iter().take(BATCH).enumerate() {
            b.set(k, g);
        }
        b
    }

    /// The kinematics of contact `k`.
    #[inline(always)]
    pub fn get(&self, k: usize) -> ContactGeometry {
        ContactGeometry {
            normal: get3(&self.normal, k),
            overlap: self.overlap[k],
            lever: [self.lever[0][k], self.lever[1][k]],
            approach_velocity: self.approach_velocity[k],
            tangential_velocity: get3(&self.tangential_velocity, k),
            effective_radius: self.effective_radius[k],
            effective_mass: self.effective_mass[k],
            material_pair: self.material_pair[k],
        }
    }

    /// Normal of contact `k`.
    #[inline(always)]
    pub fn normal_of(&self, k: usize) -> DVec3 {
        get3(&self.normal, k)
    }

    /// Tangential velocity of contact `k`, m/s.
    #[inline(always)]
    pub fn tangential_velocity_of(&self, k: usize) -> DVec3 {
        get3(&self.tangential_velocity, k)
    }
}

/// What a normal law returns for a batch: the fields of [`NormalForce`],
/// one array each.
#[derive(Debug, Clone)]
pub struct NormalBatch {
    /// Normal force on j along the normal, N.
    pub force: Lanes,
    /// Tangent stiffness dF/dδ, N/m.
    pub stiffness: Lanes,
    /// Elastic energy stored, J.
    pub energy: Lanes,
}

impl Default for NormalBatch {
    fn default() -> Self {
        Self {
            force: [0.0; BATCH],
            stiffness: [0.0; BATCH],
            energy: [0.0; BATCH],
        }
    }
}

impl NormalBatch {
    /// Result of contact `k`.
    #[inline(always)]
    pub fn get(&self, k: usize) -> NormalForce {
        NormalForce {
            force: self.force[k],
            stiffness: self.stiffness[k],
            energy: self.energy[k],
        }
    }

    /// Sets the result of contact `k`.
    #[inline(always)]
    pub fn set(&mut self, k: usize, f: &NormalForce) {
        self.force[k] = f.force;
        self.stiffness[k] = f.stiffness;
        self.energy[k] = f.energy;
    }

    /// Sets the results of contacts `0..n` to `law(k)`, and their
    /// energies only if `energy` (else they stay as they were, and a law
    /// inlined here does not compute them; see [`StepContext::energy`]).
    ///
    /// [`StepContext::energy`]: snow_core::StepContext::energy
    #[inline(always)]
    pub fn fill(&mut self, n: usize, energy: bool, mut law: impl FnMut(usize) -> NormalForce) {
        if energy {
            for k in 0..n {
                self.set(k, &law(k));
            }
        } else {
            for k in 0..n {
                self.set_without_energy(k, &law(k));
            }
        }
    }

    /// Sets the result of contact `k` but its energy.
    #[inline(always)]
    pub fn set_without_energy(&mut self, k: usize, f: &NormalForce) {
        self.force[k] = f.force;
        self.stiffness[k] = f.stiffness;
    }
}

/// What a tangential law returns for a batch: the fields of
/// [`TangentialForce`], one array each.
#[derive(Debug, Clone)]
pub struct TangentialBatch {
    /// Tangential force on j, N.
    pub force: VectorLanes,
    /// Elastic energy stored, J.
    pub energy: Lanes,
    /// True where the contact slides.
    pub sliding: [bool; BATCH],
}

impl Default for TangentialBatch {
    fn default() -> Self {
        Self {
            force: [[0.0; BATCH]; 3],
            energy: [0.0; BATCH],
            sliding: [false; BATCH],
        }
    }
}

impl TangentialBatch {
    /// Result of contact `k`.
    #[inline(always)]
    pub fn get(&self, k: usize) -> TangentialForce {
        TangentialForce {
            force: get3(&self.force, k),
            energy: self.energy[k],
            sliding: self.sliding[k],
        }
    }

    /// Sets the results of contacts `0..n` to `law(k)`, and their
    /// energies only if `energy` (as [`NormalBatch::fill`]).
    #[inline(always)]
    pub fn fill(&mut self, n: usize, energy: bool, mut law: impl FnMut(usize) -> TangentialForce) {
        if energy {
            for k in 0..n {
                self.set(k, &law(k));
            }
        } else {
            for k in 0..n {
                self.set_without_energy(k, &law(k));
            }
        }
    }

    /// Sets the result of contact `k` but its energy (see
    /// [`NormalBatch::fill`]).
    #[inline(always)]
    pub fn set_without_energy(&mut self, k: usize, f: &TangentialForce) {
        set3(&mut self.force, k, f.force);
        self.sliding[k] = f.sliding;
    }

    /// Sets the result of contact `k`.
    #[inline(always)]
    pub fn set(&mut self, k: usize, f: &TangentialForce) {
        set3(&mut self.force, k, f.force);
        self.energy[k] = f.energy;
        self.sliding[k] = f.sliding;
    }
}

/// Forces and torques of a batch of contacts: the fields of
/// [`PairForce`], one array per component
/// ([`BatchForces::pair_forces`](crate::BatchForces::pair_forces)).
#[derive(Debug, Clone)]
pub struct PairForceBatch {
    /// Force on j, N (its opposite acts on i).
    pub force: VectorLanes,
    /// Torque on i about its centre, N m.
    pub torque_first: VectorLanes,
    /// Torque on j about its centre, N m.
    pub torque_second: VectorLanes,
}

impl Default for PairForceBatch {
    fn default() -> Self {
        let z = [[0.0; BATCH]; 3];
        Self {
            force: z,
            torque_first: z,
            torque_second: z,
        }
    }
}

impl PairForceBatch {
    /// Force and torques of contact `k`.
    #[inline(always)]
    pub fn get(&self, k: usize) -> PairForce {
        PairForce {
            force: get3(&self.force, k),
            torque_first: get3(&self.torque_first, k),
            torque_second: get3(&self.torque_second, k),
        }
    }

    /// Sets contact `k`.
    #[inline(always)]
    pub fn set(&mut self, k: usize, f: &PairForce) {
        set3(&mut self.force, k, f.force);
        set3(&mut self.torque_first, k, f.torque_first);
        set3(&mut self.torque_second, k, f.torque_second);
    }
}

/// History values per contact that [`for_each_lane`] keeps on the stack
/// (wider histories use one heap buffer per call).
const STACK_HISTORY: usize = 16;

/// Calls `f(k, row)` for each of the first `len` contacts, `row` holding
/// contact k's history (one value per field of `history`, which has one
/// array per field), and writes the row back. This is how a law's
/// per-contact method serves a batch.
pub fn for_each_lane(len: usize, history: &mut [Lanes], mut f: impl FnMut(usize, &mut [f64])) {
    let width = history.len();
    let mut stack = [0.0; STACK_HISTORY];
    let mut heap = Vec::new();
    let row: &mut [f64] = if width <= STACK_HISTORY {
        &mut stack[..width]
    } else {
        heap.resize(width, 0.0);
        &mut heap
    };
    for k in 0..len.min(BATCH) {
        for (r, h) in row.iter_mut().zip(history.iter()) {
            *r = h[k];
        }
        f(k, row);
        for (r, h) in row.iter().zip(history.iter_mut()) {
            h[k] = *r;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_round_trip() {
        let g = ContactGeometry {
            normal: DVec3::new(0.0, 0.6, 0.8),
            overlap: 1e-5,
            lever: [0.4, 0.5],
            approach_velocity: -0.1,
            tangential_velocity: DVec3::new(0.3, -0.2, 0.1),
            effective_radius: 0.25,
            effective_mass: 2.0,
            material_pair: 3,
        };
        let mut b = GeometryBatch::new();
        b.set(5, &g);
        assert_eq!(b.len(), 6);
        assert_eq!(b.get(5), g);
        let mut n = NormalBatch::default();
        let nf = NormalForce {
            force: 1.0,
            stiffness: 2.0,
            energy: 3.0,
        };
        n.set(7, &nf);
        assert_eq!(n.get(7), nf);
        let mut t = TangentialBatch::default();
        let tf = TangentialForce {
            force: DVec3::new(1.0, 2.0, 3.0),
            energy: 4.0,
            sliding: true,
        };
        t.set(63, &tf);
        assert_eq!(t.get(63), tf);
        let mut p = PairForceBatch::default();
        let pf = PairForce {
            force: DVec3::new(1.0, 2.0, 3.0),
            torque_first: DVec3::new(4.0, 5.0, 6.0),
            torque_second: DVec3::new(7.0, 8.0, 9.0),
        };
        p.set(2, &pf);
        assert_eq!(p.get(2), pf);
    }

    #[test]
    fn each_lane_sees_and_keeps_its_own_row() {
        for width in [0, 3, STACK_HISTORY + 2] {
            let mut h = vec![[0.0; BATCH]; width];
            for (f, lanes) in h.iter_mut().enumerate() {
                for (k, v) in lanes.iter_mut().enumerate() {
                    *v = (100 * f + k) as f64;
                }
            }
            let mut seen = 0;
            for_each_lane(10, &mut h, |k, row| {
                assert_eq!(row.len(), width);
                for (f, r) in row.iter_mut().enumerate() {
                    assert_eq!(*r, (100 * f + k) as f64);
                    *r = -*r;
                }
                seen += 1;
            });
            assert_eq!(seen, 10);
            for (f, lanes) in h.iter().enumerate() {
                assert_eq!(lanes[9], -((100 * f + 9) as f64));
                assert_eq!(lanes[10], (100 * f + 10) as f64);
            }
        }
    }
}

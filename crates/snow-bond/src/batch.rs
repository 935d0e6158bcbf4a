//! Chunks of bonds as structures of arrays, for vectorised bond laws.
//!
//! A bond pass hands a law up to [`BATCH`] bonds at once: the kinematics of
//! their grains as one `f64` array per component ([`KinematicsBatch`]),
//! and takes their loads back the same way ([`ForceBatch`]). Plain arrays
//! let the compiler run the arithmetic of several bonds per instruction.
//! [`measure`] computes the deformation of every bond of a chunk; it is the
//! one implementation behind [`crate::Bond::deformation`] too.

use glam::{DQuat, DVec3};

use crate::bond::Bond;
use crate::kinematics::{
    angle_over_sine, shortest_rotation, twice_atan, twist_angle, BondDeformation, BondEnd, BondKinematics,
};
use crate::law::{BondForce, BondLoad};

/// Bonds per chunk of a bond pass.
pub const BATCH: usize = 64;

/// Kinematics of up to `N` bonds, one array per component.
#[derive(Debug, Clone)]
pub struct KinematicsBatch<const N: usize = BATCH> {
    len: usize,
    /// Position of grain i (x, y, z), m.
    pub xi: [[f64; N]; 3],
    /// Position of grain j, m.
    pub xj: [[f64; N]; 3],
    /// Orientation of grain i (x, y, z, w).
    pub qi: [[f64; N]; 4],
    /// Orientation of grain j.
    pub qj: [[f64; N]; 4],
    /// Velocity of grain i, m/s.
    pub vi: [[f64; N]; 3],
    /// Velocity of grain j, m/s.
    pub vj: [[f64; N]; 3],
    /// Angular velocity of grain i, rad/s.
    pub wi: [[f64; N]; 3],
    /// Angular velocity of grain j, rad/s.
    pub wj: [[f64; N]; 3],
}

impl<const N: usize> Default for KinematicsBatch<N> {
    fn default() -> Self {
        let z3 = [[0.0; N]; 3];
        let q = [[0.0; N], [0.0; N], [0.0; N], [1.0; N]];
        Self {
            len: 0,
            xi: z3,
            xj: z3,
            qi: q,
            qj: q,
            vi: z3,
            vj: z3,
            wi: z3,
            wj: z3,
        }
    }
}

impl<const N: usize> KinematicsBatch<N> {
    /// An empty batch.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of bonds in the batch.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if the batch is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Sets the number of bonds (at most `N`).
    pub fn set_len(&mut self, len: usize) {
        self.len = len.min(N);
    }

    /// Sets the state of grain i of bond `k`; `velocities` false leaves
    /// velocities untouched.
    #[inline(always)]
    pub fn set_i(&mut self, k: usize, e: &BondEnd, velocities: bool) {
        set_end(&mut self.xi, &mut self.qi, &mut self.vi, &mut self.wi, k, e, velocities);
    }

    /// Sets the state of grain j of bond `k`.
    #[inline(always)]
    pub fn set_j(&mut self, k: usize, e: &BondEnd, velocities: bool) {
        set_end(&mut self.xj, &mut self.qj, &mut self.vj, &mut self.wj, k, e, velocities);
    }

    /// Sets bond `k` (growing the batch to hold it).
    pub fn set(&mut self, k: usize, kin: &BondKinematics) {
        self.set_i(k, &kin.i, true);
        self.set_j(k, &kin.j, true);
        self.len = self.len.max(k + 1);
    }

    /// The kinematics of bond `k`.
    pub fn get(&self, k: usize) -> BondKinematics {
        let v = |a: &[[f64; N]; 3]| DVec3::new(a[0][k], a[1][k], a[2][k]);
        let q = |a: &[[f64; N]; 4]| DQuat::from_xyzw(a[0][k], a[1][k], a[2][k], a[3][k]);
        BondKinematics {
            i: BondEnd {
                position: v(&self.xi),
                orientation: q(&self.qi),
                velocity: v(&self.vi),
                angular_velocity: v(&self.wi),
            },
            j: BondEnd {
                position: v(&self.xj),
                orientation: q(&self.qj),
                velocity: v(&self.vj),
                angular_velocity: v(&self.wj),
            },
        }
    }
}

#[inline(always)]
fn set3<const N: usize>(a: &mut [[f64; N]; 3], k: usize, v: DVec3) {
    a[0][k] = v.x;
    a[1][k] = v.y;
    a[2][k] = v.z;
}

#[inline(always)]
fn set_end<const N: usize>(
    x: &mut [[f64; N]; 3],
    q: &mut [[f64; N]; 4],
    v: &mut [[f64; N]; 3],
    w: &mut [[f64; N]; 3],
    k: usize,
    e: &BondEnd,
    velocities: bool,
) {
    set3(x, k, e.position);
    q[0][k] = e.orientation.x;
    q[1][k] = e.orientation.y;
    q[2][k] = e.orientation.z;
    q[3][k] = e.orientation.w;
    if velocities {
        set3(v, k, e.velocity);
        set3(w, k, e.angular_velocity);
    }
}

/// Loads of up to `N` bonds, one array per component (see [`BondForce`]).
#[derive(Debug, Clone)]
pub struct ForceBatch<const N: usize = BATCH> {
    /// Force on grain j, N.
    pub force: [[f64; N]; 3],
    /// Moment on grain i, N m.
    pub torque_i: [[f64; N]; 3],
    /// Moment on grain j, N m.
    pub torque_j: [[f64; N]; 3],
    /// Stored elastic energy, J.
    pub energy: [f64; N],
    /// Axial force (tension positive), N.
    pub axial: [f64; N],
    /// Shear force magnitude, N.
    pub shear: [f64; N],
    /// Bending moment magnitude, N m.
    pub bending: [f64; N],
    /// Twisting moment magnitude, N m.
    pub twisting: [f64; N],
}

impl<const N: usize> Default for ForceBatch<N> {
    fn default() -> Self {
        Self {
            force: [[0.0; N]; 3],
            torque_i: [[0.0; N]; 3],
            torque_j: [[0.0; N]; 3],
            energy: [0.0; N],
            axial: [0.0; N],
            shear: [0.0; N],
            bending: [0.0; N],
            twisting: [0.0; N],
        }
    }
}

impl<const N: usize> ForceBatch<N> {
    /// The loads of bond `k`.
    #[inline(always)]
    pub fn get(&self, k: usize) -> BondForce {
        let v = |a: &[[f64; N]; 3]| DVec3::new(a[0][k], a[1][k], a[2][k]);
        BondForce {
            force: v(&self.force),
            torque_i: v(&self.torque_i),
            torque_j: v(&self.torque_j),
            energy: self.energy[k],
            load: self.load(k),
        }
    }

    /// The load of bond `k` in the bond frame.
    #[inline(always)]
    pub fn load(&self, k: usize) -> BondLoad {
        BondLoad {
            axial: self.axial[k],
            shear: self.shear[k],
            bending: self.bending[k],
            twisting: self.twisting[k],
        }
    }

    /// Sets bond `k`.
    pub fn set(&mut self, k: usize, f: &BondForce) {
        set3(&mut self.force, k, f.force);
        set3(&mut self.torque_i, k, f.torque_i);
        set3(&mut self.torque_j, k, f.torque_j);
        self.energy[k] = f.energy;
        self.axial[k] = f.load.axial;
        self.shear[k] = f.load.shear;
        self.bending[k] = f.load.bending;
        self.twisting[k] = f.load.twisting;
    }
}

/// Deformations of up to `N` bonds (see [`BondDeformation`]).
#[derive(Debug, Clone)]
pub struct DeformationBatch<const N: usize = BATCH> {
    /// Unit axis i → j.
    pub axis: [[f64; N]; 3],
    /// Centre distance, m.
    pub length: [f64; N],
    /// 1 / centre distance, 1/m.
    pub inv_length: [f64; N],
    /// Current minus rest length, m.
    pub stretch: [f64; N],
    /// Bending rotation of grain i, rad.
    pub bend_i: [[f64; N]; 3],
    /// Bending rotation of grain j, rad.
    pub bend_j: [[f64; N]; 3],
    /// Twist of j relative to i, rad.
    pub twist: [f64; N],
}

impl<const N: usize> Default for DeformationBatch<N> {
    fn default() -> Self {
        Self {
            axis: [[0.0; N]; 3],
            length: [0.0; N],
            inv_length: [0.0; N],
            stretch: [0.0; N],
            bend_i: [[0.0; N]; 3],
            bend_j: [[0.0; N]; 3],
            twist: [0.0; N],
        }
    }
}

impl<const N: usize> DeformationBatch<N> {
    /// The deformation of bond `k`.
    pub fn get(&self, k: usize) -> BondDeformation {
        let v = |a: &[[f64; N]; 3]| DVec3::new(a[0][k], a[1][k], a[2][k]);
        BondDeformation {
            axis: v(&self.axis),
            length: self.length[k],
            stretch: self.stretch[k],
            bend_i: v(&self.bend_i),
            bend_j: v(&self.bend_j),
            twist: self.twist[k],
        }
    }
}

/// Rotates `a` by the unit quaternion (x, y, z, w): a + w t + u × t with
/// t = 2 u × a.
#[inline(always)]
fn rotate(q: [f64; 4], a: [f64; 3]) -> [f64; 3] {
    let [x, y, z, w] = q;
    let t = [
        2.0 * (y * a[2] - z * a[1]),
        2.0 * (z * a[0] - x * a[2]),
        2.0 * (x * a[1] - y * a[0]),
    ];
    [
        a[0] + w * t[0] + (y * t[2] - z * t[1]),
        a[1] + w * t[1] + (z * t[0] - x * t[2]),
        a[2] + w * t[2] + (x * t[1] - y * t[0]),
    ]
}

/// Hamilton product a b of quaternions (x, y, z, w).
#[inline(always)]
fn product(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[3] * b[0] + b[3] * a[0] + (a[1] * b[2] - a[2] * b[1]),
        a[3] * b[1] + b[3] * a[1] + (a[2] * b[0] - a[0] * b[2]),
        a[3] * b[2] + b[3] * a[2] + (a[0] * b[1] - a[1] * b[0]),
        a[3] * b[3] - (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]),
    ]
}

/// Bending rotation (n × e) θ/sin θ by its small-angle series, and whether
/// the series is valid here.
#[inline(always)]
fn bend_series(n: [f64; 3], e: [f64; 3]) -> ([f64; 3], bool) {
    let r = [
        n[1] * e[2] - n[2] * e[1],
        n[2] * e[0] - n[0] * e[2],
        n[0] * e[1] - n[1] * e[0],
    ];
    let s2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    let cos = n[0] * e[0] + n[1] * e[1] + n[2] * e[2];
    let scale = angle_over_sine(s2);
    ([r[0] * scale, r[1] * scale, r[2] * scale], (s2 < 0.0025) & (cos > 0.0))
}

/// Deformations of `bonds` (at most `N`) in the states `k`: the one
/// implementation of the bond deformation measure.
///
/// The arithmetic runs in straight lines over all bonds (small-angle series
/// for bending and twist); the few bonds beyond the series' range are then
/// redone exactly.
#[allow(clippy::needless_range_loop)] // index loops over parallel arrays vectorise
pub fn measure<const N: usize>(bonds: &[Bond], k: &KinematicsBatch<N>, out: &mut DeformationBatch<N>) {
    let n = bonds.len().min(N).min(k.len());
    // the bonds' rest data as arrays, so that the main loop reads arrays only
    let mut ai = [[0.0; N]; 3];
    let mut c = [[0.0; N]; 4];
    let mut rest = [0.0; N];
    for (b, bond) in bonds.iter().take(n).enumerate() {
        // scalar loads: vectorised, this transpose becomes gather
        // instructions, which cost more than the whole kernel saves
        let bond = std::hint::black_box(bond);
        let a = bond.attachment_i();
        let q = bond.reference_twist();
        for (d, v) in [a.x, a.y, a.z].into_iter().enumerate() {
            ai[d][b] = v;
        }
        for (d, v) in [q.x, q.y, q.z, q.w].into_iter().enumerate() {
            c[d][b] = v;
        }
        rest[b] = bond.rest_length();
    }
    let mut exact = [false; N];
    for b in 0..n {
        let d = [
            k.xj[0][b] - k.xi[0][b],
            k.xj[1][b] - k.xi[1][b],
            k.xj[2][b] - k.xi[2][b],
        ];
        let length = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let inv = 1.0 / length;
        let axis = [d[0] * inv, d[1] * inv, d[2] * inv];
        let qi = [k.qi[0][b], k.qi[1][b], k.qi[2][b], k.qi[3][b]];
        let qj = [k.qj[0][b], k.qj[1][b], k.qj[2][b], k.qj[3][b]];
        let a_i = [ai[0][b], ai[1][b], ai[2][b]];
        let c_b = [c[0][b], c[1][b], c[2][b], c[3][b]];
        // aⱼ = c aᵢ
        let a_j = rotate(c_b, a_i);
        let (bend_i, ok_i) = bend_series(axis, rotate(qi, a_i));
        let (bend_j, ok_j) = bend_series(axis, rotate(qj, a_j));
        // twist: relative rotation qᵢ⁻¹ qⱼ q₀ⱼ⁻¹ q₀ᵢ about the body axis aᵢ
        let rel = product(product([-qi[0], -qi[1], -qi[2], qi[3]], qj), c_b);
        let x = rel[0] * a_i[0] + rel[1] * a_i[1] + rel[2] * a_i[2];
        let sign = if rel[3] < 0.0 { -1.0 } else { 1.0 };
        let (x, w) = (sign * x, sign * rel[3]);
        out.twist[b] = twice_atan(x / w);
        for a in 0..3 {
            out.bend_i[a][b] = bend_i[a];
            out.bend_j[a][b] = bend_j[a];
            out.axis[a][b] = axis[a];
        }
        out.length[b] = length;
        out.inv_length[b] = inv;
        out.stretch[b] = length - rest[b];
        exact[b] = !(ok_i & ok_j & (x.abs() < 1e-2 * w));
    }
    for b in (0..n).filter(|&b| exact[b]) {
        let (bond, kin) = (&bonds[b], k.get(b));
        let [ai, aj] = bond.attachment();
        let axis = DVec3::new(out.axis[0][b], out.axis[1][b], out.axis[2][b]);
        let bend_i = shortest_rotation(axis, kin.i.orientation * ai);
        let bend_j = shortest_rotation(axis, kin.j.orientation * aj);
        let rel = kin.i.orientation.inverse() * kin.j.orientation * bond.reference_twist();
        out.twist[b] = twist_angle(rel, ai);
        for c in 0..3 {
            out.bend_i[c][b] = bend_i[c];
            out.bend_j[c][b] = bend_j[c];
        }
    }
}

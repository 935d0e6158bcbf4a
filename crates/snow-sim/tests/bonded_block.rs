//! A disordered bonded block in uniaxial compression: linear at small
//! strain, with a Young's modulus reported against the Voigt (affine)
//! estimate of the same bond network.

mod common;
use common::*;

use snow_bond::{BeamBond, BondModel};
use snow_core::ParticleTag;
use snow_integrate::LocalDamping;
use snow_sim::{Simulation, SimulationBuilder};

const R: f64 = 0.5e-3;
const RB: f64 = 0.4 * R;
const GAP: f64 = 1.1;

/// Affine (Voigt) stiffness of a bond network in a volume `volume`: each
/// bond of direction n and length L strained affinely by ε, with its grains
/// not rotating, carries f = k_n L (n·εn) n + k_s L (εn − (n·εn) n), and
/// σ = (1/V) Σ L n ⊗ f. Returns the 6×6 matrix (Voigt notation, engineering
/// shear strains).
fn voigt_stiffness(bonds: &[(DVec3, f64, f64, f64)], volume: f64) -> [[f64; 6]; 6] {
    let pairs = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)];
    let mut c = [[0.0; 6]; 6];
    for (col, &(a, b)) in pairs.iter().enumerate() {
        let mut eps = [[0.0; 3]; 3];
        if a == b {
            eps[a][b] = 1.0;
        } else {
            eps[a][b] = 0.5;
            eps[b][a] = 0.5;
        }
        let mut sigma = [[0.0; 3]; 3];
        for &(n, l, kn, ks) in bonds {
            let nv = [n.x, n.y, n.z];
            let en: Vec<f64> = (0..3).map(|i| (0..3).map(|j| eps[i][j] * nv[j]).sum()).collect();
            let nen: f64 = (0..3).map(|i| nv[i] * en[i]).sum();
            for i in 0..3 {
                for j in 0..3 {
                    let f = kn * l * nen * nv[j] + ks * l * (en[j] - nen * nv[j]);
                    sigma[i][j] += l * nv[i] * f / volume;
                }
            }
        }
        for (row, &(i, j)) in pairs.iter().enumerate() {
            c[row][col] = 0.5 * (sigma[i][j] + sigma[j][i]);
        }
    }
    c
}

/// Young's modulus along z of a stiffness matrix: 1 / S₃₃ with S = C⁻¹.
fn young_z(c: [[f64; 6]; 6]) -> f64 {
    // solve C s = e₃ by Gauss–Jordan elimination with partial pivoting
    let mut m = [[0.0; 7]; 6];
    for i in 0..6 {
        m[i][..6].copy_from_slice(&c[i]);
        m[i][6] = if i == 2 { 1.0 } else { 0.0 };
    }
    for col in 0..6 {
        let p = (col..6)
            .max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))
            .expect("rows");
        m.swap(col, p);
        let d = m[col][col];
        for v in m[col].iter_mut() {
            *v /= d;
        }
        for r in 0..6 {
            if r != col {
                let f = m[r][col];
                let pivot = m[col];
                for (v, pv) in m[r].iter_mut().zip(pivot) {
                    *v -= f * pv;
                }
            }
        }
    }
    1.0 / m[2][6]
}

struct Block {
    sim: Simulation,
    top: Vec<ParticleTag>,
    lower: Vec<ParticleTag>,
    upper: Vec<ParticleTag>,
    area: f64,
}

fn block(n: [usize; 3]) -> Block {
    let b = LayeredBlock::new(n, R, 0.12 * R, 7);
    let sim = SimulationBuilder::new(b.particles, b.materials, bonded_contact())
        .bonds(BondModel::new(Box::new(BeamBond::ice())))
        .bond_touching(GAP, RB / R)
        .local_damping(LocalDamping::new(0.6).expect("valid"))
        .build()
        .expect("valid scene");
    Block {
        sim,
        top: b.layers[n[2] - 1].clone(),
        lower: b.layers[2].clone(),
        upper: b.layers[n[2] - 3].clone(),
        area: b.size.x * b.size.y,
    }
}

fn mean_z(sim: &Simulation, tags: &[ParticleTag]) -> f64 {
    tags.iter()
        .map(|&t| sim.particles().position[idx(sim, t.0)].z)
        .sum::<f64>()
        / tags.len() as f64
}

/// Moves the top layer down by `dz` (m) over `steps` steps, holds it for
/// `hold` steps, and returns (axial stress on the top layer, Pa; strain
/// between the two measuring layers).
fn compress(b: &mut Block, dz: f64, steps: u64, hold: u64, gauge0: f64) -> (f64, f64) {
    let v = DVec3::new(0.0, 0.0, -dz / (steps as f64 * b.sim.dt()));
    for (speed, n) in [(v, steps), (DVec3::ZERO, hold)] {
        for &t in &b.top {
            let i = idx(&b.sim, t.0);
            b.sim.particles_mut().velocity[i] = speed;
        }
        b.sim.run(n).expect("stable");
    }
    let force: f64 = b.top.iter().map(|&t| b.sim.particles().force[idx(&b.sim, t.0)].z).sum();
    let gauge = mean_z(&b.sim, &b.upper) - mean_z(&b.sim, &b.lower);
    // the grains push the top layer up: compressive stress positive
    (force / b.area, (gauge0 - gauge) / gauge0)
}

/// Disordered block of 6×6×10 grains (jitter 0.12 R, every pair closer than
/// 1.1 (r_i + r_j) bonded, r_b = 0.4 r): the modulus σ/ε measured at strains
/// 2e-5 and 4e-5 agree within 1 % (linear), and it lies below the affine
/// Voigt bound of the same network, which it must not exceed.
#[test]
fn bonded_block_is_linear_and_below_its_voigt_estimate() {
    let n = [6, 6, 10];
    let mut b = block(n);
    let law = BeamBond::ice();
    let gauge0 = mean_z(&b.sim, &b.upper) - mean_z(&b.sim, &b.lower);
    let (z_lo, z_hi) = (mean_z(&b.sim, &b.lower), mean_z(&b.sim, &b.upper));
    let p = b.sim.particles();
    let store = b.sim.bonds().expect("bonds");
    let in_gauge: Vec<(DVec3, f64, f64, f64)> = store
        .bonds()
        .iter()
        .zip(store.ends())
        .zip(store.origins())
        .filter_map(|((bond, &[i, j]), origin)| {
            let mid = 0.5 * (p.position[i as usize] + p.position[j as usize]);
            (mid.z > z_lo && mid.z < z_hi).then(|| {
                let s = law.stiffness_of(bond);
                (origin.axis, bond.rest_length(), s.axial, s.shear)
            })
        })
        .collect();
    let bonds_per_grain = 2.0 * store.len() as f64 / p.len() as f64;
    let voigt = young_z(voigt_stiffness(&in_gauge, b.area * (z_hi - z_lo)));

    let height = n[2] as f64 * 2.0 * R;
    let (s1, e1) = compress(&mut b, 2e-5 * height, 4000, 6000, gauge0);
    let (s2, e2) = compress(&mut b, 2e-5 * height, 4000, 6000, gauge0);
    let (m1, m2) = (s1 / e1, s2 / e2);
    eprintln!(
        "bonds/grain {bonds_per_grain:.2}; E at strain {e1:.2e}: {m1:.4e} Pa, at {e2:.2e}: {m2:.4e} Pa; \
         Voigt {voigt:.4e} Pa; E/E_Voigt = {:.3}",
        m2 / voigt
    );
    assert!(b.sim.ruptures().is_empty());
    assert!(rel(m2, m1) < 0.01, "not linear: {m1:e} vs {m2:e} Pa");
    assert!(
        m2 < voigt,
        "the affine estimate is an upper bound: {m2:e} vs {voigt:e} Pa"
    );
    assert!(
        m2 > 0.2 * voigt,
        "far below the affine estimate: {m2:e} vs {voigt:e} Pa"
    );
}

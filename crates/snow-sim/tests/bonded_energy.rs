//! An undamped bonded system conserves its energy: a chain of five ice
//! grains joined by beam bonds, set vibrating in every mode (random
//! velocities and spins), with no contact, gravity or damping. Velocity
//! Verlet is symplectic, so the total energy (translational and rotational
//! kinetic plus the bonds' elastic energy) oscillates within a band of
//! order (ω Δt)² about its start and does not drift (Hairer, Lubich &
//! Wanner 2006, ch. IX).

mod common;
use common::*;
use snow_bond::{BeamBond, BondModel};
use snow_core::{Material, MaterialTable, ParticleSpec, ParticleTag, Particles};
use snow_sim::{SimulationBuilder, TimeStep};

const R: f64 = 0.5e-3;

/// The chain at `safety` of the critical step, its energy sampled every
/// step over `steps` steps.
fn energies(safety: f64, steps: usize) -> Vec<f64> {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    // fixed pseudo-random velocities (m/s) and spins (rad/s)
    let kick = |k: usize, c: usize| (((k * 7 + c * 13) % 11) as f64 / 5.0 - 1.0) * 1e-3;
    for k in 0..5 {
        let v = DVec3::new(kick(k, 0), kick(k, 1), kick(k, 2));
        let w = DVec3::new(kick(k, 3), kick(k, 4), kick(k, 5)) / R;
        let spec = ParticleSpec::new(DVec3::new(2.0 * R * k as f64, 0.0, 0.0), R)
            .with_velocity(v)
            .with_angular_velocity(w);
        p.add(spec, &materials).expect("valid");
    }
    let pairs: Vec<_> = (0..4u32)
        .map(|k| (ParticleTag(k), ParticleTag(k + 1), 0.3 * R))
        .collect();
    let mut sim = SimulationBuilder::new(p, materials, bonded_contact())
        .bonds(BondModel::new(Box::new(BeamBond::ice())))
        .bond_pairs(pairs)
        .time_step(TimeStep::Auto { safety })
        .build()
        .expect("valid scene");
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        sim.step().expect("stable");
        let e = sim.energies();
        out.push(e.kinetic + e.rotational + e.stored);
    }
    out
}

/// Over 40,000 steps at 0.05 of the critical step the energy stays within
/// 1e-3 of its start (measured 3.9e-4), and the mean of the last tenth
/// differs from that of the first by less than 1e-4 (no drift; measured
/// 3.6e-6); at 0.2 the band is wider, by about (0.2/0.05)² = 16, as its
/// order says (between 4 and 64; measured 14.5).
#[test]
fn an_undamped_bonded_chain_keeps_its_energy() {
    let band = |e: &[f64]| {
        let e0 = e[0];
        e.iter().map(|x| ((x - e0) / e0).abs()).fold(0.0, f64::max)
    };
    let fine = energies(0.05, 40_000);
    let tenth = fine.len() / 10;
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let drift = ((mean(&fine[fine.len() - tenth..]) - mean(&fine[..tenth])) / fine[0]).abs();
    let coarse = energies(0.2, 10_000);
    let (b_fine, b_coarse) = (band(&fine), band(&coarse));
    eprintln!(
        "band {b_fine:.3e} at 0.05, {b_coarse:.3e} at 0.2 (ratio {:.1}); drift {drift:.3e}",
        b_coarse / b_fine
    );
    assert!(b_fine < 1e-3, "band {b_fine:e}");
    assert!(drift < 1e-4, "drift {drift:e}");
    let ratio = b_coarse / b_fine;
    assert!(ratio > 4.0 && ratio < 64.0, "band ratio {ratio}");
}

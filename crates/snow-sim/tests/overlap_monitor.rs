//! The stability monitor judges the overlap that carries force: a head-on
//! crash too fast for the contact stops the run, an overlap that a broken
//! bond leaves behind (permanent, force-free) does not.

mod common;
use common::*;
use std::f64::consts::PI;

use snow_bond::{BeamBond, BondModel, MaxStress};
use snow_core::{Material, MaterialTable, ParticleSpec, Particles};
use snow_sim::{RunError, SimulationBuilder};

const R: f64 = 0.5e-3;

/// Two free grains meeting head-on at `speed` (m/s) each, with the
/// Walton–Braun law of `bonded_contact` (K₁ = 1e5 N/m, e = 0.5); returns the
/// result of running 2,000 steps and the deepest overlap / R* seen.
fn crash(speed: f64) -> (Result<(), RunError>, f64) {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    let gap = 0.2 * R;
    for (x, v) in [(-R - gap, speed), (R + gap, -speed)] {
        let spec = ParticleSpec::new(DVec3::new(x, 0.0, 0.0), R).with_velocity(DVec3::new(v, 0.0, 0.0));
        p.add(spec, &materials).expect("valid");
    }
    let mut sim = SimulationBuilder::new(p, materials, bonded_contact())
        .build()
        .expect("valid scene");
    let mut deepest: f64 = 0.0;
    for _ in 0..2000 {
        if let Err(e) = sim.step() {
            return (Err(e), deepest);
        }
        let x = &sim.particles().position;
        deepest = deepest.max((2.0 * R - x[0].distance(x[1])) / (0.5 * R));
    }
    (Ok(()), deepest)
}

/// Closed form of the loading line: α_max = v_rel √(m*/K₁). At 2 × 30 m/s
/// it is 0.37 R*, and the run goes on; at 2 × 120 m/s it would be 1.5 R*,
/// and the monitor stops the run on the overlap within two steps of the
/// approach past 0.5 R*.
#[test]
fn a_crash_deeper_than_half_the_radius_stops_the_run() {
    let m_eff = 0.5 * Material::ICE.density * 4.0 / 3.0 * PI * R.powi(3);
    let alpha = |v: f64| 2.0 * v * (m_eff / 1.0e5).sqrt() / (0.5 * R);
    let (ok, deepest) = crash(30.0);
    eprintln!("30 m/s: deepest {deepest:.3} R*, closed form {:.3}", alpha(30.0));
    ok.expect("a crash within half the radius runs on");
    assert!(rel(deepest, alpha(30.0)) < 0.02, "{deepest} vs {}", alpha(30.0));

    let (err, deepest) = crash(120.0);
    eprintln!("120 m/s: stopped at {deepest:.3} R*, closed form {:.3}", alpha(120.0));
    assert!(alpha(120.0) > 1.0);
    match err {
        Err(RunError::Unstable(e)) => {
            assert_eq!(e.quantity, "elastic contact overlap / effective radius", "{e}");
            // found within two steps of the approach past 0.5 R*
            let per_step = 2.0 * 120.0 * e.dt / (0.5 * R);
            assert!(e.value > 0.5 && e.value < 0.5 + 2.0 * per_step, "{e}");
        }
        other => panic!("expected the overlap check to stop the run, got {other:?}"),
    }
}

/// Two grains overlapping by 0.6 R* (a neck that crept under compression)
/// whose bond breaks in torsion: the contact that takes over inherits the
/// overlap as permanent, carries no force, and 2,000 further steps run
/// without the monitor stopping them (it judged the whole overlap before).
#[test]
fn an_overlap_left_by_a_broken_bond_does_not_stop_the_run() {
    let overlap = 0.3 * R;
    let (p, materials, tag) = fixed_and(ParticleSpec::new(DVec3::new(2.0 * R - overlap, 0.0, 0.0), R));
    let rb = 0.3 * R;
    let tau_c = 0.9e6;
    let rupture = MaxStress::new(1.1e6, tau_c).expect("valid");
    let mut sim = SimulationBuilder::new(p, materials, bonded_contact())
        .bonds(BondModel::new(Box::new(BeamBond::ice())).with_rupture(Box::new(rupture)))
        .bond_touching(1.0, rb / R)
        .build()
        .expect("valid scene");
    let torque = 2.0 * tau_c * PI * rb.powi(3) / 2.0;
    sim.set_load(tag, DVec3::ZERO, DVec3::new(torque, 0.0, 0.0))
        .expect("valid");
    while sim.ruptures().is_empty() {
        sim.step().expect("stable while bonded");
        assert!(sim.time() < 1e-2, "the bond never broke");
    }
    sim.clear_loads();
    sim.run(2000).expect("a permanent overlap is no instability");
    assert_eq!(sim.force_stats().grain_contacts, 1);
    let (x, _, _) = state(&sim, 1);
    let now = (2.0 * R - x.x) / (0.5 * R);
    assert!(rel(now, 0.6) < 0.01, "the overlap stays: {now} R*");
}

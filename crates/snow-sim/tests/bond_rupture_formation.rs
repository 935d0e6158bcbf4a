//! Bonds break at their strength in tension, bending and torsion, and form
//! between grains pressed together long enough.

mod common;
use common::*;
use std::f64::consts::PI;

use snow_bond::{BeamBond, BondModel, MaxStress, RuptureMode, SustainedContact};
use snow_core::{Material, MaterialTable, MotionKind, ParticleSpec, ParticleTag, Particles};
use snow_integrate::LocalDamping;
use snow_sim::{Simulation, SimulationBuilder};

const R: f64 = 0.5e-3;
const RB: f64 = 0.3 * R;
const SIGMA_T: f64 = 1.1e6;
const TAU_C: f64 = 0.9e6;

/// Two touching grains, both moving only as prescribed, bonded with
/// strengths σ_t and τ_c; grain i gets velocity/spin `vi`/`wi`, j `vj`/`wj`.
fn driven_pair(vj: DVec3, wi: DVec3, wj: DVec3) -> Simulation {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    let specs = [
        ParticleSpec::new(DVec3::ZERO, R).with_angular_velocity(wi),
        ParticleSpec::new(DVec3::new(2.0 * R, 0.0, 0.0), R)
            .with_velocity(vj)
            .with_angular_velocity(wj),
    ];
    for s in specs {
        p.add(s.with_motion(MotionKind::Prescribed), &materials).expect("valid");
    }
    let rupture = MaxStress::new(SIGMA_T, TAU_C).expect("valid");
    SimulationBuilder::new(p, materials, bonded_contact())
        .bonds(BondModel::new(Box::new(BeamBond::ice())).with_rupture(Box::new(rupture)))
        .bond_touching(1.01, RB / R)
        .build()
        .expect("valid scene")
}

/// Runs until the bond breaks; returns the rupture event and the number of
/// steps it took.
fn run_to_rupture(sim: &mut Simulation) -> (snow_bond::RuptureEvent, usize) {
    assert_eq!(sim.bonds().expect("bonds").len(), 1);
    for step in 1..100_000 {
        sim.step().expect("stable");
        if let Some(e) = sim.ruptures().first() {
            assert_eq!(sim.bonds().expect("bonds").len(), 0, "a broken bond is removed");
            return (*e, step);
        }
    }
    panic!("the bond never broke");
}

/// Pulled apart slowly (about 7000 steps to failure), the bond breaks in
/// tension at F = σ_t A within 1e-3 (one step of ~7000 overshoots by
/// 1.4e-4); turned oppositely at both ends, in
/// bending at M = σ_t I / r_b; twisted, in shear at M = τ_c J / r_b. Each
/// breaks at the step at which the prescribed motion brings its stress to
/// the strength (stretch σ_t L / E, relative rotation σ_t L / (E r_b) or
/// τ_c L / (G r_b), all reached at 1.2 ms): within one step of it.
#[test]
fn bonds_break_at_their_strength_in_each_mode() {
    let (a, i, j) = (PI * RB * RB, PI * RB.powi(4) / 4.0, PI * RB.powi(4) / 2.0);
    let law = BeamBond::ice();
    let l = 2.0 * R;
    let time_to_break = 1.2e-3;

    let stretch = SIGMA_T * l / law.youngs_modulus();
    let mut sim = driven_pair(DVec3::new(stretch / time_to_break, 0.0, 0.0), DVec3::ZERO, DVec3::ZERO);
    let (e, steps) = run_to_rupture(&mut sim);
    assert!(steps > 5000, "loading too fast to resolve: {steps} steps");
    let on_time = |sim: &Simulation, steps: usize, mode: &str| {
        let t = steps as f64 * sim.dt();
        eprintln!("{mode}: broke at {t:e} s, the strength reached at {time_to_break:e} s");
        assert!(
            (t - time_to_break).abs() <= sim.dt(),
            "{mode}: broke at {t:e} s, not {time_to_break:e} s"
        );
    };
    on_time(&sim, steps, "tension");
    eprintln!("tension: {:e} N vs {:e} N", e.load.axial, SIGMA_T * a);
    assert_eq!(e.mode, RuptureMode::Tension);
    assert!(
        rel(e.load.axial, SIGMA_T * a) < 1e-3,
        "{:e} vs {:e}",
        e.load.axial,
        SIGMA_T * a
    );
    assert_eq!((e.grains[0], e.grains[1]), (ParticleTag(0), ParticleTag(1)));

    // pure bending: relative rotation θ = σ_t L / (E r_b) at failure
    let theta = SIGMA_T * l / (law.youngs_modulus() * RB);
    let w = DVec3::new(0.0, 0.0, 0.5 * theta / time_to_break);
    let mut sim = driven_pair(DVec3::ZERO, -w, w);
    let (e, steps) = run_to_rupture(&mut sim);
    on_time(&sim, steps, "bending");
    let want = SIGMA_T * i / RB;
    eprintln!("bending: {:e} N m vs {want:e} N m", e.load.bending);
    assert_eq!(e.mode, RuptureMode::Tension);
    assert!(rel(e.load.bending, want) < 1e-3, "{:e} vs {want:e}", e.load.bending);
    assert!(
        e.load.shear < 1e-6 * e.load.bending / l,
        "pure bending carries no shear"
    );

    let phi = TAU_C * l / (law.shear_modulus() * RB);
    let w = DVec3::new(0.5 * phi / time_to_break, 0.0, 0.0);
    let mut sim = driven_pair(DVec3::ZERO, -w, w);
    let (e, steps) = run_to_rupture(&mut sim);
    on_time(&sim, steps, "torsion");
    let want = TAU_C * j / RB;
    eprintln!("torsion: {:e} N m vs {want:e} N m", e.load.twisting);
    assert_eq!(e.mode, RuptureMode::Shear);
    assert!(rel(e.load.twisting, want) < 1e-3, "{:e} vs {want:e}", e.load.twisting);
}

/// Grain 1 pressed onto the fixed grain 0 by a constant force touches it;
/// after the formation time the pair freezes into a bond with the contact
/// radius, and the bond then holds the grain against the same force
/// reversed: tension F at a centre distance above 2R.
#[test]
fn pressed_grains_bond_after_the_formation_time_and_carry_tension() {
    let (p, materials, _) = fixed_and(ParticleSpec::new(DVec3::new(2.0 * R + 1e-7, 0.0, 0.0), R));
    let formation_time = 2e-4;
    let rule = SustainedContact::new(formation_time, 1e-6, 1.0).expect("valid");
    let mut sim = SimulationBuilder::new(p, materials, bonded_contact())
        .bonds(BondModel::new(Box::new(BeamBond::ice())).with_formation(Box::new(rule)))
        .local_damping(LocalDamping::new(0.7).expect("valid"))
        .build()
        .expect("valid scene");
    let force = 1e-2;
    let tag = ParticleTag(1);
    sim.set_load(tag, DVec3::new(-force, 0.0, 0.0), DVec3::ZERO)
        .expect("valid");
    let mut first_touch = None;
    while sim.bonds_formed() == 0 {
        sim.step().expect("stable");
        if first_touch.is_none() && sim.force_stats().grain_contacts > 0 {
            first_touch = Some(sim.time());
        }
        assert!(sim.time() < 10.0 * formation_time, "no bond formed");
    }
    let touched = first_touch.expect("the grains touched");
    // the step of first contact counts as one step of contact
    let waited = sim.time() - touched + sim.dt();
    assert!(
        waited >= formation_time * (1.0 - 1e-9) && waited < formation_time + 2.0 * sim.dt(),
        "bonded after {waited:e} s of contact, formation time {formation_time:e} s"
    );
    let bond = sim.bonds().expect("bonds").bonds()[0];
    assert!(
        bond.radius() > 0.0 && bond.radius() < 0.1 * R,
        "neck radius {:e} m",
        bond.radius()
    );
    // settle under compression, then pull
    sim.run(20_000).expect("stable");
    sim.set_load(tag, DVec3::new(force, 0.0, 0.0), DVec3::ZERO)
        .expect("valid");
    sim.run(200_000).expect("stable");
    let (x, v, _) = state(&sim, 1);
    assert!(x.x > 2.0 * R, "grain 1 is pulled beyond touching: x = {:e} m", x.x);
    assert!(v.length() < 1e-6, "at rest: {v:?}");
    let tension = sim.bond_stresses()[0].tensile * bond.area();
    eprintln!("bond tension {tension:e} N vs load {force:e} N, x = {:e}", x.x);
    assert!(
        rel(tension, force) < 0.01,
        "bond tension {tension:e} N vs load {force:e} N"
    );
    assert_eq!(sim.bonds().expect("bonds").len(), 1);
}

/// Two overlapping grains bonded at rest, the free one twisted by a torque
/// until the bond breaks in shear: from the next step on the pair is a
/// contact again (no contact force while the bond held). The overlap at
/// rupture is permanent: the Walton–Braun law carries no force there, and
/// pressed 20 % deeper it pushes back along its unloading stiffness,
/// k₂ (δ − δ₀) (1e-6).
#[test]
fn a_broken_bond_hands_its_pair_back_to_the_contact_law() {
    let overlap = 2e-6;
    let (p, materials, tag) = fixed_and(ParticleSpec::new(DVec3::new(2.0 * R - overlap, 0.0, 0.0), R));
    let k2 = 1.0e5 / 0.25;
    let rupture = MaxStress::new(SIGMA_T, TAU_C).expect("valid");
    let mut sim = SimulationBuilder::new(p, materials, bonded_contact())
        .bonds(BondModel::new(Box::new(BeamBond::ice())).with_rupture(Box::new(rupture)))
        .bond_touching(1.0, RB / R)
        .build()
        .expect("valid scene");
    assert_eq!(sim.bonds().expect("bonds").len(), 1);
    // twice the torque the bond can carry
    let torque = 2.0 * TAU_C * PI * RB.powi(3) / 2.0;
    sim.set_load(tag, DVec3::ZERO, DVec3::new(torque, 0.0, 0.0))
        .expect("valid");
    while sim.ruptures().is_empty() {
        sim.step().expect("stable");
        assert_eq!(sim.force_stats().grain_contacts, 0, "no contact force while bonded");
        assert!(sim.time() < 1e-2, "the bond never broke");
    }
    assert_eq!(sim.ruptures()[0].mode, RuptureMode::Shear);
    let (x, _, _) = state(&sim, 1);
    let delta0 = 2.0 * R - x.x;
    assert!(rel(delta0, overlap) < 0.05, "the grains stayed in place while bonded");
    sim.clear_loads();
    sim.step().expect("stable");
    assert_eq!(sim.force_stats().grain_contacts, 1);
    let f = sim.particles().force[idx(&sim, 1)];
    assert!(
        f.x.abs() < 1e-3 * k2 * delta0,
        "no force at the permanent overlap: {:e} N",
        f.x
    );
    // press 20 % deeper
    let i = idx(&sim, 1);
    sim.particles_mut().position[i].x = 2.0 * R - 1.2 * delta0;
    sim.refresh();
    let f = sim.particles().force[idx(&sim, 1)];
    let want = k2 * 0.2 * delta0;
    eprintln!(
        "contact force pressed deeper {:e} N, k2 (delta - delta0) = {want:e} N",
        f.x
    );
    assert!(rel(f.x, want) < 1e-6, "contact force {:e} N vs {want:e} N", f.x);
}

/// A bond added during the run that is stiffer than the time step allows
/// stops the next step with an error naming the step to use, before any
/// state diverges.
#[test]
fn a_bond_too_stiff_for_the_step_stops_the_run() {
    let (p, materials, tag) = fixed_and(ParticleSpec::new(DVec3::new(2.0 * R, 0.0, 0.0), R));
    let mut sim = SimulationBuilder::new(p, materials, bonded_contact())
        .bonds(BondModel::new(Box::new(BeamBond::ice())))
        .time_step(snow_sim::TimeStep::Fixed(1e-6))
        .build()
        .expect("valid scene");
    sim.run(10).expect("stable without bonds");
    assert!(sim.bond(ParticleTag(0), tag, R).expect("valid bond"));
    let err = sim.step().expect_err("the ice neck needs a smaller step");
    let text = err.to_string();
    assert!(text.contains("critical step"), "{text}");
    match err {
        snow_sim::RunError::Unstable(e) => assert!(e.suggested_dt < 1e-6 && e.suggested_dt > 0.0),
        other => panic!("unexpected error {other}"),
    }
    let (x, _, _) = state(&sim, 1);
    assert!(x.is_finite());
}

/// Under time scaling S the formation waiting time runs S times faster: a
/// pair pressed together bonds after t_f / S of simulated contact.
#[test]
fn formation_waits_one_s_th_of_the_time_under_time_scaling() {
    let formation_time = 2e-4;
    let contact_time = |scale: f64| {
        let (p, materials, tag) = fixed_and(ParticleSpec::new(DVec3::new(2.0 * R + 1e-7, 0.0, 0.0), R));
        let rule = SustainedContact::new(formation_time, 1e-6, 1.0).expect("valid");
        let mut sim = SimulationBuilder::new(p, materials, bonded_contact())
            .bonds(BondModel::new(Box::new(BeamBond::ice())).with_formation(Box::new(rule)))
            .local_damping(LocalDamping::new(0.7).expect("valid"))
            .environment(snow_core::Environment::celsius(-10.0, scale).expect("valid"))
            .build()
            .expect("valid scene");
        sim.set_load(tag, DVec3::new(-1e-2, 0.0, 0.0), DVec3::ZERO)
            .expect("valid");
        let mut touched = None;
        while sim.bonds_formed() == 0 {
            sim.step().expect("stable");
            if touched.is_none() && sim.force_stats().grain_contacts > 0 {
                touched = Some(sim.time() - sim.dt());
            }
            assert!(sim.time() < 10.0 * formation_time, "no bond formed");
        }
        (sim.time() - touched.expect("touched"), sim.dt())
    };
    let (one, dt) = contact_time(1.0);
    // physical time runs S times faster than simulated time
    let (ten, _) = contact_time(10.0);
    assert!((one - formation_time).abs() <= 2.0 * dt, "S = 1: {one:e} s");
    assert!((ten - formation_time / 10.0).abs() <= 2.0 * dt, "S = 10: {ten:e} s");
}

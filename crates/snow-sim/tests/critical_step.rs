//! The builder's critical step is the stability limit of the stiffest
//! chain, √(m/k) (the highest mode of a long chain of masses m and springs
//! k has ω → 2√(k/m), and velocity Verlet is stable for ω Δt < 2): it is
//! computed in closed form, a fixed step above it is refused, and a chain
//! driven in its highest mode at 0.99 of it runs without growth.

mod common;
use common::*;
use std::f64::consts::PI;

use snow_contact::normal::{Damping, LinearSpringDashpot};
use snow_contact::{ContactModel, Frictionless};
use snow_core::{Material, MaterialTable, MotionKind, ParticleSpec, Particles};
use snow_sim::{SetupError, Simulation, SimulationBuilder, TimeStep};

const R: f64 = 0.5e-3;
const K: f64 = 1.0e4;
const N: usize = 40;
const V0: f64 = 1e-3;

/// A chain of `N` ice grains along x, each pressed 1 µm into the next
/// between two fixed end grains, on linear springs (no damping, no
/// friction), in its zig-zag mode: free grain i moving at (−1)^i V0 (an
/// amplitude of about 1e-7 m, so that every contact stays closed).
fn chain(step: TimeStep) -> Result<Simulation, SetupError> {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    for i in 0..N {
        let v = if i % 2 == 0 { V0 } else { -V0 };
        let x = (2.0 * R - 1e-6) * i as f64;
        let spec = ParticleSpec::new(DVec3::new(x, 0.0, 0.0), R);
        let spec = if i == 0 || i == N - 1 {
            spec.with_motion(MotionKind::Fixed)
        } else {
            spec.with_velocity(DVec3::new(v, 0.0, 0.0))
        };
        p.add(spec, &materials).expect("valid");
    }
    let spring = LinearSpringDashpot::new(K, Damping::Rate(0.0))
        .expect("valid")
        .allowing_attraction();
    SimulationBuilder::new(
        p,
        materials,
        ContactModel::new(Box::new(spring), Box::new(Frictionless)),
    )
    .time_step(step)
    .build()
}

fn mass() -> f64 {
    Material::ICE.density * 4.0 / 3.0 * PI * R.powi(3)
}

#[test]
fn the_critical_step_is_the_closed_form_and_a_step_above_it_is_refused() {
    let critical = (mass() / K).sqrt();
    let sim = chain(TimeStep::Auto { safety: 1.0 }).expect("valid scene");
    assert!(
        rel(sim.critical_dt(), critical) < 1e-12,
        "{:e} vs {critical:e}",
        sim.critical_dt()
    );
    match chain(TimeStep::Fixed(1.01 * critical)) {
        Err(SetupError::TimeStepTooLarge { dt, critical: c }) => {
            assert!(rel(c, critical) < 1e-12 && rel(dt, 1.01 * critical) < 1e-12);
        }
        Err(other) => panic!("refused for another reason: {other}"),
        Ok(_) => panic!("a step above the critical step was accepted"),
    }
}

/// At 0.99 of the builder's critical step the zig-zag mode has ω Δt ≈ 1.98 < 2 and its speed stays within the discrete orbit's bound
/// 1/√(1 − (ω Δt/2)²) ≈ 7 of V0 over 20,000 steps; the default safety
/// of 0.2 keeps a margin of five.
#[test]
fn the_highest_mode_of_a_chain_is_stable_just_below_the_critical_step() {
    let critical = (mass() / K).sqrt();
    let mut sim = chain(TimeStep::Auto { safety: 0.99 }).expect("valid scene");
    let mut fastest: f64 = 0.0;
    for _ in 0..200 {
        sim.run(100).expect("stable below the critical step");
        let v = sim.particles().velocity.iter().map(|v| v.length()).fold(0.0, f64::max);
        fastest = fastest.max(v);
    }
    eprintln!("fastest grain {:.2} V0", fastest / V0);
    assert!(fastest < 8.0 * V0, "the mode grew: {:.2} V0", fastest / V0);
    let auto = chain(TimeStep::default()).expect("valid scene");
    assert!(rel(auto.dt(), 0.2 * critical) < 1e-12);
}

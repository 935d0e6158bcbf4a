//! The linear spring–dashpot contact through the whole engine: a binary
//! collision rebounds with the restitution of the damped oscillator,
//! e = exp(−ζπ/√(1−ζ²)) with ζ = c / (2√(k m*)) (Cundall & Strack 1979;
//! any text on the damped oscillator), for the damping given by a rate γ
//! (c = m* γ) and for the damping given by a restitution; the duration is
//! half the damped period, π/√(k/m* − γ²/4).

mod common;
use common::*;
use snow_contact::normal::{Damping, LinearSpringDashpot};
use snow_contact::Frictionless;
use snow_core::ParticleSpec;

const R: f64 = 0.5e-3;
const K: f64 = 1.0e5;
const V: f64 = 0.1;

/// Two ice grains meet head-on at `V` each way under `law` (a force that
/// may turn attractive, so that the contact lasts while they overlap), at
/// a thousandth of the undamped period: the restitution and the duration
/// of the overlap, each end interpolated to zero overlap. Velocity Verlet
/// takes the damping force at the half-step velocity, an error of order
/// ζ ω Δt (1e-3 at ζ = 0.4).
fn collide(law: LinearSpringDashpot, m_eff: f64) -> (f64, f64) {
    let period = std::f64::consts::PI * (m_eff / K).sqrt();
    let dt = period / 1000.0;
    let gap = 2.0 * V * dt;
    let grains = [
        ParticleSpec::new(DVec3::new(-R - gap, 0.0, 0.0), R).with_velocity(DVec3::new(V, 0.0, 0.0)),
        ParticleSpec::new(DVec3::new(R + gap, 0.0, 0.0), R).with_velocity(DVec3::new(-V, 0.0, 0.0)),
    ];
    let mut sim = scene(
        &grains,
        material(917.0, 9e9, 0.3),
        &[],
        Box::new(law),
        Box::new(Frictionless),
        dt,
    );
    let overlap = |s: &snow_sim::Simulation| 2.0 * R - (state(s, 1).0 - state(s, 0).0).length();
    let (mut t_on, mut t_off) = (None, None);
    let mut prev = (sim.time(), overlap(&sim));
    for _ in 0..10_000 {
        sim.step().expect("stable");
        let now = (sim.time(), overlap(&sim));
        if t_on.is_none() && prev.1 <= 0.0 && now.1 > 0.0 {
            t_on = Some(prev.0 + (now.0 - prev.0) * (-prev.1) / (now.1 - prev.1));
        }
        if t_on.is_some() && prev.1 > 0.0 && now.1 <= 0.0 {
            t_off = Some(prev.0 + (now.0 - prev.0) * prev.1 / (prev.1 - now.1));
            break;
        }
        prev = now;
    }
    let v = state(&sim, 1).1.x - state(&sim, 0).1.x;
    (v / (2.0 * V), t_off.expect("ended") - t_on.expect("began"))
}

#[test]
fn a_damped_collision_rebounds_as_the_damped_oscillator() {
    let m_eff = 0.5 * 917.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    let omega = (K / m_eff).sqrt();
    for zeta in [0.0, 0.05, 0.2, 0.4] {
        let gamma = 2.0 * zeta * omega;
        let law = LinearSpringDashpot::new(K, Damping::Rate(gamma))
            .expect("valid")
            .allowing_attraction();
        let (e, duration) = collide(law, m_eff);
        let want = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
        let half_period = std::f64::consts::PI / (omega * omega - 0.25 * gamma * gamma).sqrt();
        eprintln!("ζ = {zeta}: e {e:.6} vs {want:.6}, t_c {duration:.4e} vs {half_period:.4e} s");
        assert!(rel(e, want) < 2e-3, "ζ = {zeta}: e {e} vs {want}");
        assert!(
            rel(duration, half_period) < 2e-3,
            "ζ = {zeta}: t_c {duration} vs {half_period}"
        );
    }
    // damping given by the restitution it must give
    for e_want in [0.3, 0.6, 0.9] {
        let law = LinearSpringDashpot::new(K, Damping::Restitution(e_want))
            .expect("valid")
            .allowing_attraction();
        let (e, _) = collide(law, m_eff);
        eprintln!("prescribed e = {e_want}: measured {e:.6}");
        assert!(rel(e, e_want) < 2e-3, "prescribed {e_want}: measured {e}");
    }
}

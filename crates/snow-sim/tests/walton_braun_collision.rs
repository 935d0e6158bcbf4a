//! Binary Walton–Braun collision against the analytic solution
//! (docs/references.md): e = √(K₁/K₂), force-contact duration
//! t_c = (π/2)√(m*/K₁)(1 + e), permanent overlap α₀ = α_max (1 − e²) with
//! α_max = v₀√(m*/K₁). Step Δt = t_c/50. Every quantity is measured from
//! the motion: α_max the largest overlap of the grains, the end of contact
//! where the contact force reaches zero, α₀ the overlap there.

mod common;
use common::*;
use snow_contact::normal::WaltonBraun;
use snow_contact::Frictionless;
use snow_core::{ParticleSpec, Wall};

const R: f64 = 0.5e-3;
const K1: f64 = 1.0e5;

struct Outcome {
    restitution: f64,
    duration: f64,
    plastic_overlap: f64,
    max_overlap: f64,
}

/// Runs a head-on collision of two grains (or a grain on a wall) and
/// measures rebound, force-contact duration and permanent overlap.
fn collide(e: f64, wall: bool) -> (Outcome, f64) {
    let mat = material(917.0, 9e9, 0.3);
    let m = 4.0 / 3.0 * std::f64::consts::PI * R.powi(3) * 917.0;
    let m_eff = if wall { m } else { 0.5 * m };
    let v0 = 0.1; // approach speed, m/s
    let tc = 0.5 * std::f64::consts::PI * (m_eff / K1).sqrt() * (1.0 + e);
    let dt = tc / 50.0;
    let law = WaltonBraun::from_restitution(K1, e).expect("valid");
    let gap = 0.2 * v0 * tc; // touch after a few steps
    let (grains, walls): (Vec<ParticleSpec>, Vec<Wall>) = if wall {
        (
            vec![ParticleSpec::new(DVec3::new(0.0, 0.0, R + gap), R).with_velocity(DVec3::new(0.0, 0.0, -v0))],
            vec![Wall::new(DVec3::ZERO, DVec3::Z).expect("valid")],
        )
    } else {
        (
            vec![
                ParticleSpec::new(DVec3::new(-R - gap / 2.0, 0.0, 0.0), R).with_velocity(DVec3::new(
                    v0 / 2.0,
                    0.0,
                    0.0,
                )),
                ParticleSpec::new(DVec3::new(R + gap / 2.0, 0.0, 0.0), R).with_velocity(DVec3::new(
                    -v0 / 2.0,
                    0.0,
                    0.0,
                )),
            ],
            vec![],
        )
    };
    let mut sim = scene(&grains, mat, &walls, Box::new(law), Box::new(Frictionless), dt);
    let overlap = |s: &snow_sim::Simulation| {
        if wall {
            R - state(s, 0).0.z
        } else {
            2.0 * R - (state(s, 1).0 - state(s, 0).0).length()
        }
    };
    let force = |s: &snow_sim::Simulation| {
        if wall {
            s.wall_force(0).expect("wall").length()
        } else {
            s.particles().force[idx(s, 0)].length()
        }
    };
    // contact begins where the overlap crosses zero; it ends where the
    // force, extrapolated linearly from its last two steps (the unloading
    // branch is linear in the overlap), reaches zero, and the overlap
    // there is the permanent one
    let (mut t_on, mut t_off, mut alpha_max) = (None, None, 0.0f64);
    let mut plastic = f64::NAN;
    let mut loaded: Vec<(f64, f64, f64)> = Vec::new();
    let mut prev = (sim.time(), overlap(&sim));
    for _ in 0..2000 {
        sim.step().expect("stable");
        let now = (sim.time(), overlap(&sim));
        alpha_max = alpha_max.max(now.1);
        if t_on.is_none() && prev.1 <= 0.0 && now.1 > 0.0 {
            t_on = Some(prev.0 + (now.0 - prev.0) * (-prev.1) / (now.1 - prev.1));
        }
        let f = force(&sim);
        if f > 0.0 {
            loaded.push((now.0, now.1, f));
        } else if let [.., (t0, a0, f0), (t1, a1, f1)] = loaded[..] {
            let share = f1 / (f0 - f1);
            t_off = Some(t1 + (t1 - t0) * share);
            plastic = a1 + (a1 - a0) * share;
            break;
        }
        prev = now;
    }
    let v_out = if wall {
        state(&sim, 0).1.z
    } else {
        state(&sim, 1).1.x - state(&sim, 0).1.x
    };
    let outcome = Outcome {
        restitution: v_out / v0,
        duration: t_off.expect("force ended") - t_on.expect("contact began"),
        plastic_overlap: plastic,
        max_overlap: alpha_max,
    };
    (outcome, v0 * (m_eff / K1).sqrt())
}

#[test]
fn binary_collision_matches_walton_braun_theory() {
    for &e in &[0.3, 0.6, 0.9] {
        let (o, alpha_max) = collide(e, false);
        let m_eff = 0.5 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3) * 917.0;
        let tc = 0.5 * std::f64::consts::PI * (m_eff / K1).sqrt() * (1.0 + e);
        println!(
            "e = {e}: restitution error {:.2e}, duration error {:.2e}, α_max error {:.2e}",
            rel(o.restitution, e),
            rel(o.duration, tc),
            rel(o.max_overlap, alpha_max)
        );
        assert!(rel(o.restitution, e) < 5e-3, "e = {e}: measured {}", o.restitution);
        assert!(rel(o.duration, tc) < 1e-3, "e = {e}: duration {} vs {tc}", o.duration);
        assert!(
            rel(o.max_overlap, alpha_max) < 5e-3,
            "e = {e}: α_max {} vs {alpha_max}",
            o.max_overlap
        );
        let alpha0 = alpha_max * (1.0 - e * e);
        println!("e = {e}: α₀ error {:.2e}", rel(o.plastic_overlap, alpha0));
        assert!(
            rel(o.plastic_overlap, alpha0) < 5e-3,
            "e = {e}: α₀ {} vs {alpha0}",
            o.plastic_overlap
        );
    }
}

/// Chung & Ooi (2011) test 3: normal impact on a wall with prescribed
/// restitution; for Walton–Braun the measured e equals the prescribed one.
#[test]
fn wall_impact_rebounds_with_the_prescribed_restitution() {
    for &e in &[0.1, 0.5, 0.8, 1.0] {
        let (o, _) = collide(e, true);
        assert!(rel(o.restitution, e) < 5e-3, "e = {e}: measured {}", o.restitution);
    }
}

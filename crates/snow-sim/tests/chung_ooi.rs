//! Chung & Ooi (2011, Granular Matter 13:643) impact benchmarks that apply
//! to spheres, against analytic results (docs/references.md).
//!
//! - Test 1: elastic normal impact of two equal spheres (glass, limestone):
//!   Hertz maximum overlap δ_max = (15 m* v²/(16 E* √R*))^{2/5}, maximum force
//!   (4/3) E* √R* δ_max^{3/2}, duration t_c = 2.9432 δ_max / v, and the force–time
//!   curve against an accurate integration of m* δ̈ = −(4/3) E* √R* δ^{3/2}.
//! - Test 2: elastic normal impact of a sphere on a rigid wall (Al, Mg alloy).
//! - Tests 4–5: oblique impacts on a wall with friction. For the linear
//!   spring model with k_t = 2/7 k_n and e = 1 the tangential and normal
//!   periods coincide and the solution is closed-form: sticking throughout
//!   for contact slip u₀ ≤ 3.5 μ v_n (the slip is exactly reversed,
//!   v_t' = 3/7 v_t, Rω' = 10/7 v_t), gross sliding for u₀ ≥ 7 μ v_n (impulse
//!   theory: v_t' = v_t − 2 μ v_n, Rω' = 5 μ v_n). Also Hertz–Mindlin in the
//!   sliding regime, where impulse theory is exact for any compliance.
//!
//! Tolerance: tests 1–2 within 1e-3 of the closed forms (measured 3e-6 to
//! 2e-5, the force–time curve 1.6e-4) and of the impact speed on rebound
//! within 1e-4, the Al alloy sphere within 1 % of the published numbers
//! (given to three digits); tests 4–5 within 2 %.

mod common;
use common::*;
use snow_contact::normal::{Damping, Hertz, LinearSpringDashpot};
use snow_contact::tangential::{CoulombSpring, Mindlin};
use snow_contact::Frictionless;
use snow_core::{ParticleSpec, Wall};

struct Hertzian {
    e_star: f64,
    r_star: f64,
    m_star: f64,
    v: f64,
}

impl Hertzian {
    fn max_overlap(&self) -> f64 {
        (15.0 * self.m_star * self.v * self.v / (16.0 * self.e_star * self.r_star.sqrt())).powf(0.4)
    }
    fn force(&self, d: f64) -> f64 {
        4.0 / 3.0 * self.e_star * self.r_star.sqrt() * d.max(0.0).powf(1.5)
    }
    fn duration(&self) -> f64 {
        2.9432 * self.max_overlap() / self.v
    }
    /// F(t) by RK4 with 20,000 steps over the contact.
    fn reference_curve(&self) -> Vec<(f64, f64)> {
        let n = 20_000;
        let h = 1.1 * self.duration() / n as f64;
        let acc = |d: f64| -self.force(d) / self.m_star;
        let (mut d, mut v, mut t) = (0.0f64, self.v, 0.0);
        let mut out = vec![(0.0, 0.0)];
        for _ in 0..n {
            let (k1d, k1v) = (v, acc(d));
            let (k2d, k2v) = (v + 0.5 * h * k1v, acc(d + 0.5 * h * k1d));
            let (k3d, k3v) = (v + 0.5 * h * k2v, acc(d + 0.5 * h * k2d));
            let (k4d, k4v) = (v + h * k3v, acc(d + h * k3d));
            d += h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            t += h;
            out.push((t, self.force(d)));
        }
        out
    }
}

/// What a normal Hertz impact gave: (time, normal force) samples from
/// first touch, the largest overlap (m), the contact duration (s) and the
/// relative speed after the contact (m/s).
struct Impact {
    samples: Vec<(f64, f64)>,
    max_overlap: f64,
    duration: f64,
    rebound: f64,
}

/// Runs a normal Hertz impact at relative speed `v` of spheres of radius
/// `r` (two equal ones, or one on a rigid wall). E* is the closed form,
/// E/(1−ν²) against a rigid wall and E/(2(1−ν²)) between equal spheres,
/// not the library's mixing rule.
fn hertz_impact(mat: snow_core::Material, r: f64, v: f64, wall: bool) -> (Hertzian, Impact) {
    let m = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * mat.density;
    let rigid = snow_core::Material {
        youngs_modulus: 1.0e30,
        poisson_ratio: 0.0,
        ..mat
    };
    let plane = mat.youngs_modulus / (1.0 - mat.poisson_ratio * mat.poisson_ratio);
    let h = Hertzian {
        e_star: if wall { plane } else { 0.5 * plane },
        r_star: if wall { r } else { r / 2.0 },
        m_star: if wall { m } else { m / 2.0 },
        v,
    };
    let dt = h.duration() / 400.0;
    let gap = 2.0 * v * dt;
    let (grains, walls) = if wall {
        (
            vec![ParticleSpec::new(DVec3::new(0.0, 0.0, r + gap), r).with_velocity(DVec3::new(0.0, 0.0, -v))],
            vec![Wall::new(DVec3::ZERO, DVec3::Z).expect("valid")],
        )
    } else {
        (
            vec![
                ParticleSpec::new(DVec3::new(-r - gap / 2.0, 0.0, 0.0), r).with_velocity(DVec3::new(v / 2.0, 0.0, 0.0)),
                ParticleSpec::new(DVec3::new(r + gap / 2.0, 0.0, 0.0), r).with_velocity(DVec3::new(-v / 2.0, 0.0, 0.0)),
            ],
            vec![],
        )
    };
    // a wall of (practically) infinite stiffness: mix with a rigid material
    let materials = if wall { vec![mat, rigid] } else { vec![mat] };
    let table = snow_core::MaterialTable::new(materials).expect("valid");
    let mut p = snow_core::Particles::new();
    for g in &grains {
        p.add(*g, &table).expect("valid");
    }
    let walls: Vec<Wall> = walls.into_iter().map(|w| w.with_material(1)).collect();
    let model = snow_contact::ContactModel::new(
        Box::new(Hertz::with_restitution(1.0).expect("valid")),
        Box::new(Frictionless),
    );
    let mut sim = snow_sim::SimulationBuilder::new(p, table, model)
        .walls(walls)
        .time_step(snow_sim::TimeStep::Fixed(dt))
        .expected_overlap(0.05)
        .build()
        .expect("valid scene");
    // (time, overlap, force); contact begins and ends where the overlap
    // crosses zero, interpolated between steps
    let mut samples = Vec::new();
    let mut max_overlap: f64 = 0.0;
    let (mut t_on, mut t_off) = (None, None);
    let mut prev = (sim.time(), -gap);
    for _ in 0..4000 {
        sim.step().expect("stable");
        let (f, overlap) = if wall {
            (sim.wall_force(0).expect("wall").z.abs(), r - state(&sim, 0).0.z)
        } else {
            (
                sim.particles().force[idx(&sim, 1)].x.abs(),
                2.0 * r - (state(&sim, 1).0 - state(&sim, 0).0).length(),
            )
        };
        let now = (sim.time(), overlap);
        if t_on.is_none() && prev.1 <= 0.0 && now.1 > 0.0 {
            t_on = Some(prev.0 + (now.0 - prev.0) * (-prev.1) / (now.1 - prev.1));
        }
        if let Some(t0) = t_on {
            if now.1 <= 0.0 {
                t_off = Some(prev.0 + (now.0 - prev.0) * prev.1 / (prev.1 - now.1) - t0);
                break;
            }
            samples.push((now.0 - t0, f));
        }
        max_overlap = max_overlap.max(overlap);
        prev = now;
    }
    let duration = t_off.expect("contact ended");
    let rebound = if wall {
        state(&sim, 0).1.z
    } else {
        state(&sim, 1).1.x - state(&sim, 0).1.x
    };
    let impact = Impact {
        samples,
        max_overlap,
        duration,
        rebound,
    };
    (h, impact)
}

/// Checks an impact against the closed forms within 1e-3, its rebound at
/// the impact speed within 1e-4 (elastic), and returns it.
fn check_hertz(name: &str, mat: snow_core::Material, r: f64, v: f64, wall: bool) -> Impact {
    let (h, impact) = hertz_impact(mat, r, v, wall);
    let Impact {
        ref samples,
        max_overlap,
        duration,
        rebound,
    } = impact;
    let f_max = samples.iter().map(|s| s.1).fold(0.0, f64::max);
    let reference = h.reference_curve();
    let f_ref_max = h.force(h.max_overlap());
    let mut worst: f64 = 0.0;
    for &(t, f) in samples {
        let k = reference.partition_point(|p| p.0 < t).min(reference.len() - 1);
        worst = worst.max((f - reference[k].1).abs() / f_ref_max);
    }
    println!(
        "{name}: δ_max {:.4e} m (err {:.2e}), F_max {:.4e} N (err {:.2e}), t_c {:.4e} s (err {:.2e}), force–time {:.2e} of F_max",
        max_overlap,
        rel(max_overlap, h.max_overlap()),
        f_max,
        rel(f_max, f_ref_max),
        duration,
        rel(duration, h.duration()),
        worst
    );
    assert!(rel(max_overlap, h.max_overlap()) < 1e-3, "{name}: δ_max");
    assert!(rel(f_max, f_ref_max) < 1e-3, "{name}: F_max");
    assert!(rel(duration, h.duration()) < 1e-3, "{name}: duration");
    assert!(worst < 1e-3, "{name}: force–time curve off by {worst} of F_max");
    println!("{name}: rebound {rebound:.5e} m/s of {v} m/s");
    assert!(rel(rebound, v) < 1e-4, "{name}: rebound {rebound} m/s vs {v} m/s");
    impact
}

#[test]
fn test1_elastic_normal_impact_of_two_spheres() {
    check_hertz("glass", material(2800.0, 48e9, 0.20), 0.010, 20.0, false);
    check_hertz("limestone", material(2500.0, 20e9, 0.25), 0.010, 20.0, false);
}

#[test]
fn test2_elastic_normal_impact_on_a_rigid_wall() {
    let al = check_hertz("Al alloy", material(2699.0, 70e9, 0.30), 0.10, 0.2, true);
    // Chung & Ooi's published results for the Al alloy sphere, within 1 %
    // (they are given to three digits)
    let f_max = al.samples.iter().map(|s| s.1).fold(0.0, f64::max);
    assert!(rel(al.max_overlap, 49.7e-6) < 0.01, "δ_max {:e} m", al.max_overlap);
    assert!(rel(f_max, 11.4e3) < 0.01, "F_max {f_max:e} N");
    assert!(rel(al.duration, 0.732e-3) < 0.01, "t_c {:e} s", al.duration);
    check_hertz("Mg alloy", material(1800.0, 40e9, 0.35), 0.10, 0.2, true);
}

/// Oblique impact on a wall: returns (v_t', R ω', u') for impact at speed
/// `v` and angle `theta` (rad, from the normal).
fn oblique(
    theta: f64,
    normal: Box<dyn snow_contact::NormalLaw>,
    tangential: Box<dyn snow_contact::TangentialLaw>,
    mat: snow_core::Material,
    r: f64,
    v: f64,
    dt: f64,
) -> (f64, f64, f64) {
    let vel = DVec3::new(v * theta.sin(), 0.0, -v * theta.cos());
    let grains = [ParticleSpec::new(DVec3::new(0.0, 0.0, r + 2.0 * v * dt), r).with_velocity(vel)];
    let walls = [Wall::new(DVec3::ZERO, DVec3::Z).expect("valid")];
    let mut sim = scene(&grains, mat, &walls, normal, tangential, dt);
    let mut touched = false;
    for _ in 0..100_000 {
        sim.step().expect("stable");
        let z = state(&sim, 0).0.z;
        touched |= z < r;
        if touched && z > r {
            break;
        }
    }
    let (_, vv, w) = state(&sim, 0);
    // contact-point velocity: v + ω × (−R ẑ)
    let u = vv + w.cross(DVec3::new(0.0, 0.0, -r));
    (vv.x, w.y * r, u.x)
}

#[test]
fn tests4_5_oblique_impacts_of_the_linear_spring_model() {
    let (r, kn, mu, v): (f64, f64, f64, f64) = (2.5e-3, 1.0e7, 0.3, 3.9);
    let mat = material(4000.0, 380e9, 0.23);
    let m = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * 4000.0;
    let dt = std::f64::consts::PI * (m / kn).sqrt() / 400.0;
    for &ratio in &[0.2f64, 0.5, 0.9, 1.2, 2.0, 4.0, 8.0] {
        // ratio = tan θ / (3.5 μ): ≤ 1 sticking, ≥ 2 gross sliding
        let theta = (ratio * 3.5 * mu).atan();
        let (vn, vt) = (v * theta.cos(), v * theta.sin());
        let normal = Box::new(LinearSpringDashpot::new(kn, Damping::Restitution(1.0)).expect("valid"));
        let tangential = Box::new(
            CoulombSpring::new(2.0 / 7.0 * kn)
                .expect("valid")
                .with_friction(mu)
                .expect("valid"),
        );
        let (vt1, rw1, u1) = oblique(theta, normal, tangential, mat, r, v, dt);
        let (vt_ref, rw_ref, u_ref) = if ratio <= 1.0 {
            (3.0 / 7.0 * vt, 10.0 / 7.0 * vt, -vt)
        } else if ratio >= 2.0 {
            (vt - 2.0 * mu * vn, 5.0 * mu * vn, vt - 7.0 * mu * vn)
        } else {
            // between the regimes slip is arrested during contact: no closed form
            continue;
        };
        println!(
            "tanθ/3.5μ = {ratio}: v_t' {vt1:.5} vs {vt_ref:.5}, Rω' {rw1:.5} vs {rw_ref:.5}, u' {u1:.5} vs {u_ref:.5}"
        );
        let scale = vt.abs();
        assert!((vt1 - vt_ref).abs() < 0.02 * scale, "ratio {ratio}: v_t'");
        assert!((rw1 - rw_ref).abs() < 0.02 * scale, "ratio {ratio}: Rω'");
        assert!((u1 - u_ref).abs() < 0.02 * scale, "ratio {ratio}: u'");
    }
}

#[test]
fn test4_hertz_mindlin_gross_sliding_follows_impulse_theory() {
    let (r, mu, v) = (2.5e-3, 0.092, 3.9);
    let mat = snow_core::Material {
        friction: mu,
        ..material(2700.0, 70e9, 0.33)
    };
    let dt = 2.0e-8;
    for &deg in &[45.0f64, 60.0, 75.0] {
        let theta = deg.to_radians();
        let (vn, vt) = (v * theta.cos(), v * theta.sin());
        let (vt1, rw1, _) = oblique(
            theta,
            Box::new(Hertz::with_restitution(1.0).expect("valid")),
            Box::new(Mindlin::with_restitution(1.0).expect("valid")),
            mat,
            r,
            v,
            dt,
        );
        // sliding throughout for tan θ ≥ 3.5 μ (1 + e)
        assert!(theta.tan() >= 7.0 * mu);
        let (vt_ref, rw_ref) = (vt - 2.0 * mu * vn, 5.0 * mu * vn);
        println!("Hertz–Mindlin θ = {deg}°: v_t' {vt1:.5} vs {vt_ref:.5}, Rω' {rw1:.5} vs {rw_ref:.5}");
        assert!(rel(vt1, vt_ref) < 0.02, "θ = {deg}: v_t'");
        assert!(rel(rw1, rw_ref) < 0.02, "θ = {deg}: Rω'");
    }
}

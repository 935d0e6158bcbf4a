//! Property tests of the contact laws: dissipation of Walton–Braun never
//! negative, friction never above μ F_n, moment balance of pair forces; and
//! the Walton–Braun friction loading curve against its closed form.

use glam::DVec3;
use proptest::prelude::*;
use snow_contact::normal::{Hertz, WaltonBraun};
use snow_contact::tangential::{CoulombSpring, Mindlin, WaltonBraunFriction};
use snow_contact::{Body, ContactGeometry, NormalForce, NormalLaw, PairForce, TangentialLaw};
use snow_core::{Material, MaterialTable, StepContext};

fn ctx(dt: f64) -> StepContext {
    StepContext::new(dt, 0.0)
}

fn geometry(overlap: f64, vt: DVec3) -> ContactGeometry {
    geometry_along(DVec3::Z, overlap, vt)
}

/// A contact with unit normal `normal` and the part of `v` in its tangent
/// plane as the tangential velocity.
fn geometry_along(normal: DVec3, overlap: f64, v: DVec3) -> ContactGeometry {
    ContactGeometry::new(
        normal,
        overlap,
        [1e-3, 1e-3],
        0.0,
        v - v.dot(normal) * normal,
        0.5e-3,
        2.4e-7,
        0,
    )
}

proptest! {
    /// Work done on a Walton–Braun contact along any load/unload path is at
    /// least the elastic energy it stores: dissipation ≥ 0.
    #[test]
    fn walton_braun_never_creates_energy(
        k1 in 1.0e3f64..1.0e7,
        e in 0.05f64..1.0,
        path in prop::collection::vec(0.0f64..1.0e-5, 2..40),
    ) {
        let law = WaltonBraun::from_restitution(k1, e).expect("valid");
        let mut h = [0.0];
        let (mut work, mut prev_d, mut prev_f) = (0.0, 0.0f64, 0.0f64);
        for pair in path.windows(2) {
            // fine linear steps between the path's turning points
            for s in 1..=200 {
                let d = pair[0] + (pair[1] - pair[0]) * s as f64 / 200.0;
                let f = law.force(&geometry(d, DVec3::ZERO), &mut h, &ctx(1e-7)).force;
                work += 0.5 * (f + prev_f) * (d - prev_d);
                prev_d = d;
                prev_f = f;
            }
            let stored = 0.5 * prev_f * prev_f / law.unloading_stiffness();
            let scale = 0.5 * k1 * 1.0e-10;
            // trapezoidal error at the kinks is far below this
            prop_assert!(work - stored >= -1e-6 * scale, "dissipation {} < 0", work - stored);
            prop_assert!(prev_f >= 0.0);
            prop_assert!(prev_f <= k1 * prev_d * (1.0 + 1e-12));
        }
    }

    /// No friction law exceeds the Coulomb limit, whatever the history, and
    /// its force stays in the tangent plane while the normal turns (by up
    /// to `turn` rad a step about a random axis), so the stored spring must
    /// be rotated with the contact.
    #[test]
    fn friction_never_exceeds_mu_times_normal_force(
        mu in 0.0f64..1.0,
        turn in 0.0f64..0.5,
        steps in prop::collection::vec(
            (0.0f64..10.0, -1.0f64..1.0, -1.0f64..1.0, 0.0f64..1.0e-5, prop::array::uniform3(-1.0f64..1.0)),
            1..60,
        ),
    ) {
        let materials = MaterialTable::single(Material { friction: mu, ..Material::ICE }).expect("valid");
        let mut laws: Vec<Box<dyn TangentialLaw>> = vec![
            Box::new(CoulombSpring::new(3.0e4).expect("valid").with_damping_rate(1.0e5).expect("valid")),
            Box::new(WaltonBraunFriction::new(3.0e4).expect("valid")),
            Box::new(Mindlin::new()),
        ];
        for law in laws.iter_mut() {
            law.prepare(&materials).expect("prepared");
            let mut h = vec![0.0; law.history_len()];
            let mut normal = DVec3::Z;
            for &(fnorm, vx, vy, overlap, axis) in &steps {
                let axis = DVec3::from(axis);
                if axis.length() > 1e-3 {
                    normal = glam::DQuat::from_axis_angle(axis.normalize(), turn) * normal;
                    normal = normal.normalize();
                }
                let g = geometry_along(normal, overlap.max(1e-9), DVec3::new(vx, vy, 0.3 * vx));
                let n = NormalForce::new(fnorm, 1e5, 0.0);
                let t = law.force(&g, &n, &mut h, &ctx(1e-6));
                prop_assert!(t.force.length() <= mu * fnorm * (1.0 + 1e-12) + 1e-300,
                    "{}: |F_t| = {} > μ F_n = {}", law.name(), t.force.length(), mu * fnorm);
                prop_assert!(t.force.dot(g.normal).abs() <= 1e-12 * (1.0 + t.force.length()));
                prop_assert!(t.energy >= 0.0);
            }
        }
    }

    /// Pair forces balance moments: τ_i + τ_j + x_i × (−F) + x_j × F = 0.
    #[test]
    fn pair_forces_balance_moments(
        xi in prop::array::uniform3(-1.0e-3f64..1.0e-3),
        dir in prop::array::uniform3(-1.0f64..1.0),
        ri in 0.2e-3f64..1.0e-3,
        rj in 0.2e-3f64..1.0e-3,
        squeeze in 0.001f64..0.05,
        v in prop::array::uniform6(-1.0f64..1.0),
        w in prop::array::uniform6(-100.0f64..100.0),
    ) {
        let d = DVec3::from(dir);
        prop_assume!(d.length() > 0.1);
        let xi = DVec3::from(xi);
        let xj = xi + d.normalize() * (ri + rj) * (1.0 - squeeze);
        let bi = Body::new(xi, DVec3::new(v[0], v[1], v[2]), DVec3::new(w[0], w[1], w[2]), ri, 1.0e6);
        let bj = Body::new(xj, DVec3::new(v[3], v[4], v[5]), DVec3::new(w[3], w[4], w[5]), rj, 2.0e6);
        let g = ContactGeometry::sphere_sphere(&bi, &bj, 0).expect("touching");
        let materials = MaterialTable::single(Material::ICE).expect("valid");
        let mut normal = Hertz::new();
        normal.prepare(&materials).expect("ok");
        let mut tangential = CoulombSpring::new(1.0e5).expect("valid");
        tangential.prepare(&materials).expect("ok");
        let mut hist = [1.0e-6, -2.0e-6, 0.5e-6];
        let n = normal.force(&g, &mut [], &ctx(1e-7));
        let t = tangential.force(&g, &n, &mut hist, &ctx(1e-7));
        let pf = PairForce::at_contact(&g, n.force, t.force);
        let moment = pf.torque_first + pf.torque_second + xi.cross(-pf.force) + xj.cross(pf.force);
        let scale = pf.force.length() * (xi.length() + xj.length() + ri + rj) + 1e-30;
        prop_assert!(moment.length() <= 1e-12 * scale, "unbalanced moment {moment} (scale {scale})");
    }
}

/// Monotonic tangential loading at constant N: dT/ds = K₀ (1 − T/(μN))^γ,
/// so T(s) = μN [1 − (1 − (1−γ) K₀ s/(μN))^{1/(1−γ)}], reaching μN at
/// s = μN/((1−γ)K₀). Compared within 0.5 % of μN with 20,000 increments.
#[test]
fn walton_braun_friction_follows_its_loading_curve() {
    let (k0, mu, n) = (3.0e4, 0.4, 2.0);
    let materials = MaterialTable::single(Material {
        friction: mu,
        ..Material::ICE
    })
    .expect("valid");
    let mut law = WaltonBraunFriction::new(k0).expect("valid");
    law.prepare(&materials).expect("ok");
    let gamma = 1.0 / 3.0;
    let limit = mu * n;
    let s_full = limit / ((1.0 - gamma) * k0);
    let steps = 20_000;
    let ds = 1.2 * s_full / steps as f64;
    let dt = 1e-6;
    let g = geometry(1e-6, DVec3::new(ds / dt, 0.0, 0.0));
    let nf = NormalForce::new(n, 1e5, 0.0);
    let mut h = [0.0; 7];
    let mut worst: f64 = 0.0;
    for k in 1..=steps {
        let t = law.force(&g, &nf, &mut h, &ctx(dt));
        let s = k as f64 * ds;
        let exact = limit * (1.0 - (1.0 - (s / s_full).min(1.0)).powf(1.0 / (1.0 - gamma)));
        worst = worst.max((t.force.x.abs() - exact).abs() / limit);
    }
    println!("Walton–Braun friction loading curve: worst error {worst:.2e} of μN");
    assert!(worst < 5e-3);
    // reversal unloads at the initial stiffness
    let back = geometry(1e-6, DVec3::new(-ds / dt, 0.0, 0.0));
    let before = law.force(&g, &nf, &mut h, &ctx(dt)).force.x;
    let after = law.force(&back, &nf, &mut h, &ctx(dt)).force.x;
    assert!(
        ((after - before) / ds - k0).abs() < 1e-6 * k0,
        "unloading stiffness {}",
        (after - before) / ds
    );
}

/// A Walton–Braun contact started at a permanent overlap α₀ carries no
/// force there, reloads along K₂ and rejoins the K₁ line at
/// α_max = α₀/(1 − K₁/K₂) (exact to round-off); without a plastic
/// overlap (K₂ = K₁) it declines.
#[test]
fn a_contact_started_at_a_permanent_overlap_carries_no_force_there() {
    let (k1, k2) = (2e5, 8e5);
    let law = WaltonBraun::new(k1, k2).expect("valid");
    let c = ctx(1e-7);
    let a0 = 3e-5;
    let mut h = [0.0];
    assert!(law.start_history(a0, &mut h));
    let f0 = law.force(&geometry(a0, DVec3::ZERO), &mut h, &c).force;
    assert_eq!(f0, 0.0);
    let below = law.force(&geometry(0.5 * a0, DVec3::ZERO), &mut h, &c).force;
    assert_eq!(below, 0.0);
    let a_max = a0 / (1.0 - k1 / k2);
    let mid = 0.5 * (a0 + a_max);
    let f = law.force(&geometry(mid, DVec3::ZERO), &mut h, &c).force;
    assert!((f - k2 * (mid - a0)).abs() <= 1e-12 * f, "{f} vs {}", k2 * (mid - a0));
    let at = law.force(&geometry(a_max, DVec3::ZERO), &mut h, &c).force;
    assert!((at - k1 * a_max).abs() <= 1e-9 * at);
    let beyond = law.force(&geometry(2.0 * a_max, DVec3::ZERO), &mut h, &c).force;
    assert!(
        (beyond - 2.0 * k1 * a_max).abs() <= 1e-9 * beyond,
        "loading along K1 again"
    );
    let elastic = WaltonBraun::new(k1, k1).expect("valid");
    assert!(!elastic.start_history(a0, &mut [0.0]));
}

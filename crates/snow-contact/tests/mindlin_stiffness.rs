//! Mindlin's no-slip tangential stiffness against its closed form
//! (Mindlin 1949): S_t = 8 G* √(R* δ), G* = 1 / ((2 − ν_i)/G_i + (2 − ν_j)/G_j),
//! G = E / (2 (1 + ν)), computed here from E and ν of ice, not from the
//! library's mixing rule.

use glam::DVec3;
use snow_contact::tangential::Mindlin;
use snow_contact::{ContactGeometry, NormalForce, TangentialLaw};
use snow_core::{Material, MaterialTable, StepContext};

/// Effective radius of two grains of 1 mm, m.
const R_EFF: f64 = 0.5e-3;

/// The tangential force after `steps` steps of `dt` at tangential speed
/// `v` (m/s, along x) at overlap `overlap` (m), with a normal force far
/// above the friction limit's reach.
fn force_after(law: &Mindlin, overlap: f64, v: f64, dt: f64, steps: usize) -> DVec3 {
    let g = ContactGeometry::new(
        DVec3::Z,
        overlap,
        [1e-3, 1e-3],
        0.0,
        DVec3::new(v, 0.0, 0.0),
        R_EFF,
        2.4e-7,
        0,
    );
    let n = NormalForce::new(1.0e6, 1.0e5, 0.0);
    let mut h = vec![0.0; law.history_len()];
    let mut f = DVec3::ZERO;
    for _ in 0..steps {
        f = law.force(&g, &n, &mut h, &StepContext::new(dt, 0.0)).force;
    }
    f
}

/// The spring force is −S_t ξ with ξ the tangential displacement: within
/// 1e-9 at overlaps from 1e-8 to 1e-5 m and after 1 to 100 steps (no
/// damping: restitution 1).
#[test]
fn mindlin_stiffness_is_eight_g_star_times_the_contact_radius() {
    let ice = Material::ICE;
    let g = ice.youngs_modulus / (2.0 * (1.0 + ice.poisson_ratio));
    let g_star = 1.0 / (2.0 * (2.0 - ice.poisson_ratio) / g);
    let materials = MaterialTable::single(ice).expect("valid");
    let mut law = Mindlin::with_restitution(1.0).expect("valid");
    law.prepare(&materials).expect("prepared");
    let (v, dt) = (1e-3, 1e-7);
    for overlap in [1e-8, 1e-7, 1e-6, 1e-5] {
        for steps in [1usize, 10, 100] {
            let xi = v * dt * steps as f64;
            let want = 8.0 * g_star * (R_EFF * overlap).sqrt() * xi;
            let got = force_after(&law, overlap, v, dt, steps);
            let error = ((-got.x - want) / want).abs();
            assert!(error < 1e-9, "δ = {overlap:e}, {steps} steps: {} vs {want:e} N", -got.x);
            assert!(got.y.abs() + got.z.abs() <= 1e-12 * want);
        }
    }
}

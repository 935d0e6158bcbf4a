//! The stability monitor names the first offending grain in store order,
//! whether it checks the grains on one thread or on several.

use glam::DVec3;
use snow_core::{Material, MaterialTable, ParticleSpec, Particles};
use snow_integrate::StabilityMonitor;

/// 10,000 grains of radius 0.5 mm at rest in a row, but for grain `fast`,
/// which moves a fifth of its radius per step of 1e-6 s, and grain `broken`,
/// whose velocity is not finite.
fn row(fast: usize, broken: usize) -> Particles {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    for k in 0..10_000 {
        let spec = ParticleSpec::new(DVec3::new(k as f64 * 1e-3, 0.0, 0.0), 0.5e-3);
        p.add(spec, &materials).expect("valid grain");
    }
    p.velocity[fast] = DVec3::new(0.2 * 0.5e-3 / 1e-6, 0.0, 0.0);
    p.velocity[broken] = DVec3::new(0.0, f64::NAN, 0.0);
    p
}

#[test]
fn the_first_unstable_grain_is_named_on_any_number_of_threads() {
    let monitor = StabilityMonitor::default();
    for (fast, broken) in [(5_000, 9_000), (9_000, 5_000), (100, 4_100)] {
        let p = row(fast, broken);
        let first = fast.min(broken);
        let quantity = if first == fast {
            "displacement per step / radius"
        } else {
            "non-finite velocity"
        };
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            let e = pool
                .install(|| monitor.check(&p, 7, 1e-6, 1e-7))
                .expect_err("unstable grains");
            assert_eq!(e.grain, p.tag()[first].0, "{threads} threads: {e}");
            assert_eq!(e.quantity, quantity, "{threads} threads");
            assert_eq!(e.step, 7);
        }
    }
    // and a store at rest passes
    let mut p = row(0, 1);
    p.velocity[0] = DVec3::ZERO;
    p.velocity[1] = DVec3::ZERO;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("pool");
    assert!(pool.install(|| monitor.check(&p, 7, 1e-6, 1e-7)).is_ok());
}

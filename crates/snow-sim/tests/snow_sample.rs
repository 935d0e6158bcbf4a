//! The snow-sample generator reaches its targets, deterministically.

use snow_core::{Material, MaterialTable};
use snow_sim::sample::{generate, SampleSpec};

fn ice() -> MaterialTable {
    MaterialTable::single(Material::ICE).expect("valid")
}

/// Density within 1 % of 408 kg/m³, mean bonds per grain within 0.1 of the
/// target for N_b = 2.5, 4 and 5, the histogram accounts for every grain,
/// every grain holds at least one bond, and r_b/r_g is as asked.
#[test]
fn the_generator_reaches_density_and_bonds_per_grain() {
    for nb in [2.5, 4.0, 5.0] {
        let spec = SampleSpec {
            bonds_per_grain: nb,
            ..SampleSpec::default()
        };
        let s = generate(&spec, &ice()).expect("a sample");
        let r = &s.report;
        eprintln!(
            "N_b {nb}: {} grains, {} bonds, density {:.2} kg/m³, N_b {:.3}, histogram {:?}",
            r.grains, r.bonds, r.density, r.bonds_per_grain, r.histogram
        );
        assert!((r.density - 408.0).abs() < 0.01 * 408.0, "density {}", r.density);
        assert!((r.bonds_per_grain - nb).abs() < 0.1, "N_b {}", r.bonds_per_grain);
        assert_eq!(r.histogram.iter().sum::<usize>(), r.grains);
        assert_eq!(r.histogram[0], 0, "no grain is left without a bond");
        assert_eq!(s.bonds.len(), r.bonds);
        assert_eq!(s.particles.len(), r.grains);
        assert!(s.bonds.iter().all(|b| (b.2 - 0.3 * 0.5e-3).abs() < 1e-15));
        assert!(r.grains > 1900 && r.grains < 2100, "{} grains", r.grains);
    }
}

#[test]
fn a_seed_gives_the_same_sample_and_another_seed_another() {
    let spec = SampleSpec::default();
    let a = generate(&spec, &ice()).expect("a sample");
    let b = generate(&spec, &ice()).expect("a sample");
    assert_eq!(a.particles.position, b.particles.position);
    assert_eq!(a.bonds, b.bonds);
    let c = generate(&SampleSpec { seed: 2, ..spec }, &ice()).expect("a sample");
    assert_ne!(a.bonds, c.bonds);
}

#[test]
fn impossible_targets_are_refused_with_their_range() {
    let e = generate(
        &SampleSpec {
            bonds_per_grain: 1.5,
            ..SampleSpec::default()
        },
        &ice(),
    )
    .expect_err("below a connected sample");
    assert!(e.to_string().contains("bonds per grain"), "{e}");
    assert!(generate(
        &SampleSpec {
            bonds_per_grain: 11.0,
            ..SampleSpec::default()
        },
        &ice()
    )
    .is_err());
    assert!(generate(
        &SampleSpec {
            density: 800.0,
            ..SampleSpec::default()
        },
        &ice()
    )
    .is_err());
    assert!(generate(
        &SampleSpec {
            diameter: 1e-3,
            ..SampleSpec::default()
        },
        &ice()
    )
    .is_err());
}

//! Grown samples (cohesive ballistic deposition, sintering at rest) and
//! the structure report.

use glam::DVec3;
use snow_core::{Material, MaterialTable, ParticleSpec, ParticleTag, Particles, SplitMix64};
use snow_lab::sample::deposition::{deposit, Rules};
use snow_lab::sample::{generate, Generator, GrainSizes, SampleSpec, StructureReport};

fn ice() -> MaterialTable {
    MaterialTable::single(Material::ICE).expect("valid")
}

/// The solid fraction of the core of a deposit of grains of radius 1 by
/// `rules` in a cylinder of radius `wall` and height `height` (radii), 3
/// diameters clear of the wall and 5 of the floor and the top.
fn core_fraction(rules: Rules, wall: f64, height: f64) -> f64 {
    let mut rng = SplitMix64::new(7);
    let d = deposit(wall, height, 1.0, &GrainSizes::Monodisperse, rules, 1_000_000, &mut rng).expect("a deposit");
    let f = d.core_solid_fraction(wall - 6.0, [10.0, height - 10.0]);
    eprintln!("{rules:?}: {} grains, core solid fraction {f:.4}", d.radii().len());
    f
}

/// Sticking at first contact (ballistic deposition): solid fraction
/// 0.15 ± 0.02 (Lubachevsky, Privman & Roy 1993: about 15 %), in a
/// cylinder 40 diameters wide.
#[test]
fn sticking_packs_as_ballistic_deposition() {
    let f = core_fraction(
        Rules {
            p_roll: 0.0,
            p_settle: 0.0,
        },
        40.0,
        80.0,
    );
    assert!((f - 0.15).abs() <= 0.02, "solid fraction {f}");
}

/// Rolling to a stable position: solid fraction 0.58 ± 0.02 (Visscher &
/// Bolsterli 1972), in a cylinder 30 diameters wide.
#[test]
fn rolling_to_stability_packs_as_visscher_bolsterli() {
    let f = core_fraction(
        Rules {
            p_roll: 1.0,
            p_settle: 1.0,
        },
        30.0,
        50.0,
    );
    assert!((f - 0.58).abs() <= 0.02, "solid fraction {f}");
}

/// A grown sample of the default size with the rule given.
fn grown(p_roll: f64, p_settle: f64, spec: SampleSpec) -> SampleSpec {
    SampleSpec {
        generator: Generator::Deposition {
            p_roll: Some(p_roll),
            p_settle: Some(p_settle),
            age: None,
            temperature: -10.0,
        },
        ..spec
    }
}

/// No two grains overlap by more than 1e-9 r, every grain lies inside
/// the cylinder (and between z = 0 and the height), every bond joins
/// touching grains.
fn check_geometry(s: &snow_lab::sample::Sample, spec: &SampleSpec) {
    let p = &s.particles;
    let (x, r) = (&p.position, p.radius());
    for i in 0..p.len() {
        assert!(
            x[i].x.hypot(x[i].y) + r[i] <= 0.5 * spec.diameter * (1.0 + 1e-12),
            "grain {i} crosses the wall"
        );
        assert!(
            x[i].z - r[i] >= -1e-12 * r[i] && x[i].z + r[i] <= spec.height * (1.0 + 1e-12),
            "grain {i} z"
        );
        for j in i + 1..p.len() {
            let gap = (x[j] - x[i]).length() - r[i] - r[j];
            assert!(gap >= -1e-9 * r[i], "grains {i} and {j} overlap by {:e} m", -gap);
        }
    }
    for &(a, b, _) in &s.bonds {
        let (i, j) = (p.index_of(a).expect("grain"), p.index_of(b).expect("grain"));
        assert!(
            (x[j] - x[i]).length() <= (r[i] + r[j]) * (1.0 + 1e-6),
            "a bond spans a gap"
        );
    }
}

/// The searched rule hits 408 kg/m³ within 2 % and the N_b asked for
/// within 0.2 on a 2,000-grain sample; the necks reach r_b/r_g = 0.3 on
/// average (monodisperse: all equal); the geometry is sound.
#[test]
fn the_search_hits_density_and_bonds_per_grain() {
    let spec = SampleSpec {
        bonds_per_grain: 4.5,
        generator: Generator::deposition(),
        ..SampleSpec::default()
    };
    let s = generate(&spec, &ice()).expect("a grown sample");
    let r = &s.report;
    eprintln!("{r:?}");
    assert!((r.density - 408.0).abs() <= 0.02 * 408.0, "density {}", r.density);
    assert!((r.bonds_per_grain - 4.5).abs() <= 0.2, "N_b {}", r.bonds_per_grain);
    assert!(r.grains > 1700 && r.grains < 2300, "{} grains", r.grains);
    assert!(
        (r.structure.neck_ratio[1] - 0.3).abs() < 1e-6,
        "{:?}",
        r.structure.neck_ratio
    );
    assert!(r.structure.neck_ratio[2] - r.structure.neck_ratio[0] < 1e-9);
    assert!((r.structure.coordination - r.bonds_per_grain).abs() < 1e-12);
    assert_eq!(r.structure.largest_cluster, 1.0);
    check_geometry(&s, &spec);
}

/// 408 kg/m³ with N_b = 4 is out of reach of the rules (every contact is
/// bonded): the error says which N_b the density allows; a density above
/// the densest rule is refused too; bad probabilities are named.
#[test]
fn unreachable_targets_are_refused_with_what_is_reachable() {
    let spec = SampleSpec {
        generator: Generator::deposition(),
        ..SampleSpec::default()
    };
    let e = generate(&spec, &ice()).expect_err("N_b = 4 at 408 kg/m³");
    eprintln!("{e}");
    assert!(e.to_string().contains("N_b from"), "{e}");
    let dense = SampleSpec { density: 600.0, ..spec };
    let e = generate(&dense, &ice()).expect_err("too dense");
    assert!(e.to_string().contains("densest"), "{e}");
    let e = generate(&grown(1.5, 0.5, SampleSpec::default()), &ice()).expect_err("p_roll > 1");
    assert!(e.to_string().contains("p_roll"), "{e}");
    let one = SampleSpec {
        generator: Generator::Deposition {
            p_roll: Some(0.5),
            p_settle: None,
            age: None,
            temperature: -10.0,
        },
        ..SampleSpec::default()
    };
    assert!(generate(&one, &ice()).is_err());
}

/// A seed gives the same grown sample, another seed another.
#[test]
fn a_seed_gives_the_same_grown_sample() {
    let spec = grown(0.8, 0.5, SampleSpec::default());
    let a = generate(&spec, &ice()).expect("a sample");
    let b = generate(&spec, &ice()).expect("a sample");
    assert_eq!(a.particles.position, b.particles.position);
    assert_eq!(a.bonds, b.bonds);
    let c = generate(&SampleSpec { seed: 2, ..spec }, &ice()).expect("a sample");
    assert_ne!(a.particles.position, c.particles.position);
}

/// Polydisperse grains (r (1 ± 0.2)): the necks spread (x/r ∝ r^(−3/5)
/// at one age), their mean is r_b/r_g; a given age grows the necks by
/// x⁵ = B r² t; the geometry is sound.
#[test]
fn polydisperse_necks_spread_about_the_bond_ratio() {
    let spec = grown(
        0.9,
        0.6,
        SampleSpec {
            sizes: GrainSizes::Uniform { spread: 0.2 },
            ..SampleSpec::default()
        },
    );
    let s = generate(&spec, &ice()).expect("a sample");
    let [lo, mean, hi] = s.report.structure.neck_ratio;
    eprintln!(
        "neck ratio {lo:.4} {mean:.4} {hi:.4}, {:?}",
        s.report.structure.neck_ratio_histogram
    );
    assert!((mean - 0.3).abs() < 1e-6);
    // (0.8 / 1.2)^(3/5) = 0.784: the spread of the smaller radii
    assert!(lo / hi < 0.85 && lo / hi > 0.78 * (1.0 - 1e-9), "{lo} {hi}");
    assert_eq!(
        s.report.structure.neck_ratio_histogram.iter().sum::<usize>(),
        s.bonds.len()
    );
    check_geometry(&s, &spec);
    let age = s.report.growth.expect("grown").age;
    let law = snow_bond::HobbsMason::default();
    let b = law.rate(273.15 - 10.0);
    let p = &s.particles;
    for &(a, c, x) in s.bonds.iter().take(50) {
        let r = p.radius()[p.index_of(a).expect("grain")].min(p.radius()[p.index_of(c).expect("grain")]);
        assert!((x.powi(5) / (b * r * r * age) - 1.0).abs() < 1e-9);
    }
}

/// Grains of radius 1 at `x`, bonded along `pairs` with necks 0.3.
fn cluster(x: &[DVec3], pairs: &[(u32, u32)]) -> StructureReport {
    let mut p = Particles::new();
    for &c in x {
        p.add(ParticleSpec::new(c, 1.0), &ice()).expect("a grain");
    }
    let bonds: Vec<_> = pairs
        .iter()
        .map(|&(i, j)| (ParticleTag(i), ParticleTag(j), 0.3))
        .collect();
    StructureReport::measure(&p, &bonds, 1.0)
}

/// A cube of 8 grains bonded along its 12 edges: fabric I/3, every grain
/// with 3 contacts and 3 bonds, one cluster.
#[test]
fn a_cubic_cluster_has_isotropic_fabric() {
    let x: Vec<DVec3> = (0..8)
        .map(|k| DVec3::new((k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64) * 2.0)
        .collect();
    let pairs: Vec<(u32, u32)> = (0..8u32)
        .flat_map(|i| [1u32, 2, 4].map(move |b| (i, i ^ b)))
        .filter(|&(i, j)| i < j)
        .collect();
    assert_eq!(pairs.len(), 12);
    let s = cluster(&x, &pairs);
    for (i, row) in s.fabric.iter().enumerate() {
        for (j, &f) in row.iter().enumerate() {
            let want = if i == j { 1.0 / 3.0 } else { 0.0 };
            assert!((f - want).abs() < 1e-12, "F[{i}][{j}] = {f}");
        }
    }
    assert!(s.fabric_eigenvalues.iter().all(|&e| (e - 1.0 / 3.0).abs() < 1e-12));
    assert_eq!(s.coordination, 3.0);
    assert_eq!(s.coordination_histogram, vec![0, 0, 0, 8]);
    assert_eq!(s.bonds_per_grain, 3.0);
    assert_eq!(s.largest_cluster, 1.0);
    assert!(s.neck_ratio.iter().all(|&x| (x - 0.3).abs() < 1e-12));
    let v = 8.0 * 4.0 / 3.0 * std::f64::consts::PI;
    assert!((s.solid_fraction - v).abs() < 1e-12 && (s.density - v * Material::ICE.density).abs() < 1e-9);
}

/// A straight chain of 5 grains along (1, 1, 0)/√2: fabric n n with
/// eigenvalues (1, 0, 0); 2 contacts inside, 1 at the ends. A chain bent
/// at right angles in the x–y plane: eigenvalues (1/2, 1/2, 0).
#[test]
fn a_chain_has_its_direction_as_fabric() {
    let n = DVec3::new(1.0, 1.0, 0.0).normalize();
    let x: Vec<DVec3> = (0..5).map(|k| n * 2.0 * k as f64).collect();
    let s = cluster(&x, &[(0, 1), (1, 2), (2, 3), (3, 4)]);
    assert!((s.fabric[0][0] - 0.5).abs() < 1e-12 && (s.fabric[0][1] - 0.5).abs() < 1e-12);
    assert!(s.fabric[2][2].abs() < 1e-12);
    let e = s.fabric_eigenvalues;
    assert!(
        (e[0] - 1.0).abs() < 1e-12 && e[1].abs() < 1e-12 && e[2].abs() < 1e-12,
        "{e:?}"
    );
    assert_eq!(s.coordination_histogram, vec![0, 2, 3]);
    assert!((s.coordination - 1.6).abs() < 1e-12);
    let bent = [DVec3::ZERO, DVec3::X * 2.0, DVec3::new(2.0, 2.0, 0.0)];
    let e = cluster(&bent, &[(0, 1), (1, 2)]).fabric_eigenvalues;
    assert!(
        (e[0] - 0.5).abs() < 1e-12 && (e[1] - 0.5).abs() < 1e-12 && e[2].abs() < 1e-12,
        "{e:?}"
    );
}

/// Contacts count within a relative gap of 1e-6: a pair 1e-7 apart
/// touches, one 1e-5 apart does not; bonds make the clusters (two of two
/// grains and one alone: the largest holds 2 of 5).
#[test]
fn coordination_counts_touching_grains_only() {
    let x = [
        DVec3::ZERO,
        DVec3::X * 2.0 * (1.0 + 1e-7),
        DVec3::new(0.0, 10.0, 0.0),
        DVec3::new(2.0 * (1.0 + 1e-5), 10.0, 0.0),
        DVec3::new(0.0, 0.0, 10.0),
    ];
    let s = cluster(&x, &[(0, 1), (2, 3)]);
    assert_eq!(s.coordination_histogram, vec![3, 2]);
    assert!((s.coordination - 0.4).abs() < 1e-12);
    assert_eq!(s.bonds_histogram, vec![1, 4]);
    assert!((s.largest_cluster - 0.4).abs() < 1e-12);
}

/// The default spec is the lattice; a `[sample]`-style TOML table names
/// the deposition and its parameters; unknown keys are refused. The
/// lattice sample reports its structure (bonds span the 1 % lattice gap,
/// so its grains do not touch).
#[test]
fn the_generator_is_chosen_by_kind() {
    assert_eq!(SampleSpec::default().generator, Generator::Lattice);
    let spec: SampleSpec =
        toml::from_str("[generator]\nkind = \"deposition\"\np_roll = 0.9\np_settle = 0.5\n").expect("a spec");
    assert_eq!(
        spec.generator,
        Generator::Deposition {
            p_roll: Some(0.9),
            p_settle: Some(0.5),
            age: None,
            temperature: -10.0
        }
    );
    assert!(toml::from_str::<SampleSpec>("[generator]\nkind = \"deposition\"\nroll = 0.9\n").is_err());
    let s = generate(&SampleSpec::default(), &ice()).expect("a sample");
    let st = &s.report.structure;
    assert!((st.bonds_per_grain - s.report.bonds_per_grain).abs() < 1e-12);
    assert!((st.density - s.report.density).abs() < 1e-9);
    assert_eq!(st.coordination, 0.0);
    assert_eq!(st.largest_cluster, 1.0);
    assert!((st.fabric[0][0] + st.fabric[1][1] + st.fabric[2][2] - 1.0).abs() < 1e-12);
    assert!(s.report.growth.is_none());
}

/// A grain that sets off along a path while touching another (met in an
/// earlier move, or the floor) stops there instead of rolling into it:
/// no two grains of a deposit overlap and none sinks below the floor,
/// for the rules of the 408 kg/m³ search and for pure rolling, over
/// several seeds (about 2,000 grains each).
#[test]
fn deposited_grains_never_overlap() {
    for (p_roll, p_settle) in [(0.6875, 1.0), (1.0, 1.0), (0.5, 0.5)] {
        for seed in 1..=4 {
            let mut rng = SplitMix64::new(seed);
            let rules = Rules { p_roll, p_settle };
            let d = deposit(6.0, 14.0, 1.0, &GrainSizes::Monodisperse, rules, 100_000, &mut rng).expect("a deposit");
            let (x, r) = (d.centres(), d.radii());
            for i in 0..x.len() {
                assert!(
                    x[i].z >= r[i] * (1.0 - 1e-9),
                    "{rules:?}, seed {seed}: grain {i} below the floor"
                );
                for j in i + 1..x.len() {
                    let gap = (x[j] - x[i]).length() - r[i] - r[j];
                    assert!(
                        gap >= -1e-9,
                        "{rules:?}, seed {seed}: grains {i} and {j} overlap by {:e} r",
                        -gap
                    );
                }
            }
        }
    }
}

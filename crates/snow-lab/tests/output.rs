//! The writers read back: a CSV series returns its header and its values
//! bit for bit, a row of the wrong length is refused; the VTK snapshots of
//! grains and bonds hold every grain's position and radius and every bond,
//! intact or broken, as their headers declare.

use glam::DVec3;
use snow_bond::{BeamBond, BondModel, MaxStress};
use snow_contact::{ContactModel, Frictionless};
use snow_core::{Material, MaterialTable, MotionKind, ParticleSpec, ParticleTag, Particles};
use snow_lab::laws::SnowLaws;
use snow_lab::output::{write_bonds_vtk, write_vtk, CsvSeries};
use snow_sim::{Simulation, SimulationBuilder};

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("snow-dem-output-{}-{name}", std::process::id()))
}

#[test]
fn a_csv_series_reads_back_bit_for_bit() {
    let path = temp("series.csv");
    let rows = [
        [0.0, 1.0 / 3.0, -2.5e-300],
        [f64::MAX, f64::MIN_POSITIVE, 6.02214076e23],
    ];
    let mut csv = CsvSeries::create(&path, &["a", "b_pa", "c_j"]).expect("created");
    for r in &rows {
        csv.row(r).expect("written");
    }
    let e = csv.row(&[1.0, 2.0]).expect_err("a short row is refused").to_string();
    assert!(e.contains("2 values for 3 columns"), "{e}");
    csv.flush().expect("flushed");
    let text = std::fs::read_to_string(&path).expect("read");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("a,b_pa,c_j"));
    for r in &rows {
        let back: Vec<f64> = lines
            .next()
            .expect("a row")
            .split(',')
            .map(|v| v.parse().expect("a number"))
            .collect();
        assert_eq!(
            back.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            r.map(f64::to_bits)
        );
    }
    assert_eq!(lines.next(), None);
    let _ = std::fs::remove_file(&path);
}

/// Three grains in a row, two bonds; the last grain pulled away until one
/// bond breaks.
fn chain() -> Simulation {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    let r = 0.5e-3;
    for k in 0..3 {
        let v = if k == 2 {
            DVec3::new(0.05, 0.0, 0.0)
        } else {
            DVec3::ZERO
        };
        let spec = ParticleSpec::new(
            DVec3::new(2.0 * r * k as f64, 1e-4 * k as f64, 0.0),
            r * (1.0 + 0.1 * k as f64),
        )
        .with_velocity(v)
        .with_motion(MotionKind::Prescribed);
        p.add(spec, &materials).expect("valid");
    }
    let normal = SnowLaws::default().normal().expect("valid");
    let mut sim = SimulationBuilder::new(
        p,
        materials,
        ContactModel::new(Box::new(normal), Box::new(Frictionless)),
    )
    .bonds(BondModel::new(Box::new(BeamBond::ice())).with_rupture(Box::new(MaxStress::new(1e6, 1e6).expect("valid"))))
    .bond_pairs([
        (ParticleTag(0), ParticleTag(1), 0.3 * r),
        (ParticleTag(1), ParticleTag(2), 0.3 * r),
    ])
    .build()
    .expect("valid scene");
    while sim.ruptures().is_empty() {
        sim.step().expect("stable");
    }
    sim
}

/// The numbers after the line that starts with `key`, `count` of them.
fn block(text: &str, key: &str, count: usize) -> Vec<f64> {
    let mut lines = text.lines().skip_while(|l| !l.starts_with(key)).skip(1);
    if key.starts_with("SCALARS") {
        lines.next(); // LOOKUP_TABLE
    }
    lines
        .flat_map(|l| l.split_whitespace())
        .take(count)
        .map(|v| v.parse().expect("a number"))
        .collect()
}

#[test]
fn vtk_snapshots_hold_every_grain_and_bond() {
    let sim = chain();
    let p = sim.particles();
    let (grains, bonds) = (temp("grains.vtk"), temp("bonds.vtk"));
    write_vtk(&sim, &grains).expect("written");
    write_bonds_vtk(&sim, &bonds).expect("written");
    let text = std::fs::read_to_string(&grains).expect("read");
    assert!(text.starts_with("# vtk DataFile Version 3.0\n"));
    assert!(text.contains("POINTS 3 double\n"));
    let xyz = block(&text, "POINTS", 9);
    for i in 0..3 {
        for (c, x) in p.position[i].to_array().iter().enumerate() {
            assert_eq!(xyz[3 * i + c].to_bits(), x.to_bits(), "grain {i}, axis {c}");
        }
    }
    let radius = block(&text, "SCALARS radius", 3);
    assert_eq!(radius, p.radius().to_vec());
    let tags = block(&text, "SCALARS tag", 3);
    assert_eq!(tags, p.tag().iter().map(|t| f64::from(t.0)).collect::<Vec<_>>());
    let text = std::fs::read_to_string(&bonds).expect("read");
    // one intact bond and one broken
    assert!(text.contains("LINES 2 6\n"), "{text}");
    assert_eq!(block(&text, "SCALARS broken", 2), [0.0, 1.0]);
    let tensile = block(&text, "SCALARS tensile_stress", 2);
    assert!(tensile[1] >= 1e6, "the broken bond's stress at rupture: {}", tensile[1]);
    let _ = std::fs::remove_file(&grains);
    let _ = std::fs::remove_file(&bonds);
}

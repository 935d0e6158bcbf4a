//! Trajectories are bitwise identical for 1 and 2 threads (and 3), through
//! neighbour rebuilds, spatial reordering, walls and history.

use snow_dem::prelude::*;
use snow_dem::sim::scene::{jittered_lattice, SplitMix64};

fn run(threads: usize) -> (Vec<[u64; 3]>, Vec<[u64; 3]>, u64) {
    let r = 0.5e-3;
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut grains = Particles::new();
    let mut rng = SplitMix64::new(11);
    // more grains than one partition holds, so the parallel path is used
    for x in jittered_lattice(DVec3::ZERO, DVec3::new(0.03, 0.03, 1.0), r, 2.05 * r, 0.02 * r, 9000, 5) {
        let v = DVec3::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5, rng.next_f64() - 0.5);
        grains
            .add(ParticleSpec::new(x, r).with_velocity(v), &materials)
            .expect("valid");
    }
    let model = ContactModel::new(
        Box::new(WaltonBraun::from_restitution(1.0e5, 0.5).expect("valid")),
        Box::new(CoulombSpring::new(2.0 / 7.0 * 1.0e5).expect("valid")),
    );
    let mut sim = SimulationBuilder::new(grains, materials, model)
        .walls(
            Domain::new(DVec3::splat(-0.001), DVec3::new(0.031, 0.031, 0.05))
                .expect("valid")
                .walls(),
        )
        .gravity(DVec3::new(0.0, 0.0, -9.81))
        .threads(threads)
        .build()
        .expect("valid");
    sim.run(400).expect("stable");
    assert!(sim.rebuilds() > 1, "the run must rebuild the neighbour lists");
    let p = sim.particles();
    let mut by_tag: Vec<(u32, [u64; 3], [u64; 3])> = (0..p.len())
        .map(|i| {
            let (x, w) = (p.position[i], p.angular_velocity[i]);
            (
                p.tag()[i].0,
                [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()],
                [w.x.to_bits(), w.y.to_bits(), w.z.to_bits()],
            )
        })
        .collect();
    by_tag.sort_by_key(|t| t.0);
    (
        by_tag.iter().map(|t| t.1).collect(),
        by_tag.iter().map(|t| t.2).collect(),
        sim.rebuilds(),
    )
}

#[test]
fn one_two_and_three_threads_give_identical_bits() {
    let one = run(1);
    let two = run(2);
    assert_eq!(one.2, two.2);
    assert!(one.0 == two.0, "positions differ between 1 and 2 threads");
    assert!(one.1 == two.1, "angular velocities differ between 1 and 2 threads");
    let three = run(3);
    assert!(one.0 == three.0 && one.1 == three.1, "3 threads differ");
}

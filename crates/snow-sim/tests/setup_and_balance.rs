//! Engine-level invariants (Newton's third law and angular momentum balance
//! over random clusters) and typed errors for bad scenes.

mod common;
use common::*;
use proptest::prelude::*;
use snow_contact::normal::WaltonBraun;
use snow_contact::tangential::WaltonBraunFriction;
use snow_contact::ContactModel;
use snow_core::{Domain, Material, MaterialTable, ParamError, ParticleSpec, Particles, Wall};
use snow_sim::{SetupError, SimulationBuilder, TimeStep};

fn model() -> ContactModel {
    ContactModel::new(
        Box::new(WaltonBraun::from_restitution(1.0e5, 0.5).expect("valid")),
        Box::new(WaltonBraunFriction::new(3.0e4).expect("valid")),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Without walls and gravity the contact forces of a random cluster (2
    /// to 26 grains of random radius and velocity on a jittered lattice,
    /// pressed together) sum to zero and their moments about the origin
    /// too, at every step, with friction on; a
    /// cluster that carries no contact force over the run is no test and is
    /// rejected (Walton–Braun takes an overlap a contact starts with as
    /// permanent: it carries force only once the grains press on).
    #[test]
    fn contact_forces_obey_newtons_third_law_and_balance_moments(
        grains in prop::collection::vec((prop::array::uniform3(-5.0e-6f64..5.0e-6), 0.45e-3f64..0.55e-3, prop::array::uniform3(-0.5f64..0.5)), 2..27),
    ) {
        // on a jittered cubic lattice of 1.05 mm: neighbours overlap by at
        // most 0.06 mm, below 30 % of their effective radius
        let grains: Vec<([f64; 3], f64, [f64; 3])> = grains
            .iter()
            .enumerate()
            .map(|(k, (jitter, r, v))| {
                let site = [(k % 3) as f64, ((k / 3) % 3) as f64, (k / 9) as f64];
                (std::array::from_fn(|c| 1.05e-3 * site[c] + jitter[c]), *r, *v)
            })
            .collect();
        let materials = MaterialTable::single(Material::ICE).expect("valid");
        let mut p = Particles::new();
        // the grains fall towards their centre (1 m/s) on top of their own
        // velocities, so that touching pairs press on
        let centre = grains.iter().map(|g| DVec3::from(g.0)).sum::<DVec3>() / grains.len() as f64;
        for (x, r, v) in &grains {
            let x = DVec3::from(*x);
            let inwards = (centre - x).normalize_or_zero();
            let spec = ParticleSpec::new(x, *r).with_velocity(DVec3::from(*v) + inwards);
            p.add(spec, &materials).expect("valid");
        }
        let mut loaded = false;
        let mut sim = SimulationBuilder::new(p, materials, model()).build().expect("valid");
        for _ in 0..20 {
            sim.step().expect("stable");
            let p = sim.particles();
            let total: DVec3 = p.force.iter().sum();
            let moment: DVec3 = (0..p.len()).map(|i| p.position[i].cross(p.force[i]) + p.torque[i]).sum();
            let scale: f64 = p.force.iter().map(|f| f.length()).sum::<f64>() + 1e-30;
            loaded |= scale > 1e-30;
            prop_assert!(total.length() <= 1e-12 * scale, "net force {total} of {scale}");
            prop_assert!(moment.length() <= 1e-12 * scale * 1e-2, "net moment {moment}");
        }
        prop_assume!(loaded);
    }
}

fn one_grain() -> (Particles, MaterialTable) {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    p.add(ParticleSpec::new(DVec3::new(0.0, 0.0, 1e-3), 0.5e-3), &materials)
        .expect("valid");
    (p, materials)
}

#[test]
fn bad_scenes_give_typed_errors() {
    let (p, m) = one_grain();
    match SimulationBuilder::new(p, m, model())
        .time_step(TimeStep::Fixed(1e-3))
        .build()
    {
        Err(e @ SetupError::TimeStepTooLarge { .. }) => println!("{e}"),
        other => panic!("expected TimeStepTooLarge, got {other:?}"),
    }
    let (p, m) = one_grain();
    assert!(matches!(
        SimulationBuilder::new(p, m, model())
            .time_step(TimeStep::Fixed(-1.0))
            .build(),
        Err(SetupError::Param(ParamError::OutOfRange { field: "time step", .. }))
    ));
    let (p, m) = one_grain();
    assert!(matches!(
        SimulationBuilder::new(p, m, model())
            .time_step(TimeStep::Auto { safety: 1.5 })
            .build(),
        Err(SetupError::Param(ParamError::OutOfRange {
            field: "time step safety factor",
            ..
        }))
    ));
    let (p, m) = one_grain();
    assert!(matches!(
        SimulationBuilder::new(p, m, model()).threads(0).build(),
        Err(SetupError::Threads { .. })
    ));
    // pinning and polling apply to the simulation's own pool only
    for (pin, spin) in [(true, false), (false, true)] {
        let (p, m) = one_grain();
        match SimulationBuilder::new(p, m, model())
            .pin_threads(pin)
            .spin_wait(spin)
            .build()
        {
            Err(e @ SetupError::Threads { threads: 0, .. }) => {
                assert!(e.to_string().contains("threads(n)"), "{e}");
            }
            other => panic!("pinning or polling without a pool of its own must fail: {other:?}"),
        }
        let (p, m) = one_grain();
        assert!(SimulationBuilder::new(p, m, model())
            .threads(2)
            .pin_threads(pin)
            .spin_wait(spin)
            .build()
            .is_ok());
    }
    let (p, m) = one_grain();
    assert!(matches!(
        SimulationBuilder::new(p, m, model()).skin(0.0).build(),
        Err(SetupError::Param(ParamError::OutOfRange { field: "skin", .. }))
    ));
    let (p, m) = one_grain();
    assert!(matches!(
        SimulationBuilder::new(p, m, model())
            .gravity(DVec3::new(f64::NAN, 0.0, 0.0))
            .build(),
        Err(SetupError::Param(ParamError::NotFinite { field: "gravity", .. }))
    ));
    let (p, m) = one_grain();
    let wall = Wall::new(DVec3::ZERO, DVec3::Z).expect("valid").with_material(4);
    assert!(matches!(
        SimulationBuilder::new(p, m, model()).wall(wall).build(),
        Err(SetupError::Param(ParamError::BadIndex {
            field: "material",
            value: 4,
            ..
        }))
    ));
    let (p, m) = one_grain();
    let domain = Domain::new(DVec3::splat(1.0), DVec3::splat(2.0)).expect("valid");
    assert!(matches!(
        SimulationBuilder::new(p, m, model()).domain(domain).build(),
        Err(SetupError::OutsideDomain { .. })
    ));
    let m = MaterialTable::single(Material::ICE).expect("valid");
    assert!(matches!(
        SimulationBuilder::new(Particles::new(), m, model()).build(),
        Err(SetupError::Missing(_))
    ));
    // law constructors
    assert!(WaltonBraun::new(1.0, 0.5).is_err());
    assert!(WaltonBraunFriction::new(1.0)
        .expect("valid")
        .with_exponent(1.0)
        .is_err());
    assert!(snow_contact::normal::LinearSpringDashpot::new(1.0, snow_contact::normal::Damping::Rate(-1.0)).is_err());
    assert!(snow_integrate::LocalDamping::new(1.0).is_err());
    assert!(snow_integrate::StabilityMonitor::new(0.0).is_err());
}

#[test]
fn a_grain_leaving_the_domain_stops_the_run() {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    p.add(
        ParticleSpec::new(DVec3::ZERO, 0.5e-3).with_velocity(DVec3::new(1.0, 0.0, 0.0)),
        &materials,
    )
    .expect("valid");
    let domain = Domain::new(DVec3::splat(-1e-3), DVec3::splat(1e-3)).expect("valid");
    let mut sim = SimulationBuilder::new(p, materials, model())
        .domain(domain)
        .build()
        .expect("valid");
    let err = sim.run(100_000).expect_err("the grain flies out");
    assert!(matches!(err, snow_sim::RunError::LeftDomain { grain: 0, .. }), "{err}");
}

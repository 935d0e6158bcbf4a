//! A scheme that acts per grain gives every grain the same bits when its
//! half steps (the first, the closing kick, and the two joined) are done
//! range by range (as the force pass does) as when they are done on the
//! whole store at once.

use glam::{DQuat, DVec3};
use proptest::prelude::*;
use snow_core::{KinematicsMut, Material, MaterialTable, MotionKind, ParticleSpec, Particles};
use snow_integrate::{Integrator, SymplecticEuler, VelocityVerlet};

/// One grain: velocity, spin, force, torque (scaled to the grain) and motion
/// kind (0 free, 1 prescribed, 2 fixed).
type GrainState = ([f64; 3], [f64; 3], [f64; 3], [f64; 3], u8);

/// Grains in these states, at distinct places.
fn store(grains: &[GrainState]) -> Particles {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    for (k, &(v, w, _, _, kind)) in grains.iter().enumerate() {
        let motion = [MotionKind::Free, MotionKind::Prescribed, MotionKind::Fixed][kind as usize % 3];
        let spec = ParticleSpec::new(DVec3::new(k as f64 * 1e-3, 0.0, 0.0), 0.4e-3)
            .with_velocity(DVec3::from_array(v))
            .with_angular_velocity(DVec3::from_array(w))
            .with_motion(motion);
        p.add(spec, &materials).expect("valid grain");
    }
    let k = p.kinematics_mut();
    for (i, &(_, _, f, t, _)) in grains.iter().enumerate() {
        k.force[i] = DVec3::from_array(f) * 1e-6;
        k.torque[i] = DVec3::from_array(t) * 1e-10;
    }
    p
}

/// Positions, velocities, spins and orientations, as bits.
fn bits(p: &Particles) -> Vec<[u64; 13]> {
    (0..p.len())
        .map(|i| {
            let (x, v, w) = (p.position[i], p.velocity[i], p.angular_velocity[i]);
            let q: DQuat = p.orientation[i];
            let mut b = [0; 13];
            for (slot, value) in b
                .iter_mut()
                .zip([x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z, q.x, q.y, q.z, q.w])
            {
                *slot = value.to_bits();
            }
            b
        })
        .collect()
}

/// A half step on the whole store.
type Whole<'a> = &'a dyn Fn(&mut Particles);
/// The same half step on one range of grains.
type Ranged<'a> = &'a dyn Fn(KinematicsMut<'_>);

fn vector() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-10.0..10.0f64)
}

proptest! {
    #[test]
    fn ranges_give_the_bits_of_the_whole_store(
        grains in prop::collection::vec((vector(), vector(), vector(), vector(), 0u8..3), 1..40),
        cuts in prop::collection::vec(0usize..40, 0..5),
        ending in 1e-7..1e-5f64,
        next in 1e-7..1e-5f64,
    ) {
        let schemes: [Box<dyn Integrator>; 4] = [
            Box::new(VelocityVerlet::new()),
            Box::new(VelocityVerlet::without_orientation()),
            Box::new(SymplecticEuler::new()),
            Box::new(SymplecticEuler::without_orientation()),
        ];
        for scheme in &schemes {
            let Some(per_grain) = scheme.per_grain() else {
                return Err(TestCaseError::fail(format!("{} has no per-grain step", scheme.name())));
            };
            let mut cuts: Vec<usize> = cuts.iter().map(|&c| c.min(grains.len())).collect();
            cuts.sort_unstable();
            // each half step and the joined one, on the whole store and range by range
            let halves: [(&str, Whole<'_>, Ranged<'_>); 3] = [
                ("predict", &|p| scheme.predict(p, next), &|g| per_grain.predict_range(g, next)),
                ("correct", &|p| scheme.correct(p, ending), &|g| per_grain.correct_range(g, ending)),
                (
                    "correct_and_predict",
                    &|p| scheme.correct_and_predict(p, ending, next),
                    &|g| per_grain.correct_and_predict_range(g, ending, next),
                ),
            ];
            for (name, whole_step, range_step) in halves {
                let mut whole = store(&grains);
                whole_step(&mut whole);

                let mut ranged = store(&grains);
                let mut rest = ranged.kinematics_mut();
                let mut done = 0;
                for &cut in &cuts {
                    let (range, tail) = rest.split_at(cut - done);
                    range_step(range);
                    (rest, done) = (tail, cut);
                }
                range_step(rest);
                prop_assert!(bits(&whole) == bits(&ranged), "{} {name}: ranges differ from the whole store", scheme.name());
            }
            // and the joined step did something (free grains move)
            let mut whole = store(&grains);
            scheme.correct_and_predict(&mut whole, ending, next);
            prop_assert!(bits(&whole) != bits(&store(&grains)) || grains.iter().all(|g| g.4 % 3 == 2));
        }
    }
}

#[test]
fn a_split_beyond_the_end_keeps_every_grain_in_the_first_part() {
    let mut p = store(&[([1.0; 3], [0.0; 3], [0.0; 3], [0.0; 3], 0); 3]);
    let (head, tail) = p.kinematics_mut().split_at(7);
    assert_eq!((head.len(), tail.len()), (3, 0));
    let (head, tail) = p.kinematics_mut().split_at(1);
    assert_eq!((head.len(), tail.len()), (1, 2));
    assert!(tail.split_at(0).0.is_empty());
}

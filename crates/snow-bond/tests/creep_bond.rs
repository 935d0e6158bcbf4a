//! Properties of a creeping bond: objective under rigid rotation, and creep
//! only ever releases stored energy.

use proptest::prelude::*;
use snow_bond::testing::bond_case;
use snow_bond::{BeamBond, BondLaw, NeckLength, ShearDeformation};
use snow_core::StepContext;

proptest! {
    /// Relaxing a deformed bond and then rotating the whole state rigidly
    /// gives the rotated loads of relaxing the rotated state: the creep
    /// update is objective.
    #[test]
    fn creep_is_objective(case in bond_case(1e-3), normal in 0.0f64..1.0, twist in 0.0f64..1.0) {
        let law = BeamBond::ice();
        let ctx = StepContext::new(1e-7, 0.0);
        let k = case.deformed;
        let moved = k.rigidly_moved(case.rotation, case.pivot, case.shift, glam::DVec3::ZERO, glam::DVec3::ZERO);
        let mut a = case.bond(false);
        a.relax(&k, &a.deformation(&k), normal, twist);
        let mut b = case.bond(false);
        b.relax(&moved, &b.deformation(&moved), normal, twist);
        let fa = law.force(&a, &k, &mut [], &ctx);
        let fb = law.force(&b, &moved, &mut [], &ctx);
        let scale = fa.force.length() + 1e-9 * law.stiffness(&a).translational * a.rest_length();
        prop_assert!((fb.force - case.rotation * fa.force).length() <= 1e-6 * scale);
        let mscale = fa.torque_i.length().max(fa.torque_j.length()) + 1e-9 * law.stiffness(&a).rotational;
        prop_assert!((fb.torque_j - case.rotation * fa.torque_j).length() <= 1e-6 * mscale);
    }

    /// At fixed kinematics, relaxing any fraction of the deformation never
    /// raises the stored energy, and relaxing all of it leaves (almost)
    /// none.
    #[test]
    fn creep_only_releases_energy(case in bond_case(1e-3), normal in 0.0f64..1.0, twist in 0.0f64..1.0) {
        let law = BeamBond::ice();
        let ctx = StepContext::new(1e-7, 0.0);
        let k = case.deformed;
        let bond = case.bond(false);
        let before = law.force(&bond, &k, &mut [], &ctx).energy;
        let mut relaxed = bond;
        relaxed.relax(&k, &bond.deformation(&k), normal, twist);
        let after = law.force(&relaxed, &k, &mut [], &ctx).energy;
        prop_assert!(after <= before * (1.0 + 1e-6) + 1e-30, "{after:e} > {before:e}");
        let mut flat = bond;
        flat.relax(&k, &bond.deformation(&k), 0.0, 0.0);
        let rest = law.force(&flat, &k, &mut [], &ctx).energy;
        prop_assert!(rest <= 1e-6 * before + 1e-30, "fully relaxed energy {rest:e} of {before:e}");
    }
}

proptest! {
    /// A deformed neck that grows by sintering keeps its loads: the new ice
    /// is deposited unstressed, so growth does no work. For the beam laws
    /// (full-length, Euler–Bernoulli, and a short neck between rigid arms)
    /// force and moments stay within 1 % of their magnitude for strains up
    /// to 1e-3 and growth up to threefold (the rest length moves with the
    /// stretch, a first-order effect; 0.2 % is too tight).
    #[test]
    fn a_growing_neck_keeps_its_loads(case in bond_case(1e-3), growth in 1.0f64..3.0) {
        let ctx = StepContext::new(1e-7, 0.0);
        let k = case.deformed;
        let laws = [
            BeamBond::ice(),
            BeamBond::ice().with_shear(ShearDeformation::EulerBernoulli),
            BeamBond::ice().with_neck_length(NeckLength::RadiusMultiple(1.0)).expect("a valid neck"),
        ];
        for law in laws {
            let bond = case.bond(false);
            let before = law.force(&bond, &k, &mut [], &ctx);
            let thicker = law.grown(&bond, &k, growth * bond.radius()).expect("a larger radius");
            prop_assert!((thicker.radius() - growth * bond.radius()).abs() <= 1e-15 * thicker.radius());
            let after = law.force(&thicker, &k, &mut [], &ctx);
            let scale = before.force.length() + 1e-9 * law.stiffness(&bond).translational * bond.rest_length();
            let mscale = before.torque_i.length().max(before.torque_j.length()) + 1e-9 * law.stiffness(&bond).rotational;
            prop_assert!((after.force - before.force).length() <= 1e-2 * scale, "{:?} -> {:?}", before.force, after.force);
            prop_assert!((after.torque_i - before.torque_i).length() <= 1e-2 * mscale);
            prop_assert!((after.torque_j - before.torque_j).length() <= 1e-2 * mscale);
        }
    }

    /// Growth is objective: growing a neck in a rigidly moved state gives
    /// the rotated loads of growing it in the original state.
    #[test]
    fn growth_is_objective(case in bond_case(1e-3), growth in 1.0f64..3.0) {
        let law = BeamBond::ice();
        let ctx = StepContext::new(1e-7, 0.0);
        let k = case.deformed;
        let moved = k.rigidly_moved(case.rotation, case.pivot, case.shift, glam::DVec3::ZERO, glam::DVec3::ZERO);
        let bond = case.bond(false);
        let a = law.grown(&bond, &k, growth * bond.radius()).expect("a larger radius");
        let b = law.grown(&bond, &moved, growth * bond.radius()).expect("a larger radius");
        let fa = law.force(&a, &k, &mut [], &ctx);
        let fb = law.force(&b, &moved, &mut [], &ctx);
        let scale = fa.force.length() + 1e-9 * law.stiffness(&a).translational * a.rest_length();
        prop_assert!((fb.force - case.rotation * fa.force).length() <= 1e-6 * scale);
    }
}

//! # snow-bond
//!
//! Ice bonds between grains. A [`Bond`] is the rest state of one ice neck
//! (radius, rest length, both grains' orientations at bonding); a
//! [`BondLaw`] turns the kinematics of its two grains into balanced forces
//! and moments ([`BeamBond`] is the elastic Timoshenko beam); a
//! [`RuptureCriterion`] decides when it breaks ([`MaxStress`],
//! [`MohrCoulomb`]); a [`BondFormation`] rule freezes touching grains
//! together ([`SustainedContact`]); [`creep`] holds Glen's flow law and
//! the stable update of a creeping (Maxwell) degree of freedom, for the
//! time-dependent bonds to come; a [`SinteringLaw`] grows necks
//! ([`HobbsMason`], with optional pressure sintering). [`BondModel`] composes the three and
//! [`BondStore`] holds the bonds of a scene. With the feature `testing`,
//! `testing` checks any bond law for the invariants every law must keep.
//!
//! SI units throughout.

pub mod batch;
pub mod beam;
pub mod bond;
pub mod creep;
pub mod formation;
pub mod kinematics;
pub mod law;
pub mod rupture;
pub mod sintering;
pub mod store;
#[cfg(feature = "testing")]
pub mod testing;

pub use beam::{BeamBond, BeamStiffness, NeckLength, ShearDeformation};
pub use bond::{Bond, BondOrigin, ElasticFractions};
pub use formation::{BondFormation, ContactState, SustainedContact};
pub use kinematics::{BondDeformation, BondEnd, BondKinematics};
pub use law::{balanced, BondForce, BondLaw, BondLoad, BondStiffness, BondStress};
pub use rupture::{
    ice_tensile_strength, MaxStress, MohrCoulomb, RuptureCriterion, RuptureEvent, RuptureMode, Unbreakable,
};
pub use sintering::{HobbsMason, Neck, SinteringLaw};
pub use store::{BondColumns, BondStore};

/// The bond laws of a simulation: how bonds deform, when they break, when
/// new ones form and how their necks grow.
#[derive(Debug)]
pub struct BondModel {
    law: Box<dyn BondLaw>,
    rupture: Box<dyn RuptureCriterion>,
    formation: Option<Box<dyn BondFormation>>,
    sintering: Option<Box<dyn SinteringLaw>>,
    creep: Option<(Box<dyn creep::CreepLaw>, creep::CreepScheme)>,
}

impl BondModel {
    /// Bonds obeying `law` that never break and never form during a run.
    pub fn new(law: Box<dyn BondLaw>) -> Self {
        Self {
            law,
            rupture: Box::new(Unbreakable),
            formation: None,
            sintering: None,
            creep: None,
        }
    }

    /// The same model with bonds that creep by `law`, advanced by `scheme`
    /// (see [`creep::relax_bond`]); needs a bond law with
    /// [`BondLaw::moduli`].
    pub fn with_creep(mut self, law: Box<dyn creep::CreepLaw>, scheme: creep::CreepScheme) -> Self {
        self.creep = Some((law, scheme));
        self
    }

    /// The creep law and its scheme, if bonds creep.
    pub fn creep(&self) -> Option<(&dyn creep::CreepLaw, creep::CreepScheme)> {
        self.creep.as_ref().map(|(l, s)| (l.as_ref(), *s))
    }

    /// The same model with necks that grow by this sintering law.
    pub fn with_sintering(mut self, sintering: Box<dyn SinteringLaw>) -> Self {
        self.sintering = Some(sintering);
        self
    }

    /// The sintering law, if necks grow.
    pub fn sintering(&self) -> Option<&dyn SinteringLaw> {
        self.sintering.as_deref()
    }

    /// The same model with this rupture criterion.
    pub fn with_rupture(mut self, rupture: Box<dyn RuptureCriterion>) -> Self {
        self.rupture = rupture;
        self
    }

    /// The same model with this formation rule.
    pub fn with_formation(mut self, formation: Box<dyn BondFormation>) -> Self {
        self.formation = Some(formation);
        self
    }

    /// The bond law.
    pub fn law(&self) -> &dyn BondLaw {
        self.law.as_ref()
    }

    /// The rupture criterion.
    pub fn rupture(&self) -> &dyn RuptureCriterion {
        self.rupture.as_ref()
    }

    /// The formation rule, if bonds form during a run.
    pub fn formation(&self) -> Option<&dyn BondFormation> {
        self.formation.as_deref()
    }
}

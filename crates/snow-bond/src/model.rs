//! The composition of a simulation's bond laws.

use snow_core::ParamError;

use crate::creep;
use crate::{BondFormation, BondLaw, RuptureCriterion, SinteringLaw, Unbreakable};

/// The bond laws of a simulation: how bonds deform, when they break, when
/// new ones form and how their necks grow.
#[derive(Debug)]
pub struct BondModel {
    law: Box<dyn BondLaw>,
    rupture: Box<dyn RuptureCriterion>,
    formation: Option<Box<dyn BondFormation>>,
    sintering: Option<Box<dyn SinteringLaw>>,
    creep: Option<(Box<dyn creep::CreepLaw>, creep::CreepScheme)>,
    slow_interval: u64,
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
            slow_interval: 1,
        }
    }

    /// The same model with its slow laws (creep, sintering, bond
    /// formation) looked at every `steps`-th step instead of every step
    /// (default 1): a law that is due then acts over the whole time since
    /// it last acted, so no time is lost, but its effect lags by up to
    /// `steps` − 1 steps. The `slow-laws` study measures what a larger
    /// interval saves and costs. Refused unless `steps` ≥ 1.
    pub fn with_slow_interval(mut self, steps: u64) -> Result<Self, ParamError> {
        if steps == 0 {
            return Err(ParamError::OutOfRange {
                field: "slow-law interval",
                value: 0.0,
                unit: "steps",
                valid: "[1, inf), an integer",
            });
        }
        self.slow_interval = steps;
        Ok(self)
    }

    /// Steps between two looks at the slow laws (≥ 1).
    pub fn slow_interval(&self) -> u64 {
        self.slow_interval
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

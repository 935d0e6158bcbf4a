//! [`LawBundle`]: the contact and bond laws of an experiment, and
//! [`SnowLaws`]: the parameters of the snow laws the rigs use by default.

use serde::{Deserialize, Serialize};
use snow_bond::creep::{CreepLaw, CreepScheme, GlenCreep, ZERO_CELSIUS};
use snow_bond::{
    BeamBond, BondFormation, BondLaw, BondModel, HobbsMason, MaxStress, NeckLength, RuptureCriterion, SinteredContact,
    SinteringLaw, SustainedContact,
};
use snow_contact::normal::WaltonBraun;
use snow_contact::tangential::CoulombSpring;
use snow_contact::{ContactModel, NormalLaw, TangentialLaw};
use snow_core::error::{check_non_negative, check_positive};
use snow_core::{Material, ParamError};

use super::pieces::{
    BondLawPiece, CreepPiece, FormationPiece, NormalPiece, RupturePiece, SinteringPiece, TangentialPiece,
};

/// Which neck growth the snow bonds have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sintering {
    /// No growth.
    None,
    /// Free sintering by vapour transport (Hobbs–Mason).
    Free,
    /// Free sintering and pressure sintering of compressed necks by creep.
    Pressure,
}

/// The neck strength (σ_t = τ_c) of the snow model calibrated against the
/// failure strain of brittle snow, 0.05–0.1 % (Schweizer 1998, Ann.
/// Glaciol. 26, and its ISSW 1996 version), on the grown sample at
/// 408 kg/m³, N_b = 4.5, r_b/r_g = 0.3, −2 °C and 4e-2 1/s, Pa: the one
/// calibrated parameter of the model (`snow-dem calibrate --config
/// docs/calibration/bond_strength.toml`; docs/calibration.md). The
/// laboratory strength of ice, 0.7–3.1 MPa with a Weibull modulus near 5
/// (Petrovic 2003), does not carry over to the volume of a neck.
pub const CALIBRATED_NECK_STRENGTH: f64 = 1.3128e7;

/// The parameters of the snow laws: Walton–Braun contacts with Coulomb
/// friction, Timoshenko beam bonds of ice that break at a maximum rim
/// stress, creep by Glen's law, Hobbs–Mason sintering and bond formation
/// after sustained contact. SI units; [`SnowLaws::default`] is the model
/// of docs/compression.md ("Model"), each value with its source below.
/// [`SnowLaws::bundle`] makes the laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SnowLaws {
    /// Walton–Braun loading stiffness K₁, N/m. Default 2e5: below a bond's
    /// axial stiffness, so that the bonds (not the contacts' unloading
    /// stiffness K₁/e²) set the time step (docs/compression.md).
    pub contact_stiffness: f64,
    /// Walton–Braun restitution e (K₂ = K₁/e²), in (0, 1]. Default 0.5,
    /// the restitution of `Material::ICE` (docs/contact-laws.md).
    pub contact_restitution: f64,
    /// Tangential stiffness over K₁. Default 2/7: equal normal and
    /// tangential periods (docs/contact-laws.md, `CoulombSpring`).
    pub tangential_ratio: f64,
    /// Coulomb friction coefficient μ, ≥ 0. Default 0.3, the friction of
    /// `Material::ICE` (docs/contact-laws.md).
    pub friction: f64,
    /// Young's modulus E of the bonds, Pa. Default 9 GPa, polycrystalline
    /// ice (`Material::ICE`, docs/bonds.md).
    pub bond_youngs_modulus: f64,
    /// Poisson ratio ν of the bonds, in (−1, 0.5). Default 0.32, ice
    /// (`Material::ICE`).
    pub bond_poisson_ratio: f64,
    /// Neck length over bond radius λ (a neck between rigid arms to the
    /// grain centres), ≥ 0; 0 (the default): the neck spans the whole
    /// centre distance.
    pub neck_length: f64,
    /// Bond tensile strength σ_t, Pa. Default 1.1 MPa, sintered necks
    /// (Bahaloo et al., J. Appl. Phys. 2022, doi 10.1063/5.0073824).
    pub tensile_strength: f64,
    /// Bond shear strength τ_c, Pa. Default 1.1 MPa (one threshold for both
    /// is common practice; Potyondy & Cundall 2004).
    pub shear_strength: f64,
    /// Whether bonds creep (Glen's law, as Maxwell elements). Default yes.
    pub creep: bool,
    /// How creep is advanced. Default backward Euler (stable for any step).
    pub creep_scheme: CreepScheme,
    /// Glen exponent n, ≥ 1. Default 3 (Cuffey & Paterson, *The Physics of
    /// Glaciers*, 4th ed. 2010, Table 3.4).
    pub glen_exponent: f64,
    /// Glen rate factor A* at the reference temperature, Pa⁻ⁿ s⁻¹. Default
    /// 3.5e-25 Pa⁻³ s⁻¹ at −10 °C (Cuffey & Paterson 2010).
    pub glen_rate_factor: f64,
    /// Reference temperature T* of A*, K. Default 263.15 K (−10 °C).
    pub glen_reference_temperature: f64,
    /// Glen activation energy below T*, J/mol. Default 60 kJ/mol (Cuffey &
    /// Paterson 2010).
    pub glen_activation_cold: f64,
    /// Glen activation energy above T*, J/mol. Default 115 kJ/mol (Cuffey &
    /// Paterson 2010).
    pub glen_activation_warm: f64,
    /// Enhancement factor on A*, > 0. Default 1 (Cuffey & Paterson's ice);
    /// a sensitivity parameter for studies of the creep rate, not a
    /// calibration.
    pub creep_enhancement: f64,
    /// Neck growth. Default free sintering.
    pub sintering: Sintering,
    /// Hobbs–Mason exponent n, > 1. Default 5 (Hobbs & Mason, Phil. Mag. 9
    /// (1964) 181).
    pub sintering_n: f64,
    /// Hobbs–Mason exponent m, ≥ 0. Default 3 (Hobbs & Mason 1964).
    pub sintering_m: f64,
    /// Hobbs–Mason rate B* at the reference temperature, m^m/s. Default
    /// 3.5e-18, illustrative: x/r = 0.3 after one day for r = 0.5 mm
    /// (docs/creep-and-sintering.md).
    pub sintering_rate: f64,
    /// Reference temperature T* of B*, K. Default 263.15 K (−10 °C).
    pub sintering_reference_temperature: f64,
    /// Sintering activation energy, J/mol. Default 41.4 kJ/mol (Bahaloo et
    /// al. 2022).
    pub sintering_activation_energy: f64,
    /// Largest neck over grain radius, in (0, 1]. Default 1 (geometric
    /// bound: a neck as wide as the grain).
    pub max_neck_ratio: f64,
    /// Pressure-sintering factor c_h (Wilkinson & Ashby form), > 0. Default
    /// 1 (order-one calibration); used with [`Sintering::Pressure`].
    pub pressure_sintering_factor: f64,
    /// Contact time after which touching grains freeze into a bond, s of
    /// physical time; 0: no new bonds. Default 1 s (docs/compression.md;
    /// docs/references.md).
    pub formation_time: f64,
    /// Smallest overlap over effective radius for a bond to form, ≥ 0.
    /// Default 1e-4 (`SustainedContact`).
    pub formation_overlap: f64,
    /// Radius of a new bond over the contact radius, > 0. Default 1
    /// (`SustainedContact`).
    pub formation_radius_factor: f64,
    /// Whether a new bond's neck has sintered since its grains first
    /// touched (`SinteredContact`, with the free part of the sintering law)
    /// rather than starting at the contact radius (`SustainedContact`).
    /// Default no (docs/compression.md, "Re-bonding").
    pub formation_sinters: bool,
}

impl Default for SnowLaws {
    fn default() -> Self {
        Self {
            contact_stiffness: 2.0e5,
            contact_restitution: 0.5,
            tangential_ratio: 2.0 / 7.0,
            friction: 0.3,
            bond_youngs_modulus: Material::ICE.youngs_modulus,
            bond_poisson_ratio: Material::ICE.poisson_ratio,
            neck_length: 0.0,
            tensile_strength: 1.1e6,
            shear_strength: 1.1e6,
            creep: true,
            creep_scheme: CreepScheme::BackwardEuler,
            glen_exponent: 3.0,
            glen_rate_factor: 3.5e-25,
            glen_reference_temperature: ZERO_CELSIUS - 10.0,
            glen_activation_cold: 60.0e3,
            glen_activation_warm: 115.0e3,
            creep_enhancement: 1.0,
            sintering: Sintering::Free,
            sintering_n: 5.0,
            sintering_m: 3.0,
            sintering_rate: 3.5e-18,
            sintering_reference_temperature: ZERO_CELSIUS - 10.0,
            sintering_activation_energy: 41.4e3,
            max_neck_ratio: 1.0,
            pressure_sintering_factor: 1.0,
            formation_time: 1.0,
            formation_overlap: 1e-4,
            formation_radius_factor: 1.0,
            formation_sinters: false,
        }
    }
}

impl SnowLaws {
    /// The Walton–Braun normal law: K₁ = `contact_stiffness`, K₂ = K₁/e².
    pub fn normal(&self) -> Result<WaltonBraun, ParamError> {
        WaltonBraun::from_restitution(self.contact_stiffness, self.contact_restitution)
    }

    /// The Coulomb spring: k_t = `tangential_ratio` × K₁, μ = `friction`.
    pub fn tangential(&self) -> Result<CoulombSpring, ParamError> {
        CoulombSpring::new(self.tangential_ratio * self.contact_stiffness)?.with_friction(self.friction)
    }

    /// The beam bond of ice, with the neck length.
    pub fn bond_law(&self) -> Result<BeamBond, ParamError> {
        check_non_negative("neck length / bond radius", self.neck_length, "1")?;
        let neck = if self.neck_length > 0.0 {
            NeckLength::RadiusMultiple(self.neck_length)
        } else {
            NeckLength::CentreDistance
        };
        BeamBond::new(self.bond_youngs_modulus, self.bond_poisson_ratio)?.with_neck_length(neck)
    }

    /// Glen's law of ice, A* enhanced by `creep_enhancement` (used by creep
    /// and by pressure sintering, whether bonds creep or not).
    pub fn ice_creep(&self) -> Result<GlenCreep, ParamError> {
        check_positive("creep enhancement factor", self.creep_enhancement, "1")?;
        GlenCreep::arrhenius(
            self.glen_exponent,
            self.glen_rate_factor * self.creep_enhancement,
            self.glen_reference_temperature,
            self.glen_activation_cold,
            self.glen_activation_warm,
        )
    }

    /// The maximum-stress rupture criterion.
    pub fn rupture(&self) -> Result<MaxStress, ParamError> {
        MaxStress::new(self.tensile_strength, self.shear_strength)
    }

    /// Hobbs–Mason sintering as [`SnowLaws::sintering`] asks (none, free,
    /// or free and pressure sintering by [`SnowLaws::ice_creep`]).
    pub fn sintering_law(&self) -> Result<Option<HobbsMason>, ParamError> {
        let free = || -> Result<HobbsMason, ParamError> {
            HobbsMason::new(
                self.sintering_n,
                self.sintering_m,
                self.sintering_rate,
                self.sintering_reference_temperature,
                self.sintering_activation_energy,
            )?
            .with_max_ratio(self.max_neck_ratio)
        };
        Ok(match self.sintering {
            Sintering::None => None,
            Sintering::Free => Some(free()?),
            Sintering::Pressure => {
                Some(free()?.with_pressure_sintering(self.ice_creep()?, self.pressure_sintering_factor)?)
            }
        })
    }

    /// Bond formation after sustained contact, if `formation_time` > 0.
    pub fn formation(&self) -> Result<Option<SustainedContact>, ParamError> {
        check_non_negative("bond formation time", self.formation_time, "s")?;
        if self.formation_time > 0.0 {
            SustainedContact::new(
                self.formation_time,
                self.formation_overlap,
                self.formation_radius_factor,
            )
            .map(Some)
        } else {
            Ok(None)
        }
    }

    /// Bond formation as [`SnowLaws::formation`], with the neck sintered
    /// since first touch by the free part of the sintering law when
    /// `formation_sinters` is set (which needs a sintering law).
    pub fn formation_piece(&self) -> Result<Option<Box<dyn FormationPiece>>, ParamError> {
        let Some(contact) = self.formation()? else {
            return Ok(None);
        };
        if !self.formation_sinters {
            return Ok(Some(Box::new(contact)));
        }
        if self.sintering == Sintering::None {
            return Err(ParamError::Inconsistent(
                "new bonds that sinter from first touch (formation_sinters) need a sintering law; \
                 sintering is none"
                    .into(),
            ));
        }
        let free = SnowLaws {
            sintering: Sintering::Free,
            ..*self
        };
        let law = free
            .sintering_law()?
            .ok_or_else(|| ParamError::Inconsistent("free sintering made no law".into()))?;
        Ok(Some(Box::new(SinteredContact::new(contact, law))))
    }

    /// The laws, checked: an error names the parameter, its value and
    /// its valid range.
    pub fn bundle(&self) -> Result<LawBundle, ParamError> {
        let ice_creep = self.ice_creep()?;
        Ok(LawBundle {
            normal: Box::new(self.normal()?),
            tangential: Box::new(self.tangential()?),
            bond: Box::new(self.bond_law()?),
            creep: self
                .creep
                .then(|| (Box::new(ice_creep) as Box<dyn CreepPiece>, self.creep_scheme)),
            sintering: self.sintering_law()?.map(|s| Box::new(s) as Box<dyn SinteringPiece>),
            rupture: Box::new(self.rupture()?),
            formation: self.formation_piece()?,
        })
    }
}

/// The laws of an experiment: the contact model's pieces (normal and
/// tangential law) and the bond model's (bond law, creep law and its
/// scheme, sintering law, rupture criterion, formation rule). Creep,
/// sintering and formation are optional.
///
/// Any law type of the law crates' traits that is `Clone` can go in (see
/// [`super::pieces`]); the rigs copy the laws out of the bundle for every
/// simulation they build ([`LawBundle::contact_model`],
/// [`LawBundle::bond_model`]), so one bundle serves many runs.
///
/// ```
/// use snow_lab::laws::LawBundle;
/// use snow_bond::MohrCoulomb;
/// let laws = LawBundle::snow_default().with_rupture(MohrCoulomb::new(1.1e6, 0.5, 1.1e6).unwrap());
/// assert_eq!(laws.names().rupture, "MohrCoulomb");
/// assert_eq!(laws.names().bond, "BeamBond");
/// ```
#[derive(Debug)]
pub struct LawBundle {
    pub(super) normal: Box<dyn NormalPiece>,
    pub(super) tangential: Box<dyn TangentialPiece>,
    pub(super) bond: Box<dyn BondLawPiece>,
    pub(super) creep: Option<(Box<dyn CreepPiece>, CreepScheme)>,
    pub(super) sintering: Option<Box<dyn SinteringPiece>>,
    pub(super) rupture: Box<dyn RupturePiece>,
    pub(super) formation: Option<Box<dyn FormationPiece>>,
}

impl Clone for LawBundle {
    fn clone(&self) -> Self {
        Self {
            normal: self.normal.boxed_piece(),
            tangential: self.tangential.boxed_piece(),
            bond: self.bond.boxed_piece(),
            creep: self.creep.as_ref().map(|(l, s)| (l.boxed_piece(), *s)),
            sintering: self.sintering.as_ref().map(|l| l.boxed_piece()),
            rupture: self.rupture.boxed_piece(),
            formation: self.formation.as_ref().map(|l| l.boxed_piece()),
        }
    }
}

impl Default for LawBundle {
    /// [`LawBundle::snow_default`].
    fn default() -> Self {
        Self::snow_default()
    }
}

/// The names of a bundle's laws (`None`: the piece is off).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct LawNames {
    /// Normal contact law.
    pub normal: &'static str,
    /// Tangential contact law.
    pub tangential: &'static str,
    /// Bond law.
    pub bond: &'static str,
    /// Creep law.
    pub creep: Option<&'static str>,
    /// Sintering law.
    pub sintering: Option<&'static str>,
    /// Rupture criterion.
    pub rupture: &'static str,
    /// Formation rule.
    pub formation: Option<&'static str>,
}

impl LawBundle {
    /// The snow laws with their default parameters
    /// ([`SnowLaws::default`]): what the rigs use unless told otherwise.
    pub fn snow_default() -> Self {
        match SnowLaws::default().bundle() {
            Ok(laws) => laws,
            // constants, checked by the tests
            Err(e) => unreachable!("the default snow laws are valid: {e}"),
        }
    }

    /// The same bundle with this normal contact law.
    pub fn with_normal(mut self, law: impl NormalLaw + Clone + 'static) -> Self {
        self.normal = Box::new(law);
        self
    }

    /// The same bundle with this tangential contact law.
    pub fn with_tangential(mut self, law: impl TangentialLaw + Clone + 'static) -> Self {
        self.tangential = Box::new(law);
        self
    }

    /// The same bundle with this bond law.
    pub fn with_bond_law(mut self, law: impl BondLaw + Clone + 'static) -> Self {
        self.bond = Box::new(law);
        self
    }

    /// The same bundle with bonds that creep by `law`, advanced by
    /// `scheme` (the bond law must give its moduli, `BondLaw::moduli`).
    pub fn with_creep(mut self, law: impl CreepLaw + Clone + 'static, scheme: CreepScheme) -> Self {
        self.creep = Some((Box::new(law), scheme));
        self
    }

    /// The same bundle without creep.
    pub fn without_creep(mut self) -> Self {
        self.creep = None;
        self
    }

    /// The same bundle with necks that grow by `law`.
    pub fn with_sintering(mut self, law: impl SinteringLaw + Clone + 'static) -> Self {
        self.sintering = Some(Box::new(law));
        self
    }

    /// The same bundle without neck growth.
    pub fn without_sintering(mut self) -> Self {
        self.sintering = None;
        self
    }

    /// The same bundle with this rupture criterion.
    pub fn with_rupture(mut self, criterion: impl RuptureCriterion + Clone + 'static) -> Self {
        self.rupture = Box::new(criterion);
        self
    }

    /// The same bundle with this formation rule.
    pub fn with_formation(mut self, rule: impl BondFormation + Clone + 'static) -> Self {
        self.formation = Some(Box::new(rule));
        self
    }

    /// The same bundle without bond formation.
    pub fn without_formation(mut self) -> Self {
        self.formation = None;
        self
    }

    /// The normal contact law.
    pub fn normal(&self) -> &dyn NormalPiece {
        self.normal.as_ref()
    }

    /// The tangential contact law.
    pub fn tangential(&self) -> &dyn TangentialPiece {
        self.tangential.as_ref()
    }

    /// The bond law.
    pub fn bond_law(&self) -> &dyn BondLawPiece {
        self.bond.as_ref()
    }

    /// The creep law and its scheme, if bonds creep.
    pub fn creep(&self) -> Option<(&dyn CreepPiece, CreepScheme)> {
        self.creep.as_ref().map(|(l, s)| (l.as_ref(), *s))
    }

    /// The sintering law, if necks grow.
    pub fn sintering(&self) -> Option<&dyn SinteringPiece> {
        self.sintering.as_deref()
    }

    /// The rupture criterion.
    pub fn rupture(&self) -> &dyn RupturePiece {
        self.rupture.as_ref()
    }

    /// The formation rule, if bonds form during a run.
    pub fn formation(&self) -> Option<&dyn FormationPiece> {
        self.formation.as_deref()
    }

    /// The names of the laws.
    pub fn names(&self) -> LawNames {
        LawNames {
            normal: self.normal.name(),
            tangential: self.tangential.name(),
            bond: self.bond.name(),
            creep: self.creep.as_ref().map(|(l, _)| l.name()),
            sintering: self.sintering.as_ref().map(|l| l.name()),
            rupture: self.rupture.name(),
            formation: self.formation.as_ref().map(|l| l.name()),
        }
    }

    /// A contact model of copies of the contact laws.
    pub fn contact_model(&self) -> ContactModel {
        ContactModel::new(self.normal.boxed_law(), self.tangential.boxed_law())
    }

    /// A bond model of copies of the bond laws.
    pub fn bond_model(&self) -> BondModel {
        let mut bonds = BondModel::new(self.bond.boxed_law()).with_rupture(self.rupture.boxed_law());
        if let Some(sintering) = &self.sintering {
            bonds = bonds.with_sintering(sintering.boxed_law());
        }
        if let Some((creep, scheme)) = &self.creep {
            bonds = bonds.with_creep(creep.boxed_law(), *scheme);
        }
        if let Some(formation) = &self.formation {
            bonds = bonds.with_formation(formation.boxed_law());
        }
        bonds
    }
}

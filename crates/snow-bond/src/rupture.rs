//! When a bond breaks.

use std::fmt::Debug;

use snow_core::error::{check_open, check_positive};
use snow_core::{PairKey, ParamError, ParticleTag, StepContext};

use crate::batch::ForceBatch;
use crate::bond::Bond;
use crate::law::{BondLoad, BondStress};

/// How a bond failed. `#[non_exhaustive]`: a criterion of another kind
/// may add a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum RuptureMode {
    /// The tensile criterion alone was exceeded.
    Tension,
    /// The shear criterion alone was exceeded.
    Shear,
    /// More than one criterion at once.
    Mixed,
    /// The compressive criterion alone was exceeded.
    Compression,
}

impl RuptureMode {
    /// The mode from which criteria were exceeded (None if neither).
    pub fn from_flags(tension: bool, shear: bool) -> Option<Self> {
        match (tension, shear) {
            (true, true) => Some(Self::Mixed),
            (true, false) => Some(Self::Tension),
            (false, true) => Some(Self::Shear),
            (false, false) => None,
        }
    }

    /// The mode from which of the tensile, compressive and shear criteria
    /// were exceeded: the one, `Mixed` for more than one, None for none.
    pub fn from_limits(tension: bool, compression: bool, shear: bool) -> Option<Self> {
        match (tension, compression, shear) {
            (false, false, false) => None,
            (true, false, false) => Some(Self::Tension),
            (false, true, false) => Some(Self::Compression),
            (false, false, true) => Some(Self::Shear),
            _ => Some(Self::Mixed),
        }
    }

    /// Lower-case name, `"tension"`, `"shear"`, `"mixed"` or
    /// `"compression"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Tension => "tension",
            Self::Shear => "shear",
            Self::Mixed => "mixed",
            Self::Compression => "compression",
        }
    }
}

/// A bond that broke.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RuptureEvent {
    /// Time of rupture, s.
    pub time: f64,
    /// The bond's pair key.
    pub key: PairKey,
    /// Tags of its grains (lower first).
    pub grains: [ParticleTag; 2],
    /// How it failed.
    pub mode: RuptureMode,
    /// Peak stresses when it failed.
    pub stress: BondStress,
    /// Load when it failed.
    pub load: BondLoad,
}

impl RuptureEvent {
    /// A `RuptureEvent` of these fields, in the order they are declared (units as
    /// documented on each field). The struct is `#[non_exhaustive]`: a
    /// field added later gets a default here, so code that builds it with
    /// `new` keeps compiling.
    #[inline]
    pub const fn new(
        time: f64,
        key: PairKey,
        grains: [ParticleTag; 2],
        mode: RuptureMode,
        stress: BondStress,
        load: BondLoad,
    ) -> Self {
        Self {
            time,
            key,
            grains,
            mode,
            stress,
            load,
        }
    }
}

/// Decides whether a bond breaks under its current load.
pub trait RuptureCriterion: Send + Sync + Debug {
    /// Name of the criterion.
    fn name(&self) -> &'static str;

    /// The failure mode if `bond` breaks under `load` (with the peak rim
    /// stresses `stress`) in the step `ctx`, otherwise `None`.
    fn check(&self, bond: &Bond, load: &BondLoad, stress: &BondStress, ctx: &StepContext) -> Option<RuptureMode>;

    /// Checks a chunk of bonds with loads `loads` and stresses `stress` in
    /// the step `ctx`,
    /// appending (index in the chunk, mode) of each bond that breaks to
    /// `broken`, in order. One virtual call per chunk: the provided method is
    /// compiled for each criterion, so its calls of `check` are direct.
    fn check_batch(
        &self,
        bonds: &[Bond],
        loads: &ForceBatch,
        stress: &[BondStress],
        ctx: &StepContext,
        broken: &mut Vec<(usize, RuptureMode)>,
    ) {
        for (k, (bond, s)) in bonds.iter().zip(stress).enumerate() {
            if let Some(mode) = self.check(bond, &loads.load(k), s, ctx) {
                broken.push((k, mode));
            }
        }
    }
}

/// Ice tensile strength σ_t(T) = 0.996 + 0.0459 (273.15 − T) MPa
/// (Johnson & Hopkins 2005, as used in snow DEM; docs/references.md), Pa, for
/// T in K (valid below 273.15 K).
pub fn ice_tensile_strength(temperature_k: f64) -> f64 {
    (0.996 + 0.0459 * (273.15 - temperature_k)) * 1.0e6
}

/// `MaxStress`: a bond breaks when its peak tensile stress reaches σ_t or
/// its peak shear stress reaches τ_c.
///
/// # Model
/// σ_max = F_n/A + |M_b| r_b/I ≥ σ_t (tension) or
/// τ_max = |F_s|/A + |M_t| r_b/J ≥ τ_c (shear).
///
/// # Parameters
/// | symbol | unit | ice |
/// |---|---|---|
/// | σ_t | Pa | 1.1 MPa (sintered necks, Bahaloo et al. 2022) |
/// | τ_c | Pa | 1.1 MPa (one threshold for both is common practice) |
///
/// # References
/// Potyondy & Cundall, Int. J. Rock Mech. Min. Sci. 41 (2004) 1329;
/// Bahaloo et al., J. Appl. Phys. (2022), doi 10.1063/5.0073824.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaxStress {
    tensile_strength: f64,
    shear_strength: f64,
}

impl MaxStress {
    /// Strengths in tension `tensile_strength` and shear `shear_strength`, Pa.
    pub fn new(tensile_strength: f64, shear_strength: f64) -> Result<Self, ParamError> {
        Ok(Self {
            tensile_strength: check_positive("bond tensile strength", tensile_strength, "Pa")?,
            shear_strength: check_positive("bond shear strength", shear_strength, "Pa")?,
        })
    }

    /// Sintered ice necks: σ_t = τ_c = 1.1 MPa.
    pub fn ice() -> Self {
        Self {
            tensile_strength: 1.1e6,
            shear_strength: 1.1e6,
        }
    }

    /// Tensile strength σ_t, Pa.
    pub fn tensile_strength(&self) -> f64 {
        self.tensile_strength
    }

    /// Shear strength τ_c, Pa.
    pub fn shear_strength(&self) -> f64 {
        self.shear_strength
    }
}

impl RuptureCriterion for MaxStress {
    fn name(&self) -> &'static str {
        "MaxStress"
    }

    fn check(&self, _bond: &Bond, _load: &BondLoad, stress: &BondStress, _ctx: &StepContext) -> Option<RuptureMode> {
        RuptureMode::from_flags(
            stress.tensile >= self.tensile_strength,
            stress.shear >= self.shear_strength,
        )
    }
}

/// `MohrCoulomb`: shear strength that grows with compression, with a
/// tension cut-off.
///
/// # Model
/// With the mean normal stress σ_n = F_n/A (tension positive), the bond
/// breaks in shear when τ_max ≥ c − σ_n tan φ and in tension when
/// σ_max ≥ σ_t.
///
/// # Parameters
/// | symbol | unit | ice (typical) |
/// |---|---|---|
/// | c | Pa | 1.1 MPa |
/// | φ | rad | 0.5 (friction coefficient ≈ 0.55) |
/// | σ_t | Pa | 1.1 MPa |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MohrCoulomb {
    cohesion: f64,
    friction_angle: f64,
    tensile_strength: f64,
}

impl MohrCoulomb {
    /// Cohesion `cohesion` (Pa), friction angle `friction_angle` (rad, in
    /// (0, π/2)) and tension cut-off `tensile_strength` (Pa).
    pub fn new(cohesion: f64, friction_angle: f64, tensile_strength: f64) -> Result<Self, ParamError> {
        Ok(Self {
            cohesion: check_positive("Mohr-Coulomb cohesion", cohesion, "Pa")?,
            friction_angle: check_open(
                "Mohr-Coulomb friction angle",
                friction_angle,
                0.0,
                std::f64::consts::FRAC_PI_2,
                "rad",
                "(0, pi/2)",
            )?,
            tensile_strength: check_positive("Mohr-Coulomb tensile strength", tensile_strength, "Pa")?,
        })
    }
}

impl RuptureCriterion for MohrCoulomb {
    fn name(&self) -> &'static str {
        "MohrCoulomb"
    }

    fn check(&self, bond: &Bond, load: &BondLoad, stress: &BondStress, _ctx: &StepContext) -> Option<RuptureMode> {
        let normal = load.axial / bond.area();
        let limit = (self.cohesion - normal * self.friction_angle.tan()).max(0.0);
        RuptureMode::from_flags(stress.tensile >= self.tensile_strength, stress.shear >= limit)
    }
}

/// `TensionCompression`: a bond breaks when its peak tensile stress
/// reaches σ_t, its peak compressive stress reaches σ_c or its peak shear
/// stress reaches τ_c. Ice is several times stronger in compression than
/// in tension, so a neck pressed together survives loads that would pull
/// it apart many times over; [`MaxStress`] never breaks a bond in
/// compression at all.
///
/// # Model
/// With F_n the axial force (tension positive), M_b the bending moment,
/// A = π r_b², I = π r_b⁴/4, the rim stresses of the neck are
/// σ_max = F_n/A + |M_b| r_b/I (the most tensile fibre),
/// σ_c,max = −F_n/A + |M_b| r_b/I (the most compressive fibre, compression
/// positive) and τ_max = |F_s|/A + |M_t| r_b/J. The bond breaks in
/// tension when σ_max ≥ σ_t, in compression when σ_c,max ≥ σ_c, in shear
/// when τ_max ≥ τ_c, and in mixed mode when more than one holds.
///
/// # Parameters
/// | symbol | unit | ice ([`TensionCompression::ice`]) |
/// |---|---|---|
/// | σ_t | Pa | 1.1 MPa (sintered necks, Bahaloo et al. 2022; within 0.7–3.1 MPa for ice, Petrovic 2003) |
/// | σ_c | Pa | 5 MPa (the low end of 5–25 MPa for ice at −10 to −20 °C, Petrovic 2003) |
/// | τ_c | Pa | 1.1 MPa (as [`MaxStress`]) |
///
/// # Validity
/// Ice's compressive strength rises with strain rate and falls with
/// temperature (Petrovic 2003, Schulson 2001); the criterion takes one
/// value, that of the loading of interest.
///
/// # References
/// Petrovic, J. Mater. Sci. 38 (2003) 1, doi 10.1023/A:1021134128038;
/// Schulson, Eng. Fract. Mech. 68 (2001) 1839;
/// Bahaloo et al., J. Appl. Phys. (2022), doi 10.1063/5.0073824.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionCompression {
    tensile_strength: f64,
    compressive_strength: f64,
    shear_strength: f64,
}

impl TensionCompression {
    /// Strengths in tension, compression and shear, Pa (each positive).
    pub fn new(tensile_strength: f64, compressive_strength: f64, shear_strength: f64) -> Result<Self, ParamError> {
        Ok(Self {
            tensile_strength: check_positive("bond tensile strength", tensile_strength, "Pa")?,
            compressive_strength: check_positive("bond compressive strength", compressive_strength, "Pa")?,
            shear_strength: check_positive("bond shear strength", shear_strength, "Pa")?,
        })
    }

    /// Ice necks: σ_t = 1.1 MPa, σ_c = 5 MPa, τ_c = 1.1 MPa.
    pub fn ice() -> Self {
        Self {
            tensile_strength: 1.1e6,
            compressive_strength: 5.0e6,
            shear_strength: 1.1e6,
        }
    }

    /// Tensile strength σ_t, Pa.
    pub fn tensile_strength(&self) -> f64 {
        self.tensile_strength
    }

    /// Compressive strength σ_c, Pa.
    pub fn compressive_strength(&self) -> f64 {
        self.compressive_strength
    }

    /// Shear strength τ_c, Pa.
    pub fn shear_strength(&self) -> f64 {
        self.shear_strength
    }
}

/// Peak compressive rim stress of a bond of radius `radius` (m) under
/// `load`, Pa (compression positive): −F_n/A + |M_b| r_b/I.
pub fn peak_compressive_stress(load: &BondLoad, radius: f64) -> f64 {
    let mirrored = BondLoad::new(-load.axial, load.shear, load.bending, load.twisting);
    mirrored.stress(radius).tensile
}

impl RuptureCriterion for TensionCompression {
    fn name(&self) -> &'static str {
        "TensionCompression"
    }

    fn check(&self, bond: &Bond, load: &BondLoad, stress: &BondStress, _ctx: &StepContext) -> Option<RuptureMode> {
        RuptureMode::from_limits(
            stress.tensile >= self.tensile_strength,
            peak_compressive_stress(load, bond.radius()) >= self.compressive_strength,
            stress.shear >= self.shear_strength,
        )
    }
}

/// Bonds that never break.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Unbreakable;

impl RuptureCriterion for Unbreakable {
    fn name(&self) -> &'static str {
        "Unbreakable"
    }

    fn check(&self, _bond: &Bond, _load: &BondLoad, _stress: &BondStress, _ctx: &StepContext) -> Option<RuptureMode> {
        None
    }

    fn check_batch(
        &self,
        _: &[Bond],
        _: &ForceBatch,
        _: &[BondStress],
        _: &StepContext,
        _: &mut Vec<(usize, RuptureMode)>,
    ) {
    }
}

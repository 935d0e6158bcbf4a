//! The state of one bond, fixed at its birth.

use glam::{DQuat, DVec3};
use snow_core::error::check_positive;
use snow_core::rotation::from_rotation_vector;
use snow_core::ParamError;

use crate::batch::{measure, DeformationBatch, KinematicsBatch};
use crate::kinematics::{BondDeformation, BondKinematics};
use crate::law::{BondLoad, BondStress};

/// One ice bond (neck) between grains i (lower tag) and j, with the
/// geometry it was born with: what a bond law reads every step.
///
/// The rest state is what the grains looked like at bonding: the rest
/// length L (centre distance, m), the axis n₀ and both grains' orientations
/// q₀ᵢ, q₀ⱼ (kept in full, with the time of bonding, as the bond's
/// [`BondOrigin`]). From these the bond keeps the material axis of grain i
/// in its body frame, aᵢ = q₀ᵢ⁻¹ n₀, and the reference relative rotation
/// c = q₀ⱼ⁻¹ q₀ᵢ (so aⱼ = q₀ⱼ⁻¹ n₀ = c aᵢ): rotations are measured in total,
/// never summed from increments. Pair constants (effective mass and moment
/// of inertia) are also fixed at birth.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Bond {
    radius: f64,
    rest_length: f64,
    attachment: DVec3,
    reference_twist: DQuat,
    effective_mass: f64,
    effective_inertia: f64,
}

/// Where and when a bond was born: its rest axis, both grains' orientations
/// at bonding and the time (cold data, kept beside the bonds in the store).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BondOrigin {
    /// Bond axis at bonding (unit, i to j).
    pub axis: DVec3,
    /// Orientations of grains i and j at bonding.
    pub orientation: [DQuat; 2],
    /// Time of bonding, s.
    pub time: f64,
}

impl BondOrigin {
    /// The origin of a bond made in the state `kinematics` at time `time` (s).
    pub fn of(kinematics: &BondKinematics, time: f64) -> Self {
        Self {
            axis: kinematics.separation().normalize_or_zero(),
            orientation: [
                kinematics.i.orientation.normalize(),
                kinematics.j.orientation.normalize(),
            ],
            time,
        }
    }
}

impl Bond {
    /// A bond of radius `radius` (m) between two grains in the state
    /// `kinematics`, at rest in that state. `effective_mass` (kg) and
    /// `effective_inertia` (kg m²) are those of the pair, 1/(1/mᵢ + 1/mⱼ)
    /// and likewise for the moments of inertia (used by bond damping).
    pub fn at_rest(
        kinematics: &BondKinematics,
        radius: f64,
        effective_mass: f64,
        effective_inertia: f64,
    ) -> Result<Self, ParamError> {
        check_positive("bond radius", radius, "m")?;
        check_positive("bond effective mass", effective_mass, "kg")?;
        check_positive("bond effective moment of inertia", effective_inertia, "kg m^2")?;
        let d = kinematics.separation();
        let rest_length = d.length();
        if !(rest_length.is_finite() && rest_length > 0.0) {
            return Err(ParamError::OutOfRange {
                field: "bond rest length (centre distance)",
                value: rest_length,
                unit: "m",
                valid: "(0, inf)",
            });
        }
        let n = d / rest_length;
        let (qi, qj) = (
            kinematics.i.orientation.normalize(),
            kinematics.j.orientation.normalize(),
        );
        Ok(Self {
            radius,
            rest_length,
            attachment: qi.inverse() * n,
            reference_twist: qj.inverse() * qi,
            effective_mass,
            effective_inertia,
        })
    }

    /// Bond (neck) radius r_b, m.
    #[inline]
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Rest length L (centre distance at bonding), m.
    #[inline]
    pub fn rest_length(&self) -> f64 {
        self.rest_length
    }

    /// 1 / L, 1/m.
    #[inline]
    pub fn inv_rest_length(&self) -> f64 {
        1.0 / self.rest_length
    }

    /// Peak rim stresses under `load` (see [`BondLoad::stress`]), Pa.
    #[inline]
    pub fn stress(&self, load: &BondLoad) -> BondStress {
        load.stress(self.radius)
    }

    /// Effective mass of the pair, kg.
    #[inline]
    pub fn effective_mass(&self) -> f64 {
        self.effective_mass
    }

    /// Effective moment of inertia of the pair, kg m².
    #[inline]
    pub fn effective_inertia(&self) -> f64 {
        self.effective_inertia
    }

    /// Cross-section A = π r_b², m².
    #[inline]
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.radius * self.radius
    }

    /// Second moment of area I = π r_b⁴ / 4, m⁴.
    #[inline]
    pub fn second_moment(&self) -> f64 {
        0.25 * self.area() * self.radius * self.radius
    }

    /// Polar moment J = π r_b⁴ / 2, m⁴.
    #[inline]
    pub fn polar_moment(&self) -> f64 {
        2.0 * self.second_moment()
    }

    /// Changes the bond radius (e.g. by sintering), m.
    pub fn set_radius(&mut self, radius: f64) -> Result<(), ParamError> {
        self.radius = check_positive("bond radius", radius, "m")?;
        Ok(())
    }

    /// Changes the rest length (e.g. by creep), m.
    pub fn set_rest_length(&mut self, rest_length: f64) -> Result<(), ParamError> {
        self.rest_length = check_positive("bond rest length", rest_length, "m")?;
        Ok(())
    }

    /// Body-frame material axes aᵢ = q₀ᵢ⁻¹ n₀ and aⱼ = q₀ⱼ⁻¹ n₀ = c aᵢ.
    #[inline(always)]
    pub fn attachment(&self) -> [DVec3; 2] {
        [self.attachment, self.reference_twist * self.attachment]
    }

    /// Body-frame material axis of grain i, aᵢ = q₀ᵢ⁻¹ n₀.
    #[inline(always)]
    pub fn attachment_i(&self) -> DVec3 {
        self.attachment
    }

    /// Reference relative rotation q₀ⱼ⁻¹ q₀ᵢ.
    #[inline(always)]
    pub fn reference_twist(&self) -> DQuat {
        self.reference_twist
    }

    /// Lets the bond creep: its rest state moves so that only the fractions
    /// `normal` of the stretch and of the end rotations (bending), and
    /// `twist` of the twist, of the deformation `d` in state `k` stay
    /// elastic. The rest length moves towards the current length, each
    /// grain's material axis turns towards the current bond axis, and the
    /// reference twist turns with the twist; all in the grains' body frames,
    /// so the update is objective.
    pub fn relax(&mut self, k: &BondKinematics, d: &BondDeformation, normal: f64, twist: f64) {
        self.relax_modes(
            k,
            d,
            ElasticFractions {
                stretch: normal,
                shear: normal,
                bending: normal,
                twist,
            },
        );
    }

    /// Moves the rest state so that the given fractions of the deformation
    /// `d` (in state `k`) stay elastic ([`Bond::relax`] with a fraction per
    /// mode).
    pub fn relax_modes(&mut self, k: &BondKinematics, d: &BondDeformation, keep: ElasticFractions) {
        let rest = self.rest_length + (1.0 - keep.stretch) * d.stretch;
        if rest > 0.0 {
            self.rest_length = rest;
        }
        // end rotations: the same-sense part (shear) and the opposite-sense
        // part (bending) keep their own fractions
        let (same, opposite) = (0.5 * (d.bend_i + d.bend_j), 0.5 * (d.bend_i - d.bend_j));
        let keep_i = same * keep.shear + opposite * keep.bending;
        let keep_j = same * keep.shear - opposite * keep.bending;
        // world-frame creep rotations of the material axes, as body-frame
        // rotations: q⁻¹ R(v) q = R(q⁻¹ v)
        let (qi, qj) = (k.i.orientation, k.j.orientation);
        let turn_i = from_rotation_vector(qi.inverse() * (keep_i - d.bend_i));
        let turn_j = from_rotation_vector(qj.inverse() * (keep_j - d.bend_j));
        let a_i = (turn_i * self.attachment).normalize();
        // aⱼ = c aᵢ must follow both turns: c' = turn_j c turn_i⁻¹
        let c = turn_j * self.reference_twist * turn_i.inverse();
        // twist: relative rotation qᵢ⁻¹ qⱼ c gains −(1 − f_t) φ about aᵢ
        let untwist = from_rotation_vector(a_i * (-(1.0 - keep.twist) * d.twist));
        self.attachment = a_i;
        self.reference_twist = (c * untwist).normalize();
    }

    /// The deformation of this bond in the state `k` (see
    /// [`crate::batch::measure`], which this calls for one bond).
    pub fn deformation(&self, k: &BondKinematics) -> BondDeformation {
        let mut batch = KinematicsBatch::<1>::new();
        batch.set(0, k);
        let mut out = DeformationBatch::<1>::default();
        measure(std::slice::from_ref(self), &batch, &mut out);
        out.get(0)
    }
}

/// Fractions of a bond's deformation that stay elastic when its rest state
/// moves (creep, growth), one per mode, each in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticFractions {
    /// Of the stretch.
    pub stretch: f64,
    /// Of the same-sense end rotations (the shear mode of the beam).
    pub shear: f64,
    /// Of the opposite-sense end rotations (pure bending).
    pub bending: f64,
    /// Of the twist.
    pub twist: f64,
}

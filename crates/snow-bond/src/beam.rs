//! The ice neck as an elastic beam.

use glam::DVec3;
use snow_core::error::{check_non_negative, check_open, check_positive};
use snow_core::{Material, ParamError, StepContext};

use crate::bond::Bond;
use crate::kinematics::BondKinematics;
use crate::law::{balanced, BondForce, BondLaw, BondLoad, BondStiffness};

/// How a beam bond resists shear.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShearDeformation {
    /// Timoshenko beam: bending plus shear deformation,
    /// Φ = 12 E I / (κ G A L²) with Cowper's κ = 6(1+ν)/(7+6ν).
    #[default]
    Timoshenko,
    /// Euler–Bernoulli beam: no shear deformation (Φ = 0); right for
    /// slender necks (r_b ≪ L).
    EulerBernoulli,
}

/// The stiffness constants of one beam bond.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamStiffness {
    /// Axial k_n = E A / L, N/m.
    pub axial: f64,
    /// Shear (clamped–clamped) k_s = 12 E I / (L³ (1 + Φ)), N/m.
    pub shear: f64,
    /// Torsion k_t = G J / L, N m/rad.
    pub twisting: f64,
    /// Pure bending k_b = E I / L, N m/rad (moment per relative rotation).
    pub bending: f64,
    /// Shear-deformation parameter Φ (0 for Euler–Bernoulli).
    pub phi: f64,
}

/// `BeamBond`: the ice neck as an elastic cylinder of radius r_b and length
/// L (the rest centre distance) clamped into both grains.
///
/// # Model
/// In the co-rotational frame of the bond (axis n from grain i to j) the
/// neck is a 3D beam element: axial force F_n = k_n (ℓ − L), twisting
/// moment M_t = k_t φ, and the bending end rotations θᵢ, θⱼ (rotation of
/// each grain's material axis away from n, see
/// [`crate::BondDeformation`]) load the ends with
///
/// M_i = E I / ((1+Φ) L) · [(4+Φ) θᵢ + (2−Φ) θⱼ],
/// M_j = E I / ((1+Φ) L) · [(2−Φ) θᵢ + (4+Φ) θⱼ],
///
/// the moments of the exact clamped–clamped (Timoshenko) element, with the
/// shear force that balances them over the current arm. Hence pure bending
/// has stiffness k_b = E I / L, a transverse offset with clamped ends
/// k_s = 12 E I / (L³ (1 + Φ)), and a chain of beam bonds reproduces an
/// end-loaded cantilever exactly. A = π r_b², I = π r_b⁴/4, J = π r_b⁴/2,
/// G = E / (2 (1 + ν)).
///
/// Optional damping (off by default) acts on the objective deformation
/// rates with coefficients 2 ζ √(k m*) (axial, shear) and 2 ζ √(k I*)
/// (twist, bending), ζ the critical-damping ratio.
///
/// # Parameters
/// | symbol | unit | ice |
/// |---|---|---|
/// | E | Pa | 9 GPa |
/// | ν | 1 | 0.32 |
/// | ζ | 1 | 0 (off) |
///
/// # State
/// None: the deformation is measured in total from the rest state.
///
/// # Validity
/// Small strains of the neck (linear elasticity) with arbitrary rigid
/// rotations of the pair; the stiffness uses the rest length L.
///
/// # References
/// Timoshenko beam element (Przemieniecki, *Theory of Matrix Structural
/// Analysis*, 1968); Cowper, J. Appl. Mech. 33 (1966) 335; rotation split
/// after Wang, Acta Geotech. 4 (2009) 117.
///
/// # Example
/// ```
/// use snow_bond::{BeamBond, BondLaw};
/// let law = BeamBond::ice().with_damping(0.1).unwrap();
/// assert_eq!(law.name(), "BeamBond");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamBond {
    youngs_modulus: f64,
    poisson_ratio: f64,
    shear: ShearDeformation,
    damping_ratio: f64,
    /// G, Pa.
    shear_modulus: f64,
    /// Φ L² / r_b² = 3 E / (κ G) (0 for Euler–Bernoulli).
    phi_factor: f64,
}

impl BeamBond {
    /// A Timoshenko beam bond of Young's modulus `youngs_modulus` (Pa) and
    /// Poisson ratio `poisson_ratio` (in (−1, 0.5)), undamped.
    pub fn new(youngs_modulus: f64, poisson_ratio: f64) -> Result<Self, ParamError> {
        check_positive("bond Young's modulus", youngs_modulus, "Pa")?;
        check_open("bond Poisson ratio", poisson_ratio, -1.0, 0.5, "1", "(-1, 0.5)")?;
        Ok(Self::of(youngs_modulus, poisson_ratio))
    }

    fn of(youngs_modulus: f64, poisson_ratio: f64) -> Self {
        let mut law = Self {
            youngs_modulus,
            poisson_ratio,
            shear: ShearDeformation::Timoshenko,
            damping_ratio: 0.0,
            shear_modulus: youngs_modulus / (2.0 * (1.0 + poisson_ratio)),
            phi_factor: 0.0,
        };
        law.phi_factor = law.phi_factor_of(law.shear);
        law
    }

    fn phi_factor_of(&self, shear: ShearDeformation) -> f64 {
        match shear {
            // Φ = 12 E I / (κ G A L²) = 3 E r_b² / (κ G L²)
            ShearDeformation::Timoshenko => 3.0 * self.youngs_modulus / (self.shear_coefficient() * self.shear_modulus),
            ShearDeformation::EulerBernoulli => 0.0,
        }
    }

    /// A bond of polycrystalline ice ([`Material::ICE`]: 9 GPa, 0.32).
    pub fn ice() -> Self {
        Self::of(Material::ICE.youngs_modulus, Material::ICE.poisson_ratio)
    }

    /// The same bond with this shear model.
    pub fn with_shear(mut self, shear: ShearDeformation) -> Self {
        self.shear = shear;
        self.phi_factor = self.phi_factor_of(shear);
        self
    }

    /// The same bond with damping of critical-damping ratio `ratio` (≥ 0).
    pub fn with_damping(mut self, ratio: f64) -> Result<Self, ParamError> {
        self.damping_ratio = check_non_negative("bond damping ratio", ratio, "1")?;
        Ok(self)
    }

    /// Young's modulus E, Pa.
    pub fn youngs_modulus(&self) -> f64 {
        self.youngs_modulus
    }

    /// Poisson ratio ν.
    pub fn poisson_ratio(&self) -> f64 {
        self.poisson_ratio
    }

    /// Shear modulus G = E / (2 (1 + ν)), Pa.
    pub fn shear_modulus(&self) -> f64 {
        self.shear_modulus
    }

    /// Cowper's shear coefficient of a solid circle, κ = 6(1+ν)/(7+6ν).
    pub fn shear_coefficient(&self) -> f64 {
        6.0 * (1.0 + self.poisson_ratio) / (7.0 + 6.0 * self.poisson_ratio)
    }

    /// The stiffness constants of `bond`.
    #[inline]
    pub fn stiffness_of(&self, bond: &Bond) -> BeamStiffness {
        self.constants(bond).0
    }

    /// The stiffness constants and 1 / (1 + Φ), with one division.
    #[inline(always)]
    fn constants(&self, bond: &Bond) -> (BeamStiffness, f64) {
        let (e, inv_l, r) = (self.youngs_modulus, bond.inv_rest_length(), bond.radius());
        let r2 = r * r;
        let a = std::f64::consts::PI * r2;
        let i = 0.25 * a * r2;
        let phi = self.phi_factor * r2 * inv_l * inv_l;
        let inv_1p = 1.0 / (1.0 + phi);
        let bending = e * i * inv_l;
        (
            BeamStiffness {
                axial: e * a * inv_l,
                shear: 12.0 * bending * inv_l * inv_l * inv_1p,
                twisting: self.shear_modulus * 2.0 * i * inv_l,
                bending,
                phi,
            },
            inv_1p,
        )
    }

    #[inline(always)]
    fn kernel(&self, bond: &Bond, k: &BondKinematics) -> BondForce {
        let (s, inv_1p) = self.constants(bond);
        let d = bond.deformation(k);
        let n = d.axis;
        let c = s.bending * inv_1p;
        let (near, far) = ((4.0 + s.phi) * c, (2.0 - s.phi) * c);
        let mut bend_i = -(near * d.bend_i + far * d.bend_j);
        let mut bend_j = -(far * d.bend_i + near * d.bend_j);
        let mut tension = s.axial * d.stretch;
        let mut twist = -s.twisting * d.twist;
        let energy = 0.5
            * (s.axial * d.stretch * d.stretch
                + s.twisting * d.twist * d.twist
                + near * (d.bend_i.length_squared() + d.bend_j.length_squared())
                + 2.0 * far * d.bend_i.dot(d.bend_j));
        let mut extra_force = DVec3::ZERO;
        let mut extra_torque = DVec3::ZERO;
        if self.damping_ratio > 0.0 {
            let z2 = 2.0 * self.damping_ratio;
            let (m, inertia) = (bond.effective_mass(), bond.effective_inertia());
            let sep = n * d.length;
            let spin = 0.5 * (k.i.angular_velocity + k.j.angular_velocity);
            let v = k.j.velocity - k.i.velocity - spin.cross(sep);
            let vn = v.dot(n);
            tension += z2 * (s.axial * m).sqrt() * vn;
            // shear dashpot acting at the bond centre
            extra_force = -z2 * (s.shear * m).sqrt() * (v - vn * n);
            extra_torque = -0.5 * sep.cross(extra_force);
            let w = k.j.angular_velocity - k.i.angular_velocity;
            let wn = w.dot(n);
            twist -= z2 * (s.twisting * inertia).sqrt() * wn;
            let couple = z2 * (s.bending * inertia).sqrt() * (w - wn * n);
            bend_i += couple;
            bend_j -= couple;
        }
        let load = BondLoad {
            axial: tension,
            shear: 0.0,
            bending: bend_i.length_squared().max(bend_j.length_squared()).sqrt(),
            twisting: twist.abs(),
        };
        let (force, torque_i, torque_j) = balanced(n, d.length, tension, bend_i, bend_j, twist);
        let force = force + extra_force;
        BondForce {
            force,
            torque_i: torque_i + extra_torque,
            torque_j: torque_j + extra_torque,
            energy,
            load: BondLoad {
                shear: (force - force.dot(n) * n).length(),
                ..load
            },
        }
    }
}

impl BondLaw for BeamBond {
    fn name(&self) -> &'static str {
        "BeamBond"
    }

    fn uses_velocities(&self) -> bool {
        self.damping_ratio > 0.0
    }

    fn stiffness(&self, bond: &Bond) -> BondStiffness {
        let s = self.stiffness_of(bond);
        BondStiffness {
            translational: s.axial.max(s.shear),
            // one end rotated, the other held: (4+Φ)/(1+Φ) E I / L
            rotational: ((4.0 + s.phi) / (1.0 + s.phi) * s.bending).max(s.twisting),
        }
    }

    fn force(&self, bond: &Bond, kinematics: &BondKinematics, _history: &mut [f64], _ctx: &StepContext) -> BondForce {
        self.kernel(bond, kinematics)
    }

    fn force_batch(
        &self,
        bonds: &[Bond],
        kinematics: &[BondKinematics],
        _history: &mut [f64],
        _ctx: &StepContext,
        out: &mut [BondForce],
    ) {
        for ((b, k), o) in bonds.iter().zip(kinematics).zip(out.iter_mut()) {
            *o = self.kernel(b, k);
        }
    }
}

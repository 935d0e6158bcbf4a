//! The plugin trait for bond laws and what a law returns.

use std::fmt::Debug;

use glam::DVec3;
use snow_core::{HistoryField, ParamError, StepContext};

use crate::batch::{ForceBatch, KinematicsBatch, BATCH};
use crate::bond::{Bond, ElasticFractions};
use crate::kinematics::BondKinematics;

/// The load a bond carries, as magnitudes in the bond frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BondLoad {
    /// Axial force F_n, N (tension positive).
    pub axial: f64,
    /// Shear force |F_s|, N.
    pub shear: f64,
    /// Bending moment |M_b|, N m: the larger of the two end moments (the
    /// bending moment of a beam varies linearly between its ends).
    pub bending: f64,
    /// Twisting moment |M_t|, N m.
    pub twisting: f64,
}

impl BondLoad {
    /// A `BondLoad` of these fields, in the order they are declared (units as
    /// documented on each field). The struct is `#[non_exhaustive]`: a
    /// field added later gets a default here, so code that builds it with
    /// `new` keeps compiling.
    #[inline]
    pub const fn new(axial: f64, shear: f64, bending: f64, twisting: f64) -> Self {
        Self {
            axial,
            shear,
            bending,
            twisting,
        }
    }
}

impl BondLoad {
    /// Peak rim stresses of a circular neck of radius `radius` (m):
    /// σ_max = F_n/A + |M_b| r_b/I (tension positive) and
    /// τ_max = |F_s|/A + |M_t| r_b/J.
    #[inline]
    pub fn stress(&self, radius: f64) -> BondStress {
        // 1/A = 1/(π r²), r/I = 4/(π r³), r/J = 2/(π r³)
        let inv_r = 1.0 / radius;
        let inv_a = std::f64::consts::FRAC_1_PI * inv_r * inv_r;
        let r_over_i = 4.0 * inv_a * inv_r;
        BondStress {
            tensile: self.axial * inv_a + self.bending * r_over_i,
            shear: self.shear * inv_a + 0.5 * self.twisting * r_over_i,
        }
    }

    /// The rim stresses that drive creep, Pa: the normal one
    /// |F_n|/A + |M_b| r_b/I (of either sign of F_n) and the shear one
    /// |F_s|/A + |M_t| r_b/J.
    #[inline]
    pub fn creep_stress(&self, radius: f64) -> (f64, f64) {
        let s = BondLoad {
            axial: self.axial.abs(),
            ..*self
        }
        .stress(radius);
        (s.tensile, s.shear)
    }
}

/// Peak stresses at the rim of a bond, Pa.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BondStress {
    /// σ_max = F_n/A + |M_b| r_b/I, Pa (tension positive; negative when the
    /// whole section is in compression).
    pub tensile: f64,
    /// τ_max = |F_s|/A + |M_t| r_b/J, Pa.
    pub shear: f64,
}

impl BondStress {
    /// A `BondStress` of these fields, in the order they are declared (units as
    /// documented on each field). The struct is `#[non_exhaustive]`: a
    /// field added later gets a default here, so code that builds it with
    /// `new` keeps compiling.
    #[inline]
    pub const fn new(tensile: f64, shear: f64) -> Self {
        Self { tensile, shear }
    }
}

/// What a bond law returns for one bond. Forces and moments act on the
/// grains and balance exactly: F_i = −F_j and
/// M_i + M_j + (x_j − x_i) × F_j = 0.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
pub struct BondForce {
    /// Force on grain j, N (grain i receives −force).
    pub force: DVec3,
    /// Moment on grain i, N m.
    pub torque_i: DVec3,
    /// Moment on grain j, N m.
    pub torque_j: DVec3,
    /// Elastic energy stored in the bond, J.
    pub energy: f64,
    /// The load in the bond frame (for stresses and rupture).
    pub load: BondLoad,
}

impl BondForce {
    /// A `BondForce` of these fields, in the order they are declared (units as
    /// documented on each field). The struct is `#[non_exhaustive]`: a
    /// field added later gets a default here, so code that builds it with
    /// `new` keeps compiling.
    #[inline]
    pub const fn new(force: DVec3, torque_i: DVec3, torque_j: DVec3, energy: f64, load: BondLoad) -> Self {
        Self {
            force,
            torque_i,
            torque_j,
            energy,
            load,
        }
    }
}

/// Stiffness a grain feels from one bond, for the critical time step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
pub struct BondStiffness {
    /// Largest translational stiffness, N/m.
    pub translational: f64,
    /// Largest rotational stiffness, N m/rad.
    pub rotational: f64,
}

impl BondStiffness {
    /// A `BondStiffness` of these fields, in the order they are declared (units as
    /// documented on each field). The struct is `#[non_exhaustive]`: a
    /// field added later gets a default here, so code that builds it with
    /// `new` keeps compiling.
    #[inline]
    pub const fn new(translational: f64, rotational: f64) -> Self {
        Self {
            translational,
            rotational,
        }
    }
}

/// A bond law: force and moments of an ice neck from the kinematics of its
/// two grains.
///
/// A law declares its per-bond history ([`BondLaw::history_fields`]); the
/// bond store keeps one slice of that length per bond, zeroed at bonding.
/// [`BondLaw::force`] is the law; [`BondLaw::force_batch`] is what the
/// engine calls once per chunk of bonds, and built-in laws override it with
/// a tight loop over the same kernel. A law must return balanced loads
/// (see [`BondForce`]); `testing::check_bond_law` (feature
/// `testing`) checks that and the other invariants for any law.
pub trait BondLaw: Send + Sync + Debug {
    /// Name of the law, e.g. `"BeamBond"`.
    fn name(&self) -> &'static str;

    /// Per-bond history, with units.
    fn history_fields(&self) -> &'static [HistoryField] {
        &[]
    }

    /// Number of history values per bond.
    fn history_len(&self) -> usize {
        self.history_fields().len()
    }

    /// Whether the law reads the grains' velocities (e.g. for damping). If
    /// not, the engine may leave them zero in [`BondKinematics`].
    fn uses_velocities(&self) -> bool {
        true
    }

    /// Young's and shear modulus (Pa) of the neck, if its deformation can
    /// creep: creep then acts as Maxwell dashpots in series with these
    /// springs (see [`crate::creep::relax_bond`]). `None` (the default): the
    /// law does not creep.
    fn moduli(&self) -> Option<(f64, f64)> {
        None
    }

    /// Stiffness the bond presents to either grain, for the critical time
    /// step.
    fn stiffness(&self, bond: &Bond) -> BondStiffness;

    /// Force and moments of one bond; may update its history slice.
    fn force(&self, bond: &Bond, kinematics: &BondKinematics, history: &mut [f64], ctx: &StepContext) -> BondForce;

    /// `bond` after its neck grew to `radius` (m) by the deposition of
    /// unstressed ice (sintering): the loads in state `kinematics` stay
    /// what they were, so growth does no work. The provided method keeps
    /// the fraction (r/r')² of the stretch and (r/r')⁴ of the end rotations
    /// and twist elastic: exact for a neck of fixed length whose stiffnesses
    /// scale with its area and second moment, to first order in the strain
    /// (the rest length moves). Laws whose stiffness depends otherwise on
    /// the radius override it.
    fn grown(&self, bond: &Bond, kinematics: &BondKinematics, radius: f64) -> Result<Bond, ParamError> {
        let mut grown = *bond;
        grown.set_radius(radius)?;
        let area = (bond.radius() / radius).powi(2);
        let second_moment = area * area;
        let keep = ElasticFractions {
            stretch: area,
            shear: second_moment,
            bending: second_moment,
            twist: second_moment,
        };
        grown.relax_modes(kinematics, &bond.deformation(kinematics), keep);
        Ok(grown)
    }

    /// Forces of a chunk of at most [`BATCH`] bonds: `kinematics` holds
    /// their grains' states as arrays, `history` holds `history_len()`
    /// values per bond, back to back, and `out` receives one entry per bond.
    /// The provided method calls [`BondLaw::force`] bond by bond.
    fn force_batch(
        &self,
        bonds: &[Bond],
        kinematics: &KinematicsBatch,
        history: &mut [f64],
        ctx: &StepContext,
        out: &mut ForceBatch,
    ) {
        let w = self.history_len();
        for (k, b) in bonds.iter().enumerate().take(BATCH) {
            let f = self.force(b, &kinematics.get(k), &mut history[k * w..(k + 1) * w], ctx);
            out.set(k, &f);
        }
    }
}

/// Balances a set of bond-frame loads into forces and moments on the two
/// grains, exactly.
///
/// Given the axial force `tension` (N, tension positive), the bending
/// moments `bend_moment_i`, `bend_moment_j` that the bond exerts on each
/// grain (N m, ⊥ `axis`), the twisting moment `twist_moment` on grain j
/// about `axis` (N m; grain i receives the opposite) and the centre
/// distance `length` (m), returns the force on j and the moments on i and
/// j. The shear force is the one that balances the bending moments over
/// the current arm, F_s = (W × n)/ℓ with W = −(M_bi + M_bj), so that
/// M_i + M_j + ℓ n × F_j = 0 holds to round-off.
#[inline]
pub fn balanced(
    axis: DVec3,
    length: f64,
    tension: f64,
    bend_moment_i: DVec3,
    bend_moment_j: DVec3,
    twist_moment: f64,
) -> (DVec3, DVec3, DVec3) {
    // ℓ n × F_s = −(M_bi + M_bj) with F_s ⊥ n
    let w = -(bend_moment_i + bend_moment_j);
    let shear = w.cross(axis) / length;
    let force = -tension * axis + shear;
    let t = twist_moment * axis;
    (force, bend_moment_i - t, bend_moment_j + t)
}

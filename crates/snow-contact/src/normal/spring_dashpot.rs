use snow_core::error::{check_half_open, check_non_negative, check_positive};
use snow_core::{ParamError, StepContext};

use crate::batch::{GeometryBatch, Lanes, NormalBatch};
use crate::geometry::ContactGeometry;
use crate::law::{NormalForce, NormalLaw, StiffnessQuery};
use crate::normal::damping_ratio;

/// How a [`LinearSpringDashpot`] dissipates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// Coefficient chosen per pair so that a binary collision rebounds with
    /// this restitution: c = 2 ζ(e) √(k m*).
    Restitution(f64),
    /// Damping rate γ (1/s), coefficient c = m* γ (the `gamma_n` of LAMMPS'
    /// `gran/hooke`).
    Rate(f64),
}

/// Linear spring–dashpot ("Hooke") normal contact, the reference law of
/// LAMMPS `pair gran/hooke` and most DEM codes.
///
/// # Model
/// F = k δ + c δ̇, with c from [`Damping`]. The force is clipped at zero
/// (no attraction) unless [`LinearSpringDashpot::allowing_attraction`] is
/// used, which matches LAMMPS, whose Hooke force may turn slightly attractive
/// while a damped pair separates.
///
/// # Parameters
/// | symbol | unit | meaning |
/// |---|---|---|
/// | k | N/m | spring stiffness |
/// | e or γ | 1 or 1/s | damping, see [`Damping`] |
///
/// # State
/// None.
///
/// # Validity
/// Restitution is rate independent; exact e only without clipping (the
/// clipped force ends the contact slightly earlier).
///
/// # References
/// Cundall & Strack 1979, Géotechnique 29:47; LAMMPS `pair gran/hooke` docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearSpringDashpot {
    k: f64,
    damping: Damping,
    attraction: bool,
}

impl LinearSpringDashpot {
    /// Stiffness `k` (N/m) and damping.
    pub fn new(k: f64, damping: Damping) -> Result<Self, ParamError> {
        check_positive("normal stiffness k", k, "N/m")?;
        match damping {
            Damping::Restitution(e) => {
                check_half_open("restitution", e, 0.0, 1.0, "1", "(0, 1]")?;
            }
            Damping::Rate(g) => {
                check_non_negative("damping rate gamma_n", g, "1/s")?;
            }
        }
        Ok(Self {
            k,
            damping,
            attraction: false,
        })
    }

    /// Lets the force become attractive while a damped pair separates (LAMMPS behaviour).
    pub fn allowing_attraction(mut self) -> Self {
        self.attraction = true;
        self
    }

    /// Stiffness, N/m.
    pub fn stiffness(&self) -> f64 {
        self.k
    }

    /// The law for one contact of overlap δ (m), approach velocity δ̇
    /// (m/s) and effective mass m* (kg).
    #[inline(always)]
    fn kernel(&self, overlap: f64, approach_velocity: f64, effective_mass: f64) -> NormalForce {
        let c = match self.damping {
            Damping::Restitution(e) => 2.0 * damping_ratio(e) * (self.k * effective_mass).sqrt(),
            Damping::Rate(gamma) => gamma * effective_mass,
        };
        let elastic = self.k * overlap;
        let mut force = elastic + c * approach_velocity;
        if !self.attraction {
            force = force.max(0.0);
        }
        NormalForce {
            force,
            stiffness: self.k,
            energy: 0.5 * elastic * overlap,
        }
    }
}

impl NormalLaw for LinearSpringDashpot {
    fn name(&self) -> &'static str {
        "LinearSpringDashpot"
    }

    fn max_stiffness(&self, _q: &StiffnessQuery) -> f64 {
        self.k
    }

    fn force(&self, g: &ContactGeometry, _h: &mut [f64], _ctx: &StepContext) -> NormalForce {
        self.kernel(g.overlap, g.approach_velocity, g.effective_mass)
    }

    fn force_batch(&self, g: &GeometryBatch, _h: &mut [Lanes], ctx: &StepContext, out: &mut NormalBatch) {
        out.fill(
            g.len(),
            ctx.energy,
            #[inline(always)]
            |k| self.kernel(g.overlap[k], g.approach_velocity[k], g.effective_mass[k]),
        );
    }
}

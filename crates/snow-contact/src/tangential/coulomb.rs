use snow_core::error::{check_non_negative, check_positive};
use snow_core::{HistoryField, MaterialTable, ParamError, StepContext};

use crate::geometry::ContactGeometry;
use crate::law::{NormalForce, StiffnessQuery, TangentialForce, TangentialLaw};
use crate::tangential::spring_with_coulomb_limit;

const FIELDS: [HistoryField; 3] = [
    HistoryField::new("spring_x", "m"),
    HistoryField::new("spring_y", "m"),
    HistoryField::new("spring_z", "m"),
];

/// Linear tangential spring with history, capped by Coulomb friction.
///
/// # Model
/// The stored tangential displacement ξ is rotated into the current tangent
/// plane each step and grows by v_t Δt; F_t = −k_t ξ − γ_t m* v_t, capped at
/// |F_t| ≤ μ F_n. While sliding the spring holds exactly the sliding force,
/// so a reversal of slip unloads elastically at once.
///
/// # Parameters
/// | symbol | unit | meaning |
/// |---|---|---|
/// | k_t | N/m | tangential stiffness (2/7 k_n gives equal normal and tangential periods) |
/// | μ | 1 | friction coefficient; from the material pair unless fixed |
/// | γ_t | 1/s | tangential damping rate (0 by default; LAMMPS `gamma_t`) |
///
/// # State
/// `spring_x, spring_y, spring_z` (m): ξ in the frame of the first grain.
///
/// # References
/// Cundall & Strack 1979; LAMMPS `pair gran/hooke/history`; Luding 2008,
/// Granular Matter 10:235 (rotation of the spring).
#[derive(Debug, Clone, PartialEq)]
pub struct CoulombSpring {
    k: f64,
    mu: Option<f64>,
    gamma: f64,
    pair_mu: Vec<f64>,
}

impl CoulombSpring {
    /// Tangential stiffness `k_t` (N/m); μ taken from the material pair.
    pub fn new(k_t: f64) -> Result<Self, ParamError> {
        check_positive("tangential stiffness k_t", k_t, "N/m")?;
        Ok(Self {
            k: k_t,
            mu: None,
            gamma: 0.0,
            pair_mu: Vec::new(),
        })
    }

    /// Fixes the friction coefficient μ ≥ 0 for every pair.
    pub fn with_friction(mut self, mu: f64) -> Result<Self, ParamError> {
        self.mu = Some(check_non_negative("friction coefficient", mu, "1")?);
        Ok(self)
    }

    /// Sets the tangential damping rate γ_t ≥ 0 (1/s).
    pub fn with_damping_rate(mut self, gamma_t: f64) -> Result<Self, ParamError> {
        self.gamma = check_non_negative("tangential damping rate gamma_t", gamma_t, "1/s")?;
        Ok(self)
    }

    #[inline(always)]
    fn kernel(&self, g: &ContactGeometry, n: &NormalForce, h: &mut [f64], dt: f64) -> TangentialForce {
        let mu = self.pair_mu[g.material_pair as usize];
        spring_with_coulomb_limit(g, h, self.k, self.gamma * g.effective_mass, mu * n.force, dt)
    }
}

impl TangentialLaw for CoulombSpring {
    fn name(&self) -> &'static str {
        "CoulombSpring"
    }

    fn history_fields(&self) -> &'static [HistoryField] {
        &FIELDS
    }

    fn prepare(&mut self, materials: &MaterialTable) -> Result<(), ParamError> {
        self.pair_mu = super::friction_per_pair(self.mu, materials);
        Ok(())
    }

    fn max_stiffness(&self, _q: &StiffnessQuery) -> f64 {
        self.k
    }

    fn force(&self, g: &ContactGeometry, n: &NormalForce, h: &mut [f64], ctx: &StepContext) -> TangentialForce {
        self.kernel(g, n, h, ctx.dt)
    }

    fn force_batch(
        &self,
        g: &[ContactGeometry],
        n: &[NormalForce],
        h: &mut [f64],
        ctx: &StepContext,
        out: &mut [TangentialForce],
    ) {
        super::batch(g, n, h, 3, out, |g, n, h| self.kernel(g, n, h, ctx.dt));
    }
}

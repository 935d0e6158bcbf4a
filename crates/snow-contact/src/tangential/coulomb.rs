use glam::DVec3;
use snow_core::error::{check_non_negative, check_positive};
use snow_core::{HistoryField, MaterialTable, ParamError, StepContext};

use crate::batch::{GeometryBatch, Lanes, NormalBatch, TangentialBatch};
use crate::geometry::ContactGeometry;
use crate::law::{NormalForce, StiffnessQuery, TangentialForce, TangentialLaw};
use crate::tangential::{spring_batch, spring_with_coulomb_limit, SpringStep};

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

    /// One step of the spring for a contact of unit normal `n`,
    /// tangential velocity `vt` (m/s), effective mass (kg), friction limit
    /// μ F_n (N) and stored spring (m).
    #[inline(always)]
    fn kernel(&self, n: DVec3, vt: DVec3, effective_mass: f64, limit: f64, spring: DVec3, dt: f64) -> SpringStep {
        spring_with_coulomb_limit(n, vt, spring, self.k, self.gamma * effective_mass, limit, dt)
    }

    /// The batch loop, with the friction coefficient of lane k from `mu(k)`.
    #[inline(always)]
    fn run_batch(
        &self,
        g: &GeometryBatch,
        n: &NormalBatch,
        h: &mut [Lanes],
        ctx: &StepContext,
        out: &mut TangentialBatch,
        mu: impl Fn(usize) -> f64,
    ) {
        let dt = ctx.dt;
        // inlined into both loops of `spring_batch` by force: left to
        // itself the compiler calls it per contact
        spring_batch(
            g,
            h,
            ctx.energy,
            out,
            #[inline(always)]
            |k, spring| {
                let limit = mu(k) * n.force[k];
                self.kernel(
                    g.normal_of(k),
                    g.tangential_velocity_of(k),
                    g.effective_mass[k],
                    limit,
                    spring,
                    dt,
                )
            },
        );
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
        let mu = self.pair_mu[g.material_pair as usize];
        let spring = DVec3::new(h[0], h[1], h[2]);
        let s = self.kernel(
            g.normal,
            g.tangential_velocity,
            g.effective_mass,
            mu * n.force,
            spring,
            ctx.dt,
        );
        h[..3].copy_from_slice(&s.spring.to_array());
        s.force
    }

    fn force_batch(
        &self,
        g: &GeometryBatch,
        n: &NormalBatch,
        h: &mut [Lanes],
        ctx: &StepContext,
        out: &mut TangentialBatch,
    ) {
        // one friction coefficient for all pairs: no lookup per contact
        let table = self.pair_mu.as_slice();
        match self.mu.or(if table.len() == 1 { Some(table[0]) } else { None }) {
            Some(mu) => self.run_batch(g, n, h, ctx, out, |_| mu),
            None => self.run_batch(g, n, h, ctx, out, |k| table[g.material_pair[k] as usize]),
        }
    }
}

use glam::DVec3;
use snow_core::error::check_half_open;
use snow_core::{HistoryField, MaterialTable, ParamError, StepContext};

use crate::batch::{GeometryBatch, Lanes, NormalBatch, TangentialBatch};
use crate::geometry::ContactGeometry;
use crate::law::{NormalForce, StiffnessQuery, TangentialForce, TangentialLaw};
use crate::normal::damping_ratio;
use crate::tangential::{spring_batch, spring_with_coulomb_limit, SpringStep};

const FIELDS: [HistoryField; 3] = [
    HistoryField::new("spring_x", "m"),
    HistoryField::new("spring_y", "m"),
    HistoryField::new("spring_z", "m"),
];

/// Mindlin no-slip tangential contact, the tangential half of Hertz–Mindlin.
///
/// # Model
/// S_t = 8 G* √(R* δ); F_t = −S_t ξ − 2√(5/6) ζ(e) √(S_t m*) v_t, capped by
/// μ F_n, with ξ as in [`super::CoulombSpring`]. G*, μ and e come from the
/// material pair.
///
/// # State
/// `spring_x, spring_y, spring_z` (m).
///
/// # References
/// Mindlin 1949; Tsuji et al. 1992; LIGGGHTS `tangential history` with
/// `gran model hertz` docs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mindlin {
    restitution: Option<f64>,
    /// Per material pair: (G* in Pa, μ, ζ).
    pairs: Vec<(f64, f64, f64)>,
}

impl Mindlin {
    /// Mindlin with the material pair's restitution for damping.
    pub fn new() -> Self {
        Self::default()
    }

    /// Mindlin with fixed restitution `e` in (0, 1] for its damping (1 = none).
    pub fn with_restitution(e: f64) -> Result<Self, ParamError> {
        check_half_open("restitution", e, 0.0, 1.0, "1", "(0, 1]")?;
        Ok(Self {
            restitution: Some(e),
            pairs: Vec::new(),
        })
    }

    /// One step of the spring for contact `g` (its fields as in
    /// [`ContactGeometry`]), normal force F_n (N) and stored spring (m).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn kernel(
        &self,
        n: DVec3,
        vt: DVec3,
        overlap: f64,
        effective_radius: f64,
        effective_mass: f64,
        material_pair: u32,
        normal_force: f64,
        spring: DVec3,
        dt: f64,
    ) -> SpringStep {
        let (g_star, mu, zeta) = self.pairs[material_pair as usize];
        let st = 8.0 * g_star * (effective_radius * overlap).sqrt();
        let c = 2.0 * (5.0f64 / 6.0).sqrt() * zeta * (st * effective_mass).sqrt();
        spring_with_coulomb_limit(n, vt, spring, st, c, mu * normal_force, dt)
    }
}

impl TangentialLaw for Mindlin {
    fn name(&self) -> &'static str {
        "Mindlin"
    }

    fn history_fields(&self) -> &'static [HistoryField] {
        &FIELDS
    }

    fn prepare(&mut self, materials: &MaterialTable) -> Result<(), ParamError> {
        let n = materials.len() as u32;
        self.pairs = (0..n * n)
            .map(|p| {
                let m = materials.pair_by_index(p);
                (
                    m.effective_shear_modulus,
                    m.friction,
                    damping_ratio(self.restitution.unwrap_or(m.restitution)),
                )
            })
            .collect();
        Ok(())
    }

    fn max_stiffness(&self, q: &StiffnessQuery) -> f64 {
        let g_star = self.pairs.get(q.material_pair as usize).map_or(0.0, |p| p.0);
        8.0 * g_star * (q.effective_radius * q.max_overlap).sqrt()
    }

    fn force(&self, g: &ContactGeometry, n: &NormalForce, h: &mut [f64], ctx: &StepContext) -> TangentialForce {
        let s = self.kernel(
            g.normal,
            g.tangential_velocity,
            g.overlap,
            g.effective_radius,
            g.effective_mass,
            g.material_pair,
            n.force,
            DVec3::new(h[0], h[1], h[2]),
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
        spring_batch(
            g,
            h,
            ctx.energy,
            out,
            #[inline(always)]
            |k, spring| {
                self.kernel(
                    g.normal_of(k),
                    g.tangential_velocity_of(k),
                    g.overlap[k],
                    g.effective_radius[k],
                    g.effective_mass[k],
                    g.material_pair[k],
                    n.force[k],
                    spring,
                    ctx.dt,
                )
            },
        );
    }
}

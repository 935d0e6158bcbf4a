use snow_core::error::check_half_open;
use snow_core::{HistoryField, MaterialTable, ParamError, StepContext};

use crate::geometry::ContactGeometry;
use crate::law::{NormalForce, StiffnessQuery, TangentialForce, TangentialLaw};
use crate::normal::damping_ratio;
use crate::tangential::spring_with_coulomb_limit;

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

    #[inline(always)]
    fn kernel(&self, g: &ContactGeometry, n: &NormalForce, h: &mut [f64], dt: f64) -> TangentialForce {
        let (g_star, mu, zeta) = self.pairs[g.material_pair as usize];
        let st = 8.0 * g_star * (g.effective_radius * g.overlap).sqrt();
        let c = 2.0 * (5.0f64 / 6.0).sqrt() * zeta * (st * g.effective_mass).sqrt();
        spring_with_coulomb_limit(g, h, st, c, mu * n.force, dt)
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

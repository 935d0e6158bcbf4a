use snow_core::error::check_half_open;
use snow_core::{MaterialTable, ParamError, StepContext};

use crate::batch::{GeometryBatch, Lanes, NormalBatch};
use crate::geometry::ContactGeometry;
use crate::law::{NormalForce, NormalLaw, StiffnessQuery};
use crate::normal::damping_ratio;

/// Hertz normal contact with the viscous damping used with Hertz–Mindlin
/// in EDEM and LIGGGHTS.
///
/// # Model
/// F = (4/3) E* √R* δ^{3/2} + 2 √(5/6) ζ(e) √(S_n m*) δ̇, S_n = 2 E* √(R* δ),
/// clipped at zero; ζ(e) = −ln e / √(π² + ln² e). E* and e come from the
/// material pair (see `snow_core::MaterialPair`), unless a restitution is
/// fixed with [`Hertz::with_restitution`].
///
/// # Parameters
/// Material Young's modulus E (Pa), Poisson ratio ν and restitution e.
///
/// # State
/// None.
///
/// # Validity
/// Elastic spheres, small strain. The damping gives a restitution close to,
/// not equal to, e (within a few per cent, Thornton et al. 2013).
///
/// # References
/// Hertz 1882; Tsuji, Tanaka & Ishida 1992, Powder Technol. 71:239;
/// LIGGGHTS `gran model hertz` docs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Hertz {
    restitution: Option<f64>,
    /// Per material pair: (E* in Pa, damping ratio ζ).
    pairs: Vec<(f64, f64)>,
}

impl Hertz {
    /// Hertz with material-pair restitution.
    pub fn new() -> Self {
        Self::default()
    }

    /// Hertz with a fixed restitution `e` in (0, 1] (1 = elastic).
    pub fn with_restitution(e: f64) -> Result<Self, ParamError> {
        check_half_open("restitution", e, 0.0, 1.0, "1", "(0, 1]")?;
        Ok(Self {
            restitution: Some(e),
            pairs: Vec::new(),
        })
    }

    /// The law for one contact (see [`ContactGeometry`] for the fields).
    #[inline(always)]
    fn kernel(
        &self,
        overlap: f64,
        approach_velocity: f64,
        effective_radius: f64,
        effective_mass: f64,
        material_pair: u32,
    ) -> NormalForce {
        let (e_star, zeta) = self.pairs[material_pair as usize];
        let root = (effective_radius * overlap).sqrt();
        let sn = 2.0 * e_star * root;
        let elastic = 2.0 / 3.0 * sn * overlap;
        let c = 2.0 * (5.0f64 / 6.0).sqrt() * zeta * (sn * effective_mass).sqrt();
        let force = (elastic + c * approach_velocity).max(0.0);
        NormalForce {
            force,
            stiffness: sn,
            energy: 0.4 * elastic * overlap,
        }
    }
}

impl NormalLaw for Hertz {
    fn name(&self) -> &'static str {
        "Hertz"
    }

    fn prepare(&mut self, materials: &MaterialTable) -> Result<(), ParamError> {
        let n = materials.len() as u32;
        self.pairs.clear();
        for a in 0..n {
            for b in 0..n {
                let p = materials.pair(a, b);
                let e = self.restitution.unwrap_or(p.restitution);
                self.pairs.push((p.effective_youngs_modulus, damping_ratio(e)));
            }
        }
        Ok(())
    }

    fn max_stiffness(&self, q: &StiffnessQuery) -> f64 {
        let e_star = self.pairs.get(q.material_pair as usize).map_or(0.0, |p| p.0);
        2.0 * e_star * (q.effective_radius * q.max_overlap).sqrt()
    }

    fn force(&self, g: &ContactGeometry, _h: &mut [f64], _ctx: &StepContext) -> NormalForce {
        self.kernel(
            g.overlap,
            g.approach_velocity,
            g.effective_radius,
            g.effective_mass,
            g.material_pair,
        )
    }

    fn force_batch(&self, g: &GeometryBatch, _h: &mut [Lanes], ctx: &StepContext, out: &mut NormalBatch) {
        out.fill(
            g.len(),
            ctx.energy,
            #[inline(always)]
            |k| {
                self.kernel(
                    g.overlap[k],
                    g.approach_velocity[k],
                    g.effective_radius[k],
                    g.effective_mass[k],
                    g.material_pair[k],
                )
            },
        );
    }
}

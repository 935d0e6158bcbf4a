use glam::DVec3;
use snow_core::error::{check_non_negative, check_open, check_positive};
use snow_core::{HistoryField, MaterialTable, ParamError, StepContext};

use crate::geometry::ContactGeometry;
use crate::law::{NormalForce, StiffnessQuery, TangentialForce, TangentialLaw};
use crate::tangential::rotate_into_plane;

const FIELDS: [HistoryField; 7] = [
    HistoryField::new("force_x", "N"),
    HistoryField::new("force_y", "N"),
    HistoryField::new("force_z", "N"),
    HistoryField::new("turning_point_x", "N"),
    HistoryField::new("turning_point_y", "N"),
    HistoryField::new("turning_point_z", "N"),
    HistoryField::new("previous_normal_force", "N"),
];

/// Walton–Braun tangential law: incremental friction whose stiffness
/// degrades towards the Coulomb limit, mimicking Mindlin–Deresiewicz
/// micro-slip.
///
/// # Model
/// The stored tangential force T grows by K_T Δs for a slip increment Δs
/// = v_t Δt, with, along the slip direction e,
/// - K_T = K_T0 (1 − (T − T*)/(μN − T*))^γ,
///
/// where T and T* are the components along e of the force and of the last
/// turning point. A turning point is recorded (T* ← T) whenever the slip
/// reverses, i.e. (T − T*)·Δs < 0; with T* measured along the new direction
/// this gives the unloading branch K_T0 (1 − (T* − T)/(μN + T*))^γ of
/// Walton & Braun. |T| is capped at μN (sliding, K_T → 0 at the limit).
/// When N changes, T and T* are scaled by N/N_previous. The force on j is −T.
///
/// # Parameters
/// | symbol | unit | meaning |
/// |---|---|---|
/// | K_T0 | N/m | initial tangential stiffness (Walton 1993: 2/7 K₁) |
/// | μ | 1 | friction; from the material pair unless fixed |
/// | γ | 1 | degradation exponent, 1/3 by default, in (0, 1) |
///
/// # State
/// T (N, 3 components), T* (N, 3 components), previous N (N).
///
/// # Elastic energy
/// |T|²/(2 K_T0), a lower bound of the energy recovered on unloading.
///
/// # References
/// Walton & Braun 1986, J. Rheol. 30(5):949; Walton 1993, Mech. Mater. 16:239.
#[derive(Debug, Clone, PartialEq)]
pub struct WaltonBraunFriction {
    k0: f64,
    gamma: f64,
    mu: Option<f64>,
    pair_mu: Vec<f64>,
}

impl WaltonBraunFriction {
    /// Initial stiffness `k_t0` (N/m), γ = 1/3, μ from the material pair.
    pub fn new(k_t0: f64) -> Result<Self, ParamError> {
        check_positive("initial tangential stiffness k_t0", k_t0, "N/m")?;
        Ok(Self {
            k0: k_t0,
            gamma: 1.0 / 3.0,
            mu: None,
            pair_mu: Vec::new(),
        })
    }

    /// Fixes μ ≥ 0 for every pair.
    pub fn with_friction(mut self, mu: f64) -> Result<Self, ParamError> {
        self.mu = Some(check_non_negative("friction coefficient", mu, "1")?);
        Ok(self)
    }

    /// Sets the degradation exponent γ in (0, 1).
    pub fn with_exponent(mut self, gamma: f64) -> Result<Self, ParamError> {
        self.gamma = check_open("degradation exponent gamma", gamma, 0.0, 1.0, "1", "(0, 1)")?;
        Ok(self)
    }

    #[inline(always)]
    fn kernel(&self, g: &ContactGeometry, n: &NormalForce, h: &mut [f64], dt: f64) -> TangentialForce {
        let limit = self.pair_mu[g.material_pair as usize] * n.force;
        let mut t = rotate_into_plane(DVec3::new(h[0], h[1], h[2]), g.normal);
        let mut turn = rotate_into_plane(DVec3::new(h[3], h[4], h[5]), g.normal);
        let previous = h[6];
        if n.force <= 0.0 {
            t = DVec3::ZERO;
            turn = DVec3::ZERO;
        } else if previous > 0.0 {
            let s = n.force / previous;
            t *= s;
            turn *= s;
        }
        let ds = g.tangential_velocity * dt;
        let len = ds.length();
        let mut sliding = false;
        if len > 0.0 && limit > 0.0 {
            if (t - turn).dot(ds) < 0.0 {
                turn = t;
            }
            let e = ds / len;
            let (te, turn_e) = (t.dot(e), turn.dot(e));
            let room = limit - turn_e;
            let k = if room > 0.0 {
                self.k0 * (1.0 - (te - turn_e) / room).max(0.0).powf(self.gamma)
            } else {
                0.0
            };
            t += k * ds;
        }
        let t2 = t.length_squared();
        if t2 >= limit * limit {
            sliding = t2 > 0.0;
            t = if t2 > 0.0 { t * (limit / t2.sqrt()) } else { DVec3::ZERO };
        }
        h[..3].copy_from_slice(&t.to_array());
        h[3..6].copy_from_slice(&turn.to_array());
        h[6] = n.force;
        TangentialForce {
            force: -t,
            energy: 0.5 * t2.min(limit * limit) / self.k0,
            sliding,
        }
    }
}

impl TangentialLaw for WaltonBraunFriction {
    fn name(&self) -> &'static str {
        "WaltonBraunFriction"
    }

    fn history_fields(&self) -> &'static [HistoryField] {
        &FIELDS
    }

    fn prepare(&mut self, materials: &MaterialTable) -> Result<(), ParamError> {
        self.pair_mu = super::friction_per_pair(self.mu, materials);
        Ok(())
    }

    fn max_stiffness(&self, _q: &StiffnessQuery) -> f64 {
        self.k0
    }

    fn force(&self, g: &ContactGeometry, n: &NormalForce, h: &mut [f64], ctx: &StepContext) -> TangentialForce {
        self.kernel(g, n, h, ctx.dt)
    }
}

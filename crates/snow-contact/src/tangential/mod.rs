//! Built-in tangential (friction) laws.

mod coulomb;
mod mindlin;
mod walton_braun_friction;

pub use coulomb::CoulombSpring;
pub use mindlin::Mindlin;
pub use walton_braun_friction::WaltonBraunFriction;

use glam::DVec3;
use snow_core::MaterialTable;

use crate::batch::{GeometryBatch, Lanes, TangentialBatch};
use crate::law::TangentialForce;

/// Friction coefficient of every material pair: `fixed` if given, else the
/// pair's mixed value, indexed like `MaterialTable::pair_index`.
pub(crate) fn friction_per_pair(fixed: Option<f64>, materials: &MaterialTable) -> Vec<f64> {
    let n = materials.len() as u32;
    (0..n * n)
        .map(|p| fixed.unwrap_or(materials.pair_by_index(p).friction))
        .collect()
}

/// Rotates a stored tangential vector into the current tangent plane (unit
/// normal `n`), keeping its length: the grains may have rolled since it was
/// stored. A vector along the normal (no tangential part) becomes zero.
#[inline(always)]
pub fn rotate_into_plane(v: DVec3, n: DVec3) -> DVec3 {
    let old = v.length_squared();
    let p = v - v.dot(n) * n;
    let new = p.length_squared();
    // a select, not a branch: batches of contacts run as vector code
    let scale = if new > 0.0 { (old / new).sqrt() } else { 0.0 };
    p * scale
}

/// What [`spring_with_coulomb_limit`] returns: the force and the new
/// spring.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SpringStep {
    pub force: TangentialForce,
    /// Stored tangential displacement after the step, m.
    pub spring: DVec3,
}

/// Linear tangential spring with history, viscous damping and the Coulomb
/// limit, for unit normal `n`, tangential velocity `vt` (m/s), stored
/// tangential displacement `spring` (m, frame of the first member), spring
/// stiffness `k` (N/m), damping coefficient `c` (N s/m) and friction limit
/// `limit` = μ F_n (N):
///
/// 1. rotate `spring` into the current tangent plane, add v_t Δt;
/// 2. F_t = −k ξ − c v_t;
/// 3. if |F_t| > μ F_n: F_t ← μ F_n F_t/|F_t| (sliding) and the spring is
///    set so that −k ξ − c v_t = F_t, i.e. it holds exactly the sliding force.
///
/// Written with selects rather than branches, for batches.
#[inline(always)]
pub(crate) fn spring_with_coulomb_limit(
    n: DVec3,
    vt: DVec3,
    spring: DVec3,
    k: f64,
    c: f64,
    limit: f64,
    dt: f64,
) -> SpringStep {
    let stuck = rotate_into_plane(spring, n) + vt * dt;
    let damping = c * vt;
    let trial = -k * stuck - damping;
    let f2 = trial.length_squared();
    let sliding = f2 > limit * limit;
    let force = if sliding { trial * (limit / f2.sqrt()) } else { trial };
    // one division, not one per component
    let compliance = if k > 0.0 { 1.0 / k } else { 0.0 };
    let slid = -(force + damping) * compliance;
    let spring = if sliding { slid } else { stuck };
    SpringStep {
        force: TangentialForce {
            force,
            energy: 0.5 * k * spring.length_squared(),
            sliding,
        },
        spring,
    }
}

/// The batch loop of a law whose history is one stored spring (x, y, z):
/// `step(k, spring)` gives contact k's step from its stored spring; the new
/// spring is written back and the force into `out`, with its energy only
/// if `energy` ([`snow_core::StepContext::energy`]).
#[inline(always)]
pub(crate) fn spring_batch(
    g: &GeometryBatch,
    history: &mut [Lanes],
    energy: bool,
    out: &mut TangentialBatch,
    step: impl Fn(usize, DVec3) -> SpringStep,
) {
    let [hx, hy, hz] = history else {
        return;
    };
    out.fill(
        g.len(),
        energy,
        #[inline(always)]
        |k| {
            let s = step(k, DVec3::new(hx[k], hy[k], hz[k]));
            (hx[k], hy[k], hz[k]) = (s.spring.x, s.spring.y, s.spring.z);
            s.force
        },
    );
}

//! Built-in tangential (friction) laws.

mod coulomb;
mod mindlin;
mod walton_braun_friction;

pub use coulomb::CoulombSpring;
pub use mindlin::Mindlin;
pub use walton_braun_friction::WaltonBraunFriction;

use glam::DVec3;
use snow_core::MaterialTable;

use crate::geometry::ContactGeometry;
use crate::law::{NormalForce, TangentialForce};

/// Friction coefficient of every material pair: `fixed` if given, else the
/// pair's mixed value, indexed like `MaterialTable::pair_index`.
pub(crate) fn friction_per_pair(fixed: Option<f64>, materials: &MaterialTable) -> Vec<f64> {
    let n = materials.len() as u32;
    (0..n * n)
        .map(|p| fixed.unwrap_or(materials.pair_by_index(p).friction))
        .collect()
}

/// The tight loop of a built-in law's `force_batch`: `kernel` applied to
/// each contact with its history row of `width` values.
#[inline(always)]
pub(crate) fn batch(
    geometry: &[ContactGeometry],
    normal: &[NormalForce],
    history: &mut [f64],
    width: usize,
    out: &mut [TangentialForce],
    kernel: impl Fn(&ContactGeometry, &NormalForce, &mut [f64]) -> TangentialForce,
) {
    for (((g, n), h), o) in geometry
        .iter()
        .zip(normal)
        .zip(history.chunks_exact_mut(width))
        .zip(out.iter_mut())
    {
        *o = kernel(g, n, h);
    }
}

/// Rotates a stored tangential vector into the current tangent plane (unit
/// normal `n`), keeping its length: the grains may have rolled since it was
/// stored.
#[inline(always)]
pub fn rotate_into_plane(v: DVec3, n: DVec3) -> DVec3 {
    let old = v.length_squared();
    if old == 0.0 {
        return v;
    }
    let p = v - v.dot(n) * n;
    let new = p.length_squared();
    if new == 0.0 {
        DVec3::ZERO
    } else {
        p * (old / new).sqrt()
    }
}

/// Linear tangential spring with history, viscous damping and the Coulomb
/// limit, for spring stiffness `k` (N/m), damping coefficient `c` (N s/m)
/// and friction limit `limit` = μ F_n (N). `spring` is the stored
/// tangential displacement (m) in the frame of the first member.
///
/// 1. rotate `spring` into the current tangent plane, add v_t Δt;
/// 2. F_t = −k ξ − c v_t;
/// 3. if |F_t| > μ F_n: F_t ← μ F_n F_t/|F_t| (sliding) and the spring is
///    set so that −k ξ − c v_t = F_t, i.e. it holds exactly the sliding force.
#[inline(always)]
pub(crate) fn spring_with_coulomb_limit(
    g: &ContactGeometry,
    spring: &mut [f64],
    k: f64,
    c: f64,
    limit: f64,
    dt: f64,
) -> TangentialForce {
    let mut xi = rotate_into_plane(DVec3::new(spring[0], spring[1], spring[2]), g.normal);
    xi += g.tangential_velocity * dt;
    let damping = c * g.tangential_velocity;
    let mut force = -k * xi - damping;
    let f2 = force.length_squared();
    let sliding = f2 > limit * limit;
    if sliding {
        force *= limit / f2.sqrt();
        xi = if k > 0.0 { -(force + damping) / k } else { DVec3::ZERO };
    }
    spring.copy_from_slice(&xi.to_array());
    TangentialForce {
        force,
        energy: 0.5 * k * xi.length_squared(),
        sliding,
    }
}

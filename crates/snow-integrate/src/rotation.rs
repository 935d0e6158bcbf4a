//! Orientation update from angular velocity.

use glam::{DQuat, DVec3};
use snow_core::rotation::exp_map;

/// Rotates `q` by the rotation that a constant angular velocity `omega`
/// (rad/s, world frame) produces in `dt` (s): q ← exp(ω Δt / 2) q, then
/// renormalised. Exact for constant spin. For half-angles below 0.1 rad the
/// sine and cosine come from their Taylor series to 10th order (error below
/// 1e-20), which is several times cheaper than calling `sin_cos`; the
/// renormalisation is then one Newton step q (3 − |q|²)/2, which is exact
/// to O((|q|² − 1)²) for a quaternion that was unit one step before.
#[inline]
pub fn rotate(q: DQuat, omega: DVec3, dt: f64) -> DQuat {
    if omega.length_squared() == 0.0 {
        return q;
    }
    let (turn, small) = exp_map(omega, dt);
    let r = turn * q;
    if small {
        r * (0.5 * (3.0 - r.length_squared()))
    } else {
        r.normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_trig_branches_agree_with_axis_angle() {
        for &(w, dt) in &[(1.0, 1e-3), (50.0, 3.9e-3), (10.0, 0.03), (100.0, 0.05)] {
            let omega = DVec3::new(0.3, -0.5, 0.8).normalize() * w;
            let q = rotate(DQuat::IDENTITY, omega, dt);
            let exact = DQuat::from_scaled_axis(omega * dt);
            assert!((q - exact).length() < 1e-15, "w {w} dt {dt}: {q} vs {exact}");
        }
    }

    #[test]
    fn many_small_rotations_stay_unit_and_add_up() {
        let omega = DVec3::new(0.3, -0.5, 0.8) * 40.0;
        let (dt, steps) = (1e-5, 100_000);
        let mut q = DQuat::from_xyzw(0.1, 0.2, 0.3, 0.9).normalize();
        let start = q;
        for _ in 0..steps {
            q = rotate(q, omega, dt);
        }
        assert!((q.length() - 1.0).abs() < 1e-14, "|q| = {}", q.length());
        let exact = DQuat::from_scaled_axis(omega * (dt * steps as f64)) * start;
        let err = (q - exact).length().min((q + exact).length());
        assert!(err < 1e-11, "accumulated error {err:e}");
    }
}

//! Orientation update from angular velocity.

use glam::{DQuat, DVec3};

/// Rotates `q` by the rotation that a constant angular velocity `omega`
/// (rad/s, world frame) produces in `dt` (s): q ← exp(ω Δt / 2) q, then
/// renormalised. Exact for constant spin. For half-angles below 0.1 rad the
/// sine and cosine come from their Taylor series to 10th order (error below
/// 1e-20), which is several times cheaper than calling `sin_cos`.
#[inline]
pub fn rotate(q: DQuat, omega: DVec3, dt: f64) -> DQuat {
    let w2 = omega.length_squared();
    if w2 == 0.0 {
        return q;
    }
    let half = 0.5 * dt;
    let theta2 = w2 * half * half; // (|ω| Δt / 2)²
    let (sinc, cos) = if theta2 < 0.01 {
        let t = theta2;
        let sinc = 1.0 - t / 6.0 * (1.0 - t / 20.0 * (1.0 - t / 42.0 * (1.0 - t / 72.0 * (1.0 - t / 110.0))));
        let cos = 1.0 - t / 2.0 * (1.0 - t / 12.0 * (1.0 - t / 30.0 * (1.0 - t / 56.0 * (1.0 - t / 90.0))));
        (sinc, cos)
    } else {
        let theta = theta2.sqrt();
        let (s, c) = theta.sin_cos();
        (s / theta, c)
    };
    let v = omega * (half * sinc);
    let dq = DQuat::from_xyzw(v.x, v.y, v.z, cos);
    (dq * q).normalize()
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
}

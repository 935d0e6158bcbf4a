//! Orientation update from angular velocity.

use glam::{DQuat, DVec3};

/// Taylor coefficients of sin(θ)/θ and cos(θ) in θ², to θ¹⁰.
const SINC: [f64; 6] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
];
const COS: [f64; 6] = [
    1.0,
    -1.0 / 2.0,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
];

#[inline(always)]
fn horner(c: &[f64; 6], t: f64) -> f64 {
    c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))))
}

/// Rotates `q` by the rotation that a constant angular velocity `omega`
/// (rad/s, world frame) produces in `dt` (s): q ← exp(ω Δt / 2) q, then
/// renormalised. Exact for constant spin. For half-angles below 0.1 rad the
/// sine and cosine come from their Taylor series to 10th order (error below
/// 1e-20), which is several times cheaper than calling `sin_cos`; the
/// renormalisation is then one Newton step q (3 − |q|²)/2, which is exact
/// to O((|q|² − 1)²) for a quaternion that was unit one step before.
#[inline]
pub fn rotate(q: DQuat, omega: DVec3, dt: f64) -> DQuat {
    let w2 = omega.length_squared();
    if w2 == 0.0 {
        return q;
    }
    let half = 0.5 * dt;
    let theta2 = w2 * half * half; // (|ω| Δt / 2)²
    if theta2 < 0.01 {
        let v = omega * (half * horner(&SINC, theta2));
        let r = DQuat::from_xyzw(v.x, v.y, v.z, horner(&COS, theta2)) * q;
        r * (0.5 * (3.0 - r.length_squared()))
    } else {
        let theta = theta2.sqrt();
        let (s, c) = theta.sin_cos();
        let v = omega * (half * s / theta);
        (DQuat::from_xyzw(v.x, v.y, v.z, c) * q).normalize()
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

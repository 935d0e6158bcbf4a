//! Unit quaternions of rotation vectors (the exponential map), cheap for
//! the small rotations of one time step.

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

/// Half-angles (rad) below whose square, 0.01, the series are used.
const SERIES_LIMIT: f64 = 0.01;

#[inline(always)]
fn horner(c: &[f64; 6], t: f64) -> f64 {
    c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))))
}

/// The unit quaternion exp(ω t / 2) of the rotation by the rotation vector
/// ω t (axis times angle, rad): the turn that a constant angular velocity
/// `omega` (rad/s) makes in a time `t` (s); with `t` = 1, the rotation by
/// the rotation vector `omega` (rad). For half-angles below 0.1 rad the
/// sine and cosine come from their Taylor series to 10th order (error below
/// 1e-20), several times cheaper than `sin_cos`. Returns the quaternion and
/// whether the series were used; its norm is 1 to round-off either way.
#[inline]
pub fn exp_map(omega: DVec3, t: f64) -> (DQuat, bool) {
    let w2 = omega.length_squared();
    if w2 == 0.0 {
        return (DQuat::IDENTITY, true);
    }
    let half = 0.5 * t;
    let theta2 = w2 * half * half; // (|ω| t / 2)²
    if theta2 < SERIES_LIMIT {
        let v = omega * (half * horner(&SINC, theta2));
        (DQuat::from_xyzw(v.x, v.y, v.z, horner(&COS, theta2)), true)
    } else {
        let theta = theta2.sqrt();
        let (s, c) = theta.sin_cos();
        let v = omega * (half * s / theta);
        (DQuat::from_xyzw(v.x, v.y, v.z, c), false)
    }
}

/// The unit quaternion of the rotation by the rotation vector `v` (axis
/// times angle, rad), as `DQuat::from_scaled_axis` but by series for
/// angles below 0.2 rad ([`exp_map`]).
#[inline]
pub fn from_rotation_vector(v: DVec3) -> DQuat {
    exp_map(v, 1.0).0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_trig_branches_agree_with_axis_angle() {
        for angle in [0.0, 1e-12, 1e-6, 1e-3, 0.05, 0.19, 0.21, 1.0, 3.0] {
            let v = DVec3::new(0.3, -0.5, 0.8).normalize() * angle;
            let q = from_rotation_vector(v);
            let exact = DQuat::from_scaled_axis(v);
            assert!((q - exact).length() < 1e-15, "angle {angle}: {q} vs {exact}");
            assert!((q.length() - 1.0).abs() < 1e-15, "angle {angle}: |q| = {}", q.length());
        }
    }
}

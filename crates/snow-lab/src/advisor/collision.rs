//! The advisor for a binary collision: the time step its restitution
//! needs.

use serde::Serialize;
use snow_core::error::{check_half_open, check_non_negative, check_positive};
use snow_core::ParamError;

use super::percent;

/// The restitution error of a Walton–Braun collision against the time
/// step, as its envelope: each pair (f, e) says that from f on (f the
/// fraction of the critical step) the `collision-step` study measured an
/// error of e, and none larger at any smaller fraction of its scan (every
/// [`RESTITUTION_STEP_SCAN`] from 0.15 to 1, either integrator;
/// docs/accuracy.md). The error does not grow smoothly with the step: the
/// contact begins and ends between steps, so it jumps from fraction to
/// fraction (0.23 % at 0.16, 0.94 % at 0.28, 2.3 % at 0.34); only its
/// running maximum bounds it.
pub const RESTITUTION_STEP_ENVELOPE: [(f64, f64); 18] = [
    (0.15, 1.501e-5),
    (0.16, 2.238e-3),
    (0.19, 5.322e-3),
    (0.22, 6.869e-3),
    (0.26, 7.657e-3),
    (0.28, 9.387e-3),
    (0.34, 2.295e-2),
    (0.39, 2.636e-2),
    (0.50, 3.398e-2),
    (0.51, 3.812e-2),
    (0.54, 4.731e-2),
    (0.56, 5.533e-2),
    (0.61, 7.214e-2),
    (0.82, 9.117e-2),
    (0.83, 1.166e-1),
    (0.87, 1.296e-1),
    (0.88, 1.510e-1),
    (0.91, 2.553e-1),
];

/// Spacing of the fractions of the `collision-step` study's scan.
pub const RESTITUTION_STEP_SCAN: f64 = 0.01;

/// The largest fraction of the scan whose enveloped restitution error is
/// within `tolerance`, and that error; the envelope's first fraction
/// (with its error) if even that is not.
fn enveloped_step(tolerance: f64) -> (f64, f64) {
    let t = &RESTITUTION_STEP_ENVELOPE;
    match t.iter().position(|&(_, e)| e > tolerance) {
        Some(0) => t[0],
        Some(k) => (t[k].0 - RESTITUTION_STEP_SCAN, t[k - 1].1),
        None => (1.0, t[t.len() - 1].1),
    }
}

/// Largest fraction of the critical step the collision advisor sets: the
/// critical step √(m/K₁) itself.
const MAX_COLLISION_SAFETY: f64 = 1.0;

/// Two equal grains meeting head-on, each spinning about the line of
/// centres or about an axis across it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CollisionScene {
    /// Grain radius, m.
    pub radius_m: f64,
    /// Speed of each grain towards the other, m/s.
    pub approach_speed_m_s: f64,
    /// Spin of each grain, rad/s.
    pub angular_velocity_rad_s: f64,
    /// Whether the spin is about an axis across the line of centres (it
    /// slides the contact point sideways), rather than about the line.
    pub spin_across: bool,
}

/// What the advisor found for a collision.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CollisionAdvice {
    /// Largest predicted change of the restitution, 1.
    pub tolerance: f64,
    /// Share of the grains' kinetic energy in their rotation, 1.
    pub rotational_energy_share: f64,
    /// Whether the advised model keeps the tangential (friction) law: off
    /// when nothing slides the contact point sideways, for then the
    /// tangential force is exactly zero.
    pub friction: bool,
    /// Time step as a fraction of the critical step √(m/K₁).
    pub time_step_safety: f64,
    /// Predicted error of the restitution at that step, c f³, 1.
    pub predicted_error: f64,
    /// Why, with the numbers.
    pub why: String,
}

/// The advice for `scene` at `tolerance` (in (0, 1]), the relative change
/// of the restitution the time step may cause: the largest fraction f of
/// the critical step whose [`RESTITUTION_STEP_ENVELOPE`] is within it,
/// at most 1. A scene with a non-positive radius, a negative speed or spin,
/// or no approach is refused, naming the field.
pub fn advise_collision(scene: &CollisionScene, tolerance: f64) -> Result<CollisionAdvice, ParamError> {
    check_half_open("advisor tolerance", tolerance, 0.0, 1.0, "1", "(0, 1]")?;
    check_positive("grain radius", scene.radius_m, "m")?;
    check_positive("approach speed", scene.approach_speed_m_s, "m/s")?;
    check_non_negative("angular velocity", scene.angular_velocity_rad_s, "rad/s")?;
    let (f, error) = enveloped_step(tolerance);
    let f = f.min(MAX_COLLISION_SAFETY);
    // per unit mass: v² for translation, (2/5) r² ω² for rotation
    let translation = scene.approach_speed_m_s.powi(2);
    let rotation = 0.4 * (scene.radius_m * scene.angular_velocity_rad_s).powi(2);
    let share = rotation / (translation + rotation);
    let friction = scene.spin_across && scene.angular_velocity_rad_s > 0.0;
    Ok(CollisionAdvice {
        tolerance,
        rotational_energy_share: share,
        friction,
        time_step_safety: f,
        predicted_error: error,
        why: format!(
            "restitution error at most {} up to f = {f:.2} of the critical step (the collision-step study's envelope); \
             rotation carries {} of the kinetic energy; {}",
            percent(error),
            percent(share),
            if friction {
                "keeps friction: the spin slides the contact point"
            } else {
                "switches off friction: nothing slides the contact point, the tangential force is zero"
            }
        ),
    })
}

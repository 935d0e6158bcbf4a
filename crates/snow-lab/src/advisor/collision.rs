//! The advisor for a binary collision: the time step its restitution
//! needs.

use serde::Serialize;
use snow_core::error::{check_half_open, check_non_negative, check_positive};
use snow_core::ParamError;

use super::percent;

/// Coefficient c of the restitution error of a Walton–Braun collision
/// against the time step, at most c f³ with f the fraction of the critical
/// step: the largest ratio of error to f³ over the `collision-step` study
/// for f from 0.2 to 1 (1.9e-3 at 0.2, 3.4e-2 at 0.5, 0.18 at 1, either
/// integrator; docs/accuracy.md).
pub const RESTITUTION_STEP_COEFFICIENT: f64 = 0.27;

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
/// the critical step with [`RESTITUTION_STEP_COEFFICIENT`] f³ within it,
/// at most 1. A scene with a non-positive radius, a negative speed or spin,
/// or no approach is refused, naming the field.
pub fn advise_collision(scene: &CollisionScene, tolerance: f64) -> Result<CollisionAdvice, ParamError> {
    check_half_open("advisor tolerance", tolerance, 0.0, 1.0, "1", "(0, 1]")?;
    check_positive("grain radius", scene.radius_m, "m")?;
    check_positive("approach speed", scene.approach_speed_m_s, "m/s")?;
    check_non_negative("angular velocity", scene.angular_velocity_rad_s, "rad/s")?;
    let c = RESTITUTION_STEP_COEFFICIENT;
    let f = (tolerance / c).cbrt().min(MAX_COLLISION_SAFETY);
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
        predicted_error: c * f.powi(3),
        why: format!(
            "restitution error at most {c} f^3 (collision-step study): {} at f = {f:.3}; rotation carries {} of the kinetic energy; {}",
            percent(c * f.powi(3)),
            percent(share),
            if friction {
                "keeps friction: the spin slides the contact point"
            } else {
                "switches off friction: nothing slides the contact point, the tangential force is zero"
            }
        ),
    })
}

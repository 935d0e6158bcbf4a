//! Local (non-viscous) damping for quasi-static runs.

use snow_core::error::{check_non_negative, ParamError};
use snow_core::tasks::map_tasks;
use snow_core::{MotionKind, Particles};

/// Cundall's local non-viscous damping: each force and torque component is
/// reduced by α |F| in the direction opposing the grain's velocity,
/// F_k ← F_k − α |F_k| sign(v_k). It removes kinetic energy at a rate
/// proportional to the unbalanced force, not to velocity, so it settles a
/// packing without adding viscosity to contacts. Off by default; use only
/// for quasi-static runs (it is not physical dissipation).
///
/// Reference: Cundall 1987; PFC and YADE `NewtonIntegrator.damping`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalDamping {
    alpha: f64,
}

impl LocalDamping {
    /// Damping coefficient α in [0, 1).
    pub fn new(alpha: f64) -> Result<Self, ParamError> {
        check_non_negative("local damping alpha", alpha, "1")?;
        if alpha >= 1.0 {
            return Err(ParamError::OutOfRange {
                field: "local damping alpha",
                value: alpha,
                unit: "1",
                valid: "[0, 1)",
            });
        }
        Ok(Self { alpha })
    }

    /// The coefficient α.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Applies the damping to the forces and torques of all free grains;
    /// in parallel when the current rayon pool has more than one thread
    /// (each grain on its own, so the result does not depend on it).
    pub fn apply(&self, p: &mut Particles) {
        let a = self.alpha;
        let k = p.kinematics_mut();
        let damp = |f: &mut glam::DVec3, v: glam::DVec3| {
            let s = glam::DVec3::new(v.x.signum(), v.y.signum(), v.z.signum());
            let s = glam::DVec3::select(v.cmpeq(glam::DVec3::ZERO), glam::DVec3::ZERO, s);
            *f -= a * f.abs() * s;
        };
        map_tasks(k, |_, task| {
            let states = task.velocity.iter().zip(task.angular_velocity.iter()).zip(task.motion);
            for ((f, t), ((v, w), m)) in task.force.iter_mut().zip(task.torque.iter_mut()).zip(states) {
                if *m == MotionKind::Free {
                    damp(f, *v);
                    damp(t, *w);
                }
            }
        });
    }
}

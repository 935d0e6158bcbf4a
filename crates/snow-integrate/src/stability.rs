//! Guarding a run against divergence.

use snow_core::error::check_positive;
use snow_core::{MotionKind, ParamError, Particles};
use thiserror::Error;

/// A run that became unstable. The run stops before the bad state reaches
/// any output.
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "simulation unstable at step {step}: grain {grain} has {quantity} = {value:e}; \
     the time step {dt:e} s is too large or a law misbehaves; try dt <= {suggested_dt:e} s"
)]
pub struct InstabilityError {
    /// Step at which the problem was found.
    pub step: u64,
    /// Tag of the grain concerned.
    pub grain: u32,
    /// What was wrong, e.g. `"non-finite velocity"` or `"displacement per step / radius"`.
    pub quantity: &'static str,
    /// The offending value.
    pub value: f64,
    /// The time step used, s.
    pub dt: f64,
    /// A time step that should be stable, s.
    pub suggested_dt: f64,
}

/// Checks the grains after each step: every position, velocity and angular
/// velocity finite; no grain moving more than `max_step_fraction` of its
/// radius in one step, nor spinning by more than that angle (rad) in one
/// step. A stable DEM step moves grains by a small fraction of the overlap
/// scale, so larger motion means the step no longer resolves contacts and
/// the energy runs away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityMonitor {
    max_step_fraction: f64,
}

impl Default for StabilityMonitor {
    fn default() -> Self {
        Self { max_step_fraction: 0.1 }
    }
}

impl StabilityMonitor {
    /// A monitor that allows grains to move `max_step_fraction` (> 0) of
    /// their radius per step.
    pub fn new(max_step_fraction: f64) -> Result<Self, ParamError> {
        check_positive("max displacement per step / radius", max_step_fraction, "1")?;
        Ok(Self { max_step_fraction })
    }

    /// Allowed displacement per step as a fraction of the radius.
    pub fn max_step_fraction(&self) -> f64 {
        self.max_step_fraction
    }

    /// Checks all free grains after `step` of size `dt`; `stable_dt` is the
    /// time step to suggest (s). The error names the first offending grain
    /// in store order; the grains are checked in parallel when the current
    /// rayon pool has more than one thread (and the `parallel` feature is
    /// on), with the same answer.
    pub fn check(&self, p: &Particles, step: u64, dt: f64, stable_dt: f64) -> Result<(), InstabilityError> {
        let first_in = |grains: std::ops::Range<usize>| self.first_unstable(p, grains, step, dt, stable_dt);
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            /// Grains per parallel task.
            const GRAINS_PER_TASK: usize = 4096;
            let n = p.len();
            if rayon::current_num_threads() > 1 && n > GRAINS_PER_TASK {
                let found = (0..n.div_ceil(GRAINS_PER_TASK))
                    .into_par_iter()
                    .find_map_first(|c| first_in(c * GRAINS_PER_TASK..((c + 1) * GRAINS_PER_TASK).min(n)));
                return found.map_or(Ok(()), Err);
            }
        }
        first_in(0..p.len()).map_or(Ok(()), Err)
    }

    /// The problem of the first unstable free grain of `grains`, if any.
    fn first_unstable(
        &self,
        p: &Particles,
        grains: std::ops::Range<usize>,
        step: u64,
        dt: f64,
        stable_dt: f64,
    ) -> Option<InstabilityError> {
        let limit = self.max_step_fraction;
        let suggested = stable_dt.min(0.5 * dt);
        let err = |i: usize, quantity, value| InstabilityError {
            step,
            grain: p.tag()[i].0,
            quantity,
            value,
            dt,
            suggested_dt: suggested,
        };
        for i in grains {
            if p.motion()[i] == MotionKind::Fixed {
                continue;
            }
            let (x, v, w) = (p.position[i], p.velocity[i], p.angular_velocity[i]);
            if !x.is_finite() {
                return Some(err(i, "non-finite position", f64::NAN));
            }
            if !v.is_finite() {
                return Some(err(i, "non-finite velocity", f64::NAN));
            }
            if !w.is_finite() {
                return Some(err(i, "non-finite angular velocity", f64::NAN));
            }
            let r = p.radius()[i];
            let step_fraction = v.length() * dt / r;
            if step_fraction > limit {
                let mut e = err(i, "displacement per step / radius", step_fraction);
                e.suggested_dt = e.suggested_dt.min(dt * limit / step_fraction * 0.5);
                return Some(e);
            }
            let angle = w.length() * dt;
            if angle > limit {
                let mut e = err(i, "rotation per step (rad)", angle);
                e.suggested_dt = e.suggested_dt.min(dt * limit / angle * 0.5);
                return Some(e);
            }
        }
        None
    }
}

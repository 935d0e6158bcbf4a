//! Guarding a run against divergence.

use glam::DVec3;
use snow_core::error::check_positive;
use snow_core::tasks::map_ranges;
use snow_core::{KinematicsMut, MotionKind, ParamError, Particles};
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
        let all = GrainMotion::of(p);
        let first_in = |grains: std::ops::Range<usize>| {
            let start = grains.start;
            self.first_problem(all.range(grains), dt, stable_dt)
                .map(|problem| problem.offset(start))
        };
        let found = map_ranges(p.len(), first_in).into_iter().flatten().next();
        found.map_or(Ok(()), |problem| Err(problem.error(step, p.tag()[problem.grain].0, dt)))
    }

    /// The problem of the first unstable free grain of `grains` after a
    /// step of `dt` (s), if any, with `stable_dt` (s) as the step to suggest;
    /// its index counts from the first grain of `grains`. This is the check
    /// of [`StabilityMonitor::check`], for a range of the store (e.g. one
    /// partition of a parallel pass, checked as its grains are done).
    pub fn first_problem(&self, grains: GrainMotion<'_>, dt: f64, stable_dt: f64) -> Option<GrainProblem> {
        let limit = self.max_step_fraction;
        // a quick test without roots or divisions first: it passes only
        // grains the exact test passes (its bounds are smaller by far more
        // than rounding; NaN and infinity fail it), so only a grain near or
        // beyond a limit takes the exact test
        let (dt2, squared_limit) = (dt * dt, limit * limit * (1.0 - 1e-9));
        let GrainMotion {
            position,
            velocity,
            angular_velocity,
            radius,
            motion,
        } = grains;
        for (i, &motion) in motion.iter().enumerate() {
            if motion == MotionKind::Fixed {
                continue;
            }
            let (x, v, w, r) = (position[i], velocity[i], angular_velocity[i], radius[i]);
            let quick = x.is_finite()
                & (v.length_squared() * dt2 <= squared_limit * (r * r))
                & (w.length_squared() * dt2 <= squared_limit);
            if !quick {
                if let Some(found) = self.exact_problem(&grains, i, dt, stable_dt) {
                    return Some(found);
                }
            }
        }
        None
    }

    /// The exact test of grain `i` of `grains` (see
    /// [`StabilityMonitor::first_problem`]).
    fn exact_problem(&self, grains: &GrainMotion<'_>, i: usize, dt: f64, stable_dt: f64) -> Option<GrainProblem> {
        let limit = self.max_step_fraction;
        let problem = |quantity, value| GrainProblem {
            grain: i,
            quantity,
            value,
            suggested_dt: stable_dt.min(0.5 * dt),
        };
        let (x, v, w) = (grains.position[i], grains.velocity[i], grains.angular_velocity[i]);
        if !x.is_finite() {
            return Some(problem("non-finite position", f64::NAN));
        }
        if !v.is_finite() {
            return Some(problem("non-finite velocity", f64::NAN));
        }
        if !w.is_finite() {
            return Some(problem("non-finite angular velocity", f64::NAN));
        }
        let step_fraction = v.length() * dt / grains.radius[i];
        if step_fraction > limit {
            let mut e = problem("displacement per step / radius", step_fraction);
            e.suggested_dt = e.suggested_dt.min(dt * limit / step_fraction * 0.5);
            return Some(e);
        }
        let angle = w.length() * dt;
        if angle > limit {
            let mut e = problem("rotation per step (rad)", angle);
            e.suggested_dt = e.suggested_dt.min(dt * limit / angle * 0.5);
            return Some(e);
        }
        None
    }
}

/// What the stability monitor reads of a contiguous range of grains.
#[derive(Debug, Clone, Copy)]
pub struct GrainMotion<'a> {
    /// Positions, m.
    pub position: &'a [DVec3],
    /// Velocities, m/s.
    pub velocity: &'a [DVec3],
    /// Angular velocities, rad/s.
    pub angular_velocity: &'a [DVec3],
    /// Radii, m.
    pub radius: &'a [f64],
    /// Motion kinds (fixed grains are not checked).
    pub motion: &'a [MotionKind],
}

impl<'a> GrainMotion<'a> {
    /// All grains of the store.
    pub fn of(p: &'a Particles) -> Self {
        Self {
            position: &p.position,
            velocity: &p.velocity,
            angular_velocity: &p.angular_velocity,
            radius: p.radius(),
            motion: p.motion(),
        }
    }

    /// The grains of a range of the store, as a pass over it holds them.
    pub fn of_range(k: &'a KinematicsMut<'_>) -> Self {
        Self {
            position: k.position,
            velocity: k.velocity,
            angular_velocity: k.angular_velocity,
            radius: k.radius,
            motion: k.motion,
        }
    }

    /// The grains `range` of these (indices counted from the first of these).
    ///
    /// # Panics
    /// If `range` reaches beyond these grains.
    pub fn range(&self, range: std::ops::Range<usize>) -> Self {
        Self {
            position: &self.position[range.clone()],
            velocity: &self.velocity[range.clone()],
            angular_velocity: &self.angular_velocity[range.clone()],
            radius: &self.radius[range.clone()],
            motion: &self.motion[range],
        }
    }
}

/// What the stability monitor found wrong with one grain
/// ([`StabilityMonitor::first_problem`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrainProblem {
    /// Index of the grain in the range checked.
    pub grain: usize,
    /// What was wrong (see [`InstabilityError::quantity`]).
    pub quantity: &'static str,
    /// The offending value.
    pub value: f64,
    /// A time step that should be stable, s.
    pub suggested_dt: f64,
}

impl GrainProblem {
    /// The same problem, with its grain's index counted from `offset`
    /// grains earlier (e.g. from the start of the store).
    pub fn offset(self, offset: usize) -> Self {
        Self {
            grain: self.grain + offset,
            ..self
        }
    }

    /// The error for this problem at `step`, taken with the time step `dt`
    /// (s), on the grain whose tag is `tag`.
    pub fn error(&self, step: u64, tag: u32, dt: f64) -> InstabilityError {
        InstabilityError {
            step,
            grain: tag,
            quantity: self.quantity,
            value: self.value,
            dt,
            suggested_dt: self.suggested_dt,
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec3;
    use proptest::prelude::*;
    use snow_core::MotionKind;

    use super::{GrainMotion, StabilityMonitor};

    /// A speed or spin about the limit, or beyond any: a factor of the
    /// limit (just below, at or just above it, or far from it), or not
    /// finite.
    fn about_the_limit() -> impl Strategy<Value = f64> {
        prop_oneof![
            (0.0..2.0f64),
            (-4i64..=4).prop_map(|k| 1.0 + k as f64 * f64::EPSILON),
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(1e200),
        ]
    }

    proptest! {
        /// The quick test in front of the exact one changes no answer: the
        /// first problem is the first grain the exact test finds at fault.
        #[test]
        fn the_quick_test_passes_only_what_the_exact_test_passes(
            grains in prop::collection::vec(
                (about_the_limit(), about_the_limit(), prop::bool::weighted(0.05), 0u8..3, 1e-4..1e-2f64),
                1..60,
            ),
            dt in 1e-8..1e-4f64,
        ) {
            let monitor = StabilityMonitor::default();
            let limit = monitor.max_step_fraction();
            let n = grains.len();
            let mut position = vec![DVec3::ZERO; n];
            let (mut velocity, mut spin) = (vec![DVec3::ZERO; n], vec![DVec3::ZERO; n]);
            let (mut radius, mut motion) = (vec![0.0; n], vec![MotionKind::Free; n]);
            for (k, &(speed, rate, lost, kind, r)) in grains.iter().enumerate() {
                // along a diagonal, so that the length is rounded
                let along = DVec3::new(1.0, 2.0, 2.0) / 3.0;
                velocity[k] = along * (speed * limit * r / dt);
                spin[k] = along * (rate * limit / dt);
                radius[k] = r;
                motion[k] = [MotionKind::Free, MotionKind::Prescribed, MotionKind::Fixed][kind as usize];
                if lost {
                    position[k].y = f64::NAN;
                }
            }
            let grains = GrainMotion {
                position: &position,
                velocity: &velocity,
                angular_velocity: &spin,
                radius: &radius,
                motion: &motion,
            };
            let exact = (0..n)
                .filter(|&i| motion[i] != MotionKind::Fixed)
                .find_map(|i| monitor.exact_problem(&grains, i, dt, 1e-9));
            let found = monitor.first_problem(grains, dt, 1e-9);
            prop_assert_eq!(format!("{found:?}"), format!("{exact:?}"));
        }
    }
}

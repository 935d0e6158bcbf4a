//! The checks of a step: the stability monitor and the domain.

use super::*;

impl Simulation {
    /// Runs the stability monitor and the domain check now.
    pub fn check_stability(&self) -> Result<(), RunError> {
        let checks = self.grain_checks();
        let grains = GrainMotion::of(&self.particles);
        let found = map_ranges(self.particles.len(), |range| {
            checks.first_problems(grains.range(range.clone()), range.start)
        });
        self.verdict(found.into_iter().fold(GrainCheck::default(), GrainCheck::then))
    }

    /// The checks of each grain now.
    pub(super) fn grain_checks(&self) -> GrainChecks {
        GrainChecks {
            monitor: self.monitor,
            domain: self.domain,
            dt: self.dt,
            stable_dt: 0.2 * self.critical_dt,
        }
    }

    /// The error, if any, given what the checks of each grain `found` and
    /// the contact overlaps of the last force pass: first an unstable
    /// grain, then too deep an overlap, then a grain outside the domain.
    pub(super) fn verdict(&self, found: GrainCheck) -> Result<(), RunError> {
        let checks = self.grain_checks();
        let tag = |i: usize| self.particles.tag().get(i).map_or(0, |t| t.0);
        if let Some(problem) = found.unstable {
            return Err(RunError::Unstable(problem.error(
                self.step,
                tag(problem.grain),
                checks.dt,
            )));
        }
        if self.stats.worst_overlap > 0.5 {
            let i = self.stats.worst_grain as usize;
            return Err(RunError::Unstable(InstabilityError {
                step: self.step,
                grain: tag(i),
                quantity: "elastic contact overlap / effective radius",
                value: self.stats.worst_overlap,
                dt: checks.dt,
                suggested_dt: checks.stable_dt.min(0.5 * checks.dt),
            }));
        }
        if let Some(i) = found.outside {
            return Err(RunError::LeftDomain {
                step: self.step,
                grain: tag(i),
                position: self.particles.position[i],
            });
        }
        Ok(())
    }
}

/// What is checked of each grain at the end of a monitored step: the
/// stability monitor, and that a grain that is not fixed is in the domain.
#[derive(Debug, Clone, Copy)]
pub(super) struct GrainChecks {
    monitor: StabilityMonitor,
    domain: Option<Domain>,
    /// The time step, s.
    dt: f64,
    /// The time step to suggest, s.
    stable_dt: f64,
}

impl GrainChecks {
    /// The first problems of `grains`, the grains from store index `first` on.
    pub(super) fn first_problems(&self, grains: GrainMotion<'_>, first: usize) -> GrainCheck {
        let unstable = self.monitor.first_problem(grains, self.dt, self.stable_dt);
        let outside = self.domain.and_then(|d| {
            let inside = |(x, motion): (&DVec3, &MotionKind)| *motion == MotionKind::Fixed || d.contains(*x);
            grains.position.iter().zip(grains.motion).position(|g| !inside(g))
        });
        GrainCheck {
            unstable: unstable.map(|p| p.offset(first)),
            outside: outside.map(|i| i + first),
        }
    }
}

/// The first problems found among grains, by store index.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct GrainCheck {
    /// The first grain the stability monitor rejects.
    unstable: Option<GrainProblem>,
    /// The first grain outside the domain.
    outside: Option<usize>,
}

impl GrainCheck {
    /// The first problems of these grains and then `later` ones.
    pub(super) fn then(self, later: GrainCheck) -> GrainCheck {
        GrainCheck {
            unstable: self.unstable.or(later.unstable),
            outside: self.outside.or(later.outside),
        }
    }
}

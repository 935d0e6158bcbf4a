//! The integrator trait and the built-in schemes.

use std::fmt::Debug;

use glam::{DQuat, DVec3};
use snow_core::tasks::map_tasks;
use snow_core::{KinematicsMut, MotionKind, Particles};

use crate::rotation::rotate;

/// A time integration scheme, split around the force computation:
/// `predict` runs before forces are computed (it may use the forces of the
/// previous step), `correct` after.
pub trait Integrator: Send + Sync + Debug {
    /// Name of the scheme.
    fn name(&self) -> &'static str;

    /// Order of accuracy of positions (2 for velocity Verlet).
    fn order(&self) -> u32;

    /// First half of a step of `dt` (s).
    fn predict(&self, particles: &mut Particles, dt: f64);

    /// Second half of a step of `dt` (s), once forces and torques are known.
    fn correct(&self, particles: &mut Particles, dt: f64);

    /// `correct` of the step of `ending` (s) that ends, then `predict` of
    /// the next step of `next` (s), with nothing read in between. The
    /// provided method calls the two; a scheme may do both in one pass over
    /// the grains, with the same result.
    fn correct_and_predict(&self, particles: &mut Particles, ending: f64, next: f64) {
        self.correct(particles, ending);
        self.predict(particles, next);
    }

    /// The scheme's [`Integrator::correct_and_predict`] range by range, if
    /// it treats each grain alone, from its own state, force and torque.
    /// A caller may then do the two half steps of a range of grains as soon
    /// as their forces are complete, as the force pass does. Provided:
    /// `None` (the scheme needs all grains at once).
    fn per_grain(&self) -> Option<&dyn PerGrainStep> {
        None
    }
}

/// The halves of a step of a scheme that treats each grain alone, for any
/// contiguous range of the store ([`Integrator::per_grain`]). Each gives
/// the grains of the range the same bits as the [`Integrator`] method of
/// the same name on the whole store.
pub trait PerGrainStep: Send + Sync {
    /// [`Integrator::predict`] of the grains in `grains` alone: the first
    /// half of a step of `dt` (s).
    fn predict_range(&self, grains: KinematicsMut<'_>, dt: f64);

    /// [`Integrator::correct`] of the grains in `grains` alone: the second
    /// half of a step of `dt` (s), once their forces are complete.
    fn correct_range(&self, grains: KinematicsMut<'_>, dt: f64);

    /// [`Integrator::correct_and_predict`] of the grains in `grains` alone:
    /// the closing kick of the step of `ending` (s), then the first half of
    /// the next step of `next` (s).
    fn correct_and_predict_range(&self, grains: KinematicsMut<'_>, ending: f64, next: f64);
}

/// One grain's state as an integrator sees it.
struct Grain<'a> {
    x: &'a mut DVec3,
    v: &'a mut DVec3,
    w: &'a mut DVec3,
    q: &'a mut DQuat,
}

/// What a scheme does to one grain, given its force, torque, inverse mass,
/// inverse moment of inertia and motion kind.
trait GrainUpdate: Fn(Grain<'_>, DVec3, DVec3, f64, f64, MotionKind) + Sync + Send {}
impl<F: Fn(Grain<'_>, DVec3, DVec3, f64, f64, MotionKind) + Sync + Send> GrainUpdate for F {}

/// Calls `f(grain, force, torque, inv_mass, inv_inertia, motion)` for every
/// grain, in the tasks of [`snow_core::tasks::map_tasks`] (in parallel when
/// the current rayon pool has more than one thread and the `parallel`
/// feature is on). Each grain is independent, so the result does not
/// depend on the thread count.
#[inline]
fn each_grain(k: KinematicsMut<'_>, f: impl GrainUpdate) {
    map_tasks(k, |_, task| each_grain_here(task, &f));
}

/// [`each_grain`] on this thread, in store order.
#[inline]
fn each_grain_here(k: KinematicsMut<'_>, f: &impl GrainUpdate) {
    let KinematicsMut {
        position: x,
        velocity: v,
        angular_velocity: w,
        orientation: q,
        force,
        torque,
        inv_mass,
        inv_inertia,
        motion,
        ..
    } = k;
    // the read-only arrays cut to the same length (the particle store keeps
    // all its arrays one length): no index checks per grain
    let n = x.len();
    let (force, torque) = (&force[..n], &torque[..n]);
    let (inv_mass, inv_inertia, motion) = (&inv_mass[..n], &inv_inertia[..n], &motion[..n]);
    let loads = force.iter().zip(torque).zip(inv_mass).zip(inv_inertia).zip(motion);
    let states = x.iter_mut().zip(v.iter_mut()).zip(w.iter_mut()).zip(q.iter_mut());
    for ((((x, v), w), q), ((((f_i, t_i), im), ii), mo)) in states.zip(loads) {
        f(Grain { x, v, w, q }, *f_i, *t_i, *im, *ii, *mo);
    }
}

/// Kicks free grains by `kick` (s) of their force and torque, then moves
/// free and prescribed grains by `drift` (s) of their velocity (and spin,
/// if `orient`); fixed grains stay.
fn kick_and_drift(particles: &mut Particles, kick: f64, drift: f64, orient: bool) {
    each_grain(particles.kinematics_mut(), kick_and_drift_grain(kick, drift, orient));
}

/// [`kick_and_drift`] as the update of one grain.
fn kick_and_drift_grain(kick: f64, drift: f64, orient: bool) -> impl GrainUpdate {
    move |g: Grain<'_>, f, t, im, ii, motion| drift_grain(g, f, t, im, ii, motion, kick, drift, orient)
}

/// [`kick_and_drift`] of one grain.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn drift_grain(
    g: Grain<'_>,
    f: DVec3,
    t: DVec3,
    im: f64,
    ii: f64,
    motion: MotionKind,
    kick: f64,
    drift: f64,
    orient: bool,
) {
    match motion {
        MotionKind::Free => {
            *g.v += f * (kick * im);
            *g.w += t * (kick * ii);
        }
        MotionKind::Prescribed => {}
        MotionKind::Fixed => return,
    }
    *g.x += *g.v * drift;
    if orient {
        *g.q = rotate(*g.q, *g.w, drift);
    }
}

/// Velocity Verlet (kick–drift–kick) for translation and rotation.
///
/// predict: v += ½Δt F/m, x += Δt v, ω += ½Δt τ/I, q ← exp(ωΔt/2) q;
/// correct: v += ½Δt F/m, ω += ½Δt τ/I. Second order, symplectic for
/// position-dependent forces. Prescribed grains move with their velocities;
/// fixed grains never move. Orientations are updated unless the scene does
/// not need them ([`VelocityVerlet::without_orientation`]): spheres in
/// contact never read them, bonds do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityVerlet {
    orientation: bool,
}

impl Default for VelocityVerlet {
    fn default() -> Self {
        Self { orientation: true }
    }
}

impl VelocityVerlet {
    /// Velocity Verlet that tracks orientations.
    pub fn new() -> Self {
        Self::default()
    }

    /// Velocity Verlet that leaves orientations alone (angular velocity is
    /// still integrated): for scenes in which no law reads orientation.
    pub fn without_orientation() -> Self {
        Self { orientation: false }
    }
}

impl Integrator for VelocityVerlet {
    fn name(&self) -> &'static str {
        "VelocityVerlet"
    }

    fn order(&self) -> u32 {
        2
    }

    fn predict(&self, particles: &mut Particles, dt: f64) {
        kick_and_drift(particles, 0.5 * dt, dt, self.orientation);
    }

    fn correct(&self, particles: &mut Particles, dt: f64) {
        each_grain(particles.kinematics_mut(), closing_kick(dt));
    }

    /// One pass: the closing kick, then the next step's kick and drift, the
    /// same operations in the same order per grain as `correct` and
    /// `predict` one after the other, so the same bits.
    fn correct_and_predict(&self, particles: &mut Particles, ending: f64, next: f64) {
        each_grain(particles.kinematics_mut(), self.closing_and_opening(ending, next));
    }

    fn per_grain(&self) -> Option<&dyn PerGrainStep> {
        Some(self)
    }
}

impl PerGrainStep for VelocityVerlet {
    fn predict_range(&self, grains: KinematicsMut<'_>, dt: f64) {
        each_grain_here(grains, &kick_and_drift_grain(0.5 * dt, dt, self.orientation));
    }

    fn correct_range(&self, grains: KinematicsMut<'_>, dt: f64) {
        each_grain_here(grains, &closing_kick(dt));
    }

    fn correct_and_predict_range(&self, grains: KinematicsMut<'_>, ending: f64, next: f64) {
        each_grain_here(grains, &self.closing_and_opening(ending, next));
    }
}

/// The closing kick of a velocity Verlet step of `dt` (s), of one grain.
fn closing_kick(dt: f64) -> impl GrainUpdate {
    let half = 0.5 * dt;
    move |g: Grain<'_>, f, t, im, ii, _| {
        // inverse mass and inertia are zero for grains that are not free
        *g.v += f * (half * im);
        *g.w += t * (half * ii);
    }
}

impl VelocityVerlet {
    /// The closing kick of a step of `ending` (s), then the opening kick
    /// and the drift of the next step of `next` (s), of one grain.
    fn closing_and_opening(&self, ending: f64, next: f64) -> impl GrainUpdate {
        let (closing, opening) = (0.5 * ending, 0.5 * next);
        let orient = self.orientation;
        move |g: Grain<'_>, f, t, im, ii, motion| {
            *g.v += f * (closing * im);
            *g.w += t * (closing * ii);
            drift_grain(g, f, t, im, ii, motion, opening, next, orient);
        }
    }
}

/// Symplectic (semi-implicit) Euler: v += Δt F/m, then x += Δt v; likewise
/// for rotation. First order, one force evaluation per step like Verlet but
/// one pass over the grains fewer; kept for speed–accuracy comparisons.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymplecticEuler {
    orientation: bool,
}

impl Default for SymplecticEuler {
    fn default() -> Self {
        Self { orientation: true }
    }
}

impl SymplecticEuler {
    /// Symplectic Euler that tracks orientations.
    pub fn new() -> Self {
        Self::default()
    }

    /// Symplectic Euler that leaves orientations alone.
    pub fn without_orientation() -> Self {
        Self { orientation: false }
    }
}

impl Integrator for SymplecticEuler {
    fn name(&self) -> &'static str {
        "SymplecticEuler"
    }

    fn order(&self) -> u32 {
        1
    }

    fn predict(&self, particles: &mut Particles, dt: f64) {
        kick_and_drift(particles, dt, dt, self.orientation);
    }

    fn correct(&self, _particles: &mut Particles, _dt: f64) {}

    fn per_grain(&self) -> Option<&dyn PerGrainStep> {
        Some(self)
    }
}

impl PerGrainStep for SymplecticEuler {
    fn predict_range(&self, grains: KinematicsMut<'_>, dt: f64) {
        each_grain_here(grains, &kick_and_drift_grain(dt, dt, self.orientation));
    }

    fn correct_range(&self, _grains: KinematicsMut<'_>, _dt: f64) {}

    fn correct_and_predict_range(&self, grains: KinematicsMut<'_>, _ending: f64, next: f64) {
        // `correct` does nothing, so this is `predict` of the range
        each_grain_here(grains, &kick_and_drift_grain(next, next, self.orientation));
    }
}

//! The integrator trait and the built-in schemes.

use std::fmt::Debug;

use glam::DVec3;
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
}

/// Runs `f` for every grain index, in parallel for large stores when the
/// `parallel` feature is on. Each index is independent, so the result does
/// not depend on the thread count.
fn for_each_grain(k: KinematicsMut<'_>, f: impl Fn(usize, &mut GrainMut<'_>) + Sync + Send) {
    let KinematicsMut { position, velocity, angular_velocity, orientation, force, torque, inv_mass, inv_inertia, motion, .. } = k;
    let body = |i: usize, x: &mut DVec3, v: &mut DVec3, w: &mut DVec3, q: &mut glam::DQuat| {
        let mut g = GrainMut {
            x,
            v,
            w,
            q,
            f: force[i],
            t: torque[i],
            inv_mass: inv_mass[i],
            inv_inertia: inv_inertia[i],
            motion: motion[i],
        };
        f(i, &mut g);
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        if position.len() >= 4096 {
            position
                .par_iter_mut()
                .zip(velocity.par_iter_mut())
                .zip(angular_velocity.par_iter_mut())
                .zip(orientation.par_iter_mut())
                .enumerate()
                .for_each(|(i, (((x, v), w), q))| body(i, x, v, w, q));
            return;
        }
    }
    for (i, (((x, v), w), q)) in position
        .iter_mut()
        .zip(velocity.iter_mut())
        .zip(angular_velocity.iter_mut())
        .zip(orientation.iter_mut())
        .enumerate()
    {
        body(i, x, v, w, q);
    }
}

struct GrainMut<'a> {
    x: &'a mut DVec3,
    v: &'a mut DVec3,
    w: &'a mut DVec3,
    q: &'a mut glam::DQuat,
    f: DVec3,
    t: DVec3,
    inv_mass: f64,
    inv_inertia: f64,
    motion: MotionKind,
}

/// Velocity Verlet (kick–drift–kick) for translation and rotation.
///
/// predict: v += ½Δt F/m, x += Δt v, ω += ½Δt τ/I, q ← exp(ωΔt/2) q;
/// correct: v += ½Δt F/m, ω += ½Δt τ/I. Second order, symplectic for
/// position-dependent forces. Grains that are prescribed move with their
/// velocities; fixed grains never move.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VelocityVerlet;

impl Integrator for VelocityVerlet {
    fn name(&self) -> &'static str {
        "VelocityVerlet"
    }

    fn order(&self) -> u32 {
        2
    }

    fn predict(&self, particles: &mut Particles, dt: f64) {
        let half = 0.5 * dt;
        for_each_grain(particles.kinematics_mut(), |_, g| match g.motion {
            MotionKind::Free => {
                *g.v += g.f * (half * g.inv_mass);
                *g.x += *g.v * dt;
                *g.w += g.t * (half * g.inv_inertia);
                *g.q = rotate(*g.q, *g.w, dt);
            }
            MotionKind::Prescribed => {
                *g.x += *g.v * dt;
                *g.q = rotate(*g.q, *g.w, dt);
            }
            MotionKind::Fixed => {}
        });
    }

    fn correct(&self, particles: &mut Particles, dt: f64) {
        let half = 0.5 * dt;
        for_each_grain(particles.kinematics_mut(), |_, g| {
            if g.motion == MotionKind::Free {
                *g.v += g.f * (half * g.inv_mass);
                *g.w += g.t * (half * g.inv_inertia);
            }
        });
    }
}

/// Symplectic (semi-implicit) Euler: v += Δt F/m, then x += Δt v; likewise
/// for rotation. First order, one force evaluation per step like Verlet but
/// one pass over the grains fewer; kept for speed–accuracy comparisons.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SymplecticEuler;

impl Integrator for SymplecticEuler {
    fn name(&self) -> &'static str {
        "SymplecticEuler"
    }

    fn order(&self) -> u32 {
        1
    }

    fn predict(&self, particles: &mut Particles, dt: f64) {
        for_each_grain(particles.kinematics_mut(), |_, g| match g.motion {
            MotionKind::Free => {
                *g.v += g.f * (dt * g.inv_mass);
                *g.x += *g.v * dt;
                *g.w += g.t * (dt * g.inv_inertia);
                *g.q = rotate(*g.q, *g.w, dt);
            }
            MotionKind::Prescribed => {
                *g.x += *g.v * dt;
                *g.q = rotate(*g.q, *g.w, dt);
            }
            MotionKind::Fixed => {}
        });
    }

    fn correct(&self, _particles: &mut Particles, _dt: f64) {}
}

//! Where the explicit schemes fail, found by bisection and compared with
//! theory, and what happens just past it.
//!
//! Both velocity Verlet and symplectic Euler advance a linear oscillator
//! x'' = −ω² x with the amplification matrix of trace 2 − ω²Δt² and
//! determinant 1, so both are stable exactly for ω Δt < 2 (Hairer, Lubich &
//! Wanner, Geometric Numerical Integration, ch. I.1); the same bound holds
//! for a torsional spring with ω = √(κ/I). Just past the limit the
//! stability monitor must stop the run with a typed error while every
//! value is still finite.

use glam::{DQuat, DVec3};
use snow_core::{Material, MaterialTable, MotionKind, ParticleSpec, Particles};
use snow_integrate::{InstabilityError, Integrator, StabilityMonitor, SymplecticEuler, VelocityVerlet};

const R: f64 = 0.5e-3;
/// Spring stiffness, N/m, and torsional stiffness, N m/rad.
const K: f64 = 1.0e4;
const KAPPA: f64 = 1.0e-3;

/// Which degree of freedom the spring acts on.
#[derive(Clone, Copy, Debug)]
enum Spring {
    /// F = −K x along x.
    Linear,
    /// T = −κ θ about z.
    Torsional,
}

fn grain() -> Particles {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    p.add(
        ParticleSpec::new(DVec3::ZERO, R).with_motion(MotionKind::Free),
        &materials,
    )
    .expect("valid");
    p
}

/// Angle of the grain about z, rad.
fn angle(q: DQuat) -> f64 {
    2.0 * q.z.atan2(q.w)
}

impl Spring {
    /// Natural frequency of the spring on the grain `p`, rad/s.
    fn omega(self, p: &Particles) -> f64 {
        match self {
            Spring::Linear => (K / p.mass()[0]).sqrt(),
            Spring::Torsional => (KAPPA / p.inertia()[0]).sqrt(),
        }
    }

    /// Sets the grain's load from its state.
    fn load(self, p: &mut Particles) {
        match self {
            Spring::Linear => p.force[0] = DVec3::new(-K * p.position[0].x, 0.0, 0.0),
            Spring::Torsional => p.torque[0] = DVec3::new(0.0, 0.0, -KAPPA * angle(p.orientation[0])),
        }
    }

    /// A grain displaced by a hundredth of its radius (or 1e-3 rad).
    fn start(self) -> Particles {
        let mut p = grain();
        match self {
            Spring::Linear => p.position[0].x = 0.01 * R,
            Spring::Torsional => p.orientation[0] = DQuat::from_rotation_z(1e-3),
        }
        self.load(&mut p);
        p
    }

    /// Amplitude of the oscillation now, relative to the start.
    fn amplitude(self, p: &Particles) -> f64 {
        match self {
            Spring::Linear => p.position[0].x.abs() / (0.01 * R),
            Spring::Torsional => angle(p.orientation[0]).abs() / 1e-3,
        }
    }
}

/// One step of `scheme` of `dt` (s) on `p` under `spring`.
fn step(scheme: &dyn Integrator, spring: Spring, p: &mut Particles, dt: f64) {
    scheme.predict(p, dt);
    spring.load(p);
    scheme.correct(p, dt);
}

/// Whether 2,000 steps of ω Δt = `w_dt` let the amplitude grow tenfold.
fn grows(scheme: &dyn Integrator, spring: Spring, w_dt: f64) -> bool {
    let mut p = spring.start();
    let dt = w_dt / spring.omega(&p);
    for _ in 0..2000 {
        step(scheme, spring, &mut p, dt);
        if spring.amplitude(&p) > 10.0 || !p.position[0].is_finite() {
            return true;
        }
    }
    false
}

/// The stability limit ω Δt of `scheme` on `spring`, by bisection to 1e-4.
fn limit(scheme: &dyn Integrator, spring: Spring) -> f64 {
    let (mut lo, mut hi) = (1.0, 3.0);
    assert!(!grows(scheme, spring, lo) && grows(scheme, spring, hi));
    while hi - lo > 1e-4 {
        let mid = 0.5 * (lo + hi);
        if grows(scheme, spring, mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

fn schemes() -> [(&'static str, Box<dyn Integrator>); 2] {
    [
        ("velocity Verlet", Box::new(VelocityVerlet::new())),
        ("symplectic Euler", Box::new(SymplecticEuler::new())),
    ]
}

/// The measured limit is ω Δt = 2 within 1 % (the issue asks 5 %; a
/// velocity Verlet whose kicks add up to 1.1 Δt fails at 1.907), for both schemes, on the
/// linear and on the torsional spring. (A tenfold growth in 2,000 steps
/// is reached from ω Δt ≈ 1.99 on: the amplitude of the discrete orbit is
/// 1/√(1 − (ω Δt/2)²) of the start, tenfold at ω Δt = 1.990.)
#[test]
fn the_translational_and_rotational_limits_are_two_over_omega() {
    for (name, scheme) in schemes() {
        for spring in [Spring::Linear, Spring::Torsional] {
            let found = limit(scheme.as_ref(), spring);
            eprintln!("{name}, {spring:?}: limit ω Δt = {found:.4} (theory 2)");
            assert!((found - 2.0).abs() < 0.01 * 2.0, "{name} {spring:?}: {found}");
        }
    }
}

/// 5 % past the limit, the amplitude grows by a factor |λ| ≈ 1.6 a step;
/// the stability monitor (displacement or rotation per step above a tenth
/// of the radius or a tenth of a radian) stops the run with a typed error
/// while position, velocity and orientation are all finite. 5 % below
/// the limit it lets 10,000 steps run.
#[test]
fn just_past_the_limit_the_monitor_stops_the_run_before_a_value_is_non_finite() {
    let monitor = StabilityMonitor::default();
    for (name, scheme) in schemes() {
        for spring in [Spring::Linear, Spring::Torsional] {
            let mut p = spring.start();
            let dt = 1.05 * 2.0 / spring.omega(&p);
            let mut stopped: Option<InstabilityError> = None;
            for n in 0..10_000u64 {
                step(scheme.as_ref(), spring, &mut p, dt);
                let finite = p.position[0].is_finite()
                    && p.velocity[0].is_finite()
                    && p.angular_velocity[0].is_finite()
                    && p.orientation[0].is_finite();
                assert!(
                    finite,
                    "{name} {spring:?}: non-finite state at step {n} before the monitor stopped"
                );
                if let Err(e) = monitor.check(&p, n, dt, 0.2 * dt) {
                    stopped = Some(e);
                    break;
                }
            }
            let e = stopped.unwrap_or_else(|| panic!("{name} {spring:?}: the monitor never stopped the run"));
            eprintln!(
                "{name}, {spring:?}: stopped at step {} on {} = {:.3}",
                e.step, e.quantity, e.value
            );
            let want = match spring {
                Spring::Linear => "displacement per step / radius",
                Spring::Torsional => "rotation per step",
            };
            assert!(e.quantity.starts_with(want), "{name} {spring:?}: {e}");
            assert!(e.step < 200, "{name} {spring:?}: stopped only at step {}", e.step);

            let mut p = spring.start();
            let dt = 0.95 * 2.0 / spring.omega(&p);
            for n in 0..10_000u64 {
                step(scheme.as_ref(), spring, &mut p, dt);
                if let Err(e) = monitor.check(&p, n, dt, 0.2 * dt) {
                    panic!("{name} {spring:?}: stopped below the limit: {e}");
                }
            }
        }
    }
}

//! The time-step study on a binary collision.
//!
//! Two ice grains of radius 0.5 mm meet head-on at 0.1 m/s each under the
//! default Walton–Braun contact (K₁ = 2e5 N/m, e = 0.5, frictionless).
//! Closed forms (Walton & Braun 1986; docs/contact-laws.md): restitution
//! e = √(K₁/K₂) and force-contact duration t_c = (π/2) √(m*/K₁) (1 + e).
//! Each is a curve per integrator. The duration runs from the first to
//! the last step with a contact force, each end moved to where the force
//! extrapolated linearly from its two nearest steps is zero (the force is
//! linear in the overlap on either branch), so that its error is the
//! integrator's, not that of counting whole steps.

use std::f64::consts::PI;

use glam::DVec3;
use snow_contact::{ContactModel, Frictionless};
use snow_core::{Material, MaterialTable, ParticleSpec, Particles};
use snow_integrate::Integrator;
use snow_sim::{Simulation, SimulationBuilder, TimeStep};

use super::{integrator_sweep, relative_error, StudyError, StudySize, StudyTable};
use crate::laws::SnowLaws;

const NAME: &str = "collision-step";
const RADIUS_M: f64 = 0.5e-3;
const APPROACH_M_S: f64 = 0.1;

/// What one collision gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collision {
    /// Coefficient of restitution, relative speed after over before.
    pub restitution: f64,
    /// Force-contact duration, s.
    pub duration_s: f64,
}

/// The study: time step from the critical step down to a hundredth of it,
/// every 0.01 from 0.15 on (the error jumps between neighbouring steps as
/// the contact's ends move between steps; the advisor takes its envelope).
pub fn binary_collision(size: StudySize) -> Result<StudyTable, StudyError> {
    let scan: Vec<f64> = match size {
        StudySize::Full => (15..=100)
            .rev()
            .map(|k| k as f64 / 100.0)
            .chain([0.1, 0.05, 0.02, 0.01])
            .collect(),
        StudySize::Reduced => vec![0.2, 0.05],
    };
    let fractions = &scan[..];
    let laws = SnowLaws::default();
    let (k1, e) = (laws.contact_stiffness, laws.contact_restitution);
    let m_eff = 0.5 * Material::ICE.density * 4.0 / 3.0 * PI * RADIUS_M.powi(3);
    let duration = 0.5 * PI * (m_eff / k1).sqrt() * (1.0 + e);
    let points = integrator_sweep(size, fractions, ["restitution", "duration"], |integrator, f| {
        let c = collide(integrator, f, &laws)?;
        Ok([relative_error(c.restitution, e), relative_error(c.duration_s, duration)])
    })?;
    Ok(StudyTable {
        name: NAME,
        setting: "time step / critical step",
        setting_column: "dt_over_critical",
        error: "restitution and contact duration",
        points,
    })
}

/// The study's collision (two ice grains of radius 0.5 mm head-on at
/// 0.1 m/s each, frictionless) with `integrator` at `fraction` of the
/// critical step, under the normal law of `laws`; NaN if it diverged.
pub fn collide(integrator: Box<dyn Integrator>, fraction: f64, laws: &SnowLaws) -> Result<Collision, StudyError> {
    Ok(run_collision(&mut collision_scene(integrator, fraction, laws, false)?))
}

/// The study's collision before it starts (see [`collide`]), with the
/// tangential law of `laws` if `friction`, else frictionless.
pub fn collision_scene(
    integrator: Box<dyn Integrator>,
    fraction: f64,
    laws: &SnowLaws,
    friction: bool,
) -> Result<Simulation, StudyError> {
    let scene = |reason: String| StudyError::Scene { study: NAME, reason };
    let materials = MaterialTable::single(Material::ICE).map_err(|e| scene(e.to_string()))?;
    let mut p = Particles::new();
    let start = RADIUS_M * 1.001;
    for (x, v) in [(-start, APPROACH_M_S), (start, -APPROACH_M_S)] {
        let spec = ParticleSpec::new(DVec3::new(x, 0.0, 0.0), RADIUS_M).with_velocity(DVec3::new(v, 0.0, 0.0));
        p.add(spec, &materials).map_err(|e| scene(e.to_string()))?;
    }
    let law = laws.normal().map_err(|e| scene(e.to_string()))?;
    let model = if friction {
        let tangential = laws.tangential().map_err(|e| scene(e.to_string()))?;
        ContactModel::new(Box::new(law), Box::new(tangential))
    } else {
        ContactModel::new(Box::new(law), Box::new(Frictionless))
    };
    SimulationBuilder::new(p, materials, model)
        .integrator(integrator)
        .time_step(TimeStep::Auto { safety: fraction })
        .build()
        .map_err(|e| scene(e.to_string()))
}

/// Runs a collision of [`collision_scene`] until the contact force ends:
/// its restitution and force-contact duration, NaN if it diverged.
pub fn run_collision(sim: &mut Simulation) -> Collision {
    let dt = sim.dt();
    // the step and force of the first two and of the last two steps with force
    let mut first: Vec<(f64, f64)> = Vec::with_capacity(2);
    let mut last = [(0.0, 0.0); 2];
    for k in 0..1_000_000u64 {
        if sim.step().is_err() {
            return Collision {
                restitution: f64::NAN,
                duration_s: f64::NAN,
            };
        }
        let force = sim.particles().force[0].length();
        if force > 0.0 {
            let at = ((k + 1) as f64 * dt, force);
            if first.len() < 2 {
                first.push(at);
            }
            last = [last[1], at];
        } else if !first.is_empty() {
            break;
        }
    }
    let v = &sim.particles().velocity;
    let zero_of = |[(t0, f0), (t1, f1)]: [(f64, f64); 2], at: (f64, f64)| {
        if f1 != f0 {
            at.0 - at.1 * (t1 - t0) / (f1 - f0)
        } else {
            at.0
        }
    };
    let duration_s = match first[..] {
        [a, b] => zero_of(last, last[1]) - zero_of([a, b], a),
        _ => f64::NAN,
    };
    Collision {
        restitution: (v[1].x - v[0].x) / (2.0 * APPROACH_M_S),
        duration_s,
    }
}

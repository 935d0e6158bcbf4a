//! The rotation study on a spinning bonded pair.
//!
//! Two ice grains of radius 0.5 mm joined by an ice beam bond (neck radius
//! 0.3 r) spin as one rigid body at Ω = 1000 rad/s about an axis across
//! the bond: each grain moves at Ω × r and spins at Ω. Nothing dissipates,
//! so the energy stays (the bond's stretch under the centripetal load,
//! about 1e-6 of the radius, moves energy between kinetic and stored but
//! not out). The errors over one revolution: the largest relative drift
//! of the mechanical energy (exact: none), and the angle between a
//! grain's orientation at the end and that of a velocity Verlet run at a
//! tenth of the smallest step, relative to 2π. (Against the rigid
//! rotation by Ω t the orientation differs by 5e-7 of a turn at any step:
//! the stretched pair orbits a little slower than its grains spin, which
//! is the physics, not the method.)

use std::f64::consts::PI;

use glam::{DQuat, DVec3};
use snow_bond::{BeamBond, BondModel};
use snow_contact::{ContactModel, Frictionless};
use snow_core::{Material, MaterialTable, ParticleSpec, Particles};
use snow_integrate::{Integrator, VelocityVerlet};
use snow_sim::{Simulation, SimulationBuilder, TimeStep};

use super::{integrator_sweep, relative_error, StudyError, StudySize, StudyTable};
use crate::laws::SnowLaws;

const NAME: &str = "rotation";
const RADIUS_M: f64 = 0.5e-3;
const SPIN_RAD_S: f64 = 1000.0;

/// The study: time step from the critical step down to a fiftieth of it.
pub fn rotation(size: StudySize) -> Result<StudyTable, StudyError> {
    let fractions: &[f64] = match size {
        StudySize::Full => &[1.0, 0.5, 0.2, 0.1, 0.05, 0.02],
        StudySize::Reduced => &[0.5, 0.1],
    };
    let critical = pair(Box::new(VelocityVerlet::new()), TimeStep::Auto { safety: 1.0 })?.critical_dt();
    let finest = fractions[fractions.len() - 1] / 10.0;
    let (_, reference) = spin(Box::new(VelocityVerlet::new()), finest * critical)?;
    let reference = reference.ok_or_else(|| StudyError::Scene {
        study: NAME,
        reason: format!("the reference run at {finest} of the critical step stopped"),
    })?;
    let points = integrator_sweep(size, fractions, ["energy", "orientation"], |integrator, f| {
        let (energy, q) = spin(integrator, f * critical)?;
        Ok([energy, q.map(|q| rotation_angle(q, reference) / (2.0 * PI))])
    })?;
    Ok(StudyTable {
        name: NAME,
        setting: "time step / critical step",
        setting_column: "dt_over_critical",
        error: "energy drift and orientation over one revolution",
        points,
    })
}

/// One revolution with `integrator` at a step of (just under) `dt` (s),
/// the revolution being a whole number of steps: the energy drift and the
/// first grain's orientation at the end, or `None` for a run that stopped
/// or went non-finite.
fn spin(integrator: Box<dyn Integrator>, dt: f64) -> Result<(Option<f64>, Option<DQuat>), StudyError> {
    let period = 2.0 * PI / SPIN_RAD_S;
    let steps = (period / dt).ceil() as u64;
    let mut sim = pair(integrator, TimeStep::Fixed(period / steps as f64))?;
    let e0 = sim.energies().mechanical();
    let mut drift: f64 = 0.0;
    for _ in 0..steps {
        if sim.step().is_err() {
            return Ok((None, None));
        }
        drift = drift.max(relative_error(sim.energies().mechanical(), e0).unwrap_or(f64::INFINITY));
    }
    let q = sim.particles().orientation[0];
    Ok((drift.is_finite().then_some(drift), q.is_finite().then_some(q)))
}

/// The spinning pair, bonded, advanced by `integrator` with `step`.
fn pair(integrator: Box<dyn Integrator>, step: TimeStep) -> Result<Simulation, StudyError> {
    let scene = |reason: String| StudyError::Scene { study: NAME, reason };
    let materials = MaterialTable::single(Material::ICE).map_err(|e| scene(e.to_string()))?;
    let mut p = Particles::new();
    let axis = DVec3::Z;
    for x in [-RADIUS_M, RADIUS_M] {
        let at = DVec3::new(x, 0.0, 0.0);
        let spec = ParticleSpec::new(at, RADIUS_M)
            .with_velocity(SPIN_RAD_S * axis.cross(at))
            .with_angular_velocity(SPIN_RAD_S * axis);
        p.add(spec, &materials).map_err(|e| scene(e.to_string()))?;
    }
    let contact = SnowLaws::default().normal().map_err(|e| scene(e.to_string()))?;
    SimulationBuilder::new(
        p,
        materials,
        ContactModel::new(Box::new(contact), Box::new(Frictionless)),
    )
    .bonds(BondModel::new(Box::new(BeamBond::ice())))
    .bond_touching(1.01, 0.3)
    .integrator(integrator)
    .time_step(step)
    .build()
    .map_err(|e| scene(e.to_string()))
}

/// The angle of the rotation from `a` to `b`, rad: 2 asin |vector part of
/// a⁻¹ b|, accurate for small angles (unlike the arc cosine of a dot
/// product, which resolves no better than about 1e-8 rad).
fn rotation_angle(a: DQuat, b: DQuat) -> f64 {
    let d = a.inverse() * b;
    2.0 * DVec3::new(d.x, d.y, d.z).length().min(1.0).asin()
}

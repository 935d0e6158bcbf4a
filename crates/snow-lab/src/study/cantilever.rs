//! The time-step study on a bonded cantilever.
//!
//! Eleven ice grains of radius 0.5 mm in a row, touching, ten beam bonds
//! of neck radius 0.25 mm (r_b/r_g = 0.5), grain 0 clamped, a transverse
//! force P = 1 mN on the tip grain, relaxed by local damping 0.7 over a
//! fixed simulated time (12,000 critical steps). Closed form of the tip
//! deflection, a Timoshenko cantilever of length ℓ = 10 · 2r (Gere &
//! Timoshenko; docs/bonds.md): δ = Pℓ³/(3EI) + Pℓ/(κGA). The error of a
//! run is that of its tip deflection; one curve per integrator. A grain of
//! the chain hangs on two bonds and turns with them, so its stability
//! limit lies below the critical step √(m/k) of one spring.

use std::f64::consts::PI;

use glam::DVec3;
use snow_bond::{BeamBond, BondModel};
use snow_contact::{ContactModel, Frictionless};
use snow_core::{Material, MaterialTable, MotionKind, ParticleSpec, ParticleTag, Particles};
use snow_integrate::{Integrator, LocalDamping};
use snow_sim::{SimulationBuilder, TimeStep};

use super::{integrator_sweep, relative_error, StudyError, StudySize, StudyTable};
use crate::laws::SnowLaws;

const NAME: &str = "cantilever-step";
const RADIUS_M: f64 = 0.5e-3;
const NECK_M: f64 = 0.5 * RADIUS_M;
const GRAINS: u32 = 11;
const TIP_FORCE_N: f64 = 1e-3;
/// Simulated time of a run, in critical steps.
const DURATION_CRITICAL_STEPS: f64 = 12_000.0;

/// The study: time step from the critical step down to a twentieth of it.
pub fn cantilever(size: StudySize) -> Result<StudyTable, StudyError> {
    let fractions: &[f64] = match size {
        StudySize::Full => &[1.0, 0.9, 0.7, 0.5, 0.35, 0.2, 0.1, 0.05],
        StudySize::Reduced => &[0.5, 0.2],
    };
    let law = BeamBond::ice();
    let (e, g, kappa) = (law.youngs_modulus(), law.shear_modulus(), law.shear_coefficient());
    let (area, second_moment) = (PI * NECK_M * NECK_M, PI * NECK_M.powi(4) / 4.0);
    let ell = 2.0 * RADIUS_M * f64::from(GRAINS - 1);
    let exact = TIP_FORCE_N * ell.powi(3) / (3.0 * e * second_moment) + TIP_FORCE_N * ell / (kappa * g * area);
    let points = integrator_sweep(size, fractions, ["tip deflection", "tip rotation"], |integrator, f| {
        let (deflection, slope) = bend(integrator, f)?;
        // the tip's slope: Pℓ²/(2EI) (shear does not turn the section)
        let exact_slope = TIP_FORCE_N * ell * ell / (2.0 * e * second_moment);
        Ok([relative_error(deflection, exact), relative_error(slope, exact_slope)])
    })?;
    Ok(StudyTable {
        name: NAME,
        setting: "time step / critical step",
        setting_column: "dt_over_critical",
        error: "tip deflection and rotation of a bonded cantilever",
        points,
    })
}

/// The cantilever bent with `integrator` at `fraction` of the critical
/// step: its tip deflection (m) and rotation (rad), NaN if it diverged.
fn bend(integrator: Box<dyn Integrator>, fraction: f64) -> Result<(f64, f64), StudyError> {
    let scene = |reason: String| StudyError::Scene { study: NAME, reason };
    let materials = MaterialTable::single(Material::ICE).map_err(|e| scene(e.to_string()))?;
    let mut p = Particles::new();
    for k in 0..GRAINS {
        let motion = if k == 0 { MotionKind::Fixed } else { MotionKind::Free };
        let spec = ParticleSpec::new(DVec3::new(2.0 * RADIUS_M * f64::from(k), 0.0, 0.0), RADIUS_M).with_motion(motion);
        p.add(spec, &materials).map_err(|e| scene(e.to_string()))?;
    }
    let pairs: Vec<_> = (0..GRAINS - 1)
        .map(|k| (ParticleTag(k), ParticleTag(k + 1), NECK_M))
        .collect();
    let contact = SnowLaws::default().normal().map_err(|e| scene(e.to_string()))?;
    let damping = LocalDamping::new(0.7).map_err(|e| scene(e.to_string()))?;
    let mut sim = SimulationBuilder::new(
        p,
        materials,
        ContactModel::new(Box::new(contact), Box::new(Frictionless)),
    )
    .bonds(BondModel::new(Box::new(BeamBond::ice())))
    .bond_pairs(pairs)
    .integrator(integrator)
    .local_damping(damping)
    .time_step(TimeStep::Auto { safety: fraction })
    .build()
    .map_err(|e| scene(e.to_string()))?;
    let tip = ParticleTag(GRAINS - 1);
    sim.set_load(tip, DVec3::new(0.0, TIP_FORCE_N, 0.0), DVec3::ZERO)
        .map_err(|e| scene(e.to_string()))?;
    let steps = (DURATION_CRITICAL_STEPS / fraction).ceil() as u64;
    if sim.run(steps).is_err() {
        return Ok((f64::NAN, f64::NAN));
    }
    let i = sim
        .particles()
        .index_of(tip)
        .ok_or_else(|| scene("the tip grain is gone".into()))?;
    let q = sim.particles().orientation[i];
    let slope = 2.0 * q.z.atan2(q.w);
    Ok((sim.particles().position[i].y, slope))
}

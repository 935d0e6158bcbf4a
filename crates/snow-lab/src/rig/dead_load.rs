//! Settlement under a dead load: the compression rig's sample with a
//! constant axial stress on its top platen, held for a physical time, so
//! that the creep laws meet the settlement of snow at rest.
//!
//! Snow under its overburden settles at ε̇ = σ/η, η its compactive
//! viscosity (about 2e10–1.5e11 Pa s at 400 kg/m³ and −2 °C: Kojima 1967
//! and Anderson 1976 as coded in SNOWPACK and SNTHRM, Vionnet et al. 2012
//! for Crocus). This rig measures the model's η: the top platen (with the
//! grains frozen to it) is a body of mass M pushed by the load and held up
//! by the sample, M dv/dt = σ A − F, integrated every step with the rig's
//! local damping; the load rises from zero along a half cosine over
//! [`DeadLoadSpec::ramp_steps`] steps so that no stress wave is sent
//! through the sample. The settlement rate and η are taken over the last
//! half of the hold.
//!
//! The sample is unconfined, while a snowpack settles confined by its
//! neighbours; the two viscosities differ by (1 − ν)/((1 + ν)(1 − 2ν)), ν
//! the viscous Poisson ratio, which the rig reports from the radial strain
//! (1.0 at ν = 0, 1.1 at ν = 0.2).

use std::time::Instant;

use serde::{Deserialize, Serialize};
use snow_core::error::{check_closed, check_positive};
use snow_core::ParamError;

use super::compression::{
    build_with, inertial_number_at, CompressionError, CompressionSpec, ObserverError, OnInertia, Rig, TimeScale,
};
use crate::laws::LawBundle;

/// The lowest compactive viscosity of the cited settlement laws at
/// 400 kg/m³ and −2 °C (Anderson 1976 in SNTHRM, 1.9e10 Pa s), rounded
/// down, Pa s: the automatic time scale assumes the sample settles no
/// faster than σ over this.
pub const VISCOSITY_FLOOR: f64 = 1e10;

/// A settlement test under a dead load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeadLoadSpec {
    /// The sample, its laws, the temperature, the platens, the time step
    /// and the threads, as for a compression. Its time scale is the
    /// hold's (`Auto` and `Adaptive` take the largest S that keeps the
    /// inertial number at half its limit at the rate σ/[`VISCOSITY_FLOOR`]);
    /// its strain rate, final strain and records are not used.
    pub test: CompressionSpec,
    /// Axial stress of the load, Pa (compression positive).
    pub stress_pa: f64,
    /// Physical duration of the test, load ramp included, s.
    pub duration_s: f64,
    /// Steps over which the load rises from zero.
    pub ramp_steps: u64,
    /// Rows of the settlement series.
    pub records: usize,
}

impl Default for DeadLoadSpec {
    fn default() -> Self {
        Self {
            test: CompressionSpec::default(),
            stress_pa: 1e3,
            duration_s: 86_400.0,
            ramp_steps: 4_000,
            records: 200,
        }
    }
}

/// One row of the settlement series.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct DeadLoadRecord {
    /// Physical time since the load began, s.
    pub physical_time_s: f64,
    /// Axial strain (settlement over the initial height; compression
    /// positive).
    pub strain: f64,
    /// Radial strain: the grains' radius of gyration about the axis over
    /// its initial value, less one (expansion positive).
    pub radial_strain: f64,
    /// Axial stress on the top platen, Pa.
    pub stress_pa: f64,
    /// Load applied, Pa.
    pub load_pa: f64,
    /// Intact bonds.
    pub bonds: usize,
    /// Bonds broken so far.
    pub broken_bonds: usize,
    /// Bonds formed so far.
    pub formed_bonds: usize,
    /// Inertial number S ε̇ d √(ρ_p/σ) at the record's settlement rate.
    pub inertial_number: f64,
}

/// The series' column names, in order.
pub const DEAD_LOAD_COLUMNS: [&str; 9] = [
    "physical_time_s",
    "strain",
    "radial_strain",
    "stress_pa",
    "load_pa",
    "bonds",
    "broken_bonds",
    "formed_bonds",
    "inertial_number",
];

impl DeadLoadRecord {
    /// The row's values, in the order of [`DEAD_LOAD_COLUMNS`].
    pub fn values(&self) -> [f64; 9] {
        [
            self.physical_time_s,
            self.strain,
            self.radial_strain,
            self.stress_pa,
            self.load_pa,
            self.bonds as f64,
            self.broken_bonds as f64,
            self.formed_bonds as f64,
            self.inertial_number,
        ]
    }
}

/// What a settlement test found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DeadLoadSummary {
    /// Load, Pa.
    pub stress_pa: f64,
    /// Temperature, °C.
    pub temperature_celsius: f64,
    /// Physical duration, s.
    pub duration_s: f64,
    /// Axial strain at the end.
    pub final_strain: f64,
    /// Settlement rate over the last half of the test (least squares),
    /// 1/s of physical time.
    pub settlement_rate: f64,
    /// Compactive viscosity σ / ε̇ of the unconfined sample, Pa s.
    pub viscosity_pa_s: f64,
    /// Viscous Poisson ratio: radial over axial strain rate over the last
    /// half.
    pub viscous_poisson_ratio: f64,
    /// Time-scaling factor S.
    pub time_scale: f64,
    /// Largest inertial number of a record after the ramp.
    pub max_inertial_number: f64,
    /// Bonds at the start and at the end, broken and formed.
    pub bonds: [usize; 4],
    /// Grains.
    pub grains: usize,
    /// Steps and time step, s.
    pub steps: u64,
    /// Time step, s of simulated time.
    pub dt: f64,
    /// Wall-clock time, s.
    pub wall_time_s: f64,
}

/// The result of a settlement test.
#[derive(Debug, Clone)]
pub struct DeadLoadResult {
    /// The settlement series.
    pub records: Vec<DeadLoadRecord>,
    /// What it found.
    pub summary: DeadLoadSummary,
}

impl DeadLoadSpec {
    /// Checks the settings that are the dead load's (the rest are checked
    /// as a compression's when the rig is built): load, duration, records
    /// and ramp steps.
    pub fn check(&self) -> Result<(), ParamError> {
        check_positive("dead load", self.stress_pa, "Pa")?;
        check_positive("dead-load duration", self.duration_s, "s")?;
        check_closed("dead-load records", self.records as f64, 2.0, 1e7, "1", "[2, 1e7]")?;
        let ramp = self.ramp_steps as f64;
        check_closed("dead-load ramp steps", ramp, 1.0, 1e12, "steps", "[1, 1e12]")?;
        Ok(())
    }
}

/// The time scale of `spec`: the fixed one, or the largest S (≥ 1) with
/// the inertial number at half its limit at the settlement rate
/// σ/[`VISCOSITY_FLOOR`].
pub fn dead_load_time_scale(spec: &DeadLoadSpec) -> f64 {
    match spec.test.time_scale {
        TimeScale::Fixed(s) => s,
        TimeScale::Auto | TimeScale::Adaptive => {
            let rate = spec.stress_pa / VISCOSITY_FLOOR;
            (0.5 * spec.test.inertial_limit / inertial_number(spec, 1.0, rate)).max(1.0)
        }
    }
}

/// I = S ε̇ d √(ρ_p/σ) at time scale `scale` and physical rate `rate`,
/// under the load σ.
fn inertial_number(spec: &DeadLoadSpec, scale: f64, rate: f64) -> f64 {
    inertial_number_at(&spec.test, scale, rate.abs(), spec.stress_pa)
}

/// Runs the settlement test `spec` with the laws `laws`, calling `observe`
/// after every record.
pub fn run_dead_load(
    spec: &DeadLoadSpec,
    laws: &LawBundle,
    observe: &mut dyn FnMut(&Rig, &DeadLoadRecord) -> Result<(), ObserverError>,
) -> Result<DeadLoadResult, CompressionError> {
    spec.check()?;
    let scale = dead_load_time_scale(spec);
    let rig = build_with(&spec.test, laws, scale)?;
    let started = Instant::now();
    let mut hold = Hold::new(spec, rig, scale);
    let mut records = Vec::with_capacity(spec.records);
    for k in 1..=spec.records {
        hold.advance(spec.duration_s * k as f64 / spec.records as f64)?;
        let record = hold.record(records.last());
        hold.judge_inertia(&record)?;
        observe(&hold.rig, &record).map_err(CompressionError::Observer)?;
        records.push(record);
    }
    let summary = hold.summarise(&records, started.elapsed().as_secs_f64());
    Ok(DeadLoadResult { records, summary })
}

/// A dead load under way: the rig, the platen's motion and what is
/// watched.
struct Hold<'a> {
    spec: &'a DeadLoadSpec,
    rig: Rig,
    scale: f64,
    /// Mass of the top platen: the grains within a diameter of it, kg.
    mass: f64,
    /// Downward platen speed, m/s of simulated time.
    speed: f64,
    /// Initial radius of gyration about the sample's axis, m, and the
    /// axis.
    gyration0: f64,
    axis: glam::DVec2,
    bonds0: usize,
    max_inertial: f64,
}

impl<'a> Hold<'a> {
    fn new(spec: &'a DeadLoadSpec, rig: Rig, scale: f64) -> Self {
        let p = rig.sim.particles();
        let top = rig.sim.walls()[1].point().z;
        let d = 2.0 * spec.test.sample.grain_radius;
        let mass = (0..p.len())
            .filter(|&i| p.position[i].z + p.radius()[i] > top - d)
            .map(|i| p.mass()[i])
            .sum();
        let n = p.len().max(1) as f64;
        let axis = p.position.iter().map(|x| x.truncate()).sum::<glam::DVec2>() / n;
        let bonds0 = rig.sim.bonds().map_or(0, |b| b.len());
        let mut hold = Self {
            spec,
            rig,
            scale,
            mass,
            speed: 0.0,
            gyration0: 1.0,
            axis,
            bonds0,
            max_inertial: 0.0,
        };
        hold.gyration0 = hold.gyration();
        hold
    }

    /// Radius of gyration of the grains about the initial axis, m.
    fn gyration(&self) -> f64 {
        let p = self.rig.sim.particles();
        let sum: f64 = p
            .position
            .iter()
            .map(|x| (x.truncate() - self.axis).length_squared())
            .sum();
        (sum / p.len().max(1) as f64).sqrt()
    }

    /// The load at simulated step `step`, Pa: a half cosine from zero
    /// over the ramp, then the full load.
    fn load(&self, step: u64) -> f64 {
        let ramp = self.spec.ramp_steps as f64;
        let s = (step as f64 / ramp).min(1.0);
        self.spec.stress_pa * 0.5 * (1.0 - (std::f64::consts::PI * s).cos())
    }

    /// Steps the platen under its load until the physical time reaches
    /// `until` (s).
    fn advance(&mut self, until: f64) -> Result<(), CompressionError> {
        let damping = super::compression::LOCAL_DAMPING;
        while self.rig.sim.physical_time() < until * (1.0 - 1e-12) {
            let load = self.load(self.rig.sim.step_count()) * self.rig.area;
            let net = load - self.rig.platen_forces()[1];
            // Cundall's local damping on the platen, as on the grains
            let damped = net - damping * net.abs() * self.speed.signum();
            self.speed += damped / self.mass * self.rig.sim.dt();
            self.rig.set_platen_speed(self.speed)?;
            self.rig.sim.run(1)?;
        }
        Ok(())
    }

    fn record(&mut self, last: Option<&DeadLoadRecord>) -> DeadLoadRecord {
        let sim = &self.rig.sim;
        let time = sim.physical_time();
        let strain = self.rig.strain();
        let rate = match last {
            Some(l) if time > l.physical_time_s => (strain - l.strain) / (time - l.physical_time_s),
            _ => 0.0,
        };
        DeadLoadRecord {
            physical_time_s: time,
            strain,
            radial_strain: self.gyration() / self.gyration0 - 1.0,
            stress_pa: self.rig.platen_forces()[1] / self.rig.area,
            load_pa: self.load(sim.step_count()),
            bonds: sim.bonds().map_or(0, |b| b.len()),
            broken_bonds: sim.ruptures().len(),
            formed_bonds: sim.bonds_formed(),
            inertial_number: inertial_number(self.spec, self.scale, rate),
        }
    }

    /// Stops (or lets pass, as the spec says) a record above the inertial
    /// limit once the load is on.
    fn judge_inertia(&mut self, record: &DeadLoadRecord) -> Result<(), CompressionError> {
        if self.rig.sim.step_count() <= self.spec.ramp_steps {
            return Ok(());
        }
        self.max_inertial = self.max_inertial.max(record.inertial_number);
        let limit = self.spec.test.inertial_limit;
        if record.inertial_number > limit && self.spec.test.on_inertia == OnInertia::Stop {
            return Err(CompressionError::Inertia {
                inertial: record.inertial_number,
                limit,
                strain: record.strain,
                time_scale: self.scale,
                suggested: self.scale * limit / record.inertial_number,
            });
        }
        Ok(())
    }

    fn summarise(&self, records: &[DeadLoadRecord], wall: f64) -> DeadLoadSummary {
        let late = &records[records.len() / 2..];
        let axial = slope(late, |r| r.strain);
        let radial = slope(late, |r| r.radial_strain);
        let sim = &self.rig.sim;
        let bonds = sim.bonds().map_or(0, |b| b.len());
        DeadLoadSummary {
            stress_pa: self.spec.stress_pa,
            temperature_celsius: self.spec.test.temperature_celsius,
            duration_s: self.spec.duration_s,
            final_strain: records.last().map_or(0.0, |r| r.strain),
            settlement_rate: axial,
            viscosity_pa_s: self.spec.stress_pa / axial,
            viscous_poisson_ratio: radial / axial,
            time_scale: self.scale,
            max_inertial_number: self.max_inertial,
            bonds: [self.bonds0, bonds, sim.ruptures().len(), sim.bonds_formed()],
            grains: sim.particles().len(),
            steps: sim.step_count(),
            dt: sim.dt(),
            wall_time_s: wall,
        }
    }
}

/// Least-squares slope of `value` against physical time over `records`,
/// 1/s.
fn slope(records: &[DeadLoadRecord], value: impl Fn(&DeadLoadRecord) -> f64) -> f64 {
    let n = records.len() as f64;
    let mt = records.iter().map(|r| r.physical_time_s).sum::<f64>() / n;
    let mv = records.iter().map(&value).sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for r in records {
        let dt = r.physical_time_s - mt;
        sxy += dt * (value(r) - mv);
        sxx += dt * dt;
    }
    sxy / sxx
}

//! The unconfined compression experiment: a snow sample between two
//! platens, the bottom one fixed, the top one moving down at the strain
//! rate times the sample height; lateral surface free.
//!
//! Quasi-static acceleration: the run uses a time-scaling factor S (every
//! rate law runs S times faster, and so does the platen), given or chosen
//! as the largest S that keeps the inertial number I = S ε̇ d √(ρ_p/p)
//! below half its limit at a reference stress (1 kPa by default), or
//! raised during the run as the sample's stress grows so that I stays at
//! half its limit at the running peak stress ([`TimeScale::Adaptive`]). The run
//! computes I throughout, with the running peak of the axial stress as the
//! stress scale (the current stress passes through zero in every stress
//! drop of a brittle test), and stops with [`CompressionError::Inertia`] if
//! it exceeds the limit past the first tenth of the strain, or only counts
//! the excess when asked to warn.
//!
//! Density scaling (optional, [`CompressionSpec::density_scaling`]) makes
//! the grains f² heavier: the critical step grows by f, and so does the
//! inertial number at a given S, so the automatic S falls by f. The two
//! accelerations trade against each other under the inertia limit; both
//! are reported in the summary.

use std::time::Instant;

use glam::DVec3;
use serde::{Deserialize, Serialize};
use snow_bond::RuptureMode;
use snow_core::error::check_positive;
use snow_core::{Environment, Material, MaterialTable, MotionKind, ParamError, ParticleTag, Wall};
use snow_integrate::LocalDamping;
use thiserror::Error;

use snow_sim::{RunError, SetupError, Simulation, SimulationBuilder, TimeStep};

pub use crate::laws::Sintering;
use crate::laws::{LawBundle, LawNames, SnowLaws};
use crate::sample::{generate, SampleReport, SampleSpec};

mod analysis;
mod checkpoint;
mod loading;
mod record;

pub use analysis::{
    stress_drops, transition, StressDrop, Transition, BRITTLE_DROPS, DROP_DEPTH, FAILURE_DEPTH, FRACTURE_SHARE,
};
pub use checkpoint::{CompressionCheckpoint, Resumable};
pub use loading::{prepare, run, run_resumable, run_rig, run_with};
pub use record::{CompressionRecord, CompressionSummary, RECORD_COLUMNS};

/// How the time-scaling factor is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TimeScale {
    /// The largest S with I ≤ half the limit at the reference stress.
    Auto,
    /// Starts at the automatic S and raises it, after each record, to
    /// S_auto √(p/p_ref) with p the running peak stress (if above the
    /// reference stress p_ref), so that I stays at half its limit at the
    /// running peak; by at most [`ADAPTIVE_GROWTH`] per record, so that the
    /// platen speeds up smoothly. S never falls: after a stress drop the
    /// running peak stays the stress scale, as for the inertia check.
    Adaptive,
    /// This S (≥ 1).
    Fixed(f64),
}

/// What to do when the inertial number exceeds its limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OnInertia {
    /// Stop with [`CompressionError::Inertia`].
    Stop,
    /// Go on, counting the records above the limit.
    Warn,
}

/// A name that is none of a mode's choices.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{what} {given:?} is not one of {}", valid.iter().map(|v| format!("`{v}`")).collect::<Vec<_>>().join(", "))]
pub struct UnknownMode {
    /// What was named, e.g. `"sintering"`.
    pub what: &'static str,
    /// The name given.
    pub given: String,
    /// The valid names.
    pub valid: &'static [&'static str],
}

impl std::str::FromStr for OnInertia {
    type Err = UnknownMode;

    /// `stop` or `warn`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "stop" => Ok(OnInertia::Stop),
            "warn" => Ok(OnInertia::Warn),
            other => Err(UnknownMode {
                what: "on-inertia mode",
                given: other.into(),
                valid: &["stop", "warn"],
            }),
        }
    }
}

impl std::fmt::Display for OnInertia {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            OnInertia::Stop => "stop",
            OnInertia::Warn => "warn",
        })
    }
}

impl std::str::FromStr for Sintering {
    type Err = UnknownMode;

    /// `none`, `free` or `pressure`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "none" => Ok(Sintering::None),
            "free" => Ok(Sintering::Free),
            "pressure" => Ok(Sintering::Pressure),
            other => Err(UnknownMode {
                what: "sintering",
                given: other.into(),
                valid: &["none", "free", "pressure"],
            }),
        }
    }
}

impl std::fmt::Display for Sintering {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Sintering::None => "none",
            Sintering::Free => "free",
            Sintering::Pressure => "pressure",
        })
    }
}

/// How a test failed, or did not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Regime {
    /// At least [`BRITTLE_DROPS`] fracture drops, or one deeper than
    /// [`FAILURE_DEPTH`] of the running peak.
    Brittle,
    /// Neither.
    Ductile,
}

impl std::fmt::Display for Regime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Regime::Brittle => "brittle",
            Regime::Ductile => "ductile",
        })
    }
}

/// An unconfined compression test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CompressionSpec {
    /// The sample.
    #[serde(skip)]
    pub sample: SampleSpec,
    /// Physical axial strain rate, 1/s.
    pub strain_rate: f64,
    /// Temperature, °C.
    pub temperature_celsius: f64,
    /// Axial strain at which the test ends.
    pub final_strain: f64,
    /// Time-scaling factor S.
    pub time_scale: TimeScale,
    /// Largest inertial number allowed.
    pub inertial_limit: f64,
    /// Reference axial stress for the automatic S, Pa.
    pub reference_stress: f64,
    /// What to do above the inertial limit.
    pub on_inertia: OnInertia,
    /// Sintering age of the sample at rest before the test, s (0: none).
    pub age: f64,
    /// Bond tensile and shear strength, Pa (a setting of the snow laws,
    /// [`CompressionSpec::snow_laws`], like the five below; [`build_with`]
    /// takes its laws as given and does not use them).
    pub bond_strength: f64,
    /// Neck length over bond radius λ (rigid arms to the grain centres);
    /// 0: the neck spans the whole centre distance.
    pub neck_length: f64,
    /// Whether bonds creep (Glen, backward Euler).
    pub creep: bool,
    /// Enhancement factor on Glen's rate factor A (1: Cuffey & Paterson's
    /// ice). A sensitivity parameter for the study of the creep rate, not
    /// a calibration; the summary reports it.
    pub creep_enhancement: f64,
    /// Neck growth: none, free sintering (Hobbs–Mason), or free and
    /// pressure sintering.
    pub sintering: Sintering,
    /// Contact time after which touching grains freeze into a bond, s of
    /// physical time (0: no new bonds).
    pub formation_time: f64,
    /// Whether a new bond's neck has sintered since its grains first
    /// touched (`SinteredContact`) rather than starting at the contact
    /// radius.
    pub formation_sinters: bool,
    /// Thickness of the grain layers frozen to the platens, in grain
    /// diameters: grains whose surface comes this close to a sample end
    /// move with its platen (0: the platens are plain walls that only
    /// push).
    pub platen_layer: f64,
    /// Strain over which the top platen accelerates smoothly (half a cosine)
    /// from rest to its full speed: a sudden start would send a stress
    /// wave of ρ c v through the sample.
    pub ramp_strain: f64,
    /// Time step as a fraction of the critical step √(m/k) of the stiffest
    /// single spring (bond or contact), in (0, 1].
    pub time_step_safety: f64,
    /// Density (mass) scaling f ≥ 1: grain masses × f², so the critical
    /// step grows by f and the inertial number by f (no gravity here).
    pub density_scaling: f64,
    /// Steps between two looks at the slow laws (creep, sintering, bond
    /// formation), ≥ 1 (`BondModel::with_slow_interval`).
    pub slow_law_interval: u64,
    /// Records (rows of the stress–strain series); 0: one per
    /// [`RECORD_STRAIN`] of strain, at least 200.
    pub records: usize,
    /// Worker threads (0: rayon's default).
    pub threads: usize,
}

impl CompressionSpec {
    /// The snow laws with this spec's settings of them (bond strength,
    /// neck length, creep, creep enhancement, sintering, formation time and
    /// whether new necks sinter from first touch)
    /// and every other parameter at its default.
    pub fn snow_laws(&self) -> SnowLaws {
        SnowLaws {
            tensile_strength: self.bond_strength,
            shear_strength: self.bond_strength,
            neck_length: self.neck_length,
            creep: self.creep,
            creep_enhancement: self.creep_enhancement,
            sintering: self.sintering,
            formation_time: self.formation_time,
            formation_sinters: self.formation_sinters,
            ..SnowLaws::default()
        }
    }
}

impl Default for CompressionSpec {
    fn default() -> Self {
        Self {
            sample: SampleSpec::default(),
            strain_rate: 4e-2,
            temperature_celsius: -2.0,
            final_strain: 0.05,
            time_scale: TimeScale::Auto,
            inertial_limit: 1e-3,
            reference_stress: 1e3,
            on_inertia: OnInertia::Stop,
            age: 0.0,
            bond_strength: 1.1e6,
            neck_length: 0.0,
            creep: true,
            creep_enhancement: 1.0,
            sintering: Sintering::Free,
            formation_time: 1.0,
            formation_sinters: false,
            platen_layer: 1.0,
            ramp_strain: 2e-4,
            time_step_safety: TIME_STEP_SAFETY,
            density_scaling: 1.0,
            slow_law_interval: 1,
            records: 0,
            threads: 0,
        }
    }
}

/// Why a test stopped.
#[derive(Debug, Error)]
pub enum CompressionError {
    /// A parameter out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The scene could not be built.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// The run diverged.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The loading is too fast for a quasi-static test.
    #[error(
        "inertial number {inertial:.3e} exceeds the limit {limit:.1e} at strain {strain:.4} with time scale \
         S = {time_scale:.4e}: the test is no longer quasi-static; use S <= {suggested:.4e}"
    )]
    Inertia {
        /// Inertial number met.
        inertial: f64,
        /// The limit.
        limit: f64,
        /// Strain.
        strain: f64,
        /// S used.
        time_scale: f64,
        /// S that would meet the limit.
        suggested: f64,
    },
    /// An observer failed.
    #[error("observer failed: {0}")]
    Observer(#[source] ObserverError),
    /// A checkpoint that is not of this test.
    #[error("the checkpoint is not of this test: {0}")]
    Checkpoint(String),
}

/// The result of a test.
#[derive(Debug, Clone)]
pub struct CompressionResult {
    /// The stress–strain series.
    pub records: Vec<CompressionRecord>,
    /// What it found.
    pub summary: CompressionSummary,
}

/// Records a test `spec` writes: as asked, or one per [`RECORD_STRAIN`]
/// (fine enough for a brittle first peak near 1e-4), at least 200.
pub fn record_count(spec: &CompressionSpec) -> usize {
    match spec.records {
        0 => ((spec.final_strain / RECORD_STRAIN).ceil() as usize).max(200),
        n => n,
    }
}

/// The inertial number I = S ε̇ d √(ρ_p/p) of `spec` at time scale `scale`
/// and stress `stress` (Pa), d the grain diameter.
fn inertial_number(spec: &CompressionSpec, scale: f64, stress: f64) -> f64 {
    inertial_number_at(spec, scale, spec.strain_rate, stress)
}

/// The inertial number I = S ε̇ d √(ρ_p/p) of the sample of `spec` at time
/// scale `scale`, physical strain rate `rate` (1/s) and stress `stress`
/// (Pa), d the grain diameter and ρ_p the grain density.
pub(crate) fn inertial_number_at(spec: &CompressionSpec, scale: f64, rate: f64, stress: f64) -> f64 {
    scale * rate * 2.0 * spec.sample.grain_radius * (grain_density(spec) / stress).sqrt()
}

/// Density of the grains: ice, times f² under density scaling, kg/m³.
fn grain_density(spec: &CompressionSpec) -> f64 {
    Material::ICE.density * spec.density_scaling * spec.density_scaling
}

/// The time-scaling factor for `spec`: the fixed one, or the largest S with
/// I = S ε̇ d √(ρ_p/p_ref) at half the limit (at least 1), ρ_p the grain
/// density (ice, times f² under density scaling).
pub fn time_scale_for(spec: &CompressionSpec) -> f64 {
    match spec.time_scale {
        TimeScale::Fixed(s) => s,
        TimeScale::Auto | TimeScale::Adaptive => {
            let i_at_one = inertial_number(spec, 1.0, spec.reference_stress);
            (0.5 * spec.inertial_limit / i_at_one).max(1.0)
        }
    }
}

/// The rig's time step as a fraction of the critical step √(m/k) of the
/// stiffest single spring, unless given: a grain in a packing has several
/// springs, so its own limit lies below √(m/k) (the margin the
/// `collision-step` study and the stability tests document).
pub const TIME_STEP_SAFETY: f64 = 0.35;

/// Largest relative increase of an adaptive time scale from one record to
/// the next.
pub const ADAPTIVE_GROWTH: f64 = 0.02;

/// Strain between records when their number is automatic.
pub const RECORD_STRAIN: f64 = 2e-5;

/// Steps between updates of the platen speed during the ramp.
const RAMP_UPDATE: u64 = 8;
/// Most steps between two looks at the platen force for the running peak.
const PEAK_EVERY: u64 = 256;

/// Heights of the platens that just touch the lowest and the highest
/// grain, m.
fn platen_heights(p: &snow_core::Particles) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (x, r) in p.position.iter().zip(p.radius()) {
        lo = lo.min(x.z - r);
        hi = hi.max(x.z + r);
    }
    (lo, hi)
}

/// A sample in the test rig: the simulation (walls 0 and 1 are the bottom
/// and top platens), the grains frozen to each platen, and the geometry.
#[derive(Debug)]
pub struct Rig {
    /// The running test.
    pub sim: Simulation,
    /// The sample as generated.
    pub report: SampleReport,
    /// Tags of the grains frozen to the bottom and to the top platen.
    pub platen_grains: [Vec<ParticleTag>; 2],
    /// Initial sample height (platen to platen), m.
    pub height: f64,
    /// Initial cross-section, m².
    pub area: f64,
    /// Full speed of the top platen at the starting time scale, m/s of
    /// simulated time (an adaptive time scale raises it with S).
    pub speed: f64,
    /// Initial height of the top platen, m.
    top0: f64,
}

impl Rig {
    /// Axial forces on the bottom and the top platen, N (compression
    /// positive): the walls' contact forces plus the forces on the grains
    /// frozen to them.
    pub fn platen_forces(&self) -> [f64; 2] {
        let p = self.sim.particles();
        let mut out = [0.0; 2];
        for (w, (grains, sign)) in self.platen_grains.iter().zip([-1.0, 1.0]).enumerate() {
            let wall = self.sim.wall_force(w).map_or(0.0, |f| f.z);
            let held: f64 = grains.iter().filter_map(|&t| p.index_of(t)).map(|i| p.force[i].z).sum();
            out[w] = sign * (wall + held);
        }
        out
    }

    /// Axial strain: top platen displacement over the initial height.
    pub fn strain(&self) -> f64 {
        (self.top0 - self.sim.walls()[1].point().z) / self.height
    }

    /// Sets the time-scaling factor S (≥ 1) of every rate law; the
    /// platen speed is set apart ([`Rig::set_platen_speed`]).
    pub fn set_time_scale(&mut self, scale: f64) -> Result<(), ParamError> {
        let env = Environment::new(self.sim.environment().temperature_k(), scale)?;
        self.sim.set_environment(env);
        Ok(())
    }

    /// Moves the top platen and the grains frozen to it down at `speed`
    /// (m/s).
    pub fn set_platen_speed(&mut self, speed: f64) -> Result<(), ParamError> {
        let v = DVec3::new(0.0, 0.0, -speed);
        if let Some(top) = self.sim.wall_mut(1) {
            *top = top.with_velocity(v)?;
        }
        let p = self.sim.particles_mut();
        for &t in &self.platen_grains[1] {
            if let Some(i) = p.index_of(t) {
                p.kinematics_mut().velocity[i] = v;
            }
        }
        Ok(())
    }

    /// Heights of the planes through the centres of the innermost frozen
    /// grains, bottom and top, m: the gauge section between them holds
    /// only free grains. Without frozen grains, the platens.
    pub fn gauge(&self) -> (f64, f64) {
        let p = self.sim.particles();
        let walls = self.sim.walls();
        let (mut lo, mut hi) = (walls[0].point().z, walls[1].point().z);
        for &t in &self.platen_grains[0] {
            if let Some(i) = p.index_of(t) {
                lo = lo.max(p.position[i].z);
            }
        }
        for &t in &self.platen_grains[1] {
            if let Some(i) = p.index_of(t) {
                hi = hi.min(p.position[i].z);
            }
        }
        (lo, hi)
    }
}

/// Checks the settings of `spec` that are the rig's, and those of the
/// snow laws it names ([`CompressionSpec::snow_laws`]) that
/// [`CompressionSpec`] documents.
fn check_spec(spec: &CompressionSpec) -> Result<(), CompressionError> {
    check_positive("strain rate", spec.strain_rate, "1/s")?;
    check_positive("grain radius", spec.sample.grain_radius, "m")?;
    check_positive("snow density", spec.sample.density, "kg/m^3")?;
    check_positive("sample diameter", spec.sample.diameter, "m")?;
    check_positive("sample height", spec.sample.height, "m")?;
    snow_core::error::check_half_open("final strain", spec.final_strain, 0.0, 0.9, "1", "(0, 0.9]")?;
    check_positive("inertial-number limit", spec.inertial_limit, "1")?;
    check_positive("bond strength", spec.bond_strength, "Pa")?;
    snow_core::error::check_non_negative("sample age", spec.age, "s")?;
    snow_core::error::check_non_negative("bond formation time", spec.formation_time, "s")?;
    snow_core::error::check_non_negative("ramp strain", spec.ramp_strain, "1")?;
    snow_core::error::check_non_negative("platen layer", spec.platen_layer, "grain diameters")?;
    if 4.0 * spec.platen_layer * spec.sample.grain_radius > 0.5 * spec.sample.height {
        return Err(ParamError::OutOfRange {
            field: "platen layer",
            value: spec.platen_layer,
            unit: "grain diameters",
            valid: "[0, a quarter of the sample height in grain diameters]: the two layers must leave a free middle",
        }
        .into());
    }
    snow_core::error::check_closed("density scaling", spec.density_scaling, 1.0, 1e6, "1", "[1, 1e6]")?;
    snow_core::error::check_half_open("time-step safety", spec.time_step_safety, 0.0, 1.0, "1", "(0, 1]")?;
    Ok(())
}

/// The material table and the sample of `spec`: under density scaling,
/// heavier grains at the same solid fraction (the report gives the
/// unscaled density).
fn scaled_sample(spec: &CompressionSpec) -> Result<(MaterialTable, crate::sample::Sample), CompressionError> {
    let f2 = spec.density_scaling * spec.density_scaling;
    let materials = MaterialTable::single(Material {
        density: grain_density(spec),
        ..Material::ICE
    })?;
    let scaled = SampleSpec {
        density: spec.sample.density * f2,
        ..spec.sample
    };
    let mut sample = generate(&scaled, &materials)?;
    sample.report.density /= f2;
    sample.report.structure.density /= f2;
    Ok((materials, sample))
}

/// Freezes the grains whose surface comes within `layer` (m) of the
/// bottom or the top plane to that platen (fixed, or prescribed to move
/// with the top platen); their tags, bottom and top. Nothing for
/// `layer` = 0.
fn freeze_platen_layers(p: &mut snow_core::Particles, layer: f64, bottom: f64, top: f64) -> [Vec<ParticleTag>; 2] {
    let mut platen_grains = [Vec::new(), Vec::new()];
    if layer > 0.0 {
        for i in 0..p.len() {
            let (z, ri) = (p.position[i].z, p.radius()[i]);
            if z - ri < bottom + layer {
                p.set_motion(i, MotionKind::Fixed);
                platen_grains[0].push(p.tag()[i]);
            } else if z + ri > top - layer {
                p.set_motion(i, MotionKind::Prescribed);
                platen_grains[1].push(p.tag()[i]);
            }
        }
    }
    platen_grains
}

/// Builds the sample and the rig of `spec` with the snow laws of `spec`
/// ([`CompressionSpec::snow_laws`]), with time scale `scale`, at rest
/// (the loading speed S ε̇ H is in [`Rig::speed`]).
pub fn build(spec: &CompressionSpec, scale: f64) -> Result<Rig, CompressionError> {
    check_spec(spec)?;
    build_with(spec, &spec.snow_laws().bundle()?, scale)
}

/// Builds the sample and the rig of `spec` with the laws `laws` (the
/// spec's own law settings, [`CompressionSpec::snow_laws`], are then not
/// used), with time scale `scale`, at rest.
pub fn build_with(spec: &CompressionSpec, laws: &LawBundle, scale: f64) -> Result<Rig, CompressionError> {
    check_spec(spec)?;
    let (materials, mut sample) = scaled_sample(spec)?;
    let env = Environment::celsius(spec.temperature_celsius, scale)?;
    let r = spec.sample.grain_radius;
    // platens touching the lowest and highest grain, without overlap; the
    // grains near them frozen to them
    let (bottom, top) = platen_heights(&sample.particles);
    let height = top - bottom;
    let speed = scale * spec.strain_rate * height;
    let layer = spec.platen_layer * 2.0 * r;
    let platen_grains = freeze_platen_layers(&mut sample.particles, layer, bottom, top);
    let mut builder = SimulationBuilder::new(sample.particles, materials, laws.contact_model())
        .bonds(laws.bond_model().with_slow_interval(spec.slow_law_interval)?)
        .bond_pairs(sample.bonds)
        .walls([
            Wall::new(DVec3::new(0.0, 0.0, bottom), DVec3::Z)?,
            Wall::new(DVec3::new(0.0, 0.0, top), -DVec3::Z)?,
        ])
        .environment(env)
        .local_damping(LocalDamping::new(LOCAL_DAMPING)?)
        .time_step(TimeStep::Auto {
            safety: spec.time_step_safety,
        })
        .skin(SKIN * r);
    if spec.threads > 0 {
        builder = builder.threads(spec.threads);
    }
    let mut sim = builder.build()?;
    if spec.age > 0.0 {
        sim.age_bonds(spec.age)?;
    }
    Ok(Rig {
        sim,
        report: sample.report,
        platen_grains,
        height,
        area: std::f64::consts::PI * 0.25 * spec.sample.diameter * spec.sample.diameter,
        speed,
        top0: top,
    })
}

/// Cundall's local damping coefficient of the rig (a numerical damping of
/// the quasi-static test, not a law of snow).
pub const LOCAL_DAMPING: f64 = 0.2;

/// Verlet skin of the rig, in grain radii.
pub const SKIN: f64 = 0.2;

/// What an observer of a test may fail with.
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

//! The loading loop of a test: the platen driven, records taken, the
//! time scale adapted and the inertial number watched.

use super::analysis::{ruptures_by_mode, summarise};
use super::*;

/// Runs the test `spec` with the snow laws of `spec`
/// ([`CompressionSpec::snow_laws`]), calling `observe` after every record
/// (for progress, snapshots) with the rig and the record.
pub fn run(
    spec: &CompressionSpec,
    observe: &mut dyn FnMut(&Rig, &CompressionRecord) -> Result<(), ObserverError>,
) -> Result<CompressionResult, CompressionError> {
    check_spec(spec)?;
    run_with(spec, &spec.snow_laws().bundle()?, observe)
}

/// Runs the test `spec` with the laws `laws` (see [`build_with`]), calling
/// `observe` after every record with the rig and the record.
pub fn run_with(
    spec: &CompressionSpec,
    laws: &LawBundle,
    observe: &mut dyn FnMut(&Rig, &CompressionRecord) -> Result<(), ObserverError>,
) -> Result<CompressionResult, CompressionError> {
    run_rig(spec, laws, prepare(spec, laws)?, observe)
}

/// Everything of the test `spec` with the laws `laws` that can refuse it,
/// before it runs: the spec checked, the sample generated and the rig
/// built at rest at the starting time scale (a step above the critical
/// one, a density the sample cannot reach, a temperature above melting
/// are refused here). [`run_rig`] runs it.
pub fn prepare(spec: &CompressionSpec, laws: &LawBundle) -> Result<Rig, CompressionError> {
    check_spec(spec)?;
    build_with(spec, laws, time_scale_for(spec))
}

/// Runs the test `spec` on `rig`, [`prepare`]d for it with `laws`, calling
/// `observe` after every record with the rig and the record.
pub fn run_rig(
    spec: &CompressionSpec,
    laws: &LawBundle,
    rig: Rig,
    observe: &mut dyn FnMut(&Rig, &CompressionRecord) -> Result<(), ObserverError>,
) -> Result<CompressionResult, CompressionError> {
    let start_scale = time_scale_for(spec);
    let mut test = Loading::new(spec, rig, start_scale);
    let records = record_count(spec);
    let mut out = Vec::with_capacity(records);
    let started = Instant::now();
    for k in 1..=records {
        // the record's strain; the time step may shrink as bonds stiffen
        let target = spec.final_strain * k as f64 / records as f64;
        test.advance(target)?;
        let record = test.record();
        test.judge_inertia(&record)?;
        observe(&test.rig, &record).map_err(CompressionError::Observer)?;
        out.push(record);
        test.adapt()?;
    }
    let rig = &test.rig;
    let summary = summarise(
        &out,
        spec,
        [start_scale, test.scale],
        test.max_inertial,
        test.warnings,
        &rig.report,
        test.bonds0,
        rig.sim.step_count(),
        rig.sim.dt(),
        started.elapsed().as_secs_f64(),
        laws.names(),
    );
    Ok(CompressionResult { records: out, summary })
}

/// A test under way: the rig and the state of its loading.
struct Loading<'a> {
    spec: &'a CompressionSpec,
    rig: Rig,
    /// Time scale at the start and now.
    start_scale: f64,
    scale: f64,
    /// Initial height, m, and full platen speed at the current S, m/s.
    height: f64,
    speed: f64,
    /// Bonds at the start.
    bonds0: usize,
    /// Duration of the ramp, s of simulated time.
    ramp_time: f64,
    /// Running peak of the axial stress, Pa.
    peak: f64,
    /// Largest inertial number so far.
    max_inertial: f64,
    /// Records above the inertial limit.
    warnings: usize,
    /// Whether the platen has reached its full speed.
    full_speed: bool,
}

impl<'a> Loading<'a> {
    /// The loading of `rig` by `spec` at time scale `scale`, at rest.
    fn new(spec: &'a CompressionSpec, rig: Rig, scale: f64) -> Self {
        let (height, speed) = (rig.height, rig.speed);
        let bonds0 = rig.sim.bonds().map_or(0, |b| b.len());
        // the ramp: v(t) = v (1 − cos(π t / t_r)) / 2 covers the ramp strain in t_r
        let ramp_time = 2.0 * spec.ramp_strain.min(0.5 * spec.final_strain) * height / speed;
        Self {
            spec,
            rig,
            start_scale: scale,
            scale,
            height,
            speed,
            bonds0,
            ramp_time,
            peak: 0.0,
            max_inertial: 0.0,
            warnings: 0,
            full_speed: false,
        }
    }

    /// Runs until the strain reaches `target`: along the ramp, then at
    /// full speed, following the running peak stress.
    fn advance(&mut self, target: f64) -> Result<(), CompressionError> {
        let rig = &mut self.rig;
        while rig.strain() < target * (1.0 - 1e-12) {
            let t = rig.sim.time();
            if t < self.ramp_time {
                rig.set_platen_speed(self.speed * 0.5 * (1.0 - (std::f64::consts::PI * t / self.ramp_time).cos()))?;
                rig.sim.run(RAMP_UPDATE)?;
            } else {
                if !self.full_speed {
                    rig.set_platen_speed(self.speed)?;
                    self.full_speed = true;
                }
                let left = (target - rig.strain()) * self.height / (self.speed * rig.sim.dt());
                rig.sim.run((left.ceil().max(1.0) as u64).min(PEAK_EVERY))?;
            }
            // the running peak between records too (a brittle sample may
            // fail and unload between two records)
            self.peak = self.peak.max(rig.platen_forces()[1] / rig.area);
        }
        Ok(())
    }

    /// The record of the current state.
    fn record(&mut self) -> CompressionRecord {
        let rig = &self.rig;
        let [bottom, top] = rig.platen_forces();
        let stress = top / rig.area;
        self.peak = self.peak.max(stress);
        // the test's stress scale is its running peak (the current stress
        // passes through zero in every stress drop)
        let inertial = if self.peak > 0.0 {
            inertial_number(self.spec, self.scale, self.peak)
        } else {
            0.0
        };
        let sim = &rig.sim;
        let e = sim.energies();
        let record = CompressionRecord {
            strain: rig.strain(),
            stress_pa: stress,
            top_force_n: top,
            bottom_force_n: bottom,
            broken_bonds: sim.ruptures().len(),
            broken_by_mode: ruptures_by_mode(sim),
            bonds: sim.bonds().map_or(0, |b| b.len()),
            formed_bonds: sim.bonds_formed(),
            kinetic_j: e.kinetic + e.rotational,
            rotational_j: e.rotational,
            stored_j: e.stored,
            dissipated_j: e.dissipated,
            inertial_number: inertial,
            physical_time_s: sim.physical_time(),
            time_scale: self.scale,
        };
        self.max_inertial = self.max_inertial.max(inertial);
        record
    }

    /// Judges the inertia of `record` once the sample carries load (past
    /// the first tenth of the strain): stops or counts a warning.
    fn judge_inertia(&mut self, record: &CompressionRecord) -> Result<(), CompressionError> {
        let spec = self.spec;
        let inertial = record.inertial_number;
        if inertial > spec.inertial_limit && record.strain > 0.1 * spec.final_strain {
            match spec.on_inertia {
                OnInertia::Stop => {
                    return Err(CompressionError::Inertia {
                        inertial,
                        limit: spec.inertial_limit,
                        strain: record.strain,
                        time_scale: self.scale,
                        suggested: self.scale * spec.inertial_limit / inertial,
                    })
                }
                OnInertia::Warn => self.warnings += 1,
            }
        }
        Ok(())
    }

    /// Raises an adaptive time scale with the running peak stress.
    fn adapt(&mut self) -> Result<(), ParamError> {
        let spec = self.spec;
        if spec.time_scale == TimeScale::Adaptive && self.full_speed && self.peak > spec.reference_stress {
            let wanted = self.start_scale * (self.peak / spec.reference_stress).sqrt();
            let next = wanted.min(self.scale * (1.0 + ADAPTIVE_GROWTH));
            if next > self.scale {
                self.scale = next;
                self.speed = self.scale * spec.strain_rate * self.height;
                self.rig.set_time_scale(self.scale)?;
                self.rig.set_platen_speed(self.speed)?;
            }
        }
        Ok(())
    }
}

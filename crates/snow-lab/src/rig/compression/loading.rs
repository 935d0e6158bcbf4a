//! The loading loop of a test: the platen driven, records taken, the
//! time scale adapted and the inertial number watched.

use super::analysis::{ruptures_by_mode, summarise};
use super::checkpoint::{CompressionCheckpoint, Resumable};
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
    run_resumable(spec, laws, rig, None, observe, &mut |_| Ok(()))
}

/// Runs the test `spec` on `rig`, [`prepare`]d for it with `laws`, from
/// its start or, given `from`, from that checkpoint on; calling `observe`
/// after every record with the rig and the record, then `save` with the
/// test as it stands ([`Resumable::checkpoint`] makes its checkpoint). A
/// test resumed from a checkpoint records, and ends, bitwise as one never
/// stopped.
pub fn run_resumable(
    spec: &CompressionSpec,
    laws: &LawBundle,
    rig: Rig,
    from: Option<CompressionCheckpoint>,
    observe: &mut dyn FnMut(&Rig, &CompressionRecord) -> Result<(), ObserverError>,
    save: &mut dyn FnMut(&Resumable<'_>) -> Result<(), ObserverError>,
) -> Result<CompressionResult, CompressionError> {
    let records = record_count(spec);
    let (mut test, mut out, wall0) = match from {
        Some(checkpoint) => checkpoint.resume(spec, rig, records)?,
        None => (
            Loading::new(spec, rig, time_scale_for(spec)),
            Vec::with_capacity(records),
            0.0,
        ),
    };
    let started = Instant::now();
    for k in out.len() + 1..=records {
        // the record's strain; the time step may shrink as bonds stiffen
        let target = spec.final_strain * k as f64 / records as f64;
        test.advance(target)?;
        let record = test.record();
        test.judge_inertia(&record)?;
        observe(&test.rig, &record).map_err(CompressionError::Observer)?;
        out.push(record);
        test.adapt()?;
        let now = Resumable {
            test: &test,
            records: &out,
            wall_time_s: wall0 + started.elapsed().as_secs_f64(),
        };
        save(&now).map_err(CompressionError::Observer)?;
    }
    let (rig, at) = (&test.rig, &test.at);
    let summary = summarise(
        &out,
        spec,
        [at.start_scale, at.scale],
        at.max_inertial,
        at.warnings,
        &rig.report,
        at.bonds0,
        rig.sim.step_count(),
        rig.sim.dt(),
        wall0 + started.elapsed().as_secs_f64(),
        laws.names(),
    );
    Ok(CompressionResult { records: out, summary })
}

/// A test under way: the rig and the state of its loading.
pub(super) struct Loading<'a> {
    pub(super) spec: &'a CompressionSpec,
    pub(super) rig: Rig,
    pub(super) at: LoadingState,
}

/// Where the loading of a test stands.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(super) struct LoadingState {
    /// Time scale at the start and now.
    pub(super) start_scale: f64,
    pub(super) scale: f64,
    /// Initial height, m, and full platen speed at the current S, m/s.
    pub(super) height: f64,
    pub(super) speed: f64,
    /// Bonds at the start.
    pub(super) bonds0: usize,
    /// Duration of the ramp, s of simulated time.
    pub(super) ramp_time: f64,
    /// Running peak of the axial stress, Pa.
    pub(super) peak: f64,
    /// Largest inertial number so far.
    pub(super) max_inertial: f64,
    /// Records above the inertial limit.
    pub(super) warnings: usize,
    /// Whether the platen has reached its full speed.
    pub(super) full_speed: bool,
}

impl<'a> Loading<'a> {
    /// The loading of `rig` by `spec` at time scale `scale`, at rest.
    fn new(spec: &'a CompressionSpec, rig: Rig, scale: f64) -> Self {
        let (height, speed) = (rig.height, rig.speed);
        let bonds0 = rig.sim.bonds().map_or(0, |b| b.len());
        // the ramp: v(t) = v (1 − cos(π t / t_r)) / 2 covers the ramp strain in t_r
        let ramp_time = 2.0 * spec.ramp_strain.min(0.5 * spec.final_strain) * height / speed;
        let at = LoadingState {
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
        };
        Self { spec, rig, at }
    }

    /// Runs until the strain reaches `target`: along the ramp, then at
    /// full speed, following the running peak stress.
    fn advance(&mut self, target: f64) -> Result<(), CompressionError> {
        let rig = &mut self.rig;
        while rig.strain() < target * (1.0 - 1e-12) {
            let t = rig.sim.time();
            if t < self.at.ramp_time {
                rig.set_platen_speed(
                    self.at.speed * 0.5 * (1.0 - (std::f64::consts::PI * t / self.at.ramp_time).cos()),
                )?;
                rig.sim.run(RAMP_UPDATE)?;
            } else {
                if !self.at.full_speed {
                    rig.set_platen_speed(self.at.speed)?;
                    self.at.full_speed = true;
                }
                let left = (target - rig.strain()) * self.at.height / (self.at.speed * rig.sim.dt());
                rig.sim.run((left.ceil().max(1.0) as u64).min(PEAK_EVERY))?;
            }
            // the running peak between records too (a brittle sample may
            // fail and unload between two records)
            self.at.peak = self.at.peak.max(rig.platen_forces()[1] / rig.area);
        }
        Ok(())
    }

    /// The record of the current state.
    fn record(&mut self) -> CompressionRecord {
        let rig = &self.rig;
        let [bottom, top] = rig.platen_forces();
        let stress = top / rig.area;
        self.at.peak = self.at.peak.max(stress);
        // the test's stress scale is its running peak (the current stress
        // passes through zero in every stress drop)
        let inertial = if self.at.peak > 0.0 {
            inertial_number(self.spec, self.at.scale, self.at.peak)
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
            time_scale: self.at.scale,
        };
        self.at.max_inertial = self.at.max_inertial.max(inertial);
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
                        time_scale: self.at.scale,
                        suggested: self.at.scale * spec.inertial_limit / inertial,
                    })
                }
                OnInertia::Warn => self.at.warnings += 1,
            }
        }
        Ok(())
    }

    /// Raises an adaptive time scale with the running peak stress.
    fn adapt(&mut self) -> Result<(), ParamError> {
        let spec = self.spec;
        if spec.time_scale == TimeScale::Adaptive && self.at.full_speed && self.at.peak > spec.reference_stress {
            let wanted = self.at.start_scale * (self.at.peak / spec.reference_stress).sqrt();
            let next = wanted.min(self.at.scale * (1.0 + ADAPTIVE_GROWTH));
            if next > self.at.scale {
                self.at.scale = next;
                self.at.speed = self.at.scale * spec.strain_rate * self.at.height;
                self.rig.set_time_scale(self.at.scale)?;
                self.rig.set_platen_speed(self.at.speed)?;
            }
        }
        Ok(())
    }
}

//! The time- and density-scaling study on a compression run.
//!
//! The grown sample of the reduced tests (7 mm × 14 mm, 408 kg/m³,
//! N_b 4.5, calibrated neck strength, about 460 grains) compressed at
//! 4e-2 1/s to 0.3 % strain, through its brittle peak. Time scaling S runs
//! the platen S times faster and every rate law S times faster (the
//! physical time of the test stays; docs/compression.md); density scaling
//! D multiplies the grains' mass by D and lengthens the step by √D. Both
//! cut the wall time, and both add inertia; density scaling by D is time
//! scaling by S = D (the same equations in a time D times longer). The
//! error of a run is the largest difference of its stress from that of the
//! reference run (S = D = 1) at the same strains, up to the reference's
//! peak, relative to that peak: the loading curve and the strength. After
//! a brittle peak the debris differs from run to run of any S, so the
//! rest of the curve is no measure of the method.

use crate::laws::CALIBRATED_NECK_STRENGTH;
use crate::rig::compression::{run, CompressionSpec, OnInertia, TimeScale};
use crate::sample::SampleSpec;

use super::{StudyError, StudyPoint, StudySize, StudyTable};

const NAME: &str = "time-scale";

/// The test at time scale `s` and density scaling `d`.
fn spec(s: f64, d: f64) -> CompressionSpec {
    CompressionSpec {
        sample: SampleSpec::reduced_grown(),
        strain_rate: 4e-2,
        bond_strength: CALIBRATED_NECK_STRENGTH,
        final_strain: 0.003,
        records: 60,
        time_scale: TimeScale::Fixed(s),
        density_scaling: d,
        on_inertia: OnInertia::Warn,
        ..CompressionSpec::default()
    }
}

/// One run: its stress at each record, Pa, and its wall time, s.
fn compress(s: f64, d: f64) -> Result<(Vec<f64>, f64), StudyError> {
    let result = run(&spec(s, d), &mut |_, _| Ok(())).map_err(|e| StudyError::Scene {
        study: NAME,
        reason: e.to_string(),
    })?;
    let stress = result.records.iter().map(|r| r.stress_pa).collect();
    Ok((stress, result.summary.wall_time_s))
}

/// The study: S, and D times the reference's S, from 1 (the reference; a
/// reduced study starts at 16) up to 128.
pub fn time_scale(size: StudySize) -> Result<StudyTable, StudyError> {
    let factors: &[f64] = match size {
        StudySize::Full => &[1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0],
        StudySize::Reduced => &[16.0, 64.0],
    };
    let (reference, reference_wall) = compress(factors[0], 1.0)?;
    let peak_at = (0..reference.len()).fold(0, |best, k| if reference[k] > reference[best] { k } else { best });
    let peak = reference[peak_at];
    let mut points = Vec::new();
    for (method, scaled) in [("time scaling S", false), ("density scaling D", true)] {
        for &f in factors {
            let (stress, wall_s) = if f == factors[0] {
                (reference.clone(), reference_wall)
            } else if scaled {
                compress(factors[0], f / factors[0])?
            } else {
                compress(f, 1.0)?
            };
            let error = stress
                .iter()
                .zip(&reference)
                .take(peak_at + 1)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / peak;
            points.push(StudyPoint::measured(
                method,
                f,
                error.is_finite().then_some(error),
                wall_s,
            ));
        }
    }
    Ok(StudyTable {
        name: NAME,
        setting: "acceleration: time scale S, or density scaling D times the reference's S",
        setting_column: "factor",
        error: "stress-strain curve against S = D = 1",
        points,
    })
}

//! What the compression studies share: the reduced test, one run of it,
//! and the error of its stress–strain curve against a reference run.

use crate::laws::CALIBRATED_NECK_STRENGTH;
use crate::rig::compression::{run, CompressionSpec, OnInertia};
use crate::sample::SampleSpec;

use super::StudyError;

/// The compression test of the studies: the reduced grown sample
/// (7 mm × 14 mm, 408 kg/m³, N_b 4.5, calibrated neck strength, about 460
/// grains) at `strain_rate` (1/s) to 0.3 % strain, 60 records, warned (not
/// stopped) above the inertial limit.
pub(crate) fn reduced_test(strain_rate: f64) -> CompressionSpec {
    CompressionSpec {
        sample: SampleSpec::reduced_grown(),
        strain_rate,
        bond_strength: CALIBRATED_NECK_STRENGTH,
        final_strain: 0.003,
        records: 60,
        on_inertia: OnInertia::Warn,
        ..CompressionSpec::default()
    }
}

/// One run of `spec` for `study`: its stress at each record, Pa, and its
/// wall time, s.
pub(crate) fn compress(study: &'static str, spec: &CompressionSpec) -> Result<(Vec<f64>, f64), StudyError> {
    let result = run(spec, &mut |_, _| Ok(())).map_err(|e| StudyError::Scene {
        study,
        reason: e.to_string(),
    })?;
    let stress = result.records.iter().map(|r| r.stress_pa).collect();
    Ok((stress, result.summary.wall_time_s))
}

/// The error of a curve against `reference` (stresses at the same
/// records): the largest difference up to the reference's peak, relative
/// to that peak; `None` if not finite. After a brittle peak the debris
/// differs from run to run of any setting, so the rest of the curve is no
/// measure of a method.
pub(crate) fn curve_error(stress: &[f64], reference: &[f64]) -> Option<f64> {
    let peak_at = (0..reference.len()).fold(0, |best, k| if reference[k] > reference[best] { k } else { best });
    let peak = *reference.get(peak_at)?;
    let error = stress
        .iter()
        .zip(reference)
        .take(peak_at + 1)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / peak;
    (error.is_finite() && stress.len() == reference.len()).then_some(error)
}

//! The resolution study: grains across the sample against its strength.
//!
//! Grown samples of the default snow (408 kg/m³, grains of 0.5 mm,
//! N_b 4.5, calibrated necks, height twice the diameter) with 10 to 40
//! grains across their diameter (about 150 to 10,700 grains) are
//! compressed at 4e-2 1/s to 0.3 %, through their brittle peak. The error
//! of a sample is the relative difference of its peak stress from that of
//! the largest sample: where it flattens, the macroscopic answer has
//! converged. A reduced study compares 10 and 14 grains across.

use crate::laws::CALIBRATED_NECK_STRENGTH;
use crate::rig::compression::{run, CompressionSpec};
use crate::sample::SampleSpec;

use super::{relative_error, StudyError, StudyPoint, StudySize, StudyTable};

const NAME: &str = "resolution";

/// The peak stress (Pa) and wall time (s) of the sample `across` grain
/// diameters wide.
fn peak(across: f64) -> Result<(f64, f64), StudyError> {
    let grown = SampleSpec::reduced_grown();
    let diameter = across * 2.0 * grown.grain_radius;
    let spec = CompressionSpec {
        sample: SampleSpec {
            diameter,
            height: 2.0 * diameter,
            ..grown
        },
        strain_rate: 4e-2,
        bond_strength: CALIBRATED_NECK_STRENGTH,
        final_strain: 0.003,
        ..CompressionSpec::default()
    };
    let result = run(&spec, &mut |_, _| Ok(())).map_err(|e| StudyError::Scene {
        study: NAME,
        reason: e.to_string(),
    })?;
    Ok((result.summary.peak_stress_pa, result.summary.wall_time_s))
}

/// The study: 10 to 40 grains across, against the widest.
pub fn resolution(size: StudySize) -> Result<StudyTable, StudyError> {
    let across: &[f64] = match size {
        StudySize::Full => &[10.0, 14.0, 20.0, 28.0, 40.0],
        StudySize::Reduced => &[10.0, 14.0],
    };
    let runs = across.iter().map(|&n| peak(n)).collect::<Result<Vec<_>, _>>()?;
    let (reference, _) = runs[runs.len() - 1];
    let points = across
        .iter()
        .zip(&runs)
        .map(|(&n, &(p, wall_s))| {
            StudyPoint::measured("grown sample, 4e-2 1/s", n, relative_error(p, reference), wall_s)
        })
        .collect();
    Ok(StudyTable {
        name: NAME,
        setting: "grains across the diameter",
        setting_column: "grains_across",
        error: "peak stress against the widest sample",
        points,
    })
}

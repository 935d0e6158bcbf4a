//! The time- and density-scaling study on a compression run.
//!
//! The reduced test of the compression studies
//! ([`reduced_test`](super::compression_curve::reduced_test)) at 4e-2 1/s,
//! through its brittle peak. Time scaling S runs the platen S times faster
//! and every rate law S times faster (the physical time of the test stays;
//! docs/compression.md); density scaling D multiplies the grains' mass by
//! D and lengthens the step by √D. Both cut the wall time, and both add
//! inertia; density scaling by D is time scaling by S = D (the same
//! equations in a time D times longer). The error of a run is that of its
//! curve against the reference run (S = D = 1),
//! [`curve_error`](super::compression_curve::curve_error).

use crate::rig::compression::{CompressionSpec, TimeScale};

use super::compression_curve::{compress, curve_error, reduced_test};
use super::{StudyError, StudyPoint, StudySize, StudyTable};

const NAME: &str = "time-scale";

/// The test at time scale `s` and density scaling `d`.
fn spec(s: f64, d: f64) -> CompressionSpec {
    CompressionSpec {
        time_scale: TimeScale::Fixed(s),
        density_scaling: d,
        ..reduced_test(4e-2)
    }
}

/// The study: S, and D times the reference's S, from 1 (the reference; a
/// reduced study starts at 16) up to 128.
pub fn time_scale(size: StudySize) -> Result<StudyTable, StudyError> {
    let factors: &[f64] = match size {
        StudySize::Full => &[1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0],
        StudySize::Reduced => &[16.0, 64.0],
    };
    let (reference, reference_wall) = compress(NAME, &spec(factors[0], 1.0))?;
    let mut points = Vec::new();
    for (method, scaled) in [("time scaling S", false), ("density scaling D", true)] {
        for &f in factors {
            let (stress, wall_s) = if f == factors[0] {
                (reference.clone(), reference_wall)
            } else if scaled {
                compress(NAME, &spec(factors[0], f / factors[0]))?
            } else {
                compress(NAME, &spec(f, 1.0))?
            };
            points.push(StudyPoint::measured(
                method,
                f,
                curve_error(&stress, &reference),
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

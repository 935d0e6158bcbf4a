//! The slow-law interval study: creep, sintering and bond formation looked
//! at every k-th step instead of every step
//! (`BondModel::with_slow_interval`).
//!
//! The reduced test of the compression studies
//! ([`reduced_test`](super::compression_curve::reduced_test)), slow and
//! ductile at 4.6e-5 1/s (creep relaxes the necks within a few steps of
//! the time-scaled run, and bonds form) and fast and brittle at 4e-2 1/s,
//! each at k from 1 to 256; the error of each run is that of its curve
//! against the run at k = 1
//! ([`curve_error`](super::compression_curve::curve_error)).

use crate::rig::compression::CompressionSpec;

use super::compression_curve::{compress, curve_error, reduced_test};
use super::{StudyError, StudyPoint, StudySize, StudyTable};

const NAME: &str = "slow-laws";

/// The study: k = 1 (the reference), 2, 4, … 256 at each rate (a reduced
/// study: 1 and 16 at 4.6e-5 1/s).
pub fn slow_laws(size: StudySize) -> Result<StudyTable, StudyError> {
    let (rates, intervals): (&[f64], &[u64]) = match size {
        StudySize::Full => (&[4.6e-5, 4e-2], &[1, 2, 4, 8, 16, 32, 64, 128, 256]),
        StudySize::Reduced => (&[4.6e-5], &[1, 16]),
    };
    let mut points = Vec::new();
    for &rate in rates {
        let spec = |k: u64| CompressionSpec {
            slow_law_interval: k,
            ..reduced_test(rate)
        };
        let method = format!("{rate:e} 1/s");
        let (reference, reference_wall) = compress(NAME, &spec(intervals[0]))?;
        points.push(StudyPoint::measured(&method, 1.0, Some(0.0), reference_wall));
        for &k in &intervals[1..] {
            let (stress, wall_s) = compress(NAME, &spec(k))?;
            points.push(StudyPoint::measured(
                &method,
                k as f64,
                curve_error(&stress, &reference),
                wall_s,
            ));
        }
    }
    Ok(StudyTable {
        name: NAME,
        setting: "steps between two looks at the slow laws, k",
        setting_column: "interval_steps",
        error: "stress-strain curve against slow laws at every step",
        points,
    })
}

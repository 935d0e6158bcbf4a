//! The time-step study on a compression run: how close to the critical
//! step a bonded packing can run.
//!
//! The critical step √(m/k) is that of the stiffest single spring; a grain
//! of a packing hangs on several bonds and contacts, so its own limit lies
//! lower. The reduced test of the compression studies
//! ([`reduced_test`](super::compression_curve::reduced_test)) at 4e-2 1/s
//! through its brittle peak, with the rig's velocity Verlet, at fractions
//! of the critical step from 0.2 to 1; the error of each run is that of its
//! curve against a run at 0.1
//! ([`curve_error`](super::compression_curve::curve_error)).

use crate::rig::compression::CompressionSpec;

use super::compression_curve::{compress, curve_error, reduced_test};
use super::{StudyError, StudyPoint, StudySize, StudyTable};

const NAME: &str = "compression-step";

/// The study: the reference at 0.1 of the critical step, then 0.2 to 1 (a
/// reduced study: the rig's default 0.35, then 0.7).
pub fn compression_step(size: StudySize) -> Result<StudyTable, StudyError> {
    let fractions: &[f64] = match size {
        StudySize::Full => &[0.1, 0.2, 0.35, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0],
        StudySize::Reduced => &[0.35, 0.7],
    };
    let spec = |f: f64| CompressionSpec {
        time_step_safety: f,
        ..reduced_test(4e-2)
    };
    let (reference, reference_wall) = compress(NAME, &spec(fractions[0]))?;
    let mut points = vec![StudyPoint::measured(
        "velocity Verlet",
        fractions[0],
        Some(0.0),
        reference_wall,
    )];
    for &f in &fractions[1..] {
        let (stress, wall_s) = compress(NAME, &spec(f))?;
        points.push(StudyPoint::measured(
            "velocity Verlet",
            f,
            curve_error(&stress, &reference),
            wall_s,
        ));
    }
    Ok(StudyTable {
        name: NAME,
        setting: "time step / critical step",
        setting_column: "dt_over_critical",
        error: "stress-strain curve of a bonded packing against 0.1 of the critical step",
        points,
    })
}

//! The checkpoint of a compression test: its records so far, the state of
//! its loading and of its simulation, from which
//! [`super::run_resumable`] goes on bitwise as if the test had never
//! stopped.

use snow_sim::SimulationState;

use super::loading::{Loading, LoadingState};
use super::*;

/// A compression test at one of its records, whole: with the
/// [`CompressionSpec`] and laws it ran with (which it does not hold), the
/// test goes on from here. Written and read with [`crate::checkpoint`].
#[derive(Debug, Serialize, Deserialize)]
pub struct CompressionCheckpoint {
    records: Vec<CompressionRecord>,
    loading: LoadingState,
    sim: SimulationState,
    /// Grains, initial height (m) and cross-section (m²) of the rig: a rig
    /// built anew for the resumed test must match them.
    rig: (usize, f64, f64),
    /// Wall-clock time of the loading so far, s.
    wall_time_s: f64,
}

/// A test at a record, as [`super::run_resumable`] offers it to its
/// `save` callback.
pub struct Resumable<'a> {
    pub(super) test: &'a Loading<'a>,
    pub(super) records: &'a [CompressionRecord],
    pub(super) wall_time_s: f64,
}

impl Resumable<'_> {
    /// Steps taken so far.
    pub fn step_count(&self) -> u64 {
        self.test.rig.sim.step_count()
    }

    /// Records taken so far.
    pub fn records(&self) -> &[CompressionRecord] {
        self.records
    }

    /// Whether this is the test's last record.
    pub fn finished(&self) -> bool {
        self.records.len() >= record_count(self.test.spec)
    }

    /// The checkpoint of the test as it stands.
    pub fn checkpoint(&self) -> CompressionCheckpoint {
        let rig = &self.test.rig;
        CompressionCheckpoint {
            records: self.records.to_vec(),
            loading: self.test.at,
            sim: rig.sim.state(),
            rig: fingerprint(rig),
            wall_time_s: self.wall_time_s,
        }
    }
}

/// What a rig built anew for a resumed test must share with the rig of
/// its checkpoint: grains, initial height (m) and cross-section (m²).
fn fingerprint(rig: &Rig) -> (usize, f64, f64) {
    (rig.sim.particles().len(), rig.height, rig.area)
}

impl CompressionCheckpoint {
    /// Records taken before the checkpoint.
    pub fn records(&self) -> &[CompressionRecord] {
        &self.records
    }

    /// Steps taken before the checkpoint.
    pub fn step_count(&self) -> u64 {
        self.sim.step_count()
    }

    /// The loading of `spec` on `rig` (built anew for it) at this
    /// checkpoint, its records and its wall-clock time so far (s), for a
    /// test of `records` records; a checkpoint of another test is refused.
    pub(super) fn resume(
        self,
        spec: &CompressionSpec,
        mut rig: Rig,
        records: usize,
    ) -> Result<(Loading<'_>, Vec<CompressionRecord>, f64), CompressionError> {
        let fits = self.rig == fingerprint(&rig) && self.records.len() <= records;
        if !fits {
            return Err(CompressionError::Checkpoint(format!(
                "it was taken of {} grains, {} m high, {} m² across, at record {}; this test has {} grains, {} m, \
                 {} m² and {records} records",
                self.rig.0,
                self.rig.1,
                self.rig.2,
                self.records.len(),
                rig.sim.particles().len(),
                rig.height,
                rig.area
            )));
        }
        rig.sim
            .restore(self.sim)
            .map_err(|e| CompressionError::Checkpoint(e.to_string()))?;
        let test = Loading {
            spec,
            rig,
            at: self.loading,
        };
        Ok((test, self.records, self.wall_time_s))
    }
}

//! Checkpoints of `compress` and `sweep` and `snow-dem resume`.
//!
//! A run writes its command into `run.toml` in its folder before its first
//! step, and the checkpoint of each test ([`CHECKPOINT_FILE`], in the
//! test's folder) at the first record after every `--checkpoint-steps`
//! steps or `--checkpoint-seconds` wall-clock seconds, on Ctrl-C, and at
//! its end. `snow-dem resume DIR` reads `run.toml` and goes on from the
//! checkpoints it finds (a test without one starts afresh; a finished one
//! is read back), writing bitwise the files of a run never stopped
//! (docs/reliability.md).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;
use std::time::Instant;

use clap::Args;
use serde::{Deserialize, Serialize};
use snow_dem::lab::checkpoint;
use snow_dem::lab::rig::compression::{CompressionCheckpoint, ObserverError, Resumable};

use crate::compress::{refused, Settings};

type Error = Box<dyn std::error::Error>;

/// The checkpoint of a test, in its folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// The command of a run, in its folder.
pub const COMMAND_FILE: &str = "run.toml";

/// When `compress` and `sweep` save a checkpoint.
#[derive(Args, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointArgs {
    /// Save a checkpoint at the first record after every N steps (0: not by steps); also on Ctrl-C and at the end.
    #[arg(long, default_value_t = 0)]
    pub checkpoint_steps: u64,
    /// Save a checkpoint at the first record after every T wall-clock seconds (0: not by time).
    #[arg(long, default_value_t = 600.0, allow_hyphen_values = true)]
    pub checkpoint_seconds: f64,
}

impl CheckpointArgs {
    /// Refuses a negative or non-finite interval.
    pub fn check(&self) -> Result<(), Error> {
        let t = self.checkpoint_seconds;
        if !(t.is_finite() && t >= 0.0) {
            return Err(refused(format!("--checkpoint-seconds = {t}: valid range [0, inf) s")));
        }
        Ok(())
    }
}

/// What `snow-dem resume` needs of a run: its command, written into the
/// run's folder as [`COMMAND_FILE`].
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunCommand {
    /// `compress` or `sweep`.
    pub command: String,
    /// The strain rates of a sweep, 1/s (empty for `compress`).
    #[serde(default)]
    pub rates: Vec<f64>,
    /// The model advisor's tolerance, if the run was advised.
    pub advise_tolerance: Option<f64>,
    /// When checkpoints are saved.
    pub checkpoint: CheckpointArgs,
    /// The settings of the tests (a sweep's strain rate is the rate's).
    pub settings: Settings,
}

impl RunCommand {
    /// Writes the command into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), Error> {
        let text = toml::to_string(self).map_err(|e| format!("{COMMAND_FILE}: {e}"))?;
        std::fs::write(dir.join(COMMAND_FILE), text)?;
        Ok(())
    }

    /// The command of the run in `dir`; a folder without one, or with one
    /// that does not read, is refused.
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let path = dir.join(COMMAND_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            refused(format!(
                "{}: {e}; `resume` needs the folder of a `compress` or `sweep` run",
                path.display()
            ))
        })?;
        toml::from_str(&text).map_err(|e| refused(format!("{}: {e}", path.display())))
    }
}

/// Set by Ctrl-C: the running test saves its checkpoint at its next
/// record and stops.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Makes Ctrl-C stop a run at its next record, with its checkpoint saved;
/// a second Ctrl-C ends the process at once (exit code 130).
pub fn catch_interrupt() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let handler = ctrlc::set_handler(|| {
            if INTERRUPTED.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!("\ninterrupted: saving a checkpoint at the next record (Ctrl-C again to quit at once)");
        });
        if let Err(e) = handler {
            eprintln!("warning: Ctrl-C will not save a checkpoint: {e}");
        }
    });
}

/// A run stopped by Ctrl-C after saving its checkpoint; exit code 130.
#[derive(Debug)]
pub struct Interrupted {
    /// The folder of the checkpoint.
    pub dir: PathBuf,
    /// The folder of the run to resume (a sweep's holds its rates').
    pub run: PathBuf,
    /// Steps taken.
    pub step: u64,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "interrupted at step {}; checkpoint saved in {}; `snow-dem resume {}` goes on",
            self.step,
            self.dir.join(CHECKPOINT_FILE).display(),
            self.run.display()
        )
    }
}

impl std::error::Error for Interrupted {}

/// Saves the checkpoints of one test into its folder when they are due.
pub struct Checkpointer {
    dir: PathBuf,
    every: CheckpointArgs,
    last_step: u64,
    last_save: Instant,
}

impl Checkpointer {
    /// Checkpoints of the test in `dir`, as `every` says, counted from step
    /// `step`.
    pub fn new(dir: &Path, every: CheckpointArgs, step: u64) -> Self {
        Self {
            dir: dir.to_path_buf(),
            every,
            last_step: step,
            last_save: Instant::now(),
        }
    }

    /// Saves the checkpoint of `now` if one is due: at the last record, on
    /// Ctrl-C (then stops the test with [`Interrupted`]), after
    /// `--checkpoint-steps` steps or `--checkpoint-seconds` seconds.
    pub fn offer(&mut self, now: &Resumable<'_>) -> Result<(), ObserverError> {
        let interrupted = INTERRUPTED.load(Ordering::SeqCst);
        let steps = self.every.checkpoint_steps;
        let seconds = self.every.checkpoint_seconds;
        let due = now.finished()
            || interrupted
            || (steps > 0 && now.step_count() >= self.last_step + steps)
            || (seconds > 0.0 && self.last_save.elapsed().as_secs_f64() >= seconds);
        if due {
            checkpoint::write(&self.dir.join(CHECKPOINT_FILE), &now.checkpoint())?;
            self.last_step = now.step_count();
            self.last_save = Instant::now();
        }
        if interrupted {
            return Err(Box::new(Interrupted {
                dir: self.dir.clone(),
                run: self.dir.clone(),
                step: now.step_count(),
            }));
        }
        Ok(())
    }
}

/// The checkpoint of the test in `dir`, if it has one; a damaged one, or
/// one of another version, is refused.
pub fn read_checkpoint(dir: &Path) -> Result<Option<CompressionCheckpoint>, Error> {
    let path = dir.join(CHECKPOINT_FILE);
    if !path.exists() {
        return Ok(None);
    }
    checkpoint::read(&path)
        .map(Some)
        .map_err(|e| refused(format!("{}: {e}", path.display())))
}

//! Speed against accuracy: work–precision studies.
//!
//! A study runs one scene with several methods, each at several settings
//! (a time step, an update scheme), and measures for every run the error
//! of a key result against its closed form and the wall-clock time it
//! took. [`write`] puts the table in `study.csv` and draws the
//! work–precision chart (log₁₀ error against log₁₀ wall time, one curve
//! per method, one point per setting) as `study.svg` and `study.png`.
//! docs/accuracy.md says how to read and regenerate each chart.

use std::path::{Path, PathBuf};
use std::time::Instant;

use snow_integrate::{Integrator, SymplecticEuler, VelocityVerlet};
use thiserror::Error;

use crate::output::plot::{write_png, write_svg, Curve, Figure, PlotError};

mod cantilever;
mod collision;
mod compression_curve;
mod compression_step;
mod creep_update;
mod resolution;
mod rotation;
mod slow_laws;
mod time_scale;

pub use cantilever::cantilever;
pub use collision::{binary_collision, collide, collision_scene, run_collision, Collision};
pub use compression_step::compression_step;
pub use creep_update::creep_update;
pub use resolution::resolution;
pub use rotation::rotation;
pub use slow_laws::slow_laws;
pub use time_scale::time_scale;

/// Error shown for a run that diverged (or gave a non-finite result), so
/// that it stays on the chart: 10 (1000 %).
pub const DIVERGED_ERROR: f64 = 10.0;

/// How much of a study to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudySize {
    /// Every setting, each timed over enough repetitions to be measurable.
    Full,
    /// Two settings per method, one repetition: for tests.
    Reduced,
}

/// One run of a study: a method at a setting.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyPoint {
    /// The method, e.g. `"velocity Verlet"` (with the quantity after a
    /// colon where a study draws two curves per method).
    pub method: String,
    /// The setting, in the study's [`StudyTable::setting`] unit.
    pub setting: f64,
    /// Relative error of the key result against its closed form (1 =
    /// 100 %); [`DIVERGED_ERROR`] if the run diverged.
    pub error: f64,
    /// Whether the run diverged.
    pub diverged: bool,
    /// Wall-clock time of one run, s.
    pub wall_s: f64,
}

/// The result of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyTable {
    /// The study's name.
    pub name: &'static str,
    /// What the setting is, with its unit, e.g. `"time step / critical step"`.
    pub setting: &'static str,
    /// The setting's CSV column, e.g. `"dt_over_critical"`.
    pub setting_column: &'static str,
    /// What the error measures, e.g. `"restitution and contact duration"`.
    pub error: &'static str,
    /// The runs.
    pub points: Vec<StudyPoint>,
}

impl StudyPoint {
    /// The run of `method` at `setting` that took `wall_s` (s) and gave
    /// `error`; `None`, or an error of [`DIVERGED_ERROR`] or more, is a run
    /// that diverged.
    pub fn measured(method: impl Into<String>, setting: f64, error: Option<f64>, wall_s: f64) -> Self {
        let error = error.filter(|e| *e < DIVERGED_ERROR);
        Self {
            method: method.into(),
            setting,
            error: error.unwrap_or(DIVERGED_ERROR),
            diverged: error.is_none(),
            wall_s,
        }
    }
}

impl StudyTable {
    /// The points of `method`, in the order they were run.
    pub fn of<'a>(&'a self, method: &'a str) -> impl Iterator<Item = &'a StudyPoint> + 'a {
        self.points.iter().filter(move |p| p.method == method)
    }
}

/// A study that can be run by name.
#[derive(Debug, Clone, Copy)]
pub struct Study {
    /// Name, as given to `snow-dem study NAME`.
    pub name: &'static str,
    /// What it compares, in one line.
    pub summary: &'static str,
    /// Runs it.
    pub run: fn(StudySize) -> Result<StudyTable, StudyError>,
}

/// Every study, in the order `snow-dem study --list` names them.
pub const STUDIES: &[Study] = &[
    Study {
        name: "collision-step",
        summary: "binary Walton–Braun collision: restitution and contact duration against the time step, velocity Verlet vs symplectic Euler",
        run: binary_collision,
    },
    Study {
        name: "cantilever-step",
        summary: "bonded cantilever of 11 grains under a tip force: tip deflection and rotation against Timoshenko's closed form, against the time step, velocity Verlet vs symplectic Euler",
        run: cantilever,
    },
    Study {
        name: "compression-step",
        summary: "grown sample at 4e-2 1/s to 0.3 %: stress-strain curve against the time step as a fraction of the critical step, against a run at 0.1",
        run: compression_step,
    },
    Study {
        name: "rotation",
        summary: "spinning bonded pair: energy drift and orientation error over a revolution against the time step, velocity Verlet vs symplectic Euler",
        run: rotation,
    },
    Study {
        name: "creep-update",
        summary: "creeping bond held at fixed strain: relaxed stress against the step, backward vs forward Euler, across the explicit limit 2 τ_r",
        run: creep_update,
    },
    Study {
        name: "time-scale",
        summary: "grown sample at 4e-2 1/s to 0.3 %: stress-strain curve against time scaling S and density scaling D, against a run at S = D = 1",
        run: time_scale,
    },
    Study {
        name: "slow-laws",
        summary: "grown sample at 4.6e-5 and 4e-2 1/s to 0.3 %: stress-strain curve against the steps k between two looks at creep, sintering and bond formation, against k = 1",
        run: slow_laws,
    },
    Study {
        name: "resolution",
        summary: "grown samples 10 to 40 grains across at 4e-2 1/s to 0.3 %: peak stress against the widest sample",
        run: resolution,
    },
];

/// Why a study did not run or was not written.
#[derive(Debug, Error)]
pub enum StudyError {
    /// No study has this name.
    #[error("unknown study {given:?}; the studies are {}", STUDIES.iter().map(|s| s.name).collect::<Vec<_>>().join(", "))]
    Unknown {
        /// The name given.
        given: String,
    },
    /// A scene of the study could not be set up.
    #[error("study {study}: {reason}")]
    Scene {
        /// The study.
        study: &'static str,
        /// What went wrong.
        reason: String,
    },
    /// The output could not be written.
    #[error("{}: {reason}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// The chart could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// The study called `name`.
pub fn find(name: &str) -> Result<&'static Study, StudyError> {
    STUDIES
        .iter()
        .find(|s| s.name == name)
        .ok_or_else(|| StudyError::Unknown { given: name.into() })
}

/// Relative error of `measured` against `exact`, or `None` if the
/// measurement is not finite.
pub(crate) fn relative_error(measured: f64, exact: f64) -> Option<f64> {
    measured.is_finite().then(|| ((measured - exact) / exact).abs())
}

/// Runs `once` at least `min_reps` times and until `min_seconds` of wall
/// time have passed; returns its last result and the mean wall time of
/// one run, s.
pub(crate) fn timed<T>(min_reps: u32, min_seconds: f64, mut once: impl FnMut() -> T) -> (T, f64) {
    let started = Instant::now();
    let mut reps = 0u32;
    loop {
        let out = once();
        reps += 1;
        let elapsed = started.elapsed().as_secs_f64();
        if reps >= min_reps && elapsed >= min_seconds {
            return (out, elapsed / f64::from(reps));
        }
    }
}

/// A scheme a study compares: its name and how to make it.
type Scheme = (&'static str, fn() -> Box<dyn Integrator>);

/// Velocity Verlet and symplectic Euler, the schemes the time-step
/// studies compare.
fn integrators() -> [Scheme; 2] {
    [
        ("velocity Verlet", || Box::new(VelocityVerlet::new())),
        ("symplectic Euler", || Box::new(SymplecticEuler::new())),
    ]
}

/// A time-step study: `once(integrator, fraction)` runs the scene with
/// each scheme of [`integrators`] at each `fraction` of the critical step
/// and gives the errors of its two `quantities` (`None`: diverged), timed
/// as [`timing`] says for `size`. One curve per scheme and quantity,
/// named `"scheme: quantity"`, sorted by name.
pub(crate) fn integrator_sweep(
    size: StudySize,
    fractions: &[f64],
    quantities: [&str; 2],
    once: impl Fn(Box<dyn Integrator>, f64) -> Result<[Option<f64>; 2], StudyError>,
) -> Result<Vec<StudyPoint>, StudyError> {
    let (reps, seconds) = timing(size);
    let mut points = Vec::new();
    for (scheme, integrator) in integrators() {
        for &f in fractions {
            let (errors, wall_s) = timed(reps, seconds, || once(integrator(), f));
            for (quantity, error) in quantities.iter().zip(errors?) {
                points.push(StudyPoint::measured(format!("{scheme}: {quantity}"), f, error, wall_s));
            }
        }
    }
    points.sort_by(|a, b| a.method.cmp(&b.method));
    Ok(points)
}

/// The repetitions and least wall time of each point for a study of
/// `size`: (1, 0 s) reduced, (3, 0.05 s) full.
pub(crate) fn timing(size: StudySize) -> (u32, f64) {
    match size {
        StudySize::Full => (3, 0.05),
        StudySize::Reduced => (1, 0.0),
    }
}

/// Writes `table` into `dir` (created if missing): `study.csv` with one
/// row per run (method, setting, relative error, diverged, wall seconds
/// of one run) and the chart `study.svg`/`study.png`.
pub fn write(table: &StudyTable, dir: &Path) -> Result<(), StudyError> {
    let failed = |path: &Path, e: &dyn std::fmt::Display| StudyError::Write {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(|e| failed(dir, &e))?;
    let csv = dir.join("study.csv");
    let mut text = format!("method,{},relative_error,diverged,wall_s\n", table.setting_column);
    for p in &table.points {
        text.push_str(&format!(
            "{},{:e},{:e},{},{:e}\n",
            p.method, p.setting, p.error, p.diverged, p.wall_s
        ));
    }
    std::fs::write(&csv, text).map_err(|e| failed(&csv, &e))?;
    let mut methods: Vec<&str> = table.points.iter().map(|p| p.method.as_str()).collect();
    methods.dedup();
    let curves: Vec<Curve<'_>> = methods
        .iter()
        .map(|&m| {
            // a reference run has no error to draw
            let drawn = table.of(m).filter(|p| p.error > 0.0);
            (m, drawn.map(|p| (p.wall_s.log10(), p.error.log10())).collect())
        })
        .collect();
    let title = format!("{}: {}", table.name, table.error);
    let figure = Figure {
        title: &title,
        x_label: "log10 wall time of one run (s)",
        y_label: "log10 relative error",
        markers: true,
    };
    write_svg(&dir.join("study.svg"), &figure, &curves)?;
    write_png(&dir.join("study.png"), &figure, &curves)?;
    Ok(())
}

//! `snow-dem compress` and `snow-dem sweep`: the unconfined compression
//! experiment from the command line.

use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use snow_dem::lab::advisor::Advice;
use snow_dem::lab::laws::{LawBundle, LawRegistry, CALIBRATED_NECK_STRENGTH};
use snow_dem::lab::output::{write_bonds_vtk, write_stress_strain_png, write_stress_strain_svg, write_vtk, CsvSeries};
use snow_dem::lab::rig::compression::{
    prepare, record_count, run_resumable, time_scale_for, CompressionCheckpoint, CompressionError, CompressionRecord,
    CompressionResult, CompressionSpec, ObserverError, OnInertia, Rig, Sintering, TimeScale, RECORD_COLUMNS,
};

use crate::checkpointing::{
    catch_interrupt, read_checkpoint, CheckpointArgs, Checkpointer, Interrupted, RunCommand, CHECKPOINT_FILE,
    COMMAND_FILE,
};
use snow_dem::lab::sample::{Generator, GrainSizes, SampleSpec};

type Error = Box<dyn std::error::Error>;

/// Input refused before a run starts: nothing has been written. The
/// command exits with code 2 (a run that fails later exits with 1).
#[derive(Debug)]
pub struct Refused(pub String);

impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Refused {}

/// `e` as refused input.
pub fn refused(e: impl std::fmt::Display) -> Error {
    Box::new(Refused(e.to_string()))
}

/// Memory a grain of a compression needs at most, bytes: the 2,000- and
/// 8,000-grain samples of the default snow differ by 0.64 kB a grain in
/// peak resident memory; this bounds it with the generator's and the
/// writers' buffers.
const BYTES_PER_GRAIN: u64 = 2048;

/// Refuses `grains` whose estimated memory ([`BYTES_PER_GRAIN`] each)
/// exceeds the machine's (`MemTotal` of /proc/meminfo; not checked where
/// that cannot be read).
fn check_memory(grains: usize) -> Result<(), Error> {
    let total_kib = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
        text.lines()
            .find(|l| l.starts_with("MemTotal:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<u64>().ok())
    });
    if let Some(kib) = total_kib {
        let most = kib * 1024 / BYTES_PER_GRAIN;
        if grains as u64 > most {
            return Err(format!(
                "--grains = {grains}: needs about {:.1} GiB ({BYTES_PER_GRAIN} bytes a grain), more than this machine's \
                 {:.1} GiB; valid range [10, {most}]",
                grains as f64 * BYTES_PER_GRAIN as f64 / f64::from(1u32 << 30),
                kib as f64 / f64::from(1u32 << 20)
            )
            .into());
        }
    }
    Ok(())
}

/// Files a compression writes into its folder: a run that starts removes
/// them first, so that the folder never holds a mix of two runs.
const RUN_FILES: [&str; 7] = [
    CHECKPOINT_FILE,
    "stress_strain.csv",
    "stress_strain.svg",
    "stress_strain.png",
    "summary.json",
    "advice.json",
    "vtk",
];

/// Removes an earlier run's files ([`RUN_FILES`]) from `out`.
fn clear_run_files(out: &Path) -> Result<(), Error> {
    for name in RUN_FILES {
        let path = out.join(name);
        let removed = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else if path.exists() {
            std::fs::remove_file(&path)
        } else {
            Ok(())
        };
        removed.map_err(|e| format!("cannot remove the earlier run's {}: {e}", path.display()))?;
    }
    Ok(())
}

/// Settings of a compression test (flags, or keys of a `--scene` TOML file,
/// whose `[contact.*]` and `[bond.*]` tables name laws: see
/// `snow_dem::lab::laws`).
#[derive(Args, Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Settings {
    /// Physical axial strain rate, 1/s.
    #[arg(long, default_value_t = 4e-2, allow_hyphen_values = true)]
    pub strain_rate: f64,
    /// Temperature, °C.
    #[arg(long, default_value_t = -2.0, allow_hyphen_values = true)]
    pub temperature: f64,
    /// Bulk density of the snow, kg/m³.
    #[arg(long, default_value_t = 408.0, allow_hyphen_values = true)]
    pub density: f64,
    /// Grain radii: `mono`, `uniform:S` (radius r (1 ± S)) or `lognormal:SIGMA` (ln r normal, truncated at 2 SIGMA).
    #[arg(long, default_value = "mono")]
    pub grain_sizes: String,
    /// Mean bonds per grain N_b (4.5: the band cohesive deposition reaches at 408 kg/m³).
    #[arg(long, default_value_t = 4.5, allow_hyphen_values = true)]
    pub bonds_per_grain: f64,
    /// Bond-to-grain radius ratio r_b/r_g.
    #[arg(long, default_value_t = 0.3, allow_hyphen_values = true)]
    pub bond_ratio: f64,
    /// Number of grains (sets the size of a cylinder with H = 2 D).
    #[arg(long, default_value_t = 2000)]
    pub grains: usize,
    /// Grain radius, m.
    #[arg(long, default_value_t = 0.5e-3, allow_hyphen_values = true)]
    pub grain_radius: f64,
    /// Axial strain at which the test ends.
    #[arg(long, default_value_t = 0.05, allow_hyphen_values = true)]
    pub final_strain: f64,
    /// Time-scaling factor S, `auto` (the largest S keeping the inertial number at half its limit at the
    /// reference stress of 1 kPa), or `adaptive` (`auto` at the start, then raised with the running peak
    /// stress so that the inertial number stays at half its limit).
    #[arg(long, default_value = "auto")]
    pub time_scale: String,
    /// Largest inertial number allowed.
    #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true)]
    pub inertial_limit: f64,
    /// What to do above the inertial limit: `stop` or `warn`.
    #[arg(long, default_value = "stop")]
    pub on_inertia: OnInertia,
    /// Sintering age of the sample at rest before the test, s.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub age: f64,
    /// Bond tensile and shear strength, Pa (default: the calibrated neck strength, docs/calibration.md;
    /// 1.1e6 is the laboratory strength of ice).
    #[arg(long, default_value_t = CALIBRATED_NECK_STRENGTH, allow_hyphen_values = true)]
    pub bond_strength: f64,
    /// Neck length over bond radius (a neck between rigid arms); 0: the neck spans the centre distance.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub neck_length: f64,
    /// Thickness of the grain layers frozen to the platens, in grain diameters (0: plain walls).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub platen_layer: f64,
    /// Enhancement factor on Glen's rate factor A (1: Cuffey & Paterson's ice); for sensitivity studies.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub creep_enhancement: f64,
    /// Neck growth: `none`, `free` (Hobbs–Mason sintering) or `pressure` (free and pressure sintering).
    #[arg(long, default_value = "free")]
    pub sintering: Sintering,
    /// Contact time after which touching grains freeze into a bond, s of physical time (0: no new bonds).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub formation_time: f64,
    /// New bonds sinter from first touch: a new neck is its contact radius grown by the sintering law over the
    /// contact time (`SinteredContact`), not the bare contact radius.
    #[arg(long)]
    pub formation_sinters: bool,
    /// Density scaling f >= 1: grain masses times f^2 (time step times f, inertial number times f).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub density_scaling: f64,
    /// Time step as a fraction of the critical step of the stiffest single spring, in (0, 1].
    #[arg(long, default_value_t = snow_dem::lab::rig::compression::TIME_STEP_SAFETY, allow_hyphen_values = true)]
    pub time_step_safety: f64,
    /// Steps between two looks at the slow laws (creep, sintering, bond formation), >= 1.
    #[arg(long, default_value_t = 1)]
    pub slow_law_interval: u64,
    /// Seed of the sample.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Sample generator: `lattice` (occupied FCC sites) or `deposition` (cohesive ballistic deposition with
    /// rolling, rule searched from --density and --bonds-per-grain, necks sintered at rest to --bond-ratio).
    #[arg(long, default_value = "deposition")]
    pub generator: String,
    /// Strains at which VTK snapshots are written (comma separated; default: 5 evenly spaced).
    #[arg(long, value_delimiter = ',')]
    pub vtk_strains: Vec<f64>,
    /// Rows of the stress–strain series (0: one per 2e-5 of strain, at least 200).
    #[arg(long, default_value_t = 0)]
    pub records: usize,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Contact laws of a scene file (`[contact.normal]`, `[contact.tangential]`).
    #[arg(skip)]
    pub contact: Option<toml::Table>,
    /// Bond laws of a scene file (`[bond.law]`, `[bond.creep]`, `[bond.sintering]`, `[bond.rupture]`,
    /// `[bond.formation]`).
    #[arg(skip)]
    pub bond: Option<toml::Table>,
}

/// Settings of the snow laws and the law section that replaces the law
/// they set: a scene file may not give both.
const LAW_SETTINGS: [(&str, &str, &str); 6] = [
    ("bond_strength", "bond", "rupture"),
    ("neck_length", "bond", "law"),
    ("creep_enhancement", "bond", "creep"),
    ("sintering", "bond", "sintering"),
    ("formation_time", "bond", "formation"),
    ("formation_sinters", "bond", "formation"),
];

impl Default for Settings {
    fn default() -> Self {
        use clap::Parser;
        #[derive(Parser)]
        struct Defaults {
            #[command(flatten)]
            s: Settings,
        }
        match Defaults::try_parse_from(["defaults"]) {
            Ok(d) => d.s,
            // every flag has a default
            Err(e) => unreachable!("settings without defaults: {e}"),
        }
    }
}

impl Settings {
    /// Reads settings from a TOML file (missing keys keep their defaults).
    pub fn from_file(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let settings: Settings = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let keys: toml::Table = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        for (key, group, section) in LAW_SETTINGS {
            let given = keys
                .get(group)
                .and_then(|g| g.as_table())
                .is_some_and(|g| g.contains_key(section));
            if given && keys.contains_key(key) {
                return Err(format!(
                    "{}: `{key}` sets the default law that [{group}.{section}] replaces; give it in [{group}.{section}] \
                     instead",
                    path.display()
                )
                .into());
            }
        }
        Ok(settings)
    }

    /// The laws of the test: the snow laws of `spec`, with the pieces the
    /// scene's law sections name replaced.
    pub fn laws(&self, spec: &CompressionSpec) -> Result<LawBundle, Error> {
        let mut scene = toml::Table::new();
        for (key, table) in [("contact", &self.contact), ("bond", &self.bond)] {
            if let Some(t) = table {
                scene.insert(key.into(), toml::Value::Table(t.clone()));
            }
        }
        Ok(LawRegistry::new().bundle(&scene, spec.snow_laws().bundle()?)?)
    }

    /// The experiment these settings describe.
    pub fn spec(&self) -> Result<CompressionSpec, Error> {
        if self.grains < 10 {
            return Err(format!("--grains = {} must be at least 10", self.grains).into());
        }
        check_memory(self.grains)?;
        let time_scale = match self.time_scale.trim() {
            "auto" => TimeScale::Auto,
            "adaptive" => TimeScale::Adaptive,
            s => {
                let v: f64 = s
                    .parse()
                    .map_err(|_| format!("--time-scale = {s:?}: expected `auto`, `adaptive` or a number >= 1"))?;
                if !(v.is_finite() && v >= 1.0) {
                    return Err(format!("--time-scale = {v}: valid range [1, inf), `auto` or `adaptive`").into());
                }
                TimeScale::Fixed(v)
            }
        };
        let sizes = parse_sizes(&self.grain_sizes)?;
        // a cylinder with H = 2 D (aspect ratio of the laboratory rigs)
        // holding the grains at the density
        let solid = self.density / snow_dem::core::Material::ICE.density;
        // mean grain volume: E[(r/r_median)³] of the distribution
        let cube = match sizes {
            GrainSizes::Monodisperse => 1.0,
            GrainSizes::Uniform { spread } => 1.0 + spread * spread,
            GrainSizes::LogNormal { sigma } => (4.5 * sigma * sigma).exp(),
        };
        let grain_volume = cube * 4.0 / 3.0 * std::f64::consts::PI * self.grain_radius.powi(3);
        let volume = self.grains as f64 * grain_volume / solid;
        let diameter = (2.0 * volume / std::f64::consts::PI).cbrt();
        Ok(CompressionSpec {
            sample: SampleSpec {
                diameter,
                height: 2.0 * diameter,
                density: self.density,
                grain_radius: self.grain_radius,
                sizes,
                bonds_per_grain: self.bonds_per_grain,
                bond_ratio: self.bond_ratio,
                seed: self.seed,
                generator: parse_generator(&self.generator)?,
            },
            strain_rate: self.strain_rate,
            temperature_celsius: self.temperature,
            final_strain: self.final_strain,
            time_scale,
            inertial_limit: self.inertial_limit,
            on_inertia: self.on_inertia,
            age: self.age,
            bond_strength: self.bond_strength,
            neck_length: self.neck_length,
            platen_layer: self.platen_layer,
            creep_enhancement: self.creep_enhancement,
            density_scaling: self.density_scaling,
            time_step_safety: self.time_step_safety,
            slow_law_interval: self.slow_law_interval,
            sintering: self.sintering,
            formation_time: self.formation_time,
            formation_sinters: self.formation_sinters,
            threads: self.threads,
            records: self.records,
            ..CompressionSpec::default()
        })
    }
}

/// Arguments of `snow-dem compress`.
#[derive(Args, Debug)]
pub struct CompressArgs {
    #[command(flatten)]
    settings: Settings,
    /// Take the settings from this TOML file instead (keys as the flags, with underscores).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "results/compress")]
    out: PathBuf,
    #[command(flatten)]
    advice: AdviceArgs,
    #[command(flatten)]
    checkpoint: CheckpointArgs,
}

/// The model advisor's flags of `compress` and `sweep`.
#[derive(Args, Debug, Clone, Copy)]
pub struct AdviceArgs {
    /// Run the cheapest model the model advisor finds (slow laws whose predicted effect stays under
    /// --advise-tolerance switched off, the largest time step and slow-law interval within it); prints what it
    /// switched off and set and why, and writes advice.json beside each summary.
    #[arg(long)]
    advise: bool,
    /// Largest relative change of the peak or plateau stress that the advisor may accept, in (0, 1].
    #[arg(long, default_value_t = snow_dem::lab::advisor::DEFAULT_TOLERANCE, allow_hyphen_values = true)]
    advise_tolerance: f64,
}

impl AdviceArgs {
    /// The advisor's tolerance, if asked for.
    fn tolerance(self) -> Option<f64> {
        self.advise.then_some(self.advise_tolerance)
    }
}

/// Arguments of `snow-dem sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    settings: Settings,
    /// Take the settings from this TOML file instead (keys as the flags, with underscores; the strain rate is
    /// the sweep's).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Strain rates, 1/s (comma separated; default: seven, log-spaced from 1e-6 to 1e-1).
    #[arg(long, value_delimiter = ',', default_values_t = default_rates())]
    rates: Vec<f64>,
    /// Output folder (one subfolder per rate and the comparison plot).
    #[arg(long, default_value = "results/sweep")]
    out: PathBuf,
    #[command(flatten)]
    advice: AdviceArgs,
    #[command(flatten)]
    checkpoint: CheckpointArgs,
}

/// Reads `mono`, `uniform:S` or `lognormal:SIGMA`.
fn parse_sizes(text: &str) -> Result<GrainSizes, Error> {
    let bad = || format!("--grain-sizes = {text:?}: expected `mono`, `uniform:S` or `lognormal:SIGMA`");
    let (kind, value) = match text.trim().split_once(':') {
        Some((k, v)) => (k, Some(v.parse::<f64>().map_err(|_| bad())?)),
        None => (text.trim(), None),
    };
    match (kind, value) {
        ("mono", None) => Ok(GrainSizes::Monodisperse),
        ("uniform", Some(spread)) => Ok(GrainSizes::Uniform { spread }),
        ("lognormal", Some(sigma)) => Ok(GrainSizes::LogNormal { sigma }),
        _ => Err(bad().into()),
    }
}

/// Reads `lattice` or `deposition`.
fn parse_generator(text: &str) -> Result<Generator, Error> {
    match text.trim() {
        "lattice" => Ok(Generator::Lattice),
        "deposition" => Ok(Generator::deposition()),
        _ => Err(format!("--generator = {text:?}: expected `lattice` or `deposition`").into()),
    }
}

/// Seven strain rates log-spaced from 1e-6 to 1e-1 1/s.
fn default_rates() -> Vec<f64> {
    (0..7).map(|k| 10f64.powf(-6.0 + 5.0 * k as f64 / 6.0)).collect()
}

fn points(records: &[CompressionRecord]) -> Vec<(f64, f64)> {
    std::iter::once((0.0, 0.0))
        .chain(records.iter().map(|r| (r.strain, r.stress_pa)))
        .collect()
}

/// The command line's message for a failed test: the library's, with the
/// flag that lets a too fast test go on.
fn test_error(e: CompressionError) -> Error {
    match e {
        CompressionError::Inertia { .. } => format!("{e} (or --on-inertia warn to go on)").into(),
        other => other.into(),
    }
}

/// The observer of a test into `out`: the CSV row of every record, VTK
/// snapshots at the strains `snapshots` from the `next`-th on, and the
/// progress bar.
fn writer<'a>(
    out: &'a Path,
    csv: &'a mut CsvSeries,
    (snapshots, mut next): (Vec<f64>, usize),
    bar: &'a ProgressBar,
) -> impl FnMut(&Rig, &CompressionRecord) -> Result<(), ObserverError> + 'a {
    move |rig, r| {
        let sim = &rig.sim;
        csv.row(&r.values()).map_err(|e| format!("stress_strain.csv: {e}"))?;
        while next < snapshots.len() && reached(r.strain, snapshots[next]) {
            let grains = out.join(format!("vtk/grains_{next:03}.vtk"));
            write_vtk(sim, &grains).map_err(|e| format!("{}: {e}", grains.display()))?;
            let bonds = out.join(format!("vtk/bonds_{next:03}.vtk"));
            write_bonds_vtk(sim, &bonds).map_err(|e| format!("{}: {e}", bonds.display()))?;
            next += 1;
        }
        bar.set_message(format!(
            "strain {:.4}, stress {:.3e} Pa, I {:.1e}",
            r.strain, r.stress_pa, r.inertial_number
        ));
        bar.inc(1);
        Ok(())
    }
}

/// A test whose every input has been checked: its spec (advised, if
/// asked), the advice and the laws.
struct Plan {
    spec: CompressionSpec,
    advice: Option<Advice>,
    laws: LawBundle,
}

impl Plan {
    /// The plan of `settings`, advised at tolerance `advise` if given;
    /// anything wrong is [`Refused`].
    fn of(settings: &Settings, advise: Option<f64>) -> Result<Self, Error> {
        let mut spec = settings.spec().map_err(refused)?;
        let advice = match advise {
            Some(tolerance) => {
                let advice = snow_dem::lab::advisor::advise(&spec, tolerance).map_err(refused)?;
                spec = advice.spec.clone();
                Some(advice)
            }
            None => None,
        };
        let laws = settings.laws(&spec).map_err(refused)?;
        Ok(Self { spec, advice, laws })
    }

    /// The rig of the plan, built at rest; a scene that cannot be built is
    /// [`Refused`].
    fn prepare(&self) -> Result<Rig, Error> {
        prepare(&self.spec, &self.laws).map_err(refused)
    }
}

/// Runs the test of `command` into `out`: everything that can refuse it
/// before anything is written; when `resume`d, from the checkpoint in `out`
/// if it holds one.
fn compress_into(command: &RunCommand, out: &Path, label: &str, resume: bool) -> Result<CompressionResult, Error> {
    let plan = Plan::of(&command.settings, command.advise_tolerance)?;
    let from = if resume { read_checkpoint(out)? } else { None };
    let rig = plan.prepare()?;
    if from.is_none() {
        // the command, for `resume`, replaces an earlier run's
        std::fs::create_dir_all(out)?;
        command.write(out)?;
    }
    let go_on = GoOn {
        every: command.checkpoint,
        from,
    };
    run_into(&command.settings, &plan, rig, out, label, go_on)
}

/// Where a test starts and when it saves its checkpoints.
struct GoOn {
    every: CheckpointArgs,
    /// The checkpoint it goes on from (`None`: its start).
    from: Option<CompressionCheckpoint>,
}

/// The snapshots at the strains `snapshots` that the records `done` have
/// passed.
fn snapshots_passed(snapshots: &[f64], done: &[CompressionRecord]) -> usize {
    let last = done.last().map_or(f64::NEG_INFINITY, |r| r.strain);
    snapshots.iter().take_while(|&&s| reached(last, s)).count()
}

/// Whether a record at `strain` has reached the snapshot at `snapshot`
/// (both strains, to within rounding): the one rule of the writer and of
/// a resumed test's count of snapshots written.
fn reached(strain: f64, snapshot: f64) -> bool {
    strain >= snapshot - 1e-12
}

/// Runs the test of `plan` on its prepared `rig` into `out` (with the
/// snapshots `settings` asks for), from its start (replacing an earlier
/// run's files) or from the checkpoint of `go_on` (rewriting the series up
/// to it), saving checkpoints as `go_on` says.
fn run_into(
    settings: &Settings,
    plan: &Plan,
    rig: Rig,
    out: &Path,
    label: &str,
    go_on: GoOn,
) -> Result<CompressionResult, Error> {
    let Plan { spec, advice, laws } = plan;
    if let Some(advice) = advice {
        print!("{label}: {advice}");
    }
    if go_on.from.is_none() {
        clear_run_files(out)?;
    }
    std::fs::create_dir_all(out.join("vtk"))?;
    let done = go_on.from.as_ref().map_or(&[][..], |c| c.records());
    announce(spec, label, done.len());
    let mut csv = CsvSeries::create(&out.join("stress_strain.csv"), &RECORD_COLUMNS)?;
    for r in done {
        csv.row(&r.values())?;
    }
    let snapshots: Vec<f64> = if settings.vtk_strains.is_empty() {
        (0..=4).map(|k| k as f64 / 4.0 * spec.final_strain).collect()
    } else {
        settings.vtk_strains.clone()
    };
    let passed = snapshots_passed(&snapshots, done);
    let bar = ProgressBar::new(record_count(spec) as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} records, {elapsed} elapsed, ETA {eta} {msg}")
            .map_err(|e| e.to_string())?,
    );
    bar.set_position(done.len() as u64);
    catch_interrupt();
    let mut saver = Checkpointer::new(out, go_on.every, go_on.from.as_ref().map_or(0, |c| c.step_count()));
    let mut write = writer(out, &mut csv, (snapshots, passed), &bar);
    let result = run_resumable(spec, laws, rig, go_on.from, &mut write, &mut |now| saver.offer(now));
    drop(write);
    let result = match result {
        Err(CompressionError::Observer(e)) if e.is::<Interrupted>() => {
            csv.flush()?;
            return Err(e);
        }
        other => other.map_err(test_error)?,
    };
    bar.finish();
    csv.flush()?;
    write_result(out, label, advice.as_ref(), &result)?;
    Ok(result)
}

/// Prints what the test of `spec` does, and from which record it goes on.
fn announce(spec: &CompressionSpec, label: &str, done: usize) {
    let scale = time_scale_for(spec);
    let adaptive = if spec.time_scale == TimeScale::Adaptive {
        " at the start, adaptive"
    } else {
        ""
    };
    let from = if done > 0 {
        format!(", going on from record {done}")
    } else {
        String::new()
    };
    println!(
        "{label}: strain rate {:e} 1/s at {} °C to strain {}, time scale S = {scale:.4e}{adaptive}{from}",
        spec.strain_rate, spec.temperature_celsius, spec.final_strain
    );
}

/// Writes the plots, the summary and the advice of a finished test into
/// `out` and prints what it found.
fn write_result(out: &Path, label: &str, advice: Option<&Advice>, result: &CompressionResult) -> Result<(), Error> {
    let curve = [(label, points(&result.records))];
    write_stress_strain_svg(&out.join("stress_strain.svg"), &curve)?;
    write_stress_strain_png(&out.join("stress_strain.png"), &curve)?;
    std::fs::write(out.join("summary.json"), serde_json::to_string_pretty(&result.summary)?)?;
    if let Some(advice) = advice {
        std::fs::write(out.join("advice.json"), serde_json::to_string_pretty(advice)?)?;
    }
    let s = &result.summary;
    println!(
        "{label}: peak {:.4e} Pa at strain {:.4}, plateau {:.4e} Pa, {} drops ({}), {} of {} bonds broken, S = {:.3e}, \
         max I = {:.2e}, {:.0} s; wrote {}",
        s.peak_stress_pa,
        s.strain_at_peak,
        s.plateau_stress_pa,
        s.stress_drops,
        s.regime,
        s.broken_bonds,
        s.bonds,
        s.time_scale,
        s.max_inertial_number,
        s.wall_time_s,
        out.display()
    );
    Ok(())
}

/// `snow-dem compress`.
pub fn compress(args: CompressArgs) -> Result<(), Error> {
    let settings = match &args.scene {
        Some(path) => Settings::from_file(path).map_err(refused)?,
        None => args.settings,
    };
    args.checkpoint.check()?;
    let command = RunCommand {
        command: "compress".into(),
        rates: Vec::new(),
        advise_tolerance: args.advice.tolerance(),
        checkpoint: args.checkpoint,
        settings,
    };
    compress_into(&command, &args.out, "compress", false).map(|_| ())
}

/// `snow-dem resume DIR`: goes on with the `compress` or `sweep` run in
/// DIR from its checkpoints, on `threads` worker threads if given.
pub fn resume(dir: &Path, threads: Option<usize>) -> Result<(), Error> {
    let mut command = RunCommand::read(dir)?;
    if let Some(t) = threads {
        command.settings.threads = t;
    }
    match command.command.as_str() {
        "compress" => compress_into(&command, dir, "compress", true).map(|_| ()),
        "sweep" => sweep_run(&command, dir, true),
        other => Err(refused(format!(
            "{}: command = {other:?}: valid commands `compress`, `sweep`",
            dir.join(COMMAND_FILE).display()
        ))),
    }
}

/// One row of the sweep table.
#[derive(serde::Serialize)]
struct SweepRow {
    strain_rate: f64,
    summary: snow_dem::lab::rig::compression::CompressionSummary,
}

/// A labelled stress–strain curve.
type LabelledCurve = (String, Vec<(f64, f64)>);

/// `snow-dem sweep`: one test per strain rate, the comparison plots, the
/// table of measures and the ductile–brittle transition.
pub fn sweep(args: SweepArgs) -> Result<(), Error> {
    if args.rates.is_empty() || args.rates.iter().any(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(refused(format!(
            "--rates = {:?}: give positive, finite strain rates, valid range (0, inf) 1/s",
            args.rates
        )));
    }
    let mut rates = args.rates.clone();
    rates.sort_by(|a, b| a.total_cmp(b));
    let settings = match &args.scene {
        Some(path) => Settings::from_file(path).map_err(refused)?,
        None => args.settings.clone(),
    };
    args.checkpoint.check()?;
    let command = RunCommand {
        command: "sweep".into(),
        rates,
        advise_tolerance: args.advice.tolerance(),
        checkpoint: args.checkpoint,
        settings,
    };
    sweep_run(&command, &args.out, false)
}

/// Runs the sweep of `command` into `out`; when `resume`d, each rate from
/// the checkpoint in its folder if it holds one (all read, and a damaged
/// one refused, before anything is written).
fn sweep_run(command: &RunCommand, out: &Path, resume: bool) -> Result<(), Error> {
    use snow_dem::lab::rig::compression::transition;
    let rates = &command.rates;
    let (plans, first) = check_sweep(&command.settings, rates, command.advise_tolerance)?;
    let mut froms = Vec::with_capacity(plans.len());
    for &rate in rates {
        froms.push(if resume {
            read_checkpoint(&rate_folder(out, rate))?
        } else {
            None
        });
    }
    std::fs::create_dir_all(out)?;
    if !resume {
        command.write(out)?;
    }
    let (curves, rows) = sweep_rates(&plans, first, out, command.checkpoint, froms)?;
    if rows.is_empty() {
        return Err("no rate of the sweep ran to its end".into());
    }
    let labelled: Vec<(&str, Vec<(f64, f64)>)> = curves.iter().map(|(l, p)| (l.as_str(), p.clone())).collect();
    write_stress_strain_svg(&out.join("stress_strain.svg"), &labelled)?;
    write_stress_strain_png(&out.join("stress_strain.png"), &labelled)?;
    plot_measures(out, &rows)?;
    write_sweep_table(&out.join("sweep.csv"), &rows)?;
    let found = transition(&rows.iter().map(|r| (r.strain_rate, &r.summary)).collect::<Vec<_>>());
    #[derive(serde::Serialize)]
    struct Sweep<'a> {
        transition: snow_dem::lab::rig::compression::Transition,
        runs: &'a [SweepRow],
    }
    std::fs::write(
        out.join("sweep.json"),
        serde_json::to_string_pretty(&Sweep {
            transition: found,
            runs: &rows,
        })?,
    )?;
    report_sweep(&rows, found, rates);
    println!("wrote {}", out.display());
    Ok(())
}

/// The folder of the rate `rate` (1/s) of a sweep into `out`.
fn rate_folder(out: &Path, rate: f64) -> PathBuf {
    out.join(format!("rate_{rate:.2e}"))
}

/// The settings of one rate of a sweep and their plan.
type RatePlan = (Settings, Plan);

/// The settings and plan of each rate of a sweep of `settings` at
/// `rates`, advised at tolerance `advise` if given, and the rig of the
/// first rate (the sample is the same at every rate): a sweep any of whose
/// rates is refused is refused before anything is written.
fn check_sweep(settings: &Settings, rates: &[f64], advise: Option<f64>) -> Result<(Vec<RatePlan>, Option<Rig>), Error> {
    let mut plans = Vec::with_capacity(rates.len());
    for &rate in rates {
        let at = Settings {
            strain_rate: rate,
            ..settings.clone()
        };
        let plan = Plan::of(&at, advise)?;
        plans.push((at, plan));
    }
    let first = plans.first().map(|(_, plan)| plan.prepare()).transpose()?;
    Ok((plans, first))
}

/// Runs the test of each rate's settings and plan into a subfolder of
/// `out`, the first on the rig `first` built for it, each from its start
/// or from its checkpoint in `froms`, saving checkpoints as `every` says:
/// the curves and the rows of the rates that ran to their end (a rate that
/// fails, too fast for quasi-statics or unstable, is reported and left
/// out; the others go on). Ctrl-C stops the sweep.
fn sweep_rates(
    plans: &[RatePlan],
    mut first: Option<Rig>,
    out: &Path,
    every: CheckpointArgs,
    froms: Vec<Option<CompressionCheckpoint>>,
) -> Result<(Vec<LabelledCurve>, Vec<SweepRow>), Error> {
    let mut curves = Vec::new();
    let mut rows = Vec::new();
    for ((settings, plan), from) in plans.iter().zip(froms) {
        let rate = settings.strain_rate;
        let label = format!("{rate:.1e} 1/s");
        let rig = match first.take() {
            Some(rig) => Ok(rig),
            None => plan.prepare(),
        };
        let go_on = GoOn { every, from };
        let result = match rig.and_then(|rig| run_into(settings, plan, rig, &rate_folder(out, rate), &label, go_on)) {
            Ok(r) => r,
            Err(mut e) if e.is::<Interrupted>() => {
                if let Some(stop) = e.downcast_mut::<Interrupted>() {
                    stop.run = out.to_path_buf();
                }
                return Err(e);
            }
            Err(e) => {
                eprintln!("{label}: left out of the sweep: {e}");
                continue;
            }
        };
        curves.push((label, points(&result.records)));
        rows.push(SweepRow {
            strain_rate: rate,
            summary: result.summary,
        });
    }
    Ok((curves, rows))
}

/// The plots of the sweep's measures against log10 ε̇ into `out`: a
/// labelled SVG and a bare PNG each.
fn plot_measures(out: &Path, rows: &[SweepRow]) -> Result<(), Error> {
    use snow_dem::lab::output::{write_png, write_svg, Figure};
    let against = |f: &dyn Fn(&SweepRow) -> f64| -> Vec<(f64, f64)> {
        rows.iter().map(|r| (r.strain_rate.log10(), f(r))).collect()
    };
    let plot = |name: &str, title: &str, y_label: &str, curves: &[(&str, Vec<(f64, f64)>)]| -> Result<(), Error> {
        let figure = Figure {
            title,
            x_label: "log10 strain rate (1/s)",
            y_label,
            markers: true,
        };
        write_svg(&out.join(format!("{name}.svg")), &figure, curves)?;
        write_png(&out.join(format!("{name}.png")), &figure, curves)?;
        Ok(())
    };
    plot(
        "strength_vs_rate",
        "strength against strain rate",
        "stress (kPa)",
        &[
            ("peak stress", against(&|r| r.summary.peak_stress_pa / 1e3)),
            ("plateau stress", against(&|r| r.summary.plateau_stress_pa / 1e3)),
        ],
    )?;
    plot(
        "brittleness_vs_rate",
        "brittleness against strain rate",
        "count, percent",
        &[
            (
                "fracture drops (deeper than 10 % of the running peak, bonds breaking)",
                against(&|r| r.summary.stress_drops as f64),
            ),
            (
                "deepest drop (% of the running peak)",
                against(&|r| 100.0 * r.summary.deepest_drop),
            ),
        ],
    )
}

/// The table of the sweep's measures, one row per rate.
fn write_sweep_table(path: &Path, rows: &[SweepRow]) -> Result<(), Error> {
    use snow_dem::lab::rig::compression::Regime;
    let mut table = CsvSeries::create(
        path,
        &[
            "strain_rate",
            "time_scale",
            "peak_stress_pa",
            "strain_at_peak",
            "plateau_stress_pa",
            "stress_drops",
            "deepest_drop",
            "deepest_drop_after_yield",
            "broken_fraction",
            "brittle",
            "max_inertial_number",
            "wall_time_s",
        ],
    )?;
    for r in rows {
        let s = &r.summary;
        table.row(&[
            r.strain_rate,
            s.time_scale,
            s.peak_stress_pa,
            s.strain_at_peak,
            s.plateau_stress_pa,
            s.stress_drops as f64,
            s.deepest_drop,
            s.deepest_drop_after_yield,
            s.broken_fraction,
            f64::from(u8::from(s.regime == Regime::Brittle)),
            s.max_inertial_number,
            s.wall_time_s,
        ])?;
    }
    table.flush()?;
    Ok(())
}

/// Prints each rate's regime and the transition found.
fn report_sweep(rows: &[SweepRow], found: snow_dem::lab::rig::compression::Transition, rates: &[f64]) {
    use snow_dem::lab::rig::compression::Transition;
    for r in rows {
        println!(
            "{:9.2e} 1/s: {} ({} drops > 10 %, deepest {:.0} %), peak {:.3e} Pa at {:.4}",
            r.strain_rate,
            r.summary.regime,
            r.summary.stress_drops,
            100.0 * r.summary.deepest_drop,
            r.summary.peak_stress_pa,
            r.summary.strain_at_peak
        );
    }
    match found {
        Transition::Between {
            ductile,
            brittle,
            estimate,
        } => println!(
            "ductile-brittle transition between {ductile:.2e} and {brittle:.2e} 1/s, at about {estimate:.2e} 1/s"
        ),
        Transition::BelowSlowest => println!("every rate brittle: the transition lies below {:.2e} 1/s", rates[0]),
        Transition::AboveFastest => println!(
            "every rate ductile: the transition lies above {:.2e} 1/s",
            rates[rates.len() - 1]
        ),
        Transition::NotMonotone => println!("brittle and ductile rates interleave: no single transition"),
    }
}

/// Arguments of `snow-dem plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// A curve: LABEL=PATH of a stress_strain.csv (repeat for more curves).
    #[arg(long = "curve", required = true)]
    curves: Vec<String>,
    /// Plot only up to this strain.
    #[arg(long)]
    max_strain: Option<f64>,
    /// Output SVG file (a PNG is written next to it).
    #[arg(long)]
    out: PathBuf,
}

/// Reads the (strain, stress_pa) columns of a stress–strain CSV.
fn read_curve(path: &Path, max_strain: f64) -> Result<Vec<(f64, f64)>, Error> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let header = reader
        .headers()
        .map_err(|e| format!("{}: {e}", path.display()))?
        .clone();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("{}: no column `{name}`", path.display()))
    };
    let (x, y) = (column("strain")?, column("stress_pa")?);
    let mut points = vec![(0.0, 0.0)];
    for (line, row) in reader.records().enumerate() {
        let row = row.map_err(|e| format!("{}: {e}", path.display()))?;
        let value = |k: usize| -> Result<f64, Error> {
            row.get(k)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| format!("{}: row {}: not a number in column {k}", path.display(), line + 2).into())
        };
        let p = (value(x)?, value(y)?);
        if p.0 <= max_strain {
            points.push(p);
        }
    }
    Ok(points)
}

/// `snow-dem plot`: stress–strain curves of earlier runs in one figure.
pub fn plot(args: PlotArgs) -> Result<(), Error> {
    let max = args.max_strain.unwrap_or(f64::INFINITY);
    let mut curves = Vec::new();
    for c in &args.curves {
        let (label, path) = c
            .split_once('=')
            .ok_or_else(|| format!("--curve {c:?}: expected LABEL=PATH"))?;
        curves.push((label.to_string(), read_curve(Path::new(path), max)?));
    }
    let labelled: Vec<(&str, Vec<(f64, f64)>)> = curves.iter().map(|(l, p)| (l.as_str(), p.clone())).collect();
    write_stress_strain_svg(&args.out, &labelled)?;
    write_stress_strain_png(&args.out.with_extension("png"), &labelled)?;
    println!("wrote {}", args.out.display());
    Ok(())
}

//! A soak test of checkpointing: a large slow compression checkpointed
//! every minute for ten minutes.
//!
//! ```text
//! cargo run --release --example soak -- --minutes 10 --grains 20000 --every 60
//! ```
//!
//! The default snow (grown, 408 kg/m³, N_b 4.5, calibrated necks) at
//! 4.6e-5 1/s, with creep, sintering and bond formation, on all cores.
//! Every `--every` seconds of wall-clock time it writes the checkpoint
//! (atomically, [`snow_dem::lab::checkpoint::write`]) into `--out`, reads
//! it back and checks that it holds every record taken so far, bit for
//! bit, and the step count; it prints one line per checkpoint with the
//! resident memory (VmRSS) and its peak (VmHWM) from /proc/self/status.
//! After `--minutes` it takes three records more, then resumes a rig built
//! anew from the last checkpoint and checks that the same three records
//! come out bitwise. Memory is flat when VmRSS stays level from the second
//! checkpoint on. docs/reliability.md quotes a run.

use std::path::PathBuf;
use std::time::Instant;

use snow_dem::lab::checkpoint;
use snow_dem::lab::laws::CALIBRATED_NECK_STRENGTH;
use snow_dem::lab::rig::compression::{
    prepare, run_resumable, CompressionCheckpoint, CompressionError, CompressionRecord, CompressionSpec, ObserverError,
    OnInertia, Resumable,
};
use snow_dem::lab::sample::{Generator, SampleSpec};

type Error = Box<dyn std::error::Error>;

/// The `save` callback of [`run_resumable`].
type Save<'a> = dyn FnMut(&Resumable<'_>) -> Result<(), ObserverError> + 'a;

/// The end of the soak, returned by the `save` callback to stop the test.
#[derive(Debug)]
struct Stop;

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("end of the soak")
    }
}

impl std::error::Error for Stop {}

/// `--name value` of the command line, or `default`.
fn flag(name: &str, default: f64) -> Result<f64, Error> {
    let args: Vec<String> = std::env::args().collect();
    match args.iter().position(|a| a == name) {
        Some(k) => {
            let value = args.get(k + 1).ok_or(format!("{name} needs a value"))?;
            Ok(value.parse().map_err(|_| format!("{name} = {value:?}: not a number"))?)
        }
        None => Ok(default),
    }
}

/// VmRSS and VmHWM of this process, MiB.
fn memory_mib() -> (f64, f64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<f64>().ok())
            .map_or(f64::NAN, |kib| kib / 1024.0)
    };
    (field("VmRSS:"), field("VmHWM:"))
}

/// The default snow sized for `grains` grains in a cylinder with H = 2 D.
fn spec(grains: f64) -> CompressionSpec {
    let r = 0.5e-3;
    let solid = 408.0 / snow_dem::core::Material::ICE.density;
    let volume = grains * 4.0 / 3.0 * std::f64::consts::PI * r * r * r / solid;
    let diameter = (2.0 * volume / std::f64::consts::PI).cbrt();
    CompressionSpec {
        sample: SampleSpec {
            diameter,
            height: 2.0 * diameter,
            generator: Generator::deposition(),
            bonds_per_grain: 4.5,
            ..SampleSpec::default()
        },
        strain_rate: 4.6e-5,
        bond_strength: CALIBRATED_NECK_STRENGTH,
        on_inertia: OnInertia::Warn,
        ..CompressionSpec::default()
    }
}

/// The bits of every value of `records`.
fn bits(records: &[CompressionRecord]) -> Vec<u64> {
    records.iter().flat_map(|r| r.values()).map(f64::to_bits).collect()
}

/// Runs `spec` from `from` (or its start) until `save` says stop; the
/// records it took.
fn soak(
    spec: &CompressionSpec,
    from: Option<CompressionCheckpoint>,
    save: &mut Save<'_>,
) -> Result<Vec<CompressionRecord>, Error> {
    let laws = spec.snow_laws().bundle()?;
    let rig = prepare(spec, &laws)?;
    let mut taken = Vec::new();
    let mut observe = |_: &_, r: &CompressionRecord| {
        taken.push(*r);
        Ok(())
    };
    match run_resumable(spec, &laws, rig, from, &mut observe, save) {
        Ok(_) => Ok(taken),
        Err(CompressionError::Observer(e)) if e.is::<Stop>() => Ok(taken),
        Err(e) => Err(e.into()),
    }
}

fn main() -> Result<(), Error> {
    let (minutes, grains, every) = (
        flag("--minutes", 10.0)?,
        flag("--grains", 20000.0)?,
        flag("--every", 60.0)?,
    );
    let out = PathBuf::from(
        std::env::args()
            .skip_while(|a| a != "--out")
            .nth(1)
            .unwrap_or("results/soak".into()),
    );
    std::fs::create_dir_all(&out)?;
    let path = out.join("checkpoint.bin");
    let spec = spec(grains);
    let started = Instant::now();
    let mut last = Instant::now();
    let mut tail: Option<usize> = None;
    let mut saves = 0;
    println!("checkpoint  wall_s  records  steps  rss_mib  peak_rss_mib  file_mib  write_read_ms");
    let mut save = |now: &Resumable<'_>| -> Result<(), ObserverError> {
        if let Some(left) = tail.as_mut() {
            *left -= 1;
            return if *left == 0 { Err(Box::new(Stop)) } else { Ok(()) };
        }
        if last.elapsed().as_secs_f64() < every {
            return Ok(());
        }
        let t = Instant::now();
        checkpoint::write(&path, &now.checkpoint())?;
        let back: CompressionCheckpoint = checkpoint::read(&path)?;
        if bits(back.records()) != bits(now.records()) || back.step_count() != now.step_count() {
            return Err("a checkpoint read back differs from the test".into());
        }
        let (rss, peak) = memory_mib();
        saves += 1;
        let size = std::fs::metadata(&path)?.len() as f64 / f64::from(1u32 << 20);
        println!(
            "{saves:10}  {:6.0}  {:7}  {:5}  {rss:7.1}  {peak:12.1}  {size:8.1}  {:13.0}",
            started.elapsed().as_secs_f64(),
            now.records().len(),
            now.step_count(),
            t.elapsed().as_secs_f64() * 1e3
        );
        last = Instant::now();
        if started.elapsed().as_secs_f64() >= minutes * 60.0 {
            tail = Some(3);
        }
        Ok(())
    };
    let first = soak(&spec, None, &mut save)?;
    let after: Vec<CompressionRecord> = first[first.len().saturating_sub(3)..].to_vec();
    let mut left = 3;
    let resumed = soak(&spec, Some(checkpoint::read(&path)?), &mut |_| {
        left -= 1;
        if left == 0 {
            Err(Box::new(Stop))
        } else {
            Ok(())
        }
    })?;
    let same = bits(&resumed) == bits(&after);
    println!(
        "{} records in {:.0} s; the 3 records after the last checkpoint, resumed on a rig built anew: {}",
        first.len(),
        started.elapsed().as_secs_f64(),
        if same { "bitwise the same" } else { "DIFFERENT" }
    );
    if same {
        Ok(())
    } else {
        Err("the resumed records differ".into())
    }
}

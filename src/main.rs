//! The `snow-dem` command line.
//!
//! `snow-dem compress` runs the unconfined compression experiment on a
//! snow sample and writes its stress–strain series, plots, VTK snapshots
//! and summary; `snow-dem sweep` runs it for several strain rates;
//! `snow-dem plot` draws the curves of earlier runs in one figure;
//! `snow-dem calibrate` fits at most two open parameters to cited
//! measurements (docs/calibration.md);
//! `snow-dem dead-load` holds a sample under a constant stress and
//! measures its compactive viscosity;
//! `snow-dem study` charts error against wall time for the methods of a
//! scene (docs/accuracy.md);
//! `snow-dem settle` drops a column of ice grains into a box under gravity
//! and writes the energy time series and VTK snapshots.

mod calibrate;
mod checkpointing;
mod compress;
mod dead_load;
mod study;

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};
use snow_dem::lab::output::{energy_row, write_vtk, CsvSeries, ENERGY_COLUMNS};
use snow_dem::lab::rig::settling::{self, SettlingSpec};

#[derive(Parser, Debug)]
#[command(name = "snow-dem", version, about = "Snow as bonded ice grains, simulated with DEM")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Unconfined compression of a snow sample.
    Compress(compress::CompressArgs),
    /// Unconfined compression at several strain rates, with a comparison plot.
    Sweep(compress::SweepArgs),
    /// Settle a column of ice grains in a box under gravity.
    Settle(SettleArgs),
    /// Stress–strain curves of earlier runs in one figure.
    Plot(compress::PlotArgs),
    /// Calibrate at most two open parameters against cited measurements, on reduced compression tests.
    Calibrate(calibrate::CalibrateArgs),
    /// Settlement of a snow sample under a constant axial stress: its compactive viscosity.
    DeadLoad(dead_load::DeadLoadArgs),
    /// A speed-against-accuracy study: error against wall time, one curve per method.
    Study(study::StudyArgs),
    /// Go on with the `compress` or `sweep` run in a folder from its checkpoints.
    Resume(ResumeArgs),
}

#[derive(Args, Debug)]
struct ResumeArgs {
    /// The run's folder (its --out).
    dir: PathBuf,
    /// Worker threads (default: the run's; the results do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args, Debug)]
struct SettleArgs {
    /// Number of grains.
    #[arg(long, default_value_t = 2000)]
    grains: usize,
    /// Grain radius, m.
    #[arg(long, default_value_t = 0.5e-3)]
    radius: f64,
    /// Simulated time, s.
    #[arg(long, default_value_t = 0.08)]
    duration: f64,
    /// Loading stiffness K1 of the Walton–Braun contact, N/m.
    #[arg(long, default_value_t = 1.0e5)]
    stiffness: f64,
    /// Restitution of the Walton–Braun contact.
    #[arg(long, default_value_t = 0.5)]
    restitution: f64,
    /// Friction coefficient.
    #[arg(long, default_value_t = 0.3)]
    friction: f64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Number of VTK snapshots.
    #[arg(long, default_value_t = 5)]
    snapshots: u64,
    /// Output folder.
    #[arg(long, default_value = "results/settle")]
    out: PathBuf,
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = run(cli) {
        eprintln!("error: {e}");
        // refused input exits like a refused flag (clap's 2), Ctrl-C with
        // 130 (the shell's 128 + SIGINT); a failed run with 1
        let code = if e.is::<compress::Refused>() {
            2
        } else if e.is::<checkpointing::Interrupted>() {
            130
        } else {
            1
        };
        std::process::exit(code);
    }
}

fn run(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    match cli.command {
        Command::Compress(args) => compress::compress(args),
        Command::Sweep(args) => compress::sweep(args),
        Command::Settle(args) => settle(args),
        Command::Plot(args) => compress::plot(args),
        Command::Calibrate(args) => calibrate::calibrate(args),
        Command::DeadLoad(args) => dead_load::dead_load(args),
        Command::Study(args) => study::study(args),
        Command::Resume(args) => compress::resume(&args.dir, args.threads),
    }
}

impl SettleArgs {
    /// The settling column these flags describe.
    fn spec(&self) -> SettlingSpec {
        SettlingSpec {
            grains: self.grains,
            radius: self.radius,
            duration: self.duration,
            stiffness: self.stiffness,
            restitution: self.restitution,
            friction: self.friction,
            threads: self.threads,
        }
    }
}

fn settle(args: SettleArgs) -> Result<(), Box<dyn std::error::Error>> {
    let spec = args.spec();
    let mut sim = settling::build(&spec)?;
    let duration = spec.duration;
    let SettleArgs {
        grains: count,
        radius,
        snapshots,
        out,
        ..
    } = args;
    let steps = spec.steps(&sim);
    println!(
        "settling {count} grains (r = {radius:e} m) for {duration} s: {steps} steps of {:.3e} s (critical {:.3e} s)",
        sim.dt(),
        sim.critical_dt()
    );
    std::fs::create_dir_all(out.join("vtk"))?;
    let mut series = CsvSeries::create(&out.join("energy.csv"), &ENERGY_COLUMNS)?;
    series.row(&energy_row(&sim))?;
    write_vtk(&sim, &out.join("vtk/grains_0000.vtk"))?;
    let samples = 200u64;
    let every = (steps / samples).max(1);
    let frame_every = (steps / snapshots.max(1)).max(1);
    let t0 = Instant::now();
    let mut frame = 0;
    let mut done = 0;
    while done < steps {
        let chunk = every.min(steps - done);
        let mut write_err = None;
        sim.run_observed(chunk, chunk, &mut |s| {
            series.row(&energy_row(s)).map_err(|e| {
                write_err = Some(e.to_string());
                "cannot write energy.csv".into()
            })
        })?;
        done += chunk;
        if done / frame_every > frame {
            frame = done / frame_every;
            write_vtk(&sim, &out.join(format!("vtk/grains_{frame:04}.vtk")))?;
            let e = sim.energies();
            let elapsed = t0.elapsed().as_secs_f64();
            println!(
                "{:5.1} %  t = {:.4} s  kinetic {:.3e} J  contacts/grain {:.2}  elapsed {:.0} s, ETA {:.0} s",
                100.0 * done as f64 / steps as f64,
                sim.time(),
                e.kinetic,
                sim.contacts_per_grain(),
                elapsed,
                elapsed * (steps - done) as f64 / done as f64
            );
        }
    }
    series.flush()?;
    let secs = t0.elapsed().as_secs_f64();
    println!(
        "done: {:.3e} particle-steps/s; wrote {} and {}",
        count as f64 * steps as f64 / secs,
        out.join("energy.csv").display(),
        out.join("vtk/").display()
    );
    Ok(())
}

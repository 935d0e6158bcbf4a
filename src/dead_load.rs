//! `snow-dem dead-load`: the settlement of a snow sample under a constant
//! axial stress, beside the compactive viscosities of the cited
//! settlement laws.

use std::path::{Path, PathBuf};

use clap::Args;
use snow_dem::lab::output::{write_png, write_svg, CsvSeries, Figure};
use snow_dem::lab::rig::dead_load::{dead_load_time_scale, run_dead_load, DeadLoadSpec, DEAD_LOAD_COLUMNS};

use crate::compress::Settings;

type Error = Box<dyn std::error::Error>;

/// Arguments of `snow-dem dead-load`.
#[derive(Args, Debug)]
pub struct DeadLoadArgs {
    /// The sample, its laws and the temperature (the compression flags; `--strain-rate` and
    /// `--final-strain` are not used, `--records` sets the rows, 0: 200).
    #[command(flatten)]
    settings: Settings,
    /// Axial stress of the load, Pa.
    #[arg(long, default_value_t = 1e3)]
    stress: f64,
    /// Physical duration of the test, s.
    #[arg(long, default_value_t = 86_400.0)]
    duration: f64,
    /// Steps over which the load rises from zero.
    #[arg(long, default_value_t = 4_000)]
    ramp_steps: u64,
    /// Take the sample settings from this TOML file instead (keys as the compression flags).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "results/dead-load")]
    out: PathBuf,
}

/// The figure of the settlement series.
const SETTLEMENT: Figure<'static> = Figure {
    title: "settlement under a dead load",
    x_label: "physical time (h)",
    y_label: "axial strain (%)",
    markers: false,
};

/// `snow-dem dead-load`.
pub fn dead_load(args: DeadLoadArgs) -> Result<(), Error> {
    let settings = match &args.scene {
        Some(path) => Settings::from_file(path)?,
        None => args.settings,
    };
    let test = settings.spec()?;
    let laws = settings.laws(&test)?;
    let spec = DeadLoadSpec {
        test,
        stress_pa: args.stress,
        duration_s: args.duration,
        ramp_steps: args.ramp_steps,
        records: if settings.records == 0 { 200 } else { settings.records },
    };
    spec.check()?;
    println!(
        "dead-load: {:e} Pa for {:e} s at {} °C, time scale S = {:.4e}",
        spec.stress_pa,
        spec.duration_s,
        spec.test.temperature_celsius,
        dead_load_time_scale(&spec)
    );
    run_into(&spec, &laws, &args.out)
}

fn run_into(spec: &DeadLoadSpec, laws: &snow_dem::lab::laws::LawBundle, out: &Path) -> Result<(), Error> {
    std::fs::create_dir_all(out)?;
    let mut csv = CsvSeries::create(&out.join("settlement.csv"), &DEAD_LOAD_COLUMNS)?;
    let result = run_dead_load(spec, laws, &mut |_, r| {
        csv.row(&r.values()).map_err(|e| format!("settlement.csv: {e}").into())
    })?;
    csv.flush()?;
    let points: Vec<(f64, f64)> = result
        .records
        .iter()
        .map(|r| (r.physical_time_s / 3600.0, 100.0 * r.strain))
        .collect();
    let curve = [("axial strain", points)];
    write_svg(&out.join("settlement.svg"), &SETTLEMENT, &curve)?;
    write_png(&out.join("settlement.png"), &SETTLEMENT, &curve)?;
    std::fs::write(out.join("summary.json"), serde_json::to_string_pretty(&result.summary)?)?;
    let s = &result.summary;
    println!(
        "dead-load: strain {:.3e} after {:e} s, settlement rate {:.3e} 1/s, viscosity {:.3e} Pa s, viscous Poisson \
         ratio {:.3}, {} broken, {} formed, max I = {:.2e}, {:.0} s; wrote {}",
        s.final_strain,
        s.duration_s,
        s.settlement_rate,
        s.viscosity_pa_s,
        s.viscous_poisson_ratio,
        s.bonds[2],
        s.bonds[3],
        s.max_inertial_number,
        s.wall_time_s,
        out.display()
    );
    Ok(())
}

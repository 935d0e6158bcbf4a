//! The model advisor's speed-up: the full model against the advised one.
//!
//! ```text
//! cargo run --release --example advisor_speedup
//! ```
//!
//! Runs the default sample (grown, 2,000 grains, calibrated necks) to
//! 0.3 % strain at 4e-2 1/s (fast, brittle) and at 4.6e-5 1/s (slow,
//! ductile), each with the full default laws and with the laws the
//! advisor keeps at its default tolerance, one after the other on one
//! thread, and prints per scene what was switched off, both peak
//! stresses and wall times and their ratio. docs/accuracy.md quotes it.

use snow_dem::lab::advisor::{advise, DEFAULT_TOLERANCE};
use snow_dem::lab::laws::CALIBRATED_NECK_STRENGTH;
use snow_dem::lab::rig::compression::{run, CompressionSpec};
use snow_dem::lab::sample::{Generator, SampleSpec};

type Error = Box<dyn std::error::Error>;

fn main() -> Result<(), Error> {
    for rate in [4e-2, 4.6e-5] {
        let full = CompressionSpec {
            sample: SampleSpec {
                generator: Generator::deposition(),
                bonds_per_grain: 4.5,
                ..SampleSpec::default()
            },
            strain_rate: rate,
            bond_strength: CALIBRATED_NECK_STRENGTH,
            final_strain: 0.003,
            ..CompressionSpec::default()
        };
        let advice = advise(&full, DEFAULT_TOLERANCE)?;
        print!("{advice}");
        let a = run(&full, &mut |_, _| Ok(()))?.summary;
        let b = run(&advice.spec, &mut |_, _| Ok(()))?.summary;
        println!(
            "{rate:e} 1/s: full {:.4e} Pa in {:.2} s, advised {:.4e} Pa in {:.2} s: peak changed {:.3} %, speed-up {:.2}",
            a.peak_stress_pa,
            a.wall_time_s,
            b.peak_stress_pa,
            b.wall_time_s,
            100.0 * (b.peak_stress_pa / a.peak_stress_pa - 1.0),
            a.wall_time_s / b.wall_time_s
        );
    }
    Ok(())
}

//! The model advisor's speed-up: the full model against the advised one.
//!
//! ```text
//! cargo run --release --example advisor_speedup
//! ```
//!
//! Three scenes, each with the full model and with the model the advisor
//! picks at its default tolerance, one after the other on one thread:
//!
//! - the default sample (grown, 2,000 grains, calibrated necks) to 0.3 %
//!   strain at 4e-2 1/s (fast, brittle) and at 4.6e-5 1/s (slow,
//!   ductile): the full default laws at the rig's default step and every
//!   slow law at every step, against the advised laws, step, interval and
//!   time scale;
//!   the key result is the peak stress;
//! - the binary collision of the `collision-step` study with the snow
//!   laws' friction at the default 0.2 of the critical step, against the
//!   advised model (no friction in a head-on collision without spin) and
//!   step, each timed over repeated collisions, at the default tolerance
//!   and at 4 %; the key result is the restitution.
//!
//! It prints per scene what was switched off and set, both results, both
//! wall times and their ratio. docs/accuracy.md quotes it.

use snow_dem::integrate::VelocityVerlet;
use snow_dem::lab::advisor::{advise, advise_collision, CollisionScene, DEFAULT_TOLERANCE};
use snow_dem::lab::laws::SnowLaws;
use snow_dem::lab::laws::CALIBRATED_NECK_STRENGTH;
use snow_dem::lab::rig::compression::{run, CompressionSpec};
use snow_dem::lab::sample::{Generator, SampleSpec};
use snow_dem::lab::study::{collision_scene, run_collision};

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
    collision(DEFAULT_TOLERANCE)?;
    collision(0.04)
}

/// The binary collision, full and advised at `tolerance`, each timed over
/// 20,000 collisions (the runs, not the building and dropping of their
/// scenes).
fn collision(tolerance: f64) -> Result<(), Error> {
    let scene = CollisionScene {
        radius_m: 0.5e-3,
        approach_speed_m_s: 0.1,
        angular_velocity_rad_s: 0.0,
        spin_across: false,
    };
    let advice = advise_collision(&scene, tolerance)?;
    println!("collision at {}: {}", tolerance, advice.why);
    let laws = SnowLaws::default();
    let timed = |fraction: f64, friction: bool| -> Result<(f64, f64), Error> {
        let mut wall = 0.0;
        let mut restitution = 0.0;
        for _ in 0..20_000 {
            let mut sim = collision_scene(Box::new(VelocityVerlet::new()), fraction, &laws, friction)?;
            let started = std::time::Instant::now();
            restitution = run_collision(&mut sim).restitution;
            wall += started.elapsed().as_secs_f64();
            drop(sim);
        }
        Ok((restitution, wall))
    };
    let (a, wall_a) = timed(0.2, true)?;
    let (b, wall_b) = timed(advice.time_step_safety, advice.friction)?;
    println!(
        "collision: full {a:.5} in {wall_a:.3} s, advised {b:.5} in {wall_b:.3} s: restitution changed {:.3} %, speed-up {:.2}",
        100.0 * (b / a - 1.0),
        wall_a / wall_b
    );
    Ok(())
}

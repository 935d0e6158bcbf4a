//! Throughput of the `granular` peer scene (see shared/peers/README.md):
//! 20,000 ice grains (r = 0.5 mm, 917 kg/m³) in a 22 × 22 mm box with a
//! floor, Hooke contact k_n = 1e5 N/m with γ_n = 2.781e5 1/s (e = 0.5),
//! tangential spring with history k_t = 2/7 k_n, γ_t = γ_n/2, μ = 0.3,
//! Δt = 2.4e-7 s, skin 1e-4 m, gravity.
//!
//! ```text
//! cargo run --release --example bench_granular -- --threads 1 \
//!     --packing ../shared/peers/data/granular_packing.data
//! ```
//!
//! Without `--packing` it settles a bed of `--grains` grains itself (a
//! jittered lattice dropped under gravity with local damping). Like the
//! peers it then runs `--settle` untimed steps and times `--steps` steps.
//! The last line is `particle_steps_per_s=<value>`.

use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use snow_dem::prelude::*;
use snow_dem::sim::scene::{jittered_lattice, read_lammps_spheres};

#[derive(Parser, Debug)]
#[command(about = "Throughput of the granular peer scene")]
struct Args {
    /// Number of grains when building the bed (ignored with --packing).
    #[arg(long, default_value_t = 20_000)]
    grains: usize,
    /// Worker threads.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Bind worker thread i to core i, as `mpirun --bind-to core` binds ranks.
    #[arg(long)]
    pin: bool,
    /// Let idle worker threads poll for work during the run instead of sleeping.
    #[arg(long)]
    spin: bool,
    /// LAMMPS data file with a settled packing (Atoms # sphere).
    #[arg(long)]
    packing: Option<PathBuf>,
    /// Untimed steps before timing.
    #[arg(long, default_value_t = 1000)]
    settle: u64,
    /// Timed steps.
    #[arg(long, default_value_t = 3000)]
    steps: u64,
}

const R: f64 = 0.5e-3;
const BOX: f64 = 0.022;
const KN: f64 = 1.0e5;
const GAMMA_N: f64 = 2.781e5;
const DT: f64 = 2.4e-7;

fn model() -> Result<ContactModel, Box<dyn std::error::Error>> {
    Ok(ContactModel::new(
        Box::new(LinearSpringDashpot::new(KN, Damping::Rate(GAMMA_N))?.allowing_attraction()),
        Box::new(
            CoulombSpring::new(2.0 / 7.0 * KN)?
                .with_friction(0.3)?
                .with_damping_rate(0.5 * GAMMA_N)?,
        ),
    ))
}

fn walls() -> Result<Vec<Wall>, Box<dyn std::error::Error>> {
    Ok(vec![
        Wall::new(DVec3::ZERO, DVec3::X)?,
        Wall::new(DVec3::new(BOX, 0.0, 0.0), -DVec3::X)?,
        Wall::new(DVec3::ZERO, DVec3::Y)?,
        Wall::new(DVec3::new(0.0, BOX, 0.0), -DVec3::Y)?,
        Wall::new(DVec3::ZERO, DVec3::Z)?,
    ])
}

fn build(
    grains: Particles,
    materials: MaterialTable,
    (threads, pin, spin): (usize, bool, bool),
    damping: Option<f64>,
) -> Result<Simulation, Box<dyn std::error::Error>> {
    let mut b = SimulationBuilder::new(grains, materials, model()?)
        .walls(walls()?)
        .gravity(DVec3::new(0.0, 0.0, -9.81))
        .time_step(TimeStep::Fixed(DT))
        // like LAMMPS' nve/sphere: spin is integrated, orientation is not needed
        .integrator(Box::new(VelocityVerlet::without_orientation()))
        .skin(1.0e-4)
        .threads(threads)
        .pin_threads(pin)
        .spin_wait(spin);
    if let Some(a) = damping {
        b = b.local_damping(LocalDamping::new(a)?);
    }
    Ok(b.build()?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let materials = MaterialTable::single(Material {
        density: 917.0,
        ..Material::ICE
    })?;
    let mut grains = Particles::new();
    let mut sim = match &args.packing {
        Some(path) => {
            for g in read_lammps_spheres(path)? {
                grains.add(ParticleSpec::new(g.position, g.radius), &materials)?;
            }
            build(grains, materials, (args.threads, args.pin, args.spin), None)?
        }
        None => {
            let x = jittered_lattice(
                DVec3::ZERO,
                DVec3::new(BOX, BOX, 1.0),
                R,
                2.02 * R,
                0.01 * R,
                args.grains,
                7,
            );
            for p in x {
                grains.add(ParticleSpec::new(p, R), &materials)?;
            }
            let mut sim = build(
                grains,
                materials.clone(),
                (args.threads, args.pin, args.spin),
                Some(0.3),
            )?;
            let t0 = Instant::now();
            // drop and settle: with local damping the bed comes to rest in a few ms
            let mut steps = 0;
            while steps < 200_000 {
                sim.run(2000)?;
                steps += 2000;
                let e = sim.energies();
                if e.kinetic < 1e-12 * sim.particles().len() as f64 && steps >= 20_000 {
                    break;
                }
            }
            eprintln!(
                "settled {} grains in {steps} steps ({:.1} s)",
                sim.particles().len(),
                t0.elapsed().as_secs_f64()
            );
            // restart without damping from the settled positions, at rest
            let mut settled = sim.particles().clone();
            settled.velocity.iter_mut().for_each(|v| *v = DVec3::ZERO);
            settled.angular_velocity.iter_mut().for_each(|w| *w = DVec3::ZERO);
            build(settled, materials, (args.threads, args.pin, args.spin), None)?
        }
    };
    let n = sim.particles().len();
    sim.run(args.settle)?;
    let c0 = sim.contacts_per_grain();
    let rebuilds0 = sim.rebuilds();
    let t0 = Instant::now();
    sim.run(args.steps)?;
    let secs = t0.elapsed().as_secs_f64();
    let rate = n as f64 * args.steps as f64 / secs;
    println!(
        "code=snow-dem scene=granular threads={} pinned={} spinning={} N={n} steps={} loop_s={secs:.4} rebuilds={} \
         candidate_pairs={} tested_pairs={} wall_candidates={} contacts_per_particle_start={c0:.4} \
         contacts_per_particle_end={:.4}",
        args.threads,
        args.pin,
        args.spin,
        args.steps,
        sim.rebuilds() - rebuilds0,
        sim.pairs().len(),
        sim.tested_pairs(),
        sim.wall_pairs().len(),
        sim.contacts_per_grain()
    );
    println!("particle_steps_per_s={rate:.6e}");
    Ok(())
}

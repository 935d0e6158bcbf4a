//! Creeping bonds through the whole engine: steady creep at the Glen rate
//! in tension, bending and torsion for scaled steps from far below to far
//! above the relaxation time; relaxation at held strain; the explicit
//! update's divergence caught by the stability monitor.

mod common;
use common::*;

use snow_bond::creep::{relaxation_time, relaxed_stress, CreepLaw, CreepScheme, GlenCreep, ZERO_CELSIUS};
use snow_bond::{BeamBond, BondModel};
use snow_core::{Environment, Material, MaterialTable, MotionKind, ParticleSpec, ParticleTag, Particles};
use snow_integrate::LocalDamping;
use snow_sim::{RunError, Simulation, SimulationBuilder, TimeStep};

const R: f64 = 0.5e-3;
const RB: f64 = 0.3 * R;
const L: f64 = 2.0 * R;
const E: f64 = 9.0e9;

/// Two bonded grains driven kinematically (both prescribed): grain 1 moves
/// at `v` and the two spin at ∓`w`, at `celsius` with time scale `scale`.
fn driven(v: DVec3, w: DVec3, celsius: f64, scale: f64, scheme: CreepScheme, dt: f64) -> Simulation {
    driven_every(v, w, celsius, scale, scheme, dt, 1)
}

/// [`driven`], with creep looked at every `interval`-th step.
fn driven_every(
    v: DVec3,
    w: DVec3,
    celsius: f64,
    scale: f64,
    scheme: CreepScheme,
    dt: f64,
    interval: u64,
) -> Simulation {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    let specs = [
        ParticleSpec::new(DVec3::ZERO, R).with_angular_velocity(-w),
        ParticleSpec::new(DVec3::new(L, 0.0, 0.0), R)
            .with_velocity(v)
            .with_angular_velocity(w),
    ];
    for s in specs {
        p.add(s.with_motion(MotionKind::Prescribed), &materials).expect("valid");
    }
    SimulationBuilder::new(p, materials, bonded_contact())
        .bonds(
            BondModel::new(Box::new(BeamBond::ice()))
                .with_creep(Box::new(GlenCreep::cuffey_paterson()), scheme)
                .with_slow_interval(interval)
                .expect("valid interval"),
        )
        .bond_touching(1.01, RB / R)
        .environment(Environment::celsius(celsius, scale).expect("valid"))
        .time_step(TimeStep::Fixed(dt))
        .build()
        .expect("valid scene")
}

/// Driven at a constant rate of the mode's rim strain, the bond settles at
/// the stress whose Glen creep rate equals the driving rate: ε̇ = b σⁿ in
/// tension and in bending (rim stress), γ̇ = 2 A τⁿ in torsion. Checked at
/// −2, −10 and −20 °C with the scaled step S Δt at 1e-2, 1 and 1e3 times
/// the relaxation time of the steady stress (backward Euler), within 1 % of
/// the rate. The steady stress is 1 MPa, and 20 kPa at 1e3 τ_r so that the
/// drive per step (ratio σ/(3E) of rim strain) stays small.
#[test]
fn driven_bonds_creep_at_the_glen_rate_in_every_mode() {
    let ice = GlenCreep::cuffey_paterson();
    let dt = 1e-7;
    let mut worst: f64 = 0.0;
    for celsius in [-2.0, -10.0, -20.0] {
        let t = ZERO_CELSIUS + celsius;
        let b = ice.uniaxial_coefficient(t);
        for ratio in [1e-2, 1.0, 1e3] {
            // the drive per step is ratio σ/(3E) of rim strain: keep it below 1e-3
            let target: f64 = if ratio > 1.0 { 2.0e4 } else { 1.0e6 };
            // the scaled step is `ratio` relaxation times of the steady stress
            let tau = relaxation_time(E, b, 3.0, target);
            let scale = ratio * tau / dt;
            // scaled strain rates of the steady state, and the real-time drive
            let axial_rate = b * target.powi(3);
            let cases = [
                ("tension", DVec3::new(axial_rate * scale * L, 0.0, 0.0), DVec3::ZERO),
                // rim strain rate of pure bending: r_b · 2w / L
                (
                    "bending",
                    DVec3::ZERO,
                    DVec3::new(0.0, 0.0, 0.5 * axial_rate * scale * L / RB),
                ),
                // rim shear strain rate r_b · 2w / L = 2 A τⁿ
                (
                    "torsion",
                    DVec3::ZERO,
                    DVec3::new(
                        0.5 * 2.0 * ice.rate_factor(t) * target.powi(3) * scale * L / RB,
                        0.0,
                        0.0,
                    ),
                ),
            ];
            for (mode, v, w) in cases {
                let mut sim = driven(v, w, celsius, scale, CreepScheme::BackwardEuler, dt);
                // elastic loading takes about n/ratio steps, relaxation a few tau
                let steps = (20.0 / ratio.min(1.0)).max(200.0) as u64 * 3;
                sim.run(steps).expect("stable");
                let s = sim.bond_stresses()[0];
                // the drive is a velocity: the strain rate falls as the bond lengthens
                let length = (sim.particles().position[idx(&sim, 1)] - sim.particles().position[idx(&sim, 0)]).length();
                let (got, want) = match mode {
                    "torsion" => (
                        2.0 * ice.rate_factor(t) * s.shear.powi(3),
                        2.0 * ice.rate_factor(t) * target.powi(3),
                    ),
                    "tension" => (b * s.tensile.powi(3), axial_rate * L / length),
                    _ => (b * s.tensile.powi(3), axial_rate),
                };
                worst = worst.max(rel(got, want));
                assert!(
                    rel(got, want) < 0.01,
                    "{mode}, {celsius} °C, S dt = {ratio} tau: rate {got:e} vs {want:e}"
                );
            }
        }
    }
    eprintln!("steady creep rates: largest error {worst:.2e}");
}

/// The driven pair at −10 °C with time scale `scale`, step `dt` and creep
/// (backward Euler) looked at every `interval`-th step, stretched in one
/// step to `sigma0` (Pa) and then held.
fn held(sigma0: f64, scale: f64, dt: f64, interval: u64) -> Simulation {
    let stretch = sigma0 / E * L;
    let v = DVec3::new(stretch / dt, 0.0, 0.0);
    let mut sim = driven_every(v, DVec3::ZERO, -10.0, scale, CreepScheme::BackwardEuler, dt, interval);
    sim.step().expect("stable");
    let j = idx(&sim, 1);
    sim.particles_mut().velocity[j] = DVec3::ZERO;
    sim
}

/// Held at a fixed stretch, the bond's stress relaxes as
/// σ₀ (1 + 2 E b σ₀² t)^(−1/2) (n = 3) within 1 % over three decades of
/// (scaled) time, with S Δt = τ_r(σ₀)/100.
#[test]
fn a_held_bond_relaxes_as_the_maxwell_glen_solution() {
    let ice = GlenCreep::cuffey_paterson();
    let t = ZERO_CELSIUS - 10.0;
    let b = ice.uniaxial_coefficient(t);
    let sigma0 = 2.0e6;
    let tau = relaxation_time(E, b, 3.0, sigma0);
    let dt = 1e-7;
    let scale = tau / 100.0 / dt;
    let mut sim = held(sigma0, scale, dt, 1);
    let first = sim.bond_stresses()[0].tensile;
    let mut elapsed = scale * dt;
    for decade in [1.0, 10.0, 100.0, 1000.0] {
        while elapsed < decade * tau {
            sim.step().expect("stable");
            elapsed += scale * dt;
        }
        let got = sim.bond_stresses()[0].tensile;
        // the first step already relaxed from σ₀ by one implicit step
        let want = relaxed_stress(sigma0, E, b, 3.0, elapsed);
        eprintln!("t = {decade} tau: {got:e} vs {want:e} Pa");
        assert!(rel(got, want) < 0.01, "t = {decade} tau: {got:e} vs {want:e}");
    }
    assert!(first < sigma0);
}

/// Creep looked at every tenth step loses no time: held at a fixed
/// stretch, with S Δt = τ_r(σ₀)/1000 (a look every τ_r/100), the stress
/// after each look follows the Glen solution within 1 % over three
/// decades, as at every step. A look that relaxed only over its own step
/// would leave the stress near σ₀ (a tenth of the relaxed time).
#[test]
fn creep_looked_at_every_tenth_step_relaxes_as_the_glen_solution() {
    let ice = GlenCreep::cuffey_paterson();
    let b = ice.uniaxial_coefficient(ZERO_CELSIUS - 10.0);
    let sigma0 = 2.0e6;
    let tau = relaxation_time(E, b, 3.0, sigma0);
    let dt = 1e-7;
    let scale = tau / 1000.0 / dt;
    let mut sim = held(sigma0, scale, dt, 10);
    for decade in [1.0, 10.0, 100.0, 1000.0] {
        let looks = (decade * 100.0) as u64;
        sim.run(10 * looks - sim.step_count()).expect("stable");
        let elapsed = scale * dt * sim.step_count() as f64;
        let got = sim.bond_stresses()[0].tensile;
        let want = relaxed_stress(sigma0, E, b, 3.0, elapsed);
        eprintln!("t = {decade} tau, every 10th step: {got:e} vs {want:e} Pa");
        assert!(rel(got, want) < 0.01, "t = {decade} tau: {got:e} vs {want:e}");
    }
}

/// A free grain held by a creeping bond against a constant pull: backward
/// Euler creeps steadily at any scaled step; forward Euler with the scaled
/// step at ten relaxation times diverges, and the stability monitor stops
/// the run with an error (no NaN reaches the state).
#[test]
fn explicit_creep_beyond_its_limit_is_stopped_by_the_monitor() {
    let ice = GlenCreep::cuffey_paterson();
    let t = ZERO_CELSIUS - 2.0;
    let b = ice.uniaxial_coefficient(t);
    let sigma: f64 = 1.0e6;
    let force = sigma * std::f64::consts::PI * RB * RB;
    let tau = relaxation_time(E, b, 3.0, sigma);
    let run = |scheme: CreepScheme| -> Result<Simulation, RunError> {
        let (p, materials, _) = fixed_and(ParticleSpec::new(DVec3::new(L, 0.0, 0.0), R));
        let mut sim = SimulationBuilder::new(p, materials, bonded_contact())
            .bonds(BondModel::new(Box::new(BeamBond::ice())).with_creep(Box::new(ice.clone()), scheme))
            .bond_touching(1.01, RB / R)
            .local_damping(LocalDamping::new(0.7).expect("valid"))
            .build()
            .expect("valid scene");
        // settle elastically under the pull, then creep at S Δt = 10 tau
        sim.set_load(ParticleTag(1), DVec3::new(force, 0.0, 0.0), DVec3::ZERO)
            .expect("valid");
        sim.run(20_000)?;
        let scale = 10.0 * tau / sim.dt();
        sim.set_environment(Environment::new(t, scale).expect("valid"));
        sim.run(20_000)?;
        Ok(sim)
    };
    let implicit = run(CreepScheme::BackwardEuler).expect("backward Euler is stable at any step");
    let x = implicit.particles().position[idx(&implicit, 1)];
    assert!(x.is_finite() && x.x > L, "the bond crept under tension: x = {x:?}");
    match run(CreepScheme::ForwardEuler) {
        Err(RunError::Unstable(e)) => {
            eprintln!("forward Euler stopped: {e}");
            assert!(e.value.is_finite());
        }
        Err(other) => panic!("unexpected error {other}"),
        Ok(sim) => {
            let p = sim.particles().position[idx(&sim, 1)];
            panic!("forward Euler at 10 tau_r did not diverge: x = {p:?}")
        }
    }
}

/// Compression of a small creeping block (3 × 3 × 6 bonded grains) to a
/// strain of 1e-3, the platen speeding up smoothly over the first fifth: loading S times faster with all creep rates S times
/// faster gives the same stress–strain curve. Run A: S = 1; run B: loading
/// 100 times faster with S = 100. The creep law is ice with A raised 1e4
/// times, so that relaxation competes with loading within a short run. The
/// curves differ by less than 1 % of the peak stress (RMS over the strain
/// range) while the inertial number of the faster run stays below 1e-3;
/// run C, loading 100 times faster at S = 1, differs by more than 5 %, so
/// that creep matters in the comparison (without creep all three agree).
#[test]
fn time_scaling_gives_the_same_stress_strain_curve() {
    let soft_ice = GlenCreep::arrhenius(3.0, 3.5e-21, ZERO_CELSIUS - 10.0, 60e3, 115e3).expect("valid");
    let curve = |scale: f64, steps: u64| -> (Vec<(f64, f64)>, f64) {
        let s = 2.0 * R;
        let n = [3usize, 3, 6];
        let block = LayeredBlock::new(n, R, 0.05 * R, 3);
        let top = block.layers[n[2] - 1].clone();
        let (p, materials, max) = (block.particles, block.materials, block.size);
        let height = (n[2] - 1) as f64 * s;
        let area = max.x * max.y;
        let mut sim = SimulationBuilder::new(p, materials, bonded_contact())
            .bonds(
                BondModel::new(Box::new(BeamBond::ice()))
                    .with_creep(Box::new(soft_ice.clone()), CreepScheme::BackwardEuler),
            )
            .bond_touching(1.1, 0.4)
            .local_damping(LocalDamping::new(0.5).expect("valid"))
            .environment(Environment::celsius(-10.0, scale).expect("valid"))
            .build()
            .expect("valid scene");
        let final_strain = 1e-3;
        let samples = 20;
        // the platen speeds up over the first 4 of 20 segments (no start shock)
        let ramp = |k: usize| (k as f64 / 4.0).min(1.0);
        let total: f64 = (1..=samples).map(ramp).sum();
        let speed = final_strain * height * samples as f64 / (total * steps as f64 * sim.dt());
        let mut out = Vec::new();
        let mut strain = 0.0;
        for k in 1..=samples {
            for &t in &top {
                let i = idx(&sim, t.0);
                sim.particles_mut().velocity[i] = DVec3::new(0.0, 0.0, -speed * ramp(k));
            }
            sim.run(steps / samples as u64).expect("stable");
            strain += final_strain * ramp(k) / total;
            let force: f64 = top.iter().map(|&t| sim.particles().force[idx(&sim, t.0)].z).sum();
            out.push((strain, force / area));
        }
        // inertial number I = ε̇ d √(ρ/p) at the peak stress
        let rate = speed / height;
        let peak = out.iter().map(|o| o.1).fold(0.0, f64::max);
        let inertial = rate * 2.0 * R * (917.0 / peak).sqrt();
        (out, inertial)
    };
    let (slow, i_slow) = curve(1.0, 160_000);
    let (fast, i_fast) = curve(100.0, 1_600);
    let peak = slow.iter().map(|o| o.1).fold(0.0, f64::max);
    let rms = (slow.iter().zip(&fast).map(|(a, b)| (a.1 - b.1).powi(2)).sum::<f64>() / slow.len() as f64).sqrt();
    let end_elastic = slow.last().map_or(0.0, |o| o.1);
    eprintln!(
        "peak {peak:.4e} Pa; RMS difference {:.3e} of peak; inertial numbers {i_slow:.1e} (S = 1), {i_fast:.1e} (S = 100)",
        rms / peak
    );
    for (a, b) in slow.iter().zip(&fast).step_by(4) {
        eprintln!("strain {:.2e}: {:.4e} vs {:.4e} Pa", a.0, a.1, b.1);
    }
    assert!(end_elastic > 0.0);
    assert!(i_fast < 1e-3, "the faster run must stay quasi-static: I = {i_fast:e}");
    assert!(rms < 0.01 * peak, "RMS {:.3e} of peak", rms / peak);
    // the same fast loading without the creep rates scaled: the necks have
    // a hundredth of the time to relax, so the curve must differ
    let (unscaled, _) = curve(1.0, 1_600);
    let rms_unscaled = (slow
        .iter()
        .zip(&unscaled)
        .map(|(a, b)| (a.1 - b.1).powi(2))
        .sum::<f64>()
        / slow.len() as f64)
        .sqrt();
    eprintln!(
        "unscaled fast loading: RMS difference {:.3e} of peak",
        rms_unscaled / peak
    );
    assert!(
        rms_unscaled > 0.05 * peak,
        "creep changes nothing here: {:.3e}",
        rms_unscaled / peak
    );
}

/// A bond law without elastic moduli, which creep cannot relax.
#[derive(Debug)]
struct NoModuli(BeamBond);

impl snow_bond::BondLaw for NoModuli {
    fn name(&self) -> &'static str {
        "NoModuli"
    }

    fn stiffness(&self, bond: &snow_bond::Bond) -> snow_bond::BondStiffness {
        self.0.stiffness(bond)
    }

    fn force(
        &self,
        bond: &snow_bond::Bond,
        kinematics: &snow_bond::BondKinematics,
        history: &mut [f64],
        ctx: &snow_core::StepContext,
    ) -> snow_bond::BondForce {
        self.0.force(bond, kinematics, history, ctx)
    }
}

/// Creep with a bond law that gives no moduli is refused at build, naming
/// the law, rather than switched off without a word.
#[test]
fn creep_needs_a_bond_law_with_moduli() {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    for x in [0.0, L] {
        p.add(ParticleSpec::new(DVec3::new(x, 0.0, 0.0), R), &materials)
            .expect("valid");
    }
    let model = BondModel::new(Box::new(NoModuli(BeamBond::ice())))
        .with_creep(Box::new(GlenCreep::cuffey_paterson()), CreepScheme::BackwardEuler);
    let built = SimulationBuilder::new(p, materials, bonded_contact())
        .bonds(model)
        .bond_touching(1.01, RB / R)
        .build();
    match built {
        Err(e) => assert!(e.to_string().contains("NoModuli"), "{e}"),
        Ok(_) => panic!("built a creeping scene whose bonds cannot creep"),
    }
}

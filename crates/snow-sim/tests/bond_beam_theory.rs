//! Bonded grains against beam theory through the whole engine: the
//! vibration frequency of each mode of a bonded pair, and a bonded chain as
//! a cantilever in bending and torsion (docs/references.md).

mod common;
use common::*;
use std::f64::consts::PI;

use glam::DQuat;
use snow_bond::{BeamBond, BondLaw, BondModel};
use snow_core::{Material, MaterialTable, MotionKind, ParticleSpec, ParticleTag, Particles};
use snow_integrate::LocalDamping;
use snow_sim::{Simulation, SimulationBuilder, TimeStep};

const R: f64 = 0.5e-3;
const RB: f64 = 0.3 * R;

/// Grains along x at spacing 2R; `clamped` grain 0 fixed; every neighbour
/// pair bonded with neck radius `rb`.
fn chain(n: usize, clamped: bool, rb: f64, dt_fraction: f64, damping: Option<f64>) -> Simulation {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    for k in 0..n {
        let motion = if clamped && k == 0 {
            MotionKind::Fixed
        } else {
            MotionKind::Free
        };
        let spec = ParticleSpec::new(DVec3::new(2.0 * R * k as f64, 0.0, 0.0), R).with_motion(motion);
        p.add(spec, &materials).expect("valid grain");
    }
    let pairs: Vec<_> = (0..n as u32 - 1)
        .map(|k| (ParticleTag(k), ParticleTag(k + 1), rb))
        .collect();
    let mut b = SimulationBuilder::new(p, materials, bonded_contact())
        .bonds(BondModel::new(Box::new(BeamBond::ice())))
        .bond_pairs(pairs)
        .time_step(TimeStep::Auto { safety: dt_fraction });
    if let Some(alpha) = damping {
        b = b.local_damping(LocalDamping::new(alpha).expect("valid"));
    }
    b.build().expect("valid scene")
}

/// Mean period of `signal` sampled every `dt`, from its upward zero
/// crossings (linearly interpolated), s.
fn period(signal: &[f64], dt: f64) -> f64 {
    let mut crossings = Vec::new();
    for k in 1..signal.len() {
        if signal[k - 1] < 0.0 && signal[k] >= 0.0 {
            let f = signal[k - 1] / (signal[k - 1] - signal[k]);
            crossings.push((k - 1) as f64 + f);
        }
    }
    assert!(crossings.len() >= 4, "signal does not oscillate");
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64 * dt
}

/// Runs `sim` for `steps` and samples `measure` each step.
fn sample(sim: &mut Simulation, steps: usize, measure: impl Fn(&Simulation) -> f64) -> Vec<f64> {
    (0..steps)
        .map(|_| {
            sim.step().expect("stable");
            measure(sim)
        })
        .collect()
}

fn grain(sim: &Simulation, t: u32) -> (DVec3, DQuat) {
    let i = idx(sim, t);
    (sim.particles().position[i], sim.particles().orientation[i])
}

/// Each mode of a free bonded pair, excited alone, rings at its analytic
/// frequency within 1 %: axial √(k_n/m*), torsion √(k_t/I*), bending
/// (ends turned oppositely) √(k_b/I*), and shear, which in a free pair
/// couples the transverse offset u with the common rotation θ through the
/// energy ½ k_s (u − Lθ)², so ω² = k_s (1/m* + L²/(I_i + I_j)).
#[test]
fn each_mode_of_a_bonded_pair_rings_at_its_frequency() {
    let law = BeamBond::ice();
    let base = chain(2, false, RB, 0.02, None);
    let s = law.stiffness_of(&base.bonds().expect("bonds").bonds()[0]);
    let m = base.particles().mass()[0];
    let inertia = base.particles().inertia()[0];
    let (m_eff, i_eff) = (0.5 * m, 0.5 * inertia);
    let l = 2.0 * R;
    let dt = base.dt();
    let amp = 1e-6;
    type Excite = Box<dyn Fn(&mut Simulation)>;
    type Measure = Box<dyn Fn(&Simulation) -> f64>;
    let cases: [(&str, f64, Excite, Measure); 4] = [
        (
            "axial",
            (s.axial / m_eff).sqrt(),
            Box::new(move |sim| {
                let j = idx(sim, 1);
                sim.particles_mut().velocity[j] = DVec3::new(amp, 0.0, 0.0);
            }),
            Box::new(move |sim| grain(sim, 1).0.x - grain(sim, 0).0.x - l),
        ),
        (
            "torsion",
            (s.twisting / i_eff).sqrt(),
            Box::new(move |sim| {
                let j = idx(sim, 1);
                sim.particles_mut().angular_velocity[j] = DVec3::new(amp, 0.0, 0.0);
            }),
            Box::new(|sim| {
                let (qi, qj) = (grain(sim, 0).1, grain(sim, 1).1);
                (qi.inverse() * qj).x
            }),
        ),
        (
            "bending",
            (s.bending / i_eff).sqrt(),
            Box::new(move |sim| {
                let (i, j) = (idx(sim, 0), idx(sim, 1));
                sim.particles_mut().angular_velocity[i] = DVec3::new(0.0, 0.0, -amp);
                sim.particles_mut().angular_velocity[j] = DVec3::new(0.0, 0.0, amp);
            }),
            Box::new(|sim| {
                let (qi, qj) = (grain(sim, 0).1, grain(sim, 1).1);
                (qi.inverse() * qj).z
            }),
        ),
        (
            "shear",
            (s.shear * (1.0 / m_eff + l * l / (2.0 * inertia))).sqrt(),
            Box::new(move |sim| {
                let (i, j) = (idx(sim, 0), idx(sim, 1));
                sim.particles_mut().velocity[i] = DVec3::new(0.0, -amp, 0.0);
                sim.particles_mut().velocity[j] = DVec3::new(0.0, amp, 0.0);
            }),
            Box::new(move |sim| {
                // u − Lθ: offset minus what the common rotation accounts for
                let u = grain(sim, 1).0.y - grain(sim, 0).0.y;
                let theta = 2.0 * grain(sim, 0).1.z;
                u - l * theta
            }),
        ),
    ];
    for (name, omega, excite, measure) in cases {
        let mut sim = chain(2, false, RB, 0.02, None);
        excite(&mut sim);
        let t = 2.0 * PI / omega;
        let steps = (6.0 * t / dt) as usize;
        let signal = sample(&mut sim, steps, measure);
        let got = period(&signal, dt);
        eprintln!("{name}: period {got:e} s, analytic {t:e} s, error {:.3e}", rel(got, t));
        assert!(rel(got, t) < 0.01, "{name}: period {got:e} s vs {t:e} s");
    }
}

/// A chain of 11 grains (10 bonds, ℓ = 10 L) clamped at grain 0 and loaded
/// at the tip, relaxed to rest by local damping. Tip deflection under a
/// transverse force P: δ = Pℓ³/(3EI) + Pℓ/(κGA) (Timoshenko), within
/// 1e-4, tighter than the shear term Pℓ/(κGA) (0.14 % of δ; measured
/// 1.2e-6, the geometric nonlinearity of a finite deflection); twist under
/// a tip torque T: Tℓ/(GJ), within 1e-9 (measured 1e-16).
#[test]
fn bonded_chain_is_a_timoshenko_cantilever() {
    let n = 11;
    let law = BeamBond::ice();
    let (e, g, kappa) = (law.youngs_modulus(), law.shear_modulus(), law.shear_coefficient());
    let rb = 0.5 * R;
    let (a, i2, j) = (PI * rb * rb, PI * rb.powi(4) / 4.0, PI * rb.powi(4) / 2.0);
    let ell = 2.0 * R * (n - 1) as f64;
    let tip = ParticleTag(n as u32 - 1);

    let p = 1e-3;
    let mut sim = chain(n, true, rb, 0.2, Some(0.7));
    sim.set_load(tip, DVec3::new(0.0, p, 0.0), DVec3::ZERO)
        .expect("valid load");
    sim.run(60_000).expect("stable");
    let delta = grain(&sim, tip.0).0.y;
    let want = p * ell.powi(3) / (3.0 * e * i2) + p * ell / (kappa * g * a);
    eprintln!(
        "cantilever bending: {delta:e} m vs {want:e} m, error {:.3e}",
        rel(delta, want)
    );
    let shear = p * ell / (kappa * g * a);
    assert!(shear / want > 10.0 * 1e-4, "the shear term is checked");
    assert!(rel(delta, want) < 1e-4, "tip deflection {delta:e} m vs {want:e} m");
    let v = sim.particles().velocity[idx(&sim, tip.0)].length();
    assert!(v < 1e-6 * want / sim.dt(), "not at rest: tip speed {v:e} m/s");

    let torque = 1e-6;
    let mut sim = chain(n, true, rb, 0.2, Some(0.7));
    sim.set_load(tip, DVec3::ZERO, DVec3::new(torque, 0.0, 0.0))
        .expect("valid load");
    sim.run(60_000).expect("stable");
    let q = grain(&sim, tip.0).1;
    let twist = 2.0 * q.x.atan2(q.w);
    let want = torque * ell / (g * j);
    eprintln!(
        "cantilever torsion: {twist:e} rad vs {want:e} rad, error {:.3e}",
        rel(twist, want)
    );
    assert!(rel(twist, want) < 1e-9, "tip twist {twist:e} rad vs {want:e} rad");
}

#[test]
fn bonds_need_a_bond_model() {
    let materials = MaterialTable::single(Material::ICE).expect("valid");
    let mut p = Particles::new();
    for k in 0..2 {
        p.add(
            ParticleSpec::new(DVec3::new(2.0 * R * k as f64, 0.0, 0.0), R),
            &materials,
        )
        .expect("valid");
    }
    let err = SimulationBuilder::new(p, materials, bonded_contact())
        .bond_touching(1.05, 0.3)
        .build()
        .expect_err("no bond model");
    assert!(err.to_string().contains("bond model"), "{err}");
    let law = BeamBond::ice();
    assert_eq!(law.name(), "BeamBond");
}

/// Bonds follow their grains through spatial reordering: a chain whose tags
/// run against the cell order (so every rebuild permutes the grains) moves
/// exactly as the same chain simulated without reordering, to round-off.
#[test]
fn bonds_survive_spatial_reordering() {
    let run = |reorder: bool| {
        let n = 11;
        let materials = MaterialTable::single(Material::ICE).expect("valid");
        let mut p = Particles::new();
        for k in 0..n {
            // tag 0 at the far end: cell order reverses the chain
            let x = DVec3::new(2.0 * R * (n - 1 - k) as f64, 0.0, 0.0);
            p.add(
                ParticleSpec::new(x, R).with_velocity(DVec3::new(0.0, 1e-3 * k as f64, 0.0)),
                &materials,
            )
            .expect("valid");
        }
        let pairs: Vec<_> = (0..n as u32 - 1)
            .map(|k| (ParticleTag(k), ParticleTag(k + 1), RB))
            .collect();
        let mut sim = SimulationBuilder::new(p, materials, bonded_contact())
            .bonds(BondModel::new(Box::new(BeamBond::ice())))
            .bond_pairs(pairs)
            .reorder(reorder)
            .build()
            .expect("valid scene");
        for _ in 0..5 {
            sim.run(200).expect("stable");
            sim.refresh();
        }
        let tip = idx(&sim, 0);
        (sim.particles().position[tip], sim.particles().index_of(ParticleTag(0)))
    };
    let (moved, index) = run(true);
    let (reference, reference_index) = run(false);
    assert_ne!(index, reference_index, "the reordered run permuted the grains");
    let err = (moved - reference).length();
    assert!(err < 1e-12 * 2.0 * R, "tip differs by {err:e} m");
}

//! The model advisor: its numbers against closed forms from the published
//! constants, its switches at their thresholds, and the accuracy of the
//! advised model on reduced scenes.

use snow_lab::advisor::{advise, DEFAULT_TOLERANCE};
use snow_lab::laws::{Sintering, CALIBRATED_NECK_STRENGTH};
use snow_lab::rig::compression::{run, CompressionSpec};
use snow_lab::sample::SampleSpec;

const R_GAS: f64 = 8.314_462_618;
const T: f64 = 273.15 - 2.0;

/// The test of the reduced CI sample (grown, 7 × 14 mm, about 460 grains,
/// calibrated necks) at `rate` (1/s) to 0.3 %.
fn reduced(rate: f64) -> CompressionSpec {
    CompressionSpec {
        sample: SampleSpec::reduced_grown(),
        strain_rate: rate,
        bond_strength: CALIBRATED_NECK_STRENGTH,
        final_strain: 0.003,
        ..CompressionSpec::default()
    }
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Glen relaxation of a neck at 13.1 MPa with Cuffey & Paterson's
/// A* = 3.5e-25 Pa⁻³ s⁻¹ at −10 °C, Q = 115 kJ/mol above it, b = 2A/9,
/// E = 9 GPa: τ_r = 1/(3 E b σ²) and 1 − (1 + 2 E b σ² T)^(−1/2) over the
/// test, to 1e-9; Hobbs–Mason growth of a neck of 0.3 r (r = 0.5 mm,
/// B* = 3.5e-18 m³/s at −10 °C, Q = 41.4 kJ/mol, n = 5, m = 3) as
/// (1 + B r² t / x₀⁵)^(1/5) − 1, to 1e-6.
#[test]
fn the_advisor_s_numbers_are_the_closed_forms() {
    let a = 3.5e-25 * (-(115.0e3 / R_GAS) * (1.0 / T - 1.0 / 263.15)).exp();
    let eb = 9.0e9 * 2.0 * a / 9.0;
    let sigma = CALIBRATED_NECK_STRENGTH;
    let b_s = 3.5e-18 * (-(41.4e3 / R_GAS) * (1.0 / T - 1.0 / 263.15)).exp();
    let (r, x0): (f64, f64) = (0.5e-3, 0.3 * 0.5e-3);
    for rate in [4e-2, 4e-6] {
        let advice = advise(&reduced(rate), DEFAULT_TOLERANCE).expect("valid");
        let t = 0.003 / rate;
        let tau = 1.0 / (3.0 * eb * sigma * sigma);
        let relaxed = 1.0 - (1.0 + 2.0 * eb * sigma * sigma * t).powf(-0.5);
        let growth = (1.0 + b_s * r * r * t / x0.powi(5)).powf(0.2) - 1.0;
        eprintln!(
            "{rate:e} 1/s: T {t:e} s, tau {tau:e} s, relaxed {relaxed:.4}, growth {growth:.3e}; advised {:?}",
            advice.decisions
        );
        assert!(rel(advice.duration_s, t) < 1e-12);
        assert!(
            rel(advice.relaxation_time_s, tau) < 1e-9,
            "{} vs {tau}",
            advice.relaxation_time_s
        );
        assert!(rel(advice.creep_deborah, tau / t) < 1e-9);
        assert!(
            rel(advice.creep_relaxation, relaxed) < 1e-9,
            "{} vs {relaxed}",
            advice.creep_relaxation
        );
        // a growth of 3e-7 at 4e-2 1/s: a difference of two near radii, good to 1e-9 of it at best
        assert!(
            rel(advice.neck_growth, growth) < 1e-6,
            "{} vs {growth}",
            advice.neck_growth
        );
    }
}

/// Each switch at its threshold: formation off exactly when the test is
/// shorter than the formation time; creep off when a neck at its strength
/// relaxes less than the laws' third of the tolerance (a tolerance just
/// above or below three times the relaxation flips it); sintering off when
/// twice the growth is below it.
/// A tolerance outside (0, 1] and a still platen are refused.
#[test]
fn each_law_is_switched_off_exactly_below_its_threshold() {
    let fast = reduced(4e-2);
    let advice = advise(&fast, DEFAULT_TOLERANCE).expect("valid");
    let off: Vec<&str> = advice.switched_off().map(|d| d.law).collect();
    assert_eq!(off, ["sintering", "bond formation"], "{advice}");
    // a bonded sample keeps its rotation: the bonds' moments turn the grains
    assert!(
        advice.decisions.iter().any(|d| d.law == "rotation" && d.kept),
        "{advice}"
    );
    assert_eq!(advice.spec.formation_time, 0.0);
    assert_eq!(advice.spec.sintering, Sintering::None);
    assert!(advice.spec.creep);
    let share = advice.creep_relaxation;
    assert!(!advise(&fast, 3.0 * share * 1.001).expect("valid").spec.creep);
    assert!(advise(&fast, 3.0 * share * 0.999).expect("valid").spec.creep);
    let slow = reduced(4e-6);
    let advice = advise(&slow, DEFAULT_TOLERANCE).expect("valid");
    assert!(advice.spec.formation_time > 0.0 && advice.spec.creep, "{advice}");
    let growth = 2.0 * advice.neck_growth;
    assert_eq!(
        advise(&slow, 3.0 * growth * 1.001).expect("valid").spec.sintering,
        Sintering::None
    );
    assert_eq!(
        advise(&slow, 3.0 * growth * 0.999).expect("valid").spec.sintering,
        Sintering::Free
    );
    for bad in [0.0, -0.1, 1.5] {
        let e = advise(&slow, bad).expect_err("refused").to_string();
        assert!(e.contains("advisor tolerance") && e.contains("(0, 1]"), "{e}");
    }
    let e = advise(&slow, f64::NAN).expect_err("refused").to_string();
    assert!(e.contains("advisor tolerance") && e.contains("NaN"), "{e}");
    let still = CompressionSpec {
        strain_rate: 0.0,
        ..slow
    };
    let e = advise(&still, DEFAULT_TOLERANCE).expect_err("refused").to_string();
    assert!(e.contains("strain rate"), "{e}");
}

/// On the reduced fast brittle scene (4e-2 1/s) and the reduced slow
/// ductile one (4.6e-5 1/s), the advised model's peak stress stays within
/// the 2 % tolerance of the full model's; both report a share of their
/// kinetic energy in rotation strictly between 0 and 1.
#[test]
fn the_advised_model_keeps_the_peak_within_the_tolerance() {
    for rate in [4e-2, 4.6e-5] {
        let full = reduced(rate);
        let advice = advise(&full, DEFAULT_TOLERANCE).expect("valid");
        let peak = |spec: &CompressionSpec| {
            let r = run(spec, &mut |_, _| Ok(())).expect("runs");
            // grains of a breaking packing turn: rotation has a share, never all
            let share = r.summary.rotational_energy_share;
            assert!(share > 0.0 && share < 1.0, "rotational share {share}");
            (r.summary.peak_stress_pa, r.summary.wall_time_s)
        };
        let (a, wall_a) = peak(&full);
        let (b, wall_b) = peak(&advice.spec);
        let off: Vec<&str> = advice.switched_off().map(|d| d.law).collect();
        eprintln!("{rate:e} 1/s: full {a:.4e} Pa ({wall_a:.2} s), advised {b:.4e} Pa ({wall_b:.2} s) with {off:?} off");
        assert!(!off.is_empty(), "nothing to switch off at {rate:e}");
        assert!(rel(b, a) < DEFAULT_TOLERANCE, "{rate:e}: {b} vs {a}");
    }
}

/// The numerics it sets follow its error models: the time step is the
/// largest fraction of the compression-step table within a third of the
/// tolerance (0.7 at 2 %; the default 0.35 at 0.3 %, where no larger
/// fraction fits); the slow-law interval is the largest power of two whose
/// creep lag c (k − 1) S Δt / τ_r stays within a third, with Δt from the
/// critical step √(m/k) of a grain of 0.5 mm on a neck of 0.3 r
/// (ρ = 917 kg/m³, E = 9 GPa, k = E π r_b² / 2r), which lies within 15 %
/// of the step the rig takes.
#[test]
fn the_advised_step_and_interval_follow_the_error_models() {
    use snow_lab::advisor::{LAG_COEFFICIENT, MAX_SLOW_INTERVAL};
    use snow_lab::rig::compression::{build, time_scale_for};
    let (r, rb) = (0.5e-3_f64, 0.15e-3_f64);
    let mass = 917.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let critical = (mass / (9.0e9 * std::f64::consts::PI * rb * rb / (2.0 * r))).sqrt();
    for rate in [4e-2, 4.6e-5] {
        let spec = reduced(rate);
        let advice = advise(&spec, DEFAULT_TOLERANCE).expect("valid");
        eprint!("{advice}");
        assert!(rel(advice.critical_step_s, critical) < 1e-12);
        assert_eq!(advice.spec.time_step_safety, 0.7);
        // the lag at the advised S; the interval may take a third of the
        // tolerance, or less when the time scale took more of it (the laws
        // switched off here, sintering and formation, predict no change)
        let scale = advice.settings[2].value;
        let scaled_step = scale * 0.7 * critical;
        let lag = |k: u64| LAG_COEFFICIENT * (k - 1) as f64 * scaled_step / advice.relaxation_time_s;
        let k = advice.spec.slow_law_interval;
        let others = advice.settings[0].predicted_error + advice.settings[2].predicted_error;
        let raised = scale > time_scale_for(&spec);
        let share = if raised {
            (DEFAULT_TOLERANCE / 3.0).min(DEFAULT_TOLERANCE - others)
        } else {
            DEFAULT_TOLERANCE / 3.0
        };
        assert!(k.is_power_of_two() && k <= MAX_SLOW_INTERVAL);
        assert!(lag(k) <= share, "{rate:e}: k = {k}");
        assert!(k == MAX_SLOW_INTERVAL || lag(2 * k) > share, "{rate:e}: k = {k}");
        assert!(rel(advice.settings[1].predicted_error, lag(k)) < 1e-9 || k == 1);
        let rig = build(&spec, time_scale_for(&spec)).expect("builds");
        let taken = rig.sim.dt() / spec.time_step_safety;
        assert!(rel(critical, taken) < 0.15, "estimate {critical:e} s vs {taken:e} s");
    }
    let tight = advise(&reduced(4e-2), 0.003).expect("valid");
    assert_eq!(tight.spec.time_step_safety, 0.35, "{tight}");
}

/// The time scale follows the `time-scale` study's error model: the
/// model returns the study's measured errors at its points (S = 8: 0.235 %,
/// S = 16: 2.08 %, each S as I = S ε̇ d √(ρ_p/p_ref) at 4e-2 1/s, d = 1 mm,
/// 917 kg/m³, 1 kPa) and between them the log-log line; an automatic S is
/// raised to the largest whose predicted error fits what the step and
/// interval left of the tolerance (the rig's S = 0.5 I_limit / I(1) is
/// 13.05 at 4e-2 1/s and predicted at 1.10 %), never lowered (at 4.6e-5
/// 1/s, whose slow-law lag takes more of the tolerance, it stays); a fixed
/// S is kept.
#[test]
fn the_advised_time_scale_follows_its_error_model() {
    use snow_lab::advisor::time_scale_error;
    use snow_lab::rig::compression::{time_scale_for, TimeScale};
    let per_s = 4e-2 * 1e-3 * (917.0_f64 / 1e3).sqrt();
    assert!(rel(time_scale_error(8.0 * per_s), 2.3466e-3) < 2e-3);
    assert!(rel(time_scale_error(16.0 * per_s), 2.0810e-2) < 2e-3);
    let slope = (2.0810e-2_f64 / 2.3466e-3).ln() / 2.0_f64.ln();
    let rig = 0.5e-3 / per_s;
    let own = 2.3466e-3 * (rig / 8.0).powf(slope);
    assert!(
        rel(time_scale_error(rig * per_s), own) < 2e-3,
        "{}",
        time_scale_error(rig * per_s)
    );
    for rate in [4e-2, 4.6e-5] {
        let spec = reduced(rate);
        let advice = advise(&spec, DEFAULT_TOLERANCE).expect("valid");
        let setting = &advice.settings[2];
        let rig = time_scale_for(&spec);
        assert!(setting.value >= rig, "{rate:e}: {}", setting.value);
        assert_eq!(advice.spec.time_scale, TimeScale::Fixed(setting.value));
        // at 4e-2 1/s the step and interval leave 1.54 % and the rig's S
        // is predicted at 1.10 %: there is room to raise it
        assert_eq!(setting.value > rig, rate > 1e-3, "{rate:e}: {advice}");
        let spent: f64 = advice.settings.iter().map(|s| s.predicted_error).sum();
        if setting.value > rig {
            assert!(spent <= DEFAULT_TOLERANCE * (1.0 + 1e-9), "{rate:e}: {spent}");
            let step_and_lag = advice.settings[0].predicted_error + advice.settings[1].predicted_error;
            assert!(
                setting.predicted_error >= DEFAULT_TOLERANCE - step_and_lag - 1e-3,
                "{rate:e}"
            );
        }
    }
    let fixed = CompressionSpec {
        time_scale: TimeScale::Fixed(5.0),
        ..reduced(4e-2)
    };
    let advice = advise(&fixed, DEFAULT_TOLERANCE).expect("valid");
    assert_eq!(advice.spec.time_scale, TimeScale::Fixed(5.0));
}

/// A binary collision: the advised step is the largest fraction f of the
/// scan whose enveloped restitution error is within the tolerance (0.33 at
/// 2 %, 0.53 at 4 %); the collision itself, against Walton–Braun's closed
/// form e = √(K₁/K₂) = 0.5, stays within 2 % at every fraction of the scan
/// up to 0.33 and leaves it at 0.34, so the envelope is the simulation's;
/// a spin of v/r carries 2/7 of the energy (I ω² against m v²,
/// I = 2/5 m r²); friction is kept only for a spin across the line of
/// centres; and the restitution of the advised model (frictionless, at the
/// advised step) stays within the tolerance of the full model's (the snow
/// laws' friction, at the default 0.2 of the critical step).
#[test]
fn the_advised_collision_keeps_its_restitution_within_the_tolerance() {
    use snow_integrate::VelocityVerlet;
    use snow_lab::advisor::{advise_collision, CollisionScene};
    use snow_lab::laws::SnowLaws;
    use snow_lab::study::{collision_scene, run_collision};
    let scene = CollisionScene {
        radius_m: 0.5e-3,
        approach_speed_m_s: 0.1,
        angular_velocity_rad_s: 0.0,
        spin_across: false,
    };
    let advice = advise_collision(&scene, DEFAULT_TOLERANCE).expect("valid");
    assert!(!advice.friction);
    assert!(
        rel(advice.time_step_safety, 0.33) < 1e-12,
        "{}",
        advice.time_step_safety
    );
    let wider = advise_collision(&scene, 0.04).expect("valid");
    assert!(rel(wider.time_step_safety, 0.53) < 1e-12, "{}", wider.time_step_safety);
    let laws = SnowLaws::default();
    let e = laws.contact_restitution;
    let error_at = |f: f64| {
        let mut sim = collision_scene(Box::new(VelocityVerlet::new()), f, &laws, false).expect("builds");
        rel(run_collision(&mut sim).restitution, e)
    };
    for k in 15..=33 {
        let f = k as f64 / 100.0;
        assert!(error_at(f) < DEFAULT_TOLERANCE, "{f}: {}", error_at(f));
    }
    assert!(error_at(0.34) > DEFAULT_TOLERANCE, "{}", error_at(0.34));
    assert_eq!(advice.rotational_energy_share, 0.0);
    let spinning = CollisionScene {
        angular_velocity_rad_s: 0.1 / 0.5e-3,
        ..scene
    };
    let share = advise_collision(&spinning, DEFAULT_TOLERANCE)
        .expect("valid")
        .rotational_energy_share;
    assert!(rel(share, 2.0 / 7.0) < 1e-12, "{share}");
    let across = CollisionScene {
        spin_across: true,
        ..spinning
    };
    assert!(advise_collision(&across, DEFAULT_TOLERANCE).expect("valid").friction);
    let full = run_collision(&mut collision_scene(Box::new(VelocityVerlet::new()), 0.2, &laws, true).expect("builds"));
    let scene_of = collision_scene(Box::new(VelocityVerlet::new()), advice.time_step_safety, &laws, false);
    let advised = run_collision(&mut scene_of.expect("builds"));
    eprintln!(
        "restitution: full {:.6}, advised {:.6} at {:.3}",
        full.restitution, advised.restitution, advice.time_step_safety
    );
    assert!(rel(advised.restitution, full.restitution) < DEFAULT_TOLERANCE);
    let e = advise_collision(&CollisionScene { radius_m: 0.0, ..scene }, 0.02).expect_err("refused");
    assert!(e.to_string().contains("grain radius"), "{e}");
}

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
/// relaxes less than the tolerance (a tolerance just above or below the
/// relaxation flips it); sintering off when twice the growth is below it.
/// A tolerance outside (0, 1] and a still platen are refused.
#[test]
fn each_law_is_switched_off_exactly_below_its_threshold() {
    let fast = reduced(4e-2);
    let advice = advise(&fast, DEFAULT_TOLERANCE).expect("valid");
    let off: Vec<&str> = advice.switched_off().map(|d| d.law).collect();
    assert_eq!(off, ["sintering", "bond formation"], "{advice}");
    assert_eq!(advice.spec.formation_time, 0.0);
    assert_eq!(advice.spec.sintering, Sintering::None);
    assert!(advice.spec.creep);
    let share = advice.creep_relaxation;
    assert!(!advise(&fast, share * 1.001).expect("valid").spec.creep);
    assert!(advise(&fast, share * 0.999).expect("valid").spec.creep);
    let slow = reduced(4e-6);
    let advice = advise(&slow, DEFAULT_TOLERANCE).expect("valid");
    assert!(advice.spec.formation_time > 0.0 && advice.spec.creep, "{advice}");
    let growth = 2.0 * advice.neck_growth;
    assert_eq!(
        advise(&slow, growth * 1.001).expect("valid").spec.sintering,
        Sintering::None
    );
    assert_eq!(
        advise(&slow, growth * 0.999).expect("valid").spec.sintering,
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
/// the 2 % tolerance of the full model's.
#[test]
fn the_advised_model_keeps_the_peak_within_the_tolerance() {
    for rate in [4e-2, 4.6e-5] {
        let full = reduced(rate);
        let advice = advise(&full, DEFAULT_TOLERANCE).expect("valid");
        let peak = |spec: &CompressionSpec| {
            let r = run(spec, &mut |_, _| Ok(())).expect("runs");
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

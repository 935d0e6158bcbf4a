//! The grown sample with its calibrated neck strength (docs/calibration.md),
//! reduced: a fast test is brittle and fails at the measured brittle
//! failure strain, a slow one is ductile and breaks no bond.

use snow_lab::laws::CALIBRATED_NECK_STRENGTH;
use snow_lab::rig::compression::{run, CompressionResult, CompressionSpec, Regime};
use snow_lab::sample::SampleSpec;

fn grown(strain_rate: f64) -> CompressionSpec {
    CompressionSpec {
        sample: SampleSpec::reduced_grown(),
        strain_rate,
        bond_strength: CALIBRATED_NECK_STRENGTH,
        final_strain: 0.003,
        ..CompressionSpec::default()
    }
}

fn compress(strain_rate: f64) -> CompressionResult {
    let result = run(&grown(strain_rate), &mut |_, _| Ok(())).expect("the test runs");
    let s = &result.summary;
    eprintln!(
        "{strain_rate:e} 1/s: peak {:.3e} Pa at {:.2e}, {} drops (deepest {:.2}), {}, {} of {} bonds broken, {} grains",
        s.peak_stress_pa, s.strain_at_peak, s.stress_drops, s.deepest_drop, s.regime, s.broken_bonds, s.bonds, s.grains
    );
    result
}

/// At 4e-2 1/s the grown sample is brittle with its peak at a strain in
/// the window of brittle snow, 4e-4 to 2e-3 (Schweizer 1998: 0.05–0.1 %;
/// the sourced 1.1 MPa necks fail at 8e-5), and its stress falls below
/// half of its peak after it. At 4.6e-5 1/s, Glen creep of the strong necks
/// relaxes them before they break: ductile, no bond broken, no fall of
/// more than 5 % of the running peak after yield, the peak at least
/// twice as late.
#[test]
fn the_calibrated_grown_sample_is_brittle_fast_and_ductile_slow() {
    let fast = compress(4e-2);
    let f = &fast.summary;
    assert_eq!(f.regime, Regime::Brittle);
    assert!(
        (4e-4..=2e-3).contains(&f.strain_at_peak),
        "brittle failure strain {:e}",
        f.strain_at_peak
    );
    let after_peak = fast
        .records
        .iter()
        .filter(|r| r.strain > f.strain_at_peak)
        .map(|r| r.stress_pa)
        .fold(f64::INFINITY, f64::min);
    assert!(
        after_peak < 0.5 * f.peak_stress_pa,
        "the stress after the peak falls only to {:.2} of it",
        after_peak / f.peak_stress_pa
    );
    let slow = compress(4.6e-5);
    let s = &slow.summary;
    assert_eq!(s.regime, Regime::Ductile);
    assert_eq!(s.broken_bonds, 0);
    assert!(s.deepest_drop_after_yield < 0.05, "{:.3}", s.deepest_drop_after_yield);
    assert!(
        s.strain_at_peak > 2.0 * f.strain_at_peak,
        "{:e} vs {:e}",
        s.strain_at_peak,
        f.strain_at_peak
    );
}

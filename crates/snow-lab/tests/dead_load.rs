//! Settlement under a dead load, reduced: the platen holds its load, a
//! sample without creep stops settling, and a sample whose necks creep by
//! Glen's law alone settles at a rate that scales as the load to Glen's
//! exponent n = 3 (Glen 1955): a network of power-law viscous elements
//! under a load k σ carries k times the stresses at every neck, so its
//! steady rate is k^n times as fast.

use snow_lab::laws::CALIBRATED_NECK_STRENGTH;
use snow_lab::rig::compression::{CompressionSpec, Sintering, TimeScale};
use snow_lab::rig::dead_load::{run_dead_load, DeadLoadResult, DeadLoadSpec};
use snow_lab::sample::SampleSpec;

fn settle(stress_pa: f64, creep: bool) -> DeadLoadResult {
    let spec = DeadLoadSpec {
        test: CompressionSpec {
            sample: SampleSpec::reduced_grown(),
            bond_strength: CALIBRATED_NECK_STRENGTH,
            creep,
            sintering: Sintering::None,
            formation_time: 0.0,
            // the inertial number stays below 2e-4 (limit 1e-3)
            time_scale: TimeScale::Fixed(5e7),
            ..CompressionSpec::default()
        },
        stress_pa,
        duration_s: 2e5,
        ramp_steps: 500,
        records: 100,
    };
    let laws = spec.test.snow_laws().bundle().expect("the snow laws");
    let result = run_dead_load(&spec, &laws, &mut |_, _| Ok(())).expect("the test runs");
    let s = &result.summary;
    eprintln!(
        "{stress_pa:e} Pa, creep {creep}: strain {:.3e}, rate {:.4e} 1/s, viscosity {:.3e} Pa s, I {:.1e}",
        s.final_strain, s.settlement_rate, s.viscosity_pa_s, s.max_inertial_number
    );
    result
}

#[test]
fn the_settlement_rate_scales_as_the_load_to_glens_exponent() {
    let one = settle(1e3, true);
    let two = settle(2e3, true);
    let ratio = two.summary.settlement_rate / one.summary.settlement_rate;
    // 2^3 = 8; the residue of the elastic transient and the change of
    // geometry over 6e-4 strain stay below 3 %
    assert!((ratio / 8.0 - 1.0).abs() < 0.03, "rate ratio {ratio:.3} against 8");
    for r in &two.records[10..] {
        assert!(
            (r.stress_pa / r.load_pa - 1.0).abs() < 0.01,
            "platen stress {:.2} Pa under {:.2} Pa at {:.0} s",
            r.stress_pa,
            r.load_pa,
            r.physical_time_s
        );
    }
}

#[test]
fn without_creep_the_sample_stops_settling() {
    let elastic = settle(2e3, false);
    let records = &elastic.records;
    let last = records[records.len() - 1].strain;
    let half = records[records.len() / 2].strain;
    // the creeping sample settles by 3e-4 over the second half (above)
    assert!(last > 0.0, "the load compresses the sample: strain {last:e}");
    assert!(
        (last - half).abs() < 1e-3 * last,
        "strain {half:.4e} at half time, {last:.4e} at the end"
    );
}

#[test]
fn a_load_out_of_range_is_refused_with_its_value() {
    for (stress, duration) in [(-1e3, 1e4), (f64::NAN, 1e4), (1e3, 0.0)] {
        let spec = DeadLoadSpec {
            stress_pa: stress,
            duration_s: duration,
            ..DeadLoadSpec::default()
        };
        let laws = spec.test.snow_laws().bundle().expect("the snow laws");
        let err = run_dead_load(&spec, &laws, &mut |_, _| Ok(())).expect_err("refused");
        let text = err.to_string();
        assert!(
            text.starts_with("dead") && (text.contains("valid range") || text.contains("finite")),
            "{text}"
        );
    }
}

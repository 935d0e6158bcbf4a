//! Neck growth against the Kuczynski / Hobbs–Mason law (docs/references.md).

use proptest::prelude::*;
use snow_bond::creep::{GlenCreep, GAS_CONSTANT, ZERO_CELSIUS};
use snow_bond::{HobbsMason, Neck, SinteringLaw};

const R: f64 = 0.5e-3;

fn neck(x: f64) -> Neck {
    Neck::new(x, R, 0.5 * R, 0.0)
}

/// Grows a neck from x0 over `times` (s), one exact step between
/// successive times; returns x/r at each.
fn history(law: &HobbsMason, x0: f64, celsius: f64, times: &[f64]) -> Vec<f64> {
    let mut x = x0;
    let mut t = 0.0;
    times
        .iter()
        .map(|&ti| {
            x = law.grow(&neck(x), &at(ZERO_CELSIUS + celsius), ti - t);
            t = ti;
            x / R
        })
        .collect()
}

/// From a tiny neck, x/r against t has the log–log slope 1/n (within 2 %)
/// over three decades, at −2, −10 and −20 °C.
#[test]
fn neck_ratio_grows_with_the_law_exponent() {
    let law = HobbsMason::default();
    let times: Vec<f64> = (0..=12).map(|k| 1e2 * 10f64.powf(k as f64 / 4.0)).collect();
    for celsius in [-2.0, -10.0, -20.0] {
        let ratio = history(&law, 1e-6 * R, celsius, &times);
        let n = times.len() - 1;
        let slope = (ratio[n] / ratio[0]).ln() / (times[n] / times[0]).ln();
        eprintln!(
            "{celsius} °C: x/r {:.4} -> {:.4}, slope {slope:.5} (1/n = 0.2)",
            ratio[0], ratio[n]
        );
        assert!(
            ((slope - 1.0 / law.exponent()) * law.exponent()).abs() < 0.02,
            "slope {slope}"
        );
    }
}

/// Warmer necks grow faster, by the Arrhenius factor of the law: the growth
/// of xⁿ in one step at −2 °C over that at −20 °C is
/// exp((Q/R)(1/T₂₀ − 1/T₂)).
#[test]
fn warmer_necks_grow_faster_by_the_arrhenius_factor() {
    let law = HobbsMason::default();
    let (warm, cold) = (ZERO_CELSIUS - 2.0, ZERO_CELSIUS - 20.0);
    let x0 = 0.05 * R;
    let dt = 3600.0;
    let grow_n = |t: f64| law.grow(&neck(x0), &at(t), dt).powi(5) - x0.powi(5);
    let ratio = grow_n(warm) / grow_n(cold);
    let want = ((41.4e3 / GAS_CONSTANT) * (1.0 / cold - 1.0 / warm)).exp();
    assert!(ratio > 1.0);
    assert!(((ratio - want) / want).abs() < 1e-9, "{ratio} vs {want}");
}

/// The neck stops at the bound, and the exact integration makes the result
/// independent of the step: one step of a day equals 1000 steps.
#[test]
fn growth_stops_at_the_bound_and_does_not_depend_on_the_step() {
    let law = HobbsMason::default().with_max_ratio(0.4).expect("valid");
    let day = 86_400.0;
    let one = law.grow(&neck(0.05 * R), &at(ZERO_CELSIUS - 10.0), day);
    let mut x = 0.05 * R;
    for _ in 0..1000 {
        x = law.grow(&neck(x), &at(ZERO_CELSIUS - 10.0), day / 1000.0);
    }
    assert!(((one - x) / x).abs() < 1e-12, "{one:e} vs {x:e}");
    let year = law.grow(&neck(0.05 * R), &at(ZERO_CELSIUS - 2.0), 3.2e7);
    assert_eq!(year, 0.4 * R);
    assert_eq!(
        law.grow(&neck(0.5 * R), &at(ZERO_CELSIUS - 2.0), day),
        0.5 * R,
        "a neck beyond the bound keeps its size"
    );
    // the default reaches x/r = 0.3 after one day at −10 °C from nothing
    let d = HobbsMason::default().grow(&neck(0.0), &at(ZERO_CELSIUS - 10.0), day) / R;
    assert!((d - 0.3).abs() < 1e-3, "x/r after a day {d}");
    assert!(HobbsMason::new(1.0, 3.0, 1e-18, 263.15, 4e4).is_err());
    assert!(HobbsMason::default().with_max_ratio(1.5).is_err());
}

/// Pressure sintering: under a compressive force the neck grows faster,
/// and without free sintering x^(2k+1) grows linearly at
/// (2k+1)(c_h R*/2) b (F/π)^k; in tension nothing changes.
#[test]
fn compression_speeds_up_neck_growth() {
    let creep = GlenCreep::cuffey_paterson();
    let t = ZERO_CELSIUS - 10.0;
    // free growth made negligible by a tiny B*
    let law = HobbsMason::new(5.0, 3.0, 1e-60, t, 0.0)
        .expect("valid")
        .with_pressure_sintering(creep.clone(), 1.0)
        .expect("valid");
    let (x0, force, dt) = (0.1 * R, 0.05, 100.0);
    let pressed = {
        let mut v = neck(x0);
        v.compression = force;
        v
    };
    let x = law.grow(&pressed, &at(t), dt);
    let b = snow_bond::creep::CreepLaw::uniaxial_coefficient(&creep, t);
    let want = (x0.powi(7) + 7.0 * 0.5 * (0.5 * R) * b * (force / std::f64::consts::PI).powi(3) * dt).powf(1.0 / 7.0);
    assert!(x > x0);
    assert!(((x - want) / want).abs() < 1e-9, "{x:e} vs {want:e}");
    assert_eq!(
        law.grow(&neck(x0), &at(t), dt),
        x0,
        "no growth without compression or free sintering"
    );
}

proptest! {
    /// Sintering never shrinks a neck and never passes its bound.
    #[test]
    fn sintering_never_shrinks_a_neck(
        ratio in 0.0f64..1.2,
        log_dt in -6.0f64..9.0,
        celsius in -40.0f64..0.0,
        compression in 0.0f64..1.0,
    ) {
        let law = HobbsMason::default()
            .with_pressure_sintering(GlenCreep::cuffey_paterson(), 1.0)
            .expect("valid");
        let n = { let mut v = neck(ratio * R); v.compression = compression; v };
        let x = law.grow(&n, &at(ZERO_CELSIUS + celsius), 10f64.powf(log_dt));
        prop_assert!(x >= n.radius);
        prop_assert!(x <= R.max(n.radius));
        prop_assert!(x.is_finite());
    }
}

/// A step at absolute temperature `temperature_k` (K), for the laws that
/// read it from their context.
fn at(temperature_k: f64) -> snow_core::StepContext {
    let environment = snow_core::Environment::new(temperature_k, 1.0).expect("a temperature of ice");
    snow_core::StepContext::new(0.0, 0.0).in_environment(environment)
}

proptest! {
    /// The lens of two overlapping spheres: its rim, a circle of radius a
    /// in the plane normal to the line of centres, lies on both spheres
    /// (to 1e-9 of the radius), and a is the same seen from either grain.
    #[test]
    fn the_lens_rim_lies_on_both_spheres(
        ri in 0.2e-3..1.0e-3f64,
        rj in 0.2e-3..1.0e-3f64,
        overlap in 0.01..0.9f64,
    ) {
        let d = (ri - rj).abs() + (1.0 - overlap) * (ri + rj - (ri - rj).abs());
        let a = snow_bond::sintering::lens_radius(ri, rj, d);
        prop_assert!((a - snow_bond::sintering::lens_radius(rj, ri, d)).abs() <= 1e-12 * ri.max(rj));
        // the plane of the rim, from grain i's centre along the line of centres
        let z = (d * d - rj * rj + ri * ri) / (2.0 * d);
        prop_assert!(((a * a + z * z).sqrt() - ri).abs() < 1e-9 * ri);
        prop_assert!(((a * a + (d - z) * (d - z)).sqrt() - rj).abs() < 1e-9 * rj);
        prop_assert!(a <= ri.min(rj) * (1.0 + 1e-12));
    }
}

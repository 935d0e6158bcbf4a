//! The speed-against-accuracy studies, reduced: each runs, its errors
//! follow the closed forms' expectations, and its files are written.

use snow_lab::study::{self, StudySize, StudyTable, STUDIES};

fn point(table: &StudyTable, method: &str, setting: f64) -> (f64, bool) {
    let p = table
        .of(method)
        .find(|p| p.setting == setting)
        .unwrap_or_else(|| panic!("no point {method} at {setting}"));
    (p.error, p.diverged)
}

/// Restitution and contact duration converge to the closed forms as the
/// step shrinks (at 0.05 of the critical step within 1e-3 of them), and
/// symplectic Euler gives velocity Verlet's positions (a run that starts
/// in free flight: leapfrog is velocity Verlet with staggered
/// velocities), hence the same errors to 1e-12.
#[test]
fn the_collision_study_converges_to_the_closed_forms() {
    let table = (study::find("collision-step").expect("known").run)(StudySize::Reduced).expect("runs");
    for quantity in ["restitution", "duration"] {
        let vv = format!("velocity Verlet: {quantity}");
        let (coarse, _) = point(&table, &vv, 0.2);
        let (fine, diverged) = point(&table, &vv, 0.05);
        eprintln!("{quantity}: error {coarse:.2e} at 0.2, {fine:.2e} at 0.05 of the critical step");
        assert!(
            !diverged && fine < 1e-3 && fine < coarse,
            "{quantity}: {fine} vs {coarse}"
        );
        let (se, _) = point(&table, &format!("symplectic Euler: {quantity}"), 0.05);
        assert!((se - fine).abs() < 1e-12, "{quantity}: {se} vs {fine}");
    }
}

/// On the spinning pair, velocity Verlet's energy drift falls as Δt²
/// (25 × from 0.5 to 0.1 of the critical step, within 15–35) and
/// symplectic Euler's as Δt (5 ×, within 3–9): their orders.
#[test]
fn the_rotation_study_shows_each_scheme_s_order() {
    let table = (study::find("rotation").expect("known").run)(StudySize::Reduced).expect("runs");
    for (method, lo, hi) in [
        ("velocity Verlet: energy", 15.0, 35.0),
        ("symplectic Euler: energy", 3.0, 9.0),
    ] {
        let (coarse, _) = point(&table, method, 0.5);
        let (fine, diverged) = point(&table, method, 0.1);
        let ratio = coarse / fine;
        eprintln!("{method}: drift {coarse:.2e} at 0.5, {fine:.2e} at 0.1, ratio {ratio:.1}");
        assert!(!diverged && ratio > lo && ratio < hi, "{method}: ratio {ratio}");
    }
}

/// Both creep schemes relax to the closed form within 1 % at 0.1 τ_r;
/// at 5 τ_r, past the explicit limit 2 τ_r, forward Euler is off by more
/// than half and backward Euler within 30 %.
#[test]
fn the_creep_study_shows_the_explicit_limit() {
    let table = (study::find("creep-update").expect("known").run)(StudySize::Reduced).expect("runs");
    for method in ["backward Euler", "forward Euler"] {
        let (e, _) = point(&table, method, 0.1);
        assert!(e < 0.01, "{method} at 0.1 τ_r: {e}");
    }
    let (fe, _) = point(&table, "forward Euler", 5.0);
    let (be, diverged) = point(&table, "backward Euler", 5.0);
    eprintln!("at 5 τ_r: forward {fe:.2e}, backward {be:.2e}");
    assert!(fe > 0.5, "forward Euler at 5 τ_r: {fe}");
    assert!(!diverged && be < 0.3, "backward Euler at 5 τ_r: {be}");
}

/// Every study is listed by a distinct name, an unknown one is refused
/// with the list, and a table is written as CSV, SVG and PNG.
#[test]
fn studies_are_found_by_name_and_written() {
    let mut names: Vec<&str> = STUDIES.iter().map(|s| s.name).collect();
    names.dedup();
    assert_eq!(names.len(), STUDIES.len());
    let err = study::find("no-such-study").expect_err("unknown").to_string();
    assert!(err.contains("no-such-study") && err.contains("collision-step"), "{err}");
    let table = (study::find("creep-update").expect("known").run)(StudySize::Reduced).expect("runs");
    let dir = std::env::temp_dir().join(format!("snow-dem-study-{}", std::process::id()));
    study::write(&table, &dir).expect("written");
    let csv = std::fs::read_to_string(dir.join("study.csv")).expect("csv");
    assert_eq!(
        csv.lines().next(),
        Some("method,dt_over_tau_r,relative_error,diverged,wall_s")
    );
    assert_eq!(csv.lines().count(), 1 + table.points.len());
    for f in ["study.svg", "study.png"] {
        assert!(std::fs::metadata(dir.join(f)).expect(f).len() > 1000, "{f}");
    }
    std::fs::remove_dir_all(&dir).expect("cleaned up");
}

/// Density scaling by D is time scaling by S = D (masses × D², every time
/// D times longer: the same equations), so the two give the same curve
/// error to 1e-6 of the peak; and quadrupling S from 16 to 64 moves the
/// loading curve and peak by less than a fifth of the peak (measured 5 %).
#[test]
fn density_scaling_is_time_scaling_on_a_compression_run() {
    let table = (study::find("time-scale").expect("known").run)(StudySize::Reduced).expect("runs");
    let (s, _) = point(&table, "time scaling S", 64.0);
    let (d, _) = point(&table, "density scaling D", 64.0);
    eprintln!("S = 64 against 16: {s:.3e}; D = 4 at S = 16: {d:.3e}");
    assert!(s > 0.0 && s < 0.2, "{s}");
    assert!((s - d).abs() < 1e-6, "{s} vs {d}");
}

/// The bonded cantilever relaxes to Timoshenko's tip deflection and
/// rotation within 1e-4 with either scheme at 0.5 and 0.2 of the critical
/// step: tighter than the shear term Pℓ/(κGA), 0.14 % of the deflection.
#[test]
fn the_cantilever_study_meets_timoshenko() {
    let table = (study::find("cantilever-step").expect("known").run)(StudySize::Reduced).expect("runs");
    assert_eq!(table.points.len(), 8);
    for p in &table.points {
        eprintln!("{} at {}: {:.3e}", p.method, p.setting, p.error);
        assert!(
            !p.diverged && p.error < 1e-4,
            "{} at {}: {:e}",
            p.method,
            p.setting,
            p.error
        );
    }
}

/// The bonded packing at 0.7 of the critical step draws the curve of
/// the rig's default 0.35 within 1 % (measured 0.4 % against 0.1); a
/// packing past its limit is off by a third (`compression-step` at 0.9).
#[test]
fn the_packing_runs_at_twice_the_default_step() {
    let table = (study::find("compression-step").expect("known").run)(StudySize::Reduced).expect("runs");
    let (e, _) = point(&table, "velocity Verlet", 0.7);
    eprintln!("0.7 against 0.35 of the critical step: {e:.3e}");
    assert!(e < 0.01, "{e}");
}

/// Creep, sintering and formation looked at every 16th step in the slow
/// test (4.6e-5 1/s) move its curve by a measurable lag within the
/// advisor's lag model c (k − 1) S Δt / τ_r (c = 0.07, S Δt from the
/// advisor's estimate of the step at the rig's 0.35): above a tenth of the
/// prediction (a lag that changed nothing would give 0) and below 1.2
/// times it.
#[test]
fn the_slow_law_lag_follows_the_advisor_s_model() {
    use snow_lab::advisor::{advise, LAG_COEFFICIENT};
    use snow_lab::laws::CALIBRATED_NECK_STRENGTH;
    use snow_lab::rig::compression::{time_scale_for, CompressionSpec};
    use snow_lab::sample::SampleSpec;
    let table = (study::find("slow-laws").expect("known").run)(StudySize::Reduced).expect("runs");
    let (e, _) = point(&table, "4.6e-5 1/s", 16.0);
    let spec = CompressionSpec {
        sample: SampleSpec::reduced_grown(),
        strain_rate: 4.6e-5,
        bond_strength: CALIBRATED_NECK_STRENGTH,
        final_strain: 0.003,
        ..CompressionSpec::default()
    };
    let advice = advise(&spec, 0.02).expect("valid");
    let scaled_step = time_scale_for(&spec) * spec.time_step_safety * advice.critical_step_s;
    let predicted = LAG_COEFFICIENT * 15.0 * scaled_step / advice.relaxation_time_s;
    eprintln!("k = 16: {e:.3e}, predicted {predicted:.3e}");
    assert!(e > 0.1 * predicted && e < 1.2 * predicted, "{e} vs {predicted}");
}

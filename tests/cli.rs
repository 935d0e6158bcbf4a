//! The command line on refused input: each bad flag or scene key is
//! refused with its name, its value and its valid range, exit code 2, and
//! the output folder left as it was; a run that starts replaces an earlier
//! run's files as a whole.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh folder holding an earlier run's series (`stress_strain.csv`
/// with the text "earlier run").
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("snow-dem-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temporary folder");
    std::fs::write(dir.join("stress_strain.csv"), "earlier run").expect("written");
    dir
}

/// The files of `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("readable")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Runs `snow-dem` with `args`; its exit code and standard error.
fn snow_dem(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_snow-dem"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `compress` with `args` into a folder holding an earlier run: exit code
/// 2, each of `words` in the message, and the folder as it was.
fn refused(name: &str, args: &[&str], words: &[&str]) {
    refused_by("compress", name, args, words);
}

/// [`refused`] for the command `command`.
fn refused_by(command: &str, name: &str, args: &[&str], words: &[&str]) {
    let dir = folder(name);
    let out = dir.to_string_lossy().into_owned();
    let mut all = vec![command];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", &out]);
    let (code, message) = snow_dem(&all);
    assert_eq!(code, 2, "{args:?}: exit code {code}: {message}");
    for w in words {
        assert!(message.contains(w), "{args:?}: {w:?} not in {message}");
    }
    assert_eq!(listing(&dir), ["stress_strain.csv"], "{args:?} wrote into the folder");
    let kept = std::fs::read_to_string(dir.join("stress_strain.csv")).expect("kept");
    assert_eq!(kept, "earlier run", "{args:?} touched the earlier run's series");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn out_of_range_flags_are_refused_before_anything_is_written() {
    refused(
        "warm",
        &["--temperature", "5"],
        &["temperature", "278.15", "(0, 273.15]"],
    );
    refused("nan", &["--temperature", "NaN"], &["temperature", "NaN", "finite"]);
    refused("rate", &["--strain-rate", "-1"], &["strain rate", "-1", "(0, inf)"]);
    refused("radius", &["--grain-radius", "-1"], &["grain radius", "-1", "(0, inf)"]);
    refused("density", &["--density", "-5"], &["snow density", "-5", "(0, inf)"]);
    refused("ice", &["--density", "1000"], &["solid fraction", "1.09", "(0, 0.7)"]);
    refused("strain", &["--final-strain", "2"], &["final strain", "2", "(0, 0.9]"]);
    refused(
        "neck",
        &["--bond-ratio", "2"],
        &["bond radius / grain radius", "2", "(0, 1]"],
    );
    refused("scale", &["--time-scale", "0.5"], &["--time-scale", "0.5", "[1, inf)"]);
    refused("age", &["--age", "-1"], &["sample age", "-1", "[0, inf)"]);
    refused(
        "tolerance",
        &["--advise", "--advise-tolerance", "3"],
        &["advisor tolerance", "3", "(0, 1]"],
    );
}

/// The step above the critical step, a slow-law interval of 0, an N_b the
/// density cannot hold, and a grain count beyond the machine's memory
/// (today's 5e9 grains would need 9.5 TiB).
#[test]
fn impossible_scenes_are_refused_before_anything_is_written() {
    refused(
        "step",
        &["--time-step-safety", "1.5"],
        &["time-step safety", "1.5", "(0, 1]"],
    );
    refused(
        "interval",
        &["--slow-law-interval", "0"],
        &["slow-law interval", "0", "[1, inf)"],
    );
    refused("nb", &["--bonds-per-grain", "12"], &["bonds per grain", "12", "4.5"]);
    refused(
        "memory",
        &["--grains", "5000000000"],
        &["--grains", "5000000000", "valid range [10, "],
    );
    refused("few", &["--grains", "3"], &["--grains", "3", "at least 10"]);
    refused("word", &["--strain-rate", "fast"], &["--strain-rate", "fast"]);
    refused("flag", &["--no-such-flag", "1"], &["--no-such-flag"]);
}

/// A scene file with an unknown key, a key of the wrong type, or a law
/// setting beside the law section that replaces it.
#[test]
fn bad_scene_files_are_refused_before_anything_is_written() {
    let dir = std::env::temp_dir().join(format!("snow-dem-cli-{}-scenes", std::process::id()));
    std::fs::create_dir_all(&dir).expect("folder");
    let scenes = [
        ("unknown", "strain_rate = 4e-2\nbogus = 1\n", vec!["bogus"]),
        ("type", "strain_rate = \"fast\"\n", vec!["strain_rate", "fast"]),
        ("range", "temperature = 3.0\n", vec!["temperature", "(0, 273.15]"]),
        (
            "both",
            "bond_strength = 1e6\n[bond.rupture]\nlaw = \"MaxStress\"\n",
            vec!["bond_strength", "[bond.rupture]"],
        ),
    ];
    for (name, text, words) in scenes {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, text).expect("scene written");
        let p = path.to_string_lossy().into_owned();
        refused(&format!("scene-{name}"), &["--scene", &p], &words);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run that starts removes the earlier run's files first: the old
/// advice and snapshot are gone, the new series has its header and its
/// records, and the summary's peak is the series' largest stress.
#[test]
fn a_run_replaces_the_earlier_run_s_files() {
    let dir = folder("replace");
    std::fs::create_dir_all(dir.join("vtk")).expect("folder");
    std::fs::write(dir.join("vtk").join("old.vtk"), "old").expect("written");
    std::fs::write(dir.join("advice.json"), "{}").expect("written");
    let out = dir.to_string_lossy().into_owned();
    let (code, message) = snow_dem(&[
        "compress",
        "--grains",
        "200",
        "--final-strain",
        "0.0005",
        "--records",
        "5",
        "--out",
        &out,
    ]);
    assert_eq!(code, 0, "{message}");
    assert!(!dir.join("advice.json").exists() && !dir.join("vtk").join("old.vtk").exists());
    let series = std::fs::read_to_string(dir.join("stress_strain.csv")).expect("series");
    assert!(series.starts_with("strain,stress_pa"), "{series}");
    assert_eq!(series.lines().count(), 6, "header and five records");
    // the summary's peak is the series' largest stress, bit for bit
    let peak = series
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).expect("stress").parse::<f64>().expect("number"))
        .fold(f64::MIN, f64::max);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary")).expect("json");
    assert_eq!(summary["peak_stress_pa"].as_f64(), Some(peak), "{summary}");
    assert_eq!(summary["slow_law_interval"].as_u64(), Some(1));
    assert!(summary["grains"].as_u64().is_some_and(|n| n > 100), "{summary}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A sweep with a bad rate, or settings that refuse every rate, writes
/// nothing.
#[test]
fn a_bad_sweep_is_refused_before_anything_is_written() {
    refused_by("sweep", "sweep-rates", &["--rates=-1,4e-2"], &["--rates", "(0, inf)"]);
    refused_by(
        "sweep",
        "sweep-warm",
        &["--rates", "4e-2", "--temperature", "5"],
        &["temperature", "(0, 273.15]"],
    );
    refused_by(
        "sweep",
        "sweep-tolerance",
        &["--rates", "4e-2", "--advise", "--advise-tolerance", "3"],
        &["advisor tolerance", "(0, 1]"],
    );
}

/// An advised sweep runs every rate with its advice and writes it beside
/// the rate's summary, whose step and interval are the advised ones.
#[test]
fn an_advised_sweep_writes_each_rate_s_advice() {
    let dir = folder("sweep-advised");
    let out = dir.to_string_lossy().into_owned();
    let args = [
        "sweep",
        "--rates",
        "4e-2,4.6e-5",
        "--grains",
        "200",
        "--final-strain",
        "0.0005",
        "--records",
        "5",
        "--advise",
        "--out",
        &out,
    ];
    let (code, message) = snow_dem(&args);
    assert_eq!(code, 0, "{message}");
    for rate in ["rate_4.00e-2", "rate_4.60e-5"] {
        let read = |name: &str| -> serde_json::Value {
            let text = std::fs::read_to_string(dir.join(rate).join(name)).expect("written");
            serde_json::from_str(&text).expect("json")
        };
        let (advice, summary) = (read("advice.json"), read("summary.json"));
        let settings = advice["settings"].as_array().expect("settings");
        assert_eq!(summary["time_step_safety"], settings[0]["value"], "{rate}");
        assert_eq!(
            summary["slow_law_interval"].as_f64(),
            settings[1]["value"].as_f64(),
            "{rate}"
        );
        assert_eq!(summary["time_scale"].as_f64(), settings[2]["value"].as_f64(), "{rate}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

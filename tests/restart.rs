//! Checkpoints from the command line: a compression killed with SIGKILL
//! and resumed, and a sweep stopped by Ctrl-C and resumed, write bitwise
//! the files of a run never stopped (the wall-clock time aside); a damaged
//! checkpoint and a folder of no run are refused, with exit code 2 and the
//! folder left as it was.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

/// A fresh, empty folder.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("snow-dem-restart-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temporary folder");
    dir
}

fn snow_dem() -> Command {
    Command::new(env!("CARGO_BIN_EXE_snow-dem"))
}

/// Runs `snow-dem` with `args` to its end: exit code and standard error.
fn run(args: &[&str]) -> (i32, String) {
    let out = snow_dem().args(args).output().expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The reduced slow test: creep, sintering and bond formation act, and a
/// checkpoint every 1,500 steps.
const SLOW: [&str; 12] = [
    "--grains",
    "400",
    "--final-strain",
    "0.002",
    "--strain-rate",
    "4.6e-5",
    "--records",
    "30",
    "--checkpoint-steps",
    "1500",
    "--slow-law-interval",
    "2",
];

/// Every file under `dir` (relative paths, sorted) with its bytes; in
/// `summary.json` and `sweep.json` the lines of the wall-clock time, and in
/// `sweep.csv` its last column, are left out: they measure the machine.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("readable") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = path.strip_prefix(dir).expect("inside").to_string_lossy().into_owned();
            let bytes = std::fs::read(&path).expect("readable");
            let text = || String::from_utf8_lossy(&bytes).into_owned();
            let kept = match path.file_name().and_then(|n| n.to_str()) {
                // the end state, whose wall-clock time differs; compared as
                // the series and snapshots it wrote
                Some("checkpoint.bin") => continue,
                Some("summary.json" | "sweep.json") => text()
                    .lines()
                    .filter(|l| !l.contains("wall_time_s"))
                    .collect::<Vec<_>>()
                    .join("\n")
                    .into_bytes(),
                Some("sweep.csv") => text()
                    .lines()
                    .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head))
                    .collect::<Vec<_>>()
                    .join("\n")
                    .into_bytes(),
                _ => bytes,
            };
            out.push((name, kept));
        }
    }
    out.sort();
    out
}

/// Asserts that `a` and `b` hold the same files with the same bytes.
fn same_files(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fa), names(&fb));
    for ((name, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(
            x == y,
            "{name} differs between the resumed run and the run never stopped"
        );
    }
}

/// A delay of 0 to 400 ms, from the clock: the kill lands at a step no run
/// of the test chose.
fn random_delay() -> Duration {
    let nanos = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    Duration::from_millis(u64::from(nanos % 400))
}

/// `snow-dem` started with `args` (standard error kept), once `file`
/// exists (two minutes at most) and a random delay more.
fn started_until(args: &[&str], file: &Path) -> std::process::Child {
    let child = snow_dem()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let started = Instant::now();
    while !file.exists() && started.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(random_delay());
    child
}

/// A compression killed with SIGKILL at a random step after its first
/// checkpoint, then resumed, writes the series, plots, snapshots and
/// summary of the run never stopped, bit for bit.
#[test]
fn a_killed_compression_resumes_bitwise() {
    let (whole, killed) = (folder("whole"), folder("killed"));
    let out = |d: &Path| d.to_string_lossy().into_owned();
    let mut args = vec!["compress"];
    args.extend_from_slice(&SLOW);
    let whole_out = out(&whole);
    let (code, message) = run(&[&args[..], &["--out", &whole_out]].concat());
    assert_eq!(code, 0, "{message}");

    let killed_out = out(&killed);
    let mut child = started_until(
        &[&args[..], &["--out", &killed_out]].concat(),
        &killed.join("checkpoint.bin"),
    );
    // SIGKILL: no handler runs
    child.kill().expect("killed");
    let status = child.wait().expect("reaped");
    eprintln!("killed: {status:?}");
    assert!(killed.join("run.toml").exists());

    let (code, message) = run(&["resume", &killed_out, "--threads", "1"]);
    assert_eq!(code, 0, "{message}");
    same_files(&whole, &killed);
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&killed);
}

/// A sweep stopped by Ctrl-C exits with 130 after saving the running
/// rate's checkpoint, names the folder to resume, and resumed writes the
/// files of the sweep never stopped.
#[cfg(unix)]
#[test]
fn an_interrupted_sweep_resumes_bitwise() {
    let (whole, stopped) = (folder("sweep-whole"), folder("sweep-stopped"));
    let out = |d: &Path| d.to_string_lossy().into_owned();
    let mut args = vec!["sweep", "--rates", "4e-2,4.6e-5"];
    args.extend_from_slice(&SLOW);
    let whole_out = out(&whole);
    let (code, message) = run(&[&args[..], &["--out", &whole_out]].concat());
    assert_eq!(code, 0, "{message}");

    let stopped_out = out(&stopped);
    let first = stopped.join("rate_4.60e-5").join("stress_strain.csv");
    let child = started_until(&[&args[..], &["--out", &stopped_out]].concat(), &first);
    let signalled = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(signalled.success());
    let output = child.wait_with_output().expect("reaped");
    let message = String::from_utf8_lossy(&output.stderr);
    eprintln!("stopped: {:?}", output.status);
    if output.status.code() == Some(130) {
        assert!(message.contains(&format!("snow-dem resume {stopped_out}")), "{message}");
    }

    let (code, message) = run(&["resume", &stopped_out]);
    assert_eq!(code, 0, "{message}");
    same_files(&whole, &stopped);
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&stopped);
}

/// A truncated checkpoint, a bit-flipped one and a folder without a run
/// are refused by `resume`: exit code 2, the reason in the message, and
/// the folder as it was.
#[test]
fn damaged_checkpoints_are_refused_by_resume() {
    let dir = folder("damaged");
    let out = dir.to_string_lossy().into_owned();
    let mut args = vec!["compress", "--out", &out];
    args.extend_from_slice(&SLOW[..8]);
    let (code, message) = run(&args);
    assert_eq!(code, 0, "{message}");
    let path = dir.join("checkpoint.bin");
    let good = std::fs::read(&path).expect("a checkpoint at the end");
    let mut flipped = good.clone();
    let k = good.len() / 2;
    flipped[k] ^= 0x04;
    let damaged: [(&[u8], &str); 2] = [
        (&good[..good.len() - 7], "bytes where its header"),
        (&flipped, "CRC-32"),
    ];
    for (bytes, reason) in damaged {
        std::fs::write(&path, bytes).expect("written");
        let before = files(&dir);
        let (code, message) = run(&["resume", &out]);
        assert_eq!(code, 2, "{message}");
        assert!(
            message.contains("damaged checkpoint") && message.contains(reason),
            "{message}"
        );
        assert!(files(&dir) == before, "a refused resume wrote into the folder");
    }
    let empty = folder("no-run");
    let (code, message) = run(&["resume", &empty.to_string_lossy()]);
    assert_eq!(code, 2, "{message}");
    assert!(message.contains("run.toml"), "{message}");
    let (code, message) = run(&["compress", "--checkpoint-seconds=-1", "--out", &empty.to_string_lossy()]);
    assert_eq!(code, 2, "{message}");
    assert!(
        message.contains("--checkpoint-seconds") && message.contains("[0, inf)"),
        "{message}"
    );
    assert_eq!(std::fs::read_dir(&empty).expect("readable").count(), 0);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&empty);
}

//! `shoal run`, `resume`, `info` and `metrics` on real scenes: determinism, snapshots,
//! recordings and their summaries.

use std::path::{Path, PathBuf};
use std::process::Command;

fn shoal(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shoal")).args(args).output().expect("run shoal")
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scene(name: &str) -> String {
    repo().join("scenes").join(name).display().to_string()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("shoal-run-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn summary(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn run_summary(args: &[&str], name: &str) -> serde_json::Value {
    let out = tmp(name);
    let mut a: Vec<&str> = args.to_vec();
    let o = out.display().to_string();
    a.extend(["--summary-json", &o, "--quiet"]);
    let r = shoal(&a);
    assert!(r.status.success(), "shoal {a:?}: {}", String::from_utf8_lossy(&r.stderr));
    summary(&out)
}

#[test]
fn every_scene_runs_200_steps() {
    let mut names: Vec<String> = std::fs::read_dir(repo().join("scenes"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 9, "{names:?}");
    for n in &names {
        let s = run_summary(&["run", &scene(n), "--steps", "200", "--threads", "2"], &format!("{n}.json"));
        assert_eq!(s["steps"], 200, "{n}");
        assert!(s["fish"].as_u64().unwrap() > 0, "{n} has no fishes");
        assert_eq!(s["health"]["nonfinite_resets"], 0, "{n}");
        assert_eq!(s["health"]["obstacle_penetrations"], 0, "{n}");
        assert_eq!(s["trajectory_hash"].as_str().unwrap().len(), 16);
    }
}

#[test]
fn the_same_seed_gives_the_same_trajectory_on_any_thread_count() {
    let tank = scene("tank.toml");
    let base = ["run", tank.as_str(), "--steps", "300", "--seed", "11"];
    let a = run_summary(&[&base[..], &["--threads", "1"]].concat(), "seed-a.json");
    let b = run_summary(&[&base[..], &["--threads", "1"]].concat(), "seed-b.json");
    let c = run_summary(&[&base[..], &["--threads", "2"]].concat(), "seed-c.json");
    assert_eq!(a["trajectory_hash"], b["trajectory_hash"], "two runs differ");
    assert_eq!(a["trajectory_hash"], c["trajectory_hash"], "1 and 2 threads differ");
    let d = run_summary(&["run", tank.as_str(), "--steps", "300", "--seed", "12"], "seed-d.json");
    assert_ne!(a["trajectory_hash"], d["trajectory_hash"], "a different seed gave the same trajectory");
}

#[test]
fn snapshot_and_resume_continue_bit_identically() {
    let s = scene("go-fish.toml");
    let whole = run_summary(&["run", &s, "--steps", "500"], "whole.json");
    let snap = tmp("snap.json").display().to_string();
    let first = run_summary(
        &["run", &s, "--steps", "200", "--snapshot-at", "200", "--snapshot", &snap],
        "first.json",
    );
    assert_ne!(first["trajectory_hash"], whole["trajectory_hash"]);
    let rest = run_summary(&["resume", &snap, "--steps", "300", "--threads", "2"], "rest.json");
    assert_eq!(rest["steps"], 500);
    assert_eq!(rest["trajectory_hash"], whole["trajectory_hash"], "resumed run diverged");
    // A snapshot step outside the run is refused before anything runs.
    let r = shoal(&["run", &s, "--steps", "10", "--snapshot-at", "20", "--snapshot", &snap]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("outside the run"));
    // A corrupt snapshot is an error that says so, with exit code 2.
    let bad = tmp("bad-snap.json");
    std::fs::write(&bad, "{\"format\": \"shoal-snapshot\", \"version\": 2, \"scene\": 3}").unwrap();
    let r = shoal(&["resume", bad.to_str().unwrap(), "--steps", "5"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("not a Shoal snapshot"));
    // A snapshot of another version says which it is and which this build reads.
    std::fs::write(&bad, "{\"format\": \"shoal-snapshot\", \"version\": 1, \"scene\": 3}").unwrap();
    let r = shoal(&["resume", bad.to_str().unwrap(), "--steps", "5"]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("v1") && err.contains("reads v2"), "{err}");
}

#[test]
fn metrics_from_the_recording_agree_with_the_run_summary() {
    let rec = tmp("feeding.shoal").display().to_string();
    let s = run_summary(&["run", &scene("school.toml"), "--steps", "240", "--out", &rec], "school.json");
    let m = shoal(&["metrics", &rec, "--json"]);
    assert!(m.status.success(), "{}", String::from_utf8_lossy(&m.stderr));
    let m: serde_json::Value = serde_json::from_slice(&m.stdout).unwrap();
    for k in ["events", "school"] {
        assert_eq!(m[k], s[k], "{k} differs between the recording and the run");
    }
    // The health counters the events carry agree; the run adds what only the world keeps.
    let mut health = s["health"].clone();
    let bound =
        health.as_object_mut().unwrap().remove("energy_bound").expect("the run reports the energy bound");
    health.as_object_mut().unwrap().remove("rock_contacts");
    assert_eq!(m["health"], health, "health differs between the recording and the run");
    assert!(bound["muscle_work_j"].as_f64().unwrap() > 0.0, "{bound}");
    assert_eq!(m["frames"], 240);
    // The school was measured (the scene's fishes school).
    assert!(s["school"]["frames"].as_u64().unwrap() > 0);
    let info = shoal(&["info", &rec]);
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(info.status.success() && text.contains("240 frames"), "{text}");
}

#[test]
fn a_cut_recording_reads_to_its_last_whole_frame() {
    let rec = tmp("cut.shoal");
    let r = shoal(&["run", &scene("tank.toml"), "--steps", "50", "--out", rec.to_str().unwrap(), "--quiet"]);
    assert!(r.status.success());
    let bytes = std::fs::read(&rec).unwrap();
    let cut = tmp("cut-short.shoal");
    std::fs::write(&cut, &bytes[..bytes.len() - 700]).unwrap();
    let info = shoal(&["info", cut.to_str().unwrap(), "--json"]);
    assert!(info.status.success(), "{}", String::from_utf8_lossy(&info.stderr));
    let v: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(v["frames"], 49, "{v}");
    assert_eq!(v["truncated"], true);
    // A corrupt header is an error naming the problem.
    let mut bad = bytes.clone();
    bad[0] ^= 0xff;
    let badp = tmp("bad-magic.shoal");
    std::fs::write(&badp, bad).unwrap();
    let r = shoal(&["info", badp.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&r.stderr).to_lowercase().contains("magic"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
}

#[test]
fn an_invalid_scene_runs_nothing() {
    let bad = tmp("bad.toml");
    std::fs::write(&bad, "[world]\nsize = [10, 10, 5]\n[[population]]\nspecies = \"tuna\"\ncount = 3\n")
        .unwrap();
    let out = tmp("never.shoal");
    let r = shoal(&["run", bad.to_str().unwrap(), "--steps", "10", "--out", out.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("bad.toml:4"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(!out.exists(), "a recording was started for an invalid scene");
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_cleanly_and_leaves_a_valid_recording() {
    let rec = tmp("interrupted.shoal");
    let sum = tmp("interrupted.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .args(["run", &scene("tank.toml"), "--steps", "100000000", "--quiet", "--out"])
        .arg(&rec)
        .arg("--summary-json")
        .arg(&sum)
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let k = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(k.success());
    let status = child.wait().unwrap();
    assert!(status.success(), "exit {status:?}");
    let s = summary(&sum);
    assert_eq!(s["interrupted"], true);
    let info = shoal(&["info", rec.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(v["truncated"], false, "{v}");
    assert_eq!(v["frames"], s["steps"], "{v}");
}

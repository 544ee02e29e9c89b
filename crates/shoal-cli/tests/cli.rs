//! The `shoal` binary as users and other tools call it.

use std::process::Command;

fn shoal(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shoal")).args(args).output().expect("run shoal")
}

#[test]
fn calibrate_json_has_the_documented_fields() {
    let out = shoal(&["calibrate", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["body_length"], 1.0);
    assert!(v["dt"].as_f64().unwrap() > 0.0);
    let swim = v["swim"].as_array().unwrap();
    let params: Vec<f64> = swim.iter().map(|s| s["param"].as_f64().unwrap()).collect();
    assert_eq!(params, [0.2, 0.4, 0.6, 0.8, 1.0]);
    for s in swim {
        for k in ["speed_bl_per_s", "drift_bl_per_s", "tail_amp_bl", "tail_freq_hz"] {
            assert!(s[k].is_f64(), "swim entry lacks {k}");
        }
    }
    let turns = v["turns"].as_array().unwrap();
    assert_eq!(turns.len(), 12);
    for t in turns {
        assert!(t["side"] == "left" || t["side"] == "right");
        assert!(t["requested_deg"].is_number() && t["achieved_deg"].is_f64() && t["steps"].is_u64());
        assert!(t["fins_flat_deg"].is_f64() && t["fins_flat_max_roll_deg"].is_f64());
    }
    let c = v["c_start"].as_array().unwrap();
    assert_eq!(c.len(), 6);
    assert!(c[..3].iter().all(|e| e["requested_deg"].is_null()));
    assert!(c[3..].iter().all(|e| e["requested_deg"] == 180.0));
    for k in [
        "stage1_s",
        "angle_deg",
        "duration_s",
        "max_angle_deg",
        "travel_deg",
        "speed_after_bl_per_s",
        "max_roll_deg",
    ] {
        assert!(c.iter().all(|e| e[k].is_f64()), "a c_start entry lacks {k}");
    }
    let dirs: Vec<&str> = v["pitch"].as_array().unwrap().iter().map(|p| p["dir"].as_str().unwrap()).collect();
    assert_eq!(dirs, ["up", "down"]);
    assert!(v["pitch"][0]["depth_rate_bl_per_s"].as_f64().unwrap() > 0.0);
    assert!(
        v["brake"]["brake_distance_bl"].as_f64().unwrap() < v["brake"]["coast_distance_bl"].as_f64().unwrap()
    );
    assert!(v["balance"]["max_roll_deg_during_90_turn"].as_f64().unwrap() <= 10.0);
}

#[test]
fn calibrate_writes_svg_plots() {
    let dir = std::env::temp_dir().join(format!("shoal-plot-{}", std::process::id()));
    let out = shoal(&["calibrate", "--plot", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in ["speed.svg", "turns.svg"] {
        let svg = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(
            svg.contains("<svg") && (svg.contains("<polyline") || svg.contains("<path")),
            "{f} has no curve"
        );
    }
    // The table is printed too.
    assert!(String::from_utf8_lossy(&out.stdout).contains("swim-MC"));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn bench_physics_only_reports_throughput() {
    let out =
        shoal(&["bench", "--physics-only", "--fish", "20", "--steps", "50", "--threads", "2", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["fish"], 20);
    assert_eq!(v["steps"], 50);
    assert_eq!(v["threads"], 2);
    let fsps = v["fish_steps_per_s"].as_f64().unwrap();
    let dt = v["dt"].as_f64().unwrap();
    assert!((v["realtime_fish"].as_f64().unwrap() - fsps * dt).abs() < 1e-6 * fsps);
    for k in ["motor", "forces", "integrate"] {
        assert!(v["stage_seconds"][k].as_f64().unwrap() >= 0.0);
    }
}

/// Output piped into a reader that stops early (`shoal calibrate | head -1`): the command ends
/// with success and says nothing, where `println!` panicked on the broken pipe.
#[test]
fn a_reader_that_stops_early_ends_the_command_quietly() {
    use std::io::BufRead;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .arg("calibrate")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run shoal");
    let mut first = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap()).read_line(&mut first).unwrap();
    assert!(first.starts_with("Calibration of the"), "{first}");
    // The reader is dropped here: every later write of the table meets a closed pipe.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {err}", out.status);
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_arguments_are_clear_errors() {
    let out = shoal(&["bench", "--physics-only", "--fish", "0"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least 1"));
    let out = shoal(&["calibrate", "--preset", "tuna"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown preset"));
}

// Errors read once: each failing command names the file and the cause once, and exits with
// the code `docs/cli.md` gives (2: invalid input, a bad argument, scene, recording or
// snapshot; 1: anything else, such as a file that cannot be read or written).

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("shoal-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn repo(p: &str) -> String {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(p).display().to_string()
}

/// `shoal ARGS` exits with `code`, prints nothing on stdout, and its stderr is one `error:`
/// line (clap adds a hint line to its usage errors) holding each of `once` exactly once.
fn fails(args: &[&str], code: i32, once: &[&str]) {
    let out = shoal(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "shoal {args:?}: {stderr}");
    assert!(
        stderr.starts_with("error: ") && stderr.matches("error:").count() == 1,
        "shoal {args:?}: not one `error:` line: {stderr}"
    );
    assert!(out.stdout.is_empty(), "shoal {args:?} printed {}", String::from_utf8_lossy(&out.stdout));
    for s in once {
        assert_eq!(stderr.matches(s).count(), 1, "shoal {args:?}: {s:?} not exactly once in {stderr}");
    }
}

const NO_FILE: &str = "No such file or directory";

#[test]
fn run_errors_name_the_file_and_cause_once_with_the_documented_code() {
    fails(
        &["run", "--steps", "5", "--out", "no/such/folder/x.shoal"],
        1,
        &["no/such/folder/x.shoal", NO_FILE],
    );
    fails(
        &["run", "--steps", "5", "--summary-json", "no/such/folder/s.json"],
        1,
        &["no/such/folder/s.json", NO_FILE],
    );
    fails(
        &["run", "--steps", "5", "--snapshot-at", "2", "--snapshot", "no/such/folder/s.json"],
        1,
        &["no/such/folder/s.json", NO_FILE],
    );
    fails(&["run", "no/such/scene.toml"], 1, &["no/such/scene.toml", NO_FILE]);
    let bad = repo("tests/bad_scenes/bad-color.toml");
    fails(&["run", &bad], 2, &[&bad, "species[0].colors.body"]);
    fails(&["run", "--record-every", "0"], 2, &["--record-every"]);
    fails(&["run", "--steps", "10", "--snapshot-at", "11", "--snapshot", "x.json"], 2, &["--snapshot-at 11"]);
    fails(&["run", "--duration", "NaN"], 2, &["--duration"]);
    // clap's own usage errors are 2 as well.
    fails(&["run", "--steps", "many"], 2, &["--steps"]);
}

#[test]
fn resume_errors_name_the_file_and_cause_once_with_the_documented_code() {
    fails(&["resume", "no/such/snap.json", "--steps", "3"], 1, &["no/such/snap.json", NO_FILE]);
    let garbage = tmp("garbage.json");
    std::fs::write(&garbage, "{\"format\": \"shoal-snapshot\", \"version\": 2, \"scene\": 7}").unwrap();
    let g = garbage.display().to_string();
    fails(&["resume", &g, "--steps", "3"], 2, &[&g, "not a Shoal snapshot"]);
    std::fs::write(&garbage, "{\"format\": \"shoal-snapshot\", \"version\": 1}").unwrap();
    fails(&["resume", &g, "--steps", "3"], 2, &[&g, "v1"]);
    // An unwritable summary fails before the resumed steps run.
    let snap = tmp("good-snap.json").display().to_string();
    let out = shoal(&["run", "--steps", "4", "--snapshot-at", "2", "--snapshot", &snap, "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    fails(
        &["resume", &snap, "--steps", "3", "--summary-json", "no/such/folder/s.json"],
        1,
        &["no/such/folder/s.json", NO_FILE],
    );
}

#[test]
fn info_metrics_and_replay_errors_name_the_file_and_cause_once_with_the_documented_code() {
    let garbage = tmp("garbage.shoal");
    std::fs::write(&garbage, b"not a recording at all").unwrap();
    let g = garbage.display().to_string();
    let empty = tmp("empty.shoal");
    std::fs::write(&empty, b"").unwrap();
    let e = empty.display().to_string();
    for cmd in [&["info"][..], &["metrics", "--json"], &["view", "--port", "0", "--replay"]] {
        let with = |f: &'static str| [cmd, &[f]].concat();
        fails(&with("no/such/rec.shoal"), 1, &["no/such/rec.shoal", NO_FILE]);
        fails(&[cmd, &[g.as_str()]].concat(), 2, &[&g, "not a .shoal recording"]);
        fails(&[cmd, &[e.as_str()]].concat(), 2, &[&e]);
    }
}

#[test]
fn view_errors_name_the_cause_once_with_the_documented_code() {
    fails(&["view", "--port", "0", "no/such/scene.toml"], 1, &["no/such/scene.toml", NO_FILE]);
    let bad = repo("tests/bad_scenes/bad-color.toml");
    fails(&["view", "--port", "0", &bad], 2, &[&bad]);
    // A port already taken.
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    fails(&["view", "--port", &port], 1, &[&format!("127.0.0.1:{port}"), "in use"]);
    fails(&["view", "--fps", "0"], 2, &["--fps"]);
}

#[test]
fn check_calibrate_and_bench_errors_read_once_with_the_documented_code() {
    fails(&["check", "no/such/scene.toml"], 1, &["no/such/scene.toml", NO_FILE]);
    fails(&["calibrate", "--preset", "tuna"], 2, &["unknown preset"]);
    // A plot folder that cannot be created (its parent is a file).
    let file = tmp("a-file");
    std::fs::write(&file, "x").unwrap();
    let dir = file.join("plots").display().to_string();
    fails(&["calibrate", "--plot", &dir], 1, &[&dir]);
    fails(&["bench", "--physics-only", "--fish", "0"], 2, &["at least 1"]);
    // Sizes that would exhaust the machine before the first step (a slip of the keyboard): the
    // scene's limit of fishes, and a bound on worker threads, in every command that takes them.
    fails(&["bench", "--physics-only", "--fish", "100000000"], 2, &["100000000 fishes", "at most 100000"]);
    fails(&["bench", "--scale", "--sizes", "1000,200000"], 2, &["200000 fishes"]);
    for cmd in
        [&["bench", "--physics-only"][..], &["run", "--steps", "1"], &["resume", "x.snap", "--steps", "1"]]
    {
        for n in ["0", "100000"] {
            fails(&[cmd, &["--threads", n]].concat(), 2, &["expected 1 to 1024 worker threads"]);
        }
    }
    fails(&["bench", "--scene", "no/such/scene.toml", "--steps", "2"], 1, &["no/such/scene.toml", NO_FILE]);
    let bad = repo("tests/bad_scenes/bad-color.toml");
    fails(&["bench", "--scene", &bad, "--steps", "2"], 2, &[&bad]);
}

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

#[test]
fn bad_arguments_are_clear_errors() {
    let out = shoal(&["bench", "--physics-only", "--fish", "0"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least 1"));
    let out = shoal(&["calibrate", "--preset", "tuna"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown preset"));
}

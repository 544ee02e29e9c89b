//! `shoal check` as users and scripts call it: exit 0 and a summary for a good scene, exit 2
//! and `file:line:column` diagnostics for a bad one, exit 1 for a missing file.

use std::path::PathBuf;
use std::process::Command;

fn repo(p: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").join(p).display().to_string()
}

fn check(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shoal")).arg("check").args(args).output().expect("run shoal")
}

#[test]
fn a_good_scene_passes_with_a_summary() {
    let out = check(&[&repo("scenes/tank.toml")]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        stdout.starts_with("ok: 10 fishes of 1 species, 5 rocks, 0 plants, 15 food particles"),
        "{stdout}"
    );
    assert!(stdout.trim_end().ends_with("scenes/tank.toml"), "{stdout}");
}

#[test]
fn every_shipped_scene_passes_in_one_call() {
    let scenes: Vec<String> = [
        "tank",
        "feeding",
        "predator",
        "school",
        "school-rock",
        "courtship",
        "courtship-rival",
        "go-fish",
        "reef",
        "plates/plate1-go-fish",
        "plates/plate2-predator",
        "plates/plate3-school",
        "plates/plate4-courtship",
    ]
    .iter()
    .map(|s| repo(&format!("scenes/{s}.toml")))
    .collect();
    let args: Vec<&str> = scenes.iter().map(String::as_str).collect();
    let out = check(&args);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().filter(|l| l.starts_with("ok: ")).count(), 13);
}

#[test]
fn a_bad_scene_exits_2_naming_file_line_and_field() {
    let bad = repo("tests/bad_scenes/unknown-key-species.toml");
    let out = check(&[&bad]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(&format!("{bad}:5:1: unknown_key in `species[0].body_lenght`")), "{stderr}");
    assert!(stderr.contains("did you mean `body_length`?"), "{stderr}");
    assert!(out.stdout.is_empty());
}

#[test]
fn a_billion_fishes_exits_2_with_a_resource_limit() {
    let bad = repo("tests/bad_scenes/billion-fishes.toml");
    let out = check(&[&bad]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(&format!("{bad}:5:9: resource_limit in `population[0].count`")), "{stderr}");
}

#[test]
fn a_missing_file_exits_1_naming_the_path() {
    let out = check(&["no/such/scene.toml"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("no/such/scene.toml"), "{stderr}");
}

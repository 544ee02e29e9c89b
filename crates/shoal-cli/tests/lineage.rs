//! `shoal lineage` on the summary of a run with life: the counts, the generations' figures
//! and the family tree agree with the ledger; the SVG is written; the run's recording gives
//! exactly what its summary gives; a run without life is a clear error.

use std::path::PathBuf;
use std::process::Command;

fn shoal(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shoal")).args(args).output().expect("run shoal")
}

fn pair_scene() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../shoal/tests/life_scenes/pair.toml").to_string()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("shoal-lineage-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn lineage_reads_a_life_runs_summary_into_generations_and_a_family_tree() {
    let summary = tmp("pair.json");
    let s = summary.to_str().unwrap();
    // Seed 2's pair spawns at 257 s and its eggs hatch 20 s later.
    let out =
        shoal(&["run", &pair_scene(), "--seed", "2", "--duration", "290", "--quiet", "--summary-json", s]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let ledger = v["life"]["ledger"].as_array().expect("the summary carries the ledger");
    let hatched = v["life"]["counts"]["hatched"].as_u64().unwrap();
    assert!(hatched >= 1, "{}", v["life"]["counts"]);
    assert_eq!(ledger.len() as u64, 2 + hatched);

    let out = shoal(&["lineage", s, "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let g = j["generations"].as_array().unwrap();
    assert_eq!(g.len(), 2);
    assert_eq!((g[0]["generation"].as_u64(), g[0]["count"].as_u64()), (Some(0), Some(2)));
    assert_eq!(g[1]["count"].as_u64(), Some(hatched));
    // Each founder's children: all of them (both parents of every child).
    assert_eq!(g[0]["children"].as_f64(), Some(hatched as f64));
    assert!(g[1]["means"]["f0"].as_f64().unwrap() > 0.0);
    assert!(j["census"].as_array().unwrap().len() >= 26, "a census every 10 s");

    let svg = tmp("pair.svg");
    let out = shoal(&["lineage", s, "--svg", svg.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("family tree"), "{text}");
    // The children are listed under their mother, one level in, with their father named.
    let children = text.lines().filter(|l| l.starts_with("  #") && l.contains(" × #")).count();
    assert_eq!(children as u64, hatched, "{text}");
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn a_recording_of_a_life_run_carries_its_lineages_as_its_summary_does() {
    let (summary, rec) = (tmp("rec.json"), tmp("rec.shoal"));
    let (s, r) = (summary.to_str().unwrap(), rec.to_str().unwrap());
    // Frames every 7 steps: births and deaths between frames are carried by the next one.
    let out = shoal(&[
        "run",
        &pair_scene(),
        "--seed",
        "2",
        "--duration",
        "290",
        "--quiet",
        "--summary-json",
        s,
        "--out",
        r,
        "--record-every",
        "7",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let of = |file: &str| {
        let out = shoal(&["lineage", file, "--json"]);
        assert!(out.status.success(), "{file}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let (from_summary, from_recording) = (of(s), of(r));
    assert!(from_summary.contains("\"generation\": 1"), "{from_summary}");
    assert_eq!(from_recording, from_summary, "the recording's lineage against the summary's");
    let out = shoal(&["lineage", r]);
    let (a, b) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&shoal(&["lineage", s]).stdout).into_owned(),
    );
    assert_eq!(a, b, "the family trees");
}

#[test]
fn lineage_of_a_run_without_life_says_so() {
    let summary = tmp("nolife.json");
    let s = summary.to_str().unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/courtship.toml");
    let out = shoal(&["run", scene, "--duration", "1", "--quiet", "--summary-json", s]);
    assert!(out.status.success());
    let out = shoal(&["lineage", s]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no [life] table"));
    // Its recording says so too.
    let rec = tmp("nolife.shoal");
    let r = rec.to_str().unwrap();
    let out = shoal(&["run", scene, "--duration", "1", "--quiet", "--out", r]);
    assert!(out.status.success());
    let out = shoal(&["lineage", r]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("carries no life"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

//! Killed runs lose nothing written: `shoal run --out` killed with SIGKILL at random moments
//! leaves a recording that `shoal info` and `shoal view --replay` read to its last whole
//! frame, and `shoal run --resume-from` continues it from the last snapshot
//! (`--snapshot-every`) into the recording and summary an uninterrupted run gives, byte for
//! byte.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use futures_util::StreamExt;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::Message;

fn shoal(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shoal")).args(args).output().expect("run shoal")
}

fn tank() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/tank.toml").display().to_string()
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("kill-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// The steps of every whole frame of a recording, and whether it was cut.
fn steps_of(path: &Path) -> (Vec<u64>, bool, u64) {
    let mut r = shoal::record::RecordingReader::open(path).unwrap();
    let mut steps = Vec::new();
    while let Some(f) = r.next_frame().unwrap() {
        steps.push(f.step);
    }
    let s = r.summary();
    (steps, s.truncated, s.bytes_ignored)
}

/// The frame count `shoal view --replay` reports in its status.
async fn replay_frames(rec: &Path) -> u64 {
    let mut child = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .args(["view", "--port", "0", "--replay", rec.to_str().unwrap()])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let port: u16 = line.trim().trim_end_matches('/').rsplit(':').next().unwrap().parse().unwrap();
    let mut req = format!("ws://127.0.0.1:{port}/ws").into_client_request().unwrap();
    req.headers_mut().insert("Sec-WebSocket-Protocol", "shoal.v1".parse().unwrap());
    let (mut ws, _) = tokio_tungstenite::connect_async(req).await.unwrap();
    let frames = loop {
        let m = tokio::time::timeout(Duration::from_secs(10), ws.next()).await.unwrap().unwrap().unwrap();
        if let Message::Binary(b) = m {
            if b[0] == 3 {
                let v: serde_json::Value = serde_json::from_slice(&b[1..]).unwrap();
                break v["frames"].as_u64().unwrap();
            }
        }
    };
    let _ = child.kill();
    let _ = child.wait();
    frames
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_killed_at_random_moments_reads_to_its_last_whole_frame_and_resumes_bit_for_bit() {
    const SNAPSHOT_EVERY: u64 = 60;
    for k in 0..5 {
        let (rec, snap) = (tmp(&format!("killed-{k}.shoal")), tmp(&format!("killed-{k}.json")));
        let (recs, snaps) = (rec.display().to_string(), snap.display().to_string());
        let every = SNAPSHOT_EVERY.to_string();
        let mut child = Command::new(env!("CARGO_BIN_EXE_shoal"))
            .args(["run", &tank(), "--steps", "10000000", "--quiet", "--out", &recs])
            .args(["--snapshot-every", &every, "--snapshot", &snaps])
            .spawn()
            .unwrap();
        // A moment after the first snapshot is written: up to 1.5 s (about 10,000 steps) later.
        let t = Instant::now();
        while std::fs::metadata(&snap).map_or(true, |m| m.len() == 0) {
            assert!(t.elapsed() < Duration::from_secs(30), "no snapshot in 30 s");
            std::thread::sleep(Duration::from_millis(5));
        }
        let wait = Duration::from_millis(rand::random::<u64>() % 1500);
        std::thread::sleep(wait);
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();

        // Every whole frame is there, in order, and nothing else was read as one.
        let (steps, truncated, ignored) = steps_of(&rec);
        let n = steps.len() as u64;
        assert!(n > 0);
        assert_eq!(steps, (1..=n).collect::<Vec<u64>>(), "the frames are not steps 1..{n}");
        let out = shoal(&["info", &recs, "--json"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(info["frames"].as_u64(), Some(n), "{info}");
        assert_eq!(info["last_step"].as_u64(), Some(n), "{info}");
        assert_eq!(replay_frames(&rec).await, n, "shoal view --replay");

        // The last snapshot is whole and no later than the last frame.
        let snapshot: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&snap).unwrap()).unwrap();
        let at = snapshot["state"]["steps"].as_u64().unwrap();
        assert!(at.is_multiple_of(SNAPSHOT_EVERY) && at <= n, "snapshot at step {at}, {n} frames");

        // Continued 300 steps past the snapshot, into the same recording, it is the
        // recording and summary of a run of that many steps uninterrupted.
        let total = (at + 300).to_string();
        let (sum, reference, ref_sum) =
            (tmp(&format!("resumed-{k}.json")), tmp("reference.shoal"), tmp("reference.json"));
        let out = shoal(&[
            "run",
            "--resume-from",
            &snaps,
            "--steps",
            &total,
            "--out",
            &recs,
            "--snapshot-every",
            &every,
            "--snapshot",
            &snaps,
            "--summary-json",
            sum.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let out = shoal(&[
            "run",
            &tank(),
            "--steps",
            &total,
            "--out",
            reference.to_str().unwrap(),
            "--summary-json",
            ref_sum.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(
            std::fs::read(&rec).unwrap() == std::fs::read(&reference).unwrap(),
            "kill {k}: the recordings differ"
        );
        let (a, b) = (std::fs::read_to_string(&sum).unwrap(), std::fs::read_to_string(&ref_sum).unwrap());
        assert_eq!(a, b, "kill {k}: the summaries differ");
        println!(
            "FIGURE kill {k}: SIGKILL {} ms after the first snapshot: {n} whole frames read (cut: {truncated}, \
             {ignored} bytes after them), last snapshot at step {at}; resumed to step {total}: recording and summary \
             identical to an uninterrupted run's",
            wait.as_millis()
        );
    }
}

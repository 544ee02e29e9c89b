//! `shoal view`: the server streams the live world (or a replay) over its WebSocket protocol
//! to any number of pages, at most `--fps` frames a second with every event in between;
//! reports its status; streams a fish's inspect message and applies habit edits; answers bad
//! commands with a reason; refuses foreign pages and paths outside the page; and never waits
//! for a slow client.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::Message;

struct Server {
    child: Child,
    port: u16,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn start(args: &[&str]) -> Server {
    let mut child = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .arg("view")
        .args(args)
        .args(["--port", "0"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("start shoal view");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    // `Shoal viewer: http://HOST:PORT/` or `…/?token=TOKEN`.
    let url = line.trim().rsplit(' ').next().unwrap();
    let base = url.split_once("/?token=").map_or(url.trim_end_matches('/'), |(b, _)| b);
    let port = base.rsplit(':').next().unwrap().parse().expect("a port in the URL line");
    Server { child, port }
}

fn tank() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/tank.toml").display().to_string()
}

async fn connect(
    port: u16,
    origin: &str,
    protocol: &str,
) -> Result<
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>,
    tokio_tungstenite::tungstenite::Error,
> {
    let mut req = format!("ws://127.0.0.1:{port}/ws").into_client_request().unwrap();
    req.headers_mut().insert("Origin", origin.parse().unwrap());
    req.headers_mut().insert("Sec-WebSocket-Protocol", protocol.parse().unwrap());
    tokio_tungstenite::connect_async(req).await.map(|(s, _)| s)
}

/// The steps of the next `n` frames (type 2 messages) on `ws`.
async fn frame_steps<S>(ws: &mut S, n: usize) -> Vec<(u64, usize)>
where
    S: StreamExt<Item = Result<Message, tokio_tungstenite::tungstenite::Error>> + Unpin,
{
    let mut out = Vec::new();
    while out.len() < n {
        let m =
            tokio::time::timeout(Duration::from_secs(10), ws.next()).await.expect("a message within 10 s");
        if let Some(Ok(Message::Binary(b))) = m {
            if b[0] == 2 {
                let f =
                    shoal::record::decode_frame_payload(&b[1..]).expect("a frame in the recording format");
                assert!(f.fishes.iter().all(|fish| fish.nodes.iter().flatten().all(|c| c.is_finite())));
                out.push((f.step, f.fishes.len()));
            }
        }
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_page_receives_the_header_and_live_frames() {
    let s = start(&[&tank()]);
    let origin = format!("http://127.0.0.1:{}", s.port);
    let mut ws = connect(s.port, &origin, "shoal.v1").await.expect("the page's own origin is accepted");
    let first = ws.next().await.unwrap().unwrap();
    let Message::Binary(b) = first else { panic!("first message {first:?}") };
    assert_eq!(b[0], 1, "the header comes first");
    let header: serde_json::Value = serde_json::from_slice(&b[1..]).unwrap();
    assert_eq!(header["fish_count"], 10);
    let steps = frame_steps(&mut ws, 20).await;
    assert!(steps.windows(2).all(|w| w[1].0 > w[0].0), "steps do not advance: {steps:?}");
    assert!(steps.iter().all(|&(_, n)| n == 10));

    // Pause stops the world; a single step advances it by one.
    ws.send(Message::Text(r#"{"cmd":"pause"}"#.into())).await.unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    ws.send(Message::Text(r#"{"cmd":"step"}"#.into())).await.unwrap();
    // Drain what was sent before the pause took hold, then the single step's frame.
    let deadline = Instant::now() + Duration::from_millis(800);
    let mut last = 0;
    while Instant::now() < deadline {
        if let Ok(Some(Ok(Message::Binary(b)))) =
            tokio::time::timeout(Duration::from_millis(100), ws.next()).await
        {
            if b[0] == 2 {
                last = shoal::record::decode_frame_payload(&b[1..]).unwrap().step;
            }
        }
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    let still = tokio::time::timeout(Duration::from_millis(300), async {
        loop {
            if let Some(Ok(Message::Binary(b))) = ws.next().await {
                if b[0] == 2 {
                    return shoal::record::decode_frame_payload(&b[1..]).unwrap().step;
                }
            }
        }
    })
    .await;
    assert!(still.is_err(), "frames kept coming while paused (last {last}, then {still:?})");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn foreign_origins_and_other_protocol_versions_are_refused() {
    let s = start(&[&tank()]);
    let err =
        connect(s.port, "http://evil.example", "shoal.v1").await.expect_err("a foreign origin was accepted");
    assert!(err.to_string().contains("403"), "{err}");
    let mut ws = connect(s.port, &format!("http://localhost:{}", s.port), "shoal.v0").await.unwrap();
    let m = tokio::time::timeout(Duration::from_secs(5), ws.next()).await.unwrap().unwrap().unwrap();
    let Message::Text(t) = m else { panic!("{m:?}") };
    assert!(t.contains("protocol mismatch") && t.contains("shoal.v1"), "{t}");
}

fn http_get(port: u16, path: &str) -> String {
    let mut c = TcpStream::connect(("127.0.0.1", port)).unwrap();
    write!(c, "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n").unwrap();
    let mut out = String::new();
    c.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let _ = c.read_to_string(&mut out);
    out
}

#[test]
fn no_file_outside_the_page_is_served() {
    let s = start(&[&tank()]);
    assert!(http_get(s.port, "/").starts_with("HTTP/1.1 200"));
    for p in ["/../Cargo.toml", "/%2e%2e/Cargo.toml", "/..%2fCargo.toml", "/../../Cargo.toml", "//etc/passwd"]
    {
        let r = http_get(s.port, p);
        assert!(!r.starts_with("HTTP/1.1 200"), "{p} was served: {}", r.lines().next().unwrap_or(""));
        assert!(!r.contains("[workspace]") && !r.contains("root:"), "{p} leaked a file");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_never_reads_does_not_slow_the_simulation() {
    let s = start(&[&tank()]);
    let origin = format!("http://127.0.0.1:{}", s.port);
    // This one connects and then never reads a byte.
    let _stuck = connect(s.port, &origin, "shoal.v1").await.unwrap();
    tokio::time::sleep(Duration::from_secs(2)).await;
    let mut ws = connect(s.port, &origin, "shoal.v1").await.unwrap();
    let a = frame_steps(&mut ws, 1).await[0].0;
    let t = Instant::now();
    let mut b = a;
    while t.elapsed() < Duration::from_secs(3) {
        b = b.max(frame_steps(&mut ws, 1).await[0].0);
    }
    let rate = (b - a) as f64 / t.elapsed().as_secs_f64();
    // Real time is 60 steps/s; the stuck client must not hold it back (allowing a loaded CI
    // machine some slack).
    assert!(rate > 40.0, "the simulation ran at {rate:.1} steps/s with a stuck client");
}

type Ws = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

async fn page(s: &Server) -> Ws {
    connect(s.port, &format!("http://127.0.0.1:{}", s.port), "shoal.v1").await.expect("connect")
}

async fn send(ws: &mut Ws, text: &str) {
    ws.send(Message::Text(text.into())).await.unwrap();
}

/// The first message within `secs` seconds for which `f` gives a value.
async fn until<T>(ws: &mut Ws, secs: f64, what: &str, mut f: impl FnMut(&Message) -> Option<T>) -> T {
    let deadline = Instant::now() + Duration::from_secs_f64(secs);
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        match tokio::time::timeout(left, ws.next()).await {
            Ok(Some(Ok(m))) => {
                if let Some(v) = f(&m) {
                    return v;
                }
            }
            Ok(other) => panic!("the connection ended waiting for {what}: {other:?}"),
            Err(_) => panic!("no {what} within {secs} s"),
        }
    }
}

/// The JSON of a binary message of type `kind`.
fn json_of(m: &Message, kind: u8) -> Option<serde_json::Value> {
    match m {
        Message::Binary(b) if b[0] == kind => Some(serde_json::from_slice(&b[1..]).expect("JSON")),
        _ => None,
    }
}

fn frame_of(m: &Message) -> Option<shoal::record::Frame> {
    match m {
        Message::Binary(b) if b[0] == 2 => {
            Some(shoal::record::decode_frame_payload(&b[1..]).expect("a frame"))
        }
        _ => None,
    }
}

fn error_of(m: &Message) -> Option<String> {
    match m {
        Message::Text(t) => {
            let v: serde_json::Value = serde_json::from_str(t).expect("text messages are JSON");
            Some(v["error"].as_str().expect("an error message").to_string())
        }
        _ => None,
    }
}

/// Every message of `ws` for `secs` seconds.
async fn gather(ws: &mut Ws, secs: f64) -> Vec<Message> {
    let deadline = Instant::now() + Duration::from_secs_f64(secs);
    let mut out = Vec::new();
    while let Ok(Some(Ok(m))) =
        tokio::time::timeout(deadline.saturating_duration_since(Instant::now()), ws.next()).await
    {
        out.push(m);
    }
    out
}

/// Records `steps` steps of the tank scene; returns the file.
fn record_tank(name: &str, steps: u64) -> std::path::PathBuf {
    record(&tank(), name, steps)
}

/// Records `steps` steps of `scene`; returns the file.
fn record(scene: &str, name: &str, steps: u64) -> std::path::PathBuf {
    let out =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("view-{name}-{}.shoal", std::process::id()));
    let st = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .args(["run", scene, "--steps", &steps.to_string(), "--quiet", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    out
}

fn read_recording(path: &Path) -> Vec<shoal::record::Frame> {
    let mut r = shoal::record::RecordingReader::open(path).unwrap();
    let mut out = Vec::new();
    while let Some(f) = r.next_frame().unwrap() {
        out.push(f);
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_status_says_mode_simulated_time_and_fishes_alive() {
    let s = start(&[&tank()]);
    let mut ws = page(&s).await;
    // One status comes as a page joins, then one a second.
    let a = until(&mut ws, 5.0, "a status", |m| json_of(m, 3)).await;
    let b = until(&mut ws, 5.0, "a second status", |m| json_of(m, 3)).await;
    for st in [&a, &b] {
        assert_eq!(st["mode"], "live", "{st}");
        assert_eq!(st["fish"], 10, "{st}");
        assert_eq!(st["paused"], false, "{st}");
    }
    let (ta, tb) = (a["time"].as_f64().unwrap(), b["time"].as_f64().unwrap());
    // About a second of simulated time passes between two statuses at real time.
    assert!(tb > ta + 0.3 && tb < ta + 3.0, "time went from {ta} to {tb}");
    assert!(b["steps_per_s"].as_f64().unwrap() > 10.0, "{b}");
    // Frames go out at the default 30 a second (fewer only on a machine that cannot step
    // that fast).
    let fps = b["frames_per_s"].as_f64().unwrap();
    assert!(fps > 5.0 && fps <= 31.0, "{b}");
    // Pausing is reported at once.
    send(&mut ws, r#"{"cmd":"pause"}"#).await;
    until(&mut ws, 3.0, "a paused status", |m| json_of(m, 3).filter(|v| v["paused"] == true)).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_replay_reports_its_frames_seeks_and_inspects_from_the_frame() {
    let rec = record_tank("replay", 240);
    let recorded = read_recording(&rec);
    let s = start(&["--replay", rec.to_str().unwrap()]);
    let mut ws = page(&s).await;
    let st = until(&mut ws, 5.0, "a status", |m| json_of(m, 3)).await;
    assert_eq!(st["mode"], "replay", "{st}");
    assert_eq!(st["frames"].as_u64().unwrap() as usize, recorded.len());
    assert_eq!(st["fish"], 10);
    send(&mut ws, r#"{"cmd":"pause"}"#).await;
    send(&mut ws, r#"{"cmd":"seek","frame":50}"#).await;
    // The frame under the cursor goes out, and a status saying where the cursor is.
    let (mut st, mut f) = (None, None);
    until(&mut ws, 5.0, "frame 50 and its status", |m| {
        if let Some(v) = json_of(m, 3).filter(|v| v["frame"] == 50) {
            st = Some(v);
        }
        if let Some(x) = frame_of(m).filter(|x| x.step == recorded[50].step) {
            f = Some(x);
        }
        (st.is_some() && f.is_some()).then_some(())
    })
    .await;
    let (st, f) = (st.unwrap(), f.unwrap());
    assert_eq!(st["time"].as_f64().unwrap(), recorded[50].time);
    assert_eq!(f.fishes, recorded[50].fishes);
    // Inspect answers from the frame under the cursor: its codes and H, L, F, no target.
    send(&mut ws, r#"{"cmd":"inspect","fish":4}"#).await;
    let v = until(&mut ws, 5.0, "an inspect message", |m| json_of(m, 4)).await;
    let fish = recorded[50].fishes.iter().find(|f| f.id == 4).unwrap();
    assert_eq!(v["fish"], 4);
    assert_eq!(v["species"], "default");
    assert_eq!(v["intention"], shoal::mind::INTENTION_CODES[fish.intention as usize]);
    assert_eq!(v["behavior"], shoal::behavior::BEHAVIOR_CODES[fish.behavior as usize]);
    assert_eq!(v["hunger"].as_f64().unwrap(), fish.hunger as f64);
    assert_eq!(v["fear"].as_f64().unwrap(), fish.fear as f64);
    assert!(v["target"].is_null() && v["target_kind"].is_null(), "{v}");
    assert!(v["male"].is_boolean() && v["habits"]["likes_light"].is_string(), "{v}");
    // Out of range, and edits of a recording, are refused with a reason.
    send(&mut ws, r#"{"cmd":"seek","frame":100000}"#).await;
    let e = until(&mut ws, 5.0, "an error", error_of).await;
    assert!(e.contains("100000"), "{e}");
    send(&mut ws, r#"{"cmd":"habits","fish":4,"habits":{"schools":true}}"#).await;
    let e = until(&mut ws, 5.0, "an error", error_of).await;
    assert!(e.contains("live"), "{e}");
    let _ = std::fs::remove_file(rec);
}

/// The tank scene's world, built here as the server builds it.
fn evolution_scene() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/evolution.toml").display().to_string()
}

/// Checks the inspect message `v` of fish 2 of the evolution scene, a founder: its life is
/// that fish's lineage and genome in the world the scene builds (the server's is built the
/// same way). Returns that world.
fn assert_founder_life(v: &serde_json::Value, scene: &str) -> shoal::world::World {
    let w = shoal::scene::build_world(&shoal::scene::load(scene).unwrap());
    let l = w.state().fish[2].life.as_deref().copied().expect("the evolution scene has life");
    let life = &v["life"];
    assert_eq!(life["serial"], l.serial, "{v}");
    assert_eq!(life["generation"], 0, "{v}");
    assert!(life["parents"].is_null(), "a founder has no parents: {v}");
    assert_eq!(life["stage"], "adult", "{v}");
    assert!(life["age_s"].as_f64().unwrap() >= 0.0, "{v}");
    for (name, want) in shoal::genome::TRAIT_NAMES.iter().zip(l.genome.traits()) {
        let got = life["genes"][*name].as_f64().unwrap_or(f64::NAN);
        assert!((got - want).abs() <= 1e-12 * want.abs().max(1.0), "{name}: {got} against {want}");
    }
    assert_eq!(life["color"], serde_json::json!(l.genome.rgb()), "{v}");
    assert!(shoal::genome::PATTERNS.contains(&life["pattern"].as_str().unwrap()), "{v}");
    w
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_fish_of_a_world_with_life_is_inspected_with_its_lineage_and_genome() {
    let scene = evolution_scene();
    let s = start(&[&scene]);
    let mut ws = page(&s).await;
    send(&mut ws, r#"{"cmd":"inspect","fish":2}"#).await;
    let v = until(&mut ws, 5.0, "an inspect message", |m| json_of(m, 4)).await;
    let w = assert_founder_life(&v, &scene);
    // The live frames carry the world's life too: its censuses (every 10 s; the HUD's life
    // line reads them) and births, here at 4 times real time.
    send(&mut ws, r#"{"cmd":"speed","value":4}"#).await;
    let census = until(&mut ws, 8.0, "a frame with a census", |m| {
        frame_of(m)?.life.iter().find_map(|e| match e {
            shoal::record::lineage::LifeEntry::Census(c) if c.time > 0.0 => Some(*c),
            _ => None,
        })
    })
    .await;
    let founders = w.state().life.as_ref().unwrap().ledger.len() as u32;
    assert!(census.alive <= founders && census.alive + 3 >= founders, "{census:?} of {founders} founders");
    assert_eq!(census.max_generation, 0, "{census:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_replay_of_a_world_with_life_inspects_a_fish_with_its_lineage() {
    let scene = evolution_scene();
    let rec = record(&scene, "life", 120);
    let s = start(&["--replay", rec.to_str().unwrap()]);
    let mut ws = page(&s).await;
    send(&mut ws, r#"{"cmd":"pause"}"#).await;
    send(&mut ws, r#"{"cmd":"inspect","fish":2}"#).await;
    let v = until(&mut ws, 5.0, "an inspect message", |m| json_of(m, 4)).await;
    assert_founder_life(&v, &scene);
}

fn tank_world() -> shoal::world::World {
    shoal::scene::build_world(&shoal::scene::load(tank()).unwrap())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn inspect_streams_a_fish_mind_habits_and_view_until_stopped() {
    let s = start(&[&tank()]);
    let mut ws = page(&s).await;
    send(&mut ws, r#"{"cmd":"inspect","fish":3}"#).await;
    let v = until(&mut ws, 5.0, "an inspect message", |m| json_of(m, 4)).await;
    let w = tank_world();
    let f = w.fish(w.id(3).unwrap()).unwrap();
    let sp = f.species();
    assert_eq!(v["fish"], 3);
    assert_eq!(v["species"], sp.name.as_str());
    assert_eq!(v["male"], f.male());
    assert_eq!(v["body_length"].as_f64().unwrap(), sp.body.length);
    let range = (sp.traits.vision_radius_bl * sp.body.length).min(w.model().visibility);
    assert!((v["view"]["range"].as_f64().unwrap() - range).abs() < 1e-12, "{v}");
    assert_eq!(v["view"]["angle_deg"].as_f64().unwrap(), 300.0);
    let h = &f.mind().habits;
    assert_eq!(v["habits"]["schools"], h.innate.schools);
    assert_eq!(v["habits"]["persistence"].as_f64().unwrap(), h.persistence);
    assert_eq!(v["habits"]["p0"].as_f64().unwrap(), h.p0);
    let sb: Vec<f64> =
        v["habits"]["sensitivity_box"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert_eq!(sb, h.sensitivity_box);
    assert_eq!(v["habits"]["likes_light"], serde_json::to_value(h.innate.likes_light).unwrap());
    assert_eq!(v["habits"]["likes_temperature"], serde_json::to_value(h.innate.likes_temperature).unwrap());
    assert!(shoal::mind::INTENTION_CODES.contains(&v["intention"].as_str().unwrap()), "{v}");
    assert!(shoal::behavior::BEHAVIOR_CODES.contains(&v["behavior"].as_str().unwrap()), "{v}");
    assert!(shoal::record::capture::MOTOR_CODES.contains(&v["motor"].as_str().unwrap()), "{v}");
    assert!(v["life"].is_null(), "a world without life: {v}");
    for k in ["hunger", "libido", "fear"] {
        let x = v[k].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&x), "{k} = {x}");
    }
    match v["target_kind"].as_str() {
        None => assert!(v["target"].is_null(), "{v}"),
        Some(kind) => {
            assert!(kind == "food" || kind == "fish", "{v}");
            let t: Vec<f64> = v["target"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            assert!(t.iter().zip([6.0, 4.0, 3.0]).all(|(x, hi)| (-0.1..=hi + 0.1).contains(x)), "{v}");
        }
    }

    // A few times a second (5 Hz: 10 in 2 s, with slack for a loaded machine).
    let n = gather(&mut ws, 2.0).await.iter().filter(|m| json_of(m, 4).is_some()).count();
    assert!((4..=16).contains(&n), "{n} inspect messages in 2 s");
    // The hungry fish's intention over ten seconds is always a named one; and `null` stops.
    send(&mut ws, r#"{"cmd":"inspect","fish":null}"#).await;
    gather(&mut ws, 0.5).await;
    let late = gather(&mut ws, 1.0).await.iter().filter(|m| json_of(m, 4).is_some()).count();
    assert_eq!(late, 0, "inspect messages kept coming after a stop");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn habit_edits_show_in_the_next_inspect_and_bad_input_gets_an_error() {
    let s = start(&[&tank()]);
    let mut ws = page(&s).await;
    send(&mut ws, r#"{"cmd":"inspect","fish":2}"#).await;
    let before = until(&mut ws, 5.0, "an inspect message", |m| json_of(m, 4)).await;
    send(
        &mut ws,
        r#"{"cmd":"habits","fish":2,"habits":{"likes_light":"dark","likes_temperature":"cold","schools":false,"persistence":3.5,"p0":0.002,"sensitivity_box":[1.5,0.75,0.5]}}"#,
    )
    .await;
    let edited = until(&mut ws, 5.0, "the edited habits", |m| {
        json_of(m, 4).filter(|v| v["habits"]["persistence"] == 3.5)
    })
    .await;
    let h = &edited["habits"];
    assert_eq!(h["likes_light"], "dark");
    assert_eq!(h["likes_temperature"], "cold");
    assert_eq!(h["schools"], false);
    assert_eq!(h["p0"], 0.002);
    assert_eq!(h["sensitivity_box"], serde_json::json!([1.5, 0.75, 0.5]));
    assert_ne!(before["habits"], edited["habits"]);

    // Invalid values are refused, each named; the valid one beside them is applied.
    send(&mut ws, r#"{"cmd":"habits","fish":2,"habits":{"likes_light":"purple","persistence":-1,"wings":2,"p0":0.003}}"#)
        .await;
    let e = until(&mut ws, 5.0, "an error", error_of).await;
    assert!(e.contains("likes_light") && e.contains("persistence") && e.contains("wings"), "{e}");
    assert!(!e.contains("p0:"), "{e}");
    let after = until(&mut ws, 5.0, "an inspect message", |m| json_of(m, 4)).await;
    assert_eq!(after["habits"]["p0"], 0.003);
    assert_eq!(after["habits"]["likes_light"], "dark");
    assert_eq!(after["habits"]["persistence"], 3.5);

    // Every other bad command gets a reason, and the world goes on.
    for (cmd, says) in [
        (r#"{"cmd":"habits","fish":9999,"habits":{"schools":true}}"#, "9999"),
        (r#"{"cmd":"habits","fish":2,"habits":[1]}"#, "not a command"),
        (r#"{"cmd":"fly"}"#, "fly"),
        ("{", "not a command"),
        (r#"{"cmd":"speed","value":-1}"#, "speed"),
        (r#"{"cmd":"speed","value":1000}"#, "speed"),
        (r#"{"cmd":"seek","frame":3}"#, "replay"),
        (r#"{"cmd":"inspect","fish":4000000000}"#, "4000000000"),
    ] {
        send(&mut ws, cmd).await;
        let e = until(&mut ws, 5.0, "an error", error_of).await;
        assert!(e.contains(says), "{cmd}: {e}");
    }
    ws.send(Message::Binary(vec![1, 2, 3].into())).await.unwrap();
    let e = until(&mut ws, 5.0, "an error", error_of).await;
    assert!(e.contains("JSON"), "{e}");
    let a = until(&mut ws, 5.0, "a frame", frame_of).await.step;
    let b = until(&mut ws, 5.0, "a later frame", |m| frame_of(m).filter(|f| f.step > a + 10)).await;
    assert_eq!(b.fishes.len(), 10);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn frames_are_capped_at_fps_and_carry_every_event_between() {
    let s = start(&[&tank(), "--fps", "10"]);
    let mut ws = page(&s).await;
    // At 16 times real time, so that fishes eat and change their minds between frames.
    send(&mut ws, r#"{"cmd":"speed","value":16}"#).await;
    until(&mut ws, 5.0, "the status at speed 16", |m| json_of(m, 3).filter(|v| v["speed"] == 16.0)).await;
    until(&mut ws, 5.0, "a first frame", frame_of).await;
    let t = Instant::now();
    let frames: Vec<_> = gather(&mut ws, 4.0).await.iter().filter_map(frame_of).collect();
    let secs = t.elapsed().as_secs_f64();
    // At most 10 a second (give or take the couple that a delayed delivery bunches at either
    // end of the span timed here); at least a few even on a loaded machine.
    assert!(frames.len() as f64 <= 10.0 * secs + 2.0, "{} frames in {secs:.2} s at --fps 10", frames.len());
    assert!(frames.len() >= 8, "only {} frames in {secs:.2} s", frames.len());
    // The world still steps at 16 × 60 a second (or as fast as this machine can): many
    // steps per frame.
    let gap = (frames.last().unwrap().step - frames[0].step) as f64 / (frames.len() - 1) as f64;
    assert!(gap >= 10.0, "{gap:.1} steps per frame at 960 steps/s and 10 frames/s");

    // Each frame carries exactly the events of the steps since the frame before, as a
    // recording of every step of the same (deterministic) scene holds them.
    let last = frames.last().unwrap().step;
    let rec = record_tank("events", last);
    let recorded = read_recording(&rec);
    let by_step: std::collections::HashMap<u64, &shoal::record::Frame> =
        recorded.iter().map(|f| (f.step, f)).collect();
    let mut events = 0;
    for w in frames.windows(2) {
        let expected: Vec<_> = (w[0].step + 1..=w[1].step).flat_map(|k| by_step[&k].events.clone()).collect();
        assert_eq!(w[1].events, expected, "events of steps {}..={}", w[0].step + 1, w[1].step);
        assert_eq!(w[1].fishes, by_step[&w[1].step].fishes, "step {}", w[1].step);
        events += expected.len();
    }
    assert!(events > 0, "no event to compare in {} steps", last);
    let _ = std::fs::remove_file(rec);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_pages_watch_the_same_world_at_most_30_frames_a_second() {
    let s = start(&[&tank()]);
    let mut a = page(&s).await;
    let mut b = page(&s).await;
    until(&mut a, 5.0, "a frame", frame_of).await;
    until(&mut b, 5.0, "a frame", frame_of).await;
    let t = Instant::now();
    let (ma, mb) = tokio::join!(gather(&mut a, 2.0), gather(&mut b, 2.0));
    let secs = t.elapsed().as_secs_f64();
    let steps = |ms: &[Message]| -> Vec<u64> { ms.iter().filter_map(frame_of).map(|f| f.step).collect() };
    let (sa, sb) = (steps(&ma), steps(&mb));
    for s in [&sa, &sb] {
        assert!(s.len() >= 10, "{} frames in {secs:.2} s", s.len());
        assert!(
            s.len() as f64 <= 30.0 * secs + 3.0,
            "{} frames in {secs:.2} s at the default 30 fps",
            s.len()
        );
        assert!(s.windows(2).all(|w| w[1] > w[0]), "{s:?}");
    }
    // The same frames go to both.
    let common = sa.iter().filter(|x| sb.contains(x)).count();
    assert!(common as f64 >= 0.8 * sa.len().min(sb.len()) as f64, "{sa:?} / {sb:?}");

    // Each page is told about the fish it inspects, and only that one.
    send(&mut a, r#"{"cmd":"inspect","fish":1}"#).await;
    send(&mut b, r#"{"cmd":"inspect","fish":7}"#).await;
    let (ma, mb) = tokio::join!(gather(&mut a, 1.5), gather(&mut b, 1.5));
    let fishes = |ms: &[Message]| -> Vec<u64> {
        ms.iter().filter_map(|m| json_of(m, 4)).map(|v| v["fish"].as_u64().unwrap()).collect()
    };
    let (fa, fb) = (fishes(&ma), fishes(&mb));
    assert!(!fa.is_empty() && fa.iter().all(|&f| f == 1), "page a: {fa:?}");
    assert!(!fb.is_empty() && fb.iter().all(|&f| f == 7), "page b: {fb:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_frame_message_round_trips_through_the_recording_codec() {
    let s = start(&[&tank()]);
    let mut ws = page(&s).await;
    let bytes = until(&mut ws, 5.0, "a frame with events", |m| match m {
        Message::Binary(b) if b[0] == 2 && frame_of(m).is_some_and(|f| f.step > 30) => Some(b.to_vec()),
        _ => None,
    })
    .await;
    let f = shoal::record::decode_frame_payload(&bytes[1..]).unwrap();
    assert_eq!(f.fishes.len(), 10);
    assert!(!f.food.is_empty());
    // Decoding and encoding again gives back the very bytes sent.
    assert_eq!(shoal::record::encode_frame_payload(&f), &bytes[1..]);
    assert_eq!(shoal::record::decode_frame_payload(&shoal::record::encode_frame_payload(&f)), Some(f));
    // A truncated message is not a frame.
    assert!(shoal::record::decode_frame_payload(&bytes[1..bytes.len() / 2]).is_none());
}

#[test]
fn a_frame_rate_out_of_range_is_refused_with_a_reason() {
    for fps in ["0", "241", "2.5", "fast"] {
        let out = Command::new(env!("CARGO_BIN_EXE_shoal"))
            .args(["view", &tank(), "--port", "0", "--fps", fps])
            .stdin(Stdio::null())
            .output()
            .unwrap();
        assert!(!out.status.success(), "--fps {fps} was accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--fps"), "--fps {fps}: {err}");
        assert!(out.stdout.is_empty(), "--fps {fps} started a server");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_eaten_fish_is_no_longer_inspected_and_cannot_be_edited() {
    let predator = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/predator.toml");
    let s = start(&[predator.to_str().unwrap()]);
    let mut ws = page(&s).await;
    let header = until(&mut ws, 5.0, "the header", |m| json_of(m, 1)).await;
    let first = until(&mut ws, 5.0, "a frame", frame_of).await;
    let prey: Vec<u32> = first
        .fishes
        .iter()
        .filter(|f| header["species"][f.species as usize]["kind"] == "prey")
        .map(|f| f.id)
        .collect();
    assert!(prey.len() >= 2, "{prey:?}");
    // One more page for each prey, inspecting it and reading everything it is sent until
    // told to stop: the error it got, if any, and the inspect messages after it.
    let (stop, stopped) = tokio::sync::watch::channel(false);
    let mut watchers = Vec::new();
    for &id in &prey {
        let mut w = page(&s).await;
        send(&mut w, &format!(r#"{{"cmd":"inspect","fish":{id}}}"#)).await;
        let mut stopped = stopped.clone();
        watchers.push((
            id,
            tokio::spawn(async move {
                let (mut error, mut after, mut before) = (None::<String>, 0, 0);
                loop {
                    tokio::select! {
                        _ = stopped.changed() => return (error, before, after),
                        m = w.next() => match m {
                            Some(Ok(m)) => {
                                if let Some(e) = error_of(&m) {
                                    error.get_or_insert(e);
                                } else if json_of(&m, 4).is_some() {
                                    if error.is_some() { after += 1 } else { before += 1 }
                                }
                            }
                            _ => return (error, before, after),
                        },
                    }
                }
            }),
        ));
    }
    // At 16 times real time the predator catches a prey within a few seconds of wall time
    // (its scene's own tests: the third prey within 180 s simulated, in every seed tried).
    send(&mut ws, r#"{"cmd":"speed","value":16}"#).await;
    let mut eaten = Vec::new();
    let caught = until(&mut ws, 90.0, "a prey eaten", |m| {
        frame_of(m).and_then(|f| {
            f.events.iter().find_map(|e| match e {
                shoal::record::Event::PreyEaten { prey, .. } => Some(*prey),
                _ => None,
            })
        })
    })
    .await;
    eaten.push(caught);
    // Two more seconds for the watchers, noting any other prey eaten meanwhile.
    for m in gather(&mut ws, 2.0).await {
        if let Some(f) = frame_of(&m) {
            for e in &f.events {
                if let shoal::record::Event::PreyEaten { prey, .. } = e {
                    eaten.push(*prey);
                }
            }
        }
    }
    send(&mut ws, r#"{"cmd":"pause"}"#).await;
    stop.send(true).unwrap();
    for (id, task) in watchers {
        let (error, before, after) = task.await.unwrap();
        assert!(before >= 1, "the page inspecting fish {id} got no inspect message");
        if eaten.contains(&id) {
            // Told once, and its stream stopped.
            let e =
                error.unwrap_or_else(|| panic!("the page inspecting fish {id} was not told it was eaten"));
            assert!(e.contains(&format!("fish {id} is not in the world")), "{e}");
            assert_eq!(after, 0, "inspect messages of fish {id} after it was eaten");
        } else {
            assert!(error.is_none(), "fish {id} (not eaten): {error:?}");
        }
    }

    // Asked about afterwards, or edited, it is refused with the same reason.
    send(&mut ws, &format!(r#"{{"cmd":"inspect","fish":{caught}}}"#)).await;
    let e = until(&mut ws, 5.0, "an error", error_of).await;
    assert!(e.contains(&format!("fish {caught} is not in the world")), "{e}");
    send(&mut ws, &format!(r#"{{"cmd":"habits","fish":{caught},"habits":{{"schools":true}}}}"#)).await;
    let e = until(&mut ws, 5.0, "an error", error_of).await;
    assert!(e.contains(&format!("fish {caught} is not in the world")), "{e}");
}

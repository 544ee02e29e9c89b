//! `shoal view`: the server streams the live world over its WebSocket protocol, refuses
//! foreign pages and paths outside the page, and never waits for a slow client.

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
    let port = line
        .trim()
        .trim_end_matches('/')
        .rsplit(':')
        .next()
        .unwrap()
        .parse()
        .expect("a port in the URL line");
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
    write!(c, "GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n").unwrap();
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

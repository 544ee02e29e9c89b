//! `shoal view`: a local server that runs a scene (or replays a recording) at real time and
//! streams it to browser pages over a WebSocket.
//!
//! Protocol (`PROTOCOL`, offered by the client as its WebSocket subprotocol; `docs/viewer.md`):
//! binary messages whose first byte is the type — 1: the recording [`Header`] as JSON; 2: one
//! frame, encoded exactly as a `.shoal` recording stores it (`shoal::record::encode_frame_payload`,
//! `docs/recording.md`), so the recording format is the protocol's single source of truth;
//! 3: status JSON (mode, simulated time, fishes alive, steps per second, paused, speed); 4:
//! inspect JSON (one fish's mind, habits and senses, a few times a second while a page asks).
//! Text messages from the client are JSON commands: `{"cmd":"pause"}`, `{"cmd":"play"}`,
//! `{"cmd":"step"}`, `{"cmd":"speed","value":2}`, `{"cmd":"seek","frame":N}` (replay),
//! `{"cmd":"inspect","fish":ID|null}` and `{"cmd":"habits","fish":ID,"habits":{…}}` (live).
//! A command that cannot be carried out is answered with a text message `{"error":"…"}`. A
//! client offering another version, or none, gets such a message and is closed (1002). A
//! message over [`MAX_MESSAGE`] bytes closes the connection (1009), text that is not UTF-8
//! too (1007), each with its reason; commands beyond [`COMMANDS_PER_S`] a second are
//! dropped, and the client told how many.
//!
//! Who may connect (every HTTP and WebSocket request, in [`Guard`]): the `Host` header must
//! name an address this server answers to (so a DNS-rebinding page, which names its own
//! host, is refused with 421); a server bound to anything but loopback also requires the
//! token it prints, `?token=…` in the URL or the cookie set when a page was opened with it
//! (403 without). `--read-only` refuses every command but `inspect`. Frames go out at most
//! `--fps` times a second, each carrying every event since the last, to every client through a
//! broadcast channel: a client too slow to keep up skips frames; the simulation never waits
//! for it.
//!
//! [`Header`]: shoal::record::Header

mod inspect;
mod sim;

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use anyhow::Context;
use axum::extract::ws::{close_code, CloseFrame, Message, WebSocket, WebSocketUpgrade};
use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use tokio::sync::{broadcast, mpsc};

/// The protocol version, offered as the WebSocket subprotocol.
pub const PROTOCOL: &str = "shoal.v1";
/// Message types (first byte of each binary message).
pub const MSG_HEADER: u8 = 1;
pub const MSG_FRAME: u8 = 2;
pub const MSG_STATUS: u8 = 3;
pub const MSG_INSPECT: u8 = 4;

/// Messages queued for one client beyond the broadcast frames (inspect, errors); a client
/// that lets more pile up loses the newest.
const CLIENT_QUEUE: usize = 32;
/// Largest message (and frame) a client may send, bytes: a command is well under 1 kB.
pub const MAX_MESSAGE: usize = 64 << 10;
/// Commands a client may send per second, on average; a page sends a few (a dragged speed
/// slider some tens). Bursts of up to [`COMMAND_BURST`] pass.
pub const COMMANDS_PER_S: f64 = 100.0;
/// Commands a client may send at once after a quiet spell.
pub const COMMAND_BURST: f64 = 200.0;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file (TOML); the built-in default scene when absent.
    scene: Option<PathBuf>,
    /// Replay this recording instead of running a scene.
    #[arg(long, conflicts_with = "scene")]
    replay: Option<PathBuf>,
    /// Port (0: any free port).
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// Address to listen on; anything but loopback exposes the simulation to the network.
    #[arg(long, default_value = "127.0.0.1")]
    host: std::net::IpAddr,
    /// Frames streamed per second of wall time, at most (the world still steps at real time;
    /// events between two frames go out with the second).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=240))]
    fps: u32,
    /// Open the page in the default browser.
    #[arg(long)]
    open: bool,
    /// Directory of the built page (default: viewer/dist beside the binary's workspace).
    #[arg(long)]
    page: Option<PathBuf>,
    /// Pages may watch and inspect only: habit edits, seeks, pause, play, step and speed are
    /// refused with an error reply.
    #[arg(long)]
    read_only: bool,
    /// Another host name pages may reach the server by (the `Host` header), besides
    /// localhost and the address served; repeatable.
    #[arg(long = "allow-host", value_name = "NAME")]
    allow_hosts: Vec<String>,
}

/// A command from a page.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(tag = "cmd", rename_all = "lowercase")]
pub enum Command {
    Pause,
    Play,
    Step,
    Speed {
        value: f64,
    },
    Seek {
        frame: usize,
    },
    /// Stream this fish's inspect message to the asking page (`null`: stop).
    Inspect {
        fish: Option<u32>,
    },
    /// Change some of a fish's habits (live only).
    Habits {
        fish: u32,
        habits: serde_json::Map<String, serde_json::Value>,
    },
}

/// What the simulation thread hears from the pages.
#[derive(Debug)]
pub enum Control {
    /// A page connected; `tx` carries what is meant for it alone.
    Join {
        client: u64,
        tx: mpsc::Sender<Message>,
    },
    Leave {
        client: u64,
    },
    Command {
        client: u64,
        command: Command,
    },
}

#[derive(Clone)]
struct AppState {
    header: Arc<Vec<u8>>,
    frames: broadcast::Sender<Arc<Vec<u8>>>,
    control: mpsc::UnboundedSender<Control>,
    allowed_origins: Arc<Vec<String>>,
    next_client: Arc<AtomicU64>,
    read_only: bool,
}

/// Who may reach the server: the `Host` names it answers to and, off loopback, the token.
#[derive(Debug)]
pub struct Guard {
    /// Host names accepted (lower case, IPv6 in brackets), with or without the port.
    hosts: Vec<String>,
    /// Any IP literal is accepted as the host (the server listens on every address).
    any_ip: bool,
    port: u16,
    /// The token every request must carry, when one is required.
    token: Option<String>,
    /// The cookie that carries the token once a page was opened with it.
    cookie: String,
}

impl Guard {
    fn new(addr: SocketAddr, token: Option<String>, extra: &[String]) -> Self {
        let mut hosts: Vec<String> = ["localhost", "127.0.0.1", "[::1]"].map(String::from).to_vec();
        hosts.push(match addr.ip() {
            std::net::IpAddr::V4(ip) => ip.to_string(),
            std::net::IpAddr::V6(ip) => format!("[{ip}]"),
        });
        hosts.extend(extra.iter().map(|h| h.to_ascii_lowercase()));
        let port = addr.port();
        Guard {
            hosts,
            any_ip: addr.ip().is_unspecified(),
            port,
            token,
            cookie: format!("shoal-token-{port}"),
        }
    }

    /// Whether `host` (a `Host` header: name, then optionally `:port`) names this server.
    fn host_ok(&self, host: &str) -> bool {
        let host = host.to_ascii_lowercase();
        // `name` or `name:port`, where an IPv6 name is in brackets.
        let (name, port) = match host.rfind(':').filter(|&i| !host[i..].contains(']')) {
            Some(i) => (&host[..i], Some(&host[i + 1..])),
            None => (host.as_str(), None),
        };
        let port_ok = port.is_none_or(|p| p.parse::<u16>() == Ok(self.port));
        let ip_literal = name.parse::<std::net::Ipv4Addr>().is_ok()
            || name
                .strip_prefix('[')
                .and_then(|n| n.strip_suffix(']'))
                .is_some_and(|n| n.parse::<std::net::Ipv6Addr>().is_ok());
        port_ok && (self.hosts.iter().any(|h| h == name) || (self.any_ip && ip_literal))
    }

    /// Whether the request carries the token: `Some(from_query)`, or `None` if it does not.
    fn token_ok(&self, req: &Request) -> Option<bool> {
        let Some(token) = &self.token else { return Some(false) };
        let query = req.uri().query().unwrap_or("");
        if query.split('&').filter_map(|kv| kv.strip_prefix("token=")).any(|t| same(t, token)) {
            return Some(true);
        }
        let cookies = req.headers().get_all(header::COOKIE).into_iter().filter_map(|v| v.to_str().ok());
        let from_cookie = cookies
            .flat_map(|c| c.split(';'))
            .filter_map(|kv| kv.trim().split_once('='))
            .any(|(k, v)| k == self.cookie && same(v, token));
        from_cookie.then_some(false)
    }
}

/// String equality that takes the same time wherever the strings differ (for the token).
fn same(a: &str, b: &str) -> bool {
    a.len() == b.len() && a.bytes().zip(b.bytes()).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// Refuses a request whose `Host` is not this server (421) or, where a token is required,
/// that does not carry it (403); sets the token's cookie on a page opened with `?token=`.
async fn guard(State(g): State<Arc<Guard>>, req: Request, next: Next) -> Response {
    let host = req.headers().get(header::HOST).and_then(|h| h.to_str().ok()).unwrap_or("");
    if !g.host_ok(host) {
        let msg = format!(
            "refused: the Host header {host:?} is not an address this server answers to (a DNS-rebinding \
             page names its own host); open http://127.0.0.1:{}/ or pass --allow-host NAME\n",
            g.port
        );
        return (StatusCode::MISDIRECTED_REQUEST, msg).into_response();
    }
    let from_query = match g.token_ok(&req) {
        Some(q) => q,
        None => {
            let msg = "refused: this server needs the token it printed when it started; open the URL \
                       it printed (…/?token=…)\n";
            return (StatusCode::FORBIDDEN, msg).into_response();
        }
    };
    let mut r = next.run(req).await;
    if let (true, Some(t)) = (from_query, &g.token) {
        let c = format!("{}={t}; Path=/; HttpOnly; SameSite=Strict", g.cookie);
        if let Ok(v) = HeaderValue::from_str(&c) {
            r.headers_mut().append(header::SET_COOKIE, v);
        }
    }
    r
}

/// A random token of 128 bits, hex (the operating system's randomness, through `rand`).
fn new_token() -> String {
    let bytes: [u8; 16] = rand::random();
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let source = match &a.replay {
        Some(p) => sim::Source::replay(p)?,
        None => sim::Source::scene(a.scene.as_deref())?,
    };
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build()?;
    rt.block_on(serve(a, source))
}

async fn serve(a: Args, source: sim::Source) -> anyhow::Result<()> {
    let listener = tokio::net::TcpListener::bind(SocketAddr::new(a.host, a.port))
        .await
        .with_context(|| format!("listening on {}:{}", a.host, a.port))?;
    let addr = listener.local_addr()?;
    let (frames, _) = broadcast::channel(8);
    let (control, control_rx) = mpsc::unbounded_channel();
    let header = Arc::new(source.header_message());
    let port = addr.port();
    let mut allowed = vec![format!("http://127.0.0.1:{port}"), format!("http://localhost:{port}")];
    allowed.push(format!("http://{}", addr));
    let state = AppState {
        header,
        frames: frames.clone(),
        control,
        allowed_origins: Arc::new(allowed),
        next_client: Arc::new(AtomicU64::new(1)),
        read_only: a.read_only,
    };
    // Off loopback anyone on the network could drive the simulation: a token is required.
    let token = (!a.host.is_loopback()).then(new_token);
    let guard_state = Arc::new(Guard::new(addr, token.clone(), &a.allow_hosts));
    sim::spawn(source, frames, control_rx, f64::from(a.fps));

    let page =
        a.page.clone().unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../viewer/dist"));
    let app = Router::new().route("/ws", get(ws)).with_state(state);
    let app = if page.join("index.html").is_file() {
        // tower-http's ServeDir refuses `..` and anything outside `page`.
        app.fallback_service(tower_http::services::ServeDir::new(page))
    } else {
        app.route("/", get(|| async { Html(include_str!("page.html")) }))
            .fallback(|| async { StatusCode::NOT_FOUND })
    };
    let app = app.layer(middleware::from_fn_with_state(guard_state, guard));
    // Listening on every address (0.0.0.0 or ::), the URL names loopback, which a browser on
    // this machine can open, and the line says that this machine's own addresses serve too
    // (as Jupyter prints its URLs); 0.0.0.0 itself is no address to open.
    let shown = if addr.ip().is_unspecified() { SocketAddr::new([127, 0, 0, 1].into(), port) } else { addr };
    let url = match &token {
        Some(t) => format!("http://{shown}/?token={t}"),
        None => format!("http://{shown}/"),
    };
    if addr.ip().is_unspecified() {
        outln!("Shoal viewer (on every address of this machine, port {port}): {url}");
    } else {
        outln!("Shoal viewer: {url}");
    }
    if a.open {
        let _ = std::process::Command::new("xdg-open").arg(&url).spawn();
    }
    axum::serve(listener, app).await?;
    Ok(())
}

async fn ws(State(s): State<AppState>, headers: HeaderMap, upgrade: WebSocketUpgrade) -> Response {
    // A page from another site must not drive the simulation (cross-site WebSocket hijacking).
    // The Host header was checked by the guard: a page of the server's own origin may connect.
    let host = headers.get(header::HOST).and_then(|h| h.to_str().ok()).unwrap_or("");
    if let Some(origin) = headers.get("origin").and_then(|o| o.to_str().ok()) {
        let own = origin.strip_prefix("http://").is_some_and(|o| o.eq_ignore_ascii_case(host));
        if !own && !s.allowed_origins.iter().any(|a| a == origin) {
            return (StatusCode::FORBIDDEN, "foreign origin").into_response();
        }
    }
    let offered: Vec<String> = headers
        .get("sec-websocket-protocol")
        .and_then(|v| v.to_str().ok())
        .map(|v| v.split(',').map(|p| p.trim().to_string()).collect())
        .unwrap_or_default();
    let speaks = offered.iter().any(|p| p == PROTOCOL);
    // A page offering another version is still answered in its own protocol (a browser drops
    // a connection whose server picks none), so that it can be told what is wrong.
    let answer = if speaks { Some(PROTOCOL.to_string()) } else { offered.first().cloned() };
    let upgrade = upgrade.max_message_size(MAX_MESSAGE).max_frame_size(MAX_MESSAGE);
    let upgrade = match answer {
        Some(p) => upgrade.protocols([p]),
        None => upgrade,
    };
    upgrade.on_upgrade(move |socket| client(socket, s, speaks, offered))
}

/// `{"error": message}`, the text reply to a command that could not be carried out.
pub fn error_message(message: &str) -> Message {
    Message::Text(serde_json::json!({ "error": message }).to_string().into())
}

/// A close message with `code` and `reason` (cut to the 123 bytes a close frame holds).
fn close(code: u16, reason: &str) -> Message {
    let mut end = reason.len().min(123);
    while !reason.is_char_boundary(end) {
        end -= 1;
    }
    Message::Close(Some(CloseFrame { code, reason: reason[..end].into() }))
}

async fn client(mut socket: WebSocket, s: AppState, speaks: bool, offered: Vec<String>) {
    if !speaks {
        let msg = format!(
            "protocol mismatch: this server speaks {PROTOCOL}, the page offered {:?}; reload the page or rebuild the viewer",
            offered
        );
        let _ = socket.send(error_message(&msg)).await;
        let reason = format!("protocol mismatch: this server speaks {PROTOCOL}");
        let _ = socket.send(close(close_code::PROTOCOL, &reason)).await;
        return;
    }
    let mut rx = s.frames.subscribe();
    if socket.send(Message::Binary(s.header.as_ref().clone().into())).await.is_err() {
        return;
    }
    let id = s.next_client.fetch_add(1, Ordering::Relaxed);
    let (tx, mut own) = mpsc::channel(CLIENT_QUEUE);
    if s.control.send(Control::Join { client: id, tx }).is_err() {
        return;
    }
    serve_client(&mut socket, &s, id, &mut rx, &mut own).await;
    let _ = s.control.send(Control::Leave { client: id });
}

async fn serve_client(
    socket: &mut WebSocket,
    s: &AppState,
    id: u64,
    rx: &mut broadcast::Receiver<Arc<Vec<u8>>>,
    own: &mut mpsc::Receiver<Message>,
) {
    let mut bucket = Bucket::new();
    loop {
        tokio::select! {
            f = rx.recv() => match f {
                Ok(bytes) => {
                    if socket.send(Message::Binary(bytes.as_ref().clone().into())).await.is_err() {
                        return;
                    }
                }
                // This client fell behind: skip what it missed.
                Err(broadcast::error::RecvError::Lagged(_)) => continue,
                Err(broadcast::error::RecvError::Closed) => return,
            },
            m = own.recv() => match m {
                Some(m) => {
                    if socket.send(m).await.is_err() {
                        return;
                    }
                }
                None => return,
            },
            m = socket.recv() => {
                let m = match m {
                    Some(Ok(m)) => m,
                    Some(Err(e)) => {
                        // Too large, not UTF-8, or not WebSocket at all: say why and close.
                        let why = e.to_string();
                        let code = if why.contains("too long") || why.contains("too big") {
                            close_code::SIZE
                        } else if why.contains("UTF") || why.contains("utf") {
                            close_code::INVALID
                        } else {
                            close_code::PROTOCOL
                        };
                        let _ = socket.send(close(code, &why)).await;
                        return;
                    }
                    None => return,
                };
                if matches!(m, Message::Text(_) | Message::Binary(_)) && !bucket.take() {
                    continue;
                }
                if let Some(n) = bucket.report() {
                    let msg = format!(
                        "too many commands: {n} dropped (at most {COMMANDS_PER_S} a second are carried out)"
                    );
                    if socket.send(error_message(&msg)).await.is_err() {
                        return;
                    }
                }
                let reply = match m {
                    Message::Text(t) => match parse_command(&t) {
                        Ok(command) if s.read_only && !matches!(command, Command::Inspect { .. }) => Some(
                            error_message("this server is read-only (--read-only): only inspect is allowed"),
                        ),
                        Ok(command) => {
                            if s.control.send(Control::Command { client: id, command }).is_err() {
                                return;
                            }
                            None
                        }
                        Err(e) => Some(error_message(&e)),
                    },
                    Message::Binary(_) => Some(error_message("commands are JSON text messages")),
                    Message::Close(_) => return,
                    _ => None,
                };
                if let Some(r) = reply {
                    if socket.send(r).await.is_err() {
                        return;
                    }
                }
            }
        }
    }
}

/// A client's allowance of commands: a token bucket of [`COMMAND_BURST`] refilled at
/// [`COMMANDS_PER_S`], counting what it drops so that the client can be told once a second.
struct Bucket {
    tokens: f64,
    last: std::time::Instant,
    dropped: u64,
    told: std::time::Instant,
}

impl Bucket {
    fn new() -> Self {
        let now = std::time::Instant::now();
        Bucket { tokens: COMMAND_BURST, last: now, dropped: 0, told: now }
    }

    /// Whether one more command may pass now.
    fn take(&mut self) -> bool {
        let now = std::time::Instant::now();
        self.tokens = (self.tokens + (now - self.last).as_secs_f64() * COMMANDS_PER_S).min(COMMAND_BURST);
        self.last = now;
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            self.dropped += 1;
            false
        }
    }

    /// The commands dropped since the client was last told, at most once a second.
    fn report(&mut self) -> Option<u64> {
        if self.dropped == 0 || self.told.elapsed() < std::time::Duration::from_secs(1) {
            return None;
        }
        self.told = std::time::Instant::now();
        Some(std::mem::take(&mut self.dropped))
    }
}

/// A page's text message as a command, or the error reply's text.
pub fn parse_command(text: &str) -> Result<Command, String> {
    serde_json::from_str::<Command>(text).map_err(|e| format!("not a command ({e}): {}", clip(text, 200)))
}

/// At most `n` characters of `s` (for echoing a bad command back).
fn clip(s: &str, n: usize) -> String {
    match s.char_indices().nth(n) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

#[cfg(test)]
mod tests {
    //! The WebSocket command parser's fuzz target (`FUZZ_CASES` cases, default 2,000; `make
    //! fuzz` 100,000): random text, and valid commands mutated. Nothing may panic; a command
    //! that parses is carried through what a live world does with it (habit edits, inspect).

    use super::*;
    use proptest::prelude::*;
    use proptest::sample::Index;

    fn config() -> ProptestConfig {
        let cases = std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000);
        ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
    }

    const VALID: [&str; 8] = [
        r#"{"cmd":"pause"}"#,
        r#"{"cmd":"speed","value":2}"#,
        r#"{"cmd":"seek","frame":12}"#,
        r#"{"cmd":"inspect","fish":3}"#,
        r#"{"cmd":"inspect","fish":null}"#,
        r#"{"cmd":"habits","fish":1,"habits":{"likes_light":"dark","persistence":2.5}}"#,
        r#"{"cmd":"habits","fish":0,"habits":{"sensitivity_box":[1,0.5,0.5],"schools":false,"p0":0.1}}"#,
        r#"{"cmd":"habits","fish":2,"habits":{"likes_temperature":"warm"}}"#,
    ];

    thread_local! {
        static WORLD: std::cell::RefCell<shoal::world::World> = std::cell::RefCell::new({
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/tank.toml");
            shoal::scene::build_world(&shoal::scene::load(&path).unwrap())
        });
    }

    fn carry_out(text: &str) {
        let Ok(c) = parse_command(text) else { return };
        WORLD.with(|w| {
            let mut w = w.borrow_mut();
            match c {
                Command::Habits { fish, habits } => {
                    let _ = inspect::edit_habits(&mut w, fish, &habits);
                    let _ = inspect::live(&w, fish);
                }
                Command::Inspect { fish: Some(f) } => {
                    let _ = inspect::live(&w, f);
                }
                _ => {}
            }
        });
    }

    fn mutate(text: &str, ops: &[(u8, Index, Index, u8)]) -> Vec<u8> {
        let mut b = text.as_bytes().to_vec();
        for &(op, i, j, x) in ops {
            if b.is_empty() {
                break;
            }
            let n = b.len();
            match op % 4 {
                0 => b.truncate(i.index(n)),
                1 => b[i.index(n)] ^= x.max(1),
                2 => {
                    // Splice in a piece of another valid command.
                    let other = VALID[j.index(VALID.len())].as_bytes();
                    let at = i.index(n + 1);
                    let k = j.index(other.len());
                    b.splice(at..at, other[k..].iter().copied());
                }
                _ => {
                    let at = i.index(n);
                    b.drain(at..(at + 1 + x as usize % 8).min(n));
                }
            }
        }
        b
    }

    proptest! {
        #![proptest_config(config())]

        #[test]
        fn fuzz_command_parser_random_text(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
            carry_out(&String::from_utf8_lossy(&bytes));
        }

        #[test]
        fn fuzz_command_parser_mutated_commands(
            which in 0usize..VALID.len(),
            ops in proptest::collection::vec((any::<u8>(), any::<Index>(), any::<Index>(), any::<u8>()), 1..6),
        ) {
            carry_out(&String::from_utf8_lossy(&mutate(VALID[which], &ops)));
        }

        #[test]
        fn fuzz_command_parser_any_json_values(
            fish in any::<u32>(),
            key in "[a-z_]{0,20}",
            num in any::<f64>(),
            text in ".{0,16}",
            array in proptest::collection::vec(any::<f64>(), 0..5),
        ) {
            // Habit edits with every kind of JSON value where a number, string or array goes.
            for v in [
                serde_json::json!(num),
                serde_json::json!(text),
                serde_json::json!(array),
                serde_json::json!(null),
                serde_json::json!({ "x": num }),
            ] {
                let keys = [key.as_str(), "likes_light", "persistence", "sensitivity_box", "p0", "schools"];
                for k in keys {
                    let cmd = serde_json::json!({"cmd": "habits", "fish": fish % 12, "habits": { k: v }});
                    carry_out(&cmd.to_string());
                }
                carry_out(&serde_json::json!({"cmd": "speed", "value": v}).to_string());
                carry_out(&serde_json::json!({"cmd": "inspect", "fish": fish}).to_string());
            }
        }
    }
}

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
//! client offering another version gets such a message and is closed. Frames go out at most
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
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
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
    };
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
    let url = format!("http://{addr}/");
    println!("Shoal viewer: {url}");
    if a.open {
        let _ = std::process::Command::new("xdg-open").arg(&url).spawn();
    }
    axum::serve(listener, app).await?;
    Ok(())
}

async fn ws(State(s): State<AppState>, headers: HeaderMap, upgrade: WebSocketUpgrade) -> Response {
    // A page from another site must not drive the simulation (cross-site WebSocket hijacking).
    if let Some(origin) = headers.get("origin").and_then(|o| o.to_str().ok()) {
        if !s.allowed_origins.iter().any(|a| a == origin) {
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

async fn client(mut socket: WebSocket, s: AppState, speaks: bool, offered: Vec<String>) {
    if !speaks {
        let msg = format!(
            "protocol mismatch: this server speaks {PROTOCOL}, the page offered {:?}; reload the page or rebuild the viewer",
            offered
        );
        let _ = socket.send(error_message(&msg)).await;
        let _ = socket.send(Message::Close(None)).await;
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
                let reply = match m {
                    Some(Ok(Message::Text(t))) => match serde_json::from_str::<Command>(&t) {
                        Ok(command) => {
                            if s.control.send(Control::Command { client: id, command }).is_err() {
                                return;
                            }
                            None
                        }
                        Err(e) => Some(error_message(&format!("not a command ({e}): {}", clip(&t, 200)))),
                    },
                    Some(Ok(Message::Binary(_))) => Some(error_message("commands are JSON text messages")),
                    Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return,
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

/// At most `n` characters of `s` (for echoing a bad command back).
fn clip(s: &str, n: usize) -> String {
    match s.char_indices().nth(n) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

//! Fuzzing (proptest; no nightly for cargo-fuzz): the scene parser, the recording reader and
//! the snapshot reader meet random bytes and structured mutations of valid inputs (cuts,
//! flipped bytes, spliced, inserted and deleted ranges). Nothing may panic; what is read
//! must be an error or a value the rest of the library accepts (a parsed scene builds its
//! world, a read snapshot restores). `make test` runs `FUZZ_CASES` (default 2,000) cases a
//! target; `make fuzz` 100,000. The WebSocket command parser's target is in the binary's
//! crate (`shoal-cli`, `view::tests`).

use std::io::Cursor;
use std::path::Path;

use proptest::prelude::*;
use proptest::sample::Index;
use shoal::record::lineage::LifeLog;
use shoal::record::run::Snapshot;
use shoal::record::{capture, RecordingReader, RecordingWriter};
use shoal::scene;

fn cases() -> u32 {
    std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000)
}

fn config() -> ProptestConfig {
    // Crashes become named regression tests below, not files of seeds.
    ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() }
}

/// One change to a byte string.
#[derive(Debug, Clone)]
enum Mutation {
    /// Cut at this point.
    Truncate(Index),
    /// XOR this byte with a non-zero value.
    Flip(Index, u8),
    /// Copy a range over another place (a splice of the input with itself).
    Splice { from: Index, len: usize, to: Index },
    /// Insert these bytes.
    Insert(Index, Vec<u8>),
    /// Delete a range.
    Delete(Index, usize),
    /// Write an interesting value (0, 0xff…, a big length) at a place.
    Word(Index, [u8; 4]),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<Index>().prop_map(Mutation::Truncate),
        (any::<Index>(), 1u8..=255).prop_map(|(i, x)| Mutation::Flip(i, x)),
        (any::<Index>(), 1usize..256, any::<Index>()).prop_map(|(from, len, to)| Mutation::Splice {
            from,
            len,
            to
        }),
        (any::<Index>(), proptest::collection::vec(any::<u8>(), 1..32))
            .prop_map(|(i, b)| Mutation::Insert(i, b)),
        (any::<Index>(), 1usize..256).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (
            any::<Index>(),
            prop_oneof![
                Just([0u8; 4]),
                Just([0xff; 4]),
                Just(0x7fff_ffffu32.to_le_bytes()),
                Just(1_000_000_000u32.to_le_bytes())
            ]
        )
            .prop_map(|(i, w)| Mutation::Word(i, w)),
    ]
}

fn apply(mut b: Vec<u8>, ms: &[Mutation]) -> Vec<u8> {
    for m in ms {
        if b.is_empty() {
            break;
        }
        let n = b.len();
        match m {
            Mutation::Truncate(i) => b.truncate(i.index(n)),
            Mutation::Flip(i, x) => b[i.index(n)] ^= x,
            Mutation::Splice { from, len, to } => {
                let from = from.index(n);
                let piece: Vec<u8> = b[from..(from + len).min(n)].to_vec();
                let to = to.index(n);
                let end = (to + piece.len()).min(n);
                b[to..end].copy_from_slice(&piece[..end - to]);
            }
            Mutation::Insert(i, bytes) => {
                let at = i.index(n + 1);
                b.splice(at..at, bytes.iter().copied());
            }
            Mutation::Delete(i, len) => {
                let at = i.index(n);
                b.drain(at..(at + len).min(n));
            }
            Mutation::Word(i, w) => {
                let at = i.index(n);
                let end = (at + 4).min(n);
                b[at..end].copy_from_slice(&w[..end - at]);
            }
        }
    }
    b
}

fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    proptest::collection::vec(mutation(), 1..6)
}

fn scene_text(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes").join(name)).unwrap()
}

/// Parses `text` as a scene and, if it parses, builds its world and steps it once (a valid
/// scene must build; the limits keep the world small enough to).
fn scene_round(text: &str) {
    if let Ok(s) = scene::parse(text, "fuzz.toml") {
        // Scenes that parse are built only when small (a mutated count may ask for the
        // limit's 100,000 fishes, which is valid but slow).
        let fishes: u64 = s.population.iter().map(|p| p.count).sum();
        if fishes <= 200 && s.food.count <= 5000 {
            let mut w = scene::build_world(&s);
            w.step();
        }
    }
}

/// Reads everything a recording reader can be asked for.
fn recording_round(bytes: &[u8]) {
    if let Ok(mut r) = RecordingReader::new(Cursor::new(bytes)) {
        while let Ok(Some(_)) = r.next_frame() {}
        let _ = r.info();
    }
    if let Ok(mut r) = RecordingReader::new(Cursor::new(bytes)) {
        if let Ok(index) = r.index() {
            let n = index.entries.len();
            for i in [0, n / 2, n.saturating_sub(1), n] {
                let _ = r.read_frame(i);
            }
        }
    }
}

fn snapshot_round(text: &str) {
    if let Ok(s) = Snapshot::from_json(text) {
        if let Ok((_, mut w)) = s.world() {
            w.step();
        }
    }
}

/// A valid recording of a few steps of a small scene with life, so that its frames carry life
/// sections (the founders' births, a census, the counts).
fn valid_recording() -> Vec<u8> {
    let s = scene::parse(&scene_text("tank.toml"), "tank.toml").unwrap();
    let text = format!("{}\n[life]\n", s.to_toml().unwrap());
    let s = scene::parse(&text, "tank-life.toml").unwrap();
    let mut w = scene::build_world(&s);
    let mut out = RecordingWriter::new(Vec::new(), &capture::header(&s, &w)).unwrap();
    let mut life = LifeLog::default();
    let mut entries = 0;
    for _ in 0..4 {
        w.step();
        let mut f = capture::frame(&w, w.events());
        f.life = life.entries(&w);
        entries += f.life.len();
        out.write_frame(&f).unwrap();
    }
    assert!(entries > w.state().live_count(), "the founders' births, a census and the counts");
    out.finish().unwrap()
}

/// A valid snapshot of a small scene after a few steps.
fn valid_snapshot() -> String {
    let text = scene_text("tank.toml");
    let s = scene::parse(&text, "tank.toml").unwrap();
    let mut w = scene::build_world(&s);
    for _ in 0..3 {
        w.step();
    }
    serde_json::to_string(&Snapshot::of(s.to_toml().unwrap(), &w, 0)).unwrap()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn fuzz_scene_parser_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        scene_round(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn fuzz_scene_parser_mutated_scenes(which in 0usize..4, ms in mutations()) {
        let name = ["tank.toml", "school-rock.toml", "courtship.toml", "feeding.toml"][which];
        let bytes = apply(scene_text(name).into_bytes(), &ms);
        scene_round(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn fuzz_recording_reader_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..4096), keep in 0usize..64) {
        // With the valid prelude's first bytes in front, so that the reader gets past the magic.
        let mut b = valid_recording();
        b.truncate(keep);
        b.extend_from_slice(&bytes);
        recording_round(&b);
    }

    #[test]
    fn fuzz_recording_reader_mutated_recordings(ms in mutations()) {
        recording_round(&apply(valid_recording(), &ms));
    }

    #[test]
    fn fuzz_snapshot_reader_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        snapshot_round(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn fuzz_snapshot_reader_mutated_snapshots(ms in mutations()) {
        let bytes = apply(valid_snapshot().into_bytes(), &ms);
        snapshot_round(&String::from_utf8_lossy(&bytes));
    }
}

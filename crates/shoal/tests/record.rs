//! The `.shoal` recording format (`docs/recording.md`): round trip within the stated
//! quantization, size per fish, cut-off files, corrupt files and random bytes. (The run
//! summary and the trajectory hash are `tests/summary.rs`.)

use std::io::Cursor;

use proptest::prelude::*;

mod record_support;
use record_support::{fish_shape, frames, Rng};
use shoal::record::{
    read_all, CodeNames, FishFrame, Frame, Header, RecordError, RecordingReader, RecordingWriter,
    SpeciesAppearance, FISH_NODES, FORMAT_VERSION, MAGIC,
};

fn header(species: usize) -> Header {
    Header {
        scene: "[world]\nsize = [100.0, 30.0, 100.0]\n".into(),
        species: (0..species)
            .map(|i| SpeciesAppearance {
                name: format!("species{i}"),
                kind: ["prey", "predator", "pacifist"][i % 3].into(),
                body_length: 0.2 + 0.3 * i as f64,
                colors: vec![[200, 120, 30], [255, 255, 255]],
                pattern: "stripes".into(),
            })
            .collect(),
        dt: 1.0 / 60.0,
        seed: 0xdead_beef_1234_5678,
        fish_count: 40,
        has_plants: true,
        has_food: true,
        has_hook: true,
        codes: CodeNames { intentions: vec!["wander".into(), "eat".into()], ..Default::default() },
        ..Default::default()
    }
}

/// Writes a recording; returns the bytes and the end offset of each frame record.
fn write(header: &Header, frames: &[Frame]) -> (Vec<u8>, Vec<u64>) {
    let mut w = RecordingWriter::new(Vec::new(), header).unwrap();
    let mut ends = Vec::new();
    for f in frames {
        w.write_frame(f).unwrap();
        ends.push(w.bytes_written());
    }
    let bytes = w.finish().unwrap();
    assert_eq!(bytes.len() as u64, *ends.last().unwrap_or(&(bytes.len() as u64)));
    (bytes, ends)
}

/// The documented bound on one reconstructed node coordinate: half the block's step, which is
/// below max|offset| / 16383, plus the f32 rounding of the result (half an ulp, ≤ 2⁻²⁴·|x|).
fn node_bound(max_offset: f64, x: f32) -> f64 {
    max_offset / 16383.0 + x.abs() as f64 * 2f64.powi(-24) + 1e-12
}

fn assert_nodes_within_bound(orig: &[[f32; 3]], back: &[[f32; 3]], what: &str) -> f64 {
    assert_eq!(orig.len(), back.len());
    if orig.is_empty() {
        return 0.0;
    }
    let max_offset = orig
        .iter()
        .flat_map(|p| (0..3).map(move |c| (p[c] as f64 - orig[0][c] as f64).abs()))
        .fold(0.0, f64::max);
    assert_eq!(orig[0], back[0], "{what}: the first node is stored exactly");
    let mut worst = 0.0f64;
    for (p, q) in orig.iter().zip(back) {
        for c in 0..3 {
            let err = (p[c] as f64 - q[c] as f64).abs();
            assert!(err <= node_bound(max_offset, p[c]), "{what}: error {err} over the bound at {p:?}");
            worst = worst.max(err / max_offset.max(1e-30));
        }
    }
    worst
}

#[test]
fn round_trip_preserves_values_within_the_stated_quantization() {
    let h = header(2);
    let written = frames(6, 40);
    let (bytes, _) = write(&h, &written);
    let rec = read_all(Cursor::new(&bytes)).unwrap();

    assert_eq!(rec.header, Header { format_version: FORMAT_VERSION, ..h });
    assert_eq!(rec.summary.frames, 6);
    assert!(!rec.summary.truncated);
    assert_eq!(rec.summary.bytes_ignored, 0);
    assert_eq!(rec.frames.len(), written.len());

    let mut worst_rel = 0.0f64;
    for (a, b) in written.iter().zip(&rec.frames) {
        assert_eq!((a.step, a.time.to_bits()), (b.step, b.time.to_bits()));
        assert_eq!(a.fishes.len(), b.fishes.len());
        for (f, g) in a.fishes.iter().zip(&b.fishes) {
            assert_eq!((f.id, f.generation, f.species), (g.id, g.generation, g.species));
            assert_eq!((f.intention, f.behavior, f.motor), (g.intention, g.behavior, g.motor));
            for (x, y) in [(f.hunger, g.hunger), (f.libido, g.libido), (f.fear, g.fear)] {
                assert!((x - y).abs() <= 0.5 / 255.0 + 1e-6, "mental state {x} read back as {y}");
            }
            worst_rel = worst_rel.max(assert_nodes_within_bound(&f.nodes, &g.nodes, "fish"));
        }
        assert_eq!(a.plants.len(), b.plants.len());
        for (p, q) in a.plants.iter().zip(&b.plants) {
            assert_eq!(p.id, q.id);
            assert_nodes_within_bound(&p.nodes, &q.nodes, "plant");
        }
        assert_eq!(a.food, b.food, "food positions are stored exactly");
        assert_eq!(a.hook, b.hook, "the hook is stored exactly");
        assert_eq!(a.events, b.events);
    }
    // The bound is not vacuous: half a step is at least max|offset| / 32766, and the worst of
    // thousands of rounding errors comes close to half a step.
    assert!(worst_rel > 0.4 / 16383.0, "worst relative error {worst_rel}");
}

#[test]
fn node_error_of_a_one_metre_fish_within_100_m_is_under_70_micrometres() {
    // The figure stated in docs/recording.md: max|offset| / 16383 + 2⁻²⁴ · |x|, with the
    // offsets of a bent 1 m fish up to 1.05 m and |x| up to 100 m: 64 µm + 6 µm.
    let mut rng = Rng(7);
    let mut worst = 0.0f64;
    for i in 0..200 {
        let snout = [rng.range(-100.0, 100.0), rng.range(-100.0, 100.0), rng.range(-100.0, 100.0)];
        let nodes = fish_shape(snout, rng.unit_vector(), 1.0, rng.range(-0.3, 0.3));
        let f = Frame {
            fishes: vec![FishFrame {
                id: i,
                generation: 0,
                species: 0,
                nodes,
                intention: 0,
                behavior: 0,
                motor: 0,
                hunger: 0.0,
                libido: 0.0,
                fear: 0.0,
            }],
            ..Default::default()
        };
        let (bytes, _) = write(&header(1), &[f]);
        let back = read_all(Cursor::new(bytes)).unwrap().frames.remove(0).fishes.remove(0).nodes;
        for (p, q) in nodes.iter().zip(&back) {
            for c in 0..3 {
                worst = worst.max((p[c] as f64 - q[c] as f64).abs());
            }
        }
    }
    assert!(worst < 70e-6, "worst node error {worst} m");
    eprintln!("worst node error of a 1 m fish within 100 m of the origin: {:.1} µm", worst * 1e6);
}

#[test]
fn non_finite_and_huge_nodes_are_stored_exactly_behind_the_escape() {
    let mut nodes = fish_shape([1.0, 2.0, 3.0], [1.0, 0.0, 0.0], 0.5, 0.0);
    nodes[4][1] = f32::NAN;
    let mut huge = fish_shape([1.0, 2.0, 3.0], [1.0, 0.0, 0.0], 0.5, 0.0);
    huge[22] = [3e38, -3e38, f32::INFINITY];
    let fish = |id, nodes| FishFrame {
        id,
        generation: 0,
        species: 0,
        nodes,
        intention: 0,
        behavior: 0,
        motor: 0,
        hunger: f32::NAN,
        libido: 2.0,
        fear: -1.0,
    };
    let f = Frame { fishes: vec![fish(0, nodes), fish(1, huge)], ..Default::default() };
    let (bytes, _) = write(&header(1), &[f]);
    let back = read_all(Cursor::new(bytes)).unwrap().frames.remove(0);
    let bits = |n: &[[f32; 3]; FISH_NODES]| n.map(|p| p.map(f32::to_bits));
    assert_eq!(bits(&back.fishes[0].nodes), bits(&nodes));
    assert_eq!(bits(&back.fishes[1].nodes), bits(&huge));
    // Mental state is clamped to [0, 1]; NaN is stored as 0.
    assert_eq!((back.fishes[0].hunger, back.fishes[0].libido, back.fishes[0].fear), (0.0, 1.0, 0.0));
}

#[test]
fn bytes_per_fish_per_frame_is_at_most_150() {
    let (n_frames, n_fish) = (20, 500);
    let with = frames(n_frames, n_fish);
    let without: Vec<Frame> = with.iter().map(|f| Frame { fishes: Vec::new(), ..f.clone() }).collect();
    let h = header(2);
    let (a, _) = write(&h, &with);
    let (b, _) = write(&h, &without);
    let per_fish = (a.len() - b.len()) as f64 / (n_frames as usize * n_fish) as f64;
    eprintln!(
        "{n_frames} frames × {n_fish} fishes: {} bytes; {per_fish:.2} bytes per fish per frame",
        a.len()
    );
    assert!(per_fish <= 150.0, "{per_fish} bytes per fish per frame");
    // 144 bytes for a fish whose id follows the previous one's, generation 0 and same species;
    // the respawned fishes here (generation 2, one in 17) add a byte each.
    assert!((144.0..145.0).contains(&per_fish), "{per_fish}");
}

#[test]
fn truncated_file_reads_every_whole_frame_before_the_cut() {
    let (bytes, ends) = write(&header(2), &frames(5, 3));
    let header_len = RecordingReader::new(Cursor::new(&bytes)).unwrap().header_len();
    let full = read_all(Cursor::new(&bytes)).unwrap().frames;
    for cut in 0..=bytes.len() as u64 {
        let part = &bytes[..cut as usize];
        if cut < header_len {
            let err = RecordingReader::new(Cursor::new(part)).unwrap_err();
            assert!(
                matches!(err, RecordError::TruncatedHeader { len, .. } if len == cut),
                "cut at {cut}: {err}"
            );
            continue;
        }
        let whole = ends.iter().filter(|&&e| e <= cut).count();
        let last_end = if whole == 0 { header_len } else { ends[whole - 1] };
        let expect_truncated = cut != last_end;

        let rec = read_all(Cursor::new(part)).unwrap_or_else(|e| panic!("cut at {cut}: {e}"));
        assert_eq!(rec.frames, full[..whole], "cut at {cut}");
        assert_eq!(rec.summary.frames, whole as u64);
        assert_eq!(rec.summary.truncated, expect_truncated, "cut at {cut}");
        assert_eq!(rec.summary.bytes_ignored, cut - last_end, "cut at {cut}");

        let mut r = RecordingReader::new(Cursor::new(part)).unwrap();
        let index = r.index().unwrap().clone();
        assert_eq!(index.entries.len(), whole);
        assert_eq!(index.summary, rec.summary, "cut at {cut}: the index agrees with sequential reading");
    }
}

#[test]
fn random_access_by_index_matches_sequential_reading() {
    let written = frames(8, 4);
    let (bytes, ends) = write(&header(2), &written);
    let mut r = RecordingReader::new(Cursor::new(&bytes)).unwrap();
    let first = r.next_frame().unwrap().unwrap();
    assert_eq!(r.frame_count().unwrap(), 8);
    let index = r.index().unwrap().clone();
    for (i, e) in index.entries.iter().enumerate() {
        assert_eq!((e.step, e.time), (written[i].step, written[i].time));
        assert_eq!(e.offset + 12 + e.len as u64, ends[i]);
    }
    let seq: Vec<Frame> = std::iter::once(first).chain(r.frames().map(Result::unwrap)).collect();
    // Random access after (and during) sequential reading.
    let mut r = RecordingReader::new(Cursor::new(&bytes)).unwrap();
    for i in (0..8).rev() {
        assert_eq!(r.read_frame(i).unwrap(), seq[i]);
    }
    // Sequential reading is not disturbed by random access.
    assert_eq!(r.next_frame().unwrap().unwrap(), seq[0]);
    assert_eq!(r.read_frame(5).unwrap(), seq[5]);
    assert_eq!(r.next_frame().unwrap().unwrap(), seq[1]);
    let err = r.read_frame(8).unwrap_err();
    assert!(matches!(err, RecordError::FrameOutOfRange { index: 8, count: 8 }), "{err}");
}

#[test]
fn info_reports_the_span_and_the_fishes_of_each_species() {
    let mut written = frames(5, 10);
    written[4].fishes.truncate(7);
    written[4].fishes[6].species = 3;
    let (bytes, _) = write(&header(2), &written);
    let cut = &bytes[..bytes.len() - 3];
    let info = RecordingReader::new(Cursor::new(cut)).unwrap().info().unwrap();
    // The last whole frame of the cut file is frame 3.
    assert_eq!((info.frames, info.first_step, info.last_step), (4, Some(0), Some(3)));
    assert!((info.duration - 3.0 / 60.0).abs() < 1e-12);
    assert!(info.truncated && info.bytes_ignored > 0);
    let counts: Vec<_> = info.species.iter().map(|s| (s.name.as_str(), s.first, s.last)).collect();
    assert_eq!(counts, [("species0", 5, 5), ("species1", 5, 5)]);

    let info = RecordingReader::new(Cursor::new(&bytes)).unwrap().info().unwrap();
    assert_eq!(
        (info.frames, info.last_step, info.truncated, info.seed),
        (5, Some(4), false, 0xdead_beef_1234_5678)
    );
    let counts: Vec<_> = info.species.iter().map(|s| (s.name.as_str(), s.first, s.last)).collect();
    assert_eq!(counts, [("species0", 5, 5), ("species1", 5, 1), ("species 2", 0, 0), ("species 3", 0, 1)]);
}

#[test]
fn a_flushed_writer_leaves_a_readable_file_while_the_run_goes_on() {
    let path = std::env::temp_dir().join(format!("shoal-record-test-{}.shoal", std::process::id()));
    let written = frames(3, 5);
    let mut w = RecordingWriter::create(&path, &header(2)).unwrap();
    for f in &written {
        w.write_frame(f).unwrap();
    }
    // The writer is still open (as in a run about to be killed): the file already holds
    // every frame, because each was flushed.
    let mut r = RecordingReader::open(&path).unwrap();
    assert_eq!(r.frames().count(), 3);
    assert!(!r.summary().truncated);
    drop(w);
    std::fs::remove_file(&path).unwrap();
}

/// A valid prelude + header whose fields are then patched.
fn header_bytes() -> Vec<u8> {
    write(&header(1), &[]).0
}

fn refresh_header_crc(b: &mut [u8]) {
    let len = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    let mut h = crc32fast::Hasher::new();
    h.update(&b[8..16]);
    h.update(&b[20..20 + len]);
    b[16..20].copy_from_slice(&h.finalize().to_le_bytes());
}

fn header_error(b: &[u8]) -> RecordError {
    RecordingReader::new(Cursor::new(b)).unwrap_err()
}

#[test]
fn corrupt_headers_are_errors_that_say_what_is_wrong() {
    let good = header_bytes();
    assert_eq!(good[..8], MAGIC);

    let mut b = good.clone();
    b[0..8].copy_from_slice(b"PK\x03\x04zip!");
    let e = header_error(&b);
    assert!(matches!(e, RecordError::BadMagic { .. }), "{e}");
    assert!(e.to_string().contains("not a .shoal recording"), "{e}");

    let mut b = good.clone();
    b[8..10].copy_from_slice(&3u16.to_le_bytes());
    let e = header_error(&b);
    assert!(matches!(e, RecordError::UnsupportedVersion { found: 3, supported: 2 }), "{e}");
    assert!(e.to_string().contains("version 3"), "{e}");

    let mut b = good.clone();
    b[10] = 1;
    assert!(matches!(header_error(&b), RecordError::ReservedNotZero { found: 1 }));

    // An absurd length is refused before anything is allocated for it.
    let mut b = good.clone();
    b[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = header_error(&b);
    assert!(matches!(e, RecordError::HeaderTooLarge { len: 0xffff_ffff, .. }), "{e}");
    assert!(e.to_string().contains("byte 12"), "{e}");

    // A plausible length that runs past the end of the file.
    let mut b = good.clone();
    b[12..16].copy_from_slice(&(1u32 << 20).to_le_bytes());
    let e = header_error(&b);
    assert!(matches!(e, RecordError::TruncatedHeader { needed, .. } if needed == 20 + (1 << 20)), "{e}");

    let mut b = good.clone();
    let last = b.len() - 2;
    b[last] ^= 0x20;
    let e = header_error(&b);
    assert!(matches!(e, RecordError::HeaderCrc { .. }), "{e}");
    assert!(e.to_string().contains("checksum mismatch"), "{e}");

    // Valid checksum over JSON that is not a header.
    let mut b = good[..20].to_vec();
    b.extend_from_slice(br#"{"scene": 3}"#);
    b[12..16].copy_from_slice(&12u32.to_le_bytes());
    refresh_header_crc(&mut b);
    let e = header_error(&b);
    assert!(matches!(e, RecordError::HeaderJson { .. }), "{e}");
    assert!(e.to_string().contains("header JSON"), "{e}");

    for (bytes, what) in
        [(&b""[..], "empty"), (&good[..5], "magic only in part"), (&good[..15], "prelude cut")]
    {
        let e = header_error(bytes);
        assert!(matches!(e, RecordError::TruncatedHeader { .. }), "{what}: {e}");
    }
}

#[test]
fn damaged_frames_are_errors_naming_the_frame_and_offset() {
    let (good, ends) = write(&header(2), &frames(4, 3));
    // Frame 2's record starts where frame 1's ends.
    let start = ends[1] as usize;

    let mut b = good.clone();
    b[start + 40] ^= 0x01;
    let mut r = RecordingReader::new(Cursor::new(&b)).unwrap();
    let got: Vec<_> = r.frames().collect();
    assert_eq!(got.len(), 3, "two good frames, then the error, then nothing");
    assert!(got[0].is_ok() && got[1].is_ok());
    let e = got[2].as_ref().unwrap_err();
    assert!(matches!(e, RecordError::FrameCrc { frame: 2, offset, .. } if *offset == start as u64), "{e}");
    assert!(e.to_string().contains(&format!("frame 2 at byte {start}")), "{e}");

    let mut b = good.clone();
    b[start + 1] ^= 0x10;
    let e = read_all(Cursor::new(&b)).unwrap_err();
    assert!(matches!(e, RecordError::FrameLengthCheck { frame: 2, .. }), "{e}");
    let mut r = RecordingReader::new(Cursor::new(&b)).unwrap();
    assert!(matches!(r.index().unwrap_err(), RecordError::FrameLengthCheck { frame: 2, .. }));

    // A tail of zeros, as a crash can leave: damage at the first zero record, after every
    // whole frame.
    let mut b = good.clone();
    b.extend_from_slice(&[0; 40]);
    let mut r = RecordingReader::new(Cursor::new(&b)).unwrap();
    let got: Vec<_> = r.frames().collect();
    assert_eq!(got.len(), 5);
    assert!(got[..4].iter().all(Result::is_ok));
    let e = got[4].as_ref().unwrap_err();
    assert!(matches!(e, RecordError::FrameLengthCheck { frame: 4, len: 0, .. }), "{e}");
}

#[test]
fn headers_that_json_cannot_hold_are_refused_by_the_writer() {
    let h = Header { dt: f64::NAN, ..header(1) };
    assert!(matches!(RecordingWriter::new(Vec::new(), &h).unwrap_err(), RecordError::InvalidHeader(_)));
}

/// Reads everything a reader will give, both ways; the point is that it returns.
fn read_everything(bytes: &[u8]) -> Result<usize, RecordError> {
    let mut r = RecordingReader::new(Cursor::new(bytes))?;
    let mut n = 0;
    for f in r.frames() {
        f?;
        n += 1;
    }
    let mut r = RecordingReader::new(Cursor::new(bytes))?;
    let count = r.frame_count()?;
    for i in 0..count {
        r.read_frame(i)?;
    }
    Ok(n)
}

/// The payload of a real frame (3 fishes, plants, food, hook, events).
fn real_payload() -> Vec<u8> {
    let h = header(2);
    let header_len = write(&h, &[]).0.len();
    let (good, _) = write(&h, &frames(1, 3));
    good[header_len + 12..].to_vec()
}

/// One record with a valid length check and CRC around `payload`.
fn record(payload: &[u8]) -> Vec<u8> {
    let len = (payload.len() as u32).to_le_bytes();
    let mut b = len.to_vec();
    b.extend_from_slice(&crc32fast::hash(&len).to_le_bytes());
    b.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    b.extend_from_slice(payload);
    b
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..4096), prelude in any::<bool>()) {
        let mut b = if prelude { header_bytes() } else { Vec::new() };
        b.extend_from_slice(&bytes);
        let _ = read_everything(&b);
    }

    #[test]
    fn random_payloads_with_valid_checksums_never_panic(
        payload in proptest::collection::vec(any::<u8>(), 0..2048),
        keep in 0usize..2048,
        flips in proptest::collection::vec((any::<usize>(), 1u8..=255), 0..8),
    ) {
        let mut b = header_bytes();
        b.extend_from_slice(&record(&payload));
        // Also a real payload with bytes changed and checksums made valid again, so that the
        // decoder (not the CRC) meets the damage.
        let mut p = real_payload();
        p.truncate(keep.max(1).min(p.len()));
        for (at, x) in flips {
            let n = p.len();
            p[at % n] ^= x;
        }
        b.extend_from_slice(&record(&p));
        let _ = read_everything(&b);
    }

    #[test]
    fn any_single_byte_corruption_is_detected(at in any::<usize>(), x in 1u8..=255) {
        let (good, _) = write(&header(2), &frames(3, 2));
        let mut b = good.clone();
        let at = at % b.len();
        b[at] ^= x;
        prop_assert!(read_everything(&b).is_err(), "a change at byte {} went unnoticed", at);
    }
}

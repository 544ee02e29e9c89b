//! The paper's plates as scenes (`scenes/plates/`, docs/film.md): each does what its Plate
//! shows, measured from its recording over the span its `# film:` line names.

use std::path::{Path, PathBuf};
use std::process::Command;

use shoal::record::{Event, Frame, RecordingReader};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The plate's film span and still time, from its comment lines.
fn span(name: &str) -> (f64, f64, f64) {
    let text = std::fs::read_to_string(repo().join(format!("scenes/plates/{name}.toml"))).unwrap();
    let line = |key: &str| -> Vec<f64> {
        let l = text
            .lines()
            .find_map(|l| l.strip_prefix(key))
            .unwrap_or_else(|| panic!("{name}: no `{key}` line"));
        l.split_whitespace().map(|x| x.parse().unwrap()).collect()
    };
    let film = line("# film:");
    let still = line("# still:");
    assert!(
        film[0] < film[1] && (film[0]..=film[1]).contains(&still[0]),
        "{name}: film {film:?}, still {still:?}"
    );
    (film[0], film[1], still[0])
}

/// The plate run to the end of its film, every 15th step recorded.
fn frames(name: &str) -> Vec<Frame> {
    let (_, to, _) = span(name);
    let out = std::env::temp_dir().join(format!("shoal-plate-{}-{name}.shoal", std::process::id()));
    let scene = repo().join(format!("scenes/plates/{name}.toml"));
    let r = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .args([
            "run",
            scene.to_str().unwrap(),
            "--duration",
            &to.to_string(),
            "--record-every",
            "15",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let mut reader = RecordingReader::open(&out).unwrap();
    reader.frames().map(|f| f.unwrap()).collect()
}

fn centre(nodes: &[[f32; 3]; 23]) -> [f64; 3] {
    let mut c = [0.0; 3];
    for n in nodes {
        for k in 0..3 {
            c[k] += n[k] as f64 / 23.0;
        }
    }
    c
}

fn events(frames: &[Frame]) -> Vec<(f64, Event)> {
    frames.iter().flat_map(|f| f.events.iter().map(move |e| (f.time, *e))).collect()
}

#[test]
fn plate1_the_first_fish_to_bite_is_dragged_to_the_surface() {
    let f = frames("plate1-go-fish");
    let hooked: Vec<(f64, u32)> = events(&f)
        .into_iter()
        .filter_map(|(t, e)| if let Event::Hooked { fish } = e { Some((t, fish)) } else { None })
        .collect();
    assert_eq!(hooked.len(), 1, "{hooked:?}");
    let (t, id) = hooked[0];
    let last = f.last().unwrap();
    let fish = last.fishes.iter().find(|x| x.id == id).unwrap();
    let z = centre(&fish.nodes)[2];
    eprintln!(
        "plate 1: fish {id} hooked at {t:.2} s; at {:.1} s its centre is {z:.2} m up (surface at 4 m)",
        last.time
    );
    assert!(t < 35.0, "hooked at {t} s, after the line starts to rise");
    assert!(z > 3.5, "the hooked fish is at {z} m, not at the surface");
}

#[test]
fn plate2_the_predator_eats_a_prey() {
    let f = frames("plate2-predator");
    let eaten: Vec<f64> = events(&f)
        .into_iter()
        .filter(|(_, e)| matches!(e, Event::PreyEaten { .. }))
        .map(|(t, _)| t)
        .collect();
    eprintln!("plate 2: prey eaten at {eaten:?} s");
    let (_, _, still) = span("plate2-predator");
    assert!(!eaten.is_empty(), "no prey eaten");
    assert!((eaten[0] - still).abs() < 1.0, "the still ({still} s) misses the strike ({} s)", eaten[0]);
}

/// Groups of at least 3 fishes whose centres are linked within `link` metres.
fn groups(f: &Frame, link: f64) -> usize {
    let c: Vec<[f64; 3]> = f.fishes.iter().map(|x| centre(&x.nodes)).collect();
    let mut label: Vec<usize> = (0..c.len()).collect();
    fn root(l: &mut [usize], mut i: usize) -> usize {
        while l[i] != i {
            l[i] = l[l[i]];
            i = l[i];
        }
        i
    }
    for i in 0..c.len() {
        for j in i + 1..c.len() {
            let d = (0..3).map(|k| (c[i][k] - c[j][k]).powi(2)).sum::<f64>().sqrt();
            if d < link {
                let (a, b) = (root(&mut label, i), root(&mut label, j));
                label[a] = b;
            }
        }
    }
    let mut sizes = std::collections::BTreeMap::new();
    for i in 0..c.len() {
        *sizes.entry(root(&mut label, i)).or_insert(0) += 1;
    }
    sizes.values().filter(|&&n| n >= 3).count()
}

#[test]
fn plate3_the_school_splits_around_the_rock_and_rejoins() {
    let f = frames("plate3-school");
    let (from, _, still) = span("plate3-school");
    // 3 body lengths of these 0.2 m prey, as the minds test counts groups.
    let mut seq: Vec<(f64, usize)> = vec![];
    for fr in f.iter().filter(|fr| fr.time >= from) {
        let n = groups(fr, 0.6);
        if seq.last().map(|s| s.1) != Some(n) {
            seq.push((fr.time, n));
        }
    }
    eprintln!("plate 3: groups over the film {seq:?}");
    assert_eq!(seq[0].1, 1, "not one school at the start of the film");
    assert!(seq.iter().any(|s| s.1 >= 2), "the school never split");
    assert_eq!(seq.last().unwrap().1, 1, "the school did not rejoin");
    let at_still = f.iter().min_by(|a, b| (a.time - still).abs().total_cmp(&(b.time - still).abs())).unwrap();
    assert!(groups(at_still, 0.6) >= 2, "the still ({still} s) is not of the split school");
}

#[test]
fn plate4_courtship_competition_then_circling_ascent_and_nuzzling() {
    let f = frames("plate4-courtship");
    let (from, to, still) = span("plate4-courtship");
    let stages: Vec<(f64, u32, u8)> =
        events(&f)
            .into_iter()
            .filter_map(|(t, e)| {
                if let Event::CourtshipStage { fish, stage } = e {
                    Some((t, fish, stage))
                } else {
                    None
                }
            })
            .collect();
    let in_film = |s: u8| {
        stages.iter().filter(|x| x.2 == s && (from..=to).contains(&x.0)).map(|x| x.1).collect::<Vec<_>>()
    };
    let looping = in_film(shoal::record::courtship::LOOPING);
    let nuzzling: Vec<f64> =
        stages.iter().filter(|x| x.2 == shoal::record::courtship::NUZZLING).map(|x| x.0).collect();
    eprintln!("plate 4: stages {stages:?}");
    // A male other than the one that goes on to circle loops for her during the film: the
    // competition.
    let circling = in_film(shoal::record::courtship::CIRCLING);
    assert!(!circling.is_empty(), "no circling in the film");
    assert!(
        looping.iter().any(|m| !circling.contains(m)),
        "no rival looping in the film: {looping:?} vs {circling:?}"
    );
    assert!(!in_film(shoal::record::courtship::ASCENDING).is_empty(), "no ascent in the film");
    assert!(
        nuzzling.iter().any(|&t| t >= from && t <= still),
        "no nuzzling by the still ({still} s): {nuzzling:?}"
    );
}

//! What `shoal info REC` prints: the header's essentials, the frame count and span, and how
//! many fishes of each species the first and last frames hold. Reads two frames and the
//! record heads, not the whole file.

use std::io::{Read, Seek};

use serde::Serialize;

use super::{Frame, RecordError, RecordingReader};

/// A recording at a glance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Info {
    /// The file's format version.
    pub format_version: u16,
    /// What produced the recording ([`Header::software`](super::Header::software)).
    pub software: String,
    /// The run's seed.
    pub seed: u64,
    /// World step, seconds.
    pub dt: f64,
    /// Whole frames.
    pub frames: u64,
    /// World step of the first frame (`None` without frames).
    pub first_step: Option<u64>,
    /// World step of the last whole frame (`None` without frames).
    pub last_step: Option<u64>,
    /// Simulated time from the first frame to the last, seconds.
    pub duration: f64,
    /// True when the file ends inside a frame (a cut-off write).
    pub truncated: bool,
    /// Bytes after the last whole frame that were not read as a frame.
    pub bytes_ignored: u64,
    /// Fish counts by species, in the header's species order.
    pub species: Vec<SpeciesCount>,
}

/// Fishes of one species in the first and last frames.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct SpeciesCount {
    /// The species' name (made up, `species N`, for a code the header does not name).
    pub name: String,
    /// `"predator"`, `"prey"` or `"pacifist"` (empty for an unnamed code).
    pub kind: String,
    /// Its fishes in the first frame.
    pub first: u32,
    /// Its fishes in the last whole frame.
    pub last: u32,
}

impl<R: Read + Seek> RecordingReader<R> {
    /// The recording at a glance.
    pub fn info(&mut self) -> Result<Info, RecordError> {
        let index = self.index()?.clone();
        let (first, last) = match index.entries.len() {
            0 => (None, None),
            n => (Some(self.read_frame(0)?), Some(self.read_frame(n - 1)?)),
        };
        let h = self.header();
        let mut species: Vec<SpeciesCount> = h
            .species
            .iter()
            .map(|s| SpeciesCount { name: s.name.clone(), kind: s.kind.clone(), first: 0, last: 0 })
            .collect();
        let mut count = |f: &Option<Frame>, last: bool| {
            for fish in f.iter().flat_map(|f| &f.fishes) {
                let i = fish.species as usize;
                // A code the header does not name still counts, under a made-up name.
                while species.len() <= i {
                    let name = format!("species {}", species.len());
                    species.push(SpeciesCount { name, kind: String::new(), first: 0, last: 0 });
                }
                let c = &mut species[i];
                if last {
                    c.last += 1;
                } else {
                    c.first += 1;
                }
            }
        };
        count(&first, false);
        count(&last, true);
        let e = &index.entries;
        Ok(Info {
            format_version: h.format_version,
            software: h.software.clone(),
            seed: h.seed,
            dt: h.dt,
            frames: e.len() as u64,
            first_step: e.first().map(|e| e.step),
            last_step: e.last().map(|e| e.step),
            duration: match (e.first(), e.last()) {
                (Some(a), Some(b)) => b.time - a.time,
                _ => 0.0,
            },
            truncated: index.summary.truncated,
            bytes_ignored: index.summary.bytes_ignored,
            species,
        })
    }
}

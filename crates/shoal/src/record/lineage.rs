//! What a run with life leaves behind (`docs/life.md`): the [`LifeReport`] a run summary
//! carries (counts, the census, the ledger of every fish with its genome, parents and
//! generation), the trait means per generation and the family tree that `shoal lineage`
//! prints.

use std::collections::BTreeMap;
use std::fmt::Write;

use serde::{Deserialize, Serialize};

use super::Frame;
use crate::genome::TRAIT_NAMES;
use crate::world::life::{Census, Death, LifeCounts, LifeRecord};
use crate::world::World;

/// What a recording keeps of the life of its world (`docs/life.md`, `docs/recording.md`),
/// in each frame's life section: everything that changed since the previous recorded frame.
/// From them a recording gives the same [`LifeReport`] as the run's summary
/// ([`LifeReport::from_frames`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum LifeEntry {
    /// A fish entered the ledger (a founder in the first frame, a larva when it hatched): its
    /// record as it was born (`died`, `death` and `children` unset), and the slot it is in
    /// (`None` if it died before a frame showed it).
    Born {
        /// Its slot, the id frames give it.
        fish: Option<u32>,
        /// Its ledger record at birth.
        record: LifeRecord,
    },
    /// A fish of the ledger died.
    Died {
        /// Its serial.
        serial: u64,
        /// When, seconds.
        time: f64,
        /// How.
        death: Death,
    },
    /// The world took a census (every ten seconds).
    Census(Census),
    /// Life's counts, when they changed.
    Counts(LifeCounts),
}

/// The recorder's side: what of the world's life its frames have already carried.
#[derive(Debug, Clone, Default)]
pub struct LifeLog {
    /// Ledger entries recorded as born.
    born: usize,
    /// Census entries recorded.
    census: usize,
    /// Serials recorded as born and not yet as dead.
    living: std::collections::BTreeSet<u64>,
    counts: Option<LifeCounts>,
}

impl LifeLog {
    /// A log of `world` as if a frame of it now had been recorded: what its life holds so far
    /// is not carried again (a run resumed from a snapshot, whose recording has it).
    pub fn caught_up(world: &World) -> Self {
        let mut log = Self::default();
        log.entries(world);
        log
    }

    /// What of `world`'s life changed since the last call: for the frame of `world` now.
    /// Nothing in a world without life.
    pub fn entries(&mut self, world: &World) -> Vec<LifeEntry> {
        let Some(life) = world.state().life.as_ref() else { return Vec::new() };
        let mut out = Vec::new();
        if life.ledger.len() > self.born {
            let first = self.born as u64;
            let slots: BTreeMap<u64, u32> = world
                .state()
                .live()
                .filter_map(|i| {
                    world.state().fish[i]
                        .life
                        .as_deref()
                        .filter(|l| l.serial >= first)
                        .map(|l| (l.serial, i as u32))
                })
                .collect();
            for r in &life.ledger[self.born..] {
                let record = LifeRecord { died: None, death: None, children: 0, ..r.clone() };
                out.push(LifeEntry::Born { fish: slots.get(&r.lineage.serial).copied(), record });
                self.living.insert(r.lineage.serial);
            }
            self.born = life.ledger.len();
        }
        let dead: Vec<u64> =
            self.living.iter().copied().filter(|&k| life.ledger[k as usize].death.is_some()).collect();
        for serial in dead {
            let r = &life.ledger[serial as usize];
            if let (Some(time), Some(death)) = (r.died, r.death) {
                out.push(LifeEntry::Died { serial, time, death });
            }
            self.living.remove(&serial);
        }
        out.extend(life.census[self.census.min(life.census.len())..].iter().map(|c| LifeEntry::Census(*c)));
        self.census = life.census.len();
        if self.counts != Some(life.counts) {
            out.push(LifeEntry::Counts(life.counts));
            self.counts = Some(life.counts);
        }
        out
    }
}

/// A run's life: in the run summary's `life` field, and what `shoal lineage` reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LifeReport {
    /// Counts over the run.
    pub counts: LifeCounts,
    /// The population every ten seconds.
    pub census: Vec<Census>,
    /// Every fish that lived, by serial.
    pub ledger: Vec<LifeRecord>,
    /// The world's species names, by index (a ledger entry's `species`).
    pub species: Vec<String>,
    /// Simulated time at the end, seconds.
    pub end: f64,
}

impl LifeReport {
    /// The report of `world`, if it has life.
    pub fn of(world: &World) -> Option<Self> {
        let life = world.state().life.as_ref()?;
        Some(LifeReport {
            counts: life.counts,
            census: life.census.clone(),
            ledger: life.ledger.clone(),
            species: world.species().iter().map(|s| s.name.clone()).collect(),
            end: world.time(),
        })
    }
}

impl LifeReport {
    /// The report a recording's frames give (their life sections, in order), with `species`
    /// the header's species names; `None` if no frame carries life (a world without it, or a
    /// recording of the format's first version). It equals the run summary's when the last
    /// frame is of the run's last step.
    pub fn from_frames<'a>(
        frames: impl IntoIterator<Item = &'a Frame>,
        species: Vec<String>,
    ) -> Option<Self> {
        let mut b = LifeReportBuilder::new(species);
        for f in frames {
            b.add(f);
        }
        b.finish()
    }
}

/// [`LifeReport::from_frames`] a frame at a time, for a recording read as it streams.
#[derive(Debug, Clone)]
pub struct LifeReportBuilder {
    report: LifeReport,
    any: bool,
}

impl LifeReportBuilder {
    /// A builder for a recording whose header names `species`.
    pub fn new(species: Vec<String>) -> Self {
        let report = LifeReport {
            counts: LifeCounts::default(),
            census: Vec::new(),
            ledger: Vec::new(),
            species,
            end: 0.0,
        };
        Self { report, any: false }
    }

    /// The next frame's life section.
    pub fn add(&mut self, f: &Frame) {
        let report = &mut self.report;
        report.end = f.time;
        for e in &f.life {
            self.any = true;
            match e {
                LifeEntry::Born { record, .. } => {
                    let serial = record.lineage.serial as usize;
                    if report.ledger.len() <= serial {
                        report.ledger.resize(serial + 1, record.clone());
                    }
                    report.ledger[serial] = record.clone();
                    if let Some(parents) = record.lineage.parents {
                        for p in parents {
                            if let Some(r) = report.ledger.get_mut(p as usize) {
                                r.children += 1;
                            }
                        }
                    }
                }
                LifeEntry::Died { serial, time, death } => {
                    if let Some(r) = report.ledger.get_mut(*serial as usize) {
                        r.died = Some(*time);
                        r.death = Some(*death);
                    }
                }
                LifeEntry::Census(c) => report.census.push(*c),
                LifeEntry::Counts(c) => report.counts = *c,
            }
        }
    }

    /// The report; `None` if no frame carried life.
    pub fn finish(self) -> Option<LifeReport> {
        self.any.then_some(self.report)
    }
}

/// One generation's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationStats {
    /// The generation (founders 0).
    pub generation: u32,
    /// Fishes of it that lived.
    pub count: usize,
    /// Of them, eaten by predators.
    pub eaten: usize,
    /// Of them, starved.
    pub starved: usize,
    /// Of them, alive at the end.
    pub alive: usize,
    /// Mean children hatched per fish.
    pub children: f64,
    /// Mean of each trait ([`TRAIT_NAMES`]).
    pub means: BTreeMap<String, f64>,
    /// Standard deviation of each trait.
    pub sds: BTreeMap<String, f64>,
}

/// The figures of each generation, in order, of the ledger's fishes of species `species` (a
/// name; all species when `None`).
pub fn generations(r: &LifeReport, species: Option<&str>) -> Vec<GenerationStats> {
    let mut by: BTreeMap<u32, Vec<&LifeRecord>> = BTreeMap::new();
    for rec in &r.ledger {
        if species.is_none_or(|s| r.species.get(rec.species).is_some_and(|n| n == s)) {
            by.entry(rec.lineage.generation).or_default().push(rec);
        }
    }
    by.into_iter()
        .map(|(generation, recs)| {
            let n = recs.len();
            let mut means = BTreeMap::new();
            let mut sds = BTreeMap::new();
            for (k, name) in TRAIT_NAMES.iter().enumerate() {
                let v: Vec<f64> = recs.iter().map(|r| r.lineage.genome.traits()[k]).collect();
                let m = v.iter().sum::<f64>() / n as f64;
                let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n as f64).sqrt();
                means.insert(name.to_string(), m);
                sds.insert(name.to_string(), sd);
            }
            GenerationStats {
                generation,
                count: n,
                eaten: recs.iter().filter(|r| r.death == Some(Death::Eaten)).count(),
                starved: recs.iter().filter(|r| r.death == Some(Death::Starved)).count(),
                alive: recs.iter().filter(|r| r.died.is_none()).count(),
                children: recs.iter().map(|r| f64::from(r.children)).sum::<f64>() / n as f64,
                means,
                sds,
            }
        })
        .collect()
}

/// The family tree as text: each founder, and under every fish its children (listed under
/// their mother, with their father named), indented by generation. At most `max_lines` lines
/// (then a line saying how many were left out).
pub fn tree(r: &LifeReport, max_lines: usize) -> String {
    let mut children: Vec<Vec<u64>> = vec![Vec::new(); r.ledger.len()];
    let mut roots = Vec::new();
    for rec in &r.ledger {
        match rec.lineage.parents {
            Some([mother, _]) if (mother as usize) < children.len() => {
                children[mother as usize].push(rec.lineage.serial)
            }
            _ => roots.push(rec.lineage.serial),
        }
    }
    let mut out = String::new();
    let mut lines = 0usize;
    let mut stack: Vec<(u64, usize)> = roots.iter().rev().map(|&s| (s, 0)).collect();
    while let Some((serial, depth)) = stack.pop() {
        if lines == max_lines {
            let _ = writeln!(out, "… {} more fishes", r.ledger.len() - lines);
            break;
        }
        let rec = &r.ledger[serial as usize];
        let l = &rec.lineage;
        let sex = if rec.male { "m" } else { "f" };
        let name = r.species.get(rec.species).map_or("?", String::as_str);
        let father = l.parents.map_or(String::new(), |[_, f]| format!(" × #{f}"));
        let fate = match (rec.died, rec.death) {
            (Some(t), Some(Death::Eaten)) => format!("eaten at {t:.0} s"),
            (Some(t), Some(Death::Starved)) => format!("starved at {t:.0} s"),
            _ => "alive".into(),
        };
        let _ = writeln!(
            out,
            "{:indent$}#{serial} {name} {sex} gen {}{father}, born {:.0} s, {fate}, {} children, length ×{:.2} f0 {:.2}",
            "",
            l.generation,
            l.born,
            rec.children,
            l.genome.length_scale,
            l.genome.f0,
            indent = 2 * depth
        );
        lines += 1;
        for &c in children[serial as usize].iter().rev() {
            stack.push((c, depth + 1));
        }
    }
    out
}

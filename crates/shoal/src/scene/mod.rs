//! Scene files (DESIGN §9, issue 4): a world described in TOML — the water and its fields,
//! species with habits and sizes, populations, rocks, plants, food, the hook and camera
//! scripts, the time step and the seed — read into the plain data model of [`model`] and
//! validated before anything runs. `docs/scenes.md` documents every field.
//!
//! Reading goes: TOML text → toml's spanned tree ([`toml::de::DeTable`]) → species merged
//! over the built-in they inherit ([`species`]), and the keys of rocks and hook steps checked
//! against their shape or action (`tagged`) → a path-tracking serde deserializer (`de`)
//! → range and consistency rules (`validate`). Every problem on the way becomes a
//! [`Diagnostic`] with file, line, column and dotted field path; nothing on any input
//! panics.

pub mod build;
mod de;
pub mod error;
pub mod model;
pub mod species;
mod tagged;
mod validate;

pub use build::build_world;

use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;

use serde_spanned::Spanned;
use toml::de::{DeTable, DeValue};

pub use error::{Diagnostic, ErrorKind, SceneError};
pub use model::*;
pub use species::{builtin, builtin_species, BUILTIN_NAMES};

use error::{line_column, nearest, Problem};

/// Resource limits: what a scene may ask the simulation to allocate. Checked by adding up
/// counts, before anything is allocated.
pub mod limits {
    /// Fishes in the whole scene.
    pub const MAX_FISHES: u64 = 100_000;
    /// `[[species]]` tables.
    pub const MAX_SPECIES: u64 = 256;
    /// `[[population]]` tables.
    pub const MAX_POPULATIONS: u64 = 1_024;
    /// `[[rock]]` tables.
    pub const MAX_ROCKS: u64 = 10_000;
    /// `[[plant]]` tables.
    pub const MAX_PLANTS: u64 = 10_000;
    /// Plant chain segments in all, Σ segments × (1 + fronds).
    pub const MAX_PLANT_NODES: u64 = 1_000_000;
    /// Segments of one plant stem.
    pub const MAX_PLANT_SEGMENTS: u32 = 64;
    /// Fronds of one plant.
    pub const MAX_PLANT_FRONDS: u32 = 16;
    /// Food particles alive at once (`food.count`).
    pub const MAX_FOOD: u64 = 100_000;
    /// Vortices of the current.
    pub const MAX_VORTICES: u64 = 256;
    /// Temperature vents.
    pub const MAX_VENTS: u64 = 256;
    /// Steps of the hook script.
    pub const MAX_HOOK_STEPS: u64 = 1_000;
    /// Keyframes of the camera script.
    pub const MAX_CAMERA_KEYS: u64 = 10_000;
    /// Rows, and heights per row, of the seabed grid.
    pub const MAX_SEABED_SIDE: usize = 256;
    /// Size of a scene file, bytes.
    pub const MAX_FILE_BYTES: usize = 8 << 20;
    /// Largest current speed (uniform flow, vortex strength), m/s.
    pub const MAX_CURRENT: f64 = 10.0;
    /// Smallest time step, seconds.
    pub const MIN_DT: f64 = 1e-4;
    /// Largest time step, seconds.
    pub const MAX_DT: f64 = 0.1;
}

/// The built-in default scene (`scenes/tank.toml`, the paper's benchmark), as text.
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../../../scenes/tank.toml");

/// The built-in default scene, so that `shoal run` and `shoal view` work with no file.
pub fn default_scene() -> Scene {
    // The test `the_built_in_scene_is_valid` keeps this from failing.
    parse(DEFAULT_SCENE_TOML, "tank.toml (built in)").expect("the built-in scene is valid")
}

/// Reads and validates the scene file at `path`. A file that cannot be read is
/// [`SceneError::Io`]; anything wrong with its contents is [`SceneError::Invalid`].
pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
    let path = path.as_ref();
    let io = |source| SceneError::Io { path: path.to_path_buf(), source };
    let name = path.display().to_string();
    let len = std::fs::metadata(path).map_err(io)?.len();
    if len > limits::MAX_FILE_BYTES as u64 {
        return Err(too_big(&name, len));
    }
    let bytes = std::fs::read(path).map_err(io)?;
    parse_bytes(&bytes, &name)
}

/// Parses and validates scene bytes, which must be UTF-8; `file` names them in errors.
pub fn parse_bytes(bytes: &[u8], file: &str) -> Result<Scene, SceneError> {
    if bytes.len() > limits::MAX_FILE_BYTES {
        return Err(too_big(file, bytes.len() as u64));
    }
    match std::str::from_utf8(bytes) {
        Ok(text) => parse(text, file),
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            // The valid prefix is UTF-8, so it can be measured as text.
            let (line, column) = line_column(std::str::from_utf8(good).unwrap_or(""), good.len());
            Err(SceneError::Invalid(vec![Diagnostic {
                file: file.to_string(),
                line,
                column,
                field: String::new(),
                kind: ErrorKind::Syntax,
                expected: "UTF-8 text".to_string(),
                found: Some(format!("the byte 0x{:02x}", bytes[e.valid_up_to()])),
                suggestion: None,
            }]))
        }
    }
}

fn too_big(file: &str, len: u64) -> SceneError {
    SceneError::Invalid(vec![Diagnostic {
        file: file.to_string(),
        line: 1,
        column: 1,
        field: String::new(),
        kind: ErrorKind::ResourceLimit,
        expected: format!("a scene file of at most {} bytes", limits::MAX_FILE_BYTES),
        found: Some(format!("{len} bytes")),
        suggestion: None,
    }])
}

/// At most this many diagnostics are reported for one file; the rest are usually echoes.
const MAX_DIAGNOSTICS: usize = 50;

/// Parses and validates scene text; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
    if text.len() > limits::MAX_FILE_BYTES {
        return Err(too_big(file, text.len() as u64));
    }
    let place = |problems: Vec<Problem>, index: &SpanIndex| {
        let mut d: Vec<Diagnostic> = problems.into_iter().map(|p| index.place(p, text, file)).collect();
        d.sort_by_key(|d| (d.line, d.column));
        d.truncate(MAX_DIAGNOSTICS);
        SceneError::Invalid(d)
    };

    let (doc, errors) = DeTable::parse_recoverable(text);
    if let Some(first) = errors.first() {
        // After the first syntax error the parser's recovery guesses; later errors are
        // mostly echoes of the first (an unclosed array reports every line after it).
        return Err(place(vec![syntax_problem(first)], &SpanIndex::default()));
    }
    // Spans are indexed before the built-in species are merged in, so that every path maps to
    // text in this file (or to its nearest ancestor that is in it).
    let index = SpanIndex::build(&doc);

    let builtin_text: Vec<(&str, String)> =
        BUILTIN_NAMES.iter().zip(builtin_species().iter()).map(|(n, s)| (*n, builtin_toml(s))).collect();
    let mut builtin_trees = Vec::new();
    for (name, t) in &builtin_text {
        match DeTable::parse(t) {
            Ok(tree) => builtin_trees.push((*name, tree.into_inner())),
            Err(e) => {
                return Err(place(
                    vec![Problem::new(
                        ErrorKind::Syntax,
                        "",
                        format!("a valid built-in species `{name}`: {e}"),
                    )],
                    &index,
                ))
            }
        }
    }

    let mut doc = doc;
    let problems = merge_species(doc.get_mut(), &builtin_trees);
    if !problems.is_empty() {
        return Err(place(problems, &index));
    }
    // Keys that depend on a rock's shape or a hook step's action are checked on the tree (a
    // typed rock or step has no room for a key of another shape); validation reports them.
    let tagged = tagged::check(doc.get_mut());
    let root = de::root_value(doc);
    let scene: Scene = de::from_tree(&root).map_err(|e| place(vec![*e.problem], &index))?;
    let problems = validate::check(&scene, tagged);
    if !problems.is_empty() {
        return Err(place(problems, &index));
    }
    Ok(scene)
}

fn builtin_toml(s: &SpeciesDef) -> String {
    // Serializing a plain struct of numbers, strings and tables cannot fail; an empty table
    // would still merge harmlessly.
    toml::to_string(s).unwrap_or_default()
}

fn syntax_problem(e: &toml::de::Error) -> Problem {
    let msg = e.message().trim().replace('\n', "; ");
    let (found, expected) = match msg.split_once(", expected ") {
        Some((f, x)) => (f.to_string(), x.to_string()),
        None => (msg.clone(), "valid TOML".to_string()),
    };
    let mut p = Problem::new(ErrorKind::Syntax, "", expected).found(found);
    p.span = e.span();
    p
}

/// Merges each `[[species]]` table over the built-in species it inherits (named by
/// `inherits`, else chosen by `kind`, else `default`): keys the scene gives win, nested tables
/// merge key by key. The built-in's `name` is not inherited, so a species without one is
/// still reported as missing it.
fn merge_species<'i>(doc: &mut DeTable<'i>, builtins: &[(&'static str, DeTable<'i>)]) -> Vec<Problem> {
    let mut problems = Vec::new();
    let Some(list) = doc.get_mut("species") else { return problems };
    let DeValue::Array(items) = list.get_mut() else { return problems };
    for (i, item) in items.iter_mut().enumerate() {
        let span = item.span();
        let DeValue::Table(t) = item.get_mut() else { continue };
        let base = match t.get("inherits") {
            Some(v) => match v.get_ref() {
                DeValue::String(s) if BUILTIN_NAMES.contains(&s.as_ref()) => {
                    BUILTIN_NAMES.iter().copied().find(|n| *n == s.as_ref())
                }
                DeValue::String(s) => {
                    problems.push(
                        Problem::new(
                            ErrorKind::UnknownSpecies,
                            format!("species[{i}].inherits"),
                            format!("the name of a built-in species: {}", BUILTIN_NAMES.join(", ")),
                        )
                        .found(format!("{:?}", s.as_ref()))
                        .suggest(nearest(s, BUILTIN_NAMES))
                        .span(v.span()),
                    );
                    None
                }
                other => {
                    problems.push(
                        Problem::new(
                            ErrorKind::WrongType,
                            format!("species[{i}].inherits"),
                            "a string naming a built-in species",
                        )
                        .found(de::describe(other))
                        .span(v.span()),
                    );
                    None
                }
            },
            None => Some(match t.get("kind").map(|k| k.get_ref()) {
                Some(DeValue::String(k)) => species::builtin_for_kind(k),
                _ => "default",
            }),
        };
        let Some(base) = base else { continue };
        let Some((_, tree)) = builtins.iter().find(|(n, _)| *n == base) else { continue };
        if !t.contains_key("inherits") {
            t.insert(
                Spanned::new(span.clone(), "inherits".into()),
                Spanned::new(span.clone(), DeValue::String(base.into())),
            );
        }
        merge_under(t, tree, true);
    }
    problems
}

/// Adds to `over` every key of `base` it lacks; tables present in both merge recursively.
fn merge_under<'i>(over: &mut DeTable<'i>, base: &DeTable<'i>, top: bool) {
    for (k, bv) in base.iter() {
        if top && k.get_ref() == "name" {
            continue;
        }
        match over.get_mut(k.get_ref().as_ref()) {
            None => {
                over.insert(k.clone(), bv.clone());
            }
            Some(ov) => {
                if let (DeValue::Table(ot), DeValue::Table(bt)) = (ov.get_mut(), bv.get_ref()) {
                    merge_under(ot, bt, false);
                }
            }
        }
    }
}

/// Byte spans of every key and value in the file, by dotted path.
#[derive(Debug, Default)]
struct SpanIndex {
    spans: HashMap<String, Range<usize>>,
}

impl SpanIndex {
    fn build(doc: &Spanned<DeTable<'_>>) -> Self {
        let mut idx = SpanIndex::default();
        idx.spans.insert(String::new(), doc.span());
        idx.table("", doc.get_ref());
        idx
    }

    fn table(&mut self, path: &str, t: &DeTable<'_>) {
        for (k, v) in t.iter() {
            let p = de::join(path, k.get_ref());
            self.value(p, v);
        }
    }

    fn value(&mut self, path: String, v: &Spanned<DeValue<'_>>) {
        match v.get_ref() {
            DeValue::Table(t) => self.table(&path, t),
            DeValue::Array(a) => {
                for (i, item) in a.iter().enumerate() {
                    self.value(format!("{path}[{i}]"), item);
                }
            }
            _ => {}
        }
        self.spans.insert(path, v.span());
    }

    /// The span of `path`, or of its nearest ancestor present in the file.
    fn find(&self, path: &str) -> Range<usize> {
        let mut p = path;
        loop {
            if let Some(s) = self.spans.get(p) {
                return s.clone();
            }
            match p.rfind(['.', '[']) {
                Some(i) => p = &p[..i],
                None => return self.spans.get("").cloned().unwrap_or(0..0),
            }
        }
    }

    fn place(&self, p: Problem, text: &str, file: &str) -> Diagnostic {
        let span = p.span.clone().unwrap_or_else(|| self.find(&p.field));
        let (line, column) = line_column(text, span.start);
        Diagnostic {
            file: file.to_string(),
            line,
            column,
            field: p.field,
            kind: p.kind,
            expected: p.expected,
            found: p.found,
            suggestion: p.suggestion,
        }
    }
}

/// What a scene holds, in numbers (what `shoal check` prints).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Contents {
    /// Fishes in all populations.
    pub fishes: u64,
    /// Distinct species with at least one fish.
    pub species: usize,
    /// `[[rock]]` tables.
    pub rocks: usize,
    /// `[[plant]]` tables.
    pub plants: usize,
    /// Food particles alive at once (`food.count`).
    pub food: u64,
    /// Whether the scene has a fishing hook.
    pub hook: bool,
}

impl std::fmt::Display for Contents {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = |n: u64, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        write!(
            f,
            "{} of {}, {}, {}, {}",
            s(self.fishes, "fish", "fishes"),
            s(self.species as u64, "species", "species"),
            s(self.rocks as u64, "rock", "rocks"),
            s(self.plants as u64, "plant", "plants"),
            s(self.food, "food particle", "food particles"),
        )?;
        if self.hook {
            write!(f, ", a hook")?;
        }
        Ok(())
    }
}

impl Scene {
    /// Checks a scene built or changed in code against the same rules as a file. Its
    /// diagnostics have no line (0) and name the file `<scene>`.
    pub fn validate(&self) -> Result<(), SceneError> {
        let problems = validate::check(self, Default::default());
        if problems.is_empty() {
            return Ok(());
        }
        let index = SpanIndex::default();
        Err(SceneError::Invalid(
            problems
                .into_iter()
                .map(|p| {
                    let mut d = index.place(p, "", "<scene>");
                    (d.line, d.column) = (0, 0);
                    d
                })
                .collect(),
        ))
    }

    /// The species of a population: the scene's own species of that name, else the built-in.
    pub fn population_species(&self, p: &Population) -> Option<SpeciesDef> {
        self.species.iter().find(|s| s.name == p.species).cloned().or_else(|| builtin(&p.species))
    }

    /// Fishes in all populations.
    pub fn fish_count(&self) -> u64 {
        self.population.iter().fold(0u64, |n, p| n.saturating_add(p.count))
    }

    /// Counts of what the scene holds.
    pub fn contents(&self) -> Contents {
        let mut names: Vec<&str> =
            self.population.iter().filter(|p| p.count > 0).map(|p| p.species.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        Contents {
            fishes: self.fish_count(),
            species: names.len(),
            rocks: self.rock.len(),
            plants: self.plant.len(),
            food: self.food.count as u64,
            hook: self.hook.is_some(),
        }
    }

    /// The scene as a TOML scene file (every species fully spelled out), which [`parse`]
    /// reads back to an equal scene; recordings store it as their resolved scene.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(self)
    }
}

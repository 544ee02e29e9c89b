//! Scene errors: what went wrong, where (file, line, column) and in which field.
//!
//! Loading is the edge where bad input is caught (STYLE habit 7): every problem with a scene
//! file becomes a [`Diagnostic`] that names the file, the 1-based line and column, the field
//! as a dotted path (`species[1].body_length`), what was expected and what was found, and for
//! an unknown key or value the nearest known one.

use std::fmt;
use std::ops::Range;
use std::path::PathBuf;

/// The kind of a scene problem. The snake-case name ([`ErrorKind::as_str`]) is what
/// `shoal check` prints and what the bad-scene corpus asserts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The text is not valid TOML (unclosed bracket, bad escape, duplicate key, …).
    Syntax,
    /// A value of the wrong TOML type or shape (a string where a number belongs, an array
    /// of the wrong length, a float where an integer belongs).
    WrongType,
    /// A key the scene format does not know.
    UnknownKey,
    /// A required key is absent.
    MissingKey,
    /// A string that is not one of the allowed words (`kind = "shark"`).
    UnknownValue,
    /// A value of the right type that cannot be read (a malformed hex color, a zero axis).
    InvalidValue,
    /// NaN or an infinite number.
    NotFinite,
    /// A number outside its documented range.
    OutOfRange,
    /// Fields that contradict each other (f₀ ≥ f₁, min ≥ max, a field that does not apply
    /// to the rock's shape, a camera key earlier than the one before it).
    Inconsistent,
    /// A species name that is neither defined in the scene nor built in.
    UnknownSpecies,
    /// Two species with the same name.
    DuplicateName,
    /// A position or region outside the water volume.
    OutsideWorld,
    /// More of something than the simulation will allocate (fishes, plants, food, file
    /// size); raised before anything is allocated for it.
    ResourceLimit,
}

impl ErrorKind {
    /// Every kind, in declaration order.
    pub const ALL: [ErrorKind; 13] = [
        ErrorKind::Syntax,
        ErrorKind::WrongType,
        ErrorKind::UnknownKey,
        ErrorKind::MissingKey,
        ErrorKind::UnknownValue,
        ErrorKind::InvalidValue,
        ErrorKind::NotFinite,
        ErrorKind::OutOfRange,
        ErrorKind::Inconsistent,
        ErrorKind::UnknownSpecies,
        ErrorKind::DuplicateName,
        ErrorKind::OutsideWorld,
        ErrorKind::ResourceLimit,
    ];

    /// The snake-case name, e.g. `unknown_key`.
    pub fn as_str(self) -> &'static str {
        match self {
            ErrorKind::Syntax => "syntax",
            ErrorKind::WrongType => "wrong_type",
            ErrorKind::UnknownKey => "unknown_key",
            ErrorKind::MissingKey => "missing_key",
            ErrorKind::UnknownValue => "unknown_value",
            ErrorKind::InvalidValue => "invalid_value",
            ErrorKind::NotFinite => "not_finite",
            ErrorKind::OutOfRange => "out_of_range",
            ErrorKind::Inconsistent => "inconsistent",
            ErrorKind::UnknownSpecies => "unknown_species",
            ErrorKind::DuplicateName => "duplicate_name",
            ErrorKind::OutsideWorld => "outside_world",
            ErrorKind::ResourceLimit => "resource_limit",
        }
    }

    /// The kind named `s` (the inverse of [`ErrorKind::as_str`]).
    pub fn from_name(s: &str) -> Option<ErrorKind> {
        ErrorKind::ALL.into_iter().find(|k| k.as_str() == s)
    }
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One problem in a scene, located in its file.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// The file name as given to [`super::load`] or [`super::parse`].
    pub file: String,
    /// 1-based line of the offending key or value; 0 for a scene built in code.
    pub line: usize,
    /// 1-based column (in characters) on that line; 0 for a scene built in code.
    pub column: usize,
    /// Dotted path of the field, e.g. `species[1].body_length`; empty for syntax errors
    /// that belong to no field.
    pub field: String,
    /// What kind of problem it is.
    pub kind: ErrorKind,
    /// What the field should hold, e.g. "a number in 0.1..=0.5".
    pub expected: String,
    /// What it holds instead, when that helps.
    pub found: Option<String>,
    /// For an unknown key or value: the nearest known one.
    pub suggestion: Option<String>,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}: {}", self.file, self.line, self.column, self.kind)?;
        if !self.field.is_empty() {
            write!(f, " in `{}`", self.field)?;
        }
        write!(f, ": expected {}", self.expected)?;
        if let Some(found) = &self.found {
            write!(f, ", found {found}")?;
        }
        if let Some(s) = &self.suggestion {
            write!(f, " (did you mean `{s}`?)")?;
        }
        Ok(())
    }
}

/// Why a scene could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("cannot read scene file {}: {source}", path.display())]
    Io {
        /// The path given.
        path: PathBuf,
        /// The i/o error.
        source: std::io::Error,
    },
    /// The scene is invalid; at least one diagnostic, in file order.
    #[error("{}", DiagnosticList(.0))]
    Invalid(Vec<Diagnostic>),
}

impl SceneError {
    /// The diagnostics of an invalid scene (empty for an I/O error).
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            SceneError::Io { .. } => &[],
            SceneError::Invalid(d) => d,
        }
    }
}

struct DiagnosticList<'a>(&'a [Diagnostic]);

impl fmt::Display for DiagnosticList<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

/// A problem before it is placed in the file: a field path and, where the reader knows it,
/// the byte span of the offending text.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Problem {
    pub kind: ErrorKind,
    pub field: String,
    pub span: Option<Range<usize>>,
    pub expected: String,
    pub found: Option<String>,
    pub suggestion: Option<String>,
}

impl Problem {
    pub fn new(kind: ErrorKind, field: impl Into<String>, expected: impl Into<String>) -> Self {
        Problem {
            kind,
            field: field.into(),
            span: None,
            expected: expected.into(),
            found: None,
            suggestion: None,
        }
    }

    pub fn found(mut self, found: impl Into<String>) -> Self {
        self.found = Some(found.into());
        self
    }

    pub fn suggest(mut self, s: Option<String>) -> Self {
        self.suggestion = s;
        self
    }

    pub fn span(mut self, span: Range<usize>) -> Self {
        self.span = Some(span);
        self
    }
}

/// 1-based line and column (in characters) of byte `offset` in `text`; never panics, even
/// for an offset past the end or inside a multi-byte character.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut o = offset.min(text.len());
    while !text.is_char_boundary(o) {
        o -= 1;
    }
    let before = &text[..o];
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// The known name nearest to `word`, if one is near enough to be a plausible typo.
pub(crate) fn nearest<'a>(word: &str, known: impl IntoIterator<Item = &'a str>) -> Option<String> {
    let mut best: Option<(f64, &str)> = None;
    for k in known {
        let score = strsim::jaro_winkler(word, k);
        if best.is_none_or(|(s, _)| score > s) {
            best = Some((score, k));
        }
    }
    // Jaro-Winkler ≥ 0.8 accepts transpositions and one or two wrong letters in a word of
    // field-name length, and rejects unrelated words.
    best.filter(|(s, _)| *s >= 0.8).map(|(_, k)| k.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one_and_in_characters() {
        let t = "a = 1\nbé = 2\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 6), (2, 1));
        // 'é' is two bytes: the '=' after "bé " is the 4th character.
        assert_eq!(line_column(t, 10), (2, 4));
        // Inside a multi-byte character and past the end: no panic.
        assert_eq!(line_column(t, 8), (2, 2));
        assert_eq!(line_column(t, 999), (3, 1));
    }

    #[test]
    fn nearest_finds_typos_and_rejects_strangers() {
        let known = ["body_length", "colors", "habits"];
        assert_eq!(nearest("body_lenght", known).as_deref(), Some("body_length"));
        assert_eq!(nearest("colours", known).as_deref(), Some("colors"));
        assert_eq!(nearest("zzz", known), None);
    }

    #[test]
    fn kinds_round_trip_through_their_names() {
        for k in ErrorKind::ALL {
            assert_eq!(ErrorKind::from_name(k.as_str()), Some(k));
        }
    }
}

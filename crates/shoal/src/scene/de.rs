//! A serde deserializer over toml's spanned document tree that knows where it is.
//!
//! `toml::from_str` reports a span but not which field it belongs to, and its messages name
//! Rust types ("u64", "struct Rock"). Walking `toml::de::DeValue` ourselves lets every error
//! carry the dotted path of the field (`population[2].region.min[1]`) and the byte span of
//! the offending key or value, and lets us word expectations in TOML's terms.

use std::fmt;
use std::ops::Range;

use serde::de::{self, DeserializeSeed, Expected, IntoDeserializer, Unexpected, Visitor};
use serde_spanned::Spanned;
use toml::de::{DeFloat, DeInteger, DeTable, DeValue};

use super::error::{nearest, ErrorKind, Problem};

/// A deserialization error: a [`Problem`] that is placed (given a path and span) by the
/// innermost value it passes through.
#[derive(Debug)]
pub(crate) struct DeError {
    // Boxed: errors are rare and travel through every level of a deep `Result` chain.
    pub problem: Box<Problem>,
    located: bool,
}

impl DeError {
    fn new(problem: Problem) -> Self {
        DeError { problem: Box::new(problem), located: false }
    }

    /// Places the error at `path` / `span` unless a deeper value already placed it.
    fn at(mut self, path: &str, span: Range<usize>) -> Self {
        if !self.located {
            self.located = true;
            // A missing key is reported at the table that lacks it, but named by its own path.
            self.problem.field = if self.problem.kind == ErrorKind::MissingKey {
                join(path, &self.problem.field)
            } else {
                path.to_string()
            };
            self.problem.span = Some(span);
        }
        self
    }
}

impl fmt::Display for DeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: expected {}", self.problem.kind, self.problem.expected)
    }
}

impl std::error::Error for DeError {}

impl de::Error for DeError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        DeError::new(Problem::new(ErrorKind::InvalidValue, "", msg.to_string()))
    }

    fn invalid_type(unexp: Unexpected<'_>, exp: &dyn Expected) -> Self {
        DeError::new(
            Problem::new(ErrorKind::WrongType, "", expected_words(exp)).found(unexpected_words(&unexp)),
        )
    }

    fn invalid_value(unexp: Unexpected<'_>, exp: &dyn Expected) -> Self {
        let words = expected_words(exp);
        let kind = match unexp {
            // Integers that do not fit the field's integer type (negative counts, counts past
            // u32) are range errors; anything else is a value that cannot be read.
            Unexpected::Signed(_) | Unexpected::Unsigned(_) => ErrorKind::OutOfRange,
            _ => ErrorKind::InvalidValue,
        };
        DeError::new(Problem::new(kind, "", words).found(unexpected_words(&unexp)))
    }

    fn invalid_length(len: usize, exp: &dyn Expected) -> Self {
        let found = if len == 1 {
            "an array of 1 element".to_string()
        } else {
            format!("an array of {len} elements")
        };
        DeError::new(Problem::new(ErrorKind::WrongType, "", expected_words(exp)).found(found))
    }

    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> Self {
        DeError::new(
            Problem::new(ErrorKind::UnknownValue, "", one_of(expected, '"'))
                .found(format!("\"{variant}\""))
                .suggest(nearest(variant, expected.iter().copied())),
        )
    }

    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        DeError::new(
            Problem::new(ErrorKind::UnknownKey, "", format!("a known key ({})", one_of(expected, '`')))
                .found(format!("`{field}`"))
                .suggest(nearest(field, expected.iter().copied())),
        )
    }

    fn missing_field(field: &'static str) -> Self {
        DeError::new(Problem::new(
            ErrorKind::MissingKey,
            field,
            format!("a value for the required key `{field}`"),
        ))
    }
}

fn one_of(words: &[&str], quote: char) -> String {
    match words {
        [] => "nothing".to_string(),
        [w] => format!("{quote}{w}{quote}"),
        _ => {
            let list: Vec<String> = words.iter().map(|w| format!("{quote}{w}{quote}")).collect();
            format!("one of {}", list.join(", "))
        }
    }
}

/// Serde's expectation ("u64", "struct Rock", "a sequence") in TOML words.
fn expected_words(exp: &dyn Expected) -> String {
    let s = exp.to_string();
    match s.as_str() {
        "u8" | "u16" | "u32" | "u64" | "usize" => "a non-negative integer".to_string(),
        "i8" | "i16" | "i32" | "i64" | "isize" => "an integer".to_string(),
        "f32" | "f64" => "a number".to_string(),
        "a sequence" => "an array".to_string(),
        "a boolean" | "a string" => s,
        _ if s.starts_with("struct ") || s == "a map" || s.starts_with("map") => "a table".to_string(),
        _ if s.starts_with("an array of length ") => format!("an array of {} values", &s[19..]),
        _ => s,
    }
}

fn unexpected_words(u: &Unexpected<'_>) -> String {
    match u {
        Unexpected::Bool(b) => format!("the boolean {b}"),
        Unexpected::Unsigned(n) => format!("the integer {n}"),
        Unexpected::Signed(n) => format!("the integer {n}"),
        Unexpected::Float(x) => format!("the float {x}"),
        Unexpected::Char(c) => format!("the character {c:?}"),
        Unexpected::Str(s) => format!("the string {s:?}"),
        Unexpected::Seq => "an array".to_string(),
        Unexpected::Map => "a table".to_string(),
        Unexpected::Other(o) => o.to_string(),
        other => other.to_string(),
    }
}

/// A short description of a TOML value, for "found …".
pub(crate) fn describe(v: &DeValue<'_>) -> String {
    match v {
        DeValue::String(s) => format!("the string {:?}", s.as_ref()),
        DeValue::Integer(i) => format!("the integer {i}"),
        DeValue::Float(x) => format!("the float {x}"),
        DeValue::Boolean(b) => format!("the boolean {b}"),
        DeValue::Datetime(d) => format!("the datetime {d}"),
        DeValue::Array(_) => "an array".to_string(),
        DeValue::Table(_) => "a table".to_string(),
    }
}

pub(crate) fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The integer's value, or `None` if it does not fit in an i64.
pub(crate) fn int_value(i: &DeInteger<'_>) -> Option<i64> {
    i64::from_str_radix(i.as_str(), i.radix()).ok()
}

/// The float's value; NaN for any spelling of nan and ±∞ for overflow or inf.
pub(crate) fn float_value(x: &DeFloat<'_>) -> f64 {
    let s = x.as_str();
    match s.parse::<f64>() {
        Ok(v) => v,
        Err(_) if s.contains("nan") => f64::NAN,
        Err(_) if s.starts_with('-') => f64::NEG_INFINITY,
        Err(_) => f64::INFINITY,
    }
}

/// Deserializes `T` from a spanned document tree.
pub(crate) fn from_tree<'de, T: de::Deserialize<'de>>(root: &Spanned<DeValue<'_>>) -> Result<T, DeError> {
    T::deserialize(ValueDe { v: root, path: String::new() })
}

struct ValueDe<'a, 'i> {
    v: &'a Spanned<DeValue<'i>>,
    path: String,
}

impl ValueDe<'_, '_> {
    fn wrong_type(&self, exp: &dyn Expected) -> DeError {
        DeError::new(
            Problem::new(ErrorKind::WrongType, "", expected_words(exp)).found(describe(self.v.get_ref())),
        )
        .at(&self.path, self.v.span())
    }
}

impl<'de> de::Deserializer<'de> for ValueDe<'_, '_> {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let span = self.v.span();
        let r = match self.v.get_ref() {
            DeValue::String(s) => visitor.visit_str(s),
            DeValue::Boolean(b) => visitor.visit_bool(*b),
            DeValue::Integer(i) => match int_value(i) {
                Some(n) => visitor.visit_i64(n),
                None => Err(DeError::new(
                    Problem::new(ErrorKind::OutOfRange, "", "an integer in the 64-bit range")
                        .found(i.to_string()),
                )),
            },
            DeValue::Float(x) => {
                let v = float_value(x);
                if v.is_finite() {
                    visitor.visit_f64(v)
                } else {
                    // No scene field has a use for NaN or ∞, so they are refused here, once,
                    // rather than in every range check.
                    Err(DeError::new(
                        Problem::new(ErrorKind::NotFinite, "", "a finite number").found(x.to_string()),
                    ))
                }
            }
            DeValue::Datetime(_) => Err(self.wrong_type(&visitor)),
            DeValue::Array(a) => {
                let expected = (&visitor as &dyn Expected).to_string();
                let mut seq = SeqDe { items: a.iter(), index: 0, len: a.len(), path: &self.path };
                match visitor.visit_seq(&mut seq) {
                    // Serde's fixed-size array visitors stop after N items; more is an error.
                    Ok(_) if seq.index < seq.len => Err(DeError::new(
                        Problem::new(ErrorKind::WrongType, "", expected_words(&expected.as_str()))
                            .found(format!("an array of {} elements", seq.len)),
                    )),
                    r => r,
                }
            }
            DeValue::Table(t) => visitor.visit_map(MapDe { iter: t.iter(), pending: None, path: &self.path }),
        };
        r.map_err(|e| e.at(&self.path, span))
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        // A key that is present is `Some`; absent keys never reach the deserializer.
        visitor.visit_some(self)
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        match self.v.get_ref() {
            DeValue::Table(_) => self.deserialize_any(visitor),
            _ => Err(self.wrong_type(&visitor)),
        }
    }

    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        match self.v.get_ref() {
            DeValue::Table(_) => self.deserialize_any(visitor),
            _ => Err(self.wrong_type(&visitor)),
        }
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        match self.v.get_ref() {
            DeValue::Array(_) => self.deserialize_any(visitor),
            _ => Err(self.wrong_type(&visitor)),
        }
    }

    fn deserialize_tuple<V: Visitor<'de>>(self, _len: usize, visitor: V) -> Result<V::Value, DeError> {
        self.deserialize_seq(visitor)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        let span = self.v.span();
        match self.v.get_ref() {
            DeValue::String(s) => {
                visitor.visit_enum(UnitEnum { word: s }).map_err(|e| e.at(&self.path, span))
            }
            other => Err(DeError::new(
                Problem::new(ErrorKind::WrongType, "", one_of(variants, '"')).found(describe(other)),
            )
            .at(&self.path, span)),
        }
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_unit()
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf unit unit_struct tuple_struct identifier
    }
}

struct SeqDe<'a, 'i> {
    items: std::slice::Iter<'a, Spanned<DeValue<'i>>>,
    index: usize,
    len: usize,
    path: &'a str,
}

impl<'de> de::SeqAccess<'de> for &mut SeqDe<'_, '_> {
    type Error = DeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<Option<T::Value>, DeError> {
        match self.items.next() {
            None => Ok(None),
            Some(item) => {
                let path = format!("{}[{}]", self.path, self.index);
                self.index += 1;
                let span = item.span();
                seed.deserialize(ValueDe { v: item, path: path.clone() })
                    .map(Some)
                    .map_err(|e| e.at(&path, span))
            }
        }
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.len - self.index)
    }
}

type TableIter<'a, 'i> = toml::map::Iter<'a, Spanned<std::borrow::Cow<'i, str>>, Spanned<DeValue<'i>>>;

struct MapDe<'a, 'i> {
    iter: TableIter<'a, 'i>,
    pending: Option<(&'a Spanned<DeValue<'i>>, String)>,
    path: &'a str,
}

impl<'de> de::MapAccess<'de> for MapDe<'_, '_> {
    type Error = DeError;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, DeError> {
        match self.iter.next() {
            None => Ok(None),
            Some((k, v)) => {
                let path = join(self.path, k.get_ref());
                let key = seed
                    .deserialize(k.get_ref().as_ref().into_deserializer())
                    .map_err(|e: DeError| e.at(&path, k.span()))?;
                self.pending = Some((v, path));
                Ok(Some(key))
            }
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, DeError> {
        match self.pending.take() {
            // A type that checks the value after reading it (a hex color) fails here, so the
            // error is placed at this value, not at the table around it.
            Some((v, path)) => {
                let span = v.span();
                seed.deserialize(ValueDe { v, path: path.clone() }).map_err(|e| e.at(&path, span))
            }
            None => Err(de::Error::custom("a value after its key")),
        }
    }
}

struct UnitEnum<'a> {
    word: &'a str,
}

impl<'de> de::EnumAccess<'de> for UnitEnum<'_> {
    type Error = DeError;
    type Variant = UnitOnly;

    fn variant_seed<V: DeserializeSeed<'de>>(self, seed: V) -> Result<(V::Value, UnitOnly), DeError> {
        let d: de::value::StrDeserializer<'_, DeError> = self.word.into_deserializer();
        Ok((seed.deserialize(d)?, UnitOnly))
    }
}

/// Scene enums are plain words; a variant with data would need a table, which TOML strings
/// cannot give.
struct UnitOnly;

impl<'de> de::VariantAccess<'de> for UnitOnly {
    type Error = DeError;

    fn unit_variant(self) -> Result<(), DeError> {
        Ok(())
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, _seed: T) -> Result<T::Value, DeError> {
        Err(de::Error::invalid_type(Unexpected::UnitVariant, &"a variant with a value"))
    }

    fn tuple_variant<V: Visitor<'de>>(self, _len: usize, _visitor: V) -> Result<V::Value, DeError> {
        Err(de::Error::invalid_type(Unexpected::UnitVariant, &"a tuple variant"))
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        _fields: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, DeError> {
        Err(de::Error::invalid_type(Unexpected::UnitVariant, &"a struct variant"))
    }
}

/// Wraps a document table as a value so that the root goes through the same code as any
/// nested table.
pub(crate) fn root_value<'i>(doc: Spanned<DeTable<'i>>) -> Spanned<DeValue<'i>> {
    let span = doc.span();
    Spanned::new(span, DeValue::Table(doc.into_inner()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(text: &str) -> Spanned<DeValue<'_>> {
        let doc = DeTable::parse(text).unwrap();
        doc.into_inner().into_iter().next().unwrap().1
    }

    #[test]
    fn numbers_read_in_every_toml_spelling() {
        let f = |t: &str| match value(t).into_inner() {
            DeValue::Float(x) => float_value(&x),
            other => panic!("{other:?}"),
        };
        assert_eq!(f("x = 1_000.5"), 1000.5);
        assert_eq!(f("x = -2e-3"), -0.002);
        assert!(f("x = nan").is_nan() && f("x = -nan").is_nan() && f("x = +nan").is_nan());
        assert_eq!(f("x = +inf"), f64::INFINITY);
        assert_eq!(f("x = -inf"), f64::NEG_INFINITY);
        assert_eq!(f("x = 1e999"), f64::INFINITY);
        let i = |t: &str| match value(t).into_inner() {
            DeValue::Integer(i) => int_value(&i),
            other => panic!("{other:?}"),
        };
        assert_eq!(i("x = 0x1F"), Some(31));
        assert_eq!(i("x = 0o17"), Some(15));
        assert_eq!(i("x = 0b101"), Some(5));
        assert_eq!(i("x = -1_000"), Some(-1000));
        assert_eq!(i("x = 99999999999999999999"), None);
    }

    #[test]
    fn errors_carry_the_innermost_path() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Inner {
            v: [f64; 2],
        }
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Outer {
            list: Vec<Inner>,
        }
        let text = "[[list]]\nv = [1, 2]\n[[list]]\nv = [1, \"two\"]\n";
        let doc = DeTable::parse(text).unwrap();
        let e = from_tree::<Outer>(&root_value(doc)).unwrap_err();
        assert_eq!(e.problem.field, "list[1].v[1]");
        assert_eq!(e.problem.kind, ErrorKind::WrongType);
        assert_eq!(&text[e.problem.span.clone().unwrap()], "\"two\"");
    }
}

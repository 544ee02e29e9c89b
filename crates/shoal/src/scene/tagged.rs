//! Tables whose keys depend on a tag: a `[[rock]]`'s keys on its `shape`, a hook script
//! step's on its `action`. The world's [`Rock`] and [`HookAction`] have exactly the fields of
//! their shape or action, so a key of another shape, or a key the shape needs and lacks,
//! cannot survive reading them. These rules are therefore checked here, on the document tree
//! before it is read, and each table at fault is patched (the foreign key taken out, the
//! missing one given a stand-in value) so that the rest of the scene is still read and
//! checked. Validation then reports these problems in their place among its own, and
//! nothing about a stand-in: the diagnostics are those the rules gave when they were part of
//! validation.
//!
//! A table whose tag is missing, not a string or not a known name is left alone: reading it
//! reports that, at the tag.

use std::borrow::Cow;
use std::collections::BTreeMap;

use serde_spanned::Spanned;
use toml::de::{DeArray, DeFloat, DeTable, DeValue};

use super::error::{ErrorKind, Problem};
use crate::world::hook::HookAction;
use crate::world::obstacles::Rock;

/// What [`check`] found: the problems of each rock and hook step, and the keys it patched.
#[derive(Debug, Default)]
pub(crate) struct Tagged {
    /// Problems of `rock[i]`, by i, in the order of its keys.
    rocks: BTreeMap<usize, Vec<Problem>>,
    /// Problems of `hook.script[i]`, by i, in the order of its keys.
    steps: BTreeMap<usize, Vec<Problem>>,
    /// Dotted paths of the keys taken out or filled in.
    patched: Vec<String>,
}

impl Tagged {
    /// Takes the problems of `rock[i]`.
    pub(crate) fn rock(&mut self, i: usize) -> Vec<Problem> {
        self.rocks.remove(&i).unwrap_or_default()
    }

    /// Takes the problems of `hook.script[i]`.
    pub(crate) fn step(&mut self, i: usize) -> Vec<Problem> {
        self.steps.remove(&i).unwrap_or_default()
    }

    /// Whether `field` (a dotted path) is, or lies in, a key that was patched: what the scene
    /// holds there is a stand-in, not the file's.
    pub(crate) fn is_patched(&self, field: &str) -> bool {
        self.patched.iter().any(|k| {
            field.strip_prefix(k.as_str()).is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
        })
    }
}

/// The keys of a rock besides `shape`, in the order they are checked.
const ROCK_KEYS: [&str; 6] = ["center", "radius", "a", "b", "half_extents", "yaw_deg"];

/// The keys of a hook step besides `action`, in the order they are checked.
const STEP_KEYS: [&str; 3] = ["depth", "speed", "seconds"];

/// Keys whose value is an `[x, y, z]` array (the others are numbers).
const VECTOR_KEYS: [&str; 4] = ["center", "a", "b", "half_extents"];

/// For a tag's value, the keys its table needs and the keys it may have; `None` for an
/// unknown value ([`Rock::keys_of_shape`], [`HookAction::keys_of_action`]).
type Rules = fn(&str) -> Option<(&'static [&'static str], &'static [&'static str])>;

/// Checks, and patches, the rock and hook step tables of `doc`.
pub(crate) fn check(doc: &mut DeTable<'_>) -> Tagged {
    let mut out = Tagged::default();
    if let Some(DeValue::Array(rocks)) = doc.get_mut("rock").map(|v| v.get_mut()) {
        for (i, item) in rocks.iter_mut().enumerate() {
            let span = item.span();
            if let DeValue::Table(t) = item.get_mut() {
                let path = format!("rock[{i}]");
                let p = keys(t, span, &path, "shape", &ROCK_KEYS, Rock::keys_of_shape, &mut out.patched);
                if !p.is_empty() {
                    out.rocks.insert(i, p);
                }
            }
        }
    }
    let script = match doc.get_mut("hook").map(|v| v.get_mut()) {
        Some(DeValue::Table(h)) => h.get_mut("script").map(|v| v.get_mut()),
        _ => None,
    };
    if let Some(DeValue::Array(steps)) = script {
        for (i, item) in steps.iter_mut().enumerate() {
            let span = item.span();
            if let DeValue::Table(t) = item.get_mut() {
                let path = format!("hook.script[{i}]");
                let p =
                    keys(t, span, &path, "action", &STEP_KEYS, HookAction::keys_of_action, &mut out.patched);
                if !p.is_empty() {
                    out.steps.insert(i, p);
                }
            }
        }
    }
    out
}

/// Checks table `t` at `path` (spanning `span` of the file) against the keys its `tag`
/// allows and needs, and patches it to fit; returns its problems.
fn keys(
    t: &mut DeTable<'_>,
    span: std::ops::Range<usize>,
    path: &str,
    tag: &str,
    candidates: &[&'static str],
    rules: Rules,
    patched: &mut Vec<String>,
) -> Vec<Problem> {
    let mut out = Vec::new();
    let Some(DeValue::String(name)) = t.get(tag).map(|v| v.get_ref()) else { return out };
    let Some((needs, allowed)) = rules(name) else { return out };
    let name = name.to_string();
    for &k in candidates {
        let field = format!("{path}.{k}");
        let present = t.contains_key(k);
        if present && !allowed.contains(&k) {
            let only = if allowed.is_empty() { "no other keys".to_string() } else { allowed.join(", ") };
            out.push(
                Problem::new(
                    ErrorKind::Inconsistent,
                    field.clone(),
                    format!("only {only} for {tag} = \"{name}\""),
                )
                .found(format!("`{k}`")),
            );
            t.remove(k);
            patched.push(field);
        } else if !present && needs.contains(&k) {
            out.push(Problem::new(
                ErrorKind::MissingKey,
                field.clone(),
                format!("a value for `{k}`, which {tag} = \"{name}\" requires"),
            ));
            t.insert(Spanned::new(span.clone(), Cow::Borrowed(k)), stand_in(k, &span));
            patched.push(field);
        }
    }
    out
}

/// A value of the right type for key `k` (never looked at: its key is patched).
fn stand_in<'i>(k: &str, span: &std::ops::Range<usize>) -> Spanned<DeValue<'i>> {
    let zero = || Spanned::new(span.clone(), DeValue::Float(DeFloat::default()));
    if VECTOR_KEYS.contains(&k) {
        let mut a = DeArray::new();
        (0..3).for_each(|_| a.push(zero()));
        Spanned::new(span.clone(), DeValue::Array(a))
    } else {
        zero()
    }
}

//! The hook and line of "Go Fish!" (paper §1, Plate 1): a line from the surface with a
//! baited hook, moved by a script (descend, wait, rise). A fish that sucks in the bait is
//! hooked: a stiff spring ties its mouth node to the hook, and when the line rises it drags
//! the fish, struggling with its own muscles, to the surface.
//!
//! [`Hook`] (where the line hangs, its script, the tie) is part of the world's model, and what a
//! scene file's `[hook]` table reads into (`docs/scenes.md`): its serde form is the file's.
//! [`HookState`] (how far the script has run, where the hook is, what is on it) is part of the
//! world's state, and what a snapshot stores.

use std::fmt;

use glam::DVec3;
use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeStruct;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Default line speed of a descend or rise step, m/s.
pub const DEFAULT_HOOK_SPEED: f64 = 0.25;

/// One step of the hook's script; in a scene file `{ action = "descend", depth = 2.5,
/// speed = 0.3 }`, `{ action = "wait", seconds = 20 }` or `{ action = "rise", speed = 0.5 }`
/// (`speed` defaults to [`DEFAULT_HOOK_SPEED`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HookAction {
    /// Lower the hook to `depth` metres below the surface at `speed` m/s.
    Descend {
        /// Depth of the hook below the surface at the end of the step, metres.
        depth: f64,
        /// Line speed, m/s.
        speed: f64,
    },
    /// Hold still for `seconds`.
    Wait {
        /// How long, seconds.
        seconds: f64,
    },
    /// Raise the hook to the surface at `speed` m/s.
    Rise {
        /// Line speed, m/s.
        speed: f64,
    },
}

impl HookAction {
    /// Every key of a script step, in the order a scene is written.
    pub const FILE_KEYS: &'static [&'static str] = &["action", "depth", "speed", "seconds"];

    /// For an `action` name, the keys a script step of that action must have and the keys
    /// it may have (besides `action`); `None` for an unknown action. The scene reader checks
    /// these on the file's tables, where it can point at the offending key.
    pub fn keys_of_action(action: &str) -> Option<(&'static [&'static str], &'static [&'static str])> {
        match action {
            "descend" => Some((&["depth"], &["depth", "speed"])),
            "wait" => Some((&["seconds"], &["seconds"])),
            "rise" => Some((&[], &["speed"])),
            _ => None,
        }
    }
}

impl Serialize for HookAction {
    /// A script step of a scene file: `action`, then its keys in the order of
    /// [`HookAction::FILE_KEYS`]; a `speed` equal to [`DEFAULT_HOOK_SPEED`] is left out.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let custom = |speed: f64| speed.to_bits() != DEFAULT_HOOK_SPEED.to_bits();
        match *self {
            HookAction::Descend { depth, speed } => {
                let mut t = s.serialize_struct("HookAction", 2 + usize::from(custom(speed)))?;
                t.serialize_field("action", "descend")?;
                t.serialize_field("depth", &depth)?;
                if custom(speed) {
                    t.serialize_field("speed", &speed)?;
                } else {
                    t.skip_field("speed")?;
                }
                t.end()
            }
            HookAction::Wait { seconds } => {
                let mut t = s.serialize_struct("HookAction", 2)?;
                t.serialize_field("action", "wait")?;
                t.serialize_field("seconds", &seconds)?;
                t.end()
            }
            HookAction::Rise { speed } => {
                let mut t = s.serialize_struct("HookAction", 1 + usize::from(custom(speed)))?;
                t.serialize_field("action", "rise")?;
                if custom(speed) {
                    t.serialize_field("speed", &speed)?;
                } else {
                    t.skip_field("speed")?;
                }
                t.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for HookAction {
    /// Reads a script step (see [`HookAction::keys_of_action`]): `depth` metres, `speed`
    /// m/s, `seconds` seconds. A key of another action, or one the action needs and lacks,
    /// is an error.
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_struct("HookStep", HookAction::FILE_KEYS, StepVisitor)
    }
}

/// The value of a script step's `action` key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Action {
    Descend,
    Wait,
    Rise,
}

/// A key of a script step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum StepKey {
    Action,
    Depth,
    Speed,
    Seconds,
}

impl<'de> Deserialize<'de> for StepKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct KeyVisitor;
        impl Visitor<'_> for KeyVisitor {
            type Value = StepKey;

            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a hook step key")
            }

            fn visit_str<E: de::Error>(self, v: &str) -> Result<StepKey, E> {
                Ok(match v {
                    "action" => StepKey::Action,
                    "depth" => StepKey::Depth,
                    "speed" => StepKey::Speed,
                    "seconds" => StepKey::Seconds,
                    _ => return Err(E::unknown_field(v, HookAction::FILE_KEYS)),
                })
            }
        }
        d.deserialize_identifier(KeyVisitor)
    }
}

struct StepVisitor;

impl<'de> Visitor<'de> for StepVisitor {
    type Value = HookAction;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // The scene reader words "struct …" as "a table".
        f.write_str("struct HookStep")
    }

    fn visit_map<M: MapAccess<'de>>(self, mut map: M) -> Result<HookAction, M::Error> {
        // Each value is read as soon as its key is, so an error names the key it is under.
        let (mut action, mut depth, mut speed, mut seconds) = (None, None, None, None);
        fn once<T, E: de::Error>(slot: &mut Option<T>, key: &'static str, value: T) -> Result<(), E> {
            if slot.is_some() {
                return Err(E::duplicate_field(key));
            }
            *slot = Some(value);
            Ok(())
        }
        while let Some(key) = map.next_key::<StepKey>()? {
            match key {
                StepKey::Action => once(&mut action, "action", map.next_value::<Action>()?)?,
                StepKey::Depth => once(&mut depth, "depth", map.next_value::<f64>()?)?,
                StepKey::Speed => once(&mut speed, "speed", map.next_value::<f64>()?)?,
                StepKey::Seconds => once(&mut seconds, "seconds", map.next_value::<f64>()?)?,
            }
        }
        let action = action.ok_or_else(|| de::Error::missing_field("action"))?;
        let name = match action {
            Action::Descend => "descend",
            Action::Wait => "wait",
            Action::Rise => "rise",
        };
        // The scene reader reports these on the file's table before it gets here; other
        // readers (a snapshot) get them from here.
        let (_, allowed) = HookAction::keys_of_action(name).unwrap_or((&[], &[]));
        let present =
            [("depth", depth.is_some()), ("speed", speed.is_some()), ("seconds", seconds.is_some())];
        if let Some((k, _)) = present.iter().find(|(k, p)| *p && !allowed.contains(k)) {
            return Err(de::Error::unknown_field(k, allowed));
        }
        let speed = speed.unwrap_or(DEFAULT_HOOK_SPEED);
        Ok(match action {
            Action::Descend => {
                HookAction::Descend { depth: depth.ok_or_else(|| de::Error::missing_field("depth"))?, speed }
            }
            Action::Wait => {
                HookAction::Wait { seconds: seconds.ok_or_else(|| de::Error::missing_field("seconds"))? }
            }
            Action::Rise => HookAction::Rise { speed },
        })
    }
}

/// The hook, its line and its script: what does not change while the world runs. In a scene
/// file, the `[hook]` table gives `x`, `y`, `bait` and `script`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hook {
    /// Where the line enters the water along x, metres; the line hangs from the surface there.
    pub x: f64,
    /// Where the line enters the water along y, metres.
    pub y: f64,
    /// Whether the hook carries bait, sensed like food (the file's `bait`, default true):
    /// [`super::World::set_hook`] baits it.
    #[serde(rename = "bait", default = "yes")]
    pub baited: bool,
    /// Steps run in order from t = 0.
    #[serde(default)]
    pub script: Vec<HookAction>,
    /// Stiffness of the tie to a hooked fish's mouth per unit body mass, 1/s² (not a file key).
    #[serde(skip, default = "default_tie_stiffness")]
    pub tie_stiffness: f64,
    /// Damping of the tie per unit body mass, 1/s (not a file key).
    #[serde(skip, default = "default_tie_damping")]
    pub tie_damping: f64,
}

fn yes() -> bool {
    true
}

fn default_tie_stiffness() -> f64 {
    40.0
}

fn default_tie_damping() -> f64 {
    4.0
}

impl Hook {
    /// A baited hook on a line at (x, y), metres, with `script`.
    pub fn new(x: f64, y: f64, script: Vec<HookAction>) -> Self {
        Self {
            x,
            y,
            baited: true,
            script,
            tie_stiffness: default_tie_stiffness(),
            tie_damping: default_tie_damping(),
        }
    }

    /// Where the line leaves the surface of water `depth` metres deep.
    pub fn line_top(&self, depth: f64) -> DVec3 {
        DVec3::new(self.x, self.y, depth)
    }
}

/// How far a hook's script has run, where the hook is and what is on it: what changes while
/// the world runs (written by the environment stage, and by the resolve stage when a fish
/// takes the bait).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HookState {
    /// Index of the script step in progress.
    pub stage: usize,
    /// Seconds spent in the step in progress.
    pub stage_time: f64,
    /// Current hook position, metres.
    pub pos: DVec3,
    /// Current hook velocity, m/s.
    pub vel: DVec3,
    /// The bait, a food particle (handle index), while not yet taken.
    pub bait: Option<super::food::FoodId>,
    /// The hooked fish, if any.
    pub hooked: Option<crate::fish::FishId>,
}

impl HookState {
    /// `hook` hung at the surface of water `depth` metres deep, at rest, at the start of its
    /// script, with nothing on it.
    pub fn hung(hook: &Hook, depth: f64) -> Self {
        HookState {
            stage: 0,
            stage_time: 0.0,
            pos: hook.line_top(depth),
            vel: DVec3::ZERO,
            bait: None,
            hooked: None,
        }
    }

    /// Advances `hook`'s script by `dt` seconds in water `depth` metres deep.
    pub fn advance(&mut self, hook: &Hook, dt: f64, depth: f64) {
        let before = self.pos;
        let mut remaining = dt;
        while remaining > 0.0 && self.stage < hook.script.len() {
            match hook.script[self.stage] {
                HookAction::Descend { depth: d, speed } => {
                    let target = (depth - d).max(0.0);
                    let step = speed.max(0.0) * remaining;
                    if self.pos.z - step <= target {
                        remaining -= (self.pos.z - target) / speed.max(1e-9);
                        self.pos.z = target;
                        self.next();
                    } else {
                        self.pos.z -= step;
                        remaining = 0.0;
                    }
                }
                HookAction::Wait { seconds } => {
                    let left = seconds - self.stage_time;
                    if left <= remaining {
                        remaining -= left.max(0.0);
                        self.next();
                    } else {
                        self.stage_time += remaining;
                        remaining = 0.0;
                    }
                }
                HookAction::Rise { speed } => {
                    let step = speed.max(0.0) * remaining;
                    if self.pos.z + step >= depth {
                        remaining -= (depth - self.pos.z) / speed.max(1e-9);
                        self.pos.z = depth;
                        self.next();
                    } else {
                        self.pos.z += step;
                        remaining = 0.0;
                    }
                }
            }
        }
        self.vel = (self.pos - before) / dt.max(1e-12);
    }

    fn next(&mut self) {
        self.stage += 1;
        self.stage_time = 0.0;
    }

    /// True once `hook`'s script has run to its end.
    pub fn finished(&self, hook: &Hook) -> bool {
        self.stage >= hook.script.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_hook_has_its_file_keys_and_no_progress() {
        let text = "x = 4.0\ny = 3.0\nscript = [{ action = \"descend\", depth = 2.5 }, { action = \"wait\", \
                    seconds = 9.0 }, { action = \"rise\", speed = 0.4 }]\n";
        let h: Hook = toml::from_str(text).unwrap();
        assert!(h.baited);
        assert_eq!(
            h.script,
            [
                HookAction::Descend { depth: 2.5, speed: DEFAULT_HOOK_SPEED },
                HookAction::Wait { seconds: 9.0 },
                HookAction::Rise { speed: 0.4 }
            ]
        );
        assert_eq!(h, Hook::new(4.0, 3.0, h.script.clone()));
        // The file form: the default speed left out; the progress is not the hook's.
        let mut st = HookState::hung(&h, 6.0);
        st.advance(&h, 1.0, 6.0);
        assert!(st.pos.z < 6.0 && st.stage_time == 0.0);
        let file = toml::to_string(&h).unwrap();
        assert!(file.starts_with("x = 4.0\ny = 3.0\nbait = true\n"), "{file}");
        assert!(!file.contains("tie") && !file.contains("0.25"), "{file}");
        assert!(file.contains("speed = 0.4"), "{file}");
        // Keys of another action and progress keys are not a scene's.
        for bad in [
            "x = 1\ny = 1\nstage = 2\n",
            "x = 1\ny = 1\nscript = [{ action = \"rise\", depth = 1 }]\n",
            "x = 1\ny = 1\nscript = [{ action = \"wait\" }]\n",
        ] {
            assert!(toml::from_str::<Hook>(bad).is_err(), "{bad}");
        }
    }
}

//! Built-in species (§6): the pacifist `default`, the schooling `prey` and the `predator`.
//! A scene's `[[species]]` table inherits one of them and overrides a few fields; the
//! override happens on the TOML tree (a deep merge of the scene's table over the built-in's),
//! so a species names exactly the fields it changes.

use super::model::{
    BodyPreset, Color, Colors, Habits, Kind, LightHabit, Mind, Pattern, SpeciesDef, TemperatureHabit,
};

/// Names of the built-in species, in the order [`builtin_species`] returns them.
pub const BUILTIN_NAMES: [&str; 3] = ["default", "prey", "predator"];

/// The paper's nominal mental-state constants (§4.2) with the given appetite and thresholds.
fn mind(alpha: f64, f0: f64, f1: f64, r: f64, persistence: f64) -> Mind {
    Mind { p0: 0.00067, p1: 0.0025, d0: 100.0, alpha, f0, f1, r, persistence }
}

/// Every built-in species, fully specified.
pub fn builtin_species() -> [SpeciesDef; 3] {
    [
        // A mid-sized reef fish that neither schools nor fears: it eats, wanders and courts.
        SpeciesDef {
            name: "default".into(),
            inherits: "default".into(),
            kind: Kind::Pacifist,
            preset: BodyPreset::Shoal,
            body_length: 0.3,
            colors: Colors {
                body: Color([0xe8, 0xa3, 0x3d]),
                belly: Color([0xf6, 0xe7, 0xc1]),
                fin: Color([0xd9, 0x76, 0x2b]),
            },
            pattern: Pattern::Plain,
            habits: Habits {
                likes_light: LightHabit::Indifferent,
                likes_temperature: TemperatureHabit::Indifferent,
                schools: false,
            },
            mind: mind(4.0, 0.3, 0.6, 0.3, 1.0),
            sensitivity_box: [1.0, 0.5, 0.4],
        },
        // Small silvery schooling fish: a low fear threshold, so it flees early.
        SpeciesDef {
            name: "prey".into(),
            inherits: "prey".into(),
            kind: Kind::Prey,
            preset: BodyPreset::Shoal,
            body_length: 0.2,
            colors: Colors {
                body: Color([0x8f, 0xa8, 0xc0]),
                belly: Color([0xe9, 0xee, 0xf2]),
                fin: Color([0x6d, 0x8a, 0xa6]),
            },
            pattern: Pattern::Stripes,
            habits: Habits {
                likes_light: LightHabit::Indifferent,
                likes_temperature: TemperatureHabit::Indifferent,
                schools: true,
            },
            mind: mind(3.0, 0.2, 0.5, 0.3, 0.5),
            sensitivity_box: [0.9, 0.4, 0.3],
        },
        // A large hunter: no fear (f₀ unused), satiated after about α = 3 prey, and devoted
        // to its target.
        SpeciesDef {
            name: "predator".into(),
            inherits: "predator".into(),
            kind: Kind::Predator,
            preset: BodyPreset::Shoal,
            body_length: 0.5,
            colors: Colors {
                body: Color([0x5b, 0x6b, 0x4a]),
                belly: Color([0xc9, 0xc7, 0xa8]),
                fin: Color([0x3f, 0x4a, 0x33]),
            },
            pattern: Pattern::Spots,
            habits: Habits {
                likes_light: LightHabit::Dark,
                likes_temperature: TemperatureHabit::Indifferent,
                schools: false,
            },
            mind: mind(3.0, 0.5, 0.8, 0.2, 2.0),
            sensitivity_box: [1.0, 0.5, 0.4],
        },
    ]
}

/// The built-in species called `name`.
pub fn builtin(name: &str) -> Option<SpeciesDef> {
    builtin_species().into_iter().find(|s| s.name == name)
}

/// The built-in a species of this kind inherits when it names none.
pub fn builtin_for_kind(kind: &str) -> &'static str {
    match kind {
        "prey" => "prey",
        "predator" => "predator",
        _ => "default",
    }
}

/// The mind of the built-in species called `name`, or of the built-in pacifist `default` when
/// no built-in has that name.
pub fn builtin_mind(name: &str) -> crate::species::SpeciesMind {
    let def = builtin(name).or_else(|| builtin("default")).expect("the default built-in exists");
    super::build::species_mind(&def)
}

/// The built-in species called `name` as a world [`crate::species::Species`]: its preset's
/// body at its body length, calibrated controllers, colours and mind, at the default time
/// step. `None` if no built-in has that name.
pub fn builtin_species_named(name: &str) -> Option<crate::species::Species> {
    let def = builtin(name)?;
    Some(super::build::species_of(&def, def.body_length, crate::body::IntegratorConfig::default().dt))
}

//! Built-in species (§6): the pacifist `default`, the schooling `prey` and the `predator`.
//! A scene's `[[species]]` table inherits one of them and overrides a few fields; the
//! override happens on the TOML tree (a deep merge of the scene's table over the built-in's),
//! so a species names exactly the fields it changes.

use super::model::SpeciesDef;

/// Names of the built-in species, in the order [`builtin_species`] returns them.
pub const BUILTIN_NAMES: [&str; 3] = ["default", "prey", "predator"];

/// The built-in species' file, read at first use.
const BUILTIN_TOML: &str = include_str!("builtin-species.toml");

/// Every built-in species, fully specified, in the order of [`BUILTIN_NAMES`]: read from
/// `builtin-species.toml` (embedded in the library).
pub fn builtin_species() -> Vec<SpeciesDef> {
    static BUILTINS: std::sync::OnceLock<Vec<SpeciesDef>> = std::sync::OnceLock::new();
    BUILTINS
        .get_or_init(|| {
            #[derive(serde::Deserialize)]
            #[serde(deny_unknown_fields)]
            struct File {
                species: Vec<SpeciesDef>,
            }
            // The file ships inside the library and its test reads it: it cannot be malformed
            // in a build that passed its tests.
            toml::from_str::<File>(BUILTIN_TOML)
                .expect("builtin-species.toml is a valid species file")
                .species
        })
        .clone()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::species::Kind;

    #[test]
    fn the_builtin_file_holds_the_three_species_with_the_papers_constants() {
        let all = builtin_species();
        assert_eq!(all.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(), BUILTIN_NAMES);
        assert_eq!(
            all.iter().map(|s| s.kind).collect::<Vec<_>>(),
            [Kind::Pacifist, Kind::Prey, Kind::Predator]
        );
        for s in &all {
            // §4.2's nominal digestion, libido and fear-distance constants.
            assert_eq!((s.mind.p0, s.mind.p1, s.mind.d0), (0.00067, 0.0025, 100.0), "{}", s.name);
            assert_eq!(s.inherits, s.name);
        }
        assert!(all[1].habits.schools && !all[0].habits.schools && !all[2].habits.schools);
    }
}

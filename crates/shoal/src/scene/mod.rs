//! Scene files (TOML): parse, validate, and describe a world. See `docs/scenes.md`.

//! The `.shoal` recording format: write, read, stream. See `docs/recording.md`.

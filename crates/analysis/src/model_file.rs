//! Robot description files (TOML).

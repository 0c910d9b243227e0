//! Project automation behind `cargo xtask` (see `src/main.rs`).
//!
//! [`tidy`] checks the architecture invariants of `docs/architecture.md`; the same checks
//! run from `xtask/tests/tidy.rs`, so `cargo test` enforces them.

pub mod tidy;

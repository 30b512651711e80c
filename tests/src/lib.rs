//! Integration and property tests across the DEM crates (see `tests/`), and the README's example
//! compiled and run as a doctest.
#![doc = include_str!("../../README.md")]

/// The library guide, `docs/library.md`, its Rust blocks compiled and run as doctests.
#[doc = include_str!("../../docs/library.md")]
pub mod library_guide {}

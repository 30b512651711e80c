//! Integration and property tests across the DEM crates (see `tests/`), and the README's example
//! compiled and run as a doctest.
#![doc = include_str!("../../README.md")]

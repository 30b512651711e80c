//! The scene model: what is simulated, before anything runs. Scenes and their specs, materials,
//! weak-disorder realizations, assembly into a `dem-core` system, time scales and the automatic
//! step, precision, and the one error type. Imports no other layer of this crate.

pub mod accuracy_rule;
pub mod acquisition;
pub mod assemble;
pub mod collision;
pub mod damping;
pub mod disorder;
pub mod error;
pub mod extended;
pub mod fire;
pub mod force_history;
pub mod interrupt;
pub mod lead;
pub mod materials;
pub mod precision;
pub mod precompression;
pub mod pressed;
pub mod ratios;
pub mod realization;
pub mod regime_map;
pub mod scene;
pub mod sense;
pub mod sensor_body;
pub mod settling;
pub mod striker;
pub mod timestep;

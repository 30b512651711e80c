//! What a person reads: figures (through `dem-viz`), tables and the findings block, output folders
//! and their atomic writes, JSON summaries and CSV files. Presents records; runs nothing.

pub mod accuracy;
pub mod acquired;
pub mod collision;
pub mod compare;
pub mod compare_csv;
pub mod damping;
pub mod dispersion;
pub mod dissipation;
pub mod ensemble_ci;
pub mod ensemble_figures;
pub mod extended;
pub mod figures;
pub mod interrupt;
pub mod output;
pub mod progress;
pub mod provenance;
pub mod regime_figures;
pub mod scaling;
pub mod sweep;
pub mod tables;

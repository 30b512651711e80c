//! Studies: one run with its outputs, or many runs composed with their analysis and reports. The
//! paper's whole study (the default run), ensembles, the regime map, accuracy, dt-check, scaling.

pub mod accuracy;
pub mod chain;
pub mod collision;
pub mod compare;
pub mod crystal;
pub mod disorder_sweep;
pub mod dispersion;
pub mod dissipation;
pub mod dt_check;
pub mod ensemble;
pub mod ensemble_merge;
pub mod ensemble_report;
pub mod extended;
pub mod paper;
pub mod regime_map;
pub mod scaling;

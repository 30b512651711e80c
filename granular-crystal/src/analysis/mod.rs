//! Analysis of records: leading pulses, arrival times, front shapes, regime metrics and
//! classification. Functions here read series and force fields (plain slices), never a simulation
//! or a scene; they may use the model's error type only.

pub mod accuracy;
pub mod bootstrap;
pub mod compare;
pub mod dispersion;
pub mod dissipation;
pub mod ensemble;
pub mod pulse;
pub mod regime;
pub mod regime_margin;
pub mod scaling;
pub mod signal;
pub mod sweep;

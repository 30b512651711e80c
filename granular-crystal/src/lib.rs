//! # granular-crystal
//!
//! The experiment-like simulations of Leonard, Daraio, Awasthi, Geubelle (PRE 86, 031305, 2012):
//! a centered-square crystal of spheres with cylindrical intruders, struck at one edge by a sphere,
//! with the paper's sensors, analysis (leading-pulse peaks, arrival times, wave-front shape) and
//! figures; plus the classic solitary wave in a straight chain.
//!
//! The crate is cut into layers, each importing only from those below it (`ARCHITECTURE.md` at the
//! repository root has the picture; `tests/architecture.rs` keeps it true):
//!
//! * [`model`]: scenes and their specs, materials, realizations, assembly into a `dem-core`
//!   system, time scales and the automatic step, precision, errors;
//! * [`analysis`]: leading pulses, arrival times, front shapes, regime classification, ensemble
//!   statistics; reads records (series, force fields), never simulations or scenes;
//! * [`run`]: one simulation of a scene (crystal, settling, chain, extended crystal, active set),
//!   returning records; never draws or prints;
//! * [`report`]: what a person reads: figures (through `dem-viz`), tables, the findings block,
//!   output folders and their atomic writes;
//! * [`study`]: many runs, or one run with its outputs: the paper study, ensembles, the regime map,
//!   accuracy, dt-check, scaling;
//! * [`cli`]: the command line, one thin file per subcommand.
#![warn(missing_docs)]

pub mod analysis;
pub mod cli;
pub mod model;
pub mod report;
pub mod run;
pub mod study;

pub use model::error::{AppError, AppResult};

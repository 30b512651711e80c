//! # granular-crystal
//!
//! The experiment-like simulations of Leonard, Daraio, Awasthi, Geubelle (PRE 86, 031305, 2012):
//! a centered-square crystal of spheres with cylindrical intruders, struck at one edge by a sphere,
//! with the paper's sensors, analysis (leading-pulse peaks, arrival times, wave-front shape) and
//! figures; plus the classic solitary wave in a straight chain. One job per module:
//!
//! * [`materials`]: Table I and user-defined materials;
//! * [`scene`]: the TOML scene model and its validation;
//! * [`assemble`]: scene → particles, contacts, walls, striker;
//! * [`timestep`]: the automatic time step;
//! * [`accuracy`]: speed against accuracy (work–precision, stability limits, orders);
//! * [`precision`]: the contact forces in f64 or in f32 displacement form;
//! * [`dt_check`]: the dt-halving check of the automatic step;
//! * [`disorder`]: weak disorder, the realizations' radii;
//! * [`settle`]: settling a realization in its box, striking it (MR-SI, SR-MI members);
//! * [`settled_state`]: a settled member stored bit for bit (SR-MI resume);
//! * [`runner`]: the run, its observers and the stopping rule;
//! * [`analysis`]: leading pulse, arrival time, front shape;
//! * [`chain`]: the solitary-wave chain;
//! * [`output`]: `summary.json`, CSV files, atomic writes;
//! * [`figures`]: figures and trajectories (through `dem-viz`);
//! * [`extended`]: the extended crystal of Figs. 2–3 and its force field;
//! * [`active`]: the extended crystal's time loop on the window the wave has reached;
//! * [`regime`]: regime and front-shape classification of a force field;
//! * [`regime_figures`]: force-field maps of the extended crystal and the regime map;
//! * [`regime_map`]: the regime map over mass and stiffness ratios, shards and their merge;
//! * [`ensemble`]: MR-SI and SR-MI ensembles: members, resume, statistics;
//! * [`ensemble_figures`]: the ensembles' figures (the paper's Figs. 4–9);
//! * [`study`]: the paper's whole numerical study (the default run);
//! * [`scaling`]: time per step against size and thread count, memory per particle;
//! * [`cli`]: the command line;
//! * [`error`]: the one error type and its exit codes.
#![warn(missing_docs)]

pub mod accuracy;
pub mod active;
pub mod analysis;
pub mod assemble;
pub mod chain;
pub mod cli;
pub mod disorder;
pub mod dt_check;
pub mod ensemble;
pub mod ensemble_figures;
pub mod error;
pub mod extended;
pub mod figures;
pub mod materials;
pub mod output;
pub mod precision;
pub mod regime;
pub mod regime_figures;
pub mod regime_map;
pub mod runner;
pub mod scaling;
pub mod scene;
pub mod settle;
pub mod settled_state;
pub mod study;
pub mod timestep;

pub use error::{AppError, AppResult};

//! # dem-core
//!
//! The core of a Discrete Element Method (DEM) framework for nonlinear granular crystals.
//!
//! * [`State`]: particle state in structure-of-arrays form (positions, velocities, inverse masses,
//!   radii, species), in the plane: particles are point masses with two translational degrees of
//!   freedom (the framework is planar; see [`State`] for why).
//! * The three plug-in traits: [`Contact`] (a normal force law on the overlap), [`Integrator`]
//!   (advances a [`State`] through a [`ForceEval`]) and [`Lattice`] (sites and candidate contacts).
//! * [`ContactList`]: force evaluation over a fixed contact list, generic over the law (static dispatch),
//!   with per-contact parameters and contact distances computed once at assembly.
//! * [`GridContacts`]: the same for a regular lattice ([`GridStructure`]), column by column with
//!   vector instructions and no index lists, on several threads with identical results.
//! * [`NeighbourContacts`]: contacts that form and break, found by a cell list with a Verlet
//!   skin, for scenes nobody can list up front (loose packings, strikers from a distance).
//! * [`ForceModel`]: the sum of force terms (contact lists, walls, external and velocity-dependent
//!   forces), with energy and momentum accounting.
//! * [`Simulation`]: the time loop, with checks (non-finite state, energy growth, overlaps of
//!   pairs no term lists: [`Checks::overlap_guard`]) and [`Observer`]s
//!   such as [`AccelerationSensors`] and [`ParticleRecorder`] (positions and velocities of chosen
//!   particles); [`Simulation::run_until_condition`] stops a run on a condition of yours,
//!   [`Simulation::run_until_stop`] on a [`StopCondition`] (one that sees the force model, or
//!   the ready-made [`PulsePassed`]); [`Simulation::energy_balance`] says where the energy went.
//! * The automatic time step ([`StepRule`], [`ForceModel::time_scales`],
//!   [`SystemBuilder::time_scales`]): `t_c`, `ω_max` and `dt` from every contact's binary
//!   collision at an impact speed. ([`suggested_dt`] is something else: the smaller step an
//!   [`DemError::Unstable`] error proposes after a run failed.)
//! * Linearisation ([`linear`]): each contact's 2×2 stiffness ([`Contact::pair_stiffness`]),
//!   the sparse [`Hessian`] of a [`ForceModel`] and its dynamical matrix; band structures of
//!   periodic lattices ([`bloch`]: [`UnitCell`], [`PeriodicModel`], [`bands`]).
//! * Leading-pulse analysis of any non-negative series (speed, `|a|`, force): [`leading_pulse`],
//!   [`leading_pulse_in_box`]; the rule as a choice with what it passed over ([`Leading`],
//!   [`LeadRule`]) and the same physical pulse in two records ([`match_by_time`]) (module
//!   [`pulse`]).
//!
//! Errors are structured ([`DemError`]); everything is validated at construction so that the kernels
//! stay infallible. A program's `main` shows them by their message with [`Report`]
//! (`fn main() -> Result<(), dem_core::Report>`).
//!
//! The library guide, from a dependency line to a lattice, law or integrator of your own, is
//! `docs/library.md` in the repository.
#![warn(missing_docs)]

pub mod bloch;
mod body;
mod builder;
mod cells;
mod contact;
mod error;
mod force;
mod grid;
mod guard;
mod integrator;
mod lattice;
pub mod linear;
mod neighbour;
mod observe;
pub mod pulse;
mod sim;
mod state;
pub mod statics;
mod stop;
mod timestep;

/// The linear algebra crate the framework is written in ([`Vec2`] is its `Vector2<f64>`),
/// re-exported so that a program needs no dependency line of its own for it (and gets the same
/// version). The workspace builds it with `default-features = false, features = ["std",
/// "serde-serialize"]`: no `macros` feature (its proc-macro crates need not be fetched).
pub use nalgebra;

pub use bloch::{BandPath, Bands, CellBond, Gap, PeriodicModel, UnitCell, bands};
pub use body::{Body, Material, Shape};
pub use builder::SystemBuilder;
pub use contact::{Contact, ContactList, Wall, WallList};
pub use error::DemError;
pub use force::{
    CountingForces, ForceEval, ForceModel, ForceTerm, Ramp, Stages, UniformAcceleration,
    ViscousDamping,
};
mod multiversion;
pub use error::Report;
pub use grid::{
    BondFamily, GridBlock, GridContacts, GridStructure, PARALLEL_MIN_PARTICLES,
    STAGED_MIN_PARTICLES,
};
pub use guard::OVERLAP_TOLERANCE;
pub use integrator::Integrator;
pub use lattice::{ContactGroups, Lattice, Site};
pub use linear::{Geometric, Hessian, Mat2, Modes, pair_block};
pub use neighbour::NeighbourContacts;
pub use observe::{AccelerationSensors, EnergyTrace, Observer, ParticleRecorder};
pub use pulse::{
    LeadRule, Leading, Pulse, PulseRecord, Taken, TimeMatch, distinct_pulses, leading_pulse,
    leading_pulse_in_box, match_by_time,
};
pub use sim::{Checks, EnergyBalance, RunEnd, RunStats, Simulation, StopReason, suggested_dt};
pub use state::State;
pub use statics::{Equilibrium, PressedWalls, StaticOptions, WallLoad, WallPair};
pub use stop::{PulsePassed, StopCondition};
pub use timestep::{ImpactScale, StepRule, TimeScales, reduced_mass};

/// A vector in the plane.
pub type Vec2 = nalgebra::Vector2<f64>;

/// Shorthand for results carrying a [`DemError`].
pub type Result<T, E = DemError> = std::result::Result<T, E>;

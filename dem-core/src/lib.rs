//! # dem-core
//!
//! The core of a Discrete Element Method (DEM) framework for nonlinear granular crystals.
//!
//! * [`State`]: particle state in structure-of-arrays form (positions, velocities, inverse masses,
//!   radii, species), in the plane: particles are point masses with two translational degrees of freedom.
//! * The three plug-in traits: [`Contact`] (a normal force law on the overlap), [`Integrator`]
//!   (advances a [`State`] through a [`ForceEval`]) and [`Lattice`] (sites and candidate contacts).
//! * [`ContactList`]: force evaluation over a fixed contact list, generic over the law (static dispatch),
//!   with per-contact parameters and contact distances computed once at assembly.
//! * [`GridContacts`]: the same for a regular lattice ([`GridStructure`]), column by column with
//!   vector instructions and no index lists, on several threads with identical results.
//! * [`ForceModel`]: the sum of force terms (contact lists, walls, external and velocity-dependent
//!   forces), with energy and momentum accounting.
//! * [`Simulation`]: the time loop, with checks (non-finite state, energy growth) and [`Observer`]s
//!   such as [`AccelerationSensors`].
//!
//! Errors are structured ([`DemError`]); everything is validated at construction so that the kernels
//! stay infallible.
#![warn(missing_docs)]

mod body;
mod builder;
mod contact;
mod error;
mod force;
mod grid;
mod integrator;
mod lattice;
mod observe;
mod sim;
mod state;

pub use body::{Body, Material, Shape};
pub use builder::SystemBuilder;
pub use contact::{Contact, ContactList, Wall, WallList};
pub use error::DemError;
pub use force::{
    CountingForces, ForceEval, ForceModel, ForceTerm, Ramp, Stages, UniformAcceleration,
    ViscousDamping,
};
mod multiversion;
pub use grid::{
    BondFamily, GridBlock, GridContacts, GridStructure, PARALLEL_MIN_PARTICLES,
    STAGED_MIN_PARTICLES,
};
pub use integrator::Integrator;
pub use lattice::{ContactGroups, Lattice, Site};
pub use observe::{AccelerationSensors, EnergyTrace, Observer};
pub use sim::{Checks, RunStats, Simulation, suggested_dt};
pub use state::State;

/// A vector in the plane.
pub type Vec2 = nalgebra::Vector2<f64>;

/// Shorthand for results carrying a [`DemError`].
pub type Result<T, E = DemError> = std::result::Result<T, E>;

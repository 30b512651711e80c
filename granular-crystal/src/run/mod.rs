//! One simulation of a scene: the crystal run and its stopping rule, settling in the box, the
//! chain, the extended crystal and its active set. Each returns records (traces, force fields,
//! settled states); nothing here draws, prints or writes result folders.

pub mod active;
pub mod chain;
pub mod collision;
pub mod crystal;
pub mod extended;
pub mod fire;
pub mod observe;
pub mod settle;
pub mod settled_state;
pub mod time_loop;

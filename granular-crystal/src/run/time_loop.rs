//! What the extended crystal's time loop is asked to do and what it returns, shared by the
//! whole-crystal loop ([`crate::run::extended`]) and the active set's ([`crate::run::active`]).
use crate::analysis::regime::FRONT_LEVEL;
use dem_core::{Body, Checks, GridStructure};

/// What the time loop is asked to do.
#[derive(Debug, Clone)]
pub struct LoopPlan {
    /// Exactly this many steps (no stopping rule); `None`: stop at the boundary region.
    pub fixed_steps: Option<u64>,
    /// Most steps of an automatically stopped run (the cap).
    pub max_steps: u64,
    /// Snapshot the force field every this many steps (`None`: never).
    pub snapshot_every: Option<u64>,
    /// Particles of the boundary region.
    pub boundary: Vec<usize>,
    /// Step only the window the wave has reached ([`crate::run::active`]); `None`: everything.
    pub active: Option<ActiveSet>,
}

/// One snapshot of the eq. 3 total compressive force field.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldFrame {
    /// Time, s.
    pub t: f64,
    /// Per particle, N.
    pub force: Vec<f64>,
}

/// What the time loop gives back.
#[derive(Debug, Clone)]
pub struct LoopOutcome {
    /// Snapshots, in time order (the last one is where the front reached the boundary region, when
    /// it did).
    pub frames: Vec<FieldFrame>,
    /// `"steps"` (fixed count), `"boundary"` (front reached the boundary region) or `"cap"`.
    pub stop_reason: &'static str,
    /// Wall time of the loop, s.
    pub wall_time_s: f64,
    /// Steps taken.
    pub steps: u64,
}

/// True when the front has reached the boundary region in this field.
pub fn front_at_boundary(force: &[f64], boundary: &[usize]) -> bool {
    let max = force.iter().cloned().fold(0.0f64, f64::max);
    max > 0.0 && boundary.iter().any(|&i| force[i] > FRONT_LEVEL * max)
}

/// The checks of an extended run's simulation.
pub fn extended_checks() -> Checks {
    Checks {
        finite_every: 100,
        energy_every: 0,
        energy_tolerance: 1e-2,
        ..Checks::default()
    }
}

/// What the windowed loop needs beyond the simulation: the crystal's bodies and contacts.
#[derive(Debug, Clone, Default)]
pub struct ActiveSet {
    /// Body of every particle.
    pub bodies: Vec<Body>,
    /// Contact pairs of the (single) Hertz contact list, in its order.
    pub pairs: Vec<[usize; 2]>,
    /// The lattice's grid, when its contacts are a [`GridContacts`](dem_core::GridContacts)
    /// term: each window is then the same term over the window's sub-lattice.
    pub grid: Option<GridStructure>,
    /// Sphere radius `R`, m (the lattice unit).
    pub radius: f64,
}

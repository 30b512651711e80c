use crate::{ForceEval, State, Vec2};
use std::fmt::Debug;

/// Advances a [`State`] by one time step, calling the force evaluator as often as the method needs.
///
/// Implementations keep their stage buffers between steps (no allocation per step) and may cache
/// the forces at the current state; call [`Integrator::invalidate`] after changing the state from
/// outside. A run-time choice between integrators is best a small enum over the concrete types,
/// so that each keeps its generic, statically dispatched step.
pub trait Integrator: Clone + Send + Debug {
    /// A short name (`"verlet"`, `"rk4"`, …).
    fn name(&self) -> &'static str;

    /// Global order of accuracy on smooth problems.
    fn order(&self) -> u32;

    /// Force evaluations per step in steady state.
    fn evaluations_per_step(&self) -> u32;

    /// Advances `state` by `dt` (s), time included.
    fn step<F: ForceEval + ?Sized>(&mut self, forces: &F, state: &mut State, dt: f64);

    /// The forces at the current state, N: from the cache if valid, else evaluated (once) and cached,
    /// so that an observer reading them costs nothing extra per step.
    fn current_forces<F: ForceEval + ?Sized>(&mut self, forces: &F, state: &State) -> &[Vec2];

    /// Forgets cached forces (the state was changed from outside).
    fn invalidate(&mut self);

    /// True when a step's last force evaluation is at the positions the step ends at (velocity
    /// Verlet and its compositions), so that what a force term kept from it
    /// ([`crate::ForceTerm::evaluated_power`]) describes the new state; the default, `false`
    /// (RK4's last stage is not the end state).
    fn forces_at_end(&self) -> bool {
        false
    }
}

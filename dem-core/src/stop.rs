//! Stop conditions for [`crate::Simulation::run_until_stop`]: the trait, and the rule every
//! pulse study writes, "the leading pulse has passed particle `k`" ([`PulsePassed`]).
use crate::{DemError, ForceModel, Result, State};

/// A condition that ends a run ([`crate::Simulation::run_until_stop`]): asked after the observer
/// `O` has seen each state (the initial one first), with the force model, so that it can read the
/// state, the observer's records and the model (a contact's force, the potential energy).
///
/// Implemented by closures `FnMut(&State, &ForceModel, &O) -> bool`, by [`PulsePassed`] and by
/// `&mut PulsePassed` (to read what it found after the run).
pub trait StopCondition<O: ?Sized> {
    /// Refuses a system the condition cannot watch (a particle beyond `state.len()`), asked once
    /// before the run; the default accepts any.
    fn validate(&self, _state: &State) -> Result<()> {
        Ok(())
    }

    /// True to stop now. Called every step: keep it cheap.
    fn stop(&mut self, state: &State, model: &ForceModel, observer: &O) -> bool;
}

impl<O: ?Sized, F: FnMut(&State, &ForceModel, &O) -> bool> StopCondition<O> for F {
    fn stop(&mut self, state: &State, model: &ForceModel, observer: &O) -> bool {
        self(state, model, observer)
    }
}

/// Stops once the leading pulse has passed particle `particle`, with room for its tail: the
/// particle's speed `|v|` (read from the state every step, whatever the observers record) has
/// risen above `floor` and then fallen below **half** of its running maximum, at `t_pass`; the run
/// goes on to `t₀ + 1.5 (t_pass − t₀)` (`t₀`: the time of the first state it saw, 0 for a fresh
/// run), so that a record of the particle holds the whole pulse and the
/// [`crate::leading_pulse`] analysis sees its fall. This is the rule of
/// `dem-lattices/examples/hex_impact.rs`, to the step.
///
/// Choose `floor` far above rounding and below the pulse you expect (the example takes `10⁻⁴`
/// of the impact speed): a smaller floor lets a precursor's wiggle count as the pulse. The 1.5
/// is a margin, not a physical time: a reflection that arrives before `1.5 t_pass` ends up in
/// the record (the example's far edge is 9 places beyond the last particle it watches).
///
/// ```
/// use dem_core::{PulsePassed, Vec2};
/// let stop = PulsePassed::new(20, 1e-4)?; // particle 20, speeds above 0.1 mm/s
/// assert_eq!(stop.passed_at(), None); // not yet run
/// assert!(PulsePassed::new(20, 0.0).is_err()); // a floor must be > 0
/// # Ok::<(), dem_core::DemError>(())
/// ```
///
/// The guide (`docs/library.md`, section 4) runs it on a chain.
#[derive(Debug, Clone, PartialEq)]
pub struct PulsePassed {
    particle: usize,
    floor: f64,
    start: Option<f64>,
    peak: f64,
    passed_at: Option<f64>,
}

impl PulsePassed {
    /// Watches `particle`'s speed; `floor` (m/s, finite and > 0) is the speed its running maximum
    /// must exceed before a fall counts.
    pub fn new(particle: usize, floor: f64) -> Result<Self> {
        if !(floor.is_finite() && floor > 0.0) {
            return Err(DemError::invalid(
                "pulse floor",
                floor,
                "must be a finite speed > 0 m/s",
            ));
        }
        Ok(PulsePassed {
            particle,
            floor,
            start: None,
            peak: 0.0,
            passed_at: None,
        })
    }

    /// The watched particle.
    pub fn particle(&self) -> usize {
        self.particle
    }
    /// The largest speed of the particle seen so far, m/s.
    pub fn peak(&self) -> f64 {
        self.peak
    }
    /// `t_pass`: when the speed fell below half of its running maximum, s (`None`: not yet).
    pub fn passed_at(&self) -> Option<f64> {
        self.passed_at
    }
}

impl<O: ?Sized> StopCondition<O> for &mut PulsePassed {
    fn validate(&self, state: &State) -> Result<()> {
        StopCondition::<O>::validate(&**self, state)
    }
    fn stop(&mut self, state: &State, model: &ForceModel, observer: &O) -> bool {
        StopCondition::<O>::stop(&mut **self, state, model, observer)
    }
}

impl<O: ?Sized> StopCondition<O> for PulsePassed {
    fn validate(&self, state: &State) -> Result<()> {
        if self.particle < state.len() {
            Ok(())
        } else {
            Err(DemError::IndexOutOfRange {
                field: "pulse-passed particle",
                index: self.particle,
                count: state.len(),
            })
        }
    }

    fn stop(&mut self, state: &State, _: &ForceModel, _: &O) -> bool {
        let t = state.time();
        let t0 = *self.start.get_or_insert(t);
        let speed = state.vel()[self.particle].norm();
        self.peak = self.peak.max(speed);
        if self.passed_at.is_none() && self.peak > self.floor && speed < 0.5 * self.peak {
            self.passed_at = Some(t);
        }
        self.passed_at.is_some_and(|tp| t - t0 >= 1.5 * (tp - t0))
    }
}

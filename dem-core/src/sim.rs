use crate::{DemError, ForceModel, Integrator, Observer, Result, State, StopCondition, Vec2};

/// Safety checks made during a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Checks {
    /// Check positions and velocities for non-finite values every this many steps (0: never).
    pub finite_every: u64,
    /// Compute the total energy every this many steps (0: never; skipped for models that are not
    /// conservative, see [`crate::ForceTerm::conservative`]) ...
    pub energy_every: u64,
    /// ... and stop when it has changed (grown or been lost) by more than this, relative to the
    /// first value: a conservative model cannot lose energy either, and a scheme past its
    /// stability limit may (RK4 on Hertz contacts loses rather than gains).
    pub energy_tolerance: f64,
    /// The overlap guard (on by default): stop with [`DemError::UnlistedOverlap`] when two
    /// particles overlap although no contact term lists their pair or finds it. It sweeps a cell
    /// grid every so many steps, as many as the smallest unlisted gap and a bound on the speeds
    /// allow without missing an overlap (the argument: module `guard`, and docs/library.md); in
    /// a lattice that is hundreds to thousands of steps. Turn it off only for a scene whose
    /// bodies are meant to pass through each other.
    pub overlap_guard: bool,
}

impl Default for Checks {
    /// Finiteness every step; energy every 100 steps with a tolerance of 1 % (a blow-up guard,
    /// not an accuracy target: accuracy is measured with [`RunStats::max_energy_error`]); the
    /// overlap guard on.
    fn default() -> Self {
        Checks {
            finite_every: 1,
            energy_every: 100,
            energy_tolerance: 1e-2,
            overlap_guard: true,
        }
    }
}

/// What a run measured.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunStats {
    /// Steps taken by this simulation so far.
    pub steps: u64,
    /// Energy at the first check, J.
    pub initial_energy: Option<f64>,
    /// Largest `|E − E₀| / |E₀|` seen at the energy checks, where `E` counts the energy
    /// dissipated so far ([`RunStats::dissipated_energy`]) with the kinetic and potential.
    pub max_energy_error: f64,
    /// Energy taken out of the motion by dissipative terms ([`crate::ForceTerm::dissipative`])
    /// so far, J: their power ([`crate::ForceModel::dissipation_power`]) at the end of every
    /// step, integrated by the trapezoidal rule (at best second order in `dt`, whatever the
    /// integrator: see [`EnergyBalance`] for what that means for RK4). 0 without such terms.
    pub dissipated_energy: f64,
}

/// Why [`Simulation::run_until_condition`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The condition returned true.
    Condition,
    /// The step limit was reached first.
    StepLimit,
}

/// The end of a [`Simulation::run_until_condition`]: what the run measured and why it stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunEnd {
    /// The simulation's statistics at the end (its step count included).
    pub stats: RunStats,
    /// Why the run stopped.
    pub reason: StopReason,
}

/// The time loop: a state, its force model, an integrator and a fixed time step.
#[derive(Debug, Clone)]
pub struct Simulation<I: Integrator> {
    state: State,
    model: ForceModel,
    integrator: I,
    dt: f64,
    start_time: f64,
    steps_at_start: u64,
    steps: u64,
    checks: Checks,
    stats: RunStats,
    /// The dissipated power at the current state, W (for the trapezoidal sum), when the model
    /// is dissipative; recomputed after a velocity change.
    power: Option<f64>,
    /// [`ForceModel::dissipative`], once (the model does not change).
    dissipative: bool,
    /// Kinetic + potential + dissipated energy at the start or the last velocity change, J, for
    /// [`Simulation::energy_balance`] (`None` when the model cannot account for its energy).
    reference_energy: Option<f64>,
    /// The overlap guard ([`Checks::overlap_guard`]), made at the first step.
    guard: Option<Box<crate::guard::OverlapGuard>>,
}

/// Where the energy of a run went ([`Simulation::energy_balance`]), J.
///
/// `kinetic + potential + dissipated` is what a model whose every term conserves energy or
/// accounts for what it dissipates keeps equal to `initial`; `relative_error` is how far the run
/// is from that, the integrator's error (and rounding).
///
/// **The order of the dissipated energy.** `dissipated` is [`RunStats::dissipated_energy`]: the
/// dissipated power at the end of every step summed by the trapezoidal rule, whatever the
/// integrator: at best second order in `dt`, less where the power is not smooth (a Hertz
/// dashpot's power starts as `δ^{1/4}` at first touch). Measured on a damped binary collision
/// (Tsuji, `e = 0.9`; `dem-lattices/tests/helpers.rs`): with velocity Verlet the balance error
/// falls 3.8–3.9 × per halving of `dt` (second order, the scheme's own); with RK4 only 2.3 ×
/// (order ≈ 1.2), and it is 6–7 × the error of the motion itself (the rebound speed), because
/// the sum sees only step ends, not RK4's stages. So with a fourth-order scheme (RK4, Yoshida4)
/// on a dissipative model the balance overstates the error of peaks and arrival times: judge
/// such a run by a converged comparison (a run at `dt/2`), not by this balance. Conservative
/// models (nothing dissipated) are not affected: their balance is the scheme's energy error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyBalance {
    /// Kinetic + potential + dissipated energy at the start (or at the last
    /// [`Simulation::set_velocity`]), J.
    pub initial: f64,
    /// Kinetic energy now, J.
    pub kinetic: f64,
    /// Potential energy now, J.
    pub potential: f64,
    /// Energy dissipated since the start, J ([`RunStats::dissipated_energy`]; 0 for a
    /// conservative model).
    pub dissipated: f64,
    /// `(kinetic + potential + dissipated − initial) / |initial|`; `None` when `initial` is 0
    /// (a system at rest, with nothing to compare to).
    pub relative_error: Option<f64>,
}

fn validate_dt(dt: f64) -> Result<f64> {
    if dt.is_finite() && dt > 0.0 {
        Ok(dt)
    } else {
        Err(DemError::invalid("dt", dt, "must be finite and > 0 s"))
    }
}

/// True only if every component of `xs` is finite: their sum is finite (an infinity or a NaN
/// anywhere makes the sum ±∞ or NaN, IEEE arithmetic never turns them back into a finite value).
/// The converse can fail, when finite values overflow the sum, so `false` is confirmed by an
/// exact scan before anything is reported. One add per component, in four independent sums that
/// vectorise: about a third of the work of the earlier `x·0` test, and no early exit.
fn sum_is_finite(xs: &[Vec2]) -> bool {
    let mut acc = [Vec2::zeros(); 4];
    let mut quads = xs.chunks_exact(4);
    for c in &mut quads {
        for (a, v) in acc.iter_mut().zip(c) {
            *a += v;
        }
    }
    for v in quads.remainder() {
        acc[0] += v;
    }
    let total = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    total.x.is_finite() && total.y.is_finite()
}

/// True only if every position and velocity is finite ([`sum_is_finite`]; `false` may also mean
/// an overflowing sum, which [`State::first_non_finite`] then clears).
fn all_finite(state: &State) -> bool {
    sum_is_finite(state.pos()) && sum_is_finite(state.vel())
}

/// **A step after a failure, not the step to start with** (for that, see [`crate::StepRule`],
/// [`crate::ForceModel::time_scales`] and [`crate::SystemBuilder::time_scales`]: the automatic step
/// from the contacts' binary collisions at an impact speed).
///
/// The step to suggest after the energy changed by `growth` (relative, either sign) at step `dt` against a
/// `tolerance`, for a method of order `order`: if the growth were the method's truncation error
/// (`∝ dt^order`), `dt (tolerance / growth)^{1/order}` would just meet the tolerance; half of that
/// leaves a margin. Past a stability limit the growth is exponential, not a power of dt, and the
/// formula gives a small step; it is clamped to `[dt/64, dt/2]` so that a NaN or enormous growth
/// still gives a usable suggestion.
pub fn suggested_dt(dt: f64, growth: f64, tolerance: f64, order: u32) -> f64 {
    let ratio = tolerance / growth.abs();
    let scaled = if ratio.is_finite() && ratio > 0.0 {
        0.5 * dt * ratio.powf(1.0 / f64::from(order.max(1)))
    } else {
        0.0
    };
    scaled.clamp(dt / 64.0, dt / 2.0)
}

impl<I: Integrator> Simulation<I> {
    /// A simulation with default [`Checks`]. Fails if `dt` is not finite and positive.
    pub fn new(state: State, model: ForceModel, integrator: I, dt: f64) -> Result<Self> {
        let dt = validate_dt(dt)?;
        let mut sim = Simulation {
            start_time: state.time(),
            steps_at_start: 0,
            state,
            model,
            integrator,
            dt,
            steps: 0,
            checks: Checks::default(),
            stats: RunStats::default(),
            power: None,
            dissipative: false,
            reference_energy: None,
            guard: None,
        };
        sim.dissipative = sim.model.dissipative();
        sim.reference_energy = sim.balance_reference();
        sim.integrator.invalidate();
        Ok(sim)
    }

    /// Replaces the checks; the energy tolerance must be finite and > 0.
    pub fn with_checks(mut self, checks: Checks) -> Result<Self> {
        if !(checks.energy_tolerance.is_finite() && checks.energy_tolerance > 0.0) {
            return Err(DemError::invalid(
                "energy_tolerance",
                checks.energy_tolerance,
                "must be finite and > 0",
            ));
        }
        self.checks = checks;
        if !checks.overlap_guard {
            self.guard = None;
        }
        Ok(self)
    }

    /// The state.
    pub fn state(&self) -> &State {
        &self.state
    }
    /// The force model.
    pub fn model(&self) -> &ForceModel {
        &self.model
    }
    /// The integrator.
    pub fn integrator(&self) -> &I {
        &self.integrator
    }
    /// The time step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Statistics so far.
    pub fn stats(&self) -> RunStats {
        // The step count is the simulation's own; the stored copy only carries the energy figures.
        RunStats {
            steps: self.steps,
            ..self.stats
        }
    }

    /// Changes the time step.
    pub fn set_dt(&mut self, dt: f64) -> Result<()> {
        self.dt = validate_dt(dt)?;
        self.start_time = self.state.time();
        self.steps_at_start = self.steps;
        Ok(())
    }

    /// Sets particle `index`'s velocity (e.g. a new impact): forgets cached forces and restarts
    /// the energy reference.
    pub fn set_velocity(&mut self, index: usize, velocity: Vec2) -> Result<()> {
        let count = self.state.len();
        if index >= count {
            return Err(DemError::IndexOutOfRange {
                field: "velocity",
                index,
                count,
            });
        }
        if !(velocity.x.is_finite() && velocity.y.is_finite()) {
            return Err(DemError::NonFiniteVector {
                field: "velocity",
                index,
                x: velocity.x,
                y: velocity.y,
            });
        }
        self.state.vel[index] = velocity;
        if let Some(guard) = &mut self.guard {
            guard.reset();
        }
        self.integrator.invalidate();
        self.stats.initial_energy = None;
        self.power = None;
        self.reference_energy = self.balance_reference();
        Ok(())
    }

    /// The energy the balance compares with, when the model can account for its energy.
    fn balance_reference(&self) -> Option<f64> {
        self.model
            .energy_accounted()
            .then(|| self.accounted_energy())
    }

    /// Where the energy went since the start (or the last [`Simulation::set_velocity`]): the
    /// initial, kinetic, potential and dissipated energy and the relative error of their balance
    /// ([`EnergyBalance`], which says how accurate the dissipated part is). Independent of the
    /// energy checks ([`Checks`]): it works with them off.
    ///
    /// Fails with [`DemError::NoEnergyBalance`], naming the term, when a force term neither
    /// conserves energy nor reports what it dissipates (a time-dependent field, viscous
    /// damping): its work is not known, so no balance can be drawn.
    ///
    /// The guide (`docs/library.md`, "The energy balance") has a worked example: a damped
    /// collision whose lost energy is `(1 − e²)` of the relative motion's.
    pub fn energy_balance(&self) -> Result<EnergyBalance> {
        let Some(initial) = self.reference_energy else {
            let term = (self.model.terms().iter())
                .find(|t| !(t.conservative() || t.dissipative()))
                .map_or_else(String::new, |t| t.name().to_string());
            return Err(DemError::NoEnergyBalance { term });
        };
        let kinetic = self.state.kinetic_energy();
        let potential = self.model.potential_energy(&self.state);
        let dissipated = self.stats.dissipated_energy;
        let total = kinetic + potential + dissipated;
        Ok(EnergyBalance {
            initial,
            kinetic,
            potential,
            dissipated,
            relative_error: (initial != 0.0).then(|| (total - initial) / initial.abs()),
        })
    }

    /// Total energy (kinetic + potential), J.
    pub fn energy(&self) -> f64 {
        self.model.total_energy(&self.state)
    }

    /// Kinetic + potential + dissipated energy ([`RunStats::dissipated_energy`]), J: what a
    /// model whose every term is conservative or accounts for its dissipation conserves.
    pub fn accounted_energy(&self) -> f64 {
        self.energy() + self.stats.dissipated_energy
    }

    /// The forces at the current state, N.
    pub fn current_forces(&mut self) -> &[Vec2] {
        self.integrator.current_forces(&self.model, &self.state)
    }

    /// Sweeps made by the overlap guard so far ([`Checks::overlap_guard`]; 0 when it is off).
    pub fn overlap_sweeps(&self) -> u64 {
        self.guard.as_ref().map_or(0, |g| g.sweeps())
    }

    /// One step, then the checks that are due.
    pub fn step(&mut self) -> Result<()> {
        if self.checks.overlap_guard && self.guard.is_none() {
            self.start_guard()?;
        }
        let dissipative = self.dissipative;
        let before = match (dissipative, self.power) {
            (false, _) => 0.0,
            (true, Some(p)) => p,
            (true, None) => self.model.dissipation_power(&self.state),
        };
        self.integrator.step(&self.model, &mut self.state, self.dt);
        if dissipative {
            // The power the step's last force evaluation summed when that evaluation was at the
            // step's end (positions x_{n+1}, the integrator's velocity there: for velocity
            // Verlet the predicted one, O(dt²) from v_{n+1}), else a pass at the new state.
            let after = if self.integrator.forces_at_end() {
                self.model.evaluated_dissipation_power(&self.state)
            } else {
                self.model.dissipation_power(&self.state)
            };
            self.stats.dissipated_energy += 0.5 * self.dt * (before + after);
            self.power = Some(after);
        }
        self.steps += 1;
        // Time from the step count, so that it does not drift by accumulated rounding.
        self.state.time = self.start_time + (self.steps - self.steps_at_start) as f64 * self.dt;
        self.check()
    }

    /// Starts the overlap guard now, with its first sweep at the current state, instead of at
    /// the first step (nothing when it is off or running). For a prepared simulation that is
    /// cloned and run many times (a benchmark's timed blocks): each clone then carries the
    /// guard as a running simulation has it, instead of building it again inside the timing.
    pub fn start_overlap_guard(&mut self) -> Result<()> {
        if self.checks.overlap_guard && self.guard.is_none() {
            self.start_guard()?;
        }
        Ok(())
    }

    /// The overlap guard of this model, with its first sweep at the state before the first step.
    fn start_guard(&mut self) -> Result<()> {
        let mut guard = crate::guard::OverlapGuard::new(&self.model, self.state.len(), self.dt);
        guard.check(&self.state, &self.model, 0.0, self.steps)?;
        self.guard = Some(Box::new(guard));
        Ok(())
    }

    fn check(&mut self) -> Result<()> {
        let s = self.steps;
        if self.checks.finite_every > 0
            && s.is_multiple_of(self.checks.finite_every)
            && !all_finite(&self.state)
            && let Some((particle, quantity)) = self.state.first_non_finite()
        {
            return Err(DemError::NonFiniteState {
                step: s,
                time: self.state.time(),
                particle,
                quantity,
            });
        }
        if let Some(guard) = &mut self.guard
            && let Err(overlap) = guard.check(&self.state, &self.model, self.dt, s)
        {
            // An unstable step drives particles through each other too: report the cause (the
            // energy check, out of its turn), not the symptom.
            if self.checks.energy_every > 0 && self.model.energy_accounted() {
                self.check_energy()?;
            }
            return Err(overlap);
        }
        if self.checks.energy_every > 0
            && s.is_multiple_of(self.checks.energy_every)
            && self.model.energy_accounted()
        {
            self.check_energy()?;
        }
        Ok(())
    }

    fn check_energy(&mut self) -> Result<()> {
        let e = self.accounted_energy();
        let Some(e0) = self.stats.initial_energy else {
            self.stats.initial_energy = Some(e);
            return Ok(());
        };
        if e0 == 0.0 {
            return Ok(());
        }
        let rel = (e - e0) / e0.abs();
        // A NaN energy also stops the run.
        if rel.is_nan() || rel.abs() > self.checks.energy_tolerance {
            let tolerance = self.checks.energy_tolerance;
            return Err(DemError::Unstable {
                integrator: self.integrator.name(),
                step: self.steps,
                time: self.state.time(),
                dt: self.dt,
                energy_change: rel,
                tolerance,
                particle: self.state.fastest_particle(),
                suggested_dt: suggested_dt(self.dt, rel, tolerance, self.integrator.order()),
            });
        }
        self.stats.max_energy_error = self.stats.max_energy_error.max(rel.abs());
        Ok(())
    }

    /// Takes `n_steps` steps, showing the observer every step it wants (and the initial state,
    /// if no step was taken yet). Stops with an error, before anything non-finite is observed,
    /// if a check fails.
    pub fn run<O: Observer + ?Sized>(
        &mut self,
        n_steps: u64,
        observer: &mut O,
    ) -> Result<RunStats> {
        observer.validate(&self.state)?;
        if self.stats.initial_energy.is_none()
            && self.checks.energy_every > 0
            && self.model.energy_accounted()
        {
            self.check_energy()?;
        }
        if self.steps == 0 && observer.wants(0) {
            self.observe(observer)?;
        }
        for _ in 0..n_steps {
            self.step()?;
            if observer.wants(self.steps) {
                self.observe(observer)?;
            }
        }
        Ok(self.stats())
    }

    /// Takes steps until `stop(state, observer)` returns true, at most `max_steps` of them:
    /// the condition is asked after the observer has seen the state it is asked about (the
    /// initial state first, then after every step), so it can read the observer's records, e.g.
    /// a [`crate::ParticleRecorder`]'s latest velocities, as well as the state. Otherwise as
    /// [`Simulation::run`], whose steps it takes (the same bits), with the same checks and errors.
    ///
    /// The condition is called every step: keep it cheap (read a few particles or the
    /// observer's latest record, compare a time), or let it do its expensive part only now and
    /// then (when `state.time()` has passed the next multiple of an interval of yours).
    ///
    /// ```
    /// use dem_core::{Body, Material, ParticleRecorder, Simulation, StopReason, SystemBuilder, Vec2};
    /// # #[derive(Debug, Clone)] struct Drift(Vec<Vec2>);
    /// # impl dem_core::Integrator for Drift {
    /// #     fn name(&self) -> &'static str { "drift" }
    /// #     fn order(&self) -> u32 { 1 }
    /// #     fn evaluations_per_step(&self) -> u32 { 0 }
    /// #     fn step<F: dem_core::ForceEval + ?Sized>(&mut self, _: &F, s: &mut dem_core::State, dt: f64) {
    /// #         let (_, pos, vel, _) = s.kinematics_mut();
    /// #         for (x, v) in pos.iter_mut().zip(vel.iter()) { *x += v * dt; }
    /// #     }
    /// #     fn current_forces<F: dem_core::ForceEval + ?Sized>(&mut self, _: &F, s: &dem_core::State) -> &[Vec2] {
    /// #         self.0.resize(s.len(), Vec2::zeros());
    /// #         &self.0
    /// #     }
    /// #     fn invalidate(&mut self) {}
    /// # }
    /// let steel = Material::new(8000.0, 193e9, 0.30)?;
    /// let mut b = SystemBuilder::new();
    /// let p = b.add_particle(Body::sphere(0.01, steel)?, Vec2::zeros(), Vec2::new(1.0, 0.0), 0)?;
    /// let (state, model) = b.build();
    /// let mut sim = Simulation::new(state, model, Drift(Vec::new()), 1e-3)?;
    /// let mut rec = ParticleRecorder::new(vec![p], 1)?;
    /// // Stop once the particle has travelled 5 cm (at 1 m/s and 1 ms a step: step 50).
    /// let end = sim.run_until_condition(1_000, &mut rec, |s, _| s.pos()[p].x >= 0.05 - 1e-12)?;
    /// assert_eq!(end.reason, StopReason::Condition);
    /// assert_eq!(end.stats.steps, 50);
    /// assert_eq!(rec.records(), 51);
    /// # Ok::<(), dem_core::DemError>(())
    /// ```
    pub fn run_until_condition<O, S>(
        &mut self,
        max_steps: u64,
        observer: &mut O,
        stop: S,
    ) -> Result<RunEnd>
    where
        O: Observer + ?Sized,
        S: FnMut(&State, &O) -> bool,
    {
        /// A condition that does not look at the model.
        struct StateAndObserver<S>(S);
        impl<O: ?Sized, S: FnMut(&State, &O) -> bool> StopCondition<O> for StateAndObserver<S> {
            fn stop(&mut self, state: &State, _: &ForceModel, observer: &O) -> bool {
                (self.0)(state, observer)
            }
        }
        self.run_until_stop(max_steps, observer, StateAndObserver(stop))
    }

    /// [`Simulation::run_until_condition`] with a [`StopCondition`]: a ready-made one
    /// ([`crate::PulsePassed`]), one of yours, or a closure `|state: &State, model:
    /// &ForceModel, observer: &O| -> bool` that also sees the force model (its argument types
    /// written out: Rust infers a closure's arguments only for a plain closure parameter). The
    /// condition's [`StopCondition::validate`] is asked first, then it is asked after the
    /// observer has seen each state, as in [`Simulation::run_until_condition`] (the same steps,
    /// the same bits).
    ///
    /// The guide (`docs/library.md`, section 4) shows one that stops when a contact has opened
    /// again, from the model's potential energy.
    pub fn run_until_stop<O, S>(
        &mut self,
        max_steps: u64,
        observer: &mut O,
        mut stop: S,
    ) -> Result<RunEnd>
    where
        O: Observer + ?Sized,
        S: StopCondition<O>,
    {
        observer.validate(&self.state)?;
        stop.validate(&self.state)?;
        if self.stats.initial_energy.is_none()
            && self.checks.energy_every > 0
            && self.model.energy_accounted()
        {
            self.check_energy()?;
        }
        if self.steps == 0 && observer.wants(0) {
            self.observe(observer)?;
        }
        let end = |sim: &Self, reason| RunEnd {
            stats: sim.stats(),
            reason,
        };
        if stop.stop(&self.state, &self.model, observer) {
            return Ok(end(self, StopReason::Condition));
        }
        for _ in 0..max_steps {
            self.step()?;
            if observer.wants(self.steps) {
                self.observe(observer)?;
            }
            if stop.stop(&self.state, &self.model, observer) {
                return Ok(end(self, StopReason::Condition));
            }
        }
        Ok(end(self, StopReason::StepLimit))
    }

    /// Runs until the time reaches `t_end` (s), to within half a step.
    pub fn run_until<O: Observer + ?Sized>(
        &mut self,
        t_end: f64,
        observer: &mut O,
    ) -> Result<RunStats> {
        if !t_end.is_finite() {
            return Err(DemError::invalid("t_end", t_end, "must be finite"));
        }
        let remaining = ((t_end - self.state.time()) / self.dt).round();
        self.run(remaining.max(0.0) as u64, observer)
    }

    /// Shows the observer the state and the forces at it, unless a force is not finite: a
    /// finite state far out in a blow-up can still overflow the force kernel (and RK4 never
    /// evaluates the forces at the state it steps to), so the forces are checked here too.
    fn observe<O: Observer + ?Sized>(&mut self, observer: &mut O) -> Result<()> {
        let forces = self.integrator.current_forces(&self.model, &self.state);
        // The sum test first: the exact scan, with its early exit, does not vectorise.
        if !sum_is_finite(forces)
            && let Some(particle) = forces
                .iter()
                .position(|f| !(f.x.is_finite() && f.y.is_finite()))
        {
            return Err(DemError::NonFiniteState {
                step: self.steps,
                time: self.state.time(),
                particle,
                quantity: "force",
            });
        }
        observer.observe(self.steps, &self.state, forces, &self.model);
        Ok(())
    }

    /// Gives back the state and the model.
    pub fn into_parts(self) -> (State, ForceModel, I) {
        (self.state, self.model, self.integrator)
    }
}

#[cfg(test)]
mod tests {
    use super::{all_finite, sum_is_finite};
    use crate::{Body, Material, SystemBuilder, Vec2};

    /// The fast test agrees with the exact scan for every placement of ±∞ and NaN (even and odd
    /// particle, x and y, position and velocity, the unpaired last particles of a block of four),
    /// and finite values whose sum overflows are only sent on to the scan, which clears them.
    #[test]
    fn all_finite_agrees_with_the_scan() {
        let m = Material::new(8000.0, 193e9, 0.3).unwrap();
        for n in [1usize, 2, 5, 7] {
            let mut b = SystemBuilder::new();
            for i in 0..n {
                let p = Vec2::new(i as f64, 1e300);
                b.add_particle(Body::sphere(0.1, m).unwrap(), p, Vec2::new(-1e300, 0.0), 0)
                    .unwrap();
            }
            let (state, _) = b.build();
            assert!(all_finite(&state) && state.first_non_finite().is_none());
            for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
                for i in 0..n {
                    for k in 0..4 {
                        let mut s = state.clone();
                        let v = if k < 2 { &mut s.pos[i] } else { &mut s.vel[i] };
                        v[k % 2] = bad;
                        assert!(!all_finite(&s), "missed {bad} at particle {i}, slot {k}");
                        assert!(s.first_non_finite().is_some());
                    }
                }
            }
            // Opposite infinities in different sums, which a single sum would also catch (NaN).
            let mut s = state.clone();
            s.pos[0].x = f64::INFINITY;
            s.pos[n - 1].y = f64::NEG_INFINITY;
            assert!(!all_finite(&s));
        }
        let big = [Vec2::new(f64::MAX, 0.0); 8];
        assert!(!sum_is_finite(&big), "the overflow goes to the exact scan");
        assert!(big.iter().all(|v| v.x.is_finite()));
    }
}

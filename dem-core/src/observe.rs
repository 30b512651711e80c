use crate::{DemError, ForceModel, Result, State, Vec2};

/// Watches a run. [`crate::Simulation`] asks [`Observer::wants`] after every step and, if so, hands
/// over the state and the forces at that state (cached by the integrator where it can).
pub trait Observer {
    /// Whether step `step` (0 is the initial state) is to be observed.
    fn wants(&self, step: u64) -> bool;

    /// Records what it needs from the state, the forces at that state (N) and the model.
    fn observe(&mut self, step: u64, state: &State, forces: &[Vec2], model: &ForceModel);

    /// Refuses a system it cannot watch (e.g. a recorded particle beyond `state.len()`), so that
    /// [`Observer::observe`] stays infallible. [`crate::Simulation`] asks it before every run;
    /// the default accepts any state.
    fn validate(&self, _state: &State) -> Result<()> {
        Ok(())
    }
}

impl Observer for () {
    fn wants(&self, _step: u64) -> bool {
        false
    }
    fn observe(&mut self, _: u64, _: &State, _: &[Vec2], _: &ForceModel) {}
}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn wants(&self, step: u64) -> bool {
        (**self).wants(step)
    }
    fn observe(&mut self, step: u64, state: &State, forces: &[Vec2], model: &ForceModel) {
        (**self).observe(step, state, forces, model)
    }
    fn validate(&self, state: &State) -> Result<()> {
        (**self).validate(state)
    }
}

impl<A: Observer, B: Observer> Observer for (A, B) {
    fn wants(&self, step: u64) -> bool {
        self.0.wants(step) || self.1.wants(step)
    }
    fn observe(&mut self, step: u64, state: &State, forces: &[Vec2], model: &ForceModel) {
        if self.0.wants(step) {
            self.0.observe(step, state, forces, model);
        }
        if self.1.wants(step) {
            self.1.observe(step, state, forces, model);
        }
    }
    fn validate(&self, state: &State) -> Result<()> {
        self.0.validate(state)?;
        self.1.validate(state)
    }
}

impl<O: Observer> Observer for Vec<O> {
    fn wants(&self, step: u64) -> bool {
        self.iter().any(|o| o.wants(step))
    }
    fn observe(&mut self, step: u64, state: &State, forces: &[Vec2], model: &ForceModel) {
        for o in self.iter_mut().filter(|o| o.wants(step)) {
            o.observe(step, state, forces, model);
        }
    }
    fn validate(&self, state: &State) -> Result<()> {
        self.iter().try_for_each(|o| o.validate(state))
    }
}

/// Sensors that record the centre-of-mass acceleration (force / mass) of chosen particles,
/// every `interval` steps, like the accelerometers embedded in sensor particles.
#[derive(Debug, Clone)]
pub struct AccelerationSensors {
    names: Vec<String>,
    particles: Vec<usize>,
    interval: u64,
    times: Vec<f64>,
    /// Row-major: for each recorded step, `ax, ay` of every sensor.
    values: Vec<f64>,
}

impl AccelerationSensors {
    /// Sensors named `names` on `particles` of a system of `n_particles`, recording every
    /// `interval` (≥ 1) steps.
    pub fn new(
        names: Vec<String>,
        particles: Vec<usize>,
        interval: u64,
        n_particles: usize,
    ) -> Result<Self> {
        if interval == 0 {
            return Err(DemError::invalid(
                "sensor interval",
                0.0,
                "must be at least 1 step",
            ));
        }
        if names.len() != particles.len() {
            return Err(DemError::invalid(
                "sensor names",
                names.len() as f64,
                "need one name per sensor particle",
            ));
        }
        if let Some(&p) = particles.iter().find(|&&p| p >= n_particles) {
            return Err(DemError::IndexOutOfRange {
                field: "sensor",
                index: p,
                count: n_particles,
            });
        }
        Ok(AccelerationSensors {
            names,
            particles,
            interval,
            times: Vec::new(),
            values: Vec::new(),
        })
    }

    /// Sensor names.
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// Sensor particles.
    pub fn particles(&self) -> &[usize] {
        &self.particles
    }
    /// Recorded times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
    /// Number of sensors.
    pub fn len(&self) -> usize {
        self.particles.len()
    }
    /// True when there are no sensors.
    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }
    /// One recorded row: `ax, ay` of every sensor, m/s².
    pub fn row(&self, r: usize) -> &[f64] {
        let w = 2 * self.len();
        &self.values[r * w..(r + 1) * w]
    }
    /// The acceleration history of sensor `k`, m/s².
    pub fn series(&self, k: usize) -> Vec<Vec2> {
        (0..self.times.len())
            .map(|r| {
                let row = self.row(r);
                Vec2::new(row[2 * k], row[2 * k + 1])
            })
            .collect()
    }
}

impl Observer for AccelerationSensors {
    fn wants(&self, step: u64) -> bool {
        step.is_multiple_of(self.interval)
    }
    fn observe(&mut self, _step: u64, state: &State, forces: &[Vec2], _model: &ForceModel) {
        self.times.push(state.time());
        for &p in &self.particles {
            let a = forces[p] * state.inv_mass()[p];
            self.values.push(a.x);
            self.values.push(a.y);
        }
    }
}

/// Records kinetic and potential energy every `interval` steps.
#[derive(Debug, Clone, Default)]
pub struct EnergyTrace {
    /// Steps between records (≥ 1).
    pub interval: u64,
    /// Times, s.
    pub times: Vec<f64>,
    /// Kinetic energies, J.
    pub kinetic: Vec<f64>,
    /// Potential energies, J.
    pub potential: Vec<f64>,
}

impl EnergyTrace {
    /// A trace recording every `interval` steps (0 is taken as 1).
    pub fn new(interval: u64) -> Self {
        EnergyTrace {
            interval: interval.max(1),
            ..Default::default()
        }
    }
    /// Largest `|E − E₀| / E₀` over the trace.
    pub fn max_relative_error(&self) -> f64 {
        let total = |i: usize| self.kinetic[i] + self.potential[i];
        if self.times.is_empty() {
            return 0.0;
        }
        let e0 = total(0);
        (0..self.times.len())
            .map(|i| ((total(i) - e0) / e0).abs())
            .fold(0.0, f64::max)
    }
}

impl Observer for EnergyTrace {
    fn wants(&self, step: u64) -> bool {
        step.is_multiple_of(self.interval)
    }
    fn observe(&mut self, _step: u64, state: &State, _forces: &[Vec2], model: &ForceModel) {
        self.times.push(state.time());
        self.kinetic.push(state.kinetic_energy());
        self.potential.push(model.potential_energy(state));
    }
}

/// Records the positions and velocities of chosen particles every `interval` steps: their
/// trajectories, for plots, for [`crate::leading_pulse`] on their speeds, or for a stopping
/// condition ([`crate::Simulation::run_until_condition`] shows it the recorder).
///
/// Storage is one row per record, `x, y, vx, vy` of every particle in the order given; a record
/// costs `4 · 8` bytes per particle and nothing is computed (no forces are read).
///
/// ```
/// use dem_core::{Body, Material, ParticleRecorder, Simulation, SystemBuilder, Vec2};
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
///
/// let steel = Material::new(8000.0, 193e9, 0.30)?;
/// let mut b = SystemBuilder::new();
/// let p = b.add_particle(Body::sphere(0.01, steel)?, Vec2::zeros(), Vec2::new(1.0, 0.0), 0)?;
/// let (state, model) = b.build();
/// let mut sim = Simulation::new(state, model, Drift(Vec::new()), 1e-3)?; // a force-free drift
/// let mut rec = ParticleRecorder::new(vec![p], 10)?;
/// sim.run(100, &mut rec)?;
/// assert_eq!(rec.times().len(), 11); // steps 0, 10, …, 100
/// assert!((rec.position_series(0)[10].x - 0.1).abs() < 1e-12);
/// assert_eq!(rec.speed_series(0)[5], 1.0);
/// assert_eq!(rec.vx_series(0)[5], 1.0);
/// // A particle the system does not have is refused when the run starts, not at the first record.
/// let mut wrong = ParticleRecorder::new(vec![p + 1], 10)?;
/// assert!(sim.run(10, &mut wrong).is_err());
/// # Ok::<(), dem_core::DemError>(())
/// ```
#[derive(Debug, Clone)]
pub struct ParticleRecorder {
    particles: Vec<usize>,
    interval: u64,
    times: Vec<f64>,
    steps: Vec<u64>,
    /// Row-major: for each record, `x, y, vx, vy` of every particle.
    values: Vec<f64>,
}

impl ParticleRecorder {
    /// A recorder of `particles` (repeats allowed) every `interval` (≥ 1) steps, the initial
    /// state included. The indices are checked against the system when a run starts
    /// ([`Observer::validate`]): [`crate::DemError::IndexOutOfRange`] names the first one beyond it.
    pub fn new(particles: Vec<usize>, interval: u64) -> Result<Self> {
        if interval == 0 {
            return Err(DemError::invalid(
                "recorder interval",
                0.0,
                "must be at least 1 step",
            ));
        }
        Ok(ParticleRecorder {
            particles,
            interval,
            times: Vec::new(),
            steps: Vec::new(),
            values: Vec::new(),
        })
    }

    /// The recorded particles, in the order of the series (`k` below indexes this list).
    pub fn particles(&self) -> &[usize] {
        &self.particles
    }
    /// Steps between records.
    pub fn interval(&self) -> u64 {
        self.interval
    }
    /// Number of recorded particles.
    pub fn len(&self) -> usize {
        self.particles.len()
    }
    /// True when no particle is recorded.
    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }
    /// Times of the records, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
    /// Step numbers of the records.
    pub fn steps(&self) -> &[u64] {
        &self.steps
    }
    /// Number of records so far.
    pub fn records(&self) -> usize {
        self.times.len()
    }
    /// Position of the `k`-th recorded particle at record `r`, m.
    pub fn position(&self, r: usize, k: usize) -> Vec2 {
        let o = 4 * (r * self.len() + k);
        Vec2::new(self.values[o], self.values[o + 1])
    }
    /// Velocity of the `k`-th recorded particle at record `r`, m/s.
    pub fn velocity(&self, r: usize, k: usize) -> Vec2 {
        let o = 4 * (r * self.len() + k);
        Vec2::new(self.values[o + 2], self.values[o + 3])
    }
    /// The latest recorded velocity of the `k`-th recorded particle, if any record was made, m/s.
    pub fn last_velocity(&self, k: usize) -> Option<Vec2> {
        self.records().checked_sub(1).map(|r| self.velocity(r, k))
    }
    /// The position history of the `k`-th recorded particle, m.
    pub fn position_series(&self, k: usize) -> Vec<Vec2> {
        (0..self.records()).map(|r| self.position(r, k)).collect()
    }
    /// The velocity history of the `k`-th recorded particle, m/s.
    pub fn velocity_series(&self, k: usize) -> Vec<Vec2> {
        (0..self.records()).map(|r| self.velocity(r, k)).collect()
    }
    /// The history of the velocity's x component of the `k`-th recorded particle, m/s (a pulse
    /// along a row: the motion along it, signed).
    pub fn vx_series(&self, k: usize) -> Vec<f64> {
        (0..self.records()).map(|r| self.velocity(r, k).x).collect()
    }
    /// The history of the velocity's y component of the `k`-th recorded particle, m/s.
    pub fn vy_series(&self, k: usize) -> Vec<f64> {
        (0..self.records()).map(|r| self.velocity(r, k).y).collect()
    }
    /// The speed `|v|` history of the `k`-th recorded particle, m/s (e.g. for
    /// [`crate::leading_pulse`]).
    pub fn speed_series(&self, k: usize) -> Vec<f64> {
        (0..self.records())
            .map(|r| self.velocity(r, k).norm())
            .collect()
    }
    /// The displacement history of the `k`-th recorded particle from its first record, m.
    pub fn displacement_series(&self, k: usize) -> Vec<Vec2> {
        let Some(first) = (self.records() > 0).then(|| self.position(0, k)) else {
            return Vec::new();
        };
        (0..self.records())
            .map(|r| self.position(r, k) - first)
            .collect()
    }
}

impl Observer for ParticleRecorder {
    fn wants(&self, step: u64) -> bool {
        step.is_multiple_of(self.interval)
    }
    fn validate(&self, state: &State) -> Result<()> {
        match self.particles.iter().find(|&&p| p >= state.len()) {
            Some(&index) => Err(DemError::IndexOutOfRange {
                field: "recorder",
                index,
                count: state.len(),
            }),
            None => Ok(()),
        }
    }
    fn observe(&mut self, step: u64, state: &State, _forces: &[Vec2], _model: &ForceModel) {
        self.times.push(state.time());
        self.steps.push(step);
        let (pos, vel) = (state.pos(), state.vel());
        for &p in &self.particles {
            self.values
                .extend_from_slice(&[pos[p].x, pos[p].y, vel[p].x, vel[p].y]);
        }
    }
}

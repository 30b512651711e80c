use crate::{DemError, ForceModel, Result, State, Vec2};

/// Watches a run. [`crate::Simulation`] asks [`Observer::wants`] after every step and, if so, hands
/// over the state and the forces at that state (cached by the integrator where it can).
pub trait Observer {
    /// Whether step `step` (0 is the initial state) is to be observed.
    fn wants(&self, step: u64) -> bool;

    /// Records what it needs from the state, the forces at that state (N) and the model.
    fn observe(&mut self, step: u64, state: &State, forces: &[Vec2], model: &ForceModel);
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

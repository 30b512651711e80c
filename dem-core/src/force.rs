use crate::{State, Vec2};
use std::fmt::Debug;
use std::sync::atomic::{AtomicU64, Ordering};

/// One additive contribution to the forces: a contact list, a set of walls, a body force, a damping.
///
/// A [`ForceModel`] calls each term once per force evaluation through `dyn`, so the cost of dynamic
/// dispatch is paid once per list, never once per contact: implementations loop over their
/// own homogeneous data with static dispatch inside.
pub trait ForceTerm: Send + Sync + Debug {
    /// A short name for messages.
    fn name(&self) -> &str;

    /// Adds this term's force on every particle to `out`.
    fn accumulate(&self, t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]);

    /// Potential energy stored in this term, J (0 for terms that store none).
    fn potential_energy(&self, pos: &[Vec2]) -> f64;

    /// Adds, per particle, the sum of squared magnitudes of this term's individual contact forces
    /// (the total compressive force of eq. 3 of Leonard et al. is the square root of the total).
    /// Body forces add nothing.
    fn accumulate_force_squares(&self, _pos: &[Vec2], _out: &mut [f64]) {}

    /// Adds, per particle, the sum over this term's individual contact forces of `|F · axis|`
    /// (their components along the unit vector `axis`, as magnitudes; the elastic forces at
    /// `pos`, as [`ForceTerm::accumulate_force_squares`]); half the total is the force an
    /// embedded sensor reads ([`ForceModel::sensor_force`]). Body forces add nothing.
    fn accumulate_axial_forces(&self, _pos: &[Vec2], _axis: Vec2, _out: &mut [f64]) {}

    /// The particle pairs this term couples (empty for one-body terms).
    fn contact_pairs(&self) -> Vec<[usize; 2]> {
        Vec::new()
    }

    /// True when the term finds its contacts itself as the particles move (a neighbour
    /// search, [`crate::NeighbourContacts`]) instead of holding a fixed list: the overlap
    /// guard of [`crate::Simulation`] then asks it [`ForceTerm::finds_pair`] and
    /// [`ForceTerm::fault`]. The default, `false`.
    fn searches(&self) -> bool {
        false
    }

    /// True when this term would find the contact of particles `a` and `b` whenever they
    /// overlap, so that the overlap guard leaves the pair to it (only asked of terms that
    /// [`ForceTerm::searches`]). The default, `false`.
    fn finds_pair(&self, _a: usize, _b: usize) -> bool {
        false
    }

    /// An error the term met inside a force evaluation, which cannot return one (a pair found
    /// by a search whose constants the law refused); [`crate::Simulation`] stops with it after
    /// the step. The default, `None`.
    fn fault(&self) -> Option<crate::DemError> {
        None
    }

    /// True when the force depends on velocity (damping).
    fn velocity_dependent(&self) -> bool {
        false
    }

    /// True when the term acts from outside the particle system (walls, fields), so that the
    /// particles' total momentum is not conserved.
    fn external(&self) -> bool {
        false
    }

    /// True when the term conserves energy together with the particles' kinetic energy
    /// (contacts, walls); false for driving or dissipative terms (time-dependent fields, damping),
    /// which switch off the energy-growth check of [`crate::Simulation`].
    fn conservative(&self) -> bool {
        true
    }

    /// True when the term takes energy out of the motion only at the rate
    /// [`ForceTerm::dissipation_power`] reports (a damped contact law), so that
    /// [`crate::Simulation`] can keep its energy check: kinetic + potential + dissipated
    /// energy is conserved. The default, `false`.
    fn dissipative(&self) -> bool {
        false
    }

    /// Power this term takes out of the motion at `pos`, `vel`, W (≥ 0; 0 for terms that
    /// dissipate nothing, and for those that do not account for it, see
    /// [`ForceTerm::dissipative`]).
    fn dissipation_power(&self, _pos: &[Vec2], _vel: &[Vec2]) -> f64 {
        0.0
    }

    /// The dissipated power summed while the last force evaluation ran, at the positions and
    /// velocities it was given, W; `None` (the default) when the term does not keep it.
    /// [`crate::Simulation`] integrates it instead of a separate pass when the integrator's last
    /// evaluation of a step is at the step's end ([`crate::Integrator::forces_at_end`]).
    fn evaluated_power(&self) -> Option<f64> {
        None
    }

    /// Overwrites `out` with this term's forces at positions advanced in the same pass:
    /// [`Stages::before`] is called once for every particle before its position is first read
    /// (with its previous force still in `out`), and [`Stages::after`] once its new force is
    /// complete. A term that walks the particles in order (a lattice's grid) thus lets an
    /// integrator's updates run while each particle's data is in cache, instead of one pass over
    /// every array per update. Returns false, having touched nothing, when the term cannot (the
    /// default); the caller then runs the updates and [`ForceTerm::accumulate`] itself.
    fn accumulate_staged(
        &self,
        _t: f64,
        _pos: &mut [Vec2],
        _vel: &mut [Vec2],
        _out: &mut [Vec2],
        _stages: &dyn Stages,
    ) -> bool {
        false
    }

    /// Shows `visit` the binary collision at `speed` (m/s) of each of this term's contacts
    /// ([`crate::Contact::impact_scale`]), with the reduced mass from `masses` (kg, indexed like
    /// the particles), for the automatic time step ([`crate::StepRule`]). The contact terms of
    /// this crate ([`crate::ContactList`], [`crate::WallList`], [`crate::GridContacts`])
    /// implement it.
    ///
    /// The default: nothing to show for a term without contact pairs
    /// ([`ForceTerm::contact_pairs`] empty: a body force, a damping), and
    /// [`crate::DemError::NoTimeScale`] for one with pairs, so that an automatic step never
    /// silently ignores contacts it was not told about. Called once per time-step choice, never
    /// in the time loop.
    fn impact_scales(
        &self,
        _masses: &[f64],
        _speed: f64,
        _visit: &mut dyn FnMut(crate::ImpactScale),
    ) -> crate::Result<()> {
        if self.contact_pairs().is_empty() {
            Ok(())
        } else {
            Err(crate::DemError::NoTimeScale {
                term: self.name().to_string(),
            })
        }
    }

    /// Adds this term's Hessian `∂²U/∂x∂x` at `pos` to `out` ([`crate::ForceModel::hessian`]).
    ///
    /// The default: nothing for a term without contact pairs (a uniform field's potential is
    /// linear, a damping has none), and [`crate::DemError::NoLinearisation`] for one with pairs,
    /// so that a Hessian never silently leaves contacts out. [`crate::ContactList`],
    /// [`crate::WallList`] and [`crate::GridContacts`] implement it.
    fn add_hessian(
        &self,
        _pos: &[Vec2],
        _geometric: crate::Geometric,
        _out: &mut crate::Hessian,
    ) -> crate::Result<()> {
        if self.contact_pairs().is_empty() {
            Ok(())
        } else {
            Err(crate::DemError::NoLinearisation {
                term: self.name().to_string(),
            })
        }
    }

    /// Clones into a box (a model must be cheap to clone for parallel sweeps).
    fn clone_box(&self) -> Box<dyn ForceTerm>;

    /// For downcasting to the concrete term (e.g. to read a [`crate::ContactList`]'s parameters).
    fn as_any(&self) -> &dyn std::any::Any;
}

impl Clone for Box<dyn ForceTerm> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// Something that gives the total force on every particle: what an [`crate::Integrator`] needs.
pub trait ForceEval {
    /// Overwrites `out` with the total force on every particle at time `t`, N.
    fn eval_forces(&self, t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]);

    /// True when the forces depend on the velocities through a dissipative contact law whose
    /// accuracy matters (see [`ForceTerm::dissipative`]): an integrator whose own velocity at
    /// the force evaluation lags (velocity Verlet's half-step velocity) then passes a predicted
    /// end-of-step velocity instead, to keep its order. The default, `false`, leaves the
    /// integrators' arithmetic as it is (bit for bit) for everything else, the settling's
    /// viscous damping included.
    fn predict_velocity(&self) -> bool {
        false
    }

    /// [`ForceEval::eval_forces`] with an integrator's per-particle updates done in the same pass
    /// (see [`ForceTerm::accumulate_staged`]); false, having touched nothing, when the evaluator
    /// cannot (the default).
    fn eval_forces_staged(
        &self,
        _t: f64,
        _pos: &mut [Vec2],
        _vel: &mut [Vec2],
        _out: &mut [Vec2],
        _stages: &dyn Stages,
    ) -> bool {
        false
    }
}

/// An integrator's updates of a run of particles `first .. first + len`, made inside a staged
/// force evaluation ([`ForceTerm::accumulate_staged`]). Each particle is passed to `before` once
/// and to `after` once, in runs that may come in any order and from several threads at once, so
/// each update must depend on its own particles only.
pub trait Stages: Sync {
    /// Before the particles' positions are first read: `forces` holds their previous forces
    /// (the evaluator zeroes them afterwards).
    fn before(&self, first: usize, pos: &mut [Vec2], vel: &mut [Vec2], forces: &[Vec2]);
    /// Once the particles' new forces are complete.
    fn after(&self, first: usize, vel: &mut [Vec2], forces: &[Vec2]);
}

/// The sum of all force terms of a system.
#[derive(Debug, Clone, Default)]
pub struct ForceModel {
    terms: Vec<Box<dyn ForceTerm>>,
}

impl ForceModel {
    /// An empty model (no forces).
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a term.
    pub fn push(&mut self, term: Box<dyn ForceTerm>) {
        self.terms.push(term);
    }

    /// The terms.
    pub fn terms(&self) -> &[Box<dyn ForceTerm>] {
        &self.terms
    }

    /// The first term of concrete type `T`, if any.
    pub fn find<T: 'static>(&self) -> Option<&T> {
        self.terms
            .iter()
            .find_map(|t| t.as_any().downcast_ref::<T>())
    }

    /// Total potential energy, J.
    pub fn potential_energy(&self, state: &State) -> f64 {
        self.terms
            .iter()
            .map(|t| t.potential_energy(state.pos()))
            .sum()
    }

    /// Kinetic plus potential energy, J.
    pub fn total_energy(&self, state: &State) -> f64 {
        state.kinetic_energy() + self.potential_energy(state)
    }

    /// Total compressive force per particle (eq. 3 of Leonard et al. 2012):
    /// `F_i = sqrt(Σ_j |F_ij|²)` over its contacts, N.
    pub fn compressive_force(&self, state: &State) -> Vec<f64> {
        let mut sq = vec![0.0; state.len()];
        for t in &self.terms {
            t.accumulate_force_squares(state.pos(), &mut sq);
        }
        sq.iter_mut().for_each(|s| *s = s.sqrt());
        sq
    }

    /// The force an embedded sensor reads along the unit vector `axis`, per particle:
    /// `F_s = ½ Σ_c |F_c · axis|` over the particle's contacts (elastic forces at the state's
    /// positions), N. For a particle at rest under compressive contacts this is the force carried
    /// across its mid-plane normal to `axis` (what a sensor cut in two halves along it measures);
    /// in a chain, the mean of its two contact forces.
    pub fn sensor_force(&self, state: &State, axis: Vec2) -> Vec<f64> {
        let mut s = vec![0.0; state.len()];
        for t in &self.terms {
            t.accumulate_axial_forces(state.pos(), axis, &mut s);
        }
        s.iter_mut().for_each(|v| *v *= 0.5);
        s
    }

    /// True when some term depends on velocity.
    pub fn velocity_dependent(&self) -> bool {
        self.terms.iter().any(|t| t.velocity_dependent())
    }

    /// True when every term conserves energy (see [`ForceTerm::conservative`]).
    pub fn conservative(&self) -> bool {
        self.terms.iter().all(|t| t.conservative())
    }

    /// True when some term is dissipative ([`ForceTerm::dissipative`]).
    pub fn dissipative(&self) -> bool {
        self.terms.iter().any(|t| t.dissipative())
    }

    /// True when every term either conserves energy or accounts for what it dissipates, so that
    /// kinetic + potential + dissipated energy is conserved (the energy check's condition).
    pub fn energy_accounted(&self) -> bool {
        self.terms
            .iter()
            .all(|t| t.conservative() || t.dissipative())
    }

    /// The dissipated power of the last force evaluation ([`ForceTerm::evaluated_power`]), each
    /// term that does not keep it evaluated at `state` instead, W.
    pub fn evaluated_dissipation_power(&self, state: &State) -> f64 {
        (self.terms.iter())
            .filter(|t| t.dissipative())
            .map(|t| {
                t.evaluated_power()
                    .unwrap_or_else(|| t.dissipation_power(state.pos(), state.vel()))
            })
            .sum()
    }

    /// Total dissipated power at `state`, W ([`ForceTerm::dissipation_power`]).
    pub fn dissipation_power(&self, state: &State) -> f64 {
        self.terms
            .iter()
            .map(|t| t.dissipation_power(state.pos(), state.vel()))
            .sum()
    }

    /// True when some term acts from outside (walls, fields, damping).
    pub fn has_external(&self) -> bool {
        self.terms.iter().any(|t| t.external())
    }
}

impl ForceEval for ForceModel {
    fn eval_forces(&self, t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        out.fill(Vec2::zeros());
        for term in &self.terms {
            term.accumulate(t, pos, vel, out);
        }
    }

    /// The model's [`ForceModel::dissipative`].
    fn predict_velocity(&self) -> bool {
        self.dissipative()
    }

    /// Staged only when the model is one term that can be: with several, a particle's force is
    /// complete only after the last term, whose sweep would have to carry every other one.
    fn eval_forces_staged(
        &self,
        t: f64,
        pos: &mut [Vec2],
        vel: &mut [Vec2],
        out: &mut [Vec2],
        stages: &dyn Stages,
    ) -> bool {
        match self.terms.as_slice() {
            [term] => term.accumulate_staged(t, pos, vel, out, stages),
            _ => false,
        }
    }
}

/// Wraps a [`ForceEval`] and counts how often it is called (to pin an integrator's cost per step).
#[derive(Debug, Default)]
pub struct CountingForces<F> {
    inner: F,
    calls: AtomicU64,
}

impl<F> CountingForces<F> {
    /// Wraps `inner`.
    pub fn new(inner: F) -> Self {
        CountingForces {
            inner,
            calls: AtomicU64::new(0),
        }
    }
    /// Number of evaluations so far.
    pub fn calls(&self) -> u64 {
        self.calls.load(Ordering::Relaxed)
    }
    /// The wrapped evaluator.
    pub fn inner(&self) -> &F {
        &self.inner
    }
}

impl<F: ForceEval> ForceEval for CountingForces<F> {
    fn eval_forces(&self, t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        self.calls.fetch_add(1, Ordering::Relaxed);
        self.inner.eval_forces(t, pos, vel, out);
    }

    fn predict_velocity(&self) -> bool {
        self.inner.predict_velocity()
    }

    fn eval_forces_staged(
        &self,
        t: f64,
        pos: &mut [Vec2],
        vel: &mut [Vec2],
        out: &mut [Vec2],
        stages: &dyn Stages,
    ) -> bool {
        let done = self.inner.eval_forces_staged(t, pos, vel, out, stages);
        if done {
            self.calls.fetch_add(1, Ordering::Relaxed);
        }
        done
    }
}

/// A linear ramp-down of a field's strength: 1 until `start`, 0 after `end`, linear between.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    /// Start of the ramp-down, s.
    pub start: f64,
    /// End of the ramp-down, s.
    pub end: f64,
}

impl Ramp {
    /// Full strength for ever.
    pub const NONE: Ramp = Ramp {
        start: f64::INFINITY,
        end: f64::INFINITY,
    };

    /// Strength factor at time `t`.
    pub fn scale(&self, t: f64) -> f64 {
        if t <= self.start {
            1.0
        } else if t >= self.end {
            0.0
        } else {
            1.0 - (t - self.start) / (self.end - self.start)
        }
    }
}

/// A uniform acceleration field (gravity): force `m·g·s(t)` on every particle with a mass entry
/// (0 for those the field does not act on).
#[derive(Debug, Clone)]
pub struct UniformAcceleration {
    /// Acceleration, m/s².
    pub acceleration: Vec2,
    /// Masses of all particles, kg.
    pub mass: Vec<f64>,
    /// How the strength decays in time.
    pub ramp: Ramp,
}

impl ForceTerm for UniformAcceleration {
    fn name(&self) -> &str {
        "uniform acceleration"
    }
    fn accumulate(&self, t: f64, _pos: &[Vec2], _vel: &[Vec2], out: &mut [Vec2]) {
        let g = self.acceleration * self.ramp.scale(t);
        for (o, m) in out.iter_mut().zip(&self.mass) {
            *o += g * *m;
        }
    }
    /// Time-dependent field: no conserved potential is reported.
    fn potential_energy(&self, _pos: &[Vec2]) -> f64 {
        0.0
    }
    fn external(&self) -> bool {
        true
    }
    fn conservative(&self) -> bool {
        false
    }
    fn clone_box(&self) -> Box<dyn ForceTerm> {
        Box::new(self.clone())
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// Viscous damping `−c·s(t)·m·v`: a rate `c` in 1/s, so that all particles relax alike.
#[derive(Debug, Clone)]
pub struct ViscousDamping {
    /// Damping rate, 1/s.
    pub rate: f64,
    /// Masses, kg.
    pub mass: Vec<f64>,
    /// How the strength decays in time.
    pub ramp: Ramp,
}

impl ForceTerm for ViscousDamping {
    fn name(&self) -> &str {
        "viscous damping"
    }
    fn accumulate(&self, t: f64, _pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        let c = self.rate * self.ramp.scale(t);
        for ((o, v), m) in out.iter_mut().zip(vel).zip(&self.mass) {
            *o -= v * (c * m);
        }
    }
    fn potential_energy(&self, _pos: &[Vec2]) -> f64 {
        0.0
    }
    fn velocity_dependent(&self) -> bool {
        true
    }
    fn external(&self) -> bool {
        true
    }
    fn conservative(&self) -> bool {
        false
    }
    fn clone_box(&self) -> Box<dyn ForceTerm> {
        Box::new(self.clone())
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

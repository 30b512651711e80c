use crate::body::Shape;

/// Every error the framework reports. Fields name the offending value so that callers can
/// match on them and users see what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DemError {
    /// A scalar parameter is out of its allowed range or not finite.
    #[error("{field} = {value} is invalid: {allowed}")]
    InvalidParameter {
        /// Which field (e.g. `"material.poisson_ratio"`).
        field: String,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A vector (position, velocity, normal) has a non-finite component.
    #[error("{field} of particle {index} is not finite: ({x}, {y})")]
    NonFiniteVector {
        /// Which field.
        field: &'static str,
        /// Particle (or wall) index.
        index: usize,
        /// x component.
        x: f64,
        /// y component.
        y: f64,
    },
    /// A contact joins a particle to itself.
    #[error("contact {contact} joins particle {particle} to itself")]
    SelfContact {
        /// Index of the contact in its list.
        contact: usize,
        /// The particle.
        particle: usize,
    },
    /// The same pair appears twice (in one list or across lists).
    #[error("contact between particles {a} and {b} is listed twice")]
    DuplicateContact {
        /// First particle.
        a: usize,
        /// Second particle.
        b: usize,
    },
    /// A particle index beyond the number of particles.
    #[error("{field} refers to particle {index}, but there are only {count} particles")]
    IndexOutOfRange {
        /// Which field.
        field: &'static str,
        /// The index given.
        index: usize,
        /// Number of particles.
        count: usize,
    },
    /// A contact law was asked for parameters of a pair of shapes it does not describe.
    #[error("contact law {law} does not apply to a {a:?}-{b:?} pair")]
    IncompatibleShapes {
        /// The law's name.
        law: &'static str,
        /// Shape of the first body.
        a: Shape,
        /// Shape of the second body.
        b: Shape,
    },
    /// The state turned non-finite during a run.
    #[error("{quantity} of particle {particle} became non-finite at step {step} (t = {time:e} s)")]
    NonFiniteState {
        /// Step at which it was detected.
        step: u64,
        /// Simulated time.
        time: f64,
        /// The first offending particle.
        particle: usize,
        /// `"position"` or `"velocity"`, or `"force"` when the state is finite but the forces at it
        /// are not (found before an observer would be shown them).
        quantity: &'static str,
    },
    /// Total energy grew past the tolerance during a run.
    #[error(
        "energy grew by {relative_error:e} (relative, tolerance {tolerance:e}) at step {step} (t = {time:e} s); fastest particle {particle}"
    )]
    EnergyGrowth {
        /// Step at which it was detected.
        step: u64,
        /// Simulated time.
        time: f64,
        /// (E - E0) / E0.
        relative_error: f64,
        /// The tolerance in force.
        tolerance: f64,
        /// The particle with the largest speed at that step.
        particle: usize,
    },
    /// The run went unstable: the total energy of a conservative model changed (grew, or was lost)
    /// by more than the tolerance, or turned NaN. Raised
    /// instead of [`DemError::EnergyGrowth`] by [`crate::Simulation`], which knows the integrator
    /// and the step.
    #[error(
        "unstable run: integrator {integrator}, step {step} (t = {time:e} s, dt = {dt:e} s): energy changed by {energy_change:+e} (relative, tolerance ±{tolerance:e}), fastest particle {particle}; try dt <= {suggested_dt:e} s"
    )]
    Unstable {
        /// The integrator's name.
        integrator: &'static str,
        /// Step at which it was detected.
        step: u64,
        /// Simulated time, s.
        time: f64,
        /// The step in use, s.
        dt: f64,
        /// (E − E₀) / |E₀|, signed (NaN when the energy itself is not finite).
        energy_change: f64,
        /// The tolerance in force.
        tolerance: f64,
        /// The particle with the largest speed at that step.
        particle: usize,
        /// A step that should keep the growth inside the tolerance, s (see
        /// [`crate::suggested_dt`]).
        suggested_dt: f64,
    },
    /// [`crate::Simulation::energy_balance`] was asked of a model with a term that neither
    /// conserves energy nor reports what it dissipates.
    #[error(
        "no energy balance: the force term {term:?} neither conserves energy nor reports the power it dissipates (ForceTerm::conservative / dissipative), so its work is unknown"
    )]
    NoEnergyBalance {
        /// The first such term's name.
        term: String,
    },
    /// [`crate::SystemBuilder::add_striker`] would place the striker overlapping a particle other
    /// than its target, with which it has no contact.
    #[error(
        "the striker would overlap particle {particle} by {overlap:e} m, and only its target {target} is paired with it; choose another direction or target, or a gap"
    )]
    StrikerOverlap {
        /// The particle it would overlap.
        particle: usize,
        /// The overlap, m.
        overlap: f64,
        /// The striker's target.
        target: usize,
    },
    /// Two particles overlap although no contact term lists their pair, so nothing pushes them
    /// apart: found by the overlap guard of [`crate::Simulation`] ([`crate::Checks::overlap_guard`]).
    #[error(
        "particles {a} and {b} overlap by {overlap:e} m at t = {time:e} s (step {step}), but no contact term lists their pair, so no force acts between them: list the pair, find contacts with a neighbour search (NeighbourContacts), or turn the overlap guard off (Checks::overlap_guard) if that is meant"
    )]
    UnlistedOverlap {
        /// The smaller particle index.
        a: usize,
        /// The larger particle index.
        b: usize,
        /// Sum of the radii minus the centre distance, m (> 0).
        overlap: f64,
        /// Simulated time, s.
        time: f64,
        /// Step at which it was found.
        step: u64,
    },
    /// A neighbour search was given a law that pulls at negative overlaps: a searched pair's
    /// force would switch on and off at the edge of the search.
    #[error(
        "a neighbour search needs a law that only pushes, and {law} does not (Contact::compressive_only is false): wrap it in a tension cut-off"
    )]
    NotCompressive {
        /// The law's name.
        law: &'static str,
    },
    /// The automatic time step met contacts whose law gives no binary-collision scale
    /// ([`crate::Contact::impact_scale`] or [`crate::ForceTerm::impact_scales`] not
    /// implemented).
    #[error(
        "the automatic time step cannot use the contacts of {term}: its law gives no impact time scale (implement Contact::impact_scale, or choose dt yourself)"
    )]
    NoTimeScale {
        /// The law's or the force term's name.
        term: String,
    },
    /// A Hessian was asked of a model with a term that couples particles but cannot linearise
    /// itself ([`crate::ForceTerm::add_hessian`] not implemented).
    #[error(
        "cannot linearise the force term {term}: it gives no Hessian (implement ForceTerm::add_hessian)"
    )]
    NoLinearisation {
        /// The force term's name.
        term: String,
    },
    /// A static equilibrium ([`crate::statics::solve`]) was not reached to its tolerance.
    #[error(
        "no static equilibrium: the largest net force is still {residual} N after {steps} Newton steps ({reason})"
    )]
    NoEquilibrium {
        /// The largest net force on a particle or wall reached, N.
        residual: f64,
        /// Newton steps taken.
        steps: usize,
        /// Why the solver stopped.
        reason: &'static str,
    },
}

impl DemError {
    /// Shorthand for [`DemError::InvalidParameter`].
    pub fn invalid(field: impl Into<String>, value: f64, allowed: &'static str) -> Self {
        DemError::InvalidParameter {
            field: field.into(),
            value,
            allowed,
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn require_positive(field: &str, value: f64) -> crate::Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(DemError::invalid(field, value, "must be finite and > 0"))
    }
}

/// A [`DemError`] for a program's `main`: `fn main() -> Result<(), Report>` shows a failure by
/// its message and exits with status 1.
///
/// `main` returning `Result<(), DemError>` would print the error's `Debug` form (the variant
/// and its fields, e.g. `Error: InvalidParameter { field: "dt", … }`); `Report`'s `Debug` is the
/// `Display` message instead (`Error: dt = -1 is invalid: must be finite and > 0 s`). `?`
/// converts a [`DemError`] into it.
///
/// ```
/// use dem_core::{DemError, ForceModel, Report, Simulation, SystemBuilder};
/// use std::process::ExitCode;
///
/// # #[derive(Debug, Clone)] struct Euler;
/// # impl dem_core::Integrator for Euler {
/// #     fn name(&self) -> &'static str { "euler" }
/// #     fn order(&self) -> u32 { 1 }
/// #     fn evaluations_per_step(&self) -> u32 { 1 }
/// #     fn step<F: dem_core::ForceEval + ?Sized>(&mut self, _: &F, _: &mut dem_core::State, _: f64) {}
/// #     fn current_forces<F: dem_core::ForceEval + ?Sized>(&mut self, _: &F, _: &dem_core::State) -> &[dem_core::Vec2] { &[] }
/// #     fn invalidate(&mut self) {}
/// # }
/// fn run() -> Result<(), DemError> {
///     let (state, model) = SystemBuilder::new().build();
///     Simulation::new(state, model, Euler, -1.0)?; // a negative step: refused
///     Ok(())
/// }
///
/// // In a program: `fn main() -> Result<(), Report> { run()?; Ok(()) }`.
/// let shown = format!("{:?}", Report::from(run().unwrap_err()));
/// assert_eq!(shown, "dt = -1 is invalid: must be finite and > 0 s");
/// // Or, to choose the exit status yourself:
/// let code = match run() {
///     Ok(()) => ExitCode::SUCCESS,
///     Err(e) => {
///         eprintln!("error: {e}");
///         ExitCode::FAILURE
///     }
/// };
/// # let _ = (code, ForceModel::new());
/// ```
pub struct Report(pub DemError);

impl From<DemError> for Report {
    fn from(e: DemError) -> Self {
        Report(e)
    }
}

impl std::fmt::Debug for Report {
    /// The error's message (what `main` prints after `Error: `).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Display::fmt(&self.0, f)
    }
}

impl std::fmt::Display for Report {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Display::fmt(&self.0, f)
    }
}

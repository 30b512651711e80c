//! # dem-contacts
//!
//! [`dem_core::Contact`] plug-ins for granular crystals:
//!
//! * [`HertzSphereSphere`]: `F = k δ^{3/2}`, `k = (4/3) E* √(R₁R₂/(R₁+R₂))` (Leonard et al. eq. 1);
//! * [`HertzSphereCylinder`]: elliptic Hertz contact of a sphere on the curved surface of a cylinder
//!   whose axis is perpendicular to the plane (eq. 2), eccentricity solved from the curvature ratio;
//! * [`HertzSphereWall`]: a sphere on a flat wall, `k = (4/3) E* √R`;
//! * [`Hertz`]: picks one of the three by the shapes of the two bodies;
//! * [`LinearSpring`]: `F = k δ` (exact solutions for integrator tests);
//! * [`TensionCutoff`]: wraps any law so that it only pushes (zero force and energy for `δ ≤ 0`);
//! * [`PowerLaw`]: `F = k δ^n`, `k` one constant or from the moduli and radii, its binary
//!   collision (the automatic step) from its own scaled collision;
//! * [`Damped`]: an elastic power law ([`PowerLawScaling`]: Hertz, the linear spring, the power
//!   law) with a normal dashpot, [`Tsuji`] (given by its restitution coefficient, calibrated for
//!   the law's exponent) or [`KuwabaraKono`] (viscoelastic, given by its damping time), the total
//!   clamped so that it never pulls;
//! * [`FloatLaw`] and the kernels of [`kernel`]: every law's force, energy and stiffness generic
//!   over the float type ([`Real`]: `f64`, `f32`), the f64 [`dem_core::Contact`] impls included;
//! * [`DisplacementContacts`]: a contact list evaluated in f32 from displacements relative to
//!   reference sites (a [`dem_core::ForceTerm`] replacing a [`dem_core::ContactList`]).
//!
//! Every law here gives its binary collision at an impact speed ([`dem_core::Contact::impact_scale`];
//! for Hertz, [`hertz_impact`]), so that a model built with them has an automatic time step
//! ([`dem_core::ForceModel::time_scales`], [`dem_core::SystemBuilder::time_scales`]).
//!
//! All Hertz laws share one kernel, [`HertzParams`] with a per-contact `k` computed at assembly.
//! Without the cut-off a Hertz law is extended to negative overlaps as the odd function
//! `F = k δ |δ|^{1/2}` with `U = (2/5) k |δ|^{5/2}` (a smooth "bonded" law, still `F = dU/dδ`);
//! physical granular contacts use `TensionCutoff<Hertz…>`.
#![warn(missing_docs)]

mod damped;
mod displacement;
mod fit;
mod hertz;
pub mod kernel;
mod linear;
mod power_law;
mod stiffness;

pub use damped::{
    Damped, DampedParams, Dashpot, HERTZ_EXPONENT, KuwabaraKono, PowerLawScaling, SCALED_STEP,
    ScaledCollision, Tsuji, kuwabara_kono_beta, kuwabara_kono_restitution,
    kuwabara_kono_restitution_for, scaled_collision, scaled_power_collision, tsuji_alpha,
    tsuji_alpha_for, tsuji_restitution, tsuji_restitution_for, tsuji_shape_exponent,
};
pub use displacement::DisplacementContacts;
pub use fit::{
    FIT_TOLERANCE, MAX_SCALED_CONSTANT, kuwabara_kono_damping_time, scaled_constant_for,
    tsuji_alpha_fit,
};
pub use kernel::{FloatLaw, Real};
pub use power_law::{PowerLaw, PowerLawParams};

pub use hertz::{
    HERTZ_CONTACT_TIME, Hertz, HertzParams, HertzSphereCylinder, HertzSphereSphere,
    HertzSphereWall, hertz_impact,
};
pub use linear::{LinearSpring, TensionCutoff};
pub use stiffness::{
    EllipticError, k_sphere_cylinder, k_sphere_flat, k_sphere_sphere, sphere_cylinder_eccentricity,
};

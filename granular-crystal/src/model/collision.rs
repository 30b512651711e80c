//! A binary head-on collision (`granular-crystal collision`): two spheres, one contact law
//! (elastic, or damped, see [`crate::model::damping`]).
use crate::model::damping::Damping;
use crate::model::error::{AppResult, positive};
use dem_core::Material;

/// The collision: sphere `a` of `material_a` against sphere `b`, both of `radius`, meeting at
/// relative speed `speed`.
#[derive(Debug, Clone)]
pub struct CollisionSpec {
    /// Material names (for the summary), a then b.
    pub names: [String; 2],
    /// Materials, a then b.
    pub materials: [Material; 2],
    /// Sphere radius, m.
    pub radius: f64,
    /// Relative approach speed, m/s.
    pub speed: f64,
    /// Contact damping (none: elastic).
    pub damping: Option<Damping>,
}

/// Steps per elastic contact time: the collision is cheap, and at `t_c/2000` the measured
/// restitution of a Tsuji contact is `e` to about 3e-5 (the error falls as `dt^{1.2}` from
/// 1.1e-3 at `t_c/100`: `tests/tests/dissipation.rs`).
pub const STEPS_PER_CONTACT: f64 = 2000.0;

impl CollisionSpec {
    /// The physical sense of the collision ([`crate::model::sense`]): warnings on the radius and
    /// speed, or the refusal of a speed at which the pair would overlap beyond Hertz's
    /// small-strain range (the spheres would pass through each other long before).
    pub fn review(&self) -> AppResult<Vec<String>> {
        use crate::model::error::AppError;
        use crate::model::sense::{ContactKind, review};
        let body = |m| dem_core::Body::sphere(self.radius, m).map_err(AppError::Model);
        let kinds = [ContactKind {
            name: "sphere-sphere",
            a: body(self.materials[0])?,
            b: body(self.materials[1])?,
        }];
        review(
            ["--radius", "--speed"],
            self.radius,
            self.speed,
            &[],
            &kinds,
        )
    }

    /// Validates the numbers (with the flags' names).
    pub fn validate(&self) -> AppResult<()> {
        positive("--speed", self.speed, "m/s")?;
        positive("--radius", self.radius, "m")?;
        Ok(())
    }
}

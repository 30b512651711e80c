//! A binary head-on collision (`granular-crystal collision`): a sphere against a sphere, an
//! intruder cylinder or a wall, under the Hertz law the crystal gives that contact (elastic, or
//! damped, see [`crate::model::damping`]); and the inverse, the damping constants that make a
//! pair rebound with a given restitution at a given speed ([`fit_restitution`]).
use crate::model::damping::Damping;
use crate::model::error::{AppError, AppResult, num, positive};
use dem_core::{Body, Contact, Material};

/// Which contact of a crystal the collision is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Geometry {
    /// Two spheres of one radius (`k` of two spheres).
    SphereSphere,
    /// A sphere on an intruder: a cylinder of radius `(√2 − 1) r` and height `2r` with its axis
    /// perpendicular to the approach, under the elliptic Hertz law of the crystal.
    SphereCylinder,
    /// A sphere on a fixed flat wall (`k = (4/3) E* √r`, infinite wall mass), as the box's walls.
    SphereWall,
}

/// The geometries by name, for messages.
pub const GEOMETRIES: &str = "sphere-sphere, sphere-cylinder, sphere-wall";

impl Geometry {
    /// The geometry named `name` (`field` names the flag in the error).
    pub fn parse(field: &str, name: &str) -> AppResult<Geometry> {
        match name {
            "sphere-sphere" => Ok(Geometry::SphereSphere),
            "sphere-cylinder" => Ok(Geometry::SphereCylinder),
            "sphere-wall" => Ok(Geometry::SphereWall),
            other => Err(AppError::invalid(field, other, GEOMETRIES)),
        }
    }

    /// Its name.
    pub fn name(&self) -> &'static str {
        match self {
            Geometry::SphereSphere => "sphere-sphere",
            Geometry::SphereCylinder => "sphere-cylinder",
            Geometry::SphereWall => "sphere-wall",
        }
    }

    /// The two bodies: a sphere of `radius` and `a`, then the other body of `b` (a sphere of
    /// `radius`, the crystal's intruder for spheres of `radius`, or a wall).
    pub fn bodies(&self, radius: f64, a: Material, b: Material) -> AppResult<[Body; 2]> {
        let m = AppError::Model;
        let other = match self {
            Geometry::SphereSphere => Body::sphere(radius, b),
            Geometry::SphereCylinder => Body::cylinder(
                crate::model::realization::intruder_radius(radius),
                2.0 * radius,
                b,
            ),
            Geometry::SphereWall => Body::wall(b),
        };
        Ok([Body::sphere(radius, a).map_err(m)?, other.map_err(m)?])
    }
}

/// The collision: a sphere of `radius` and material a against the body of `geometry` of
/// material b, meeting at relative speed `speed`.
#[derive(Debug, Clone)]
pub struct CollisionSpec {
    /// Material names (for the summary), a then b.
    pub names: [String; 2],
    /// Materials, a then b.
    pub materials: [Material; 2],
    /// The contact.
    pub geometry: Geometry,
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
    /// The two bodies ([`Geometry::bodies`]).
    pub fn bodies(&self) -> AppResult<[Body; 2]> {
        self.geometry
            .bodies(self.radius, self.materials[0], self.materials[1])
    }

    /// The physical sense of the collision ([`crate::model::sense`]): warnings on the radius and
    /// speed, or the refusal of a speed at which the pair would overlap beyond Hertz's
    /// small-strain range (the bodies would pass through each other long before).
    pub fn review(&self) -> AppResult<Vec<String>> {
        self.review_as("--speed")
    }

    /// [`CollisionSpec::review`] naming the speed `speed_field` (`--speeds` for a list).
    pub fn review_as(&self, speed_field: &str) -> AppResult<Vec<String>> {
        use crate::model::sense::{ContactKind, review};
        let [a, b] = self.bodies()?;
        let kinds = [ContactKind {
            name: self.geometry.name(),
            a,
            b,
        }];
        review(
            ["--radius", speed_field],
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

/// The fit's tolerance on the restitution ([`dem_contacts::FIT_TOLERANCE`]).
pub const FIT_TOLERANCE: f64 = dem_contacts::FIT_TOLERANCE;

/// The damping constants of a pair fitted to "restitution `e` at speed `v`"
/// ([`fit_restitution`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestitutionFit {
    /// The restitution asked for.
    pub restitution: f64,
    /// The speed it was asked at, m/s.
    pub speed: f64,
    /// Kuwabara–Kono's damping time `A`, s, that rebounds with `e` at `v` (and with more at
    /// lower speeds, less at higher).
    pub damping_time_s: f64,
    /// Kuwabara–Kono's scaled constant `β = (3/2) A (k/m*)^{2/5} v^{1/5}` at `v`.
    pub beta: f64,
    /// Tsuji's `α` that rebounds with `e` at every speed.
    pub tsuji_alpha: f64,
    /// The pair's Hertz constant, N/m^{3/2}.
    pub k: f64,
    /// The pair's reduced mass, kg (a wall's mass is infinite: the sphere's).
    pub reduced_mass: f64,
}

impl RestitutionFit {
    /// The fitted Kuwabara–Kono damping.
    pub fn kuwabara_kono(&self) -> AppResult<Damping> {
        dem_contacts::KuwabaraKono::new(self.damping_time_s)
            .map(Damping::KuwabaraKono)
            .map_err(AppError::Model)
    }

    /// For `summary.json`.
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "restitution": self.restitution,
            "at_speed_m_s": self.speed,
            "kuwabara_kono_damping_time_s": self.damping_time_s,
            "kuwabara_kono_beta": self.beta,
            "tsuji_alpha": self.tsuji_alpha,
            "k_n_per_m1_5": self.k,
            "reduced_mass_kg": self.reduced_mass,
            "method": "root of the scaled damped Hertz collision's restitution in its one constant (beta = 1.5 A (k/m*)^0.4 v^0.2 for Kuwabara-Kono, alpha for Tsuji): bracket by doubling, bisection",
            "tolerance": format!("|e(fit) - e| < {:e} on the scaled collision (RK4, converged to 1e-12); the DEM collision at dt = t_c/2000 measures it to about 1e-4", dem_contacts::FIT_TOLERANCE),
        })
    }
}

/// The damping constants that make bodies `a` and `b` (a sphere, and a sphere, a cylinder or a
/// wall: the Hertz law of the crystal is chosen by their shapes) rebound with restitution `e`
/// at relative normal speed `v`: Kuwabara–Kono's damping time and Tsuji's `α`, to
/// [`dem_contacts::FIT_TOLERANCE`] in `e` on the law's own scaled collision (see
/// [`dem_contacts::kuwabara_kono_damping_time`]). `fields` name `e` and `v` in errors (e.g.
/// `["--fit-restitution", "--at-speed"]`, or a scene's `damping.pair[2].restitution`): `e`
/// outside (0, 1], `v` not finite and > 0, or a restitution no constant reaches are refused.
pub fn fit_restitution(
    a: &Body,
    b: &Body,
    e: f64,
    v: f64,
    fields: [&str; 2],
) -> AppResult<RestitutionFit> {
    if !(e > 0.0 && e <= 1.0) {
        return Err(AppError::invalid(fields[0], num(e), "a number in (0, 1]"));
    }
    let v = positive(fields[1], v, "m/s")?;
    let law = dem_contacts::Hertz;
    let k = law.pair_params(a, b).map_err(AppError::Model)?.k;
    let reduced_mass = dem_core::reduced_mass(a.mass, b.mass);
    let n = dem_contacts::HERTZ_EXPONENT;
    let no_bracket = || {
        AppError::invalid(
            fields[0],
            num(e),
            format!(
                "a restitution the damped Hertz collision reaches with a scaled constant up to \
                 {:e} (no bracket below it: the collision would be overdamped)",
                dem_contacts::MAX_SCALED_CONSTANT
            ),
        )
    };
    let damping_time_s = dem_contacts::kuwabara_kono_damping_time(e, n, k, reduced_mass, v)
        .ok_or_else(no_bracket)?;
    let tsuji_alpha = dem_contacts::tsuji_alpha_fit(e, n).ok_or_else(no_bracket)?;
    Ok(RestitutionFit {
        restitution: e,
        speed: v,
        damping_time_s,
        beta: dem_contacts::kuwabara_kono_beta(damping_time_s, k, reduced_mass, v),
        tsuji_alpha,
        k,
        reduced_mass,
    })
}

/// What `collision`'s flags name: the pair, before the speeds.
#[derive(Debug, Clone, Default)]
pub struct PairChoice<'a> {
    /// A crystal's scene (`--scene`): its materials (built-in and its own), radius and damping.
    pub scene: Option<&'a crate::model::scene::Scene>,
    /// Material of the sphere (default: the scene's sphere material).
    pub material: Option<&'a str>,
    /// Material of the other body (default: the first's; with a scene, the scene's material of
    /// that body: sphere, cylinder, or the box's walls).
    pub material_b: Option<&'a str>,
    /// The contact.
    pub geometry: Option<Geometry>,
    /// Sphere radius, m (default: the scene's, or the paper's 9.525 mm).
    pub radius: Option<f64>,
    /// The damping of the flags, when any was given (it replaces the scene's).
    pub damping: Option<Option<Damping>>,
}

/// The paper's sphere radius, m (19.05 mm diameter).
pub const PAPER_RADIUS: f64 = 19.05e-3 / 2.0;

impl PairChoice<'_> {
    /// The collision of this pair at `speed` (the first of the list; [`CollisionSpec::speed`]
    /// is set per run). Unknown material names are refused naming the table's names (the
    /// built-ins and the scene's own).
    pub fn spec(&self, speed: f64) -> AppResult<CollisionSpec> {
        use crate::model::materials::MaterialTable;
        let geometry = self.geometry.unwrap_or(Geometry::SphereSphere);
        let resolved = self.scene.map(|s| s.resolve()).transpose()?;
        let table = match self.scene {
            Some(s) => MaterialTable::new(&s.materials)?,
            None => MaterialTable::default(),
        };
        let scene_names = resolved.as_ref().map(|r| {
            let n = &r.material_names;
            let b = match geometry {
                Geometry::SphereSphere => n.sphere.clone(),
                Geometry::SphereCylinder => n.cylinder.clone(),
                Geometry::SphereWall => n.wall.clone().unwrap_or_else(|| n.sphere.clone()),
            };
            (n.sphere.clone(), b)
        });
        let a = match (self.material, &scene_names) {
            (Some(m), _) => m.to_string(),
            (None, Some((s, _))) => s.clone(),
            (None, None) => {
                return Err(AppError::invalid(
                    "--material",
                    "(missing)",
                    format!(
                        "a material name ({}), or --scene FILE",
                        crate::model::materials::builtin_names()
                    ),
                ));
            }
        };
        let b = match (self.material_b, &scene_names) {
            (Some(m), _) => m.to_string(),
            (None, Some((_, b))) if self.material.is_none() => b.clone(),
            _ => a.clone(),
        };
        let materials = [table.get("--material", &a)?, table.get("--material-b", &b)?];
        let radius = match (self.radius, &resolved) {
            (Some(r), _) => positive("--radius", r, "m")?,
            (None, Some(r)) => r.radius,
            (None, None) => PAPER_RADIUS,
        };
        let names = [table.canonical_name(&a), table.canonical_name(&b)];
        let damping = match (self.damping, &resolved) {
            (Some(d), _) => d,
            // The scene's table by its precedence, for this pair as this geometry's kind.
            (None, Some(r)) => {
                use crate::model::damping::{ContactClass, Kind};
                let kind = match geometry {
                    Geometry::SphereSphere => Kind::SphereSphere,
                    Geometry::SphereCylinder => Kind::SphereCylinder,
                    Geometry::SphereWall => Kind::Wall,
                };
                r.damping
                    .for_class(&ContactClass::new(kind, &names[0], &names[1]))
            }
            (None, None) => None,
        };
        Ok(CollisionSpec {
            names,
            materials,
            geometry,
            radius,
            speed,
            damping,
        })
    }
}

/// The restitution of bodies `a` and `b` meeting at `v` under `damping`: none 1, Tsuji the
/// restitution it was made for (at every speed), Kuwabara–Kono from the damped Hertz law's
/// scaled collision ([`dem_contacts::kuwabara_kono_restitution`]): what "e at v" of a damping
/// time is.
pub fn law_restitution(a: &Body, b: &Body, damping: Option<Damping>, v: f64) -> AppResult<f64> {
    let k = dem_contacts::Hertz
        .pair_params(a, b)
        .map_err(AppError::Model)?
        .k;
    let mu = dem_core::reduced_mass(a.mass, b.mass);
    Ok(match damping {
        None => 1.0,
        Some(Damping::Tsuji(t)) => t.restitution(),
        Some(Damping::KuwabaraKono(kk)) => {
            dem_contacts::kuwabara_kono_restitution(kk.damping_time(), k, mu, v)
        }
    })
}

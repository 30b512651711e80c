//! The extended crystal of Figs. 2–3 as a scene: `N × N` spheres and the `(N − 1)²` cylindrical
//! intruders, free boundaries, four excited spheres around the central cylinder. Its geometry,
//! intruders and stopping rule are described in [`crate::run::extended`], which runs it.
use crate::model::error::{AppError, AppResult, num, positive};
use crate::model::materials::MaterialTable;
use crate::model::ratios::Ratios;
use crate::model::scene::{SYSTEMS, Scene, system_names};
use dem_core::{Material, Vec2};
use dem_lattices::CenteredSquare;

/// Default size `N` (spheres per side): 70 × 70 spheres + 69 × 69 cylinders = 9,661 particles, the
/// paper's "about 10 000".
pub const DEFAULT_SIZE: usize = 70;
/// Default speed of the four excited spheres, m/s (the LAMMPS peer's `in.perf`).
pub const DEFAULT_SPEED: f64 = 0.5;
/// Sphere radius, m (19.05 mm diameter, as in the experiments).
pub const SPHERE_RADIUS: f64 = 19.05e-3 / 2.0;
/// Time between force-field snapshots of an automatically stopped run, s. About a tenth of the
/// time a steel-chain pulse needs to cross one sphere (19 mm at ~ 500 m/s), so the front moves by
/// well under one particle between snapshots.
pub const SNAPSHOT_EVERY_S: f64 = 5e-6;
/// Outer fraction of the half-width that counts as the boundary region.
pub const BOUNDARY_FRACTION: f64 = 0.2;
/// The boundary region is at least this many sphere layers deep (small test lattices).
pub const BOUNDARY_MIN_LAYERS: usize = 2;
/// Hard cap on the simulated time of an automatically stopped run, s: ten times the time a pulse at
/// the slowest wave speed of the map's corners (~ 100 m/s) needs to cross a 70-lattice.
pub const T_CAP_S: f64 = 0.02;
/// The striker speed at which a scene's materials are resolved for the extended crystal, m/s:
/// a plausible one, far below any speed that strains a contact beyond Hertz.
const PROBE_SPEED: f64 = 1e-3;
/// Largest size accepted (a 1000 × 1000 crystal already has two million particles).
pub const MAX_SIZE: usize = 1000;

/// Direction of the four excited spheres' initial velocities.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Radially outward, along the diagonals (away from the central cylinder): the default.
    Outward,
    /// Radially inward (towards the central cylinder).
    Inward,
    /// Along ±x, away from the centre (a push along the lattice rows).
    AxisX,
    /// Along ±y, away from the centre.
    AxisY,
}

impl Direction {
    /// Parses `outward`, `inward`, `x` or `y`.
    pub fn parse(field: &str, s: &str) -> AppResult<Self> {
        match s {
            "outward" => Ok(Direction::Outward),
            "inward" => Ok(Direction::Inward),
            "x" => Ok(Direction::AxisX),
            "y" => Ok(Direction::AxisY),
            _ => Err(AppError::invalid(field, s, "outward, inward, x, y")),
        }
    }
    /// The name as parsed.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Outward => "outward",
            Direction::Inward => "inward",
            Direction::AxisX => "x",
            Direction::AxisY => "y",
        }
    }
    /// Velocity of a sphere whose centre is in the quadrant of signs `(sx, sy)` (each ±1).
    /// The velocity of an excited sphere in the quadrant of signs `(sx, sy)`.
    pub fn velocity(self, speed: f64, sx: f64, sy: f64) -> Vec2 {
        let d = speed / std::f64::consts::SQRT_2;
        match self {
            Direction::Outward => Vec2::new(sx * d, sy * d),
            Direction::Inward => Vec2::new(-sx * d, -sy * d),
            Direction::AxisX => Vec2::new(sx * speed, 0.0),
            Direction::AxisY => Vec2::new(0.0, sy * speed),
        }
    }
}

/// An extended-crystal scene, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtendedScene {
    /// Name for messages and summaries (the system, or `m<mass>-k<stiffness>`).
    pub name: String,
    /// Spheres per side, even, ≥ 4.
    pub size: usize,
    /// Sphere radius, m.
    pub radius: f64,
    /// Sphere material name.
    pub sphere_name: String,
    /// Sphere material.
    pub sphere: Material,
    /// Intruder material (named, or derived from the ratios).
    pub cylinder: Material,
    /// `m_c/m_s`.
    pub mass_ratio: f64,
    /// `E_c/E_s`.
    pub stiffness_ratio: f64,
    /// Speed of the four excited spheres, m/s.
    pub speed: f64,
    /// Their direction.
    pub direction: Direction,
    /// Time step, s (`None`: automatic).
    pub dt: Option<f64>,
    /// The accuracy asked for, if any ([`crate::model::accuracy_rule`]; none: the automatic step).
    pub accuracy: Option<f64>,
    /// Exactly this many steps (`None`: stop when the front reaches the boundary region).
    pub steps: Option<u64>,
    /// Simulate only the rings the wave has reached ([`crate::run::active`]); `false`: the whole
    /// crystal every step.
    pub active_set: bool,
    /// Contact damping (none: elastic). The active set is elastic only: a damped run steps
    /// the whole crystal.
    pub damping: crate::model::damping::DampingTable,
    /// Implausible values of the scene file it came from (its materials, its sphere radius;
    /// [`crate::model::sense`]); the speed's are added by [`ExtendedScene::review`].
    pub warnings: Vec<String>,
}

/// A scene resolved for its materials and sizes only: the striker is the crystal's, not the
/// extended crystal's (four spheres are excited at `--speed`), so a scene without its speed
/// resolves as well.
fn resolve_materials(scene: &Scene) -> AppResult<crate::model::scene::Resolved> {
    let mut probe = scene.clone();
    // The crystal's striker is not the extended crystal's excitation (checked at its own
    // `--speed` by `ExtendedScene::review`): probe at a speed that raises nothing.
    probe.excitation.striker_velocity = Some(PROBE_SPEED);
    // Nor is a force history (read only by crystal runs).
    probe.excitation.kind = None;
    probe.excitation.file = None;
    probe.resolve()
}

/// The pair of a crystal's scene (materials, sphere radius, damping), without what only the
/// 20 × 20 crystal uses: its `[disorder]`, `[settling]`, box and `[run]` table (the extended
/// crystal runs ideal, free, velocity Verlet at its automatic step).
pub fn pair_of(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.disorder = None;
    s.settling = None;
    s.boundaries = Default::default();
    s.run = Default::default();
    s
}

/// The map coordinates of a crystal's scene file (any scene that resolves: disorder and
/// boundaries do not change the pair).
pub fn scene_ratios(scene: &Scene) -> AppResult<Ratios> {
    let r = resolve_materials(scene)?;
    Ok(Ratios::of(&r.sphere, &r.cylinder, r.radius))
}

/// Checks an extended-crystal size: even, 4..=[`MAX_SIZE`].
pub fn check_size(field: &str, n: usize) -> AppResult<usize> {
    if n < 4 || !n.is_multiple_of(2) || n > MAX_SIZE {
        return Err(AppError::invalid(
            field,
            n,
            format!("an even integer in 4..={MAX_SIZE} (one cylinder at the centre)"),
        ));
    }
    Ok(n)
}

/// Checks a ratio: finite and > 0.
pub fn check_ratio(field: &str, v: f64) -> AppResult<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(AppError::invalid(field, num(v), "a finite number > 0"))
    }
}

use crate::model::ratios::volumes;

impl ExtendedScene {
    /// A scene of one of the paper's four systems.
    pub fn for_system(system: &str, size: usize) -> AppResult<Self> {
        let (name, s, c) = SYSTEMS
            .iter()
            .find(|s| s.0 == system)
            .ok_or_else(|| AppError::invalid("--system", system, system_names()))?;
        let table = MaterialTable::default();
        let sphere = table.get("--system", s)?;
        let cylinder = table.get("--system", c)?;
        let (vs, vc) = volumes(SPHERE_RADIUS);
        Ok(ExtendedScene {
            name: name.to_string(),
            size: check_size("--size", size)?,
            radius: SPHERE_RADIUS,
            sphere_name: s.to_string(),
            sphere,
            cylinder,
            mass_ratio: cylinder.density * vc / (sphere.density * vs),
            stiffness_ratio: cylinder.youngs_modulus / sphere.youngs_modulus,
            speed: DEFAULT_SPEED,
            direction: Direction::Outward,
            dt: None,
            accuracy: None,
            steps: None,
            active_set: true,
            damping: Default::default(),
            warnings: Vec::new(),
        })
    }

    /// A scene with intruders of the given ratios to the sphere material `sphere_name`;
    /// `poisson` is the intruders' Poisson ratio (default: the sphere's).
    pub fn for_ratios(
        sphere_name: &str,
        mass_ratio: f64,
        stiffness_ratio: f64,
        poisson: Option<f64>,
        size: usize,
    ) -> AppResult<Self> {
        let table = MaterialTable::default();
        let sphere = table.get("--sphere-material", sphere_name)?;
        Self::for_ratios_of(
            &table.canonical_name(sphere_name),
            sphere,
            mass_ratio,
            stiffness_ratio,
            poisson,
            size,
        )
    }

    /// As [`ExtendedScene::for_ratios`], for a sphere material given by its numbers (a user's
    /// `[materials]` entry), named `sphere_name`.
    pub fn for_ratios_of(
        sphere_name: &str,
        sphere: Material,
        mass_ratio: f64,
        stiffness_ratio: f64,
        poisson: Option<f64>,
        size: usize,
    ) -> AppResult<Self> {
        let mass_ratio = check_ratio("--mass-ratio", mass_ratio)?;
        let stiffness_ratio = check_ratio("--stiffness-ratio", stiffness_ratio)?;
        let nu = poisson.unwrap_or(sphere.poisson_ratio);
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(AppError::invalid(
                "--intruder-poisson",
                num(nu),
                "a number in (-1, 0.5)",
            ));
        }
        let (vs, vc) = volumes(SPHERE_RADIUS);
        let density = mass_ratio * sphere.density * vs / vc;
        let cylinder = Material::new(density, stiffness_ratio * sphere.youngs_modulus, nu)
            .map_err(AppError::Model)?;
        Ok(ExtendedScene {
            name: format!("m{mass_ratio}-k{stiffness_ratio}"),
            size: check_size("--size", size)?,
            radius: SPHERE_RADIUS,
            sphere_name: sphere_name.to_string(),
            sphere,
            cylinder,
            mass_ratio,
            stiffness_ratio,
            speed: DEFAULT_SPEED,
            direction: Direction::Outward,
            dt: None,
            accuracy: None,
            steps: None,
            active_set: true,
            damping: Default::default(),
            warnings: Vec::new(),
        })
    }

    /// The extended crystal of a crystal's scene file: its materials (built-in or `[materials]`),
    /// sphere radius, damping and fixed step; `size` spheres per side (the scene's `nx`, `ny`
    /// are the crystal's, not this one's). A scene this crystal cannot run is refused, naming
    /// the field: `[disorder]` or `[settling]` (the extended crystal is ideal and free), a box,
    /// no intruders, an integrator other than verlet, f32 forces, a fixed `run.t_end` (the run
    /// stops when the front reaches the boundary region, or after `--steps`).
    pub fn from_scene(scene: &Scene, size: usize) -> AppResult<Self> {
        let refuse = |field: &str, value: &str, allowed: &str| {
            Err(AppError::invalid(
                field,
                value,
                format!(
                    "{allowed} (the extended crystal of Figs. 2-3 runs ideal, free, elastic-or-damped Verlet)"
                ),
            ))
        };
        if scene.disorder.is_some() {
            return refuse(
                "disorder",
                "[disorder]",
                "no [disorder] section; run the scene with `run` or `ensemble`",
            );
        }
        if scene.settling.is_some() {
            return refuse("settling", "[settling]", "no [settling] section");
        }
        if scene.boundaries.kind != "free" {
            return refuse("boundaries.kind", &scene.boundaries.kind, "free");
        }
        if !scene.lattice.intruders {
            return refuse("lattice.intruders", "false", "true");
        }
        if scene.run.integrator != "verlet" {
            return refuse("run.integrator", &scene.run.integrator, "verlet");
        }
        if scene.run.precision != "f64" {
            return refuse("run.precision", &scene.run.precision, "f64");
        }
        if let Some(t) = scene.run.t_end {
            return refuse("run.t_end", &num(t), "no fixed end time (use --steps)");
        }
        let r = resolve_materials(scene)?;
        let ratios = Ratios::of(&r.sphere, &r.cylinder, r.radius);
        let table = MaterialTable::new(&scene.materials)?;
        Ok(ExtendedScene {
            name: scene.name.clone(),
            size: check_size("--size", size)?,
            radius: r.radius,
            sphere_name: table.canonical_name(&scene.lattice.sphere_material),
            sphere: r.sphere,
            cylinder: r.cylinder,
            mass_ratio: ratios.mass_ratio,
            stiffness_ratio: ratios.stiffness_ratio,
            speed: DEFAULT_SPEED,
            direction: Direction::Outward,
            dt: r.dt,
            accuracy: r.accuracy,
            steps: None,
            active_set: true,
            damping: r.damping,
            warnings: r.warnings,
        })
    }

    /// Sets the excitation (speed checked > 0).
    pub fn with_excitation(mut self, speed: f64, direction: Direction) -> AppResult<Self> {
        self.speed = positive("--speed", speed, "m/s")?;
        self.direction = direction;
        Ok(self)
    }

    /// The physical sense of the scene at its speed ([`crate::model::sense`]): its warnings (the
    /// scene file's and the speed's), or the refusal of a speed at which a sphere–sphere or
    /// sphere–cylinder contact (an excited sphere against its resting neighbour sees the full
    /// speed) would overlap beyond Hertz's small-strain range.
    pub fn review(&self) -> AppResult<Vec<String>> {
        use crate::model::sense::{Quantity, check, check_overlaps, crystal_kinds};
        let mut w = self.warnings.clone();
        w.extend(check("--speed", Quantity::Speed, self.speed));
        let kinds = crystal_kinds(self.radius, self.sphere, Some(self.cylinder), None)?;
        check_overlaps("--speed", self.speed, &kinds, &w)?;
        Ok(w)
    }

    /// Particle indices of the four excited spheres (`X, Y ∈ {N/2, N/2 + 1}`).
    pub fn excited(&self) -> [usize; 4] {
        let c = self.size / 2;
        let l = self.lattice();
        [(c, c), (c, c + 1), (c + 1, c), (c + 1, c + 1)]
            .map(|(x, y)| l.sphere_index(x, y).expect("inside"))
    }

    /// The lattice (its particle order and contacts).
    pub fn lattice(&self) -> CenteredSquare {
        CenteredSquare::new(self.size, self.size, self.radius)
    }
}

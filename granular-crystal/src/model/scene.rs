//! The scene model: what a TOML scene file holds, its defaults, and its validation into a
//! [`Resolved`] scene that the assembler and the runner use. The `crystal` subcommand builds the
//! same model from its flags, so that a scene file and the command line give identical runs.
use crate::model::damping::{DampingSpec, DampingTable};
use crate::model::disorder::{Disorder, DisorderSpec};
use crate::model::error::{AppError, AppResult, positive};
use crate::model::lead::{LeadChoice, PulseSpec};
use crate::model::materials::{MaterialSpec, MaterialTable, default_striker_speed};
pub use crate::model::precision::Precision;
use crate::model::settling::{Settling, SettlingSpec};
use dem_core::{Body, Material};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The four sphere–cylinder systems of the paper: `(name, sphere material, cylinder material)`.
pub const SYSTEMS: [(&str, &str, &str); 4] = [
    ("steel-ptfe", "steel", "ptfe"),
    ("delrin-ptfe", "delrin", "ptfe"),
    ("steel-steel", "steel", "steel"),
    ("delrin-steel", "delrin", "steel"),
];

/// The sensor positions of Fig. 1 (all three configurations, the delrin–steel shift included).
pub const PAPER_SENSORS: [&str; 11] = [
    "X8Y10", "X8Y7", "X8Y4", "X8Y14", "X12Y10", "X16Y10", "X8Y11", "X4Y10", "X4Y11", "X4Y8", "X6Y6",
];

/// Names of the four systems, for messages.
pub fn system_names() -> String {
    SYSTEMS.map(|s| s.0).join(", ")
}

/// A whole scene, as in a TOML file. Every table but `[lattice]` may be left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// A label for the run (`system` in `summary.json`).
    #[serde(default = "default_name")]
    pub name: String,
    /// User-defined materials, by name (the built-ins steel, delrin, ptfe need no entry).
    #[serde(default)]
    pub materials: BTreeMap<String, MaterialSpec>,
    /// The crystal.
    pub lattice: LatticeSpec,
    /// The striker.
    #[serde(default)]
    pub excitation: ExcitationSpec,
    /// Free edges or a confining box.
    #[serde(default)]
    pub boundaries: BoundarySpec,
    /// Integrator, time step, end time.
    #[serde(default)]
    pub run: RunSpec,
    /// Sensors.
    #[serde(default)]
    pub sensors: SensorSpec,
    /// What to write besides `summary.json` and `sensors.csv`.
    #[serde(default)]
    pub output: OutputSpec,
    /// Weak disorder: diameter tolerances, seed, ensemble (see [`crate::model::disorder`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disorder: Option<DisorderSpec>,
    /// Settling in the box before an impact (see [`crate::run::settle`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settling: Option<SettlingSpec>,
    /// Contact damping (see [`crate::model::damping`]); none: the paper's elastic contacts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<DampingSpec>,
    /// Which pulse is the leading one (see [`crate::model::lead`]); none: the paper's rule.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pulse: Option<PulseSpec>,
    /// A lab's acquisition chain over the run's own sensor records (see
    /// [`crate::model::acquisition`]); none: no chain, the records as they are.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acquisition: Option<crate::model::acquisition::AcquisitionSpec>,
}

fn default_name() -> String {
    "scene".into()
}

/// The centered-square crystal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeSpec {
    /// Lattice kind; only `"centered-square"` for now.
    #[serde(default = "default_kind")]
    pub kind: String,
    /// Columns of spheres, counted from the impacted edge (X).
    #[serde(default = "default_n")]
    pub nx: usize,
    /// Rows of spheres along the impacted edge (Y). Even, so that the striker sits between two rows.
    #[serde(default = "default_n")]
    pub ny: usize,
    /// Sphere radius, m (the paper: 19.05 mm / 2).
    #[serde(default = "default_radius")]
    pub sphere_radius: f64,
    /// Whether the cells hold cylindrical intruders.
    #[serde(default = "yes")]
    pub intruders: bool,
    /// Sphere material (a built-in name or a key of `[materials]`).
    pub sphere_material: String,
    /// Cylinder material.
    #[serde(default = "default_cyl")]
    pub cylinder_material: String,
}

fn default_kind() -> String {
    "centered-square".into()
}
fn default_n() -> usize {
    20
}
fn default_radius() -> f64 {
    19.05e-3 / 2.0
}
fn default_cyl() -> String {
    "steel".into()
}
fn yes() -> bool {
    true
}

/// The striker, touching the two mid-line edge spheres: by default a sphere identical to the
/// crystal's (the paper's), or as built (see [`crate::model::striker`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExcitationSpec {
    /// Striker speed, m/s (default 0.73 for steel, 0.92 for delrin spheres; required for a
    /// striker other than the paper's).
    pub striker_velocity: Option<f64>,
    /// Striker material (a built-in name or a key of `[materials]`; default: the sphere's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub striker_material: Option<String>,
    /// Striker radius, m (default: the sphere's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub striker_radius: Option<f64>,
    /// Striker mass, kg (default: its material's density × its volume).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub striker_mass: Option<f64>,
    /// `"striker"` (the default) or `"force-history"` (a measured force instead of a striker,
    /// see [`crate::model::force_history`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// The force history's CSV (with `kind = "force-history"`), relative to the scene file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
}

impl ExcitationSpec {
    /// The striker fields, for [`crate::model::striker::Striker::resolve`].
    pub fn striker_fields(&self) -> crate::model::striker::StrikerFields<'_> {
        crate::model::striker::StrikerFields {
            material: self.striker_material.as_deref(),
            radius: self.striker_radius,
            mass: self.striker_mass,
        }
    }
}

/// Boundaries: free edges (default) or a confining box of flat walls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// `"free"` or `"box"`.
    #[serde(default = "default_free")]
    pub kind: String,
    /// Wall material for the box (default: the sphere material).
    pub wall_material: Option<String>,
    /// Gap between the walls and the outer spheres, m (0: just touching).
    #[serde(default)]
    pub gap: f64,
    /// Precompression: the box's four walls push with this force per row or column of spheres
    /// they touch, N, and the crystal starts at its static equilibrium (docs/precompression.md).
    /// Only with `kind = "box"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub precompression_n: Option<f64>,
}

impl Default for BoundarySpec {
    fn default() -> Self {
        BoundarySpec {
            kind: default_free(),
            wall_material: None,
            gap: 0.0,
            precompression_n: None,
        }
    }
}

fn default_free() -> String {
    "free".into()
}

/// The run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// `"verlet"`, `"rk4"` or `"yoshida4"`.
    #[serde(default = "default_integrator")]
    pub integrator: String,
    /// Time step, s (default: automatic, see [`crate::model::timestep`]).
    pub dt: Option<f64>,
    /// Relative error allowed on leading-pulse peaks and arrival times, in (0, 0.1]: the step
    /// from the measured error model ([`crate::model::accuracy_rule`]); default none, the
    /// automatic step. With `integrator = "auto"` it also picks the integrator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<f64>,
    /// End time, s (default: automatic, see [`crate::run::crystal`]).
    pub t_end: Option<f64>,
    /// Record sensors every this many steps.
    #[serde(default = "one")]
    pub sensor_interval: u64,
    /// Float type of the contact forces: `"f64"` (default) or `"f32"` (displacement form, see
    /// [`crate::model::precision`]).
    #[serde(default = "default_precision")]
    pub precision: String,
}

impl Default for RunSpec {
    fn default() -> Self {
        RunSpec {
            integrator: default_integrator(),
            dt: None,
            accuracy: None,
            t_end: None,
            sensor_interval: 1,
            precision: default_precision(),
        }
    }
}

fn default_integrator() -> String {
    "verlet".into()
}
fn default_precision() -> String {
    "f64".into()
}
fn one() -> u64 {
    1
}

/// Sensors: the paper's positions (unless `paper = false`) plus the user's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Include the 11 positions of Fig. 1.
    #[serde(default = "yes")]
    pub paper: bool,
    /// More sensors, named `X<col>Y<row>`.
    #[serde(default)]
    pub extra: Vec<String>,
    /// Every sensor particle's mass, kg (default: a crystal sphere's; see
    /// [`crate::model::sensor_body::SensorBody`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// The sensor particles' material (default: the spheres').
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
}

impl Default for SensorSpec {
    fn default() -> Self {
        SensorSpec {
            paper: true,
            extra: Vec::new(),
            mass: None,
            material: None,
        }
    }
}

/// Optional outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Write figures (SVG + PNG).
    #[serde(default = "yes")]
    pub figures: bool,
    /// Times (s) at which to record the compressive force field (eq. 3); default: every
    /// `force_field_every_s` (see below), of which the figures show four.
    pub force_field_times: Option<Vec<f64>>,
    /// Spacing of the default force-field snapshots, s.
    #[serde(default = "default_field_every")]
    pub force_field_every_s: f64,
    /// An OVITO-readable trajectory.
    pub trajectory: Option<TrajectorySpec>,
    /// Record each sensor's force beside its acceleration (`sensors.csv`'s `<name>_force`,
    /// `summary.json`'s `sensor_force`; docs/experiments.md): `½ Σ_c |F_c · x̂|` over the
    /// sensor particle's contacts, x̂ the striker's direction.
    #[serde(default)]
    pub sensor_force: bool,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            figures: true,
            force_field_times: None,
            force_field_every_s: default_field_every(),
            trajectory: None,
            sensor_force: false,
        }
    }
}

fn num_text(v: f64) -> String {
    crate::model::error::num(v)
}

fn default_field_every() -> f64 {
    1e-4
}

/// Trajectory output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// `"extxyz"` (`trajectory.xyz`) or `"lammps"` (`trajectory.dump`).
    #[serde(default = "default_traj")]
    pub format: String,
    /// A frame every this many steps.
    #[serde(default = "default_traj_every")]
    pub every: u64,
}

fn default_traj() -> String {
    "extxyz".into()
}
fn default_traj_every() -> u64 {
    20
}

/// Which integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorKind {
    /// Velocity Verlet.
    Verlet,
    /// Classic RK4.
    Rk4,
    /// Fourth-order symplectic composition (Forest–Ruth / Yoshida).
    Yoshida4,
}

impl IntegratorKind {
    /// Every kind, in the order of the charts.
    pub const ALL: [IntegratorKind; 3] = [
        IntegratorKind::Verlet,
        IntegratorKind::Rk4,
        IntegratorKind::Yoshida4,
    ];
    /// Parses `verlet`, `rk4` or `yoshida4`; `field` names the field in the error.
    pub fn parse(field: &str, s: &str) -> AppResult<Self> {
        match s {
            "verlet" => Ok(IntegratorKind::Verlet),
            "rk4" => Ok(IntegratorKind::Rk4),
            "yoshida4" => Ok(IntegratorKind::Yoshida4),
            _ => Err(AppError::invalid(field, s, "verlet, rk4, yoshida4")),
        }
    }
    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::Verlet => "verlet",
            IntegratorKind::Rk4 => "rk4",
            IntegratorKind::Yoshida4 => "yoshida4",
        }
    }
    /// A fresh integrator of this kind.
    pub fn build(self) -> dem_integrators::AnyIntegrator {
        use dem_integrators::{AnyIntegrator, RungeKutta4, VelocityVerlet, Yoshida4};
        match self {
            IntegratorKind::Verlet => AnyIntegrator::Verlet(VelocityVerlet::new()),
            IntegratorKind::Rk4 => AnyIntegrator::Rk4(RungeKutta4::new()),
            IntegratorKind::Yoshida4 => AnyIntegrator::Yoshida4(Yoshida4::new()),
        }
    }
}

/// Trajectory file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrajectoryFormat {
    /// Extended XYZ.
    ExtXyz,
    /// LAMMPS dump text.
    Lammps,
}

/// A sensor: a name and its sphere's lattice position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SensorPos {
    /// `X<col>Y<row>`.
    pub name: String,
    /// Column, 1 = the impacted edge.
    pub x: usize,
    /// Row along the impacted edge.
    pub y: usize,
}

/// Parses `X<col>Y<row>` (case-insensitive) and checks it lies in the lattice.
pub fn parse_sensor(field: &str, s: &str, nx: usize, ny: usize) -> AppResult<SensorPos> {
    let allowed = || format!("X<1..{nx}>Y<1..{ny}>, e.g. X8Y10");
    let u = s.trim().to_ascii_uppercase();
    let parsed = u
        .strip_prefix('X')
        .and_then(|r| r.split_once('Y'))
        .and_then(|(a, b)| Some((a.parse::<usize>().ok()?, b.parse::<usize>().ok()?)));
    match parsed {
        Some((x, y)) if (1..=nx).contains(&x) && (1..=ny).contains(&y) => Ok(SensorPos {
            name: format!("X{x}Y{y}"),
            x,
            y,
        }),
        _ => Err(AppError::invalid(field, s, allowed())),
    }
}

/// A validated scene: materials resolved, numbers checked, sensors placed.
#[derive(Debug, Clone)]
pub struct Resolved {
    /// Label.
    pub name: String,
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// Sphere radius, m.
    pub radius: f64,
    /// Whether there are intruders.
    pub intruders: bool,
    /// Sphere material.
    pub sphere: Material,
    /// Cylinder material.
    pub cylinder: Material,
    /// Striker speed, m/s.
    pub striker_velocity: f64,
    /// The striker as built (default: a copy of a crystal sphere). With a force history, the
    /// paper's striker whose equivalent speed sets the scales (it is not assembled).
    pub striker: crate::model::striker::Striker,
    /// A measured force history instead of a striker (`[excitation] kind = "force-history"`).
    pub force_history: Option<crate::model::force_history::ForceRecord>,
    /// Confining box: wall material and gap, if any.
    pub walls: Option<(Material, f64)>,
    /// Precompression per row or column of the box's walls, N (the crystal starts at its static
    /// equilibrium under it: [`crate::model::pressed`]), if any.
    pub precompression: Option<f64>,
    /// Integrator.
    pub integrator: IntegratorKind,
    /// Float type of the contact forces.
    pub precision: Precision,
    /// Fixed time step, if given.
    pub dt: Option<f64>,
    /// The accuracy asked for (`[run] accuracy`), if any: the step is then the automatic one
    /// times [`crate::model::accuracy_rule::factor`].
    pub accuracy: Option<f64>,
    /// Fixed end time, if given.
    pub t_end: Option<f64>,
    /// Sensor recording interval, steps.
    pub sensor_interval: u64,
    /// Sensors, in output order.
    pub sensors: Vec<SensorPos>,
    /// The sensor particles as built (`None`: crystal spheres, the paper's model).
    pub sensor_body: Option<crate::model::sensor_body::SensorBody>,
    /// Figures on/off.
    pub figures: bool,
    /// Explicit force-field times.
    pub field_times: Option<Vec<f64>>,
    /// Spacing of default force-field snapshots, s.
    pub field_every_s: f64,
    /// Trajectory format and interval.
    pub trajectory: Option<(TrajectoryFormat, u64)>,
    /// Record the sensor force (`[output] sensor_force`).
    pub sensor_force: bool,
    /// Weak disorder, if the scene has a `[disorder]` section.
    pub disorder: Option<Disorder>,
    /// How members are settled (defaults when the scene has no `[settling]` section).
    pub settling: Settling,
    /// Contact damping, per contact kind and material pair (no law: elastic).
    pub damping: DampingTable,
    /// Which pulse is the leading one (default: the paper's rule).
    pub lead: LeadChoice,
    /// The acquisition chain over the run's records (`[acquisition]`; none: no chain).
    pub acquisition: Option<crate::model::acquisition::AcquisitionChoice>,
    /// The materials' names as resolved (built-in spelling normalised): sphere, cylinder,
    /// and the box's walls when the scene names one (for the summaries' provenance).
    pub material_names: MaterialNames,
    /// Values far outside engineering solids ([`crate::model::sense`]), one line each.
    pub warnings: Vec<String>,
}

/// Names of a resolved scene's materials.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize)]
pub struct MaterialNames {
    /// Sphere material.
    pub sphere: String,
    /// Cylinder material.
    pub cylinder: String,
    /// Wall material (`None`: the sphere material).
    pub wall: Option<String>,
}

impl Scene {
    /// The scene of one of the paper's four systems with every default (`system` must be one of
    /// [`SYSTEMS`]).
    pub fn for_system(system: &str) -> AppResult<Scene> {
        let (name, s, c) = SYSTEMS
            .iter()
            .find(|s| s.0 == system)
            .ok_or_else(|| AppError::invalid("--system", system, system_names()))?;
        Ok(Scene {
            name: name.to_string(),
            materials: BTreeMap::new(),
            lattice: LatticeSpec {
                kind: default_kind(),
                nx: 20,
                ny: 20,
                sphere_radius: default_radius(),
                intruders: true,
                sphere_material: s.to_string(),
                cylinder_material: c.to_string(),
            },
            excitation: ExcitationSpec::default(),
            boundaries: BoundarySpec::default(),
            run: RunSpec::default(),
            sensors: SensorSpec::default(),
            output: OutputSpec::default(),
            disorder: None,
            settling: None,
            damping: None,
            pulse: None,
            acquisition: None,
        })
    }

    /// Reads a scene file. A missing or malformed file is a one-line [`AppError`].
    pub fn from_file(path: &Path) -> AppResult<Scene> {
        let text = std::fs::read_to_string(path).map_err(|e| AppError::SceneRead {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        let mut scene = Scene::from_toml(&text, &path.display().to_string())?;
        // A force history's file is relative to the scene file.
        if let (Some(f), Some(dir)) = (&scene.excitation.file, path.parent())
            && Path::new(f).is_relative()
        {
            scene.excitation.file = Some(dir.join(f).display().to_string());
        }
        Ok(scene)
    }

    /// Parses scene text (`origin` names it in messages).
    pub fn from_toml(text: &str, origin: &str) -> AppResult<Scene> {
        toml::from_str(text).map_err(|e: toml::de::Error| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
                .unwrap_or(0);
            let mut message = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
            // Serde's type errors do not name the key: quote the offending line, which does.
            if let Some(l) = text.lines().nth(line.wrapping_sub(1)) {
                let l: String = l.trim().chars().take(60).collect();
                if !l.is_empty() {
                    message.push_str(&format!(" (at `{l}`)"));
                }
            }
            AppError::SceneParse {
                path: origin.to_string(),
                line,
                message,
            }
        })
    }

    /// Refuses what `subcommand` would otherwise leave aside silently: a trajectory or
    /// force-field snapshots asked for in `[output]` (only `crystal`, `run` and `paper`'s ideal
    /// crystals write them) and, when `no_sensors` (the extended crystal has no acceleration
    /// sensors), a `[sensors]` choice or `run.sensor_interval`. Each refusal names the field and
    /// the subcommand (exit 2).
    pub fn refuse_unrun(&self, subcommand: &str, no_sensors: bool) -> AppResult<()> {
        let refuse = |field: &str, value: &str, instead: &str| {
            Err(AppError::invalid(
                field,
                value,
                format!(
                    "nothing here with `{subcommand}`, which {instead}; remove it, or run the scene with `run`"
                ),
            ))
        };
        let o = &self.output;
        if let Some(t) = &o.trajectory {
            return refuse(
                "output.trajectory",
                &format!("{{ format = \"{}\", every = {} }}", t.format, t.every),
                "writes no trajectory",
            );
        }
        if let Some(ts) = &o.force_field_times {
            let instead = if no_sensors {
                "takes its snapshot times from --field-times"
            } else {
                "writes no force field"
            };
            return refuse("output.force_field_times", &format!("{ts:?}"), instead);
        }
        if o.sensor_force {
            return refuse("output.sensor_force", "true", "writes no sensor forces");
        }
        if self.acquisition.is_some() {
            return refuse(
                "acquisition",
                "(a section)",
                "writes no acquired sensor records",
            );
        }
        if o.force_field_every_s != default_field_every() {
            return refuse(
                "output.force_field_every_s",
                &num_text(o.force_field_every_s),
                "writes no force-field series",
            );
        }
        if no_sensors {
            let e = &self.excitation;
            if e.striker_material.is_some()
                || e.striker_radius.is_some()
                || e.striker_mass.is_some()
            {
                return refuse(
                    "excitation",
                    &format!(
                        "striker_material = {:?}, striker_radius = {:?}, striker_mass = {:?}",
                        e.striker_material, e.striker_radius, e.striker_mass
                    ),
                    "excites spheres at its own speed and has no striker",
                );
            }
            let s = &self.sensors;
            if !s.paper || !s.extra.is_empty() || s.mass.is_some() || s.material.is_some() {
                return refuse(
                    "sensors",
                    &format!(
                        "paper = {}, extra = {:?}, mass = {:?}, material = {:?}",
                        s.paper, s.extra, s.mass, s.material
                    ),
                    "has no acceleration sensors",
                );
            }
            if self.run.sensor_interval != 1 {
                return refuse(
                    "run.sensor_interval",
                    &self.run.sensor_interval.to_string(),
                    "has no acceleration sensors",
                );
            }
            if let Some(p) = &self.pulse {
                return refuse(
                    "pulse",
                    &format!("lead = \"{}\"", p.lead),
                    "has no acceleration sensors and so no leading pulse to choose",
                );
            }
        }
        Ok(())
    }

    /// Validates everything and resolves names.
    pub fn resolve(&self) -> AppResult<Resolved> {
        let table = MaterialTable::new(&self.materials)?;
        // The name becomes a folder name (results/<name>): keep it to one plain path component.
        let plain = |c: char| c.is_ascii_alphanumeric() || "._-".contains(c);
        if self.name.is_empty() || !self.name.chars().all(plain) || self.name.starts_with('.') {
            return Err(AppError::invalid(
                "name",
                &self.name,
                "letters, digits, '.', '_', '-' (not starting with '.')",
            ));
        }
        let l = &self.lattice;
        if l.kind != "centered-square" {
            return Err(AppError::invalid(
                "lattice.kind",
                &l.kind,
                "centered-square",
            ));
        }
        if !(2..=2000).contains(&l.nx) {
            return Err(AppError::invalid(
                "lattice.nx",
                l.nx,
                "an integer in 2..=2000",
            ));
        }
        if !(2..=2000).contains(&l.ny) || !l.ny.is_multiple_of(2) {
            return Err(AppError::invalid(
                "lattice.ny",
                l.ny,
                "an even integer in 2..=2000 (the striker hits between the two middle rows)",
            ));
        }
        let radius = positive("lattice.sphere_radius", l.sphere_radius, "m")?;
        let sphere = table.get("lattice.sphere_material", &l.sphere_material)?;
        let cylinder = table.get("lattice.cylinder_material", &l.cylinder_material)?;
        let sphere_name = table.canonical_name(&l.sphere_material);
        let striker = crate::model::striker::Striker::resolve(
            self.excitation.striker_fields(),
            &table,
            radius,
            sphere,
            &sphere_name,
        )?;
        let force_history = self.force_history(&striker, radius, sphere)?;
        let striker_velocity = match self.excitation.striker_velocity {
            _ if force_history.is_some() => force_history.as_ref().map_or(0.0, |(_, v)| *v),
            Some(v) => positive("excitation.striker_velocity", v, "m/s")?,
            None if !striker.paper => {
                return Err(AppError::invalid(
                    "excitation.striker_velocity",
                    "(missing)",
                    "a finite number > 0 m/s; required for a striker of its own \
                     (the paper's speeds are those of its striker, a copy of a crystal sphere)",
                ));
            }
            None => default_striker_speed(&sphere_name).ok_or_else(|| {
                AppError::invalid(
                    "excitation.striker_velocity",
                    "(missing)",
                    format!(
                        "a finite number > 0 m/s; required for sphere material '{sphere_name}' \
                         (defaults exist for steel and delrin only)"
                    ),
                )
            })?,
        };
        let b = &self.boundaries;
        let walls = match b.kind.as_str() {
            "free" => None,
            "box" => {
                let m = match &b.wall_material {
                    Some(n) => table.get("boundaries.wall_material", n)?,
                    None => sphere,
                };
                if !(b.gap.is_finite() && b.gap >= 0.0) {
                    return Err(AppError::invalid(
                        "boundaries.gap",
                        crate::model::error::num(b.gap),
                        "a finite number >= 0 m",
                    ));
                }
                Some((m, b.gap))
            }
            k => return Err(AppError::invalid("boundaries.kind", k, "free, box")),
        };
        let r = &self.run;
        let accuracy = r
            .accuracy
            .map(|t| crate::model::accuracy_rule::check_accuracy("run.accuracy", t))
            .transpose()?;
        let damping = match &self.damping {
            Some(d) => self.damping_table(d, &table, walls.is_some(), false)?,
            None => DampingTable::default(),
        };
        let contacts = crate::model::accuracy_rule::Contacts::of(damping.dissipates());
        let integrator = if r.integrator == "auto" {
            let name = accuracy.map_or("verlet", |t| {
                crate::model::accuracy_rule::cheapest(t, contacts)
            });
            IntegratorKind::parse("run.integrator", name)?
        } else {
            IntegratorKind::parse("run.integrator", &r.integrator)?
        };
        let precision = Precision::parse("run.precision", &r.precision)?;
        let precompression = self.resolve_precompression(walls.is_some(), precision)?;
        let dt = r.dt.map(|v| positive("run.dt", v, "s")).transpose()?;
        let t_end = r.t_end.map(|v| positive("run.t_end", v, "s")).transpose()?;
        if r.sensor_interval == 0 {
            return Err(AppError::invalid(
                "run.sensor_interval",
                0,
                "an integer >= 1 (steps)",
            ));
        }
        let mut sensors: Vec<SensorPos> = Vec::new();
        let paper: &[&str] = if self.sensors.paper {
            &PAPER_SENSORS
        } else {
            &[]
        };
        let mut push = |field: &str, s: &str| -> AppResult<()> {
            let p = parse_sensor(field, s, l.nx, l.ny)?;
            if !sensors.iter().any(|q| q.name == p.name) {
                sensors.push(p);
            }
            Ok(())
        };
        for s in paper {
            // The paper's positions are those of a 20 × 20 crystal: on a smaller one say so.
            push(
                "sensors.paper (lattice too small for the paper's positions; set paper = false)",
                s,
            )?;
        }
        for s in &self.sensors.extra {
            push("sensors.extra", s)?;
        }
        if sensors.is_empty() {
            return Err(AppError::invalid(
                "sensors.extra",
                "[]",
                "at least one sensor (or paper = true)",
            ));
        }
        let sensor_body = crate::model::sensor_body::SensorBody::resolve(
            self.sensors.material.as_deref(),
            self.sensors.mass,
            &table,
            sphere,
            &sphere_name,
        )?;
        let o = &self.output;
        let field_times = match &o.force_field_times {
            Some(ts) => {
                for &t in ts {
                    if !(t.is_finite() && t >= 0.0) {
                        return Err(AppError::invalid(
                            "output.force_field_times",
                            t,
                            "finite times >= 0 s",
                        ));
                    }
                }
                Some(ts.clone())
            }
            None => None,
        };
        let field_every_s = positive("output.force_field_every_s", o.force_field_every_s, "s")?;
        let trajectory = match &o.trajectory {
            None => None,
            Some(t) => {
                let f = match t.format.as_str() {
                    "extxyz" | "xyz" => TrajectoryFormat::ExtXyz,
                    "lammps" | "dump" => TrajectoryFormat::Lammps,
                    other => {
                        return Err(AppError::invalid(
                            "output.trajectory.format",
                            other,
                            "extxyz, lammps",
                        ));
                    }
                };
                if t.every == 0 {
                    return Err(AppError::invalid(
                        "output.trajectory.every",
                        0,
                        "an integer >= 1 (steps)",
                    ));
                }
                Some((f, t.every))
            }
        };
        let disorder = self
            .disorder
            .as_ref()
            .map(|d| d.resolve(&sphere_name))
            .transpose()?;
        let settling = self.settling.clone().unwrap_or_default().resolve()?;
        if damping.is_damped() && precision != Precision::F64 {
            return Err(AppError::invalid(
                "run.precision",
                precision.name(),
                "f64 with contact damping (the f32 displacement form is elastic only)",
            ));
        }
        let mut warnings =
            self.review(radius, striker_velocity, sphere, cylinder, walls, &striker)?;
        let crystal_sphere = Body::sphere(radius, sphere).map_err(AppError::Model)?;
        if striker.mass_given {
            warnings.extend(mass_warning(
                "excitation.striker_mass",
                striker.mass,
                crystal_sphere.mass,
                0.01..=100.0,
                "a striker",
            ));
        }
        if let Some(b) = &sensor_body {
            let sensor = b.body(radius)?;
            // Their own contact with a crystal sphere, at the striker's speed at most.
            let kinds = [crate::model::sense::ContactKind {
                name: "sensor-sphere",
                a: crystal_sphere,
                b: sensor,
            }];
            crate::model::sense::check_overlaps(
                "excitation.striker_velocity",
                striker_velocity,
                &kinds,
                &warnings,
            )?;
            warnings.extend(mass_warning(
                "sensors.mass",
                sensor.mass,
                crystal_sphere.mass,
                0.1..=10.0,
                "a sensor particle",
            ));
        }
        if let (Some(f), Some((wall, _))) = (precompression, walls) {
            let (tol, rounding) = crate::model::precompression::pressed_tolerance(
                radius, sphere, wall, f, l.nx, l.ny,
            )?;
            if rounding {
                warnings.push(format!(
                    "precompression: the equilibrium is solved to {tol:.1e} N, not 1e-9 x {f} N: \
                     the rounding of the positions (6 K ulp(x)) is larger in a crystal this size"
                ));
            }
        }
        let acquisition = match &self.acquisition {
            None => None,
            Some(a) => Some(a.resolve(
                "acquisition.",
                &sensors.iter().map(|p| p.name.as_str()).collect::<Vec<_>>(),
                o.sensor_force,
            )?),
        };
        Ok(Resolved {
            name: self.name.clone(),
            nx: l.nx,
            ny: l.ny,
            radius,
            intruders: l.intruders,
            sphere,
            cylinder,
            striker_velocity,
            striker,
            force_history: force_history.map(|(r, _)| r),
            walls,
            precompression,
            integrator,
            precision,
            dt,
            accuracy,
            t_end,
            sensor_interval: r.sensor_interval,
            sensors,
            sensor_body,
            figures: o.figures,
            field_times,
            field_every_s,
            trajectory,
            sensor_force: o.sensor_force,
            acquisition,
            disorder,
            settling,
            damping,
            lead: self
                .pulse
                .as_ref()
                .map_or(Ok(LeadChoice::default()), PulseSpec::resolve)?,
            material_names: MaterialNames {
                sphere: sphere_name,
                cylinder: table.canonical_name(&l.cylinder_material),
                wall: b.wall_material.as_ref().map(|n| table.canonical_name(n)),
            },
            warnings,
        })
    }

    /// The scene's damping table resolved against its contacts: sphere–sphere, sphere–cylinder
    /// (with intruders), the striker's (a crystal sphere's material), the box's walls (with a
    /// box). `flags`: the table came from `--damping-pair` (messages name the flags).
    pub fn damping_table(
        &self,
        d: &DampingSpec,
        table: &MaterialTable,
        boxed: bool,
        flags: bool,
    ) -> AppResult<DampingTable> {
        use crate::model::damping::{ContactClass, Kind};
        let l = &self.lattice;
        let sphere = table.canonical_name(&l.sphere_material);
        let cylinder = table.canonical_name(&l.cylinder_material);
        let wall = (self.boundaries.wall_material.as_ref())
            .map_or(sphere.clone(), |w| table.canonical_name(w));
        let mut classes = vec![ContactClass::new(Kind::SphereSphere, &sphere, &sphere)];
        let mut materials = vec![sphere.clone()];
        if l.intruders {
            classes.push(ContactClass::new(Kind::SphereCylinder, &sphere, &cylinder));
            materials.push(cylinder);
        }
        // A striker of its own material (`[excitation] striker_material`) is its own pair.
        let striker = (self.excitation.striker_material.as_ref())
            .map_or(sphere.clone(), |m| table.canonical_name(m));
        classes.push(ContactClass::new(Kind::Striker, &striker, &sphere));
        materials.push(striker);
        if boxed {
            classes.push(ContactClass::new(Kind::Wall, &sphere, &wall));
            materials.push(wall);
        }
        let mut unique: Vec<String> = Vec::new();
        for m in materials {
            if !unique.contains(&m) {
                unique.push(m);
            }
        }
        d.resolve_table(&classes, &unique, &|n| table.canonical_name(n), flags)
    }

    /// `[boundaries] precompression_n`: finite and > 0 N, and only where it can be solved: in a
    /// box (walls to push), without `[disorder]` (the members' settling knows no load yet), in
    /// f64 (the equilibrium is solved to 1e-9 of the load, below f32's resolution).
    fn resolve_precompression(
        &self,
        box_walls: bool,
        precision: Precision,
    ) -> AppResult<Option<f64>> {
        let Some(f) = self.boundaries.precompression_n else {
            return Ok(None);
        };
        let field = "boundaries.precompression_n (--precompression)";
        if !(f.is_finite() && f > 0.0) {
            return Err(AppError::invalid(
                field,
                crate::model::error::num(f),
                "a finite number > 0 N (the force of each wall per row or column of spheres)",
            ));
        }
        if !box_walls {
            return Err(AppError::invalid(
                field,
                crate::model::error::num(f),
                "only with boundaries.kind = \"box\" (walls to push; --box on the command line)",
            ));
        }
        if self.disorder.is_some() {
            return Err(AppError::invalid(
                field,
                crate::model::error::num(f),
                "only without [disorder] (a disordered member's settling under load is not built yet)",
            ));
        }
        if precision != Precision::F64 {
            return Err(AppError::invalid(
                field,
                crate::model::error::num(f),
                "only with run.precision = \"f64\" (the equilibrium is solved to 1e-9 of the load)",
            ));
        }
        Ok(Some(f))
    }

    /// The force history of `[excitation] kind = "force-history"` and its equivalent speed
    /// (against the paper's `striker`), or `None` for a striker; refuses striker fields beside
    /// a force history, and an unknown kind.
    fn force_history(
        &self,
        striker: &crate::model::striker::Striker,
        radius: f64,
        sphere: Material,
    ) -> AppResult<Option<(crate::model::force_history::ForceRecord, f64)>> {
        let e = &self.excitation;
        match e.kind.as_deref() {
            None | Some("striker") => {
                if let Some(f) = &e.file {
                    return Err(AppError::invalid(
                        "excitation.file",
                        f,
                        "nothing with a striker (a file needs kind = \"force-history\")",
                    ));
                }
                Ok(None)
            }
            Some("force-history") => {
                if e.striker_velocity.is_some() || !striker.paper {
                    return Err(AppError::invalid(
                        "excitation",
                        "striker_velocity/striker_material/striker_radius/striker_mass",
                        "none of them with kind = \"force-history\" (there is no striker)",
                    ));
                }
                let Some(f) = &e.file else {
                    return Err(AppError::invalid(
                        "excitation.file",
                        "(missing)",
                        "a CSV of time and force (t [us],F [N]) with kind = \"force-history\"",
                    ));
                };
                let record = crate::model::force_history::ForceRecord::read(Path::new(f))?;
                let body = Body::sphere(radius, sphere).map_err(AppError::Model)?;
                let law = dem_contacts::TensionCutoff(dem_contacts::Hertz);
                let k = dem_core::Contact::pair_params(&law, &striker.body()?, &body)
                    .map_err(AppError::Model)?
                    .k;
                // The striker's mass seen along one contact normal, as in tests/as_built.rs.
                let m_eff = striker.mass / (2.0 * 0.75);
                let mu = m_eff * body.mass / (m_eff + body.mass);
                let v = record.equivalent_speed(k, mu);
                Ok(Some((record, v)))
            }
            Some(other) => Err(AppError::invalid(
                "excitation.kind",
                other,
                "\"striker\" or \"force-history\"",
            )),
        }
    }

    /// The physical sense of the resolved numbers ([`crate::model::sense`]): warnings, or the
    /// refusal of a striker speed beyond Hertz's small-strain range.
    fn review(
        &self,
        radius: f64,
        speed: f64,
        sphere: Material,
        cylinder: Material,
        walls: Option<(Material, f64)>,
        striker: &crate::model::striker::Striker,
    ) -> AppResult<Vec<String>> {
        let user: Vec<(String, Material)> = self
            .materials
            .iter()
            .map(|(n, m)| {
                let m = Material::new(m.density, m.youngs_modulus, m.poisson_ratio)
                    .map_err(AppError::Model)?;
                Ok((format!("materials.{n}"), m))
            })
            .collect::<AppResult<_>>()?;
        let mut kinds = crate::model::sense::crystal_kinds(
            radius,
            sphere,
            self.lattice.intruders.then_some(cylinder),
            walls.map(|w| w.0),
        )?;
        if !striker.paper {
            // Its own contact: the striker's speed strains it, not the sphere–sphere one.
            kinds.push(crate::model::sense::ContactKind {
                name: "striker-sphere",
                a: Body::sphere(radius, sphere).map_err(AppError::Model)?,
                b: striker.body()?,
            });
        }
        crate::model::sense::review(
            ["lattice.sphere_radius", "excitation.striker_velocity"],
            radius,
            speed,
            &user,
            &kinds,
        )
    }
}

impl Resolved {
    /// Refuses a force history where a striker is needed (`what`: the study, for the message).
    pub fn striker_only(&self, what: &str) -> AppResult<()> {
        match self.force_history {
            Some(_) => Err(AppError::invalid(
                "excitation.kind",
                "force-history",
                format!("\"striker\" for {what}"),
            )),
            None => Ok(()),
        }
    }

    /// `summary.json`'s `excitation`: the striker as built, or the force history.
    pub fn excitation_json(&self) -> serde_json::Value {
        match &self.force_history {
            Some(r) => r.json(self.striker_velocity),
            None => self.striker.json(self.striker_velocity),
        }
    }
}

/// A one-line warning when a given `mass` (kg) is outside `plausible` times a crystal sphere's
/// `sphere_mass`: most likely a unit slip (g for kg).
fn mass_warning(
    field: &str,
    mass: f64,
    sphere_mass: f64,
    plausible: std::ops::RangeInclusive<f64>,
    what: &str,
) -> Option<String> {
    let ratio = mass / sphere_mass;
    (!plausible.contains(&ratio)).then(|| {
        format!(
            "{field}: {} kg is {ratio:.3} x a crystal sphere's {sphere_mass:.4e} kg (implausible \
             for {what}; check the unit, kg)",
            crate::model::error::num(mass),
        )
    })
}

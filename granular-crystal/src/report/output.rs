//! Output files, written atomically.
//!
//! An [`OutDir`] is checked for writability before a run starts. Everything is written into a
//! private staging folder inside it (a [`tempfile::TempDir`]) and moved into place only when the
//! whole run succeeded ([`OutDir::commit`]); on any error the staging folder is removed, so a
//! failed run leaves no partial files. Single files are written with [`dem_viz::atomic`], the
//! workspace's one mechanism for atomic writes (a temporary file beside the target, renamed over it).
use crate::analysis::pulse::{Pulse, PulseRecord};
use crate::model::error::{AppError, AppResult};
use crate::model::timestep::{C_OMEGA, N_CONTACT};
use crate::run::chain::ChainRun;
use crate::run::crystal::CrystalRun;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes one file atomically through the workspace's one mechanism
/// ([`dem_viz::atomic::write_atomic`]: a temporary file beside it, then a rename); for files
/// written one by one as a run goes (ensemble members, regime-map points) rather than staged.
pub fn write_atomic(path: &Path, contents: &[u8]) -> AppResult<()> {
    dem_viz::atomic::write_atomic(path, contents)
        .map_err(|e| AppError::Write(format!("{}: {e}", path.display())))
}

/// An output folder with a staging area.
#[derive(Debug)]
pub struct OutDir {
    dir: PathBuf,
    staging: Option<tempfile::TempDir>,
    created_dir: bool,
}

impl OutDir {
    /// Creates `dir` if needed and checks that files can be written there.
    pub fn prepare(dir: &Path) -> AppResult<OutDir> {
        let fail = |reason: String| AppError::OutputDir {
            path: dir.display().to_string(),
            reason,
        };
        let existed = dir.is_dir();
        if dir.exists() && !existed {
            return Err(fail("exists and is not a folder".into()));
        }
        std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
        let mut out = OutDir {
            dir: dir.to_path_buf(),
            staging: None,
            created_dir: !existed,
        };
        remove_stale_staging(dir);
        let staging = tempfile::Builder::new()
            .prefix(&format!(
                "{STAGING_PREFIX}{}@{}-",
                std::process::id(),
                host()
            ))
            .tempdir_in(dir)
            .map_err(|e| fail(e.to_string()))?;
        register(staging.path(), true);
        let probe = staging.path().join(".probe");
        std::fs::write(&probe, b"probe").map_err(|e| fail(e.to_string()))?;
        std::fs::remove_file(&probe).map_err(|e| fail(e.to_string()))?;
        out.staging = Some(staging);
        Ok(out)
    }

    /// The final folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Where a file named `rel` is staged (its parent folders are created).
    pub fn staged(&self, rel: &str) -> AppResult<PathBuf> {
        // Between files (figures are drawn one by one): a stop request is seen here too.
        crate::model::interrupt::check()?;
        let p = self.staging_path().join(rel);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| AppError::Write(format!("{}: {e}", parent.display())))?;
        }
        Ok(p)
    }

    /// Stages a file with the given contents.
    pub fn write(&self, rel: &str, contents: &[u8]) -> AppResult<()> {
        let p = self.staged(rel)?;
        dem_viz::atomic::write_atomic(&p, contents).map_err(|e| AppError::Write(e.to_string()))
    }

    fn staging_path(&self) -> &Path {
        self.staging
            .as_ref()
            .expect("the staging folder lives until commit")
            .path()
    }

    /// Moves every staged file into the folder (replacing older ones). Returns the final paths.
    pub fn commit(mut self) -> AppResult<Vec<PathBuf>> {
        let staging = self.staging_path().to_path_buf();
        let mut files = Vec::new();
        collect(&staging, &mut files).map_err(|e| AppError::Write(e.to_string()))?;
        let mut done = Vec::new();
        for f in files {
            let rel = f.strip_prefix(&staging).expect("inside staging");
            let target = self.dir.join(rel);
            if let Some(parent) = target.parent() {
                std::fs::create_dir_all(parent)
                    .map_err(|e| AppError::Write(format!("{}: {e}", parent.display())))?;
            }
            std::fs::rename(&f, &target)
                .map_err(|e| AppError::Write(format!("{}: {e}", target.display())))?;
            done.push(target);
        }
        // Committed: the (now empty) staging folder goes, the output folder stays.
        self.created_dir = false;
        if let Some(st) = self.staging.take() {
            register(st.path(), false);
        }
        done.sort();
        Ok(done)
    }
}

/// The name every staging folder starts with; then `<pid>@<host>-` of the run that owns it.
pub const STAGING_PREFIX: &str = ".granular-crystal-staging-";

/// The staging folders of this process that are not committed or removed yet.
static LIVE: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn register(p: &Path, live: bool) {
    let mut l = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    if live {
        l.push(p.to_path_buf());
    } else {
        l.retain(|q| q != p);
    }
}

/// The staging folders of this process still in use (for the interrupt watchdog).
pub fn live_staging() -> Vec<PathBuf> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

/// This machine's host name (`?` if it cannot be read).
fn host() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: the buffer is valid for its length; gethostname writes at most that many bytes.
    let ok = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) } == 0;
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    let h = String::from_utf8_lossy(&buf[..end]).replace(['/', '@'], "_");
    if ok && !h.is_empty() { h } else { "?".into() }
}

/// Whether process `pid` exists on this machine.
fn alive(pid: i32) -> bool {
    // SAFETY: signal 0 only checks that the process exists (and may be signalled).
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// The owner `(pid, host)` a staging folder's name gives, if it has one.
pub fn staging_owner(name: &str) -> Option<(i32, String)> {
    let rest = name.strip_prefix(STAGING_PREFIX)?;
    let (pid, rest) = rest.split_once('@')?;
    let (host, _random) = rest.rsplit_once('-')?;
    Some((pid.parse().ok()?, host.to_string()))
}

/// Removes the staging folders in `dir` that a killed run left (SIGKILL, power loss): those whose
/// owner, named in the folder's name, was a process of this machine that no longer exists. A live
/// run's folder (its process exists), another machine's (its process cannot be asked) and a
/// folder without an owner in its name (written by an older version) are left alone. Returns
/// what was removed.
pub fn remove_stale_staging(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let me = (std::process::id() as i32, host());
    let mut removed = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some((pid, h)) = staging_owner(&name) else {
            continue;
        };
        if h == me.1 && pid != me.0 && !alive(pid) && std::fs::remove_dir_all(e.path()).is_ok() {
            removed.push(e.path());
        }
    }
    removed
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for e in std::fs::read_dir(dir)? {
        let p = e?.path();
        if p.is_dir() {
            collect(&p, out)?;
        } else {
            out.push(p);
        }
    }
    Ok(())
}

impl Drop for OutDir {
    fn drop(&mut self) {
        // An uncommitted staging folder is removed with everything in it (TempDir's drop).
        if let Some(st) = self.staging.take() {
            register(st.path(), false);
        }
        if self.created_dir {
            // Only removes the folder if it is empty (we created it for this run).
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}

/// One sensor in `summary.json`.
#[derive(Debug, Serialize)]
pub struct SensorSummary {
    /// `X<col>Y<row>`.
    pub name: String,
    /// Column X (1 = impacted edge).
    pub x: usize,
    /// Row Y along the impacted edge.
    pub y: usize,
    /// Initial centre x, m (impacted edge column at 0).
    pub x_m: f64,
    /// Initial centre y, m (mirror line at 0).
    pub y_m: f64,
    /// Leading-pulse peak of |a|, m/s² (null when no pulse was recorded).
    pub peak_accel_m_s2: Option<f64>,
    /// Time of that peak, s.
    pub peak_time_s: Option<f64>,
    /// Arrival time, s.
    pub arrival_time_s: Option<f64>,
    /// Peak over X8Y10's peak.
    pub peak_rel_x8y10: Option<f64>,
    /// Arrival time minus X8Y10's, s.
    pub arrival_rel_x8y10_s: Option<f64>,
    /// Peak time minus X8Y10's, s (under damping the arrival moves earlier as the peak moves
    /// later: both are given).
    pub peak_time_rel_x8y10_s: Option<f64>,
    /// Which pulse was taken, and what the rule passed over.
    pub pulse: PulseNote,
}

/// Which of a record's pulses was taken (`summary.json`, beside each sensor and profile point).
#[derive(Debug, Serialize)]
pub struct PulseNote {
    /// How many distinct pulses peak before the taken one (its index among them).
    pub index: Option<usize>,
    /// Whether the taken pulse is one of the distinct pulses.
    pub distinct: Option<bool>,
    /// The earliest earlier distinct pulse reaching the threshold of the taken one: passed over.
    pub passed_over: Option<PulseValues>,
    /// Every distinct pulse of the record (what comparisons between runs pair by time).
    pub distinct_pulses: Vec<PulseValues>,
}

/// A pulse's values with their units.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct PulseValues {
    /// Peak |a|, m/s².
    pub peak_accel_m_s2: f64,
    /// Time of the peak, s.
    pub peak_time_s: f64,
    /// Arrival (0.1 of the peak on the rising edge), s.
    pub arrival_time_s: f64,
}

impl From<Pulse> for PulseValues {
    fn from(p: Pulse) -> Self {
        PulseValues {
            peak_accel_m_s2: p.peak,
            peak_time_s: p.peak_time,
            arrival_time_s: p.arrival_time,
        }
    }
}

impl PulseValues {
    /// The pulse back from `summary.json`'s values (for runs compared after the fact).
    pub fn pulse(&self) -> Pulse {
        Pulse {
            peak: self.peak_accel_m_s2,
            peak_time: self.peak_time_s,
            arrival_time: self.arrival_time_s,
        }
    }
}

/// The note of one record.
pub fn pulse_note(r: &PulseRecord) -> PulseNote {
    PulseNote {
        index: r.taken.map(|t| t.index),
        distinct: r.taken.map(|t| t.distinct),
        passed_over: r.taken.and_then(|t| t.passed_over).map(PulseValues::from),
        distinct_pulses: r.distinct.iter().copied().map(PulseValues::from).collect(),
    }
}

/// A point of a peak profile (X1, X2 or X3 line).
#[derive(Debug, Serialize)]
pub struct ProfilePoint {
    /// Column.
    pub x: usize,
    /// Row.
    pub y: usize,
    /// Peak, m/s².
    pub peak_accel_m_s2: Option<f64>,
    /// Arrival, s.
    pub arrival_time_s: Option<f64>,
    /// Time of the peak, s.
    pub peak_time_s: Option<f64>,
    /// Which pulse was taken, and what the rule passed over.
    pub pulse: PulseNote,
}

fn point(x: usize, y: usize, r: &PulseRecord) -> ProfilePoint {
    let p = r.pulse();
    ProfilePoint {
        x,
        y,
        peak_accel_m_s2: p.map(|p| p.peak),
        arrival_time_s: p.map(|p| p.arrival_time),
        peak_time_s: p.map(|p| p.peak_time),
        pulse: pulse_note(r),
    }
}

/// The summary of a crystal run.
pub fn crystal_summary(r: &CrystalRun) -> serde_json::Value {
    let s = &r.scene;
    let reference = r.sensor("X8Y10").and_then(|k| r.pulses[k]);
    let sensors: Vec<SensorSummary> = s
        .sensors
        .iter()
        .zip(&r.pulses)
        .zip(&r.records.sensors)
        .map(|((p, pulse), record)| {
            let pos = crate::model::assemble::sphere_position(p.x, p.y, s.ny, s.radius);
            SensorSummary {
                name: p.name.clone(),
                x: p.x,
                y: p.y,
                x_m: pos.x,
                y_m: pos.y,
                peak_accel_m_s2: pulse.map(|q| q.peak),
                peak_time_s: pulse.map(|q| q.peak_time),
                arrival_time_s: pulse.map(|q| q.arrival_time),
                peak_rel_x8y10: pulse.zip(reference).map(|(q, r0)| q.peak / r0.peak),
                arrival_rel_x8y10_s: pulse
                    .zip(reference)
                    .map(|(q, r0)| q.arrival_time - r0.arrival_time),
                peak_time_rel_x8y10_s: pulse
                    .zip(reference)
                    .map(|(q, r0)| q.peak_time - r0.peak_time),
                pulse: pulse_note(record),
            }
        })
        .collect();
    let x1: Vec<ProfilePoint> = r
        .records
        .column
        .iter()
        .enumerate()
        .map(|(i, p)| point(r.column_x, i + 1, p))
        .collect();
    let x2: Vec<ProfilePoint> = r
        .records
        .row
        .iter()
        .enumerate()
        .map(|(i, p)| point(i + 1, s.ny / 2, p))
        .collect();
    let x3: Vec<ProfilePoint> = r
        .diagonal
        .iter()
        .zip(&r.records.diagonal)
        .map(|(((x, y), _), p)| point(*x, *y, p))
        .collect();
    let passed_over: Vec<&str> = s
        .sensors
        .iter()
        .zip(&r.records.sensors)
        .filter(|(_, rec)| rec.taken.is_some_and(|t| t.passed_over.is_some()))
        .map(|(p, _)| p.name.as_str())
        .collect();
    let mat = |m: &dem_core::Material| serde_json::json!({"density_kg_m3": m.density, "youngs_modulus_pa": m.youngs_modulus, "poisson_ratio": m.poisson_ratio});
    let mut v = serde_json::json!({
        "system": s.name,
        "integrator": s.integrator.name(),
        "precision": s.precision.name(),
        "dt_s": r.dt,
        "accuracy": s.accuracy,
        "t_end_s": r.t_end,
        "steps": r.steps,
        "wall_time_s": r.wall_time_s,
        // A force history's work is not accounted: no energy check, stated rather than a 0.
        "energy_error": if s.force_history.is_some() { serde_json::Value::Null } else { serde_json::json!(r.energy_error) },
        "energy_check": if s.force_history.is_some() { "not applicable: the force history does external work that is not accounted; skipped" } else { "kinetic + potential + dissipated energy, every 10 steps and at the end" },
        "energy_target": crate::model::timestep::ENERGY_TARGET,
        "accuracy_warning": if s.force_history.is_some() { None } else { crate::model::timestep::energy_warning(s.integrator.name(), r.dt, r.scales.dt, r.energy_error) },
        "front_shape": r.front.shape.name(),
        "front_metric": r.front,
        "stop_reason": r.stop_reason,
        "warnings": r.warnings(),
        "striker_velocity_m_s": if s.force_history.is_some() { serde_json::Value::Null } else { serde_json::json!(s.striker_velocity) },
        "excitation": s.excitation_json(),
        "lattice": {"kind": "centered-square", "nx": s.nx, "ny": s.ny, "sphere_radius_m": s.radius, "intruders": s.intruders},
        "materials": {"sphere": mat(&s.sphere), "cylinder": mat(&s.cylinder)},
        "boundaries": if s.walls.is_some() { "box" } else { "free" },
        "time_step": {
            "rule": "dt = min(c_omega / omega_max, t_contact_min / n_contact) over all contacts at the striker speed",
            "c_omega": C_OMEGA, "n_contact": N_CONTACT,
            "omega_max_rad_s": r.scales.omega_max, "t_contact_min_s": r.scales.t_contact_min,
            "auto_dt_s": r.scales.dt, "dt_given": s.dt.is_some(),
            "accuracy": s.accuracy, "dt_over_auto": r.dt / r.scales.dt,
            "predicted_errors": crate::model::accuracy_rule::predicted_errors(
                s.integrator.name(),
                r.dt / r.scales.dt,
                crate::model::accuracy_rule::Contacts::of(s.damping.dissipates()),
            ),
            "error_model_note": s.damping.worst()
        .and_then(|d| crate::model::accuracy_rule::damped_note(d.restitution())),
        },
        "sensor_interval_steps": s.sensor_interval,
        "lead_pulse": s.lead.to_json(),
        "sensors_passed_over": passed_over,
        "sensors": sensors,
        "sensor_bodies": crate::model::sensor_body::SensorBody::json(s.sensor_body.as_ref(), s.radius),
        "profiles": {"x1_column": x1, "x2_row": x2, "x3_diagonal": x3},
        "force_field_times_s": r.fields.iter().map(|f| f.t).collect::<Vec<_>>(),
        "definitions": {
            "peak_accel": match s.lead.rule {
                crate::model::lead::LeadRule::Paper => "first local maximum of |a| reaching 0.5 of the record's largest |a| (leading pulse), refined by a parabola through 3 samples",
                crate::model::lead::LeadRule::First => "first distinct pulse of |a| reaching lead_pulse.threshold of the paper's leading pulse (see lead_pulse), refined by a parabola through 3 samples",
            },
            "peak_time_rel_x8y10": "peak time minus the same run's peak time at X8Y10, s",
            "arrival_time": "last upward crossing of 0.1 x the leading peak before the peak, linearly interpolated",
            "front_shape": "X8 column peaks p(Y) averaged with mirror rows; r_mid=p(Y7)/p(Y10), r_edge=p(Y4)/p(Y10): squared if r_edge>1, else directional if r_mid<0.25, else circular if r_edge>=0.5, else triangular",
            "stop_rule": "farthest (largest X) sensors: |a| fell below 0.2 x its running max after exceeding 1e-4 x the striker's peak acceleration, at t_pass; t_end = 2 t_pass (cap 0.05 s)",
        },
    });
    if let Some(f) = &r.sensor_forces {
        v["sensor_force"] = sensor_force_summary(r, f);
    }
    crate::report::damping::annotate(&mut v, &r.scene.damping, r.dissipated_energy_j);
    if let Some(p) = &r.precompression {
        v["precompression"] = p.clone();
    }
    let walls = crate::model::assemble::scene_walls(s);
    crate::report::provenance::annotate_crystal(&mut v, s, walls.as_ref());
    v
}

/// `summary.json`'s `sensor_force`: the definition and, per sensor, the leading pulse of the
/// force history.
fn sensor_force_summary(r: &CrystalRun, forces: &[Vec<f64>]) -> serde_json::Value {
    let sensors: Vec<serde_json::Value> = r
        .scene
        .sensors
        .iter()
        .zip(forces)
        .map(|(s, f)| {
            let p = crate::analysis::compare::leading_of(&r.times, f);
            serde_json::json!({
                "name": s.name,
                "peak_force_n": p.map(|p| p.peak),
                "peak_time_s": p.map(|p| p.peak_time),
                "arrival_time_s": p.map(|p| p.arrival_time),
            })
        })
        .collect();
    serde_json::json!({
        "definition": "F_s = 1/2 sum over the sensor particle's contacts of |F_c . x|, x the striker's direction (the propagation axis); elastic contact forces at the recorded step (damping forces not included): the force carried across the particle's mid-plane normal to x when it is at rest under compressive contacts, what a sensor embedded between two halves reads; in a chain, the mean of its two contact forces",
        "axis": [1.0, 0.0],
        "pulse_rule": format!("the box rule against {} x the record's largest force (analysis::compare)", crate::analysis::compare::FLOOR_FRACTION),
        "sensors": sensors,
    })
}

/// `sensors.csv`: `t_s,<name>_ax,<name>_ay,…`, one row per recorded step; with
/// `[output] sensor_force`, then `<name>_force,…` (N).
pub fn sensors_csv(r: &CrystalRun) -> String {
    let mut s = String::with_capacity(r.times.len() * 24 * (1 + 2 * r.traces.len()));
    s.push_str("t_s");
    for p in &r.scene.sensors {
        let _ = write!(s, ",{0}_ax,{0}_ay", p.name);
    }
    // The sensor forces, when recorded, after every acceleration column (so readers of the
    // acceleration columns by position see no change).
    let forces = r.sensor_forces.as_deref().unwrap_or(&[]);
    for (p, _) in r.scene.sensors.iter().zip(forces) {
        let _ = write!(s, ",{}_force", p.name);
    }
    s.push('\n');
    for (i, t) in r.times.iter().enumerate() {
        let _ = write!(s, "{t:e}");
        for (ax, ay) in &r.traces {
            let _ = write!(s, ",{:e},{:e}", ax[i], ay[i]);
        }
        for f in forces {
            let _ = write!(s, ",{:e}", f[i]);
        }
        s.push('\n');
    }
    s
}

/// `force_field.csv`: `t_s,particle,species,x_m,y_m,force_n` (positions are the initial ones).
pub fn force_field_csv(r: &CrystalRun) -> String {
    let mut s = String::from("t_s,particle,species,x_m,y_m,force_n\n");
    let names = ["sphere", "cylinder", "striker"];
    for f in &r.fields {
        for (i, force) in f.force.iter().enumerate() {
            let p = r.positions[i];
            let sp = names.get(r.species[i] as usize).unwrap_or(&"other");
            let _ = writeln!(s, "{:e},{i},{sp},{:e},{:e},{force:e}", f.t, p.x, p.y);
        }
    }
    s
}

/// The summary of a chain run.
pub fn chain_summary(r: &ChainRun) -> serde_json::Value {
    let mut v = serde_json::json!({
        "scene": "chain",
        "warnings": r.warnings,
        "n": r.spec.n,
        "material": r.spec.material_name,
        "sphere_radius_m": r.spec.radius,
        "striker_velocity_m_s": r.spec.velocity,
        "integrator": r.spec.integrator.name(),
        "precision": r.spec.precision.name(),
        "dt_s": r.dt,
        "accuracy": r.spec.accuracy,
        "t_end_s": r.t_end,
        "steps": r.steps,
        "wall_time_s": r.wall_time_s,
        "energy_error": r.energy_error,
        "energy_target": crate::model::timestep::ENERGY_TARGET,
        "accuracy_warning": crate::model::timestep::energy_warning(r.spec.integrator.name(), r.dt, r.scales.dt, r.energy_error),
        "predicted_errors": crate::model::accuracy_rule::predicted_errors(
            r.spec.integrator.name(),
            r.dt / r.scales.dt,
            crate::model::accuracy_rule::Contacts::of(r.spec.damping.is_some_and(|d| d.dissipates())),
        ),
        "error_model_note": r.spec.damping.filter(|d| d.dissipates())
        .and_then(|d| crate::model::accuracy_rule::damped_note(d.restitution())),
        "wave_speed_m_s": r.wave_speed,
        "peak_force_n": r.peak_force,
        "peak_force_spread_rel": r.peak_force_spread,
        "measured_between": {
            "contacts": r.contacts,
            "particles": [[r.contacts[0], r.contacts[0] + 1], [r.contacts[1], r.contacts[1] + 1]],
            "peak_times_s": r.peak_times,
            "note": "contact c joins particles c and c+1; particle 0 is the striker, 1..=n the chain",
        },
        "lead_pulse": r.spec.lead.to_json(),
        "contacts_passed_over": r.passed_over,
        "nesterov_speed_m_s": r.theory_speed,
        "speed_over_nesterov": r.wave_speed / r.theory_speed,
    });
    crate::report::damping::annotate(
        &mut v,
        &crate::model::damping::DampingTable::uniform(r.spec.damping),
        r.dissipated_energy_j,
    );
    crate::report::provenance::annotate_chain(&mut v, &r.spec);
    v
}

/// `chain.csv`: `t_s`, then the velocity of every particle (`v0_m_s` is the striker), then every
/// contact force (`f0_1_n` joins the striker and particle 1), thinned to at most ~4000 rows.
pub fn chain_csv(r: &ChainRun) -> String {
    let n = r.spec.n;
    let every = r.times.len().div_ceil(4000).max(1);
    let mut s = String::from("t_s");
    for i in 0..=n {
        let _ = write!(s, ",v{i}_m_s");
    }
    for c in 0..n {
        let _ = write!(s, ",f{c}_{}_n", c + 1);
    }
    s.push('\n');
    for i in (0..r.times.len()).step_by(every) {
        let _ = write!(s, "{:e}", r.times[i]);
        for v in &r.velocities[i] {
            let _ = write!(s, ",{v:e}");
        }
        for f in &r.forces[i] {
            let _ = write!(s, ",{f:e}");
        }
        s.push('\n');
    }
    s
}

//! Runs a resolved crystal scene: assembly, time step, observers, the stopping rule, analysis.
//!
//! **Stopping rule** (when no end time is given): the run watches the sensors with the largest X
//! (the farthest from the impact; X16Y10 for the paper's set). For each of them it keeps the running
//! maximum `M` of `|a|`; the leading pulse has *passed* that sensor once `M` exceeds a floor of
//! [`SIGNAL_FLOOR`] × the striker's binary-collision peak acceleration (so rounding noise never
//! counts) and `|a|` has since fallen below [`PASS_FRACTION`] × `M`. When all of them have passed, at
//! `t_pass`, the run continues for a margin of [`MARGIN`] × `t_pass` to record the pulse's tail, and
//! ends at `t_end = (1 + MARGIN) t_pass`, rounded up to a whole step. A hard cap of [`T_CAP`] stops
//! runs where the pulse never arrives: when a watched sensor never rose above the floor by then,
//! the run fails ([`AppError::NoPulse`], exit 1: the rule could not fire, and a table of dashes
//! would be a silent wrong answer); one whose pulse never fell away is a note. In every run, a
//! sensor whose record never rose above the floor saw no pulse: its pulse is none, and a note
//! names it ([`CrystalRun::notes`]).
use crate::analysis::pulse::{
    FrontMetric, LEAD_FLOOR, Leading, Pulse, PulseRecord, PulseRecords, front_shape,
};
use crate::model::assemble::Assembled;
use crate::model::error::{AppError, AppResult};
use crate::model::pressed::assemble_pressed;
use crate::model::scene::Resolved;
use crate::model::timestep::{TimeScales, auto_dt, check_step_budget, peak_overlap};
use dem_core::{AccelerationSensors, Checks, ForceModel, Observer, Simulation, State, Vec2};
use indicatif::ProgressBar;
use std::time::Instant;

/// Fraction of the striker's peak acceleration below which a sensor is considered silent.
pub const SIGNAL_FLOOR: f64 = 1e-4;
/// The pulse has passed once `|a|` falls below this fraction of its running maximum.
pub const PASS_FRACTION: f64 = 0.2;
/// Extra time after the pass, as a fraction of the pass time.
pub const MARGIN: f64 = 1.0;
/// Hard cap on the simulated time of an automatically ended run, s.
pub const T_CAP: f64 = 0.05;

/// Something that also watches the run (a trajectory writer); errors are reported at the end.
pub trait FrameSink {
    /// Steps between frames.
    fn every(&self) -> u64;
    /// Writes one frame: step number, state, total compressive force per particle (N) and each
    /// particle's acceleration (m/s², force / mass, as the sensors record it).
    fn frame(&mut self, step: u64, state: &State, compressive_force: &[f64], accel: &[Vec2]);
}

/// One snapshot of the total compressive force field (eq. 3).
#[derive(Debug, Clone)]
pub struct FieldFrame {
    /// Time, s.
    pub t: f64,
    /// Per particle, N.
    pub force: Vec<f64>,
}

/// The outcome of a crystal run.
#[derive(Debug, Clone)]
pub struct CrystalRun {
    /// The scene.
    pub scene: Resolved,
    /// Time scales and the automatic step.
    pub scales: TimeScales,
    /// Step used, s.
    pub dt: f64,
    /// End time reached, s.
    pub t_end: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the time loop alone, s.
    pub wall_time_s: f64,
    /// Largest relative energy error seen (every 10 steps), of kinetic + potential + dissipated
    /// energy.
    pub energy_error: f64,
    /// Energy dissipated by damped contacts, J (0 without damping).
    pub dissipated_energy_j: f64,
    /// Why the run ended: `"t_end"`, `"pulse passed"` or `"cap"`.
    pub stop_reason: &'static str,
    /// Recorded times, s.
    pub times: Vec<f64>,
    /// Per sensor: `(ax, ay)` histories, m/s².
    pub traces: Vec<(Vec<f64>, Vec<f64>)>,
    /// Per sensor: the sensor force history, N, when the scene asks for it
    /// ([`Resolved::sensor_force`]; [`dem_core::ForceModel::sensor_force`] along x, the
    /// striker's direction), at the times of [`CrystalRun::times`].
    pub sensor_forces: Option<Vec<Vec<f64>>>,
    /// The summary's `precompression` block, for a crystal started from its static equilibrium
    /// under pressing walls ([`crate::model::pressed::PressedCrystal::to_json`]).
    pub precompression: Option<serde_json::Value>,
    /// Per sensor: the leading pulse (by the scene's rule, [`Resolved::lead`]).
    pub pulses: Vec<Option<Pulse>>,
    /// Every pulse record (sensors and profile lines): the taken pulse, what it passed over,
    /// and the distinct pulses that comparisons pair by time.
    pub records: PulseRecords,
    /// The rule's floor and box setting (for records analysed after the run, e.g. ensembles).
    pub leading: Leading,
    /// The X8 column (rows 1..ny): leading pulses (for the front shape and the X1 profile).
    pub column: Vec<Option<Pulse>>,
    /// Column used for `column`.
    pub column_x: usize,
    /// The mid row `Y = ny/2` (X = 1..nx): leading pulses (X2 profile).
    pub row: Vec<Option<Pulse>>,
    /// The 45° line from X2Y(ny/2) towards Y1 (X3 profile): positions and pulses.
    pub diagonal: Vec<((usize, usize), Option<Pulse>)>,
    /// Front shape and its metric.
    pub front: FrontMetric,
    /// Force-field snapshots.
    pub fields: Vec<FieldFrame>,
    /// Initial positions, m, and radii, m, of all particles (the maps' geometry).
    pub positions: Vec<Vec2>,
    /// Radii, m.
    pub radii: Vec<f64>,
    /// Species of all particles.
    pub species: Vec<u32>,
    /// What the run itself found implausible (sensors that saw no pulse, a stopping rule that
    /// never fired), one line each.
    pub notes: Vec<String>,
}

impl CrystalRun {
    /// Every warning of the run: the scene's ([`Resolved::warnings`]), then the run's own notes.
    pub fn warnings(&self) -> Vec<String> {
        self.scene
            .warnings
            .iter()
            .chain(&self.notes)
            .cloned()
            .collect()
    }

    /// Index of the sensor named `name`.
    pub fn sensor(&self, name: &str) -> Option<usize> {
        self.scene.sensors.iter().position(|s| s.name == name)
    }
}

struct PulseWatch {
    names: Vec<String>,
    particles: Vec<usize>,
    floor: f64,
    running_max: Vec<f64>,
    passed_at: Vec<Option<f64>>,
    interval: u64,
}

impl PulseWatch {
    fn t_pass(&self) -> Option<f64> {
        self.passed_at
            .iter()
            .try_fold(0.0f64, |acc, p| p.map(|t| acc.max(t)))
    }
}

impl Observer for PulseWatch {
    fn wants(&self, step: u64) -> bool {
        step.is_multiple_of(self.interval)
    }
    fn observe(&mut self, _step: u64, state: &State, forces: &[Vec2], _m: &ForceModel) {
        for (k, &p) in self.particles.iter().enumerate() {
            let a = (forces[p] * state.inv_mass()[p]).norm();
            if a > self.running_max[k] {
                self.running_max[k] = a;
            }
            let m = self.running_max[k];
            if self.passed_at[k].is_none() && m > self.floor && a < PASS_FRACTION * m {
                self.passed_at[k] = Some(state.time());
            }
        }
    }
}

/// Records the sensor force ([`dem_core::ForceModel::sensor_force`] along x) of the sensor
/// particles at the acceleration sensors' steps; off (wants nothing) unless asked.
struct ForceSensors {
    on: bool,
    interval: u64,
    particles: Vec<usize>,
    values: Vec<Vec<f64>>,
}

impl Observer for ForceSensors {
    fn wants(&self, step: u64) -> bool {
        self.on && step.is_multiple_of(self.interval)
    }
    fn observe(&mut self, _step: u64, state: &State, _f: &[Vec2], model: &ForceModel) {
        let f = model.sensor_force(state, Vec2::new(1.0, 0.0));
        for (v, &p) in self.values.iter_mut().zip(&self.particles) {
            v.push(f[p]);
        }
    }
}

struct FieldRecorder {
    targets: Option<Vec<u64>>,
    every: u64,
    frames: Vec<FieldFrame>,
}

impl Observer for FieldRecorder {
    fn wants(&self, step: u64) -> bool {
        match &self.targets {
            Some(t) => t.binary_search(&step).is_ok(),
            None => step.is_multiple_of(self.every),
        }
    }
    fn observe(&mut self, _step: u64, state: &State, _f: &[Vec2], model: &ForceModel) {
        self.frames.push(FieldFrame {
            t: state.time(),
            force: model.compressive_force(state),
        });
    }
}

struct SinkObserver<'a> {
    sink: Option<&'a mut dyn FrameSink>,
}

impl Observer for SinkObserver<'_> {
    fn wants(&self, step: u64) -> bool {
        self.sink
            .as_ref()
            .is_some_and(|s| step.is_multiple_of(s.every()))
    }
    fn observe(&mut self, step: u64, state: &State, f: &[Vec2], model: &ForceModel) {
        if let Some(s) = self.sink.as_mut() {
            let accel: Vec<Vec2> = f
                .iter()
                .zip(state.inv_mass())
                .map(|(f, w)| f * *w)
                .collect();
            s.frame(step, state, &model.compressive_force(state), &accel);
        }
    }
}

/// The automatic time scales of a scene (without running it).
pub fn time_scales(a: &Assembled, v: f64) -> TimeScales {
    auto_dt(&a.scales, v)
}

/// The pulse records of every recorded trace of `|a|` by `rule` (in a box the paper's rule is
/// [`crate::analysis::pulse::leading_pulse_in_box`] against the fixed floor; free crystals, no
/// reflections, [`crate::analysis::pulse::leading_pulse`]).
fn records_of(sensors: &AccelerationSensors, rule: &Leading) -> Vec<PulseRecord> {
    let t = sensors.times();
    (0..sensors.len())
        .map(|k| {
            let s = sensors.series(k);
            let m: Vec<f64> = s.iter().map(|a| a.norm()).collect();
            rule.analyse(t, &m)
        })
        .collect()
}

/// Runs a scene. `progress` (if any) is advanced in steps; `sink` receives trajectory frames.
pub fn run_crystal(
    scene: &Resolved,
    progress: Option<&ProgressBar>,
    sink: Option<&mut dyn FrameSink>,
) -> AppResult<CrystalRun> {
    // A precompressed crystal is solved once: its equilibrium starts the run and its summary
    // block travels with the run.
    let (assembled, precompression) = match scene.precompression {
        Some(_) => {
            let p = assemble_pressed(scene)?;
            let block = p.to_json();
            (p.assembled, Some(block))
        }
        None => (crate::model::assemble::assemble(scene)?, None),
    };
    let (mut run, _) = run_assembled(scene, assembled, progress, sink)?;
    run.precompression = precompression;
    Ok(run)
}

/// Runs an impact from an assembled system (as [`run_crystal`] does from the scene's ideal
/// crystal; e.g. a settled realization of [`crate::run::settle`]). The time is the state's own (zero
/// at impact). Returns the run and the system as it is at the end (state and forces), for a
/// further impact on the same realization.
pub fn run_assembled(
    scene: &Resolved,
    mut a: Assembled,
    progress: Option<&ProgressBar>,
    sink: Option<&mut dyn FrameSink>,
) -> AppResult<(CrystalRun, Assembled)> {
    let scales = time_scales(&a, scene.striker_velocity);
    let dt = scene.dt.unwrap_or_else(|| {
        scales.dt
            * crate::model::accuracy_rule::factor(
                scene.integrator.name(),
                scene.accuracy,
                crate::model::accuracy_rule::Contacts::of(scene.damping.dissipates()),
            )
    });
    check_step_budget(dt, scene.t_end.unwrap_or(T_CAP))?;
    let n = a.state.len();
    let positions = a.state.pos().to_vec();
    let radii = a.state.radius().to_vec();
    let species = a.state.species().to_vec();

    let sensor_particles: Vec<usize> = scene.sensors.iter().map(|s| a.sphere(s.x, s.y)).collect();
    let names = scene.sensors.iter().map(|s| s.name.clone()).collect();
    let sensors =
        AccelerationSensors::new(names, sensor_particles.clone(), scene.sensor_interval, n)
            .map_err(AppError::Model)?;

    // Profile lines, recorded internally.
    let column_x = 8.min(scene.nx);
    let yc = scene.ny / 2;
    let col: Vec<(usize, usize)> = (1..=scene.ny).map(|y| (column_x, y)).collect();
    let row: Vec<(usize, usize)> = (1..=scene.nx).map(|x| (x, yc)).collect();
    let diag: Vec<(usize, usize)> = (0..)
        .map(|k| (2 + k, yc as i64 - k as i64))
        .take_while(|&(x, y)| x <= scene.nx && y >= 1)
        .map(|(x, y)| (x, y as usize))
        .collect();
    let profile_pos: Vec<(usize, usize)> = col.iter().chain(&row).chain(&diag).cloned().collect();
    let profile = AccelerationSensors::new(
        profile_pos
            .iter()
            .map(|(x, y)| format!("X{x}Y{y}"))
            .collect(),
        profile_pos.iter().map(|&(x, y)| a.sphere(x, y)).collect(),
        scene.sensor_interval,
        n,
    )
    .map_err(AppError::Model)?;

    // Stopping rule: the sensors with the largest X.
    let far_x = scene
        .sensors
        .iter()
        .map(|s| s.x)
        .max()
        .expect("at least one sensor");
    let (far_names, far): (Vec<String>, Vec<usize>) = scene
        .sensors
        .iter()
        .zip(&sensor_particles)
        .filter(|(s, _)| s.x == far_x)
        .map(|(s, &p)| (s.name.clone(), p))
        .unzip();
    // The striker's peak acceleration in a binary collision with one edge sphere: the scale of
    // the signals, against which the silence floor is set.
    let k_ss = a.striker_contact.k;
    let m_s = scene.striker.mass;
    let d_max = peak_overlap(k_ss, a.striker_contact.mu, scene.striker_velocity);
    let a0 = k_ss * d_max.powf(1.5) / m_s;
    let watch = PulseWatch {
        floor: SIGNAL_FLOOR * a0,
        running_max: vec![0.0; far.len()],
        passed_at: vec![None; far.len()],
        names: far_names,
        particles: far,
        interval: 1,
    };
    let fields = FieldRecorder {
        targets: scene.field_times.as_ref().map(|ts| {
            let mut v: Vec<u64> = ts.iter().map(|t| (t / dt).round() as u64).collect();
            v.sort_unstable();
            v.dedup();
            v
        }),
        every: ((scene.field_every_s / dt).round() as u64).max(1),
        frames: Vec::new(),
    };
    let integrator = scene.integrator.build();
    let model = crate::model::precision::model_at(scene.precision, &a.model, a.state.pos())?;
    let mut sim = Simulation::new(a.state.clone(), model, integrator, dt)
        .and_then(|s| {
            s.with_checks(Checks {
                finite_every: 1,
                energy_every: 10,
                energy_tolerance: 1e-2,
                ..Checks::default()
            })
        })
        .map_err(AppError::Model)?;
    let forces = ForceSensors {
        on: scene.sensor_force,
        interval: scene.sensor_interval,
        values: vec![Vec::new(); sensor_particles.len()],
        particles: sensor_particles.clone(),
    };
    let mut obs = (
        (sensors, profile),
        ((watch, fields), (SinkObserver { sink }, forces)),
    );

    let chunk = 200u64;
    let start = Instant::now();
    let mut stop_reason = "t_end";
    let mut cap_notes = Vec::new();
    let total_steps = match scene.t_end {
        Some(te) => ((te / dt).round() as u64).max(1),
        None => {
            if let Some(p) = progress {
                // The end is not known yet: show the cap, and say so.
                p.set_length(((T_CAP / dt) as u64).max(1));
                p.set_message("(cap; the run ends when the pulse has passed)");
            }
            let cap_steps = (T_CAP / dt).ceil() as u64;
            loop {
                crate::model::interrupt::check()?;
                let todo = chunk.min(cap_steps - sim.steps());
                sim.run(todo, &mut obs).map_err(AppError::Run)?;
                if let Some(p) = progress {
                    p.set_position(sim.steps());
                }
                if let Some(tp) = obs.1.0.0.t_pass() {
                    stop_reason = "pulse passed";
                    let te = (1.0 + MARGIN) * tp;
                    break ((te / dt).ceil() as u64).max(sim.steps());
                }
                if sim.steps() >= cap_steps {
                    stop_reason = "cap";
                    cap_notes = never_passed(&obs.1.0.0, a0)?;
                    break cap_steps;
                }
            }
        }
    };
    if let Some(p) = progress {
        p.set_length(total_steps);
        p.set_message("");
    }
    while sim.steps() < total_steps {
        crate::model::interrupt::check()?;
        let todo = chunk.min(total_steps - sim.steps());
        sim.run(todo, &mut obs).map_err(AppError::Run)?;
        if let Some(p) = progress {
            p.set_position(sim.steps());
        }
    }
    let wall_time_s = start.elapsed().as_secs_f64();
    let stats = sim.stats();
    // One last energy comparison at the final state (the periodic checks may have missed it).
    let e_end = sim.accounted_energy();
    let energy_error = match stats.initial_energy {
        Some(e0) if e0 != 0.0 => stats.max_energy_error.max(((e_end - e0) / e0).abs()),
        _ => stats.max_energy_error,
    };
    let t_end = sim.state().time();
    let steps = sim.steps();
    let ((sensors, profile), ((_, fields), (_, forces))) = obs;
    let model;
    (a.state, model, _) = sim.into_parts();
    // An f32 run hands back the f64 model it was built from (a further impact re-derives the
    // f32 one, with the positions it starts from as reference sites).
    if scene.precision == crate::model::precision::Precision::F64 {
        a.model = model;
    }

    let times = sensors.times().to_vec();
    let traces = (0..sensors.len())
        .map(|k| {
            let s = sensors.series(k);
            (
                s.iter().map(|v| v.x).collect(),
                s.iter().map(|v| v.y).collect(),
            )
        })
        .collect();
    // In a box, the leading pulse against a fixed scale, so that reflections and the record's
    // length do not move it (see `analysis::leading_pulse_in_box`); free crystals keep the
    // record-relative definition (the two differ at a few profile positions of delrin–steel
    // and delrin–PTFE, none of the paper's sensors). The same floor makes the distinct pulses
    // of both (what a choice passed over, what comparisons pair by time).
    // A force history is external but no wall: the free crystal's rule still applies.
    let boxed = a.model.terms().iter().any(|t| {
        t.external()
            && t.as_any()
                .downcast_ref::<crate::model::force_history::ForceHistoryTerm>()
                .is_none()
    });
    let leading = scene.lead.leading(LEAD_FLOOR * a0, boxed);
    let sensor_records = records_of(&sensors, &leading);
    let mut pulses: Vec<Option<Pulse>> = sensor_records.iter().map(PulseRecord::pulse).collect();
    let mut notes = silent_sensors(scene, &sensors, &mut pulses, a0, t_end, stop_reason);
    notes.extend(cap_notes);
    let mut prof = records_of(&profile, &leading);
    let diagonal = prof.split_off(col.len() + row.len());
    let row_records = prof.split_off(col.len());
    let records = PulseRecords {
        sensors: sensor_records,
        column: prof,
        row: row_records,
        diagonal,
    };
    let taken =
        |r: &[PulseRecord]| -> Vec<Option<Pulse>> { r.iter().map(PulseRecord::pulse).collect() };
    let (pc, pr, pd) = (
        taken(&records.column),
        taken(&records.row),
        taken(&records.diagonal),
    );
    let peaks: Vec<f64> = pc.iter().map(|p| p.map_or(0.0, |p| p.peak)).collect();
    let front = front_shape(&peaks);
    let run = CrystalRun {
        scene: scene.clone(),
        scales,
        dt,
        t_end,
        steps,
        wall_time_s,
        energy_error,
        dissipated_energy_j: stats.dissipated_energy,
        stop_reason,
        times,
        traces,
        sensor_forces: scene.sensor_force.then_some(forces.values),
        precompression: None,
        pulses,
        records,
        leading,
        column: pc,
        column_x,
        row: pr,
        diagonal: diag.into_iter().zip(pd).collect(),
        front,
        fields: fields.frames,
        positions,
        radii,
        species,
        notes,
    };
    Ok((run, a))
}

/// At the cap: a watched sensor that never rose above the silence floor is a failure (the
/// stopping rule could not fire: there was no pulse to pass); one whose pulse never fell away
/// is a note.
fn never_passed(w: &PulseWatch, a0: f64) -> AppResult<Vec<String>> {
    let names = |pick: &dyn Fn(usize) -> bool| -> Vec<&str> {
        (0..w.names.len())
            .filter(|&k| pick(k))
            .map(|k| w.names[k].as_str())
            .collect()
    };
    let silent = names(&|k| w.running_max[k] <= w.floor);
    if !silent.is_empty() {
        return Err(AppError::NoPulse(format!(
            "sensor(s) {} (watched by the stopping rule) never saw a pulse before the {T_CAP} s cap: \
             |a| stayed below the silence floor {:.3e} m/s^2 ({SIGNAL_FLOOR:e} x the striker's \
             binary-collision peak {a0:.3e} m/s^2), so the wave never reached them; nothing of \
             this run is written (a fixed end time, --t-end or run.t_end, records the traces anyway)",
            silent.join(", "),
            w.floor
        )));
    }
    let held = names(&|k| w.passed_at[k].is_none());
    Ok((!held.is_empty())
        .then(|| {
            format!(
                "the stopping rule never fired: at {} |a| never fell below {PASS_FRACTION} x its \
                 maximum, and the run ended on the {T_CAP} s cap",
                held.join(", ")
            )
        })
        .into_iter()
        .collect())
}

/// Sensors whose record never rose above the silence floor ([`SIGNAL_FLOOR`] × the striker's
/// peak `a0`) saw no pulse: whatever the pulse rule found there is rounding noise, so their
/// pulse is none; one note names them and says why.
fn silent_sensors(
    scene: &Resolved,
    sensors: &AccelerationSensors,
    pulses: &mut [Option<Pulse>],
    a0: f64,
    t_end: f64,
    stop_reason: &str,
) -> Vec<String> {
    let floor = SIGNAL_FLOOR * a0;
    let mut silent = Vec::new();
    for (k, p) in pulses.iter_mut().enumerate() {
        let top = sensors
            .series(k)
            .iter()
            .map(|a| a.norm())
            .fold(0.0, f64::max);
        if p.is_none() || top <= floor {
            *p = None;
            silent.push(scene.sensors[k].name.as_str());
        }
    }
    (!silent.is_empty())
        .then(|| {
            format!(
                "sensor(s) {} saw no pulse: |a| stayed below the silence floor {floor:.3e} m/s^2 \
                 ({SIGNAL_FLOOR:e} x the striker's binary-collision peak) up to t = {t_end:.4e} s \
                 (stop: {stop_reason}); their peaks and arrivals are null",
                silent.join(", ")
            )
        })
        .into_iter()
        .collect()
}

//! Settling a realization in its box, the paper's procedure (section II.B.2), then striking it.
//!
//! Radii drawn about their nominal values ([`crate::model::disorder`]) and placed on the ideal sites leave
//! gaps and overlaps. The crystal is enclosed in a box of four flat walls at the nominal outline
//! plus a clearance (the struck-edge wall has an opening for the striker over the two middle rows,
//! see [`crate::model::assemble::BoxWalls`]); a uniform gravity field packs the particles towards one
//! wall while viscous damping (`−c m v`) removes the motion; gravity is then ramped down to zero,
//! and the damped crystal relaxes until it is at rest. The striker is finally placed touching the
//! two struck edge spheres where they actually are, with zero overlap, and the impact runs as for
//! the ideal crystal ([`crate::run::crystal::run_assembled`]) in the same box, without gravity or damping.
//!
//! **Schedule** (times from the start of settling): gravity at full strength and damping at rate
//! `c` until `hold`, gravity falling linearly to zero at `hold + ramp` while damping stays on,
//! then damped relaxation until at rest. With `[settling] method = "fire"` the last stage is FIRE
//! instead ([`crate::run::fire`]: no viscous damping, same rest criteria), from the state and the
//! step at the end of the ramp.
//!
//! **At rest** (checked every [`CHECK_EVERY`] steps once gravity is zero): the kinetic energy is
//! below `kinetic_tolerance` × the striker's kinetic energy, and the largest net force on any
//! particle is below `force_tolerance` × the striker's force scale `F₀ = k δ_max^{3/2}` (the peak
//! force of the striker's binary collision with one edge sphere). The remaining velocities are
//! then set to zero (with the default kinetic tolerance 1e-8 a particle of the striker's mass
//! moves at most at 1e-4 of the striker's speed; 1e-6 let the crystal stop while still creeping
//! back from gravity's compression: docs/disorder.md, "The ideal reference"). A settling
//! that is not at rest by `max_time` is an error.
//!
//! **Time step**: settling needs only the accuracy a rest state requires, so velocity Verlet runs
//! at the largest stable step of the current state, updated every [`CHECK_EVERY`] steps:
//! `dt = safety · 2/ω̂` (safety 0.8 by default), where `ω̂² = max_i Σ_c k_c (1/m_i + 1/√(m_i m_j))`
//! is a Gershgorin bound (never below the true highest frequency) of `M^{-1/2} K M^{-1/2}`, with each
//! contact's (walls included) tangent stiffness `k_c = 1.5 k δ^{1/2}` taken at its current overlap,
//! or at the overlap of twice a row's weight while gravity acts, or of the rest criterion's force,
//! whichever is largest (so that a contact about to close is allowed for); capped by `c·dt ≤ 1`
//! and by `ramp/20`. Note that the rest state of a frustrated packing is not unique: settling
//! paths that differ only in their steps end in slightly different rest states (a few % in
//! single-member peaks), which is part of the ensembles' scatter.
use crate::model::assemble::{Assembled, BoxWalls, assemble_with};
use crate::model::error::{AppError, AppResult, num};
use crate::model::fire::SettlingMethod;
use crate::model::realization::{Realization, realize};
use crate::model::scene::Resolved;
use crate::model::timestep::peak_overlap;
use crate::run::crystal::{CrystalRun, run_assembled};
use crate::run::fire::{Rest, relax, step_cap};
use dem_contacts::{Hertz, HertzParams, TensionCutoff};
use dem_core::{Checks, ContactList, Ramp, Simulation, UniformAcceleration, Vec2, ViscousDamping};
use dem_integrators::VelocityVerlet;
use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Steps between two rest checks and time-step updates.
pub const CHECK_EVERY: u64 = 10;
/// A contact counts as open when its gap exceeds this fraction of the striker's peak overlap
/// `δ_max` (15.8 µm for steel at 0.73 m/s), and as pre-compressed when its overlap does: 1 % of
/// the overlaps the wave makes, far below the tolerances' micrometres, far above the nanometre
/// rebounds of contacts that were unloaded when gravity went.
pub const CONTACT_THRESHOLD: f64 = 0.01;

/// The settled state, as reported per member.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SettledReport {
    /// Realization index.
    pub realization: u64,
    /// Impacts this realization had before this settling (0: freshly realized).
    pub impacts_before: usize,
    /// Crystal contacts (sphere–sphere, sphere–cylinder) with a gap above [`CONTACT_THRESHOLD`] · δ_max.
    pub open_contacts: usize,
    /// Largest gap, m (0 when none is open).
    pub largest_gap_m: f64,
    /// Crystal contacts with an overlap above [`CONTACT_THRESHOLD`] · δ_max (loaded before the impact).
    pub precompressed_contacts: usize,
    /// Largest overlap, m.
    pub largest_overlap_m: f64,
    /// Sphere–wall contacts with an overlap above [`CONTACT_THRESHOLD`] · δ_max.
    pub loaded_wall_contacts: usize,
    /// Largest compressive force on a particle at rest (eq. 3), N.
    pub largest_contact_force_n: f64,
    /// Largest net force on a particle at the end, over the striker's force scale.
    pub residual_force_rel: f64,
    /// Kinetic energy at the end (before zeroing), over the striker's kinetic energy.
    pub kinetic_energy_rel: f64,
    /// Steps of the settling.
    pub settling_steps: u64,
    /// Simulated settling time, s.
    pub settling_time_s: f64,
    /// Wall time of the settling, s.
    pub settling_wall_time_s: f64,
    /// Smallest and largest adaptive step used, s.
    pub dt_range_s: [f64; 2],
    /// The striker's centre relative to its place at the ideal crystal, m.
    pub striker_offset_m: [f64; 2],
    /// Largest displacement of a particle from its ideal site, m.
    pub largest_displacement_m: f64,
}

/// A settled system ready to strike: striker placed touching the two struck edge spheres, moving
/// at the striker speed; everything else at rest; time zero.
#[derive(Debug, Clone)]
pub struct Member {
    /// The system (box walls included; no gravity, no damping).
    pub assembled: Assembled,
    /// The realization's radii.
    pub realization: Realization,
    /// What settling reached.
    pub report: SettledReport,
}

/// The system after an impact, for the next settling of the same realization (SR-MI).
#[derive(Debug, Clone)]
pub struct AfterImpact {
    /// The system at the end of the impact run.
    pub assembled: Assembled,
    /// The realization's radii.
    pub realization: Realization,
    /// Impacts so far.
    pub impacts: usize,
}

/// The box of a member: the scene's wall material (or the sphere material), the settling's
/// clearance, four walls.
pub fn member_box(scene: &Resolved) -> BoxWalls {
    BoxWalls {
        material: scene.walls.map_or(scene.sphere, |(m, _)| m),
        gap: scene.settling.clearance,
        struck_wall: true,
    }
}

/// Realization `realization` of the scene, settled in its box, striker placed (zero tolerance,
/// or a scene without `[disorder]`, gives the ideal reference under the same conditions).
pub fn settle_member(scene: &Resolved, realization: u64) -> AppResult<Member> {
    if scene.force_history.is_some() {
        return Err(AppError::invalid(
            "excitation.kind",
            "force-history",
            "\"striker\" for a settled member (an ensemble's impacts are a striker's)",
        ));
    }
    let radii = realize(scene, realization)?;
    let a = assemble_with(&elastic(scene), &radii, Some(member_box(scene)))?;
    settle(scene, a, radii, 0)
}

/// The scene without contact damping: a member settles on the elastic contacts (the settling's
/// own viscous damping brings it to rest, as without contact damping), and only its impacts
/// run with the scene's damped ones ([`impact`]).
pub fn elastic(scene: &Resolved) -> Resolved {
    let mut s = scene.clone();
    s.damping = Default::default();
    s
}

/// The ideal reference under the members' conditions: nominal radii, same box, same settling.
pub fn ideal_member(scene: &Resolved) -> AppResult<Member> {
    let mut s = scene.clone();
    s.disorder = None;
    settle_member(&s, 0)
}

/// One impact from a settled member, with the same runner, sensors and analysis as the ideal runs.
pub fn impact(
    scene: &Resolved,
    member: &Member,
    progress: Option<&ProgressBar>,
) -> AppResult<(CrystalRun, AfterImpact)> {
    let mut a = member.assembled.clone();
    if scene.damping.is_damped() {
        // The same bodies, box and contacts with the damped law; back to the elastic ones for
        // a resettling afterwards.
        a.model = assemble_with(scene, &member.realization, Some(member_box(scene)))?.model;
    }
    let (run, mut end) = run_assembled(scene, a, progress, None)?;
    if scene.damping.is_damped() {
        end.model = member.assembled.model.clone();
    }
    Ok((
        run,
        AfterImpact {
            assembled: end,
            realization: member.realization.clone(),
            impacts: member.report.impacts_before + 1,
        },
    ))
}

/// SR-MI: the striker removed, the crystal brought back to rest (damping, and gravity again as
/// in the first settling), the striker reset.
pub fn resettle(scene: &Resolved, after: AfterImpact) -> AppResult<Member> {
    settle(scene, after.assembled, after.realization, after.impacts)
}

/// The striker's force and energy scales: `F₀ = k δ_max^{3/2}` and `½ m v²`.
fn striker_scales(scene: &Resolved, a: &Assembled) -> (f64, f64) {
    let c = a.striker_contact;
    let v = scene.striker_velocity;
    let f0 = c.k * peak_overlap(c.k, c.mu, v).powf(1.5);
    let m = a.bodies[striker_of(a)].mass;
    (f0, 0.5 * m * v * v)
}

/// The striker's index. Settling refuses a force history first ([`settle_member`]), so every
/// assembly that reaches here has a striker body.
fn striker_of(a: &Assembled) -> usize {
    a.striker
        .expect("settle_member refuses a force history: a settled member has a striker")
}

fn park_striker(a: &mut Assembled) {
    let si = striker_of(a);
    let r = a.bodies[si].radius;
    let (time, pos, vel, _) = a.state.kinematics_mut();
    *time = 0.0;
    // Far from the crystal: no contact with the edge spheres while settling.
    pos[si] = Vec2::new(-20.0 * r, 0.0);
    vel[si] = Vec2::zeros();
}

/// The striker's centre touching the two middle edge spheres with zero overlap, on the impact side.
fn striker_position(a: &Assembled, ny: usize) -> Vec2 {
    let i1 = a.sphere(1, ny / 2);
    let i2 = a.sphere(1, ny / 2 + 1);
    let pos = a.state.pos();
    let (c1, c2) = (pos[i1], pos[i2]);
    let rs = a.bodies[striker_of(a)].radius;
    let (d1, d2) = (rs + a.bodies[i1].radius, rs + a.bodies[i2].radius);
    let u = c2 - c1;
    let d = u.norm();
    let u = u / d;
    let along = (d1 * d1 - d2 * d2 + d * d) / (2.0 * d);
    let h = (d1 * d1 - along * along).max(0.0).sqrt();
    let perp = Vec2::new(u.y, -u.x);
    let p = c1 + u * along;
    let (pa, pb) = (p + perp * h, p - perp * h);
    if pa.x < pb.x { pa } else { pb }
}

fn hertz_list(a: &Assembled) -> &ContactList<TensionCutoff<Hertz>> {
    a.model
        .find::<ContactList<TensionCutoff<Hertz>>>()
        .expect("the crystal's contacts are one Hertz list")
}

/// The tangent stiffness of a Hertz contact at `overlap`, or at the overlap `force_floor` causes.
fn k_lin(k: f64, overlap: f64, force_floor: f64) -> f64 {
    let floor = (force_floor / k).powf(2.0 / 3.0);
    1.5 * k * overlap.max(floor).max(0.0).sqrt()
}

/// The largest stable settling step of the current state (see the module docs): a Gershgorin
/// bound of the highest frequency of `M^{-1/2} K M^{-1/2}`, with every contact's tangent stiffness
/// `1.5 k δ^{1/2}` taken at its current overlap or at the overlap that `force_floor` would cause,
/// whichever is larger (so that a contact about to close under gravity is allowed for).
fn stable_dt(
    a: &Assembled,
    pos: &[Vec2],
    walls: &WallGeometry,
    force_floor: f64,
    cap: f64,
    safety: f64,
) -> f64 {
    let m: Vec<f64> = a.bodies.iter().map(|b| b.mass).collect();
    let list = hertz_list(a);
    let mut row = vec![0.0f64; pos.len()];
    for (c, (&[i, j], p)) in list.pairs().iter().zip(list.params()).enumerate() {
        let (i, j) = (i as usize, j as usize);
        if i == striker_of(a) || j == striker_of(a) {
            continue;
        }
        let kc = k_lin(p.k, list.overlap(c, pos), force_floor);
        let off = kc / (m[i] * m[j]).sqrt();
        row[i] += kc / m[i] + off;
        row[j] += kc / m[j] + off;
    }
    walls.for_each_overlap(a, pos, |i, overlap| {
        row[i] += k_lin(walls.k, overlap, force_floor) / m[i];
    });
    let w2 = row.iter().cloned().fold(0.0, f64::max);
    if w2 > 0.0 {
        (safety * 2.0 / w2.sqrt()).min(cap)
    } else {
        cap
    }
}

/// The member box's walls as geometry (for the step bound and the report).
struct WallGeometry {
    ext: f64,
    far: f64,
    struck: f64,
    nx: usize,
    ny: usize,
    /// Hertz constant of a nominal sphere on a wall.
    k: f64,
}

impl WallGeometry {
    fn new(scene: &Resolved, a: &Assembled) -> WallGeometry {
        let r = scene.radius;
        let g = scene.settling.clearance;
        WallGeometry {
            ext: scene.ny as f64 * r + g,
            far: (2 * scene.nx - 1) as f64 * r + g,
            struck: -r - g,
            nx: scene.nx,
            ny: scene.ny,
            k: a.scales.last().map_or(0.0, |c| c.k),
        }
    }

    /// Calls `visit(particle, overlap)` for every sphere–wall contact of the box.
    fn for_each_overlap(&self, a: &Assembled, pos: &[Vec2], mut visit: impl FnMut(usize, f64)) {
        let (nx, ny) = (self.nx, self.ny);
        for x in 1..=nx {
            for y in 1..=ny {
                if !(x == 1 || x == nx || y == 1 || y == ny) {
                    continue;
                }
                let i = a.sphere(x, y);
                let (p, ri) = (pos[i], a.bodies[i].radius);
                if y == 1 {
                    visit(i, ri - (p.y + self.ext));
                }
                if y == ny {
                    visit(i, ri - (self.ext - p.y));
                }
                if x == nx {
                    visit(i, ri - (self.far - p.x));
                }
                if x == 1 {
                    visit(i, ri - (p.x - self.struck));
                }
            }
        }
    }
}

fn settle(
    scene: &Resolved,
    mut a: Assembled,
    realization: Realization,
    impacts_before: usize,
) -> AppResult<Member> {
    let st = &scene.settling;
    park_striker(&mut a);
    let (f0, e0) = striker_scales(scene, &a);
    let masses: Vec<f64> = a.bodies.iter().map(|b| b.mass).collect();
    let mut on_crystal = masses.clone();
    on_crystal[striker_of(&a)] = 0.0;
    let walls = WallGeometry::new(scene, &a);
    let mut model = a.model.clone();
    model.push(Box::new(UniformAcceleration {
        acceleration: st.gravity_direction.unit() * st.gravity,
        mass: on_crystal.clone(),
        ramp: Ramp {
            start: st.hold,
            end: st.hold + st.ramp,
        },
    }));

    model.push(Box::new(ViscousDamping {
        rate: st.damping,
        mass: masses.clone(),
        ramp: Ramp::NONE,
    }));
    let cap = (1.0 / st.damping).min(st.ramp / 20.0);
    let start = Instant::now();
    // A contact open now may close within one check interval: every contact's stiffness is taken
    // at least at the force it would carry under gravity (twice a row's or a column's weight, a
    // bound for the load a contact of a packed lattice carries) and never below the rest
    // criterion's force.
    let weight = on_crystal.iter().sum::<f64>() * st.gravity * 2.0 / scene.nx.min(scene.ny) as f64;
    let rest_force = st.force_tolerance * f0;
    let gravity_ramp = Ramp {
        start: st.hold,
        end: st.hold + st.ramp,
    };
    let dt0 = stable_dt(
        &a,
        a.state.pos(),
        &walls,
        weight.max(rest_force),
        cap,
        st.dt_safety,
    );
    let mut sim = Simulation::new(a.state.clone(), model, VelocityVerlet::new(), dt0)
        .and_then(|s| {
            s.with_checks(Checks {
                finite_every: CHECK_EVERY,
                energy_every: 0,
                energy_tolerance: 1.0,
                ..Checks::default()
            })
        })
        .map_err(AppError::Model)?;
    let mut dt_range = [dt0, dt0];
    let g_off = st.hold + st.ramp;
    let handover = loop {
        crate::model::interrupt::check()?;
        sim.run(CHECK_EVERY, &mut ()).map_err(AppError::Run)?;
        let t = sim.state().time();
        if t >= g_off {
            if st.method == SettlingMethod::Fire {
                break None;
            }
            let kinetic = sim.state().kinetic_energy() / e0;
            let forces = sim.current_forces();
            let residual = forces.iter().map(|f| f.norm()).fold(0.0, f64::max) / f0;
            if kinetic < st.kinetic_tolerance && residual < st.force_tolerance {
                break Some((residual, kinetic));
            }
        }
        if t >= st.max_time {
            return Err(AppError::NotSettled(format!(
                "realization {} not at rest after settling.max_time = {} s (kinetic energy {:.3e}, \
                 residual force {:.3e} of the striker's, fastest particle {} at {:?}); raise \
                 settling.max_time or settling.damping",
                realization.index,
                num(st.max_time),
                sim.state().kinetic_energy() / e0,
                sim.current_forces()
                    .iter()
                    .map(|f| f.norm())
                    .fold(0.0, f64::max)
                    / f0,
                sim.state().fastest_particle(),
                sim.state().pos()[sim.state().fastest_particle()],
            )));
        }
        let floor = (weight * gravity_ramp.scale(t)).max(rest_force);
        let mut dt = stable_dt(&a, sim.state().pos(), &walls, floor, cap, st.dt_safety);
        // Land on the end of the ramp rather than stepping over it by a large step.
        if t < g_off && t + dt * CHECK_EVERY as f64 > g_off {
            dt = ((g_off - t) / CHECK_EVERY as f64).max(dt * 1e-3);
        }
        sim.set_dt(dt).map_err(AppError::Model)?;
        dt_range = [dt_range[0].min(dt), dt_range[1].max(dt)];
    };
    let mut settling_steps = sim.steps();
    let dt_handover = sim.dt();
    let (mut state, _, _) = sim.into_parts();
    let (residual, kinetic) = match handover {
        Some(done) => done,
        None => {
            let rest = Rest {
                energy_scale: e0,
                force_scale: f0,
                kinetic_tolerance: st.kinetic_tolerance,
                force_tolerance: st.force_tolerance,
                max_time: st.max_time,
                max_steps: step_cap(state.time(), dt_handover, st.max_time),
                check_every: CHECK_EVERY,
            };
            // Without damping or gravity the only limit is the contacts' stability bound.
            let bound = |pos: &[Vec2]| stable_dt(&a, pos, &walls, rest_force, st.max_time, 1.0);
            let r = relax(
                &a.model,
                &mut state,
                &st.fire,
                &rest,
                dt_handover,
                bound,
                realization.index,
            )?;
            settling_steps += r.steps;
            dt_range = [
                dt_range[0].min(r.dt_range[0]),
                dt_range[1].max(r.dt_range[1]),
            ];
            (r.residual, r.kinetic)
        }
    };
    let settling_time_s = state.time();
    a.state = state;
    {
        let (time, _, vel, _) = a.state.kinematics_mut();
        *time = 0.0;
        vel.fill(Vec2::zeros());
    }
    let ideal = scene.striker.centre(scene.radius);
    let p = striker_position(&a, scene.ny);
    let si = striker_of(&a);
    {
        let (_, pos, vel, _) = a.state.kinematics_mut();
        pos[si] = p;
        vel[si] = Vec2::new(scene.striker_velocity, 0.0);
    }
    let settling_wall_time_s = start.elapsed().as_secs_f64();
    let report = measure(
        scene,
        &a,
        MeasureInput {
            realization: realization.index,
            impacts_before,
            residual_force_rel: residual,
            kinetic_energy_rel: kinetic,
            settling_steps,
            settling_time_s,
            settling_wall_time_s,
            dt_range_s: dt_range,
            striker_offset_m: [p.x - ideal.x, p.y - ideal.y],
        },
    );
    Ok(Member {
        assembled: a,
        realization,
        report,
    })
}

struct MeasureInput {
    realization: u64,
    impacts_before: usize,
    residual_force_rel: f64,
    kinetic_energy_rel: f64,
    settling_steps: u64,
    settling_time_s: f64,
    settling_wall_time_s: f64,
    dt_range_s: [f64; 2],
    striker_offset_m: [f64; 2],
}

/// Open and loaded contacts of a settled system (the striker's own contacts excluded).
fn measure(scene: &Resolved, a: &Assembled, m: MeasureInput) -> SettledReport {
    let list = hertz_list(a);
    let pos = a.state.pos();
    let striker = striker_of(a) as u32;
    let c = a.striker_contact;
    let threshold = CONTACT_THRESHOLD * peak_overlap(c.k, c.mu, scene.striker_velocity);
    let (mut open, mut gap, mut loaded, mut overlap) = (0, 0.0f64, 0, 0.0f64);
    for (c, pair) in list.pairs().iter().enumerate() {
        if pair.contains(&striker) {
            continue;
        }
        let d = list.overlap(c, pos);
        if d < -threshold {
            open += 1;
        }
        if d > threshold {
            loaded += 1;
        }
        gap = gap.max(-d);
        overlap = overlap.max(d);
    }
    let mut walls = 0;
    WallGeometry::new(scene, a).for_each_overlap(a, pos, |_, d| {
        if d > threshold {
            walls += 1;
        }
    });
    let f = a.model.compressive_force(&a.state);
    let largest_contact_force_n = f
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != striker_of(a))
        .map(|(_, &f)| f)
        .fold(0.0, f64::max);
    let ideal = crate::model::assemble::assemble_with(scene, &Realization::nominal(scene), None)
        .map(|i| i.state.pos().to_vec())
        .unwrap_or_default();
    let largest_displacement_m = ideal
        .iter()
        .zip(pos)
        .enumerate()
        .filter(|&(i, _)| i != striker_of(a))
        .map(|(_, (p0, p))| (p - p0).norm())
        .fold(0.0, f64::max);
    SettledReport {
        realization: m.realization,
        impacts_before: m.impacts_before,
        open_contacts: open,
        largest_gap_m: gap.max(0.0),
        precompressed_contacts: loaded,
        largest_overlap_m: overlap.max(0.0),
        loaded_wall_contacts: walls,
        largest_contact_force_n,
        residual_force_rel: m.residual_force_rel,
        kinetic_energy_rel: m.kinetic_energy_rel,
        settling_steps: m.settling_steps,
        settling_time_s: m.settling_time_s,
        settling_wall_time_s: m.settling_wall_time_s,
        dt_range_s: m.dt_range_s,
        striker_offset_m: m.striker_offset_m,
        largest_displacement_m,
    }
}

/// The Hertz parameters of the crystal's contacts, to check that each pair carries its own `k`.
pub fn contact_params(a: &Assembled) -> Vec<([u32; 2], HertzParams)> {
    let list = hertz_list(a);
    list.pairs()
        .iter()
        .copied()
        .zip(list.params().iter().copied())
        .collect()
}

//! The classic solitary-wave scene: a straight chain of `n` equal spheres struck at one end by an
//! identical sphere.
//!
//! The wave is measured far from both ends: between contacts `c₁ = n/3` and `c₂ = 2n/3` (contact
//! `c` joins chain particles `c` and `c + 1`; particle 0 is the striker, 1..=n the chain). Each
//! contact force history's maximum is refined by a parabola; the **wave speed** is
//! `2R (c₂ − c₁) / (t₂ − t₁)` and the **peak force** `F_m` is the mean of the contact-force maxima
//! over `c₁..=c₂` (their spread is reported: a steady wave keeps it small).
//!
//! The long-wave theory of Nesterov gives `V_s = (2/√5) c ξ_m^{1/4}`, `c² = 2E/(πρ(1−ν²))`, `ξ_m` the
//! peak strain; for Hertz spheres of diameter `a` this is
//! `V_s = 0.6802 (2E/(a(1−ν²)))^{1/3} F_m^{1/6} ρ^{−1/2}`, see [`nesterov_speed`].
use crate::analysis::pulse::{Leading, PulseRecord};
use crate::model::assemble::ContactScale;
use crate::model::error::{AppError, AppResult, positive};
use crate::model::lead::LeadChoice;
use crate::model::scene::IntegratorKind;
use crate::model::timestep::{TimeScales, auto_dt, check_step_budget};
use dem_contacts::{HERTZ_CONTACT_TIME, HertzSphereSphere, TensionCutoff, k_sphere_sphere};
use dem_core::{
    Body, Checks, ForceModel, Material, Observer, Simulation, State, SystemBuilder, Vec2,
};
use indicatif::ProgressBar;
use std::time::Instant;

/// A chain scene.
#[derive(Debug, Clone)]
pub struct ChainSpec {
    /// Spheres in the chain (the striker not counted), ≥ 12.
    pub n: usize,
    /// Material name (for the summary).
    pub material_name: String,
    /// Material.
    pub material: Material,
    /// Sphere radius, m.
    pub radius: f64,
    /// Striker speed, m/s.
    pub velocity: f64,
    /// Integrator.
    pub integrator: IntegratorKind,
    /// Fixed step, s (default: the rule of [`crate::model::timestep`]).
    pub dt: Option<f64>,
    /// The accuracy asked for, if any ([`crate::model::accuracy_rule`]; none: the automatic step).
    pub accuracy: Option<f64>,
    /// Float type of the contact forces.
    pub precision: crate::model::precision::Precision,
    /// Contact damping (none: elastic).
    pub damping: Option<crate::model::damping::Damping>,
    /// Which pulse of a contact's force is the leading one.
    pub lead: crate::model::lead::LeadChoice,
}

/// The smallest chain accepted: the wave needs ~5 particles to form and is measured in the middle third.
pub const MIN_N: usize = 12;

impl ChainSpec {
    /// The physical sense of the chain ([`crate::model::sense`]): warnings on its radius and
    /// speed, or the refusal of a speed that would strain its sphere–sphere contacts beyond Hertz.
    pub fn review(&self) -> AppResult<Vec<String>> {
        use crate::model::sense::{crystal_kinds, review};
        let kinds = crystal_kinds(self.radius, self.material, None, None)?;
        review(
            ["--radius", "--striker-velocity"],
            self.radius,
            self.velocity,
            &[],
            &kinds,
        )
    }

    /// Validates the numbers.
    pub fn validate(&self) -> AppResult<()> {
        if !(MIN_N..=1_000_000).contains(&self.n) {
            return Err(AppError::invalid(
                "--n",
                self.n,
                format!(
                    "an integer in {MIN_N}..=1000000 (the wave is measured in the middle third)"
                ),
            ));
        }
        positive("--striker-velocity", self.velocity, "m/s")?;
        positive("radius", self.radius, "m")?;
        if let Some(dt) = self.dt {
            positive("--dt", dt, "s")?;
        }
        if self.damping.is_some() && self.precision != crate::model::precision::Precision::F64 {
            return Err(AppError::invalid(
                "--precision",
                self.precision.name(),
                "f64 with --damping (the f32 displacement form is elastic only)",
            ));
        }
        Ok(())
    }
}

/// The outcome of a chain run.
#[derive(Debug, Clone)]
pub struct ChainRun {
    /// The scene.
    pub spec: ChainSpec,
    /// Implausible radius or speed ([`ChainSpec::review`]), one line each.
    pub warnings: Vec<String>,
    /// Time scales.
    pub scales: TimeScales,
    /// Step, s.
    pub dt: f64,
    /// End time, s.
    pub t_end: f64,
    /// Steps.
    pub steps: u64,
    /// Wall time of the time loop, s.
    pub wall_time_s: f64,
    /// Largest relative energy error (of kinetic + potential + dissipated energy).
    pub energy_error: f64,
    /// Energy dissipated by damped contacts, J.
    pub dissipated_energy_j: f64,
    /// Measured wave speed, m/s.
    pub wave_speed: f64,
    /// Mean peak contact force over the measuring stretch, N.
    pub peak_force: f64,
    /// Relative spread (max − min)/mean of the peak forces over the stretch.
    pub peak_force_spread: f64,
    /// The two contacts the speed was measured between.
    pub contacts: [usize; 2],
    /// Peak times at the two contacts, s.
    pub peak_times: [f64; 2],
    /// The measured contacts (`contacts[0]..=contacts[1]`) whose taken pulse passed over an
    /// earlier distinct pulse reaching the threshold of it.
    pub passed_over: Vec<usize>,
    /// Nesterov's speed for the measured peak force, m/s.
    pub theory_speed: f64,
    /// Recorded times, s.
    pub times: Vec<f64>,
    /// Per record: contact forces (n contacts, striker–1 first), N.
    pub forces: Vec<Vec<f64>>,
    /// Per record: particle velocities along the chain (striker first), m/s.
    pub velocities: Vec<Vec<f64>>,
}

/// Nesterov's long-wave solitary-wave speed for a chain of spheres of diameter `a` (m),
/// material `(E, ν, ρ)`, peak contact force `f_m` (N): `(2/√5) c ξ_m^{1/4}`.
pub fn nesterov_speed(m: &Material, a: f64, f_m: f64) -> f64 {
    let one_nu2 = 1.0 - m.poisson_ratio * m.poisson_ratio;
    let c = (2.0 * m.youngs_modulus / (std::f64::consts::PI * m.density * one_nu2)).sqrt();
    // k of two equal spheres: E √a / (3 (1 − ν²)); peak overlap (F/k)^{2/3}; strain = overlap / a.
    let k = m.youngs_modulus * a.sqrt() / (3.0 * one_nu2);
    let xi = (f_m / k).powf(2.0 / 3.0) / a;
    2.0 / 5f64.sqrt() * c * xi.powf(0.25)
}

struct Recorder {
    k: f64,
    d: f64,
    times: Vec<f64>,
    forces: Vec<Vec<f64>>,
    velocities: Vec<Vec<f64>>,
    watch: usize,
    watch_max: f64,
    passed: Option<f64>,
}

impl Observer for Recorder {
    fn wants(&self, _step: u64) -> bool {
        true
    }
    fn observe(&mut self, _step: u64, state: &State, _f: &[Vec2], _m: &ForceModel) {
        let p = state.pos();
        let f: Vec<f64> = (1..p.len())
            .map(|i| {
                let overlap = self.d - (p[i] - p[i - 1]).norm();
                if overlap > 0.0 {
                    self.k * overlap * overlap.sqrt()
                } else {
                    0.0
                }
            })
            .collect();
        let w = f[self.watch];
        self.watch_max = self.watch_max.max(w);
        if self.passed.is_none() && self.watch_max > 0.0 && w < 0.2 * self.watch_max {
            self.passed = Some(state.time());
        }
        self.times.push(state.time());
        self.forces.push(f);
        self.velocities
            .push(state.vel().iter().map(|v| v.x).collect());
    }
}

/// Runs a chain.
pub fn run_chain(spec: &ChainSpec, progress: Option<&ProgressBar>) -> AppResult<ChainRun> {
    spec.validate()?;
    let warnings = spec.review()?;
    let r = spec.radius;
    let body = Body::sphere(r, spec.material).map_err(AppError::Model)?;
    let mut b = SystemBuilder::new();
    b.add_particle(
        body,
        Vec2::new(-2.0 * r, 0.0),
        Vec2::new(spec.velocity, 0.0),
        0,
    )
    .map_err(AppError::Model)?;
    for i in 0..spec.n {
        b.add_particle(body, Vec2::new((2 * i) as f64 * r, 0.0), Vec2::zeros(), 0)
            .map_err(AppError::Model)?;
    }
    let pairs: Vec<[usize; 2]> = (1..=spec.n).map(|i| [i - 1, i]).collect();
    let law = TensionCutoff(HertzSphereSphere);
    crate::model::damping::add_contacts(&mut b, law, spec.damping, &pairs)?;
    let (state, model) = b.build();
    let model = crate::model::precision::model_at(spec.precision, &model, state.pos())?;
    let k = k_sphere_sphere(spec.material.effective_modulus(&spec.material), r, r);
    let scales = auto_dt(
        &[ContactScale {
            k,
            mu: 0.5 * body.mass,
        }],
        spec.velocity,
    );
    let dt = spec.dt.unwrap_or_else(|| {
        scales.dt
            * crate::model::accuracy_rule::factor(
                spec.integrator.name(),
                spec.accuracy,
                crate::model::accuracy_rule::Contacts::of(
                    spec.damping.is_some_and(|d| d.dissipates()),
                ),
            )
    });
    // The stopping check comes every 200 automatic steps' worth of time, whatever the step (200
    // steps exactly at the automatic one, as before), so that the end time does not depend on
    // the step by up to 200 of them.
    let chunk = ((200.0 * scales.dt / dt).round() as u64).max(1);
    let c1 = spec.n / 3;
    let c2 = 2 * spec.n / 3;
    let integrator = spec.integrator.build();
    // A generous cap: the pulse crosses the chain at well over 10 % of the long-wave speed of an
    // impact at this speed.
    let v_guess = nesterov_speed(
        &spec.material,
        2.0 * r,
        k * (scales.t_contact_min * spec.velocity / HERTZ_CONTACT_TIME).powf(1.5),
    );
    let cap = 10.0 * (2 * spec.n) as f64 * r / v_guess;
    check_step_budget(dt, cap)?;
    let mut sim = Simulation::new(state, model, integrator, dt)
        .and_then(|s| {
            s.with_checks(Checks {
                finite_every: 1,
                energy_every: 10,
                energy_tolerance: 1e-2,
                ..Checks::default()
            })
        })
        .map_err(AppError::Model)?;
    let mut rec = Recorder {
        k,
        d: 2.0 * r,
        times: Vec::new(),
        forces: Vec::new(),
        velocities: Vec::new(),
        watch: c2,
        watch_max: 0.0,
        passed: None,
    };
    let cap_steps = (cap / dt).ceil() as u64;
    if let Some(p) = progress {
        p.set_length(cap_steps);
    }
    let start = Instant::now();
    let mut total = cap_steps;
    while sim.steps() < total {
        crate::model::interrupt::check()?;
        sim.run(chunk.min(total - sim.steps()), &mut rec)
            .map_err(AppError::Run)?;
        if let Some(p) = progress {
            p.set_position(sim.steps());
        }
        if total == cap_steps
            && let Some(tp) = rec.passed
        {
            // Continue a little (10 %) so that the pulse's tail at the last contact is recorded.
            total = ((1.1 * tp / dt).ceil() as u64).max(sim.steps());
            if let Some(p) = progress {
                p.set_length(total);
            }
        }
    }
    let wall_time_s = start.elapsed().as_secs_f64();
    let stats = sim.stats();
    let e_end = sim.accounted_energy();
    let energy_error = match stats.initial_energy {
        Some(e0) if e0 != 0.0 => stats.max_energy_error.max(((e_end - e0) / e0).abs()),
        _ => stats.max_energy_error,
    };
    let series = |c: usize| -> Vec<f64> { rec.forces.iter().map(|f| f[c]).collect() };
    let records: Vec<PulseRecord> = (c1..=c2)
        .map(|c| chain_record(&spec.lead, &rec.times, &series(c)))
        .collect();
    let pulse = |c: usize| {
        records[c - c1].pulse().ok_or_else(|| {
            AppError::Write(format!("no force pulse found at contact {c} of the chain"))
        })
    };
    let passed_over = (c1..=c2)
        .filter(|&c| {
            records[c - c1]
                .taken
                .is_some_and(|t| t.passed_over.is_some())
        })
        .collect();
    let (p1, p2) = (pulse(c1)?, pulse(c2)?);
    let peaks = (c1..=c2)
        .map(|c| pulse(c).map(|p| p.peak))
        .collect::<AppResult<Vec<_>>>()?;
    let mean = peaks.iter().sum::<f64>() / peaks.len() as f64;
    let spread = (peaks.iter().cloned().fold(f64::MIN, f64::max)
        - peaks.iter().cloned().fold(f64::MAX, f64::min))
        / mean;
    let wave_speed = 2.0 * r * (c2 - c1) as f64 / (p2.peak_time - p1.peak_time);
    Ok(ChainRun {
        spec: spec.clone(),
        warnings,
        scales,
        dt,
        t_end: sim.state().time(),
        steps: sim.steps(),
        wall_time_s,
        energy_error,
        dissipated_energy_j: stats.dissipated_energy,
        wave_speed,
        peak_force: mean,
        peak_force_spread: spread,
        contacts: [c1, c2],
        peak_times: [p1.peak_time, p2.peak_time],
        passed_over,
        theory_speed: nesterov_speed(&spec.material, 2.0 * r, mean),
        times: rec.times,
        forces: rec.forces,
        velocities: rec.velocities,
    })
}

/// The pulse record of a chain contact's force by `lead`: a free record (the paper's rule is
/// [`crate::analysis::pulse::leading_pulse`]), distinct pulses above [`CHAIN_FLOOR`] of the
/// record's largest force.
pub fn chain_record(lead: &LeadChoice, t: &[f64], f: &[f64]) -> PulseRecord {
    let largest = f.iter().copied().fold(0.0, f64::max);
    let rule: Leading = lead.leading(CHAIN_FLOOR * largest, false);
    rule.analyse(t, f)
}

/// The distinct pulses of a chain's force record reach this fraction of its largest force.
pub const CHAIN_FLOOR: f64 = 1e-3;

//! The dissipation study (`granular-crystal dissipation`): the paper's four ideal crystals at
//! restitutions 1, 0.95, 0.9, 0.8 (Tsuji damping on every contact, striker included), their
//! leading pulses along X1 (the X8 column), X2 (the mid row) and X3 (the diagonal) against the
//! elastic crystal's, and a 60-sphere steel chain's leading-pulse amplitude against distance.
use crate::analysis::dissipation::{ChainDecay, DampedSystem, compare, decay_rate};
use crate::model::collision::law_restitution;
use crate::model::damping::{DampingSpec, Kind};
use crate::model::error::AppResult;
use crate::model::materials::MaterialTable;
use crate::model::scene::{IntegratorKind, SYSTEMS, Scene};
use crate::report::dissipation::{dissipation_figures, dissipation_json};
use crate::report::output::OutDir;
use crate::run::chain::chain_record;
use crate::run::chain::{ChainSpec, run_chain};
use crate::run::crystal::{CrystalRun, run_crystal};
use std::path::Path;

/// The restitutions of the study (1 is the elastic crystal, bit for bit).
pub const RESTITUTIONS: [f64; 4] = [1.0, 0.95, 0.9, 0.8];
/// Spheres of the chain.
pub const CHAIN_N: usize = 60;

fn scene(base: &Scene, damping: Option<&DampingSpec>) -> AppResult<crate::model::scene::Resolved> {
    let mut s = base.clone();
    s.output.figures = false;
    s.damping = damping.cloned();
    let r = s.resolve()?;
    r.striker_only("dissipation (its fractions are of the striker's energy)")?;
    Ok(r)
}

/// The damping model of the study's damped crystals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanModel {
    /// Tsuji's dashpot at each restitution of the list (on every contact).
    Tsuji,
    /// Kuwabara–Kono at each damping time `A` (s) of the list (the material's, on every
    /// contact; each contact kind's restitution then depends on its speed).
    KuwabaraKono,
    /// Kuwabara–Kono with `A` fitted per restitution of the list so that the striker's
    /// sphere–sphere contact rebounds with it at `at_speed` (default: the scene's striker
    /// speed; [`crate::model::collision::fit_restitution`]).
    KuwabaraKonoFitted,
}

/// What the study damps: the model and its values (restitutions, or damping times); the
/// elastic crystal is always run first, as the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct DissipationPlan {
    /// The model.
    pub model: PlanModel,
    /// Restitutions in (0, 1) (Tsuji, fitted Kuwabara–Kono), or damping times > 0 s.
    pub values: Vec<f64>,
    /// The speed of the fit (fitted Kuwabara–Kono only), m/s.
    pub at_speed: Option<f64>,
}

impl Default for DissipationPlan {
    /// The paper study's: Tsuji at restitutions 0.95, 0.9, 0.8.
    fn default() -> Self {
        DissipationPlan {
            model: PlanModel::Tsuji,
            values: RESTITUTIONS[1..].to_vec(),
            at_speed: None,
        }
    }
}

impl DissipationPlan {
    /// Checks the values (`field` names them): at least one; restitutions in (0, 1] (a 1 is
    /// the elastic reference, run anyway, and dropped), damping times finite and > 0 s.
    pub fn validated(mut self, field: &str) -> AppResult<Self> {
        use crate::model::error::{AppError, num};
        let times = self.model == PlanModel::KuwabaraKono;
        for &v in &self.values {
            let ok = if times {
                v.is_finite() && v > 0.0
            } else {
                v > 0.0 && v <= 1.0
            };
            if !ok {
                let allowed = if times {
                    "damping times, finite and > 0 s, comma-separated"
                } else {
                    "restitutions in (0, 1], comma-separated (1: the elastic reference)"
                };
                return Err(AppError::invalid(field, num(v), allowed));
            }
        }
        if !times {
            self.values.retain(|&e| e < 1.0);
        }
        if let Some(v) = self.at_speed {
            crate::model::error::positive("--at-speed", v, "m/s")?;
        }
        Ok(self)
    }

    /// The damping of each damped crystal of `base` (elastic first: `None`).
    fn levels(&self, base: &crate::model::scene::Resolved) -> AppResult<Vec<Option<DampingSpec>>> {
        let spec = |model: &str, restitution, damping_time_s| DampingSpec {
            model: model.into(),
            restitution,
            damping_time_s,
            pair: Vec::new(),
            flags: false,
        };
        let mut out = vec![None];
        for &v in &self.values {
            out.push(Some(match self.model {
                PlanModel::Tsuji => spec("tsuji", Some(v), None),
                PlanModel::KuwabaraKono => spec("kuwabara-kono", None, Some(v)),
                PlanModel::KuwabaraKonoFitted => {
                    let s = dem_core::Body::sphere(base.radius, base.sphere)
                        .map_err(crate::model::error::AppError::Model)?;
                    let at = self.at_speed.unwrap_or(base.striker_velocity);
                    let fit = crate::model::collision::fit_restitution(
                        &s,
                        &s,
                        v,
                        at,
                        ["--restitutions", "--at-speed"],
                    )?;
                    spec("kuwabara-kono", None, Some(fit.damping_time_s))
                }
            }));
        }
        Ok(out)
    }

    /// For `dissipation.json`.
    fn describe(&self) -> String {
        match self.model {
            PlanModel::Tsuji => "tsuji on every contact (striker, spheres, intruders), restitution e; e = 1 is the elastic crystal".into(),
            PlanModel::KuwabaraKono => "kuwabara-kono on every contact (striker, spheres, intruders), damping time A (damping_time_s); restitution: of the striker's sphere-sphere contact at the striker speed, from the law's scaled collision; A = 0 (e = 1) is the elastic crystal".into(),
            PlanModel::KuwabaraKonoFitted => format!("kuwabara-kono on every contact (striker, spheres, intruders), A fitted per restitution e so that the striker's sphere-sphere contact rebounds with e at {} (damping_time_s); other contacts keep that A at their own speeds; e = 1 is the elastic crystal", self.at_speed.map_or("the striker speed".to_string(), |v| format!("{v} m/s"))),
        }
    }
}

/// The positions of X1, X2, X3 of a run (as [`crate::run::crystal`] records them).
fn lines(r: &CrystalRun) -> [Vec<(usize, usize)>; 3] {
    let x1 = (1..=r.column.len()).map(|y| (r.column_x, y)).collect();
    let x2 = (1..=r.row.len()).map(|x| (x, r.scene.ny / 2)).collect();
    let x3 = r.diagonal.iter().map(|(p, _)| *p).collect();
    [x1, x2, x3]
}

/// The damped run `r` against the elastic crystal: at every position the damped pulse paired by
/// time with the elastic crystal's leading pulse there (see [`compare`]).
fn compared(r: &CrystalRun, elastic: &CrystalRun) -> AppResult<DampedSystem> {
    let at = lines(r);
    let diag0: Vec<_> = elastic.diagonal.iter().map(|(_, p)| *p).collect();
    let sensors = r
        .scene
        .sensors
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let c = compare(
                &[(s.x, s.y)],
                &r.records.sensors[k..=k],
                &elastic.pulses[k..=k],
            );
            (s.name.clone(), c[0])
        })
        .collect();
    let striker_energy = {
        let m = r.scene.striker.mass;
        0.5 * m * r.scene.striker_velocity * r.scene.striker_velocity
    };
    let striker = dem_core::Body::sphere(r.scene.radius, r.scene.sphere)
        .map_err(crate::model::error::AppError::Model)?;
    Ok(DampedSystem {
        system: r.scene.name.clone(),
        restitution: law_restitution(
            &striker,
            &striker,
            r.scene.damping.for_kind(Kind::SphereSphere),
            r.scene.striker_velocity,
        )?,
        damping_time_s: damping_time(r.scene.damping.for_kind(Kind::SphereSphere)),
        lines: [
            compare(&at[0], &r.records.column, &elastic.column),
            compare(&at[1], &r.records.row, &elastic.row),
            compare(&at[2], &r.records.diagonal, &diag0),
        ],
        sensors,
        dissipated_fraction: r.dissipated_energy_j / striker_energy,
        energy_error: r.energy_error,
    })
}

/// Kuwabara–Kono's `A`, if that is the damping.
fn damping_time(d: Option<crate::model::damping::Damping>) -> Option<f64> {
    match d {
        Some(crate::model::damping::Damping::KuwabaraKono(k)) => Some(k.damping_time()),
        _ => None,
    }
}

/// The chain's damping at the plan's value `v` (`None`: elastic): the same model; a fitted
/// Kuwabara–Kono is fitted for the chain's own steel pair (at the plan's speed, or its 0.73 m/s).
fn chain_damping(
    plan: &DissipationPlan,
    v: Option<f64>,
) -> AppResult<Option<crate::model::damping::Damping>> {
    use crate::model::damping::from_flags;
    let Some(v) = v else { return Ok(None) };
    match plan.model {
        PlanModel::Tsuji => from_flags(Some("tsuji"), Some(v), None),
        PlanModel::KuwabaraKono => from_flags(Some("kuwabara-kono"), None, Some(v)),
        PlanModel::KuwabaraKonoFitted => {
            let s = chain_sphere()?;
            let at = plan.at_speed.unwrap_or(CHAIN_SPEED);
            let fit = crate::model::collision::fit_restitution(
                &s,
                &s,
                v,
                at,
                ["--restitutions", "--at-speed"],
            )?;
            Ok(Some(fit.kuwabara_kono()?))
        }
    }
}

/// The chain's speed, m/s (the paper's steel striker).
const CHAIN_SPEED: f64 = 0.73;

/// A sphere of the chain.
fn chain_sphere() -> AppResult<dem_core::Body> {
    let steel = MaterialTable::default().get("material", "steel")?;
    dem_core::Body::sphere(19.05e-3 / 2.0, steel).map_err(crate::model::error::AppError::Model)
}

fn chain(
    damping: Option<crate::model::damping::Damping>,
    pulse: Option<&crate::model::lead::PulseSpec>,
) -> AppResult<ChainDecay> {
    let lead = pulse.map_or(Ok(Default::default()), |p| p.resolve())?;
    let table = MaterialTable::default();
    let sphere = chain_sphere()?;
    let spec = ChainSpec {
        n: CHAIN_N,
        material_name: "steel".into(),
        material: table.get("material", "steel")?,
        radius: 19.05e-3 / 2.0,
        velocity: CHAIN_SPEED,
        integrator: IntegratorKind::Verlet,
        dt: None,
        accuracy: None,
        precision: crate::model::precision::Precision::F64,
        damping,
        lead,
    };
    let r = run_chain(&spec, None)?;
    let peaks: Vec<f64> = (0..CHAIN_N)
        .map(|c| {
            let f: Vec<f64> = r.forces.iter().map(|f| f[c]).collect();
            chain_record(&lead, &r.times, &f)
                .pulse()
                .map_or(0.0, |p| p.peak)
        })
        .collect();
    let decay_per_contact = decay_rate(&peaks[CHAIN_N / 3..2 * CHAIN_N / 3]);
    Ok(ChainDecay {
        restitution: law_restitution(&sphere, &sphere, damping, CHAIN_SPEED)?,
        damping_time_s: damping_time(damping),
        peaks,
        decay_per_contact,
    })
}

/// Runs the study and writes `dissipation.json` and `figures/` into `out` (staged, renamed).
pub fn run_dissipation(out: &Path, quiet: bool) -> AppResult<(Vec<DampedSystem>, Vec<ChainDecay>)> {
    run_dissipation_of(out, quiet, &[])
}

/// [`run_dissipation`] over the crystals of `scenes` (a user's pair from a scene file) instead
/// of the paper's four systems (when empty). A scene's own `[damping]` or `[disorder]` is
/// refused: the study sets the damping, and runs ideal crystals. The chain stays steel.
pub fn run_dissipation_of(
    out: &Path,
    quiet: bool,
    scenes: &[Scene],
) -> AppResult<(Vec<DampedSystem>, Vec<ChainDecay>)> {
    run_dissipation_with(out, quiet, scenes, None)
}

/// [`run_dissipation_of`] with the leading pulse of every crystal chosen by `pulse` (none: each
/// scene's own, by default the paper's rule). The elastic crystal's pulse is the reference; the
/// damped crystals' pulses are paired with it by time.
pub fn run_dissipation_with(
    out: &Path,
    quiet: bool,
    scenes: &[Scene],
    pulse: Option<crate::model::lead::PulseSpec>,
) -> AppResult<(Vec<DampedSystem>, Vec<ChainDecay>)> {
    run_dissipation_plan(out, quiet, scenes, pulse, &DissipationPlan::default())
}

/// [`run_dissipation_with`] damping as `plan` says (model and values; the default is the paper
/// study's Tsuji at 0.95, 0.9, 0.8, whose numbers it keeps). Every scene's damped crystals
/// are set up (and a fit made) before anything runs.
pub fn run_dissipation_plan(
    out: &Path,
    quiet: bool,
    scenes: &[Scene],
    pulse: Option<crate::model::lead::PulseSpec>,
    plan: &DissipationPlan,
) -> AppResult<(Vec<DampedSystem>, Vec<ChainDecay>)> {
    use crate::model::error::AppError;
    for s in scenes {
        if s.damping.is_some() {
            return Err(AppError::invalid(
                "damping",
                "[damping]",
                "no [damping] section (the study sets the damping: --damping, --restitutions, --damping-times)",
            ));
        }
        if s.disorder.is_some() {
            return Err(AppError::invalid(
                "disorder",
                "[disorder]",
                "no [disorder] section (the study runs ideal crystals)",
            ));
        }
    }
    let mut scenes: Vec<Scene> = if scenes.is_empty() {
        SYSTEMS
            .iter()
            .map(|(n, _, _)| Scene::for_system(n))
            .collect::<AppResult<_>>()?
    } else {
        scenes.to_vec()
    };
    if pulse.is_some() {
        scenes.iter_mut().for_each(|s| s.pulse = pulse.clone());
    }
    // Validate every scene, and set up its damped crystals, before anything runs.
    let levels = scenes
        .iter()
        .map(|s| {
            let r = scene(s, None)?;
            let levels = plan.levels(&r)?;
            for l in &levels[1..] {
                scene(s, l.as_ref())?;
            }
            Ok(levels)
        })
        .collect::<AppResult<Vec<_>>>()?;
    let mut chain_levels = vec![None];
    chain_levels.extend(plan.values.iter().map(|&v| Some(v)));
    let chain_damping = chain_levels
        .iter()
        .map(|&v| chain_damping(plan, v))
        .collect::<AppResult<Vec<_>>>()?;
    let dir = OutDir::prepare(out)?;
    let mut systems = Vec::new();
    let mut runs: Vec<Vec<CrystalRun>> = Vec::new();
    for (base, levels) in scenes.iter().zip(&levels) {
        let name = base.name.as_str();
        let elastic = run_crystal(&scene(base, None)?, None, None)?;
        let mut per = vec![compared(&elastic, &elastic)?];
        let mut kept = vec![elastic.clone()];
        for l in &levels[1..] {
            let r = run_crystal(&scene(base, l.as_ref())?, None, None)?;
            per.push(compared(&r, &elastic)?);
            kept.push(r);
        }
        if !quiet {
            eprintln!("dissipation: {name} done");
        }
        systems.extend(per);
        runs.push(kept);
    }
    let chains = chain_damping
        .iter()
        .map(|&d| chain(d, scenes[0].pulse.as_ref()))
        .collect::<AppResult<Vec<_>>>()?;
    let json = dissipation_json(&systems, &chains, &plan.describe());
    dir.write(
        "dissipation.json",
        serde_json::to_string_pretty(&json)
            .expect("serialisable")
            .as_bytes(),
    )?;
    dissipation_figures(&systems, &runs, &chains, &dir)?;
    dir.commit()?;
    Ok((systems, chains))
}

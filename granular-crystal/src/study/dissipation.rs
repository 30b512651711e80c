//! The dissipation study (`granular-crystal dissipation`): the paper's four ideal crystals at
//! restitutions 1, 0.95, 0.9, 0.8 (Tsuji damping on every contact, striker included), their
//! leading pulses along X1 (the X8 column), X2 (the mid row) and X3 (the diagonal) against the
//! elastic crystal's, and a 60-sphere steel chain's leading-pulse amplitude against distance.
use crate::analysis::dissipation::{ChainDecay, DampedSystem, compare, decay_rate};
use crate::model::damping::DampingSpec;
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

fn scene(base: &Scene, e: f64) -> AppResult<crate::model::scene::Resolved> {
    let mut s = base.clone();
    s.output.figures = false;
    if e < 1.0 {
        s.damping = Some(DampingSpec {
            model: "tsuji".into(),
            restitution: Some(e),
            damping_time_s: None,
            pair: Vec::new(),
            flags: false,
        });
    }
    s.resolve()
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
fn compared(r: &CrystalRun, elastic: &CrystalRun) -> DampedSystem {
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
        let m = dem_core::Body::sphere(r.scene.radius, r.scene.sphere).map_or(0.0, |b| b.mass);
        0.5 * m * r.scene.striker_velocity * r.scene.striker_velocity
    };
    DampedSystem {
        system: r.scene.name.clone(),
        restitution: match r.scene.damping.default {
            Some(crate::model::damping::Damping::Tsuji(t)) => t.restitution(),
            _ => 1.0,
        },
        lines: [
            compare(&at[0], &r.records.column, &elastic.column),
            compare(&at[1], &r.records.row, &elastic.row),
            compare(&at[2], &r.records.diagonal, &diag0),
        ],
        sensors,
        dissipated_fraction: r.dissipated_energy_j / striker_energy,
        energy_error: r.energy_error,
    }
}

fn chain(e: f64, pulse: Option<&crate::model::lead::PulseSpec>) -> AppResult<ChainDecay> {
    let lead = pulse.map_or(Ok(Default::default()), |p| p.resolve())?;
    let table = MaterialTable::default();
    let damping = if e < 1.0 {
        crate::model::damping::from_flags(Some("tsuji"), Some(e), None)?
    } else {
        None
    };
    let spec = ChainSpec {
        n: CHAIN_N,
        material_name: "steel".into(),
        material: table.get("material", "steel")?,
        radius: 19.05e-3 / 2.0,
        velocity: 0.73,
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
        restitution: e,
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
    use crate::model::error::AppError;
    for s in scenes {
        if s.damping.is_some() {
            return Err(AppError::invalid(
                "damping",
                "[damping]",
                "no [damping] section (the study runs restitutions 1, 0.95, 0.9, 0.8 itself)",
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
    // Validate every scene before anything runs.
    for s in &scenes {
        scene(s, 1.0)?;
    }
    let dir = OutDir::prepare(out)?;
    let mut systems = Vec::new();
    let mut runs: Vec<Vec<CrystalRun>> = Vec::new();
    for base in &scenes {
        let name = base.name.as_str();
        let elastic = run_crystal(&scene(base, 1.0)?, None, None)?;
        let mut per = vec![compared(&elastic, &elastic)];
        let mut kept = vec![elastic.clone()];
        for &e in &RESTITUTIONS[1..] {
            let r = run_crystal(&scene(base, e)?, None, None)?;
            per.push(compared(&r, &elastic));
            kept.push(r);
        }
        if !quiet {
            eprintln!("dissipation: {name} done");
        }
        systems.extend(per);
        runs.push(kept);
    }
    let chains = RESTITUTIONS
        .iter()
        .map(|&e| chain(e, scenes[0].pulse.as_ref()))
        .collect::<AppResult<Vec<_>>>()?;
    let json = dissipation_json(&systems, &chains);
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

//! The paper's whole numerical study, the default run: for each of the four systems the ideal
//! crystal, an MR-SI ensemble (15 realizations) and an SR-MI ensemble (realization 0, 15 impacts);
//! plus SR-MI of realizations 1 and 2 for steel–steel (Fig. 5: three single realizations).
//!
//! Layout under the output folder `OUT`: `OUT/<system>/` the ideal crystal (as `crystal`),
//! `OUT/<system>/mr-si/` and `OUT/<system>/sr-mi-r<K>/` the ensembles (see [`crate::study::ensemble`]),
//! `OUT/<system>/figures/disorder_*` the ensemble figures, `OUT/front_shapes.*`.
//! All runs of all systems share one rayon pool, the long SR-MI chains first.
use crate::analysis::ensemble::EnsembleStats;
use crate::model::disorder::{DisorderSpec, EnsembleMode};
use crate::model::error::{AppResult, with_kept};
use crate::model::scene::{IntegratorKind, Resolved, SYSTEMS, Scene};
use crate::report::ensemble_figures::study_figures;
use crate::report::figures::comparison_figures;
use crate::report::output::OutDir;
use crate::run::crystal::CrystalRun;
use crate::study::crystal::run_and_write;
use crate::study::ensemble::{Ensemble, Job};
use indicatif::ProgressBar;
use rayon::prelude::*;
use std::path::PathBuf;

/// The system whose three SR-MI ensembles make Fig. 5, and their realizations.
pub const FIG5: (&str, [usize; 3]) = ("steel-steel", [0, 1, 2]);

/// What the study is asked to do.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Integrator of every run.
    pub integrator: IntegratorKind,
    /// Write figures.
    pub figures: bool,
    /// Members per ensemble (0: the ideal crystals only).
    pub count: usize,
    /// Discard earlier ensemble results instead of resuming.
    pub restart: bool,
    /// Contact damping of every run (none: the paper's elastic model).
    pub damping: Option<crate::model::damping::DampingSpec>,
    /// Which pulse is the leading one (none: each scene's own, by default the paper's rule).
    pub pulse: Option<crate::model::lead::PulseSpec>,
    /// The crystals studied instead of the paper's four systems (empty: the four), e.g. a
    /// user's pair from a scene file; each goes to `out/<name>`.
    pub scenes: Vec<Scene>,
    /// `[run] accuracy` of every run (none: the automatic step).
    pub accuracy: Option<f64>,
    /// `[settling] method` of every member (none: the default, damped).
    pub settling: Option<crate::model::fire::SettlingMethod>,
}

/// One system's part of the study.
#[derive(Debug, Clone)]
pub struct SystemStudy {
    /// The ideal crystal.
    pub ideal: CrystalRun,
    /// MR-SI first, then the SR-MI ensembles (empty with `count == 0`).
    pub ensembles: Vec<EnsembleStats>,
}

impl SystemStudy {
    /// The MR-SI ensemble.
    pub fn mr(&self) -> Option<&EnsembleStats> {
        self.ensembles
            .iter()
            .find(|e| e.spec.mode == EnsembleMode::MrSi)
    }
    /// The first SR-MI ensemble (realization 0).
    pub fn sr(&self) -> Option<&EnsembleStats> {
        self.ensembles
            .iter()
            .find(|e| e.spec.mode == EnsembleMode::SrMi)
    }
}

/// The ideal scenes and the ensembles of the study (validated; nothing written).
pub fn plan(o: &StudyOptions) -> AppResult<(Vec<Resolved>, Vec<Vec<Ensemble>>)> {
    let mut ideal = Vec::new();
    let mut ensembles = Vec::new();
    let scenes: Vec<Scene> = if o.scenes.is_empty() {
        SYSTEMS
            .iter()
            .map(|(name, _, _)| Scene::for_system(name))
            .collect::<AppResult<_>>()?
    } else {
        o.scenes.clone()
    };
    for mut s in scenes {
        let name = s.name.clone();
        let name = name.as_str();
        // The ideal crystal runs without the scene's disorder; its tolerances go to the
        // ensembles (a user's sphere material needs them).
        let tolerances = s.disorder.take().unwrap_or_default();
        s.run.integrator = o.integrator.name().into();
        s.output.figures = o.figures;
        if o.pulse.is_some() {
            s.pulse = o.pulse.clone();
        }
        if o.damping.is_some() {
            s.damping = o.damping.clone();
        }
        if o.accuracy.is_some() {
            s.run.accuracy = o.accuracy;
        }
        if let Some(method) = o.settling {
            s.settling = Some(crate::model::settling::SettlingSpec {
                method,
                ..s.settling.clone().unwrap_or_default()
            });
        }
        ideal.push(s.resolve()?);
        let mut list = Vec::new();
        if o.count > 0 {
            let dir = o.out.join(name);
            let with = |mode, realization| {
                let mut e = s.clone();
                e.disorder = Some(DisorderSpec {
                    mode,
                    count: o.count,
                    realization,
                    ..tolerances.clone()
                });
                e
            };
            let field = |f: &str| format!("paper --{}", f.replace('_', "-"));
            list.push(Ensemble::new(
                with(EnsembleMode::MrSi, 0),
                dir.join("mr-si"),
                &field,
            )?);
            let srs: &[usize] = if name == FIG5.0 { &FIG5.1 } else { &[0] };
            for &k in srs {
                list.push(Ensemble::new(
                    with(EnsembleMode::SrMi, k),
                    dir.join(format!("sr-mi-r{k}")),
                    &field,
                )?);
            }
        }
        ensembles.push(list);
    }
    Ok((ideal, ensembles))
}

enum Work {
    Ideal(usize),
    Member(usize, usize, Job),
}

/// Runs the study. `bars[i]` (if any) counts system `i`'s runs (members and the ideal crystal).
pub fn run_study(o: &StudyOptions, bars: &[Option<ProgressBar>]) -> AppResult<Vec<SystemStudy>> {
    let (scenes, ensembles) = plan(o)?;
    run_planned(o, bars, scenes, &ensembles).map_err(|err| {
        with_kept(err, || {
            let all = ensembles.iter().flatten();
            let done: usize = all.clone().map(Ensemble::finished_members).sum();
            let total: usize = all.map(|e| e.spec.count).sum();
            format!(
                "{done} of {total} ensemble members kept under {}; run the same command again \
                 to resume (the ideal crystals are rerun, seconds)",
                o.out.display()
            )
        })
    })
}

fn run_planned(
    o: &StudyOptions,
    bars: &[Option<ProgressBar>],
    scenes: Vec<Resolved>,
    ensembles: &[Vec<Ensemble>],
) -> AppResult<Vec<SystemStudy>> {
    // Check every folder before running anything.
    let top = OutDir::prepare(&o.out)?;
    for s in &scenes {
        drop(OutDir::prepare(&o.out.join(&s.name))?);
    }
    for list in ensembles {
        for e in list {
            e.open(o.restart)?;
            e.announce()?;
        }
    }
    let mut work: Vec<(usize, Work)> = Vec::new();
    for (i, list) in ensembles.iter().enumerate() {
        work.push((1, Work::Ideal(i)));
        if let Some(b) = bars.get(i).and_then(Option::as_ref) {
            b.set_length(1 + list.iter().map(Ensemble::pending_units).sum::<u64>());
        }
        for (j, e) in list.iter().enumerate() {
            for job in e.pending() {
                let cost = match job {
                    Job::Impacts { from } => e.spec.count - from,
                    _ => 1,
                };
                work.push((cost, Work::Member(i, j, job)));
            }
        }
    }
    // Longest first, so that the serial SR-MI chains do not finish last.
    work.sort_by_key(|w| std::cmp::Reverse(w.0));
    let tick = |i: usize| {
        if let Some(b) = bars.get(i).and_then(Option::as_ref) {
            b.inc(1);
        }
    };
    let ideal_runs: Vec<Option<CrystalRun>> = work
        .par_iter()
        .with_max_len(1)
        .map(|(_, w)| match *w {
            Work::Ideal(i) => {
                let r = run_and_write(&scenes[i], &o.out.join(&scenes[i].name), None)?;
                tick(i);
                Ok(Some(r))
            }
            Work::Member(i, j, job) => {
                ensembles[i][j].run_job(job, &|| tick(i))?;
                Ok(None)
            }
        })
        .collect::<AppResult<Vec<_>>>()?;
    let mut ideal: Vec<Option<CrystalRun>> = vec![None; scenes.len()];
    for r in ideal_runs.into_iter().flatten() {
        let i = scenes
            .iter()
            .position(|s| s.name == r.scene.name)
            .expect("a study scene");
        ideal[i] = Some(r);
    }
    for b in bars.iter().flatten() {
        b.finish_and_clear();
    }
    let studies = ideal
        .into_par_iter()
        .zip(ensembles.par_iter())
        .map(|(r, list)| -> AppResult<SystemStudy> {
            let stats = list
                .iter()
                .map(|e| {
                    let st = e.collect()?;
                    e.write_report(&st, false)?;
                    Ok(st)
                })
                .collect::<AppResult<Vec<_>>>()?;
            let ideal = r.expect("every ideal crystal ran");
            if o.figures && !stats.is_empty() {
                let dir = OutDir::prepare(&o.out.join(&ideal.scene.name))?;
                let refs: Vec<&EnsembleStats> = stats.iter().collect();
                study_figures(&refs, &dir, "figures/disorder_")?;
                dir.commit()?;
            }
            Ok(SystemStudy {
                ideal,
                ensembles: stats,
            })
        })
        .collect::<AppResult<Vec<_>>>()?;
    if o.figures {
        let runs: Vec<CrystalRun> = studies.iter().map(|s| s.ideal.clone()).collect();
        comparison_figures(&runs, &top)?;
    }
    top.commit()?;
    Ok(studies)
}

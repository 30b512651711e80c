//! One crystal run with its outputs (`granular-crystal crystal` and `run`, and each ideal crystal
//! of the paper study): `summary.json`, `sensors.csv`, `force_field.csv`, figures, trajectory.
use crate::model::error::AppResult;
use crate::model::scene::Resolved;
use crate::report::figures::{TrajectorySink, crystal_figures};
use crate::report::output::{OutDir, crystal_summary, force_field_csv, sensors_csv};
use crate::run::crystal::{CrystalRun, FrameSink, run_crystal};
use indicatif::ProgressBar;
use std::path::Path;

/// Runs a resolved scene and writes everything into `out` (checked for writability first).
pub fn run_and_write(s: &Resolved, out: &Path, pb: Option<ProgressBar>) -> AppResult<CrystalRun> {
    let dir = OutDir::prepare(out)?;
    if let Some(p) = &pb {
        p.set_prefix(s.name.clone());
    }
    let mut sink = match s.trajectory {
        Some((format, every)) => {
            // Species and radii of the assembled system (same assembly as the run).
            let a = crate::model::assemble::assemble(s)?;
            Some(TrajectorySink::new(
                &dir,
                format,
                every,
                a.state.species(),
                a.state.radius(),
                a.lattice_indices(),
            )?)
        }
        None => None,
    };
    let r = run_crystal(
        s,
        pb.as_ref(),
        sink.as_mut().map(|t| t as &mut dyn FrameSink),
    )?;
    if let Some(p) = &pb {
        p.finish_and_clear();
    }
    if let Some(t) = sink {
        t.finish()?;
    }
    for n in &r.notes {
        eprintln!("warning: {}: {n}", s.name);
    }
    if let Some(w) = crate::model::timestep::energy_warning(
        s.integrator.name(),
        r.dt,
        r.scales.dt,
        r.energy_error,
    ) {
        eprintln!("warning: {}: {w}", s.name);
    }
    if let Some(n) = s
        .damping
        .worst()
        .and_then(|d| crate::model::accuracy_rule::damped_note(d.restitution()))
    {
        eprintln!("note: {}: {n}", s.name);
    }
    let mut summary = crystal_summary(&r);
    if let Some(c) = &s.acquisition {
        let a = crate::report::acquired::write_acquired(&r, c, &dir, s.figures)?;
        if let (Some(w), Some(all)) = (a["warnings"].as_array(), summary["warnings"].as_array_mut())
        {
            all.extend(w.iter().cloned());
        }
        summary["acquisition"] = a;
    }
    dir.write(
        "summary.json",
        serde_json::to_string_pretty(&summary)
            .expect("serialisable")
            .as_bytes(),
    )?;
    dir.write("sensors.csv", sensors_csv(&r).as_bytes())?;
    dir.write("force_field.csv", force_field_csv(&r).as_bytes())?;
    if s.figures {
        crystal_figures(&r, &dir)?;
    }
    dir.commit()?;
    Ok(r)
}

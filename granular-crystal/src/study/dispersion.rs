//! The band structure of a precompressed periodic lattice with its outputs
//! (`granular-crystal dispersion`): `summary.json`, `bands.csv`, `figures/bands.{svg,png}`.
use crate::analysis::dispersion::{DispersionRecord, FamilyLoad, GapHz};
use crate::model::error::{AppError, AppResult};
use crate::model::precompression::{DispersionSpec, SqueezedCell};
use crate::report::dispersion::write_dispersion;
use crate::report::output::OutDir;
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{BandPath, Geometric, PeriodicModel, Vec2, bands};
use std::f64::consts::PI;
use std::path::Path;

/// Computes the bands of `spec` and, with `out`, writes them there (staged, then renamed).
pub fn run_and_write_dispersion(
    spec: &DispersionSpec,
    out: Option<&Path>,
) -> AppResult<DispersionRecord> {
    let sq = spec.squeezed_cell()?;
    let q_extra = spec.wave_vector(&sq)?;
    let dir = out.map(OutDir::prepare).transpose()?;
    let record = compute(spec, &sq, q_extra)?;
    if let Some(dir) = dir {
        write_dispersion(&record, &dir)?;
        dir.commit()?;
    }
    Ok(record)
}

fn hz(w: f64) -> f64 {
    w / (2.0 * PI)
}

fn compute(
    spec: &DispersionSpec,
    sq: &SqueezedCell,
    q_extra: Option<Vec2>,
) -> AppResult<DispersionRecord> {
    let geometric = if spec.geometric {
        Geometric::Included
    } else {
        Geometric::Omitted
    };
    let model = PeriodicModel::new(
        sq.cell.clone(),
        &sq.bodies,
        &TensionCutoff(Hertz),
        geometric,
    )
    .map_err(AppError::Run)?;
    let path = BandPath::standard(&sq.cell).map_err(AppError::Run)?;
    let b = bands(&model, &path, spec.per_segment).map_err(AppError::Run)?;
    let unit = PI / sq.lattice_constant;
    let freq: Vec<Vec<f64>> = (b.omega.iter())
        .map(|w| w.iter().map(|&x| hz(x)).collect())
        .collect();
    let gaps = (b.gaps().iter())
        .map(|g| GapHz {
            below_band: g.below + 1,
            lower_hz: hz(g.lower),
            upper_hz: hz(g.upper),
            width_hz: hz(g.upper - g.lower),
        })
        .collect();
    // The acoustic branches: as many as degrees of freedom per site.
    let dir = (path.points[1].1 - path.points[0].1).normalize();
    let q_small = dir * (1e-4 * unit);
    let w_small = model.frequencies(q_small).map_err(AppError::Run)?;
    let speeds = (w_small.iter().take(model.dofs_per_site()))
        .map(|w| w / q_small.norm())
        .collect();
    let mut warnings = Vec::new();
    let unstable = (0..model.band_count())
        .filter(|&j| {
            b.omega
                .iter()
                .any(|w| w[j] < -1e-6 * w.last().unwrap().abs())
        })
        .count();
    if unstable > 0 {
        warnings.push(format!(
            "{unstable} band(s) have ω² < 0 somewhere on the path (drawn as negative \
             frequencies): the static state is unstable to those motions (nothing resists \
             shear in a compressed lattice whose contacts all lie along the lattice vectors)"
        ));
    }
    let at_q = q_extra
        .map(|q| -> AppResult<_> {
            let w = model.frequencies(q).map_err(AppError::Run)?;
            Ok(([q.x / unit, q.y / unit], w.iter().map(|&x| hz(x)).collect()))
        })
        .transpose()?;
    Ok(DispersionRecord {
        system: spec.system.describe(),
        path: spec.system.path_name().to_string(),
        precompression_n: spec.precompression,
        geometric_stiffness: spec.geometric,
        lattice_constant_m: sq.lattice_constant,
        contacts: families(&model, sq),
        ticks: b.ticks.iter().map(|(l, s)| (l.clone(), s / unit)).collect(),
        distance: b.distance.iter().map(|s| s / unit).collect(),
        q: b.q.iter().map(|q| [q.x / unit, q.y / unit]).collect(),
        frequency_hz: freq,
        gaps,
        long_wave_speeds_m_per_s: speeds,
        at_q,
        warnings,
    })
}

/// The cell's bonds grouped by the species of their ends, in order of first appearance.
fn families(model: &PeriodicModel, sq: &SqueezedCell) -> Vec<FamilyLoad> {
    let chain = sq.cell.lattice.len() == 1;
    let name = |s: usize| -> String {
        let site = &sq.cell.sites[s];
        if chain {
            format!("sphere {}", site.species + 1)
        } else if site.species == dem_lattices::CYLINDER {
            "cylinder".into()
        } else {
            "sphere".into()
        }
    };
    let mut out: Vec<FamilyLoad> = Vec::new();
    for (i, bond) in sq.cell.bonds.iter().enumerate() {
        let (mut a, mut b) = (name(bond.a), name(bond.b));
        if a < b && !chain {
            std::mem::swap(&mut a, &mut b);
        }
        let family = format!("{a}-{b}");
        let (f, d) = (model.bond_forces()[i], model.bond_overlaps()[i]);
        match out.iter_mut().find(|x| x.family == family && !chain) {
            Some(x) => x.per_cell += 1,
            None => out.push(FamilyLoad {
                family,
                per_cell: 1,
                force_n: f,
                overlap_m: d,
            }),
        }
    }
    out
}

//! Criterion benchmark of band structures: the paper's steel–PTFE centered-square cell (one
//! sphere and one cylinder, 4 bands) at 100 wave vectors (`centered_square_100_q`, the issue's
//! "well under a second"), and one Bloch matrix with its eigenvalues (`one_q`).
//!
//! `cargo bench -p dem-tests --bench dispersion` (about 20 s).
use criterion::Criterion;
use dem_contacts::{Hertz, TensionCutoff, k_sphere_sphere};
use dem_core::{BandPath, Body, Geometric, Lattice, Material, PeriodicModel, Vec2, bands};
use dem_lattices::CenteredSquare;
use std::hint::black_box;
use std::time::Duration;

fn model() -> PeriodicModel {
    let r = 9.525e-3;
    let steel = Material::new(8000.0, 193e9, 0.3).unwrap();
    let ptfe = Material::new(2200.0, 0.5e9, 0.46).unwrap();
    let lat = CenteredSquare::new(1, 1, r);
    let k = k_sphere_sphere(steel.effective_modulus(&steel), r, r);
    let delta = (10.0 / k).powf(2.0 / 3.0);
    let cell = lat
        .unit_cell()
        .unwrap()
        .scaled((2.0 * r - delta) / (2.0 * r));
    let bodies = [
        Body::sphere(r, steel).unwrap(),
        Body::cylinder(lat.intruder_radius(), 2.0 * r, ptfe).unwrap(),
    ];
    PeriodicModel::new(cell, &bodies, &TensionCutoff(Hertz), Geometric::Included).unwrap()
}

fn main() {
    let m = model();
    let path = BandPath::standard(m.cell()).unwrap();
    let mut c = Criterion::default()
        .without_plots()
        .sample_size(20)
        .measurement_time(Duration::from_secs(5))
        .configure_from_args();
    let mut g = c.benchmark_group("dispersion");
    // Three segments of 33 and the end: 100 wave vectors.
    g.bench_function("centered_square_100_q", |b| {
        b.iter(|| black_box(bands(&m, &path, 33).unwrap()))
    });
    g.bench_function("one_q", |b| {
        b.iter(|| black_box(m.frequencies(black_box(Vec2::new(100.0, 50.0))).unwrap()))
    });
    g.finish();
    c.final_summary();
}

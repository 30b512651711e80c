//! Criterion benchmark of settling alone against one impact: realization 0 of the steel–steel
//! crystal (normal tolerances, default `[settling]`) settled in its box (`settle_member`), the
//! ideal reference settled likewise (`ideal_member`), and one impact from the settled member
//! (`impact`), so that settling's share of a member's cost can be read off directly.
//!
//! `settle_member_fire` settles the same member with `[settling] method = "fire"`
//! (`granular_crystal::run::fire`), measured in the same run as the damped one.
//!
//! `cargo bench -p dem-tests --bench settle` (about a minute).
use criterion::{Criterion, SamplingMode};
use granular_crystal::model::disorder::DisorderSpec;
use granular_crystal::model::fire::SettlingMethod;
use granular_crystal::model::scene::{Resolved, Scene};
use granular_crystal::model::settling::SettlingSpec;
use granular_crystal::run::settle::{ideal_member, impact, settle_member};
use std::hint::black_box;
use std::time::Duration;

fn scene(method: Option<SettlingMethod>) -> Resolved {
    let mut s = Scene::for_system("steel-steel").expect("a paper system");
    s.output.figures = false;
    s.disorder = Some(DisorderSpec::default());
    s.settling = method.map(|method| SettlingSpec {
        method,
        ..SettlingSpec::default()
    });
    s.resolve().expect("the default scene is valid")
}

fn main() {
    let s = scene(None);
    let fire = scene(Some(SettlingMethod::Fire));
    let mut c = Criterion::default()
        .without_plots()
        .sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .configure_from_args();
    let mut g = c.benchmark_group("member");
    g.sampling_mode(SamplingMode::Flat);
    g.bench_function("settle_member", |b| {
        b.iter(|| black_box(settle_member(&s, 0).expect("settles")))
    });
    g.bench_function("settle_member_fire", |b| {
        b.iter(|| black_box(settle_member(&fire, 0).expect("settles")))
    });
    g.bench_function("ideal_member", |b| {
        b.iter(|| black_box(ideal_member(&s).expect("settles")))
    });
    let m = settle_member(&s, 0).expect("settles");
    g.bench_function("impact", |b| {
        b.iter(|| black_box(impact(&s, &m, None).expect("runs")))
    });
    g.finish();
    c.final_summary();
    let r = &m.report;
    println!(
        "settled member 0: {} steps, {:.1} ms simulated, dt {:.2e}..{:.2e} s; open {} (largest gap \
         {:.2} um), pre-compressed {} (largest overlap {:.3} um)",
        r.settling_steps,
        r.settling_time_s * 1e3,
        r.dt_range_s[0],
        r.dt_range_s[1],
        r.open_contacts,
        r.largest_gap_m * 1e6,
        r.precompressed_contacts,
        r.largest_overlap_m * 1e6
    );
}

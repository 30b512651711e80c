//! Criterion benchmark of an ensemble's statistics with their bootstrap intervals: 15 members
//! (the paper's ensembles) and 1,000, on synthetic members shaped like the 20 × 20 crystal's (10
//! sensors, X1 and X2 lines of 20 points, X3 of 10): `EnsembleStats::new` (means, stds and the
//! 1,000-replicate bootstrap of every one of them) and `convergence()` (the convergence table,
//! a bootstrap per member count). Compare with a member's cost (`--bench settle`: ~0.3 s per
//! impact) to see what the intervals add to an ensemble.
//!
//! `cargo bench -p dem-tests --bench ensemble_stats`.
use criterion::Criterion;
use granular_crystal::analysis::ensemble::{EnsembleStats, LinePoint, MemberData, SensorValue};
use granular_crystal::model::disorder::DisorderSpec;
use std::hint::black_box;
use std::time::Duration;

fn member(k: u64) -> MemberData {
    // A cheap deterministic spread (no RNG needed for timing).
    let v = |i: usize| 100.0 + ((k * 7919 + i as u64 * 104_729) % 1000) as f64 / 10.0;
    let line = |n: usize, off: usize| -> Vec<LinePoint> {
        (0..n)
            .map(|i| LinePoint {
                x: 8,
                y: i + 1,
                peak: Some(v(i + off)),
                arrival_rel: Some(v(i + off + 1) * 1e-6),
            })
            .collect()
    };
    MemberData {
        sensors: (0..10)
            .map(|i| SensorValue {
                name: format!("X{}Y{}", i + 1, 10),
                x: i + 1,
                y: 10,
                peak: Some(v(i)),
                arrival_rel: Some(v(i + 3) * 1e-6),
            })
            .collect(),
        lines: [line(20, 0), line(20, 30), line(10, 60)],
        settled: serde_json::json!({"open_contacts": v(90), "largest_gap_m": v(91) * 1e-7}),
        traces: None,
        unconfirmed: Vec::new(),
    }
}

fn stats(n: u64) -> EnsembleStats {
    let spec = DisorderSpec::default().resolve("steel").expect("steel");
    EnsembleStats::new(
        "synthetic".into(),
        spec,
        member(1_000_003),
        member(1_000_004),
        (0..n).map(member).collect(),
    )
}

fn main() {
    let mut c = Criterion::default()
        .without_plots()
        .sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .configure_from_args();
    let mut g = c.benchmark_group("ensemble_stats");
    for n in [15, 1000] {
        g.bench_function(format!("new_{n}"), |b| b.iter(|| black_box(stats(n))));
        g.bench_function(format!("new_and_convergence_{n}"), |b| {
            b.iter(|| {
                let s = stats(n);
                black_box(s.convergence().len())
            })
        });
    }
    g.finish();
}

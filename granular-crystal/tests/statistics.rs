//! The layers that turn runs into conclusions, against closed forms and independent code
//! (issue 30, items 1 to 3): the bootstrap's intervals against the normal theory and against a
//! direct recomputation from the documented streams; the convergence table's rows recomputed
//! member by member; the ±5 % statement's search and the predicted member count by hand; every
//! finding of the disorder sweep on both sides of its threshold, with the arguments' roles; the
//! front-shape ratios and the regime margin on small hand-made fields.
use granular_crystal::analysis::bootstrap::{
    Derived, Interval, LEVEL, RESAMPLES, SEED_MIX, bootstrap, percentile_interval,
};
use granular_crystal::analysis::ensemble::{
    CONVERGENCE_RESAMPLES, ConvergenceRow, EnsembleStats, LinePoint, MemberData, X1_FIGURES,
};
use granular_crystal::analysis::pulse::{FrontShape as Front, front_shape};
use granular_crystal::analysis::regime::{Classification, Metrics, Regime, decide};
use granular_crystal::analysis::regime_margin::{margins, nearest_regime, nearest_shape};
use granular_crystal::analysis::sweep::{FINDINGS, Verdict, findings};
use granular_crystal::model::disorder::{Disorder, Distribution, EnsembleMode};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

// ---------------------------------------------------------------------------------------------
// Independent arithmetic: two-pass moments, the percentile by its documented definition, and the
// documented streams (ChaCha8 of `seed ^ SEED_MIX`, stream = replicate's number).

fn mean_std(v: &[f64]) -> (f64, Option<f64>) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = (v.len() > 1)
        .then(|| (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0)).sqrt());
    (m, s)
}

/// The 2.5 % and 97.5 % points of the finite values, linear interpolation between order
/// statistics at `p (len − 1)`.
fn percentiles(mut v: Vec<f64>) -> Interval {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let h = p * (v.len() - 1) as f64;
        let i = h.floor() as usize;
        let j = (i + 1).min(v.len() - 1);
        v[i] + (h - i as f64) * (v[j] - v[i])
    };
    [q(0.025), q(0.975)]
}

fn draws(seed: u64, stream: u64, n: usize) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SEED_MIX);
    rng.set_stream(stream);
    (0..n).map(|_| rng.random_range(0..n)).collect()
}

/// Within `rel` of `b`, or 1e-15 absolute (a std of identical draws is 0 by two passes and a few
/// 1e-17 by the library's shifted one-pass sums).
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= (rel * b.abs()).max(1e-15)
}

fn close_interval(a: Option<Interval>, b: Interval, rel: f64) -> bool {
    a.is_some_and(|a| close(a[0], b[0], rel) && close(a[1], b[1], rel))
}

fn normal_sample(seed: u64, n: usize, mean: f64, sd: f64) -> Vec<Option<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let z: f64 = rand_distr::Distribution::sample(&rand_distr::StandardNormal, &mut rng);
            Some(mean + sd * z)
        })
        .collect()
}

/// No derived figures.
const NONE: &Derived = &|_: &[Option<f64>], _: &[Option<f64>]| vec![];

// ---------------------------------------------------------------------------------------------
// 1. The bootstrap and the convergence table.

/// On 20,000 draws of N(10, 2²) the percentile interval of the mean is `x̄ ± 1.96 s/√n` and
/// that of the standard deviation `s ± 1.96 s/√(2(n − 1))` (the normal theory of the sample
/// std), each end within 0.3 of a standard error (the Monte Carlo error of a 2.5 % point of 1000
/// replicates is about 0.085 of one); the point estimate uses n − 1.
#[test]
fn intervals_of_a_mean_and_a_std_match_the_normal_theory() {
    let n = 20_000;
    let col = normal_sample(11, n, 10.0, 2.0);
    let v: Vec<f64> = col.iter().flatten().copied().collect();
    let (m, s) = mean_std(&v);
    let s = s.unwrap();
    let ci = bootstrap(std::slice::from_ref(&col), n, 5, 0, RESAMPLES, NONE);
    let se_mean = s / (n as f64).sqrt();
    let [lo, hi] = ci.mean[0].unwrap();
    assert!(
        (lo - (m - 1.96 * se_mean)).abs() < 0.3 * se_mean,
        "{lo} against {}",
        m - 1.96 * se_mean
    );
    assert!(
        (hi - (m + 1.96 * se_mean)).abs() < 0.3 * se_mean,
        "{hi} against {}",
        m + 1.96 * se_mean
    );
    let se_std = s / (2.0 * (n as f64 - 1.0)).sqrt();
    let [slo, shi] = ci.std[0].unwrap();
    assert!(
        (slo - (s - 1.96 * se_std)).abs() < 0.3 * se_std,
        "{slo} against {}",
        s - 1.96 * se_std
    );
    assert!(
        (shi - (s + 1.96 * se_std)).abs() < 0.3 * se_std,
        "{shi} against {}",
        s + 1.96 * se_std
    );
    assert_eq!(LEVEL, 0.95);
}

/// Every interval of `bootstrap` against the direct computation: each replicate's members drawn
/// from the documented stream, its mean and its std (n − 1) recomputed by two passes, the
/// percentiles taken by hand. Few members (6, one of them missing in the second column) so that a
/// normalisation of n instead of n − 1 (a factor 0.9 on a std) or another stream moves every
/// interval; streams from 17 on, as the convergence rows use an offset.
#[test]
fn bootstrap_intervals_equal_a_direct_recomputation() {
    let a = [3.1, 4.7, 2.2, 5.9, 4.4, 3.8];
    let b = [1.0, 9.0, 4.0, 16.0, 25.0, 36.0];
    let cols = vec![
        a.iter().map(|&x| Some(x)).collect::<Vec<_>>(),
        b.iter()
            .enumerate()
            .map(|(i, &x)| (i != 2).then_some(x))
            .collect(),
    ];
    let (seed, stream0, reps) = (42u64, 17u64, 300usize);
    let ratio = |m: &[Option<f64>], s: &[Option<f64>]| {
        vec![
            m[0].zip(m[1]).map(|(a, b)| a / b),
            s[0].zip(s[1]).map(|(a, b)| a / b),
        ]
    };
    let ci = bootstrap(&cols, 6, seed, stream0, reps, &ratio);
    let mut per: Vec<[Vec<f64>; 2]> = vec![[vec![], vec![]], [vec![], vec![]]];
    let mut derived: [Vec<f64>; 2] = [vec![], vec![]];
    for r in 0..reps {
        let idx = draws(seed, stream0 + r as u64, 6);
        let mut ms = vec![];
        for (c, col) in cols.iter().enumerate() {
            let v: Vec<f64> = idx.iter().filter_map(|&i| col[i]).collect();
            let (m, s) = mean_std(&v);
            per[c][0].push(m);
            if let Some(s) = s {
                per[c][1].push(s);
            }
            ms.push((m, s));
        }
        derived[0].push(ms[0].0 / ms[1].0);
        if let (Some(x), Some(y)) = (ms[0].1, ms[1].1) {
            derived[1].push(x / y);
        }
    }
    for (c, [means, stds]) in per.iter().enumerate() {
        let want_m = percentiles(means.clone());
        let want_s = percentiles(stds.clone());
        assert!(
            close_interval(ci.mean[c], want_m, 1e-9),
            "mean {c}: {:?} against {want_m:?}",
            ci.mean[c]
        );
        assert!(
            close_interval(ci.std[c], want_s, 1e-9),
            "std {c}: {:?} against {want_s:?}",
            ci.std[c]
        );
    }
    for (d, values) in derived.iter().enumerate() {
        let want = percentiles(values.clone());
        assert!(
            close_interval(ci.derived[d], want, 1e-9),
            "derived {d}: {:?} against {want:?}",
            ci.derived[d]
        );
    }
    // The library's percentile is the same definition.
    let v: Vec<f64> = (0..37).map(|i| f64::from(i * i % 11)).collect();
    assert!(close_interval(
        percentile_interval(v.clone()),
        percentiles(v),
        1e-12
    ));
}

const NY: usize = 20;

fn line(peaks: &[f64]) -> Vec<LinePoint> {
    peaks
        .iter()
        .enumerate()
        .map(|(j, &p)| LinePoint {
            x: 8,
            y: j + 1,
            peak: Some(p),
            arrival_rel: Some(1e-5 * j as f64),
        })
        .collect()
}

fn member(peaks: &[f64]) -> MemberData {
    MemberData {
        sensors: vec![],
        lines: [line(peaks), vec![], vec![]],
        settled: serde_json::Value::Null,
        traces: None,
        unconfirmed: Vec::new(),
    }
}

fn disorder(count: usize, seed: u64, mode: EnsembleMode) -> Disorder {
    Disorder {
        distribution: Distribution::Normal,
        seed,
        tolerance_scale: 1.0,
        sphere_tolerance: 1e-5,
        cylinder_tolerance: 1e-5,
        mode,
        count,
        realization: 0,
    }
}

/// The ideal X1 profile of the synthetic ensembles: 1 on odd rows, 3 on even ones (population
/// CV 1/2; with mirror rows averaged, p(Y4)/p(Y10) = ((3 + 1)/2)/((3 + 1)/2) = 1).
fn ideal_profile() -> Vec<f64> {
    (1..=NY)
        .map(|y| if y % 2 == 1 { 1.0 } else { 3.0 })
        .collect()
}

/// An ensemble of `count` members: member k's peak at row Y is the ideal's times
/// `1 + amp(Y) · z_k`, with `z_k` a fixed pseudo-random sequence in [−1, 1].
fn ensemble(
    count: usize,
    seed: u64,
    mode: EnsembleMode,
    amp: impl Fn(usize) -> f64,
) -> EnsembleStats {
    let ideal = ideal_profile();
    let mut rng = ChaCha8Rng::seed_from_u64(seed + 99);
    let members = (0..count)
        .map(|_| {
            let z: f64 = rng.random_range(-1.0..1.0);
            let p: Vec<f64> = ideal
                .iter()
                .enumerate()
                .map(|(j, &i)| i * (1.0 + amp(j + 1) * z))
                .collect();
            member(&p)
        })
        .collect();
    let boxed: Vec<f64> = ideal.iter().map(|i| 0.98 * i).collect();
    EnsembleStats::new(
        "steel-ptfe".into(),
        disorder(count, seed, mode),
        member(&ideal),
        member(&boxed),
        members,
    )
}

/// The X1 figures of the rows `convergence.csv` shows, recomputed from the members' peaks with
/// the documented streams (rows below the full count: 400 replicates from stream `n · 2³²`; the
/// full count: 1000 from stream 0) and the figures' definitions written out here.
#[test]
fn convergence_rows_equal_a_direct_recomputation() {
    let n = 12;
    let seed = 2012;
    let e = ensemble(n, seed, EnsembleMode::MrSi, |y| 0.02 + 0.003 * y as f64);
    let peaks: Vec<Vec<f64>> = e
        .members
        .iter()
        .map(|m| m.lines[0].iter().map(|p| p.peak.unwrap()).collect())
        .collect();
    let ideal = ideal_profile();
    // mean / ideal averaged over the line, std / mean averaged, population CV of the means.
    let figures = |idx: &[usize]| -> [Option<f64>; 3] {
        let (mut moi, mut rs, mut means) = (0.0, Some(0.0), vec![]);
        for j in 0..NY {
            let v: Vec<f64> = idx.iter().map(|&i| peaks[i][j]).collect();
            let (m, s) = mean_std(&v);
            moi += m / ideal[j] / NY as f64;
            rs = rs.zip(s).map(|(a, s)| a + s / m / NY as f64);
            means.push(m);
        }
        let mm = means.iter().sum::<f64>() / NY as f64;
        let var = means.iter().map(|x| (x - mm).powi(2)).sum::<f64>() / NY as f64;
        [Some(moi), rs, Some(var.sqrt() / mm)]
    };
    let rows = e.convergence();
    assert_eq!(
        rows.iter().map(|r| r.members).collect::<Vec<_>>(),
        (1..=n).collect::<Vec<_>>()
    );
    for r in rows {
        let k = r.members;
        let first: Vec<usize> = (0..k).collect();
        let est = figures(&first);
        let (stream0, reps) = if k == n {
            (0, RESAMPLES)
        } else {
            ((k as u64) << 32, CONVERGENCE_RESAMPLES)
        };
        let mut reps_figs: [Vec<f64>; 3] = [vec![], vec![], vec![]];
        for b in 0..reps {
            let f = figures(&draws(seed, stream0 + b as u64, k));
            for (d, x) in f.into_iter().enumerate() {
                if let Some(x) = x {
                    reps_figs[d].push(x);
                }
            }
        }
        let got = [r.mean_over_ideal, r.mean_relative_std, r.uniformity_cv];
        for d in 0..3 {
            match (got[d].0, est[d]) {
                (Some(a), Some(b)) => {
                    assert!(close(a, b, 1e-12), "row {k} figure {d}: {a} against {b}")
                }
                (a, b) => assert_eq!(a, b, "row {k} figure {d}"),
            }
            if reps_figs[d].is_empty() {
                assert_eq!(got[d].1, None, "row {k} figure {d}");
            } else {
                let want = percentiles(reps_figs[d].clone());
                assert!(
                    close_interval(got[d].1, want, 1e-9),
                    "row {k} figure {d}: {:?} against {want:?}",
                    got[d].1
                );
            }
        }
    }
    // The full count's row is ensemble.json's interval, to the bit.
    assert_eq!(rows[n - 1].mean_over_ideal.1, e.x1_ci("mean_over_ideal"));
}

fn row(members: usize, m: f64, half: f64) -> ConvergenceRow {
    ConvergenceRow {
        members,
        mean_over_ideal: (Some(m), Some([m * (1.0 - half), m * (1.0 + half)])),
        mean_relative_std: (None, None),
        uniformity_cv: (None, None),
    }
}

/// The relative half-width by hand: [0.76, 0.84] about 0.8 is ±5 %; a negative mean counts by
/// its size; no interval, no width.
#[test]
fn relative_half_width_by_hand() {
    let r = ConvergenceRow {
        members: 9,
        mean_over_ideal: (Some(0.8), Some([0.76, 0.84])),
        mean_relative_std: (None, None),
        uniformity_cv: (None, None),
    };
    assert!((r.relative_half_width().unwrap() - 0.05).abs() < 1e-12);
    let neg = ConvergenceRow {
        mean_over_ideal: (Some(-2.0), Some([-2.3, -1.9])),
        ..r
    };
    assert!((neg.relative_half_width().unwrap() - 0.1).abs() < 1e-12);
    let none = ConvergenceRow {
        mean_over_ideal: (Some(0.8), None),
        ..r
    };
    assert_eq!(none.relative_half_width(), None);
}

/// "Members for ±5 %" on constructed tables: the first row from which every later row is in the
/// band; rows below five members do not count; a row that leaves the band resets the search; a
/// table that ends outside the band has no answer; a row without an interval is outside.
#[test]
fn members_for_target_on_constructed_tables() {
    let table = |halves: &[f64]| -> Vec<ConvergenceRow> {
        halves
            .iter()
            .enumerate()
            .map(|(i, &h)| row(i + 1, 0.9, h))
            .collect()
    };
    let f = EnsembleStats::members_for_target;
    // Enters at 6, leaves at 8, re-enters at 9 for good.
    assert_eq!(
        f(&table(&[
            0.0, 0.0, 0.0, 0.0, 0.06, 0.04, 0.045, 0.07, 0.04, 0.03, 0.02, 0.01
        ])),
        Some(9)
    );
    // In from 5 on (rows 1-4 in the band too, but not trusted).
    assert_eq!(f(&table(&[0.0, 0.3, 0.0, 0.2, 0.049, 0.03, 0.02])), Some(5));
    // Rows below five in the band, then out at 5: from 6.
    assert_eq!(f(&table(&[0.0, 0.0, 0.0, 0.0, 0.051, 0.03, 0.02])), Some(6));
    // Ends outside: none.
    assert_eq!(f(&table(&[0.0, 0.0, 0.0, 0.0, 0.04, 0.03, 0.06])), None);
    // Leaves twice.
    assert_eq!(
        f(&table(&[
            0.1, 0.1, 0.1, 0.1, 0.01, 0.06, 0.01, 0.06, 0.01, 0.01
        ])),
        Some(9)
    );
    // A row without an interval breaks the run.
    let mut t = table(&[0.0, 0.0, 0.0, 0.0, 0.01, 0.01, 0.01, 0.01]);
    t[6].mean_over_ideal.1 = None;
    assert_eq!(f(&t), Some(8));
    // Thinned tables (the sizes of a large ensemble) count members, not rows.
    let thin = vec![
        row(50, 1.0, 0.08),
        row(100, 1.0, 0.045),
        row(126, 1.0, 0.051),
        row(158, 1.0, 0.04),
    ];
    assert_eq!(f(&thin), Some(158));
}

/// The predicted members `(1.96 · cv / 0.05)²` rounded up, by hand: members whose X1 line is
/// the ideal times 0.9, 1.0, 1.1 and 1.0 have line averages of peak / ideal 0.9, 1, 1.1, 1:
/// mean 1, sample std √(0.02/3), so 1.96² · (0.02/3) / 0.05² = 10.24, i.e. 11 members. With
/// the population std (n) it would be 7.68, i.e. 8.
#[test]
fn predicted_members_by_hand() {
    let ideal = ideal_profile();
    let members = [0.9, 1.0, 1.1, 1.0]
        .iter()
        .map(|f| member(&ideal.iter().map(|i| i * f).collect::<Vec<_>>()))
        .collect();
    let e = EnsembleStats::new(
        "steel-ptfe".into(),
        disorder(4, 1, EnsembleMode::MrSi),
        member(&ideal),
        member(&ideal),
        members,
    );
    assert_eq!(e.predicted_members_for_target(), Some(11));
    // No spread needs one member (never zero).
    let still = (0..3).map(|_| member(&ideal)).collect();
    let e = EnsembleStats::new(
        "steel-ptfe".into(),
        disorder(3, 1, EnsembleMode::MrSi),
        member(&ideal),
        member(&ideal),
        still,
    );
    assert_eq!(e.predicted_members_for_target(), Some(1));
}

// ---------------------------------------------------------------------------------------------
// 2. The disorder sweep's six findings, each on both sides of its threshold.

/// The finding `name`'s verdict.
fn verdict(
    system: &str,
    mr: Option<&EnsembleStats>,
    sr: Option<&EnsembleStats>,
    name: &str,
) -> Verdict {
    findings(system, mr, sr)
        .into_iter()
        .find(|(n, _)| *n == name)
        .unwrap()
        .1
}

/// Sets the interval of X1 figure `figure`.
fn set_ci(e: &mut EnsembleStats, figure: &str, ci: Interval) {
    let k = X1_FIGURES.iter().position(|f| *f == figure).unwrap();
    e.ci.derived[k] = Some(ci);
}

fn pair() -> (EnsembleStats, EnsembleStats) {
    (
        ensemble(8, 3, EnsembleMode::MrSi, |_| 0.02),
        ensemble(8, 4, EnsembleMode::SrMi, |_| 0.02),
    )
}

/// 1: the MR-SI X1 mean over the ideal within [0.8, 1): holds just inside both ends, fails just
/// outside either; the SR-MI ensemble plays no part.
#[test]
fn finding_1_slightly_below_ideal() {
    let f = "mr_slightly_below_ideal";
    let (mut mr, mut sr) = pair();
    for (ci, want) in [
        ([0.81, 0.83], Verdict::Holds),
        ([0.97, 0.99], Verdict::Holds),
        ([0.77, 0.79], Verdict::Fails),
        ([1.01, 1.03], Verdict::Fails),
        ([0.79, 0.81], Verdict::Undecided),
        ([0.99, 1.01], Verdict::Undecided),
    ] {
        set_ci(&mut mr, "mean_over_ideal", ci);
        set_ci(&mut sr, "mean_over_ideal", [0.5, 0.6]);
        assert_eq!(
            verdict("steel-ptfe", Some(&mr), Some(&sr), f),
            want,
            "{ci:?}"
        );
        // The roles: SR's figure in MR's place decides otherwise.
        assert_eq!(
            verdict("steel-ptfe", Some(&sr), Some(&mr), f),
            Verdict::Fails,
            "{ci:?} swapped"
        );
    }
    assert_eq!(
        verdict("steel-ptfe", None, Some(&sr), f),
        Verdict::NotApplicable
    );
}

/// 2: MR-SI's spread above SR-MI's (intervals apart): holds, fails with the roles swapped, and
/// undecided when they overlap.
#[test]
fn finding_2_mr_spread_exceeds_sr() {
    let f = "mr_spread_exceeds_sr";
    let (mut mr, mut sr) = pair();
    set_ci(&mut mr, "mean_relative_std", [0.0501, 0.06]);
    set_ci(&mut sr, "mean_relative_std", [0.04, 0.05]);
    assert_eq!(
        verdict("steel-ptfe", Some(&mr), Some(&sr), f),
        Verdict::Holds
    );
    assert_eq!(
        verdict("steel-ptfe", Some(&sr), Some(&mr), f),
        Verdict::Fails
    );
    set_ci(&mut mr, "mean_relative_std", [0.0499, 0.06]);
    assert_eq!(
        verdict("steel-ptfe", Some(&mr), Some(&sr), f),
        Verdict::Undecided
    );
    // Another figure's interval (the deviation) is not the spread.
    set_ci(&mut mr, "mean_relative_std", [0.01, 0.02]);
    set_ci(&mut mr, "rms_deviation_from_ideal_box", [0.5, 0.6]);
    assert_eq!(
        verdict("steel-ptfe", Some(&mr), Some(&sr), f),
        Verdict::Fails
    );
    assert_eq!(
        verdict("steel-ptfe", Some(&mr), None, f),
        Verdict::NotApplicable
    );
}

/// 3: SR-MI's RMS deviation from the box ideal above MR-SI's: holds, fails with the roles
/// swapped, undecided across.
#[test]
fn finding_3_sr_deviates_more_than_mr() {
    let f = "sr_deviates_more_than_mr";
    let (mut mr, mut sr) = pair();
    set_ci(&mut sr, "rms_deviation_from_ideal_box", [0.0301, 0.04]);
    set_ci(&mut mr, "rms_deviation_from_ideal_box", [0.02, 0.03]);
    assert_eq!(
        verdict("steel-ptfe", Some(&mr), Some(&sr), f),
        Verdict::Holds
    );
    assert_eq!(
        verdict("steel-ptfe", Some(&sr), Some(&mr), f),
        Verdict::Fails
    );
    set_ci(&mut sr, "rms_deviation_from_ideal_box", [0.0299, 0.04]);
    assert_eq!(
        verdict("steel-ptfe", Some(&mr), Some(&sr), f),
        Verdict::Undecided
    );
    set_ci(&mut sr, "rms_deviation_from_ideal_box", [0.01, 0.0199]);
    assert_eq!(
        verdict("steel-ptfe", Some(&mr), Some(&sr), f),
        Verdict::Fails
    );
    set_ci(&mut sr, "mean_relative_std", [0.9, 1.0]);
    assert_eq!(
        verdict("steel-ptfe", Some(&mr), Some(&sr), f),
        Verdict::Fails
    );
}

/// 4: steel-steel's MR-SI profile more uniform than the ideal's (CV interval below the ideal's
/// CV, 1/2 by hand for the alternating 1, 3 profile): holds 2 % below, fails 2 % above, n/a for
/// other systems; the ensemble's interval against the ideal's value, not the other way round.
#[test]
fn finding_4_steel_steel_more_uniform() {
    let f = "steel_steel_more_uniform";
    let (mut mr, sr) = pair();
    let ideal_cv = mr.x1_summary().ideal_uniformity_cv.unwrap();
    assert!((ideal_cv - 0.5).abs() < 1e-12, "{ideal_cv}");
    set_ci(&mut mr, "uniformity_cv", [0.45, 0.49]);
    assert_eq!(
        verdict("steel-steel", Some(&mr), Some(&sr), f),
        Verdict::Holds
    );
    set_ci(&mut mr, "uniformity_cv", [0.51, 0.55]);
    assert_eq!(
        verdict("steel-steel", Some(&mr), Some(&sr), f),
        Verdict::Fails
    );
    set_ci(&mut mr, "uniformity_cv", [0.49, 0.51]);
    assert_eq!(
        verdict("steel-steel", Some(&mr), Some(&sr), f),
        Verdict::Undecided
    );
    set_ci(&mut mr, "uniformity_cv", [0.45, 0.49]);
    assert_eq!(
        verdict("steel-ptfe", Some(&mr), Some(&sr), f),
        Verdict::NotApplicable
    );
    assert_eq!(
        verdict("delrin-steel", Some(&mr), Some(&sr), f),
        Verdict::NotApplicable
    );
    // SR-MI's interval is not the one judged.
    let mut sr2 = ensemble(8, 4, EnsembleMode::SrMi, |_| 0.02);
    set_ci(&mut sr2, "uniformity_cv", [0.9, 1.0]);
    assert_eq!(
        verdict("steel-steel", Some(&mr), Some(&sr2), f),
        Verdict::Holds
    );
    assert_eq!(
        verdict("steel-steel", Some(&sr2), Some(&mr), f),
        Verdict::Fails
    );
}

/// 5: delrin-steel's MR-SI front more squared than the ideal's (r_edge interval above the ideal's
/// r_edge, 1 by hand): holds 2 % above, fails 2 % below, n/a for other systems.
#[test]
fn finding_5_delrin_steel_more_squared() {
    let f = "delrin_steel_more_squared";
    let (mut mr, sr) = pair();
    let ideal = mr.x1_summary().ideal_r_edge.unwrap();
    assert!((ideal - 1.0).abs() < 1e-12, "{ideal}");
    set_ci(&mut mr, "r_edge", [1.02, 1.1]);
    assert_eq!(
        verdict("delrin-steel", Some(&mr), Some(&sr), f),
        Verdict::Holds
    );
    set_ci(&mut mr, "r_edge", [0.9, 0.98]);
    assert_eq!(
        verdict("delrin-steel", Some(&mr), Some(&sr), f),
        Verdict::Fails
    );
    set_ci(&mut mr, "r_edge", [0.99, 1.01]);
    assert_eq!(
        verdict("delrin-steel", Some(&mr), Some(&sr), f),
        Verdict::Undecided
    );
    set_ci(&mut mr, "r_edge", [1.02, 1.1]);
    assert_eq!(
        verdict("steel-steel", Some(&mr), Some(&sr), f),
        Verdict::NotApplicable
    );
    let mut sr2 = ensemble(8, 4, EnsembleMode::SrMi, |_| 0.02);
    set_ci(&mut sr2, "r_edge", [0.5, 0.6]);
    assert_eq!(
        verdict("delrin-steel", Some(&mr), Some(&sr2), f),
        Verdict::Holds
    );
    assert_eq!(
        verdict("delrin-steel", Some(&sr2), Some(&mr), f),
        Verdict::Fails
    );
}

/// 6: the MR-SI scatter larger at the sides (rows 1–5, 16–20) than in the middle (8–13), point
/// estimates: side amplitude 3 % above the middle's holds, 3 % below fails, rows 6, 7, 14, 15 do
/// not count, and SR-MI's scatter plays no part.
#[test]
fn finding_6_scatter_larger_at_sides() {
    let f = "scatter_larger_at_sides";
    let side = |y: usize| y <= 5 || y >= 16;
    let mid = |y: usize| (8..=13).contains(&y);
    let make = |a_side: f64, a_mid: f64, a_other: f64, mode, seed| {
        ensemble(6, seed, mode, move |y| {
            if side(y) {
                a_side
            } else if mid(y) {
                a_mid
            } else {
                a_other
            }
        })
    };
    let holds = make(0.0103, 0.01, 0.5, EnsembleMode::MrSi, 3);
    let fails = make(0.0097, 0.01, 0.0, EnsembleMode::MrSi, 3);
    let sr_opposite = make(0.001, 0.1, 0.0, EnsembleMode::SrMi, 4);
    assert_eq!(
        verdict("steel-ptfe", Some(&holds), Some(&sr_opposite), f),
        Verdict::Holds
    );
    assert_eq!(
        verdict("steel-ptfe", Some(&fails), Some(&sr_opposite), f),
        Verdict::Fails
    );
    assert_eq!(
        verdict("steel-ptfe", Some(&sr_opposite), Some(&holds), f),
        Verdict::Fails
    );
    assert_eq!(
        verdict("steel-ptfe", None, Some(&holds), f),
        Verdict::NotApplicable
    );
    assert_eq!(FINDINGS.len(), 6);
}

// ---------------------------------------------------------------------------------------------
// 3. The front-shape ratios and the regime margin by hand.

/// A 20-row column whose rows differ from their mirrors: with `sym(Y) = (p(Y) + p(21 − Y))/2`,
/// sym(10) = (4 + 2)/2 = 3, sym(7) = (3 + 1)/2 = 2, sym(4) = (2 + 1)/2 = 1.5, and the largest of
/// rows 4–9 is sym(6) = (5 + 1)/2 = 3: r_mid = 2/3, r_edge = 1/2 (circular, at its threshold),
/// r_max = 1. Pairing a row with Y ± 1 of its mirror changes every one of them.
#[test]
fn front_shape_ratios_by_hand() {
    let p = [
        1.0, 1.0, 1.0, 2.0, 1.0, 5.0, 3.0, 1.0, 1.0, 4.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0,
        1.0, 1.0,
    ];
    let m = front_shape(&p);
    assert_eq!(m.rows, [10, 7, 4]);
    assert!((m.r_mid - 2.0 / 3.0).abs() < 1e-15, "{m:?}");
    assert!((m.r_edge - 0.5).abs() < 1e-15, "{m:?}");
    assert!((m.r_max - 1.0).abs() < 1e-15, "{m:?}");
    assert_eq!(m.shape, Front::Circular);
}

/// The ensemble's r_edge (mean profile, mirror rows averaged) by hand on the same column: 1/2;
/// and on the alternating ideal, 1 (pairing a row with its mirror's neighbour would not give
/// either).
#[test]
fn ensemble_r_edge_by_hand() {
    let p = [
        1.0, 1.0, 1.0, 2.0, 1.0, 5.0, 3.0, 1.0, 1.0, 4.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0,
        1.0, 1.0,
    ];
    let ideal = ideal_profile();
    let e = EnsembleStats::new(
        "steel-ptfe".into(),
        disorder(2, 1, EnsembleMode::MrSi),
        member(&ideal),
        member(&ideal),
        vec![member(&p), member(&p)],
    );
    let x = e.x1_summary();
    assert!((x.r_edge.unwrap() - 0.5).abs() < 1e-15, "{x:?}");
    assert!((x.ideal_r_edge.unwrap() - 1.0).abs() < 1e-15, "{x:?}");
}

fn metrics(
    axis_share: f64,
    lead_over_trough: f64,
    convexity: f64,
    reach_ratio: f64,
) -> Classification {
    let m = Metrics {
        max_force_n: 1.0,
        reach_axis: 10.0,
        reach_diagonal: 10.0 * reach_ratio,
        reach_ratio,
        lead_axis_n: 1.0,
        lead_diagonal_n: 1.0,
        trough_axis_n: 0.1,
        trough_diagonal_n: 0.1,
        axis_share,
        lead_over_trough,
        convexity,
    };
    let (regime, shape) = decide(&m);
    Classification {
        regime,
        shape,
        metrics: m,
    }
}

/// The nearest threshold and its factor, written out: the candidates' |ln factor| are listed in
/// each case, and the answer is the smallest (the farthest is a different test in every case).
#[test]
fn regime_margin_by_hand() {
    // Pulsed: axis 0.5/0.8 (|ln| 0.47), lead 30/20 (0.41), convexity 0.95/0.9 (0.054).
    // Shape: reach 1.0 against 1.2 (0.18) and 0.85 (0.16): the diamond test.
    let c = metrics(0.5, 30.0, 0.95, 1.0);
    assert_eq!(c.regime, Regime::Pulsed);
    let n = nearest_regime(&c);
    assert_eq!(n.metric, "convexity");
    assert!((n.factor - 0.95 / 0.9).abs() < 1e-12 && n.holds);
    let s = nearest_shape(&c).unwrap();
    assert_eq!((s.metric, s.threshold), ("reach_ratio", 0.85));
    assert!((s.factor - 1.0 / 0.85).abs() < 1e-12 && !s.holds);
    // Reach 1.1: 1.2 (0.087) nearer than 0.85 (0.26).
    let s = nearest_shape(&metrics(0.5, 30.0, 0.95, 1.1)).unwrap();
    assert_eq!(s.threshold, 1.2);
    assert!((s.factor - 1.1 / 1.2).abs() < 1e-12);
    // Pulsed, lead nearest: axis 0.3/0.8 (0.98), lead 21/20 (0.049), convexity 0.99/0.9 (0.095).
    let n = nearest_regime(&metrics(0.3, 21.0, 0.99, 1.0));
    assert_eq!(n.metric, "lead_over_trough");
    assert!((n.factor - 1.05).abs() < 1e-12);
    // Pulsed, axis nearest: 0.75/0.8 (0.065), lead 40/20 (0.69), convexity 1.0/0.9 (0.105).
    let n = nearest_regime(&metrics(0.75, 40.0, 1.0, 1.0));
    assert_eq!(n.metric, "axis_share");
    assert!((n.factor - 0.75 / 0.8).abs() < 1e-12 && !n.holds);
    // Transitional, both pulsed tests failing: the farther of them (lead 5/20, 1.39; convexity
    // 0.5/0.9, 0.59) is its boundary, against axis 0.7/0.8 (0.134): the axis is nearest.
    let c = metrics(0.7, 5.0, 0.5, 1.0);
    assert_eq!(c.regime, Regime::Transitional);
    assert_eq!(nearest_regime(&c).metric, "axis_share");
    // Transitional, both failing, axis far (0.2/0.8, 1.39): lead 18/20 (0.105) and convexity
    // 0.5/0.9 (0.59): crossing needs both, so the convexity (the farther) is the boundary.
    let n = nearest_regime(&metrics(0.2, 18.0, 0.5, 1.0));
    assert_eq!(n.metric, "convexity");
    assert!((n.factor - 0.5 / 0.9).abs() < 1e-12);
    // Transitional, only the lead failing (18/20, 0.105; convexity holds): the lead.
    let n = nearest_regime(&metrics(0.2, 18.0, 0.95, 1.0));
    assert_eq!(n.metric, "lead_over_trough");
    assert!((n.factor - 0.9).abs() < 1e-12);
    // Directional: the axis test only, no shape test.
    let c = metrics(0.9, 30.0, 0.95, 1.0);
    assert_eq!(margins(&c).len(), 1);
    assert_eq!(nearest_regime(&c).metric, "axis_share");
    assert!(nearest_shape(&c).is_none());
}

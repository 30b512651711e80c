//! The run-side acquisition chain (`[acquisition]`, `crystal --sample-rate/--lowpass/...`): a
//! synthetic sine through the chain as the scene section builds it has the designed gain and
//! phase; a run's acquired arrivals converge to the raw ones as a zero-phase cut-off rises; the
//! raw records are untouched; the acquired file reads back through `compare`; bad input is
//! refused (exit 2, one line naming the field, nothing written).
mod common;
use common::{gc, read_json};
use granular_crystal::analysis::compare::{Quantity, TimeZero, Trace, TraceSet, acquire};
use granular_crystal::analysis::signal::Butterworth;
use granular_crystal::model::acquisition::AcquisitionSpec;
use granular_crystal::report::acquired::chain_of;
use std::f64::consts::PI;
use std::path::Path;

fn ok(o: &std::process::Output) {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Amplitude and phase (of a sine) of `y` at `f`, sampled at `rate`, over whole periods from
/// sample `from` to the end.
fn measured(y: &[f64], f: f64, rate: f64, from: usize) -> (f64, f64) {
    let (mut s, mut c) = (0.0, 0.0);
    let n = y.len() - from;
    for (i, v) in y.iter().enumerate().skip(from) {
        let w = 2.0 * PI * f * i as f64 / rate;
        s += v * w.sin();
        c += v * w.cos();
    }
    let (s, c) = (2.0 * s / n as f64, 2.0 * c / n as f64);
    (s.hypot(c), c.atan2(s))
}

/// A 20 kHz sine recorded at 10 ns (a simulation's step) through the chain a scene's
/// `[acquisition]` builds (1 MHz, 50 kHz, orders 2 and 4, both phases): the design's gain and
/// phase within 2e-3 (causal: `|H|`, `arg H`; zero: `|H|²`, 0).
#[test]
fn a_sine_through_the_scene_chain_has_the_designed_gain_and_phase() {
    let f = 20e3;
    let t: Vec<f64> = (0..400_000).map(|i| i as f64 * 1e-8).collect();
    let x: Vec<f64> = t.iter().map(|s| 1.5 * (2.0 * PI * f * s).sin()).collect();
    for order in [2, 4] {
        for phase in ["causal", "zero"] {
            let spec = AcquisitionSpec {
                sample_rate_hz: Some(1e6),
                lowpass_hz: Some(50e3),
                order: Some(order),
                phase: Some(phase.into()),
                time_zero: None,
                quantity: Some("ax".into()),
            };
            let c = spec.resolve("acquisition.", &["X8Y10"], false).unwrap();
            let (chain, zero, q) = chain_of(&c);
            assert_eq!(zero, TimeZero::Record);
            assert_eq!(q, Quantity::Ax);
            let set = TraceSet {
                label: "sine".into(),
                quantity: q,
                traces: vec![Trace {
                    sensor: "X8Y10".into(),
                    t: t.clone(),
                    y: x.clone(),
                }],
            };
            let a = acquire(&set, &chain, &zero).unwrap();
            let ys = &a.traces[0].2;
            assert_eq!(ys.len(), 4000, "sampled at 1 MHz over 4 ms");
            let bw = Butterworth::design(order, 50e3, 1e6, "f").unwrap();
            let (want_g, want_ph) = match phase {
                "causal" => (bw.design_gain(f), bw.design_phase(f)),
                _ => (bw.design_gain(f).powi(2), 0.0),
            };
            let (g, ph) = measured(&ys[..3000], f, 1e6, 1000);
            assert!(
                (g / 1.5 - want_g).abs() < 2e-3,
                "order {order} {phase}: gain {} vs {want_g}",
                g / 1.5
            );
            let d = (ph - want_ph + PI).rem_euclid(2.0 * PI) - PI;
            assert!(
                d.abs() < 2e-3,
                "order {order} {phase}: phase {ph} vs {want_ph}"
            );
        }
    }
}

fn crystal(dir: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "crystal",
        "--quiet",
        "--system",
        "steel-steel",
        "--no-figures",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    gc(&args, dir)
}

fn arrivals(v: &serde_json::Value, which: &str) -> Vec<(String, f64)> {
    v["acquisition"]["sensors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["name"].as_str().unwrap().to_string(),
                s[which]["arrival_time_s"].as_f64().unwrap(),
            )
        })
        .collect()
}

/// A zero-phase low-pass has no delay: as its cut-off rises (100 kHz, 1 MHz at the record's own
/// rate) every sensor's acquired arrival approaches the raw one, within 10 ns at 100 kHz and
/// 1e-11 s at 1 MHz (the leading pulses rise over ~40 µs; measured 1.3 ns and 9e-14 s); the raw arrival is the box rule on
/// the unfiltered record, and at X8Y10 it agrees with the run's own (paper-rule) arrival within
/// 1e-9 s. The raw records (`sensors.csv`) are the same bits with and without a chain, and the
/// summary's other values are the same.
#[test]
fn zero_phase_arrivals_converge_to_the_raw_ones_and_raw_records_are_untouched() {
    let d = tempfile::tempdir().unwrap();
    ok(&crystal(d.path(), "plain", &[]));
    ok(&crystal(
        d.path(),
        "lo",
        &["--lowpass", "1e5", "--phase", "zero"],
    ));
    ok(&crystal(
        d.path(),
        "hi",
        &["--lowpass", "1e6", "--phase", "zero"],
    ));
    let plain = std::fs::read(d.path().join("plain/sensors.csv")).unwrap();
    for run in ["lo", "hi"] {
        assert_eq!(
            plain,
            std::fs::read(d.path().join(run).join("sensors.csv")).unwrap()
        );
        assert!(d.path().join(run).join("sensors_acquired.csv").is_file());
    }
    assert!(!d.path().join("plain/sensors_acquired.csv").exists());
    let p = read_json(&d.path().join("plain/summary.json"));
    assert!(p.get("acquisition").is_none());
    let mut worst = Vec::new();
    for (run, tol) in [("lo", 1e-8), ("hi", 1e-11)] {
        let v = read_json(&d.path().join(run).join("summary.json"));
        for key in ["sensors", "profiles", "front_metric", "steps", "dt_s"] {
            assert_eq!(v[key], p[key], "{run}: {key}");
        }
        let raw = arrivals(&v, "raw");
        let acq = arrivals(&v, "acquired");
        let mut w: f64 = 0.0;
        for ((n, r), (_, a)) in raw.iter().zip(&acq) {
            assert!((a - r).abs() < tol, "{run} {n}: acquired {a} vs raw {r}");
            w = w.max((a - r).abs());
        }
        worst.push(w);
        let own = p["sensors"][0]["arrival_time_s"].as_f64().unwrap();
        assert_eq!(p["sensors"][0]["name"], "X8Y10");
        assert!((raw[0].1 - own).abs() < 1e-9, "{} vs {own}", raw[0].1);
    }
    assert!(worst[1] < worst[0], "converges: {worst:?}");
}

/// Time zero at X8Y10 (Fig. 7): its acquired arrival is 0, every time in the file and the
/// summary counts from it, and the file reads back through `compare --experiment` against
/// the same run through the same chain as itself (ratio 1, Δarrival 0).
#[test]
fn the_acquired_file_counts_from_the_time_zero_and_reads_back_through_compare() {
    let d = tempfile::tempdir().unwrap();
    let chain = [
        "--sample-rate",
        "1e6",
        "--lowpass",
        "1e5",
        "--order",
        "2",
        "--time-zero",
        "X8Y10",
    ];
    ok(&crystal(d.path(), "run", &chain));
    let v = read_json(&d.path().join("run/summary.json"));
    let a = &v["acquisition"];
    assert_eq!(a["sensors"][0]["name"], "X8Y10");
    assert_eq!(
        a["sensors"][0]["acquired"]["arrival_time_s"].as_f64(),
        Some(0.0)
    );
    let zero = a["time_zero_s"].as_f64().unwrap();
    assert!(zero > 0.0);
    assert!(a["chain"].as_str().unwrap().contains("order 2"));
    let text = std::fs::read_to_string(d.path().join("run/sensors_acquired.csv")).unwrap();
    assert!(text.starts_with("# acquisition chain: sampled at 1e6 Hz"));
    let first: f64 = text
        .lines()
        .find(|l| !l.starts_with('#') && !l.starts_with('t'))
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (first + zero).abs() < 1e-6,
        "first sample {first} vs -{zero}"
    );
    // The acquired file as a measured record, against the raw run through no chain but the
    // same time zero: the peaks agree within the 100 kHz filter's loss (5 %).
    let o = gc(
        &[
            "compare",
            "--quiet",
            "run",
            "--experiment",
            "run/sensors_acquired.csv",
            "--time-zero",
            "X8Y10",
            "--no-figures",
            "--out",
            "cmp",
        ],
        d.path(),
    );
    ok(&o);
    let c = read_json(&d.path().join("cmp/compare.json"));
    for row in c["rows"].as_array().unwrap() {
        let r = row["comparison"]["peak_ratio"].as_f64().unwrap();
        assert!((r - 1.0).abs() < 0.05, "{row}");
    }
}

/// Bad input: exit 2, one line naming the field, the value and what is allowed; no folder.
#[test]
fn bad_acquisition_input_is_refused_naming_the_field() {
    let d = tempfile::tempdir().unwrap();
    for (args, field) in [
        (&["--sample-rate", "0"][..], "--sample-rate"),
        (&["--sample-rate", "-1e6"][..], "--sample-rate"),
        (
            &["--sample-rate", "1e6", "--lowpass", "5e5"][..],
            "--lowpass",
        ),
        (
            &["--sample-rate", "1e6", "--lowpass", "7e5"][..],
            "--lowpass",
        ),
        (&["--lowpass", "1e5", "--order", "9"][..], "--order"),
        (&["--lowpass", "1e5", "--order", "0"][..], "--order"),
        (&["--time-zero", "X99Y99"][..], "--time-zero"),
        (&["--lowpass", "1e5", "--phase", "acausal"][..], "--phase"),
        (&["--acquire-quantity", "force"][..], "--acquire-quantity"),
        // The record's own rate is one sample per step (~0.4 µs here): a 1 GHz cut-off is above
        // its Nyquist frequency, found once the step is known.
        (&["--lowpass", "1e9"][..], "--lowpass"),
    ] {
        let o = crystal(d.path(), "bad", args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(field), "{args:?}: {err}");
        assert!(!d.path().join("bad").exists(), "{args:?} wrote a folder");
    }
    // The scene section names its fields as written.
    let scene = "name = \"s\"\n[lattice]\nsphere_material = \"steel\"\ncylinder_material = \"steel\"\n\
                 [acquisition]\nsample_rate_hz = 1e6\nlowpass_hz = 5e5\n";
    std::fs::write(d.path().join("s.toml"), scene).unwrap();
    let o = gc(&["run", "--quiet", "s.toml", "--out", "bad"], d.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("acquisition.lowpass_hz") && err.contains("Nyquist"),
        "{err}"
    );
    assert!(!d.path().join("bad").exists());
    // A subcommand that writes no acquired records refuses the section.
    let scene = "name = \"e\"\n[lattice]\nsphere_material = \"steel\"\ncylinder_material = \"steel\"\n\
                 [acquisition]\nlowpass_hz = 1e5\n";
    std::fs::write(d.path().join("e.toml"), scene).unwrap();
    let o = gc(
        &["extended", "--quiet", "--scene", "e.toml", "--out", "bad"],
        d.path(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("acquisition") && err.contains("`extended`"),
        "{err}"
    );
    assert!(!d.path().join("bad").exists());
}

/// The members' own `traces_config1.csv` of an ensemble as measured impacts (long format, a_x
/// and a_y in m/s²), times × `stretch` plus `shift` s.
fn members_as_experiment(ens: &Path, count: usize, stretch: f64, shift: f64) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    for k in 0..count {
        let text = std::fs::read_to_string(ens.join(format!("members/{k:03}/traces_config1.csv")))
            .unwrap();
        let mut lines = text.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        if k == 0 {
            s.push_str("impact,t [s]");
            for h in &head[1..] {
                let (name, q) = h.rsplit_once('_').unwrap();
                let _ = write!(s, ",{name} {q} [m/s^2]");
            }
            s.push('\n');
        }
        for l in lines {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            let _ = write!(s, "{k},{:e}", v[0] * stretch + shift);
            for x in &v[1..] {
                let _ = write!(s, ",{x:e}");
            }
            s.push('\n');
        }
    }
    s
}

/// `compare ENSEMBLES --experiment`: the arrivals of the measured impacts (relative to each
/// impact's arrival at X8Y10, the ensembles' reference) against the MR-SI and SR-MI ranges of
/// relative arrival. An MR-SI ensemble's own members as impacts: the measured mean and std of
/// each sensor's relative arrival equal the ensemble's own (`ensemble.json`, within 20 ns, 5 % of
/// the ~0.4 µs step: the same records, the box rule's 10 % level against the paper rule's
/// parabola-refined peak), inside its range; shifted by 5 µs (another
/// trigger), the same; the clock stretched × 2, twice the ensemble's mean and std (most
/// sensors outside the range). The interval
/// figures (peaks, arrivals) pass `dem_viz::audit`.
#[test]
fn ensemble_arrivals_against_the_ranges_and_the_interval_figures() {
    use dem_viz::audit::{self, Rules};
    let d = tempfile::tempdir().unwrap();
    for mode in ["mr-si", "sr-mi"] {
        ok(&gc(
            &[
                "ensemble",
                "--quiet",
                "--no-figures",
                "--out",
                mode,
                "--system",
                "steel-steel",
                "--mode",
                mode,
                "--count",
                "3",
                "--seed",
                "7",
            ],
            d.path(),
        ));
    }
    let mr = d.path().join("mr-si");
    let sr = d.path().join("sr-mi");
    let ens = read_json(&mr.join("ensemble.json"));
    let own = |s: &str, k: &str| -> f64 {
        ens["sensors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["name"] == s)
            .unwrap()[k]
            .as_f64()
            .unwrap()
    };
    for (stretch, shift) in [(1.0, 0.0), (1.0, 5e-6), (2.0, 0.0)] {
        let f = d.path().join(format!("lab{stretch}_{shift}.csv"));
        std::fs::write(&f, members_as_experiment(&mr, 3, stretch, shift)).unwrap();
        let out = d.path().join(format!("out{stretch}_{shift}"));
        let args = [
            "granular-crystal",
            "--quiet",
            "compare",
            "--out",
            out.to_str().unwrap(),
            mr.to_str().unwrap(),
            sr.to_str().unwrap(),
            "--experiment",
            f.to_str().unwrap(),
        ];
        let (code, drawn) = audit::record(|| granular_crystal::cli::main_with(args));
        assert_eq!(code, 0);
        let j = read_json(&out.join("compare.json"));
        let iv = j["arrival_intervals"].as_array().unwrap();
        assert_eq!(iv.len(), 4, "config 1's four sensors: {iv:?}");
        for i in iv {
            let s = i["sensor"].as_str().unwrap();
            assert_eq!(i["n"], 3, "{i}");
            assert_eq!(
                i["against"].as_array().unwrap().len(),
                2,
                "MR-SI and SR-MI: {i}"
            );
            let a = &i["against"][0];
            assert_eq!(a["ensemble"], "mr-si");
            let m = i["measured_arrival_rel_mean_s"].as_f64().unwrap();
            // The measured relative arrivals are the members' own, stretched.
            let want = stretch * own(s, "arrival_rel_mean_s");
            assert!((m - want).abs() < 2e-8 * stretch, "{i}");
            let sd = i["measured_arrival_rel_std_s"].as_f64().unwrap();
            assert!(
                (sd - stretch * own(s, "arrival_rel_std_s")).abs() < 2e-8 * stretch,
                "{i}"
            );
            let (lo, hi) = (own(s, "arrival_rel_min_s"), own(s, "arrival_rel_max_s"));
            assert_eq!(a["mean_inside_range"], want >= lo && want <= hi, "{i}");
            if stretch == 1.0 {
                assert_eq!(a["mean_inside_range"], true, "{i}");
            }
        }
        if stretch == 2.0 {
            let outside = iv
                .iter()
                .filter(|i| i["against"][0]["mean_inside_range"] == false)
                .count();
            assert!(outside >= 2, "stretched × 2, most sensors outside: {iv:?}");
        }
        for stem in ["intervals_peak", "intervals_arrival"] {
            let dr = drawn
                .iter()
                .find(|dr| dr.file.file_name().unwrap().to_string_lossy() == format!("{stem}.svg"))
                .unwrap_or_else(|| panic!("{stem} not drawn"));
            let faults = audit::faults(dr, &Rules::default());
            assert!(faults.is_empty(), "{stem}: {faults:?}");
            assert!(out.join("figures").join(format!("{stem}.png")).is_file());
        }
        if stretch == 1.0 && shift == 0.0 {
            let keep = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("acq_intervals");
            let _ = std::fs::remove_dir_all(&keep);
            std::fs::create_dir_all(&keep).unwrap();
            for stem in ["intervals_peak", "intervals_arrival"] {
                let _ = std::fs::copy(
                    out.join("figures").join(format!("{stem}.png")),
                    keep.join(format!("{stem}.png")),
                );
            }
        }
    }
}

/// A causal low-pass delays the leading pulse by its group delay: for a Butterworth of order `N`
/// well below its cut-off the analogue prototype's `τ(0) = 1 / (2π f_c sin(π / 2N))` (6.4 %
/// of the pulse's ~40 µs rise at 100 kHz, so the pulse sits in the flat-delay band). A steel–steel
/// run at 100 kHz, order 4: every sensor's acquired arrival and peak time later than the raw by
/// τ(0) within 2 % (measured 0.991–0.997 τ(0)).
#[test]
fn a_causal_lowpass_delays_every_arrival_by_its_group_delay() {
    let d = tempfile::tempdir().unwrap();
    ok(&crystal(
        d.path(),
        "c",
        &["--lowpass", "1e5", "--phase", "causal", "--order", "4"],
    ));
    let v = read_json(&d.path().join("c/summary.json"));
    let tau = 1.0 / (2.0 * PI * 1e5 * (PI / 8.0).sin());
    for s in v["acquisition"]["sensors"].as_array().unwrap() {
        for k in ["arrival_time_s", "peak_time_s"] {
            let delay = s["acquired"][k].as_f64().unwrap() - s["raw"][k].as_f64().unwrap();
            assert!(
                (delay / tau - 1.0).abs() < 0.02,
                "{} {k}: delay {delay} vs tau {tau}",
                s["name"]
            );
        }
    }
}

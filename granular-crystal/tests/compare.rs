//! `compare`: a run against itself, against its own traces written as a measured file (other
//! units, a time shift and a gain planted), through the acquisition chain, and the refusals of
//! bad input (exit 2, one line naming the field, nothing written).
mod common;
use common::{gc, read_json};
use serde_json::Value;
use std::fmt::Write;
use std::path::Path;
use std::sync::OnceLock;

fn ok(o: &std::process::Output) {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// One steel–steel crystal, run once for every test of this file.
fn run_dir() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = tempfile::tempdir().unwrap();
        let o = gc(
            &[
                "crystal",
                "--quiet",
                "--system",
                "steel-steel",
                "--no-figures",
                "--out",
                "run",
            ],
            d.path(),
        );
        ok(&o);
        d
    })
    .path()
}

/// The run's `sensors.csv` as a measured file: times in µs from `shift` s, values × `gain`, the
/// first sensor's a_x in g; `impacts` copies in the long format.
fn as_experiment(shift: f64, gain: f64, impacts: usize) -> String {
    let text = std::fs::read_to_string(run_dir().join("run/sensors.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut s = String::from("# the run's own traces\nimpact,t [us]");
    for (i, h) in head[1..].iter().enumerate() {
        let (name, q) = h.rsplit_once('_').unwrap();
        let unit = if i == 0 { "g" } else { "m/s^2" };
        let _ = write!(s, ",{name} {q} [{unit}]");
    }
    s.push('\n');
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    for k in 0..impacts {
        for r in &rows {
            let _ = write!(s, "{},{:e}", k + 1, (r[0] + shift) * 1e6);
            for (i, v) in r[1..].iter().enumerate() {
                let v = if i == 0 { v * gain / 9.80665 } else { v * gain };
                let _ = write!(s, ",{v:e}");
            }
            s.push('\n');
        }
    }
    s
}

fn compare(args: &[&str]) -> (Value, tempfile::TempDir) {
    let d = tempfile::tempdir().unwrap();
    let run = run_dir().join("run");
    let mut v = vec!["compare", "--quiet", "--out"];
    let out = d.path().join("out");
    v.push(out.to_str().unwrap());
    v.push(run.to_str().unwrap());
    v.extend_from_slice(args);
    let o = gc(&v, d.path());
    ok(&o);
    (read_json(&out.join("compare.json")), d)
}

fn rows(j: &Value) -> Vec<&Value> {
    j["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| &r["comparison"])
        .collect()
}

fn num(c: &Value, k: &str) -> f64 {
    c[k].as_f64().unwrap_or_else(|| panic!("{k}: {c}"))
}

/// Every sensor: ratio `gain` (rel. `tol_r`), Δarrival and Δpeak time `shift` (`tol_t` s),
/// correlation 1 (`tol_c`).
fn check(j: &Value, gain: f64, shift: f64, tol_r: f64, tol_t: f64, tol_c: f64) {
    let rs = rows(j);
    assert!(rs.len() >= 11, "{} rows", rs.len());
    for c in rs {
        let who = c["sensor"].as_str().unwrap();
        assert!(
            (num(c, "peak_ratio") / gain - 1.0).abs() <= tol_r,
            "{who}: {c}"
        );
        assert!((num(c, "d_arrival_s") - shift).abs() <= tol_t, "{who}: {c}");
        assert!(
            (num(c, "d_peak_time_s") - shift).abs() <= tol_t,
            "{who}: {c}"
        );
        assert!((num(c, "xcorr") - 1.0).abs() <= tol_c, "{who}: {c}");
    }
}

#[test]
fn a_run_against_itself_is_ratio_one_no_delay_correlation_one() {
    let run = run_dir().join("run");
    let (j, _d) = compare(&[run.to_str().unwrap()]);
    check(&j, 1.0, 0.0, 0.0, 0.0, 1e-12);
    for c in rows(&j) {
        assert_eq!(num(c, "rms_diff"), 0.0);
        // The parabola through ρ at the best lag and its neighbours: ρ(±1) differ (the window
        // is one-sided), so the lag is a small fraction of a grid step (window / 400) off zero.
        assert!(num(c, "xcorr_lag_s").abs() < 1e-9, "{c}");
    }
}

#[test]
fn a_run_against_its_own_traces_as_a_measured_file() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("lab.csv");
    std::fs::write(&f, as_experiment(0.0, 1.0, 1)).unwrap();
    let (j, _o) = compare(&["--experiment", f.to_str().unwrap()]);
    // The g conversion and the text round trip (%e, 17 digits) cost a few ulps.
    check(&j, 1.0, 0.0, 1e-12, 1e-15, 1e-12);
}

#[test]
fn a_planted_shift_and_gain_are_recovered() {
    let (shift, gain) = (7.3e-6, 0.8);
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("lab.csv");
    std::fs::write(&f, as_experiment(shift, gain, 1)).unwrap();
    let fs = f.to_str().unwrap();
    // The record's own samples: the same samples, shifted, so exact to rounding.
    // The correlation's lag falls between grid points (window / 400): 1e-4 on ρ.
    let (j, _o) = compare(&["--experiment", fs]);
    check(&j, gain, shift, 1e-12, 1e-12, 1e-4);
    for c in rows(&j) {
        assert!((num(c, "xcorr_lag_s") - shift).abs() < 0.02 * shift, "{c}");
    }
    // Aligned at X8Y10's arrival, the common shift is gone.
    let (j, _o) = compare(&["--experiment", fs, "--time-zero", "X8Y10"]);
    check(&j, gain, 0.0, 1e-12, 1e-12, 1e-12);
    // Through a 1 MHz scope and a 100 kHz 4th-order low-pass: the shift is not a whole sample,
    // so peaks and times move by a fraction of one (1 µs): 1 % and 0.2 µs.
    let (j, _o) = compare(&[
        "--experiment",
        fs,
        "--sample-rate",
        "1e6",
        "--lowpass",
        "100e3",
        "--phase",
        "zero-phase",
    ]);
    check(&j, gain, shift, 1e-2, 0.2e-6, 1e-3);
    assert!(
        j["acquisition"]["description"]
            .as_str()
            .unwrap()
            .contains("zero-phase")
    );
}

#[test]
fn several_impacts_in_the_long_format_give_one_row_each() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("lab.csv");
    std::fs::write(&f, as_experiment(0.0, 1.0, 3)).unwrap();
    let (j, _o) = compare(&["--experiment", f.to_str().unwrap(), "--no-figures"]);
    let bs: std::collections::BTreeSet<&str> = j["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["b"].as_str().unwrap())
        .collect();
    assert_eq!(bs.len(), 3, "{bs:?}");
    assert!(bs.contains("lab.csv#2"));
}

/// Bad input: exit 2, one line naming the field, the value and what is allowed; nothing written.
#[test]
fn bad_input_is_refused_and_nothing_is_written() {
    let d = tempfile::tempdir().unwrap();
    let good = "t [us],X8Y10 ax [m/s^2]\n0,0\n1,1\n2,0\n";
    let files = [
        (
            "missing.csv",
            "t [us],X8Y10 ax [m/s^2]\n0,0\n1,1\n2,0\n",
            "--quantity force",
            "X8Y10 force",
        ),
        (
            "nocol.csv",
            "X8Y10 ax [m/s^2]\n0\n1\n2\n",
            "",
            "missing column",
        ),
        (
            "units.csv",
            "t [us],X8Y10 ax [km/h]\n0,0\n1,1\n2,0\n",
            "",
            "km/h",
        ),
        (
            "lengths.csv",
            "t [us],X8Y10 ax [m/s^2]\n0,0\n1\n2,0\n",
            "",
            "unequal lengths",
        ),
        (
            "times.csv",
            "t [us],X8Y10 ax [m/s^2]\n0,0\n2,1\n1,0\n",
            "",
            "strictly increasing",
        ),
        (
            "sensor.csv",
            "t [us],X99Y1 ax [m/s^2]\n0,0\n1,1\n2,0\n",
            "",
            "X99Y1",
        ),
        ("good.csv", good, "--sample-rate 0", "--sample-rate"),
        ("good.csv", good, "--sample-rate -5", "--sample-rate"),
        (
            "good.csv",
            good,
            "--sample-rate 1e6 --lowpass 5e5",
            "Nyquist",
        ),
        (
            "good.csv",
            good,
            "--sample-rate 1e6 --lowpass 6e5",
            "Nyquist",
        ),
    ];
    let run = run_dir().join("run");
    for (name, text, flags, want) in files {
        let f = d.path().join(name);
        std::fs::write(&f, text).unwrap();
        let out = d.path().join(format!("out-{name}"));
        let mut v = vec![
            "compare",
            "--out",
            out.to_str().unwrap(),
            run.to_str().unwrap(),
            "--experiment",
            f.to_str().unwrap(),
        ];
        v.extend(flags.split_whitespace());
        let o = gc(&v, d.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name} {flags}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{name} {flags}: {err}");
        assert!(
            err.contains(want) && err.contains("allowed"),
            "{name} {flags}: {err}"
        );
        assert!(!out.exists(), "{name} {flags}: wrote {}", out.display());
    }
}

/// The members' own `traces_config1.csv` of an MR-SI ensemble as measured impacts (long format,
/// a_x and a_y, so |a| is formed on reading), values × `gain`.
fn members_as_experiment(ens: &Path, count: usize, gain: f64) -> String {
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
            let _ = write!(s, "{k},{:e}", v[0]);
            for x in &v[1..] {
                let _ = write!(s, ",{:e}", x * gain);
            }
            s.push('\n');
        }
    }
    s
}

/// A measured ensemble against a simulated one's ranges: its own members read as measurements
/// fall inside every sensor's [min, max]; the same × 3 fall outside. An ensemble folder takes
/// only |a| (its statistics' quantity).
#[test]
fn a_measured_ensemble_against_the_simulated_ranges() {
    let d = tempfile::tempdir().unwrap();
    let ens = d.path().join("mr");
    ok(&gc(
        &[
            "ensemble",
            "--quiet",
            "--no-figures",
            "--out",
            "mr",
            "--system",
            "steel-steel",
            "--mode",
            "mr-si",
            "--count",
            "3",
            "--seed",
            "7",
        ],
        d.path(),
    ));
    for (gain, inside) in [(1.0, true), (3.0, false)] {
        let f = d.path().join(format!("lab{gain}.csv"));
        std::fs::write(&f, members_as_experiment(&ens, 3, gain)).unwrap();
        let out = d.path().join(format!("out{gain}"));
        let o = gc(
            &[
                "compare",
                "--quiet",
                "--no-figures",
                "--out",
                out.to_str().unwrap(),
                ens.to_str().unwrap(),
                "--experiment",
                f.to_str().unwrap(),
            ],
            d.path(),
        );
        ok(&o);
        let j = read_json(&out.join("compare.json"));
        let iv = j["intervals"].as_array().unwrap();
        assert_eq!(iv.len(), 4, "config 1's four sensors: {iv:?}");
        for i in iv {
            assert_eq!(i["n"], 3, "{i}");
            let a = &i["against"][0];
            assert_eq!(a["mean_inside_range"], inside, "gain {gain}: {i}");
        }
    }
    let f = d.path().join("lab1.csv");
    let o = gc(
        &[
            "compare",
            "--out",
            "x",
            ens.to_str().unwrap(),
            "--experiment",
            f.to_str().unwrap(),
            "--quantity",
            "ax",
        ],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--quantity"));
    assert!(!d.path().join("x").exists());
}

/// `--sensor-force` adds `<name>_force` columns after the unchanged acceleration columns, and
/// `compare --quantity force` reads them: a run with itself, ratio 1.
#[test]
fn the_sensor_force_is_recorded_and_compared() {
    let d = tempfile::tempdir().unwrap();
    ok(&gc(
        &[
            "crystal",
            "--quiet",
            "--system",
            "steel-steel",
            "--no-figures",
            "--sensor-force",
            "--out",
            "f",
        ],
        d.path(),
    ));
    let with = std::fs::read_to_string(d.path().join("f/sensors.csv")).unwrap();
    let without = std::fs::read_to_string(run_dir().join("run/sensors.csv")).unwrap();
    let n = without.lines().next().unwrap().split(',').count();
    for (a, b) in with.lines().zip(without.lines()) {
        let cells: Vec<&str> = a.split(',').collect();
        assert_eq!(cells[..n].join(","), b);
        assert_eq!(cells.len(), n + (n - 1) / 2);
    }
    let s = read_json(&d.path().join("f/summary.json"));
    let sf = &s["sensor_force"]["sensors"][0];
    assert_eq!(sf["name"], "X8Y10");
    assert!(sf["peak_force_n"].as_f64().unwrap() > 0.0);
    let f = d.path().join("f");
    let out = d.path().join("c");
    ok(&gc(
        &[
            "compare",
            "--quiet",
            "--quantity",
            "force",
            "--out",
            out.to_str().unwrap(),
            f.to_str().unwrap(),
            f.to_str().unwrap(),
        ],
        d.path(),
    ));
    let j = read_json(&out.join("compare.json"));
    assert_eq!(j["unit"], "N");
    check(&j, 1.0, 0.0, 0.0, 0.0, 1e-12);
    // The run without forces cannot give them.
    let o = gc(
        &[
            "compare",
            "--quantity",
            "force",
            "--out",
            "x",
            run_dir().join("run").to_str().unwrap(),
            f.to_str().unwrap(),
        ],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("X8Y10 force"));
}

/// The overlay figures read as a journal's figures (`dem_viz::audit`: titles, units, legends
/// over data), one per configuration of Fig. 1, the chain and the time zero in the x label.
#[test]
fn the_overlay_figures_pass_the_audit() {
    use dem_viz::audit::{self, Rules};
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("lab.csv");
    std::fs::write(&f, as_experiment(2e-6, 1.1, 2)).unwrap();
    let out = d.path().join("fig");
    let run = run_dir().join("run");
    let args = [
        "granular-crystal",
        "--quiet",
        "compare",
        "--out",
        out.to_str().unwrap(),
        run.to_str().unwrap(),
        "--experiment",
        f.to_str().unwrap(),
        "--quantity",
        "ax",
        "--sample-rate",
        "2e6",
        "--lowpass",
        "1e5",
        "--time-zero",
        "X8Y10",
    ];
    let (code, drawn) = audit::record(|| granular_crystal::cli::main_with(args));
    assert_eq!(code, 0);
    let ours: Vec<_> = drawn
        .iter()
        .filter(|dr| {
            dr.file
                .file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("overlay_"))
        })
        .collect();
    let names: Vec<String> = ours
        .iter()
        .map(|dr| dr.file.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for want in [
        "overlay_config1_ax.svg",
        "overlay_config2_ax.svg",
        "overlay_config3_ax.svg",
    ] {
        assert!(
            names.iter().any(|n| n == want),
            "{want} not drawn: {names:?}"
        );
        assert!(out.join("figures").join(want).is_file());
    }
    assert!(
        !names.iter().any(|n| n.contains("delrin_steel")),
        "{names:?}"
    );
    for dr in ours {
        let faults = audit::faults(dr, &Rules::default());
        assert!(faults.is_empty(), "{}: {faults:?}", dr.file.display());
        assert!(
            dr.axis_labels
                .iter()
                .any(|l| l.contains("X8Y10's arrival")
                    && l.contains("Butterworth 4 at 100 kHz causal")),
            "{:?}",
            dr.axis_labels
        );
    }
}

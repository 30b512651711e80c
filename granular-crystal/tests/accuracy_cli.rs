//! The accuracy study's contracts, the instability error and the accuracy warning, through the
//! built binary; and the automatic time step against a converged run.
use granular_crystal::analysis::accuracy::{TARGET, compare};
use granular_crystal::model::accuracy_rule::step_ratio;
use granular_crystal::model::scene::IntegratorKind;
use granular_crystal::run::observe::observe;
use granular_crystal::study::accuracy::{REFERENCE_DIVISOR, study_systems};

mod common;
use common::gc;

/// Far past every integrator's stability limit (70 × the automatic step of steel–steel; the
/// study measures the limits at 20–36 ×): the run stops with exit code 1 and one line naming the
/// integrator, the step, the energy growth and a suggested step, and writes nothing.
#[test]
fn unstable_run_stops_with_a_clear_error_for_every_integrator() {
    let tmp = tempfile::tempdir().unwrap();
    for integrator in IntegratorKind::ALL {
        let name = integrator.name();
        let out = tmp.path().join(name);
        let o = gc(
            &[
                "crystal",
                "--system",
                "steel-steel",
                "--integrator",
                name,
                "--dt",
                "3e-5",
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
            tmp.path(),
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        for word in ["unstable", name, "step", "energy changed", "try dt <="] {
            assert!(err.contains(word), "{name}: '{word}' missing in {err}");
        }
        assert!(!out.exists(), "{name}: a failed run left {}", out.display());
    }
}

/// A run that completes with an energy error above the target warns on stderr and says so in
/// summary.json; at the automatic step it does not. The steps are those of the study's
/// stability scan where each method still completes, with an energy error of 1e-3 to 1e-2.
#[test]
fn inaccurate_run_warns_for_every_integrator() {
    let tmp = tempfile::tempdir().unwrap();
    for (integrator, dt) in [("verlet", "6e-6"), ("rk4", "6e-6"), ("yoshida4", "8e-6")] {
        for given in [Some(dt), None] {
            let out = tmp.path().join(format!("{integrator}-{}", given.is_some()));
            let mut args = vec![
                "crystal",
                "--system",
                "steel-steel",
                "--integrator",
                integrator,
                "--no-figures",
                "--quiet",
                "--out",
                out.to_str().unwrap(),
            ];
            if let Some(d) = given {
                args.extend(["--dt", d]);
            }
            let o = gc(&args, tmp.path());
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(0), "{integrator}: {err}");
            let summary: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                    .unwrap();
            let e = summary["energy_error"].as_f64().unwrap();
            let warning = &summary["accuracy_warning"];
            if given.is_some() {
                assert!(e > 1e-3, "{integrator} at {dt}: energy error {e}");
                assert!(
                    err.contains("warning") && err.contains("accuracy target"),
                    "{err}"
                );
                assert!(warning.as_str().unwrap().contains(integrator), "{warning}");
            } else {
                assert!(e < 1e-3, "{integrator} at the automatic step: {e}");
                assert!(err.trim().is_empty(), "{err}");
                assert!(warning.is_null(), "{warning}");
            }
        }
    }
}

/// `accuracy` writes accuracy.csv with the contracted columns first, one row per integrator and
/// step, every number finite; and the stability table, study.json and the charts.
#[test]
fn accuracy_csv_contract() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("acc");
    let o = gc(
        &[
            "accuracy",
            "--system",
            "chain",
            "--sweep",
            "1,2",
            "--no-orders",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = std::fs::read_to_string(out.join("accuracy.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..7],
        [
            "integrator",
            "dt_s",
            "force_evals",
            "wall_time_s",
            "peak_error",
            "arrival_error_s",
            "energy_error"
        ]
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // Three integrators and Verlet with f32 contact forces, at two steps each.
    assert_eq!(rows.len(), 4 * 2);
    for r in &rows {
        assert_eq!(r.len(), header.len());
        assert!(["verlet", "rk4", "yoshida4", "verlet-f32"].contains(&r[0]));
        for v in &r[1..7] {
            let x: f64 = v.parse().unwrap();
            assert!(x.is_finite() && x >= 0.0, "{v} in {r:?}");
        }
        let dt: f64 = r[1].parse().unwrap();
        let evals: f64 = r[2].parse().unwrap();
        assert!(evals > 0.0 && dt > 0.0);
    }
    // More work per step for RK4 (4) than Yoshida4 (3) than Verlet (1), at the same step.
    let evals = |name: &str| -> f64 {
        rows.iter().find(|r| r[0] == name && r[8] == "1").unwrap()[2]
            .parse()
            .unwrap()
    };
    let v = evals("verlet");
    assert!((evals("rk4") / v - 4.0).abs() < 0.01 && (evals("yoshida4") / v - 3.0).abs() < 0.01);
    let stability = std::fs::read_to_string(out.join("stability.csv")).unwrap();
    assert!(stability.starts_with("system,integrator,dt_over_auto,dt_s,energy_error,status\n"));
    assert!(!csv.contains("NaN") && !csv.contains("inf") && !stability.contains("NaN"));
    for integrator in ["verlet", "rk4", "yoshida4"] {
        assert!(
            stability.contains(&format!("chain,{integrator},")),
            "{stability}"
        );
    }
    for f in ["chain_work_precision_peaks.png", "chain_stability.svg"] {
        assert!(out.join("figures").join(f).is_file(), "{f}");
    }
    let study: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    assert_eq!(study["studies"][0]["critical"].as_array().unwrap().len(), 3);
    // verlet-f32 against verlet at both steps; the dt-halving check per integrator, also as CSV.
    assert_eq!(
        study["studies"][0]["f32_vs_f64"].as_array().unwrap().len(),
        2
    );
    let checks = study["studies"][0]["dt_check"].as_array().unwrap();
    assert_eq!(checks.len(), 3);
    for c in checks {
        let change = c["max_peak_change"].as_f64().unwrap();
        assert!(change > 0.0 && change < TARGET, "{c}");
    }
    let dt_csv = std::fs::read_to_string(out.join("dt_check.csv")).unwrap();
    assert!(dt_csv.starts_with("system,integrator,dt_s,omega_dt,max_peak_change,"));
    assert_eq!(dt_csv.lines().count(), 1 + 3);
}

/// The automatic step meets the target (1e-3 relative on every sensor's peak and arrival time) on
/// every scene of the study, with Verlet and RK4 (and Yoshida4), against RK4 at the automatic
/// step / 4 (whose own error the study measures at < 2e-6; see `granular-crystal accuracy`);
/// and the step `--accuracy 1e-3` gives meets 1e-3 with at most half the evaluations.
#[test]
fn automatic_step_meets_the_target_against_a_converged_run() {
    const { assert!(REFERENCE_DIVISOR >= 4.0) };
    for system in study_systems() {
        let probe = observe(system, IntegratorKind::Verlet, None, None).unwrap();
        let t_end = (system != "chain").then_some(probe.t_end);
        let reference = observe(
            system,
            IntegratorKind::Rk4,
            Some(probe.auto_dt / 4.0),
            t_end,
        )
        .unwrap();
        for integrator in IntegratorKind::ALL {
            let run = observe(system, integrator, None, t_end).unwrap();
            let e = compare(&run, &reference);
            println!(
                "{system} {}: peak {:.2e}, arrival {:.2e} (relative)",
                integrator.name(),
                e.peak_error,
                e.arrival_error_rel
            );
            assert!(
                e.peak_error < TARGET,
                "{system} {}: {e:?}",
                integrator.name()
            );
            assert!(
                e.arrival_error_rel < TARGET,
                "{system} {}: {e:?}",
                integrator.name()
            );
            // `--accuracy 1e-3`: the rule's step meets 1e-3 against the same converged run,
            // with at most half the automatic step's force evaluations.
            let r = step_ratio(integrator.name(), 1e-3);
            let fast = observe(system, integrator, Some(probe.auto_dt * r), t_end).unwrap();
            let f = compare(&fast, &reference);
            println!(
                "{system} {} --accuracy 1e-3 (dt = {r:.2} x auto): peak {:.2e}, arrival {:.2e}, \
                 evaluations {} against {}",
                integrator.name(),
                f.peak_error,
                f.arrival_error_rel,
                fast.force_evals,
                run.force_evals
            );
            assert!(f.peak_error < 1e-3, "{system} {}: {f:?}", integrator.name());
            assert!(
                f.arrival_error_rel < 1e-3,
                "{system} {}: {f:?}",
                integrator.name()
            );
            assert!(
                2 * fast.force_evals <= run.force_evals + 2 * 3,
                "{system} {}: {} evaluations against {}",
                integrator.name(),
                fast.force_evals,
                run.force_evals
            );
        }
    }
}

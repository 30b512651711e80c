//! The accuracy rule's margin (issue 30, item 6): the step `--accuracy TOL` picks meets the
//! tolerance *with the stated margin*, measured error ≤ 0.95 · TOL, on the scenes its constants
//! were fitted on, at the tolerances where the fit is exact. There the rule's step is a measured
//! point of the study (`docs/accuracy.md`): Verlet's peaks 9.0e-4 at r = 2 on steel–PTFE, the
//! arrival times 5.1e-5 at r = 1 and 2.0e-4 at r = 2 (Yoshida4, whose step the arrivals bind).
//! At Verlet's point the margin is all that keeps the error below 0.95 · TOL, and dropping it
//! (r × 1/√0.95, error × 1/0.95 = +5.3 %) fails the peaks' test. The slack, 2 %, is the fit's rounding (two digits) and the reference's own
//! error (RK4 at the automatic step / 4: < 2e-6).
use granular_crystal::analysis::accuracy::compare;
use granular_crystal::model::accuracy_rule::step_ratio;
use granular_crystal::model::scene::IntegratorKind;
use granular_crystal::run::observe::observe;
use granular_crystal::study::accuracy::study_systems;

/// The documented margin: the rule aims at 0.95 of the accuracy asked for (written here, not
/// read from the code, so that a change of the code's margin fails).
const MARGIN: f64 = 0.95;
const SLACK: f64 = 1.02;

/// The error of `integrator` at step ratios `rs` on `system`: (peak, arrival) relative, each
/// against RK4 at the automatic step / 4.
fn errors_at(system: &str, integrator: IntegratorKind, rs: &[f64]) -> Vec<(f64, f64)> {
    let probe = observe(system, IntegratorKind::Verlet, None, None).unwrap();
    let t_end = (system != "chain").then_some(probe.t_end);
    let reference = observe(
        system,
        IntegratorKind::Rk4,
        Some(probe.auto_dt / 4.0),
        t_end,
    )
    .unwrap();
    rs.iter()
        .map(|r| {
            let run = observe(system, integrator, Some(probe.auto_dt * r), t_end).unwrap();
            let e = compare(&run, &reference);
            println!(
                "{system} {} at r = {r:.4}: peak {:.4e}, arrival {:.4e}",
                integrator.name(),
                e.peak_error,
                e.arrival_error_rel
            );
            (e.peak_error, e.arrival_error_rel)
        })
        .collect()
}

/// Verlet's peaks, on the scene and at the step its constant `c` was read from: `TOL` = 9.0e-4 /
/// 0.95 asks for r = 2 exactly. The same run at the step without the margin (r / √0.95) is
/// over the bound: the test can tell. The other scenes of the study meet the bound too.
#[test]
fn verlet_peaks_meet_the_tolerance_with_the_margin() {
    let tol = 9.0e-4 / 0.95;
    let r = step_ratio("verlet", tol);
    assert!(r > 1.9 && r < 2.2, "r = {r}");
    let bound = MARGIN * tol * SLACK;
    for system in study_systems() {
        let rs: &[f64] = if system == "steel-ptfe" {
            &[r, r / MARGIN.sqrt()]
        } else {
            &[r]
        };
        let e = errors_at(system, IntegratorKind::Verlet, rs);
        assert!(
            e[0].0 <= bound,
            "{system}: peak error {:.4e} above {MARGIN} x {tol:.4e}",
            e[0].0
        );
        assert!(
            e[0].1 <= bound,
            "{system}: arrival error {:.4e} above {MARGIN} x {tol:.4e}",
            e[0].1
        );
        if system == "steel-ptfe" {
            assert!(
                e[1].0 > bound,
                "without the margin: {:.4e}, not above {bound:.4e}",
                e[1].0
            );
        }
    }
}

/// The arrival times, where they bind (Yoshida4), on the scenes and at the steps their constant
/// `a` = 5.1e-5 was read from (delrin–PTFE at r = 1; the worst at r = 2, 2.0e-4): `TOL` = a r² /
/// 0.95 asks for r. The arrival error is the sampled trace's interpolated crossing and is not
/// monotonic in the step (delrin–PTFE: 5.05e-5 at r = 1, 2.76e-5 at r = 1.026), so these meet
/// the bound but cannot tell the margin's removal; the peaks above do.
#[test]
fn arrival_times_meet_the_tolerance_with_the_margin() {
    for (system, r_aim) in [
        ("delrin-ptfe", 1.0),
        ("steel-ptfe", 2.0),
        ("delrin-ptfe", 2.0),
    ] {
        let tol = 5.1e-5 * r_aim * r_aim / 0.95;
        let r = step_ratio("yoshida4", tol);
        assert!((r / r_aim - 1.0).abs() < 1e-9, "r = {r}");
        let e = errors_at(system, IntegratorKind::Yoshida4, &[r]);
        let bound = MARGIN * tol * SLACK;
        assert!(
            e[0].0 <= bound,
            "{system}: peak error {:.4e} above {MARGIN} x {tol:.4e}",
            e[0].0
        );
        assert!(
            e[0].1 <= bound,
            "{system}: arrival error {:.4e} above {MARGIN} x {tol:.4e}",
            e[0].1
        );
    }
}

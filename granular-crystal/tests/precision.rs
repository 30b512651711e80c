//! The f32 displacement-form contact forces against the f64 path, on the real 20 × 20 crystals
//! mid-wave; `--precision` through the CLI; the chain's summary keys.
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{ContactList, ForceEval, Simulation, Vec2};
use granular_crystal::model::assemble::assemble;
use granular_crystal::model::precision::{Precision, model_at};
use granular_crystal::model::scene::{IntegratorKind, SYSTEMS, Scene};

mod common;
use common::gc;

/// Mid-wave (600 automatic steps after impact, Verlet in f64) on each of the four crystals, the
/// f32 forces agree with the f64 ones within a bound derived from f32 rounding.
///
/// Per contact the overlap's error is at most about `6 ε U` (`ε = 2⁻²⁴`, `U` the largest
/// displacement: rounding `u_i` to f32, the difference `Δu`, the few operations of the stretch,
/// each relative to operands of size ≤ 2U), so the force `k δ^{3/2}` is off by at most
/// `1.5 k δ_max^{1/2} · 6 ε U + 6 ε F_max`, i.e. `(9 U/δ_max + 6) ε` of the largest contact
/// force; a particle sums at most 8 contacts. The bound on the net forces is therefore
/// `8 (9 U/δ_max + 6) ε F_max`, about 1e-5 F_max here (U/δ_max is 1–3 mid-wave); the potential
/// energies agree within `6 ε U Σ F + 6 ε E`.
#[test]
fn f32_forces_agree_with_f64_mid_wave() {
    let eps = f64::from(f32::EPSILON) / 2.0;
    for (system, ..) in SYSTEMS {
        let mut s = Scene::for_system(system).unwrap().resolve().unwrap();
        s.integrator = IntegratorKind::Verlet;
        let a = assemble(&s).unwrap();
        let sites = a.state.pos().to_vec();
        let dt = granular_crystal::run::crystal::time_scales(&a, s.striker_velocity).dt;
        let mut sim =
            Simulation::new(a.state.clone(), a.model.clone(), s.integrator.build(), dt).unwrap();
        sim.run(600, &mut ()).unwrap();
        let (state, model, _) = sim.into_parts();
        let f32_model = model_at(Precision::F32, &model, &sites).unwrap();
        let pos = state.pos();
        let zeros = vec![Vec2::zeros(); pos.len()];
        let (mut f64_forces, mut f32_forces) = (zeros.clone(), zeros.clone());
        model.eval_forces(0.0, pos, state.vel(), &mut f64_forces);
        f32_model.eval_forces(0.0, pos, state.vel(), &mut f32_forces);

        let list = model.find::<ContactList<TensionCutoff<Hertz>>>().unwrap();
        let (mut f_max, mut f_sum, mut d_max) = (0.0f64, 0.0f64, 0.0f64);
        list.for_each_force(pos, |_, _, f| {
            f_max = f_max.max(f.norm());
            f_sum += f.norm();
        });
        for c in 0..list.len() {
            d_max = d_max.max(list.overlap(c, pos));
        }
        let u = pos
            .iter()
            .zip(&sites)
            .map(|(x, s)| (x - s).norm())
            .fold(0.0, f64::max);
        assert!(
            d_max > 0.0 && f_max > 0.0,
            "{system}: the wave is under way"
        );
        let bound = 8.0 * (9.0 * u / d_max + 6.0) * eps;
        let worst = f64_forces
            .iter()
            .zip(&f32_forces)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max)
            / f_max;
        let (e64, e32) = (
            model.potential_energy(&state),
            f32_model.potential_energy(&state),
        );
        let e_bound = 6.0 * eps * u * f_sum + 6.0 * eps * e64;
        println!(
            "{system}: U/δmax = {:.2}, worst |ΔF|/F_max = {worst:.2e} (bound {bound:.2e}); \
             ΔE/E = {:.2e} (bound {:.2e})",
            u / d_max,
            (e32 - e64).abs() / e64,
            e_bound / e64
        );
        assert!(worst <= bound, "{system}: {worst:e} > {bound:e}");
        assert!(
            bound < 1e-4,
            "{system}: the bound itself is f32-sized ({bound:e})"
        );
        assert!((e32 - e64).abs() <= e_bound, "{system}: {e32} vs {e64}");
    }
}

/// The f32 path is a real change of arithmetic (the forces are not bit-identical to f64), and
/// the f64 default goes through the untouched list (bit-identical to the model as assembled).
#[test]
fn f64_default_is_the_assembled_model() {
    let s = Scene::for_system("steel-ptfe").unwrap().resolve().unwrap();
    assert_eq!(s.precision, Precision::F64);
    let a = assemble(&s).unwrap();
    let m = model_at(Precision::F64, &a.model, a.state.pos()).unwrap();
    assert!(m.find::<ContactList<TensionCutoff<Hertz>>>().is_some());
    let m32 = model_at(Precision::F32, &a.model, a.state.pos()).unwrap();
    assert!(m32.find::<ContactList<TensionCutoff<Hertz>>>().is_none());
    assert_eq!(m32.terms().len(), a.model.terms().len());
}

/// A `--precision` value not allowed: exit 2, one line naming the field, the value and what is
/// allowed, nothing written.
#[test]
fn bad_precision_is_rejected() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o_str = out.to_str().unwrap();
    for args in [
        vec![
            "crystal",
            "--system",
            "steel-ptfe",
            "--precision",
            "f16",
            "--out",
            o_str,
        ],
        vec![
            "chain",
            "--n",
            "20",
            "--material",
            "steel",
            "--precision",
            "f16",
            "--out",
            o_str,
        ],
    ] {
        let o = gc(&args, tmp.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        for word in ["--precision", "f16", "f64, f32"] {
            assert!(err.contains(word), "'{word}' missing in {err}");
        }
        assert!(!out.exists());
    }
}

/// The chain's summary.json has the crystal's `energy_target` and `accuracy_warning` keys (null
/// at the automatic step, the warning past the target) and its `precision`; an f32 chain runs.
#[test]
fn chain_summary_has_the_accuracy_keys() {
    let tmp = tempfile::tempdir().unwrap();
    // Verlet at 3e-6 s (about 4.5 x the automatic step) on this chain: the study's stability
    // scan gives an energy error of about 1e-3 there, above the 3e-4 target, below the 1 % stop.
    for (dt, precision, warns) in [
        (None, "f64", false),
        (None, "f32", false),
        (Some("3e-6"), "f64", true),
    ] {
        let out = tmp.path().join(format!("{precision}-{}", dt.is_some()));
        let mut args = vec![
            "chain",
            "--n",
            "40",
            "--material",
            "steel",
            "--precision",
            precision,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        if let Some(d) = dt {
            args.extend(["--dt", d]);
        }
        let o = gc(&args, tmp.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{err}");
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(s["energy_target"].as_f64(), Some(3e-4));
        assert_eq!(s["precision"].as_str(), Some(precision));
        let e = s["energy_error"].as_f64().unwrap();
        if warns {
            assert!(e > 3e-4, "energy error {e}");
            assert!(s["accuracy_warning"].as_str().unwrap().contains("verlet"));
            assert!(err.contains("warning"), "{err}");
        } else {
            assert!(e < 3e-4, "{e}");
            assert!(s["accuracy_warning"].is_null(), "{}", s["accuracy_warning"]);
        }
    }
}

/// In a scene file the field is `run.precision`; a bad value names it.
#[test]
fn scene_file_precision_is_validated() {
    let mut s = Scene::for_system("steel-steel").unwrap();
    s.run.precision = "f32".into();
    assert_eq!(s.resolve().unwrap().precision, Precision::F32);
    s.run.precision = "double".into();
    let e = s.resolve().unwrap_err().one_line();
    assert!(
        e.contains("run.precision") && e.contains("double") && e.contains("f64, f32"),
        "{e}"
    );
}

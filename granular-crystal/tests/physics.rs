//! Physics of the ideal crystal and of the chain, through the library.
use granular_crystal::model::scene::{IntegratorKind, PAPER_SENSORS, SYSTEMS, Scene};
use granular_crystal::model::timestep::peak_overlap;
use granular_crystal::run::chain::{ChainSpec, nesterov_speed, run_chain};
use granular_crystal::run::crystal::{CrystalRun, run_crystal};

fn run(system: &str, integrator: IntegratorKind, dt_scale: Option<(f64, f64)>) -> CrystalRun {
    let mut s = Scene::for_system(system).unwrap().resolve().unwrap();
    s.integrator = integrator;
    s.figures = false;
    if let Some((dt, t_end)) = dt_scale {
        s.dt = Some(dt);
        s.t_end = Some(t_end);
    }
    run_crystal(&s, None, None).unwrap()
}

/// The ideal crystal is mirror-symmetric about the impact line: a_x is even and a_y odd under
/// Y ↔ 21 − Y, sample by sample, to 1e-9 of the trace's largest |a|.
#[test]
fn mirror_symmetry() {
    for (system, _, _) in SYSTEMS {
        let r = run(system, IntegratorKind::Verlet, None);
        for (a, b) in [("X8Y10", "X8Y11"), ("X8Y7", "X8Y14"), ("X4Y10", "X4Y11")] {
            let (ka, kb) = (r.sensor(a).unwrap(), r.sensor(b).unwrap());
            let (ax, ay) = &r.traces[ka];
            let (bx, by) = &r.traces[kb];
            let scale = ax.iter().chain(ay).fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(scale > 0.0, "{system} {a}: silent sensor");
            for i in 0..ax.len() {
                assert!(
                    (ax[i] - bx[i]).abs() <= 1e-9 * scale,
                    "{system} {a}/{b} ax at {i}"
                );
                assert!(
                    (ay[i] + by[i]).abs() <= 1e-9 * scale,
                    "{system} {a}/{b} ay at {i}"
                );
            }
            let (pa, pb) = (r.pulses[ka].unwrap(), r.pulses[kb].unwrap());
            assert!(
                ((pa.peak - pb.peak) / pa.peak).abs() < 1e-9,
                "{system} {a}/{b} peaks"
            );
        }
    }
}

/// The default runs conserve energy to better than 1e-3 (relative), and stop by the stopping rule.
#[test]
fn default_runs_conserve_energy_and_stop_after_the_pulse() {
    for (system, _, _) in SYSTEMS {
        let r = run(system, IntegratorKind::Verlet, None);
        assert!(
            r.energy_error < 1e-3,
            "{system}: energy error {}",
            r.energy_error
        );
        assert_eq!(r.stop_reason, "pulse passed", "{system}");
        // Every sensor saw its leading pulse before the end.
        for (s, p) in r.scene.sensors.iter().zip(&r.pulses) {
            let p = p.unwrap_or_else(|| panic!("{system} {}: no pulse", s.name));
            assert!(p.arrival_time < p.peak_time && p.peak_time < r.t_end);
        }
    }
}

/// Halving the automatic step changes every sensor's leading-pulse peak by < 1e-3 (relative),
/// for all four systems and both integrators.
#[test]
fn dt_convergence() {
    for integrator in [IntegratorKind::Verlet, IntegratorKind::Rk4] {
        for (system, _, _) in SYSTEMS {
            let coarse = run(system, integrator, None);
            let fine = run(system, integrator, Some((0.5 * coarse.dt, coarse.t_end)));
            for (k, name) in PAPER_SENSORS.iter().enumerate() {
                let (a, b) = (coarse.pulses[k].unwrap(), fine.pulses[k].unwrap());
                let rel = ((a.peak - b.peak) / b.peak).abs();
                assert!(
                    rel < 1e-3,
                    "{system} {integrator:?} {name}: peak changed by {rel:e}"
                );
            }
        }
    }
}

/// The four systems' wave fronts fall in the paper's classes (Fig. 4): steel–PTFE directional,
/// delrin–PTFE triangular, steel–steel circular, delrin–steel squared.
#[test]
fn front_shapes_match_the_paper() {
    let expected = ["directional", "triangular", "circular", "squared"];
    for ((system, _, _), want) in SYSTEMS.iter().zip(expected) {
        let r = run(system, IntegratorKind::Verlet, None);
        assert_eq!(r.front.shape.name(), want, "{system}: {:?}", r.front);
    }
}

/// The time scales of physics.md: steel at 0.73 m/s, δ_max ≈ 15.8 µm, t_c ≈ 63.6 µs; delrin at
/// 0.92 m/s, δ_max ≈ 48.6 µm, t_c ≈ 156 µs.
#[test]
fn binary_collision_time_scales() {
    let m = |rho: f64| rho * 4.0 / 3.0 * std::f64::consts::PI * 9.525e-3f64.powi(3);
    let d = peak_overlap(9.757581e9, 0.5 * m(8000.0), 0.73);
    assert!((d - 15.8e-6).abs() < 0.05e-6, "{d}");
    assert!((2.9433 * d / 0.73 - 63.6e-6).abs() < 0.2e-6);
    let d = peak_overlap(1.625327e8, 0.5 * m(1400.0), 0.92);
    assert!((d - 48.6e-6).abs() < 0.1e-6, "{d}");
    assert!((2.9433 * d / 0.92 - 156e-6).abs() < 1e-6);
}

fn steel_chain(n: usize, v: f64) -> granular_crystal::run::chain::ChainRun {
    let spec = ChainSpec {
        n,
        material_name: "steel".into(),
        material: dem_core::Material::new(8000.0, 193e9, 0.30).unwrap(),
        radius: 9.525e-3,
        velocity: v,
        integrator: IntegratorKind::Verlet,
        dt: None,
        accuracy: None,
        precision: Default::default(),
        damping: None,
        lead: Default::default(),
    };
    run_chain(&spec, None).unwrap()
}

/// The solitary wave in a steel chain against Nesterov's long-wave relation
/// V_s = (2/√5) c ξ_m^{1/4} (≡ 0.6802 (2E/(a(1−ν²)))^{1/3} F_m^{1/6} ρ^{−1/2}): within 2 %
/// (the long-wave theory is an approximation of the discrete chain; we measure +1.2 %).
#[test]
fn chain_wave_speed_against_nesterov() {
    let r = steel_chain(45, 0.73);
    assert!(r.energy_error < 1e-3);
    assert!(
        r.peak_force_spread < 1e-3,
        "the wave is not steady: {}",
        r.peak_force_spread
    );
    let m = dem_core::Material::new(8000.0, 193e9, 0.30).unwrap();
    let v = nesterov_speed(&m, 2.0 * 9.525e-3, r.peak_force);
    // An independent evaluation of the closed form.
    let closed = 0.6802
        * (2.0 * 193e9_f64 / (2.0 * 9.525e-3 * (1.0 - 0.09))).powf(1.0 / 3.0)
        * r.peak_force.powf(1.0 / 6.0)
        / 8000f64.sqrt();
    assert!((v - closed).abs() / closed < 2e-4, "{v} vs {closed}");
    let rel = (r.wave_speed - v) / v;
    assert!(
        rel.abs() < 0.02,
        "measured {} m/s, Nesterov {v} m/s ({rel:+e})",
        r.wave_speed
    );
}

/// Hertz chains have an exact scaling symmetry: solitary waves of different amplitude are
/// rescaled copies, V_s ∝ F_m^{1/6}. Two striker speeds must obey it to 1e-3.
#[test]
fn chain_speed_scales_as_force_to_the_one_sixth() {
    let (a, b) = (steel_chain(36, 0.73), steel_chain(36, 0.2));
    let predicted = (a.peak_force / b.peak_force).powf(1.0 / 6.0);
    let measured = a.wave_speed / b.wave_speed;
    assert!(
        ((measured - predicted) / predicted).abs() < 1e-3,
        "{measured} vs {predicted}"
    );
}

/// A confining box changes nothing until the pulse reaches the walls (zero initial overlap), and
/// then the far wall pushes back on the last column: X20Y10's acceleration differs from the free
/// crystal's only after the pulse has arrived there. Energy stays conserved (fixed walls do no work).
#[test]
fn confining_box_acts_only_when_the_pulse_arrives() {
    let mut scene = Scene::for_system("steel-steel").unwrap();
    scene.sensors.extra = vec!["X20Y10".into()];
    scene.run.t_end = Some(1.5e-3);
    scene.output.figures = false;
    let free = run_crystal(&scene.resolve().unwrap(), None, None).unwrap();
    scene.boundaries.kind = "box".into();
    let boxed = run_crystal(&scene.resolve().unwrap(), None, None).unwrap();
    assert!(boxed.energy_error < 1e-3, "{}", boxed.energy_error);
    let k = free.sensor("X20Y10").unwrap();
    let arrival = free.pulses[k].unwrap().arrival_time;
    let (fa, ba) = (&free.traces[k].0, &boxed.traces[k].0);
    let scale = fa.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut differs_after = false;
    for (i, t) in free.times.iter().enumerate() {
        if *t < 0.5 * arrival {
            assert_eq!(
                fa[i], ba[i],
                "box changed the run before the pulse arrived (t = {t})"
            );
        } else if (fa[i] - ba[i]).abs() > 0.1 * scale {
            differs_after = true;
        }
    }
    assert!(differs_after, "the far wall had no effect");
}

/// Fig. 6 of the paper: in the delrin–PTFE crystal the arrival times along X1 grow linearly with
/// the distance from the centre (a triangular front): the delay of X8Y4 behind X8Y10 is twice that
/// of X8Y7 (3 and 6 rows out), within 5 %.
#[test]
fn delrin_ptfe_arrival_times_grow_linearly_along_x1() {
    let r = run("delrin-ptfe", IntegratorKind::Verlet, None);
    let t = |n: &str| r.pulses[r.sensor(n).unwrap()].unwrap().arrival_time;
    let (d7, d4) = (t("X8Y7") - t("X8Y10"), t("X8Y4") - t("X8Y10"));
    assert!(
        d7 > 0.0 && ((d4 / d7) - 2.0).abs() < 0.1,
        "delays {d7:e} s, {d4:e} s"
    );
}

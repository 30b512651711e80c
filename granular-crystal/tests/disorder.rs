//! Weak disorder: realizations (distribution, golden stream, masses, per-contact k), settling in
//! the box, the ideal reference under the same conditions.
use granular_crystal::model::disorder::{DisorderSpec, Distribution};
use granular_crystal::model::realization::realize;
use granular_crystal::model::scene::{Resolved, Scene};
use granular_crystal::run::crystal::run_crystal;
use granular_crystal::run::settle::{
    Member, contact_params, ideal_member, impact, resettle, settle_member,
};

fn scene(system: &str, disorder: Option<DisorderSpec>) -> Resolved {
    let mut s = Scene::for_system(system).unwrap();
    s.output.figures = false;
    s.disorder = disorder;
    s.resolve().unwrap()
}

fn normal(seed: u64) -> Option<DisorderSpec> {
    Some(DisorderSpec {
        seed,
        ..Default::default()
    })
}

/// Sample mean and standard deviation.
fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, var.sqrt())
}

#[test]
fn realization_radii_follow_the_tolerances() {
    // 400 spheres: the sample standard deviation of the radius is σ_R = tol/6 within ~4 standard
    // errors of a normal sample's std (σ/√(2n) each): 20 %.
    for (system, tol) in [("steel-steel", 0.0127e-3), ("delrin-ptfe", 0.0254e-3)] {
        let s = scene(system, normal(7));
        let r = realize(&s, 3).unwrap();
        let dev: Vec<f64> = r.sphere_radii.iter().map(|x| x - s.radius).collect();
        let (m, sd) = mean_std(&dev);
        let sigma = tol / 6.0;
        assert!(
            (sd / sigma - 1.0).abs() < 0.2,
            "{system}: std {sd} vs {sigma}"
        );
        assert!(m.abs() < 4.0 * sigma / 20.0, "{system}: mean {m}");
        let cyl: Vec<f64> = r
            .cylinder_radii
            .iter()
            .map(|x| x - (2f64.sqrt() - 1.0) * s.radius)
            .collect();
        let (_, sdc) = mean_std(&cyl);
        assert!(
            (sdc / (0.0127e-3 / 6.0) - 1.0).abs() < 0.2,
            "cylinders: {sdc}"
        );
    }
}

#[test]
fn uniform_stays_within_the_band_and_fills_it() {
    let s = scene(
        "steel-steel",
        Some(DisorderSpec {
            distribution: Distribution::Uniform,
            ..Default::default()
        }),
    );
    let r = realize(&s, 0).unwrap();
    let half = 0.5 * 0.0127e-3;
    let dev: Vec<f64> = r.sphere_radii.iter().map(|x| x - s.radius).collect();
    assert!(dev.iter().all(|d| d.abs() <= half * (1.0 + 1e-12)));
    // Uniform over ±h: std h/√3 (20 % as above); extremes within 2 % of the band's ends.
    let (_, sd) = mean_std(&dev);
    assert!((sd / (half / 3f64.sqrt()) - 1.0).abs() < 0.2, "{sd}");
    let max = dev.iter().cloned().fold(f64::MIN, f64::max);
    assert!(max > 0.98 * half, "{max}");
}

#[test]
fn realization_k_is_rebuilt_alone_and_differs_from_its_neighbours() {
    let s = scene("steel-ptfe", normal(11));
    let a = realize(&s, 5).unwrap();
    let b = realize(&s, 5).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.sphere_radii, realize(&s, 4).unwrap().sphere_radii);
    // Another seed, another set.
    let t = scene("steel-ptfe", normal(12));
    assert_ne!(a.sphere_radii, realize(&t, 5).unwrap().sphere_radii);
}

#[test]
fn golden_values_pin_the_stream() {
    // ChaCha8, seed 2012, stream 1, normal σ_d = tol/3: the first three sphere radii and the
    // first cylinder radius. A change here changes every published ensemble: it must be deliberate.
    let s = scene("steel-steel", normal(2012));
    let r = realize(&s, 1).unwrap();
    let got = [
        r.sphere_radii[0],
        r.sphere_radii[1],
        r.sphere_radii[2],
        r.cylinder_radii[0],
    ];
    let golden = [
        0.009529954226056157,
        0.009522064297683206,
        0.009525332790070826,
        0.0039486039096271255,
    ];
    for (g, w) in got.iter().zip(golden) {
        assert_eq!(*g, w, "got {got:?}");
    }
}

#[test]
fn zero_tolerance_is_the_ideal_crystal() {
    let s = scene(
        "delrin-steel",
        Some(DisorderSpec {
            tolerance_scale: 0.0,
            ..Default::default()
        }),
    );
    let r = realize(&s, 9).unwrap();
    assert!(r.is_nominal(&s));
}

#[test]
fn each_contact_carries_its_own_stiffness() {
    // k of a sphere–sphere pair ∝ √(R₁R₂/(R₁+R₂)); recompute it independently from the radii.
    let s = scene("steel-steel", normal(3));
    let m = settle_member(&s, 0).unwrap();
    let a = &m.assembled;
    let e = s.sphere.effective_modulus(&s.sphere);
    let mut checked = 0;
    for ([i, j], p) in contact_params(a) {
        let (bi, bj) = (&a.bodies[i as usize], &a.bodies[j as usize]);
        if matches!(bi.shape, dem_core::Shape::Sphere)
            && matches!(bj.shape, dem_core::Shape::Sphere)
        {
            let reff = bi.radius * bj.radius / (bi.radius + bj.radius);
            let k = 4.0 / 3.0 * e * reff.sqrt();
            assert!((p.k / k - 1.0).abs() < 1e-12, "{} vs {k}", p.k);
            checked += 1;
        }
    }
    assert!(checked > 700);
    // Masses follow the radii: sphere ∝ R³.
    let i = a.sphere(3, 4);
    let b = &a.bodies[i];
    let m3 = s.sphere.density * 4.0 / 3.0 * std::f64::consts::PI * b.radius.powi(3);
    assert!((b.mass / m3 - 1.0).abs() < 1e-14);
}

#[test]
fn ideal_reference_settles_without_gaps_or_load() {
    let s = scene("steel-steel", normal(0));
    let m = ideal_member(&s).unwrap();
    let r = &m.report;
    println!("{r:?}");
    assert_eq!(r.open_contacts, 0);
    // Overlaps left at rest below 1 % of the striker's peak overlap (15.8 µm).
    assert!(
        r.largest_overlap_m < 0.01 * 15.8e-6,
        "{}",
        r.largest_overlap_m
    );
}

/// The striker's overlaps with the two struck edge spheres, m.
fn striker_overlaps(s: &Resolved, m: &Member) -> [f64; 2] {
    let a = &m.assembled;
    let p = a.state.pos();
    let st = a.striker.expect("a striker");
    [s.ny / 2, s.ny / 2 + 1].map(|y| {
        let i = a.sphere(1, y);
        a.bodies[st].radius + a.bodies[i].radius - (p[st] - p[i]).norm()
    })
}

#[test]
fn striker_touches_the_settled_edge_spheres() {
    let s = scene("delrin-ptfe", normal(5));
    let m = settle_member(&s, 2).unwrap();
    // Touching with zero overlap (to rounding, 1e-12 m against micrometre displacements) and
    // moving at the striker speed along +x; everything else at rest.
    for d in striker_overlaps(&s, &m) {
        assert!(d.abs() < 1e-12, "{d}");
    }
    let v = m.assembled.state.vel();
    assert_eq!(
        v[m.assembled.striker.expect("a striker")].x,
        s.striker_velocity
    );
    assert!(
        v.iter()
            .enumerate()
            .all(|(i, v)| i == m.assembled.striker.expect("a striker") || v.norm() == 0.0)
    );
    assert_eq!(m.assembled.state.time(), 0.0);
}

/// The criterion, for all four systems: at X8Y10 and X8Y11 (where the walls are not
/// reached first) the settled ideal crystal in its box and the free ideal crystal agree within
/// 1 %; a larger difference means the settling left it loaded or gapped (delrin–steel, whose
/// X8Y10 signal is ~1 % of the striker's, was 1.15 % off with the rest check's earlier
/// kinetic-energy tolerance 1e-6).
#[test]
fn ideal_reference_in_the_box_matches_the_free_crystal_where_walls_come_late() {
    for system in ["steel-ptfe", "delrin-ptfe", "steel-steel", "delrin-steel"] {
        let s = scene(system, normal(0));
        let free = run_crystal(&s, None, None).unwrap();
        let m = ideal_member(&s).unwrap();
        let (boxed, _) = impact(&s, &m, None).unwrap();
        for name in ["X8Y10", "X8Y11"] {
            let a = free.pulses[free.sensor(name).unwrap()].unwrap().peak;
            let b = boxed.pulses[boxed.sensor(name).unwrap()].unwrap().peak;
            println!(
                "{system} {name}: box/free - 1 = {:+.3} %",
                100.0 * (b / a - 1.0)
            );
            assert!(
                (b / a - 1.0).abs() < 0.01,
                "{system} {name}: box {b} free {a}"
            );
        }
    }
}

/// `[settling] method = "fire"`: for every system the ideal reference settled by FIRE still
/// matches the free ideal crystal within 1 % at X8Y10 and X8Y11, and member 0 comes to rest in
/// less than half the damped settling's steps with the same pre-compressed contacts (within 1 %)
/// as the damped settling found independently.
#[test]
fn fire_settles_in_fewer_steps_to_the_same_packing() {
    use granular_crystal::model::fire::SettlingMethod;
    use granular_crystal::model::settling::SettlingSpec;
    for system in ["steel-ptfe", "delrin-ptfe", "steel-steel", "delrin-steel"] {
        let damped = scene(system, normal(0));
        let mut f = Scene::for_system(system).unwrap();
        f.output.figures = false;
        f.disorder = normal(0);
        f.settling = Some(SettlingSpec {
            method: SettlingMethod::Fire,
            ..SettlingSpec::default()
        });
        let fire = f.resolve().unwrap();
        let free = run_crystal(&fire, None, None).unwrap();
        let (boxed, _) = impact(&fire, &ideal_member(&fire).unwrap(), None).unwrap();
        for name in ["X8Y10", "X8Y11"] {
            let a = free.pulses[free.sensor(name).unwrap()].unwrap().peak;
            let b = boxed.pulses[boxed.sensor(name).unwrap()].unwrap().peak;
            assert!(
                (b / a - 1.0).abs() < 0.01,
                "{system} {name}: box {b} free {a}"
            );
        }
        let d = settle_member(&damped, 0).unwrap().report;
        let r = settle_member(&fire, 0).unwrap().report;
        println!(
            "{system}: {} FIRE steps against {} damped; pre-compressed {} against {}",
            r.settling_steps, d.settling_steps, r.precompressed_contacts, d.precompressed_contacts
        );
        assert!(2 * r.settling_steps < d.settling_steps, "{system}: {r:?}");
        assert!(
            r.residual_force_rel < 1e-4 && r.kinetic_energy_rel < 1e-8,
            "{r:?}"
        );
        let (a, b) = (
            r.precompressed_contacts as f64,
            d.precompressed_contacts as f64,
        );
        assert!((a / b - 1.0).abs() < 0.01, "{system}: {a} against {b}");
    }
}

#[test]
fn zero_tolerance_reproduces_the_ideal_reference() {
    let zero = scene(
        "steel-steel",
        Some(DisorderSpec {
            tolerance_scale: 0.0,
            ..Default::default()
        }),
    );
    let a = settle_member(&zero, 4).unwrap();
    let b = ideal_member(&zero).unwrap();
    assert_eq!(a.assembled.state.pos(), b.assembled.state.pos());
    let (ra, _) = impact(&zero, &a, None).unwrap();
    let (rb, _) = impact(&zero, &b, None).unwrap();
    assert_eq!(ra.pulses, rb.pulses);
}

#[test]
fn resettling_after_an_impact_comes_back_to_rest_with_the_striker_reset() {
    let s = scene("steel-ptfe", normal(1));
    let m = settle_member(&s, 0).unwrap();
    let (run, after) = impact(&s, &m, None).unwrap();
    assert!(run.pulses.iter().any(|p| p.is_some()));
    assert_eq!(after.impacts, 1);
    let again = resettle(&s, after).unwrap();
    assert_eq!(again.report.impacts_before, 1);
    assert_eq!(again.realization, m.realization);
    for d in striker_overlaps(&s, &again) {
        assert!(d.abs() < 1e-12, "{d}");
    }
    let st = &s.settling;
    assert!(again.report.kinetic_energy_rel < st.kinetic_tolerance);
    assert!(again.report.residual_force_rel < st.force_tolerance);
}

#[test]
fn bad_disorder_and_settling_input_names_the_field() {
    let base = "name = \"x\"\n[lattice]\nsphere_material = \"steel\"\n";
    for (section, field) in [
        (
            "[disorder]\ntolerance_scale = -1.0",
            "disorder.tolerance_scale",
        ),
        (
            "[disorder]\nsphere_tolerance = nan",
            "disorder.sphere_tolerance",
        ),
        ("[disorder]\ncount = 0", "disorder.count"),
        ("[settling]\ndamping = 0.0", "settling.damping"),
        ("[settling]\nclearance = -1e-5", "settling.clearance"),
    ] {
        let text = format!("{base}{section}\n");
        let e = Scene::from_toml(&text, "t").unwrap().resolve().unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.one_line().contains(field), "{}", e.one_line());
    }
    for bad in [
        "[disorder]\ndistribution = \"gauss\"",
        "[settling]\ngravity_direction = \"up\"",
    ] {
        let text = format!("{base}{bad}\n");
        let e = Scene::from_toml(&text, "t").unwrap_err();
        assert_eq!(e.exit_code(), 2, "{}", e.one_line());
    }
    // A sphere material without a paper tolerance needs one.
    let text = "name = \"x\"\n[lattice]\nsphere_material = \"ptfe\"\n[excitation]\nstriker_velocity = 1.0\n[disorder]\n";
    let e = Scene::from_toml(text, "t").unwrap().resolve().unwrap_err();
    assert!(
        e.one_line().contains("disorder.sphere_tolerance"),
        "{}",
        e.one_line()
    );
}

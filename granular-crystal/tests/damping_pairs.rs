//! Damping per contact kind and material pair (`[[damping.pair]]`, `--damping-pair`): the
//! assembled forces against an independent assembly (one list per kind, each with its own
//! Tsuji law, built here straight from dem-core), a table that gives every contact the same
//! restitution against the single law (the same bits), the grid path against its own
//! reference and across thread counts, the summary's table, and bad input.
use dem_contacts::{Damped, Hertz, TensionCutoff, Tsuji};
use dem_core::{ForceModel, Shape, SystemBuilder, Vec2};
use granular_crystal::model::damping::{DampingSpec, PairSpec};
use granular_crystal::model::scene::Scene;
use rand::{RngExt, SeedableRng};
use std::path::Path;

mod common;
use common::{gc, read_json};

fn entry(kind: Option<&str>, materials: Option<[&str; 2]>, e: f64) -> PairSpec {
    PairSpec {
        materials: materials.map(|m| m.iter().map(|x| x.to_string()).collect()),
        kind: kind.map(str::to_string),
        model: None,
        restitution: Some(e),
        damping_time_s: None,
    }
}

fn tsuji(default: f64, pair: Vec<PairSpec>) -> DampingSpec {
    DampingSpec {
        model: "tsuji".into(),
        restitution: Some(default),
        damping_time_s: None,
        pair,
        flags: false,
    }
}

/// Steel spheres, PTFE intruders, in a delrin box (four contact kinds, four material pairs).
fn boxed_scene(damping: DampingSpec) -> Scene {
    let mut s = Scene::for_system("steel-ptfe").unwrap();
    s.boundaries.kind = "box".into();
    s.boundaries.wall_material = Some("delrin".into());
    s.damping = Some(damping);
    s
}

/// Each particle moved by up to 2 µm (overlaps of the order of the pulse's) and given a
/// velocity of up to 0.5 m/s per component, from a fixed seed.
fn perturbed(pos: &[Vec2]) -> (Vec<Vec2>, Vec<Vec2>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2012);
    let mut d = |a: f64| rng.random_range(-a..a);
    let p = pos
        .iter()
        .map(|p| *p + Vec2::new(d(2e-6), d(2e-6)))
        .collect();
    let v = pos.iter().map(|_| Vec2::new(d(0.5), d(0.5))).collect();
    (p, v)
}

/// The forces of `terms` of `model` at `pos`, `vel`, and their dissipated power.
fn forces(
    model: &ForceModel,
    terms: std::ops::Range<usize>,
    pos: &[Vec2],
    vel: &[Vec2],
) -> (Vec<Vec2>, f64) {
    let mut out = vec![Vec2::zeros(); pos.len()];
    let mut power = 0.0;
    for t in &model.terms()[terms] {
        t.accumulate(0.0, pos, vel, &mut out);
        power += t.dissipation_power(pos, vel);
    }
    (out, power)
}

fn largest_difference(a: &[Vec2], b: &[Vec2]) -> (f64, f64) {
    let diff = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max);
    let scale = a.iter().map(|x| x.norm()).fold(0.0, f64::max);
    (diff, scale)
}

/// The table's contact laws, checked against an independent assembly: sphere–sphere at the
/// default 0.9, the steel–PTFE (sphere–cylinder) contacts at 0.7, the striker's at 0.8, the
/// walls at 0.6. The reference sorts the pairs by its own rule (the striker's index, the bodies'
/// shapes) into three lists, each under `Damped::new(Hertz, Tsuji::from_restitution(e))`, and
/// the wall terms must be those of a scene damped at 0.6 everywhere. Forces and dissipated power
/// agree to 1e-12 of the largest force (only the summation order differs); a kind given another
/// kind's constants moves them by percent.
#[test]
fn each_contact_takes_its_kind_and_pairs_constants() {
    let table = tsuji(
        0.9,
        vec![
            entry(None, Some(["steel", "ptfe"]), 0.7),
            entry(Some("striker"), None, 0.8),
            entry(Some("wall"), None, 0.6),
        ],
    );
    let r = boxed_scene(table).resolve().unwrap();
    let a = granular_crystal::model::assemble::assemble(&r).unwrap();
    let striker_ix = a.striker.expect("a striker");
    let (mut pos, vel) = perturbed(a.state.pos());
    // The striker pressed 6 µm into the two spheres it strikes (more than the jitter), so that
    // its contacts carry force.
    pos[striker_ix].x += 6e-6;
    // The contact list(s) come first, the walls' terms after them.
    let walls_from = a.model.terms().len() - 1;
    let (got, got_power) = forces(&a.model, 0..walls_from, &pos, &vel);

    let mut b = SystemBuilder::new();
    for (i, body) in a.bodies.iter().enumerate() {
        b.add_particle(*body, a.state.pos()[i], Vec2::zeros(), 0)
            .unwrap();
    }
    let mut pairs = dem_core::Lattice::contacts(&a.lattice);
    pairs.extend(
        (0..a.bodies.len())
            .filter(|&i| {
                i != striker_ix
                    && [i, striker_ix]
                        .iter()
                        .all(|&k| a.bodies[k].shape == Shape::Sphere)
            })
            .filter(|&i| {
                (a.state.pos()[i] - a.state.pos()[striker_ix]).norm() < 2.0 * r.radius * 1.000001
            })
            .map(|i| [striker_ix, i]),
    );
    assert_eq!(
        pairs.len(),
        dem_core::Lattice::contacts(&a.lattice).len() + 2
    );
    let sphere = |i: usize| a.bodies[i].shape == Shape::Sphere;
    let (striker, rest): (Vec<[usize; 2]>, Vec<[usize; 2]>) =
        pairs.into_iter().partition(|p| p.contains(&striker_ix));
    let (ss, sc): (Vec<[usize; 2]>, Vec<[usize; 2]>) =
        rest.into_iter().partition(|&[i, j]| sphere(i) && sphere(j));
    let law = |e: f64| Damped::new(TensionCutoff(Hertz), Tsuji::from_restitution(e).unwrap());
    b.add_contacts(law(0.9), &ss).unwrap();
    b.add_contacts(law(0.7), &sc).unwrap();
    b.add_contacts(law(0.8), &striker).unwrap();
    assert!(!ss.is_empty() && !sc.is_empty());
    let (_, reference) = b.build();
    let (want, want_power) = forces(&reference, 0..3, &pos, &vel);
    let (on_striker, _) = forces(&reference, 2..3, &pos, &vel);
    assert!(
        on_striker[striker_ix].norm() > 1.0,
        "the striker's contacts are compressed"
    );
    let (diff, scale) = largest_difference(&got, &want);
    assert!(
        scale > 1.0,
        "the perturbed state has contacts in compression: {scale} N"
    );
    assert!(
        diff <= 1e-12 * scale,
        "forces differ by {diff} N of {scale} N"
    );
    assert!(
        (got_power - want_power).abs() <= 1e-12 * want_power.abs(),
        "power {got_power} vs {want_power}"
    );
    assert!(want_power > 0.0);

    let walls_ref = granular_crystal::model::assemble::assemble(
        &boxed_scene(tsuji(0.6, Vec::new())).resolve().unwrap(),
    )
    .unwrap();
    let n = walls_ref.model.terms().len();
    let (w, wp) = forces(&a.model, walls_from..walls_from + 1, &pos, &vel);
    let (w_ref, wp_ref) = forces(&walls_ref.model, n - 1..n, &pos, &vel);
    assert_eq!(
        n,
        a.model.terms().len(),
        "one contact list and one wall term each"
    );
    assert!(
        w.iter().any(|f| f.norm() > 0.0),
        "some sphere presses on a wall"
    );
    assert_eq!(w, w_ref, "the walls' forces are the 0.6 law's");
    assert_eq!(wp.to_bits(), wp_ref.to_bits());
}

/// A table whose every entry repeats the default restitution is the single law, bit for bit:
/// the forces and power of the assembled models, and two crystal runs' sensor traces.
#[test]
fn the_same_restitution_everywhere_is_the_single_law_bit_for_bit() {
    let every = tsuji(
        0.85,
        vec![
            entry(Some("sphere-sphere"), None, 0.85),
            entry(None, Some(["ptfe", "steel"]), 0.85),
            entry(Some("striker"), Some(["steel", "steel"]), 0.85),
            entry(Some("wall"), None, 0.85),
        ],
    );
    let a = granular_crystal::model::assemble::assemble(&boxed_scene(every).resolve().unwrap())
        .unwrap();
    let one = granular_crystal::model::assemble::assemble(
        &boxed_scene(tsuji(0.85, Vec::new())).resolve().unwrap(),
    )
    .unwrap();
    let (pos, vel) = perturbed(a.state.pos());
    let (fa, pa) = forces(&a.model, 0..a.model.terms().len(), &pos, &vel);
    let (fo, po) = forces(&one.model, 0..one.model.terms().len(), &pos, &vel);
    assert_eq!(fa, fo);
    assert_eq!(pa.to_bits(), po.to_bits());

    let tmp = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = tmp.path().join(name);
        let mut args = vec![
            "crystal",
            "--system",
            "steel-ptfe",
            "--damping",
            "tsuji",
            "--restitution",
            "0.85",
            "--no-figures",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = gc(&args, tmp.path());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let single = run("single", &[]);
    let table = run(
        "table",
        &[
            "--damping-pair",
            "sphere-sphere=0.85",
            "--damping-pair",
            "steel,ptfe=0.85",
            "--damping-pair",
            "striker=0.85",
        ],
    );
    let bytes = |d: &Path| std::fs::read(d.join("sensors.csv")).unwrap();
    assert!(bytes(&single) == bytes(&table), "sensors.csv differs");
    let (s, t) = (
        read_json(&single.join("summary.json")),
        read_json(&table.join("summary.json")),
    );
    assert_eq!(s["dissipated_energy_j"], t["dissipated_energy_j"]);
    // The table as run: every contact class, the entry that matched, its constants.
    let classes = t["damping"]["contacts"].as_array().unwrap();
    assert_eq!(classes.len(), 3, "{classes:?}");
    for c in classes {
        assert_eq!(c["law"]["restitution"], 0.85);
        assert!(c["matched"].as_u64().is_some(), "{c}");
    }
    assert_eq!(
        s["damping"]["restitution"], 0.85,
        "the one law's summary as before"
    );
}

/// The grid path (the extended crystal): sphere–sphere at 0.9, sphere–cylinder at 0.6, against
/// a contact list per kind built here (1e-12 of the largest force), and the same bits on 1 and
/// 2 threads over 400 steps.
#[test]
fn the_grid_takes_per_kind_constants_and_any_thread_count() {
    use granular_crystal::model::extended::ExtendedScene;
    use granular_crystal::run::extended::assemble_extended;
    let mut scene = Scene::for_system("steel-ptfe").unwrap();
    scene.damping = Some(tsuji(0.9, vec![entry(Some("sphere-cylinder"), None, 0.6)]));
    let s = ExtendedScene::from_scene(&scene, 60).unwrap();
    let sys = assemble_extended(&s).unwrap();
    assert!(sys.active.grid.is_some(), "the grid path");
    let (pos, vel) = perturbed(sys.state.pos());
    let (got, got_power) = forces(&sys.model, 0..sys.model.terms().len(), &pos, &vel);
    let mut b = SystemBuilder::new();
    for (i, body) in sys.active.bodies.iter().enumerate() {
        b.add_particle(*body, sys.state.pos()[i], Vec2::zeros(), 0)
            .unwrap();
    }
    let sphere = |i: usize| sys.active.bodies[i].shape == Shape::Sphere;
    let (ss, sc): (Vec<[usize; 2]>, Vec<[usize; 2]>) = sys
        .active
        .pairs
        .iter()
        .partition(|&&[i, j]| sphere(i) && sphere(j));
    let law = |e: f64| Damped::new(TensionCutoff(Hertz), Tsuji::from_restitution(e).unwrap());
    b.add_contacts(law(0.9), &ss).unwrap();
    b.add_contacts(law(0.6), &sc).unwrap();
    let (_, reference) = b.build();
    let (want, want_power) = forces(&reference, 0..2, &pos, &vel);
    let (diff, scale) = largest_difference(&got, &want);
    assert!(
        scale > 1.0 && diff <= 1e-12 * scale,
        "{diff} N of {scale} N"
    );
    assert!(
        (got_power - want_power).abs() <= 1e-12 * want_power,
        "{got_power} vs {want_power}"
    );

    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = dem_core::Simulation::new(
                sys.state.clone(),
                sys.model.clone(),
                dem_integrators::VelocityVerlet::new(),
                sys.auto_dt,
            )
            .unwrap();
            for _ in 0..400 {
                sim.step().unwrap();
            }
            (sim.state().pos().iter().chain(sim.state().vel()))
                .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
                .collect::<Vec<u64>>()
        })
    };
    assert!(run(1) == run(2), "1 and 2 threads differ");
}

fn bad_scene(damping: &str, field: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("s.toml");
    std::fs::write(
        &scene,
        format!(
            "[lattice]\nsphere_material = \"steel\"\ncylinder_material = \"ptfe\"\n\n{damping}"
        ),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = gc(
        &[
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{damping}: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains(field), "{field} not in: {err}");
    assert!(!out.exists(), "nothing written");
}

/// The refusals from a scene file and from the flags: exit 2, one line naming the
/// field, the value and what is allowed, nothing written.
#[test]
fn bad_pair_tables_are_refused() {
    let head = "[damping]\nmodel = \"tsuji\"\nrestitution = 0.9\n";
    bad_scene(
        &format!(
            "{head}[[damping.pair]]\nmaterials = [\"delrin\", \"ptfe\"]\nrestitution = 0.65\n"
        ),
        "damping.pair[1].materials: delrin is invalid (allowed: a material of this scene: steel, ptfe)",
    );
    bad_scene(
        &format!(
            "{head}[[damping.pair]]\nkind = \"striker\"\nrestitution = 0.8\n\
             [[damping.pair]]\nkind = \"striker\"\nrestitution = 0.7\n"
        ),
        "damping.pair[2]: kind = striker is invalid (allowed: contacts no earlier entry names (entry 1",
    );
    bad_scene(
        &format!("{head}[[damping.pair]]\nkind = \"wall\"\nrestitution = 1.2\n"),
        "damping.pair[1].restitution: 1.2 is invalid (allowed: a number in (0, 1])",
    );
    bad_scene(
        &format!("{head}[[damping.pair]]\nkind = \"sphere-plate\"\nrestitution = 0.5\n"),
        "damping.pair[1].kind: sphere-plate is invalid (allowed: sphere-sphere, sphere-cylinder, striker, wall)",
    );
    let tmp = tempfile::tempdir().unwrap();
    for (arg, field) in [
        ("steel,brass=0.7", "--damping-pair[1].materials: brass"),
        ("striker=0", "--damping-pair (restitution): striker=0"),
        ("plate=0.5", "--damping-pair (kind): plate"),
        ("striker", "--damping-pair: striker is invalid"),
    ] {
        let out = tmp.path().join("o");
        let o = gc(
            &[
                "crystal",
                "--system",
                "steel-ptfe",
                "--damping-pair",
                arg,
                "--out",
                out.to_str().unwrap(),
            ],
            tmp.path(),
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{arg}: {err}");
        assert!(
            err.contains(field) && err.trim().lines().count() == 1,
            "{arg}: {err}"
        );
        assert!(!out.exists());
    }
}

/// A striker of its own material is its own material pair in the table: an entry for
/// delrin–steel reaches the striker's contacts (and only them) of a steel crystal struck by a
/// delrin striker.
#[test]
fn a_striker_of_its_own_material_takes_its_pair_entry() {
    use granular_crystal::model::damping::{Damping, Kind};
    let mut s = Scene::for_system("steel-ptfe").unwrap();
    s.excitation.striker_material = Some("delrin".into());
    s.excitation.striker_velocity = Some(0.5);
    s.damping = Some(tsuji(
        0.9,
        vec![entry(None, Some(["delrin", "steel"]), 0.5)],
    ));
    let r = s
        .resolve()
        .expect("the delrin-steel entry names the striker's contacts");
    let e = |k: Kind| match r.damping.for_kind(k) {
        Some(Damping::Tsuji(t)) => t.restitution(),
        other => panic!("{k:?}: {other:?}"),
    };
    assert_eq!(e(Kind::Striker), 0.5);
    assert_eq!(e(Kind::SphereSphere), 0.9);
    assert_eq!(e(Kind::SphereCylinder), 0.9);
}

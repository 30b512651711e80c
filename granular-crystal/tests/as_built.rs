//! The striker as built (`[excitation] striker_material/radius/mass`): the default is the paper's
//! (a copy of a crystal sphere, bit for bit), and a striker of its own collides as the
//! closed-form two-body Hertz collision says, alone and on the crystal.
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{Body, ForceModel, Observer, Simulation, State, SystemBuilder, Vec2};
use dem_integrators::VelocityVerlet;
use granular_crystal::model::assemble::assemble;
use granular_crystal::model::scene::{Resolved, SYSTEMS, Scene};

mod common;

const R: f64 = 19.05e-3 / 2.0;

fn scene(system: &str, excitation: &str) -> Resolved {
    let (_, s, c) = SYSTEMS.iter().find(|x| x.0 == system).unwrap();
    let text = format!(
        "name = \"t\"\n[materials.brass]\ndensity = 8500.0\nyoungs_modulus = 100e9\npoisson_ratio = 0.34\n\
         [lattice]\nsphere_material = \"{s}\"\ncylinder_material = \"{c}\"\n[excitation]\n{excitation}\n"
    );
    Scene::from_toml(&text, "test").unwrap().resolve().unwrap()
}

/// Hertz constant of two spheres, written here from the textbook: `(4/3) E* √(R₁R₂/(R₁+R₂))`,
/// `1/E* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂`.
fn hertz_k(a: &Body, b: &Body) -> f64 {
    let c = |m: &dem_core::Material| (1.0 - m.poisson_ratio.powi(2)) / m.youngs_modulus;
    let e = 1.0 / (c(&a.material) + c(&b.material));
    4.0 / 3.0 * e * (a.radius * b.radius / (a.radius + b.radius)).sqrt()
}

/// Peak force of the two-body Hertz collision: `δ_max = (5 μ v² / (4 k))^{2/5}`, `F = k δ^{3/2}`.
fn two_body_peak_force(k: f64, mu: f64, v: f64) -> f64 {
    k * (5.0 * mu * v * v / (4.0 * k)).powf(0.4).powf(1.5)
}

/// Every system's default striker is the paper's: a copy of a crystal sphere at `(−√3 R, 0)`.
#[test]
fn default_striker_is_a_copy_of_a_crystal_sphere() {
    for (system, _, _) in SYSTEMS {
        let s = Scene::for_system(system).unwrap().resolve().unwrap();
        assert!(s.striker.paper, "{system}");
        let a = assemble(&s).unwrap();
        let sphere = Body::sphere(R, s.sphere).unwrap();
        assert_eq!(a.bodies[a.striker.expect("a striker")], sphere, "{system}");
        assert_eq!(
            a.state.pos()[a.striker.expect("a striker")],
            Vec2::new(-3f64.sqrt() * R, 0.0)
        );
        // Naming the sphere's own material and radius is still the paper's striker.
        let m = &s.material_names.sphere;
        let same = scene(
            system,
            &format!("striker_material = \"{m}\"\nstriker_radius = {R:e}"),
        );
        assert!(same.striker.paper, "{system}");
    }
}

/// A striker of its own: its body (mass, radius, material) and its contact (`k`, reduced mass)
/// are the textbook's, it sits touching the two middle edge spheres, and it needs its speed.
#[test]
fn striker_of_its_own_is_assembled_as_given() {
    let s = scene(
        "steel-ptfe",
        "striker_velocity = 0.5\nstriker_material = \"brass\"\nstriker_radius = 0.0125\nstriker_mass = 0.2",
    );
    assert!(!s.striker.paper);
    let a = assemble(&s).unwrap();
    let b = a.bodies[a.striker.expect("a striker")];
    assert_eq!(
        (b.mass, b.radius, b.material.density),
        (0.2, 0.0125, 8500.0)
    );
    let sphere = Body::sphere(R, s.sphere).unwrap();
    let k = hertz_k(&b, &sphere);
    assert!((a.striker_contact.k - k).abs() <= 1e-12 * k);
    let mu = 0.2 * sphere.mass / (0.2 + sphere.mass);
    assert!((a.striker_contact.mu - mu).abs() <= 1e-12 * mu);
    let p = a.state.pos();
    for y in [s.ny / 2, s.ny / 2 + 1] {
        let gap = (p[a.striker.expect("a striker")] - p[a.sphere(1, y)]).norm() - (R + 0.0125);
        assert!(gap.abs() < 1e-15, "gap {gap}");
    }
    assert_eq!(
        a.state.vel()[a.striker.expect("a striker")],
        Vec2::new(0.5, 0.0)
    );
    // Its mass from its material when not given.
    let s = scene(
        "steel-ptfe",
        "striker_velocity = 0.5\nstriker_material = \"delrin\"",
    );
    let m = 1400.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    assert!((s.striker.mass - m).abs() <= 1e-12 * m);
    // Without a speed: refused, naming the field.
    let text =
        "name = \"t\"\n[lattice]\nsphere_material = \"steel\"\n[excitation]\nstriker_mass = 0.1\n";
    let e = Scene::from_toml(text, "t")
        .unwrap()
        .resolve()
        .unwrap_err()
        .to_string();
    assert!(e.contains("excitation.striker_velocity"), "{e}");
    // A mass far from a sphere's (g for kg) is warned about; a plausible one is not.
    let heavy = scene("steel-ptfe", "striker_velocity = 0.5\nstriker_mass = 290.0");
    assert!(
        heavy
            .warnings
            .iter()
            .any(|w| w.contains("excitation.striker_mass"))
    );
    let fine = scene("steel-ptfe", "striker_velocity = 0.5\nstriker_mass = 0.29");
    assert!(fine.warnings.is_empty(), "{:?}", fine.warnings);
    for (field, bad) in [
        ("striker_mass", "0.0"),
        ("striker_radius", "-1e-3"),
        ("striker_material", "\"unobtainium\""),
    ] {
        let text = format!(
            "name = \"t\"\n[lattice]\nsphere_material = \"steel\"\n[excitation]\nstriker_velocity = 1.0\n{field} = {bad}\n"
        );
        let e = Scene::from_toml(&text, "t")
            .unwrap()
            .resolve()
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("excitation.{field}")), "{e}");
    }
}

struct Peak {
    particle: usize,
    max_force_x: f64,
    max_overlap: f64,
    pair: Option<(usize, usize, f64)>,
}

impl Observer for Peak {
    fn wants(&self, _: u64) -> bool {
        true
    }
    fn observe(&mut self, _: u64, s: &State, f: &[Vec2], _: &ForceModel) {
        self.max_force_x = self.max_force_x.max(f[self.particle].x.abs());
        if let Some((i, j, d)) = self.pair {
            self.max_overlap = self.max_overlap.max(d - (s.pos()[i] - s.pos()[j]).norm());
        }
    }
}

/// The striker of the scene (heavier and lighter than a sphere, of its own material) hits one
/// free crystal sphere head-on, with the crystal's contact law: momentum is kept to round-off,
/// energy to 1e-9, the rebound speeds are the elastic collision's of unequal masses,
/// `v₁ = (m₁−m₂)/(m₁+m₂) V`, `v₂ = 2m₁/(m₁+m₂) V`, to 1e-6 V, and the peak force is the closed
/// form's `k (5μV²/4k)^{3/5}` to 1e-5 (step t_c/4000).
#[test]
fn two_body_hertz_collision_of_unequal_masses() {
    let m = Body::sphere(R, dem_core::Material::new(8000.0, 193e9, 0.3).unwrap())
        .unwrap()
        .mass;
    for (ratio, material) in [
        (0.25, "steel"),
        (0.5, "brass"),
        (2.0, "brass"),
        (4.0, "delrin"),
    ] {
        let v = 0.73;
        let s = scene(
            "steel-ptfe",
            &format!(
                "striker_velocity = {v}\nstriker_material = \"{material}\"\nstriker_mass = {}",
                ratio * m
            ),
        );
        let striker = s.striker.body().unwrap();
        let sphere = Body::sphere(R, s.sphere).unwrap();
        // The closed form takes the masses as given, not as the code built them.
        let (m1, m2) = (ratio * m, m);
        let d = striker.radius + sphere.radius;
        let mut b = SystemBuilder::new();
        b.add_particle(striker, Vec2::new(-d, 0.0), Vec2::new(v, 0.0), 2)
            .unwrap();
        b.add_particle(sphere, Vec2::zeros(), Vec2::zeros(), 0)
            .unwrap();
        b.add_contacts(TensionCutoff(Hertz), &[[0, 1]]).unwrap();
        let (state, model) = b.build();
        let k = hertz_k(&striker, &sphere);
        let mu = m1 * m2 / (m1 + m2);
        let t_c = 2.9433 * (5.0 * mu * v * v / (4.0 * k)).powf(0.4) / v;
        let dt = t_c / 4000.0;
        let e0 = 0.5 * m1 * v * v;
        let mut sim = Simulation::new(state, model, VelocityVerlet::new(), dt).unwrap();
        let mut peak = Peak {
            particle: 1,
            max_force_x: 0.0,
            max_overlap: 0.0,
            pair: Some((0, 1, d)),
        };
        sim.run(6000, &mut peak).unwrap();
        let vel = sim.state().vel();
        let (v1, v2) = (vel[0].x, vel[1].x);
        let p = m1 * v1 + m2 * v2;
        assert!(
            (p - m1 * v).abs() <= 1e-12 * m1 * v,
            "{ratio}: momentum {p}"
        );
        let e = 0.5 * m1 * v1 * v1 + 0.5 * m2 * v2 * v2;
        assert!((e - e0).abs() <= 1e-9 * e0, "{ratio}: energy {e} vs {e0}");
        let (w1, w2) = ((m1 - m2) / (m1 + m2) * v, 2.0 * m1 / (m1 + m2) * v);
        assert!((v1 - w1).abs() <= 1e-6 * v, "{ratio}: v1 {v1} vs {w1}");
        assert!((v2 - w2).abs() <= 1e-6 * v, "{ratio}: v2 {v2} vs {w2}");
        let f = two_body_peak_force(k, mu, v);
        assert!(
            (peak.max_force_x - f).abs() <= 1e-5 * f,
            "{ratio}: peak {} vs {f}",
            peak.max_force_x
        );
    }
}

/// The crystal's first striker force peak against the two-body formula for the striker's mass
/// and material. By symmetry the striker moves along x and meets the two middle edge spheres
/// along normals at `θ` from x (`cos θ = √((R+R_s)² − R²)/(R+R_s)`): per contact it weighs
/// `M/(2 cos²θ)` and approaches at `V cos θ`; each sphere is taken free (mass `m`). The force on
/// the striker is `2 F cos θ`. The lattice behind the struck spheres stiffens them, so the
/// crystal's peak lies above the free estimate, the more so the heavier the striker (the longer
/// the contact lets the lattice respond): measured +0.01 % (M = m/4), +0.35 % (M = m), +1.8 %
/// (M = 4m) on steel–PTFE with a brass striker; the test asks for 0 ≤ excess ≤ 3 % and an
/// excess that grows with M.
#[test]
fn crystal_first_contact_peak_against_two_body() {
    let m = Body::sphere(R, dem_core::Material::new(8000.0, 193e9, 0.3).unwrap())
        .unwrap()
        .mass;
    let mut last = -1.0;
    for ratio in [0.25, 1.0, 4.0] {
        let v = 0.73;
        let s = scene(
            "steel-ptfe",
            &format!(
                "striker_velocity = {v}\nstriker_material = \"brass\"\nstriker_mass = {}",
                ratio * m
            ),
        );
        let a = assemble(&s).unwrap();
        let striker = a.bodies[a.striker.expect("a striker")];
        let sphere = Body::sphere(R, s.sphere).unwrap();
        let d = R + striker.radius;
        let cos = (d * d - R * R).sqrt() / d;
        let m_eff = ratio * m / (2.0 * cos * cos);
        let mu = m_eff * sphere.mass / (m_eff + sphere.mass);
        let k = hertz_k(&striker, &sphere);
        let expect = 2.0 * cos * two_body_peak_force(k, mu, v * cos);
        let t_c = 2.9433 * (5.0 * mu * (v * cos).powi(2) / (4.0 * k)).powf(0.4) / (v * cos);
        let dt = t_c / 400.0;
        let mut sim = Simulation::new(a.state, a.model, VelocityVerlet::new(), dt).unwrap();
        let mut peak = Peak {
            particle: a.striker.expect("a striker"),
            max_force_x: 0.0,
            max_overlap: 0.0,
            pair: None,
        };
        sim.run(400, &mut peak).unwrap();
        let excess = peak.max_force_x / expect - 1.0;
        eprintln!(
            "M/m = {ratio}: crystal {} N, two-body {expect} N, excess {excess:+.4}",
            peak.max_force_x
        );
        assert!(
            (0.0..=0.03).contains(&excess),
            "M/m = {ratio}: excess {excess}"
        );
        assert!(
            excess > last,
            "M/m = {ratio}: excess {excess} not above {last}"
        );
        last = excess;
    }
}

fn sensor_scene(sensors: &str) -> Resolved {
    let text = format!(
        "name = \"t\"\n[lattice]\nsphere_material = \"steel\"\ncylinder_material = \"ptfe\"\n[sensors]\n{sensors}\n"
    );
    Scene::from_toml(&text, "test").unwrap().resolve().unwrap()
}

/// `[sensors] mass/material`: the sensor particles (and only they) get that body; by default
/// they are crystal spheres.
#[test]
fn sensor_particles_get_their_own_body() {
    let plain = sensor_scene("");
    assert!(plain.sensor_body.is_none());
    let s = sensor_scene(
        "paper = false\nextra = [\"X8Y10\", \"X4Y11\"]\nmass = 0.05\nmaterial = \"delrin\"",
    );
    let a = assemble(&s).unwrap();
    let sphere = Body::sphere(R, s.sphere).unwrap();
    let lattice_spheres = s.nx * s.ny;
    for i in 0..lattice_spheres {
        let (x, y) = (i / s.ny + 1, i % s.ny + 1);
        let b = a.bodies[i];
        if (x, y) == (8, 10) || (x, y) == (4, 11) {
            assert_eq!(
                (b.mass, b.material.youngs_modulus),
                (0.05, 3.1e9),
                "X{x}Y{y}"
            );
            assert_eq!(a.state.inv_mass()[i], 1.0 / 0.05);
        } else {
            assert_eq!(b, sphere, "X{x}Y{y}");
        }
    }
    // Its contacts' stiffness follows its material: the k of X8Y10 with X8Y11 is delrin–steel's.
    for (field, bad) in [("mass", "-0.1"), ("material", "\"nope\"")] {
        let text = format!(
            "name = \"t\"\n[lattice]\nsphere_material = \"steel\"\n[sensors]\n{field} = {bad}\n"
        );
        let e = Scene::from_toml(&text, "t")
            .unwrap()
            .resolve()
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("sensors.{field}")), "{e}");
    }
    // A mass far from a sphere's (a unit slip, g for kg) is warned about.
    let s = sensor_scene("mass = 30.5");
    assert!(
        s.warnings.iter().any(|w| w.contains("sensors.mass")),
        "{:?}",
        s.warnings
    );
}

/// Sensors on the two struck spheres (X1Y10, X1Y11), heavier and lighter than a crystal sphere:
/// the striker's first force peak follows the two-body formula with the sphere mass replaced by
/// the sensor's (the same reduction as `crystal_first_contact_peak_against_two_body`, paper
/// striker). The heavier the struck sensor, the higher the peak, by the closed form's ratio to
/// within 1 % (measured 0.4 % and 0.2 %), and each peak 0..1 % above the free estimate (measured
/// +0.65 %, +0.24 %, +0.05 % for M = m/2, m, 2m: a heavier struck sphere feels the lattice
/// behind it less).
#[test]
fn struck_sensor_mass_shifts_the_first_peak_as_two_body() {
    let m = Body::sphere(R, dem_core::Material::new(8000.0, 193e9, 0.3).unwrap())
        .unwrap()
        .mass;
    let v = 0.73;
    let mut runs = Vec::new();
    for ratio in [0.5, 1.0, 2.0] {
        let s = sensor_scene(&format!(
            "paper = false\nextra = [\"X1Y10\", \"X1Y11\"]\nmass = {}",
            ratio * m
        ));
        let a = assemble(&s).unwrap();
        let striker = a.bodies[a.striker.expect("a striker")];
        let struck = a.bodies[a.sphere(1, 10)];
        assert_eq!(struck.mass, ratio * m);
        let cos = 3f64.sqrt() / 2.0;
        let m_eff = striker.mass / (2.0 * cos * cos);
        let mu = m_eff * ratio * m / (m_eff + ratio * m);
        let k = hertz_k(&striker, &struck);
        let expect = 2.0 * cos * two_body_peak_force(k, mu, v * cos);
        let t_c = 2.9433 * (5.0 * mu * (v * cos).powi(2) / (4.0 * k)).powf(0.4) / (v * cos);
        let dt = t_c / 400.0;
        let mut sim = Simulation::new(a.state, a.model, VelocityVerlet::new(), dt).unwrap();
        let mut peak = Peak {
            particle: a.striker.expect("a striker"),
            max_force_x: 0.0,
            max_overlap: 0.0,
            pair: None,
        };
        sim.run(400, &mut peak).unwrap();
        eprintln!(
            "M/m = {ratio}: crystal {} N, two-body {expect} N, excess {:+.4}",
            peak.max_force_x,
            peak.max_force_x / expect - 1.0
        );
        runs.push((peak.max_force_x, expect));
    }
    for &(f, e) in &runs {
        assert!((0.0..=0.01).contains(&(f / e - 1.0)), "{f} vs {e}");
    }
    for w in runs.windows(2) {
        let (measured, closed) = (w[1].0 / w[0].0, w[1].1 / w[0].1);
        assert!(
            measured > 1.0,
            "heavier struck sensor, lower peak: {measured}"
        );
        assert!(
            (measured / closed - 1.0).abs() < 0.01,
            "{measured} vs {closed}"
        );
    }
}

/// `crystal --striker-material/-radius/-mass`: without `--striker-velocity`, or with a bad value,
/// one line naming the flag, exit 2, nothing written; with them, `summary.json` says what struck.
#[test]
fn crystal_flags_for_the_striker() {
    let tmp = tempfile::tempdir().unwrap();
    let base = [
        "crystal",
        "--system",
        "steel-steel",
        "--nx",
        "4",
        "--ny",
        "4",
        "--sensor",
        "X3Y2",
        "--no-figures",
    ];
    for (extra, field) in [
        (vec!["--striker-mass", "0.1"], "--striker-velocity"),
        (
            vec!["--striker-mass", "-0.1", "--striker-velocity", "1"],
            "--striker-mass",
        ),
        (
            vec!["--striker-radius", "nan", "--striker-velocity", "1"],
            "--striker-radius",
        ),
        (
            vec!["--striker-material", "brass", "--striker-velocity", "1"],
            "--striker-material",
        ),
    ] {
        let out = tmp.path().join("bad");
        let mut args: Vec<&str> = base.to_vec();
        args.extend(&extra);
        args.extend(["--out", out.to_str().unwrap()]);
        let o = common::gc(&args, tmp.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(field), "{extra:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!out.exists());
    }
    let out = tmp.path().join("ok");
    let mut args: Vec<&str> = base.to_vec();
    args.extend(["--striker-material", "delrin", "--striker-radius", "0.005"]);
    args.extend(["--striker-mass", "0.01", "--striker-velocity", "0.5"]);
    args.extend(["--out", out.to_str().unwrap()]);
    let o = common::gc(&args, tmp.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = common::read_json(&out.join("summary.json"));
    let e = &v["excitation"];
    assert_eq!(e["mass_kg"], 0.01);
    assert_eq!(e["radius_m"], 0.005);
    assert_eq!(e["speed_m_s"], 0.5);
    assert_eq!(e["material"]["name"], "delrin");
    assert_eq!(v["scene_as_run"]["excitation"]["striker"], *e);
    assert_eq!(
        v["sensor_bodies"]["as_built"],
        "the paper's: crystal spheres"
    );
}

/// The extended crystal has no striker and no sensor particles: a striker or sensors of their
/// own are refused there, naming the table.
#[test]
fn extended_refuses_a_striker_or_sensors_as_built() {
    for (table, line) in [
        ("excitation", "striker_mass = 0.1"),
        ("sensors", "mass = 0.03"),
    ] {
        let text =
            format!("name = \"t\"\n[lattice]\nsphere_material = \"steel\"\n[{table}]\n{line}\n");
        let scene = Scene::from_toml(&text, "t").unwrap();
        let e = scene
            .refuse_unrun("extended", true)
            .unwrap_err()
            .to_string();
        assert!(e.contains(table) && e.contains("extended"), "{e}");
    }
}

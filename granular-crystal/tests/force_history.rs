//! A measured force history instead of a striker (`[excitation] kind = "force-history"`): the
//! momentum it gives is its impulse, a half-sine shaped as the striker's own Hertz collision
//! drives the same first pulse, and bad records are refused (exit 2, nothing written).
use dem_core::{Body, ForceModel, Observer, Simulation, State, Vec2};
use dem_integrators::VelocityVerlet;
use granular_crystal::model::assemble::assemble;
use granular_crystal::model::scene::{Resolved, Scene};
use granular_crystal::run::crystal::run_assembled;
use std::path::Path;

mod common;

const R: f64 = 19.05e-3 / 2.0;

/// A steel–steel scene file in `dir` (with `excitation` and `run` lines), resolved.
fn scene_in(dir: &Path, excitation: &str, run: &str) -> Resolved {
    let text = format!(
        "name = \"fh\"\n[lattice]\nsphere_material = \"steel\"\ncylinder_material = \"steel\"\n\
         [excitation]\n{excitation}\n[run]\n{run}\n[sensors]\npaper = false\nextra = [\"X2Y10\", \"X4Y10\"]\n\
         [output]\nfigures = false\n"
    );
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    Scene::from_file(&p).unwrap().resolve().unwrap()
}

/// Total momentum of the crystal, kg m/s.
fn momentum(a: &granular_crystal::model::assemble::Assembled) -> [f64; 2] {
    let (mut px, mut py) = (0.0, 0.0);
    for (b, v) in a.bodies.iter().zip(a.state.vel()) {
        px += b.mass * v.x;
        py += b.mass * v.y;
    }
    [px, py]
}

/// An irregular record whose samples sit on the step grid (multiples of dt from 0): the
/// integrator's momentum change is then the trapezoid of the samples, to round-off.
#[test]
fn momentum_given_is_the_trapezoid_impulse() {
    let dir = tempfile::tempdir().unwrap();
    let dt = 2e-8;
    // t in us, F in kN: a ramp up, a plateau, a dip, a tail, on multiples of 0.02 us.
    let rows = [
        (0.0, 0.0),
        (1.0, 0.4),
        (2.5, 1.2),
        (4.0, 0.9),
        (6.2, 1.5),
        (9.0, 0.3),
        (12.0, 0.0),
    ];
    let mut csv = String::from("t [us],F [kN]\n");
    for (t, f) in rows {
        csv.push_str(&format!("{t},{f}\n"));
    }
    std::fs::write(dir.path().join("f.csv"), &csv).unwrap();
    let s = scene_in(
        dir.path(),
        "kind = \"force-history\"\nfile = \"f.csv\"",
        &format!("integrator = \"verlet\"\ndt = {dt}\nt_end = 2e-5"),
    );
    let rec = s.force_history.as_ref().unwrap();
    let impulse: f64 = rows
        .windows(2)
        .map(|w| 0.5 * (w[1].0 - w[0].0) * 1e-6 * (w[0].1 + w[1].1) * 1e3)
        .sum();
    assert!((rec.impulse() / impulse - 1.0).abs() < 1e-12);
    let a = assemble(&s).unwrap();
    assert_eq!(a.striker, None, "no striker body with a force history");
    assert_eq!(momentum(&a), [0.0, 0.0]);
    let (run, end) = run_assembled(&s, a, None, None).unwrap();
    assert!(run.t_end > 12e-6);
    let [px, py] = momentum(&end);
    let m = Body::sphere(R, s.sphere).unwrap().mass;
    eprintln!(
        "p_x = {px:e}, impulse = {impulse:e}, rel {:e}; p_y = {py:e}",
        px / impulse - 1.0
    );
    // Round-off: ~1e-16 per step and particle over 1000 steps of ~600 particles.
    assert!((px / impulse - 1.0).abs() < 1e-9, "p_x {px} vs {impulse}");
    assert!(py.abs() < 1e-9 * impulse, "p_y {py}");
    // The momentum went into the crystal (not a rounding): the struck spheres moved.
    assert!(px > 1e3 * m * 1e-12);
}

/// Hertz constant of two equal spheres from the textbook: `(4/3) E* √(R/2)`,
/// `1/E* = 2(1−ν²)/E`.
fn hertz_k_equal(m: &dem_core::Material) -> f64 {
    let e = m.youngs_modulus / (2.0 * (1.0 - m.poisson_ratio.powi(2)));
    4.0 / 3.0 * e * (R / 2.0).sqrt()
}

/// The paper's striker on steel–steel at 0.73 m/s, against a half-sine force with the
/// closed-form duration and peak of its first contact (the two-body Hertz collision along each
/// normal, `cos θ = √3/2`, the striker's mass seen along one normal `M/(2cos²θ)`, as in
/// tests/as_built.rs): the first pulse at X2Y10 and X4Y10 is higher, by less than 12 %, and
/// arrives earlier, by less than 3 µs (measured: +8.2 % and −2.4 µs at X2Y10, +10.5 % and
/// −2.7 µs at X4Y10). A half-sine is not Hertz's force: with the same peak and duration it
/// carries `(2/π) / (1.6/2.9433) = 1.17 ×` the Hertz impulse `2μu`, and rises linearly where
/// Hertz's rises as `t^{3/2}`; hence higher and earlier, and a tolerance, not round-off. (The
/// striker's own force played back matches to 1e-3: the next test.)
#[test]
fn half_sine_of_the_striker_collision_drives_the_same_first_pulse() {
    let dir = tempfile::tempdir().unwrap();
    let run_line = "integrator = \"verlet\"\nt_end = 1.5e-4";
    let striker = scene_in(dir.path(), "striker_velocity = 0.73", run_line);
    let steel = striker.sphere;
    let m = Body::sphere(R, steel).unwrap().mass;
    let cos = 3f64.sqrt() / 2.0;
    let m_eff = m / (2.0 * cos * cos);
    let mu = m_eff * m / (m_eff + m);
    let k = hertz_k_equal(&steel);
    let u = 0.73 * cos;
    let d_max = (5.0 * mu * u * u / (4.0 * k)).powf(0.4);
    let f_peak = 2.0 * cos * k * d_max.powf(1.5);
    let t_c = 2.9433 * d_max / u;
    let n = 200;
    let mut csv = String::from("t [us],F [N]\n");
    for i in 0..=n {
        let t = t_c * i as f64 / n as f64;
        let f = f_peak * (std::f64::consts::PI * i as f64 / n as f64).sin();
        csv.push_str(&format!("{},{}\n", t * 1e6, f.max(0.0)));
    }
    std::fs::write(dir.path().join("half-sine.csv"), &csv).unwrap();
    let forced = scene_in(
        dir.path(),
        "kind = \"force-history\"\nfile = \"half-sine.csv\"",
        run_line,
    );
    let (a, _) = run_assembled(&striker, assemble(&striker).unwrap(), None, None).unwrap();
    let (b, _) = run_assembled(&forced, assemble(&forced).unwrap(), None, None).unwrap();
    for (k, name) in ["X2Y10", "X4Y10"].iter().enumerate() {
        let (pa, pb) = (a.pulses[k].unwrap(), b.pulses[k].unwrap());
        let ratio = pb.peak / pa.peak;
        let dt_arr = pb.arrival_time - pa.arrival_time;
        eprintln!(
            "{name}: striker {:.4e} m/s2 at {:.2} us, force {:.4e} at {:.2} us: ratio {ratio:.4}, d_arrival {:.3} us",
            pa.peak,
            pa.arrival_time * 1e6,
            pb.peak,
            pb.arrival_time * 1e6,
            dt_arr * 1e6
        );
        assert!((1.0..1.12).contains(&ratio), "{name}: peak ratio {ratio}");
        assert!(
            (-3e-6..0.0).contains(&dt_arr),
            "{name}: arrival differs by {dt_arr} s"
        );
    }
}

/// Bad records and excitations: exit 2, one line naming the file or field, the value and what
/// is allowed; nothing written.
#[test]
fn bad_records_are_refused_and_nothing_is_written() {
    let cases: [(&str, Option<&str>, &str); 9] = [
        ("t [us],F [N]\n0,0\n2,5\n2,3\n", None, "strictly increasing"),
        ("t [us],F [N]\n0,0\n1,NaN\n2,0\n", None, "a finite number"),
        ("t [us],F [N]\n0,1\n", None, "at least two rows"),
        ("t [us]\n0\n1\n", None, "two columns"),
        ("t [us],F [N]\n0,1\n1\n", None, "two values"),
        ("t [min],F [N]\n0,0\n1,1\n", None, "t [s], t [ms], t [us]"),
        ("t [us],F [lbf]\n0,0\n1,1\n", None, "F [N], F [kN]"),
        ("", Some("missing.csv"), "a readable CSV"),
        (
            "t [us],F [N]\n0,0\n1,1\n",
            Some("striker_velocity = 1.0"),
            "there is no striker",
        ),
    ];
    for (csv, special, allowed) in cases {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("f.csv"), csv).unwrap();
        let excitation = match special {
            Some(f) if f.ends_with(".csv") => format!("kind = \"force-history\"\nfile = \"{f}\""),
            Some(extra) => format!("kind = \"force-history\"\nfile = \"f.csv\"\n{extra}"),
            None => "kind = \"force-history\"\nfile = \"f.csv\"".to_string(),
        };
        let text = format!(
            "name = \"fh\"\n[lattice]\nsphere_material = \"steel\"\nnx = 4\nny = 4\n[excitation]\n{excitation}\n[run]\nt_end = 1e-6\n"
        );
        std::fs::write(dir.path().join("scene.toml"), text).unwrap();
        let out = dir.path().join("out");
        let o = common::gc(
            &[
                "run",
                "scene.toml",
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
            dir.path(),
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{csv:?}: {err}");
        assert!(err.contains(allowed), "{csv:?}: {err}");
        assert!(
            err.contains("f.csv") || err.contains("excitation"),
            "{csv:?}: names neither the file nor the field: {err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{csv:?}: {err}");
        assert!(!out.exists(), "{csv:?}: wrote {}", out.display());
    }
}

/// `summary.json` states the record: kind, file, hash, peak, duration, impulse; the energy
/// check is stated as not applicable, never a 0 or a false "unstable".
#[test]
fn summary_states_the_record() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("f.csv"),
        "# a triangle\nt [ms],F [kN]\n0,0\n0.01,0.2\n0.02,0\n",
    )
    .unwrap();
    let text = "name = \"fh\"\n[lattice]\nsphere_material = \"steel\"\nnx = 6\nny = 6\n[excitation]\nkind = \"force-history\"\n\
                file = \"f.csv\"\n[run]\nt_end = 5e-5\n[sensors]\npaper = false\nextra = [\"X3Y3\"]\n\
                [output]\nfigures = false\n";
    std::fs::write(dir.path().join("scene.toml"), text).unwrap();
    let out = dir.path().join("out");
    let o = common::gc(
        &[
            "run",
            "scene.toml",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = common::read_json(&out.join("summary.json"));
    let e = &j["excitation"];
    assert_eq!(e["kind"], "force-history");
    assert!(e["file"].as_str().unwrap().ends_with("f.csv"));
    assert_eq!(e["hash"]["fnv1a64"].as_str().unwrap().len(), 16);
    assert!((e["peak_force_n"].as_f64().unwrap() - 200.0).abs() < 1e-9);
    assert!((e["duration_s"].as_f64().unwrap() - 2e-5).abs() < 1e-18);
    assert!((e["impulse_n_s"].as_f64().unwrap() - 2e-3).abs() < 1e-15);
    assert!(j["energy_error"].is_null());
    assert!(
        j["energy_check"]
            .as_str()
            .unwrap()
            .starts_with("not applicable")
    );
}

/// Records the x force on one particle at every step, s and N.
struct ForceOn {
    particle: usize,
    dt: f64,
    rows: Vec<(f64, f64)>,
}

impl Observer for ForceOn {
    fn wants(&self, _: u64) -> bool {
        true
    }
    fn observe(&mut self, step: u64, _: &State, f: &[Vec2], _: &ForceModel) {
        self.rows.push((step as f64 * self.dt, f[self.particle].x));
    }
}

/// The striker's own force on the crystal, recorded at every step of a striker run and played
/// back as a force history on the same step grid, drives the same first pulse at X2Y10 and
/// X4Y10: peak |a| within 1e-3 (measured 2.5e-5, 4.6e-5), arrival within 0.01 µs (a tenth of
/// the step; measured 1e-4 µs) (the split along the striker's contact
/// normals is then the striker's own, up to the struck spheres' small sideways motion).
#[test]
fn the_striker_force_played_back_drives_the_same_pulse() {
    let dir = tempfile::tempdir().unwrap();
    let dt = 1e-7;
    let run_line = format!("integrator = \"verlet\"\ndt = {dt}\nt_end = 1.5e-4");
    let striker = scene_in(dir.path(), "striker_velocity = 0.73", &run_line);
    let a = assemble(&striker).unwrap();
    let mut rec = ForceOn {
        particle: a.striker.unwrap(),
        dt,
        rows: Vec::new(),
    };
    let mut sim =
        Simulation::new(a.state.clone(), a.model.clone(), VelocityVerlet::new(), dt).unwrap();
    sim.run(1500, &mut rec).unwrap();
    let mut csv = String::from("t [s],F [N]\n");
    for (t, f) in &rec.rows {
        // The force on the crystal is minus the force on the striker.
        csv.push_str(&format!("{t:e},{:e}\n", -f));
    }
    std::fs::write(dir.path().join("striker.csv"), &csv).unwrap();
    let forced = scene_in(
        dir.path(),
        "kind = \"force-history\"\nfile = \"striker.csv\"",
        &run_line,
    );
    let (ra, _) = run_assembled(&striker, assemble(&striker).unwrap(), None, None).unwrap();
    let (rb, _) = run_assembled(&forced, assemble(&forced).unwrap(), None, None).unwrap();
    for (k, name) in ["X2Y10", "X4Y10"].iter().enumerate() {
        let (pa, pb) = (ra.pulses[k].unwrap(), rb.pulses[k].unwrap());
        let ratio = pb.peak / pa.peak;
        let d = pb.arrival_time - pa.arrival_time;
        eprintln!(
            "{name}: played back / striker peak {ratio:.6}, d_arrival {:.4} us",
            d * 1e6
        );
        assert!((ratio - 1.0).abs() < 1e-3, "{name}: peak ratio {ratio}");
        assert!(d.abs() < 1e-8, "{name}: arrival differs by {d} s");
    }
}

/// An ensemble's settled members are struck by a striker: a force history is refused there
/// (exit 2, the field named, nothing written), not run as something else.
#[test]
fn ensemble_refuses_a_force_history() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("f.csv"),
        "t [us],F [N]\n0,0\n20,150\n40,0\n",
    )
    .unwrap();
    let text = "name = \"fh\"\n[lattice]\nsphere_material = \"steel\"\ncylinder_material = \"steel\"\n\
                [excitation]\nkind = \"force-history\"\nfile = \"f.csv\"\n[disorder]\ncount = 2\n";
    std::fs::write(dir.path().join("scene.toml"), text).unwrap();
    let out = dir.path().join("e");
    let o = common::gc(
        &[
            "ensemble",
            "--scene",
            "scene.toml",
            "--mode",
            "mr-si",
            "--count",
            "2",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        dir.path(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("excitation.kind") && err.contains("force-history"),
        "{err}"
    );
    assert!(!out.exists());
}

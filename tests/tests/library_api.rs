//! The library's time-step and leading-pulse APIs against the `granular-crystal` code they are to
//! replace (the same bits, so that the application can delegate to them), and the new run
//! controls and the triangular lattice's grid path against the existing ones.
use dem_contacts::{Hertz, HertzSphereSphere, TensionCutoff, hertz_impact, k_sphere_sphere};
use dem_core::{
    Body, DemError, ForceEval, ForceModel, Lattice, Material, ParticleRecorder, Simulation, State,
    StepRule, StopReason, SystemBuilder, TimeScales, Vec2,
};
use dem_integrators::VelocityVerlet;
use dem_lattices::Hexagonal;
use granular_crystal::model::assemble::{
    Assembled, BoxWalls, ContactScale, assemble, assemble_with,
};
use granular_crystal::model::disorder::DisorderSpec;
use granular_crystal::model::extended::ExtendedScene;
use granular_crystal::model::realization::realize;
use granular_crystal::model::scene::{Resolved, SYSTEMS, Scene};
use granular_crystal::model::timestep;
use granular_crystal::run::extended::assemble_extended;

/// A small deterministic generator (xorshift), uniform in [0, 1).
fn uniform(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

fn bits(t: &TimeScales) -> [u64; 3] {
    [t.omega_max, t.t_contact_min, t.dt].map(f64::to_bits)
}

fn old_bits(t: &timestep::TimeScales) -> [u64; 3] {
    [t.omega_max, t.t_contact_min, t.dt].map(f64::to_bits)
}

/// `auto_dt` rebuilt from the library: the rule over each contact's `hertz_impact`.
fn from_scales(scales: &[ContactScale], v: f64) -> TimeScales {
    StepRule::DEFAULT
        .apply(scales.iter().map(|c| hertz_impact(c.k, c.mu, v)))
        .unwrap()
}

fn masses(bodies: &[Body]) -> Vec<f64> {
    bodies.iter().map(|b| b.mass).collect()
}

fn resolved(system: &str, disorder: bool) -> Resolved {
    let mut s = Scene::for_system(system).unwrap();
    if disorder {
        s.disorder = Some(DisorderSpec::default());
    }
    s.resolve().unwrap()
}

/// Both library routes against `timestep::auto_dt` on one assembled crystal.
fn check_crystal(label: &str, a: &Assembled, v: f64) {
    let old = timestep::auto_dt(&a.scales, v);
    assert_eq!(
        bits(&from_scales(&a.scales, v)),
        old_bits(&old),
        "{label}: hertz_impact + StepRule::apply"
    );
    let model = a.model.time_scales(&masses(&a.bodies), v).unwrap();
    assert_eq!(
        bits(&model),
        old_bits(&old),
        "{label}: ForceModel::time_scales"
    );
}

/// Every crystal the application assembles (the four systems; free, in the three-wall box and in
/// the closed box; ideal and a weakly disordered realization), the extended crystal (a
/// `GridContacts` term) and 2000 random contact sets: the library's step is `auto_dt`'s, to the
/// bit, by both routes (the rule over `hertz_impact` of the application's `ContactScale`s, and
/// straight from the assembled model and the bodies' masses).
#[test]
fn automatic_step_is_granular_crystals_to_the_bit() {
    for (system, _, _) in SYSTEMS {
        for disorder in [false, true] {
            let r = resolved(system, disorder);
            let v = r.striker_velocity;
            let real = realize(&r, 3).unwrap();
            for (walls, name) in [(None, "free"), (Some(false), "box"), (Some(true), "closed")] {
                let walls = walls.map(|struck_wall| BoxWalls {
                    material: r.sphere,
                    gap: 1e-5,
                    struck_wall,
                });
                let a = assemble_with(&r, &real, walls).unwrap();
                check_crystal(&format!("{system} {name} disorder={disorder}"), &a, v);
            }
        }
        let a = assemble(&resolved(system, false)).unwrap();
        check_crystal(system, &a, 0.37);
        let ext = assemble_extended(&ExtendedScene::for_system(system, 12).unwrap()).unwrap();
        let speed = ExtendedScene::for_system(system, 12).unwrap().speed;
        let lib = ext
            .model
            .time_scales(&masses(&ext.active.bodies), speed)
            .unwrap();
        assert_eq!(lib.dt.to_bits(), ext.auto_dt.to_bits(), "extended {system}");
    }
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    for _ in 0..2000 {
        let n = 1 + (uniform(&mut seed) * 6.0) as usize;
        let scales: Vec<ContactScale> = (0..n)
            .map(|_| ContactScale {
                k: 10f64.powf(7.0 + 4.0 * uniform(&mut seed)),
                mu: 10f64.powf(-4.0 + 3.0 * uniform(&mut seed)),
            })
            .collect();
        let v = 10f64.powf(-2.0 + 3.0 * uniform(&mut seed));
        assert_eq!(
            bits(&from_scales(&scales, v)),
            old_bits(&timestep::auto_dt(&scales, v)),
            "{scales:?} at {v}"
        );
    }
}

/// The chain: the application feeds `auto_dt` the reduced mass as `0.5·m`, the library's
/// [`dem_core::reduced_mass`] is `m·m/(m + m)`, which may round differently; the rule over
/// `hertz_impact(k, 0.5·m, v)` is the same bits, and the model's route agrees to 4 ulps.
#[test]
fn chain_step_from_the_library() {
    let steel = Material::new(8000.0, 193e9, 0.30).unwrap();
    let r = 9.525e-3;
    let body = Body::sphere(r, steel).unwrap();
    let mut b = SystemBuilder::new();
    for i in 0..20 {
        b.add_particle(body, Vec2::new((2 * i) as f64 * r, 0.0), Vec2::zeros(), 0)
            .unwrap();
    }
    let pairs: Vec<[usize; 2]> = (1..20).map(|i| [i - 1, i]).collect();
    b.add_contacts(TensionCutoff(HertzSphereSphere), &pairs)
        .unwrap();
    let k = k_sphere_sphere(steel.effective_modulus(&steel), r, r);
    for v in [0.1, 0.73, 1.0, 3.3] {
        let old = timestep::auto_dt(
            &[ContactScale {
                k,
                mu: 0.5 * body.mass,
            }],
            v,
        );
        let lib = StepRule::DEFAULT
            .apply([hertz_impact(k, 0.5 * body.mass, v)])
            .unwrap();
        assert_eq!(bits(&lib), old_bits(&old));
        let model = b.time_scales(v).unwrap();
        assert!(
            (model.dt.to_bits() as i64 - old.dt.to_bits() as i64).abs() <= 4,
            "{model:?} vs {old:?}"
        );
    }
}

/// A term whose law gives no collision scale makes the automatic step fail (it is not left
/// out), and so does a model with no contacts or a non-positive speed.
#[test]
fn automatic_step_refuses_what_it_cannot_see() {
    let steel = Material::new(8000.0, 193e9, 0.30).unwrap();
    let mut b = SystemBuilder::new();
    let p = b
        .add_particle(
            Body::sphere(0.01, steel).unwrap(),
            Vec2::zeros(),
            Vec2::zeros(),
            0,
        )
        .unwrap();
    let q = b
        .add_particle(
            Body::sphere(0.01, steel).unwrap(),
            Vec2::new(0.02, 0.0),
            Vec2::zeros(),
            0,
        )
        .unwrap();
    assert!(matches!(
        b.time_scales(1.0),
        Err(DemError::InvalidParameter { .. })
    ));
    let law = outside_lattice::PowerLaw::new(4.0 / 3.0, 1.5).unwrap();
    b.add_contacts(law, &[[p, q]]).unwrap();
    let err = b.time_scales(1.0).unwrap_err();
    assert!(matches!(err, DemError::NoTimeScale { .. }), "{err}");
    assert!(err.to_string().contains("impact time scale"), "{err}");
    let mut c = SystemBuilder::new();
    for x in [0.0, 0.02] {
        c.add_particle(
            Body::sphere(0.01, steel).unwrap(),
            Vec2::new(x, 0.0),
            Vec2::zeros(),
            0,
        )
        .unwrap();
    }
    c.add_contacts(TensionCutoff(Hertz), &[[0, 1]]).unwrap();
    assert!(c.time_scales(0.0).is_err() && c.time_scales(f64::NAN).is_err());
    assert!(c.time_scales(1.0).is_ok());
    // The f32 displacement form keeps no f64 constants: it refuses too (take the step first).
    let sites = c.positions().to_vec();
    let list = dem_core::ContactList::new(TensionCutoff(Hertz), c.bodies(), &[[0, 1]]).unwrap();
    let mut d = SystemBuilder::new();
    for &x in &sites {
        d.add_particle(Body::sphere(0.01, steel).unwrap(), x, Vec2::zeros(), 0)
            .unwrap();
    }
    d.add_term(Box::new(
        dem_contacts::DisplacementContacts::new(&list, &sites).unwrap(),
    ));
    assert!(matches!(
        d.time_scales(1.0),
        Err(DemError::NoTimeScale { .. })
    ));
}

/// Steel spheres on `hex` with Hertz contacts (tension cut-off): through the lattice's grid
/// path, or as a contact list over the same pairs.
fn steel_hex(hex: &Hexagonal, grid: bool) -> SystemBuilder {
    let steel = Material::new(8000.0, 193e9, 0.3).unwrap();
    let mut b = SystemBuilder::new();
    let offset = b
        .add_lattice(hex, Vec2::zeros(), |_, s| Body::sphere(s.radius, steel))
        .unwrap();
    if grid {
        b.add_lattice_contacts(TensionCutoff(Hertz), hex, offset)
            .unwrap();
    } else {
        b.add_contacts(TensionCutoff(Hertz), &hex.contacts())
            .unwrap();
    }
    b
}

/// A kicked row of a small triangular packing, through the grid path or a contact list.
fn kicked_hex(grid: bool) -> (State, ForceModel, f64) {
    let hex = Hexagonal::new(9, 8, 9.525e-3);
    let mut b = steel_hex(&hex, grid);
    if grid {
        assert!(
            b.clone()
                .build()
                .1
                .find::<dem_core::GridContacts<TensionCutoff<Hertz>>>()
                .is_some()
        );
    }
    b.set_velocity(hex.site_index(0, 4).unwrap(), Vec2::new(1.0, 0.0))
        .unwrap();
    // Every second site of row 2 moves too (so that oblique contacts open and close).
    for i in (0..9).step_by(2) {
        b.set_velocity(hex.site_index(i, 2).unwrap(), Vec2::new(0.0, 0.3))
            .unwrap();
    }
    let dt = b.time_scales(1.0).unwrap().dt;
    let (s, m) = b.build();
    (s, m, dt)
}

/// The triangular packing's grid path (`Hexagonal::grid`, one block per row) against the
/// contact list over the same pairs: the same automatic step to the bit, the same trajectories
/// over 400 steps to 1e-12 of the lattice's scale (they differ only in the order of each
/// particle's force sum), and the same energy.
#[test]
fn hexagonal_grid_path_matches_the_contact_list() {
    let (sg, mg, dtg) = kicked_hex(true);
    let (sl, ml, dtl) = kicked_hex(false);
    assert_eq!(dtg.to_bits(), dtl.to_bits());
    let (eg0, el0) = (mg.total_energy(&sg), ml.total_energy(&sl));
    let mut fg = vec![Vec2::zeros(); sg.len()];
    let mut fl = vec![Vec2::zeros(); sl.len()];
    let mut a = Simulation::new(sg, mg, VelocityVerlet::new(), dtg).unwrap();
    let mut b = Simulation::new(sl, ml, VelocityVerlet::new(), dtl).unwrap();
    a.run(400, &mut ()).unwrap();
    b.run(400, &mut ()).unwrap();
    let scale = 9.525e-3;
    for (p, q) in a.state().pos().iter().zip(b.state().pos()) {
        assert!((p - q).norm() < 1e-12 * scale, "{p} vs {q}");
    }
    assert!((a.energy() - b.energy()).abs() < 1e-12 * eg0);
    assert!((eg0 - el0).abs() <= 1e-15 * eg0);
    a.model()
        .eval_forces(0.0, a.state().pos(), a.state().vel(), &mut fg);
    b.model()
        .eval_forces(0.0, b.state().pos(), b.state().vel(), &mut fl);
    let fmax = fl.iter().map(|f| f.norm()).fold(0.0, f64::max);
    assert!(fmax > 0.0);
    for (f, g) in fg.iter().zip(&fl) {
        assert!((f - g).norm() <= 1e-12 * fmax, "{f} vs {g}");
    }
}

/// `run_until_condition` takes the very steps of `run` (the same bits), stops at the first
/// state the condition accepts (the initial one included), and reports a step limit otherwise;
/// the recorder holds the state of every step it was asked for.
#[test]
fn run_until_condition_is_run_with_a_stop() {
    let (s, m, dt) = kicked_hex(true);
    let target = Hexagonal::new(9, 8, 9.525e-3).site_index(4, 4).unwrap();
    let mut plain = Simulation::new(s.clone(), m.clone(), VelocityVerlet::new(), dt).unwrap();
    let mut stopped = Simulation::new(s.clone(), m.clone(), VelocityVerlet::new(), dt).unwrap();
    let mut rec = ParticleRecorder::new(vec![target, 0], 3).unwrap();
    // Stop when the pulse has reached the target: its speed passes 1 mm/s.
    let end = stopped
        .run_until_condition(100_000, &mut rec, |state, _| {
            state.vel()[target].norm() > 1e-3
        })
        .unwrap();
    assert_eq!(end.reason, StopReason::Condition);
    let n = end.stats.steps;
    assert!(n > 10, "{n} steps");
    plain.run(n, &mut ()).unwrap();
    for (p, q) in plain.state().pos().iter().zip(stopped.state().pos()) {
        assert_eq!(
            (p.x.to_bits(), p.y.to_bits()),
            (q.x.to_bits(), q.y.to_bits())
        );
    }
    for (p, q) in plain.state().vel().iter().zip(stopped.state().vel()) {
        assert_eq!(
            (p.x.to_bits(), p.y.to_bits()),
            (q.x.to_bits(), q.y.to_bits())
        );
    }
    // The step before, the target was still below the threshold.
    let mut before = Simulation::new(s.clone(), m.clone(), VelocityVerlet::new(), dt).unwrap();
    before.run(n - 1, &mut ()).unwrap();
    assert!(before.state().vel()[target].norm() <= 1e-3);
    // Records every third step, the initial state included, with the state's values.
    assert_eq!(rec.records() as u64, n / 3 + 1);
    assert!(rec.steps().iter().all(|s| s % 3 == 0));
    let last = rec.records() - 1;
    let mut check = Simulation::new(s.clone(), m.clone(), VelocityVerlet::new(), dt).unwrap();
    check.run(rec.steps()[last], &mut ()).unwrap();
    assert_eq!(rec.position(last, 0), check.state().pos()[target]);
    assert_eq!(rec.velocity(last, 1), check.state().vel()[0]);
    assert_eq!(rec.times()[last], check.state().time());
    // Already true at the start: no step. Never true: the limit.
    let mut idle = Simulation::new(s.clone(), m.clone(), VelocityVerlet::new(), dt).unwrap();
    let e = idle.run_until_condition(10, &mut (), |_, _| true).unwrap();
    assert_eq!((e.reason, e.stats.steps), (StopReason::Condition, 0));
    let e = idle.run_until_condition(10, &mut (), |_, _| false).unwrap();
    assert_eq!((e.reason, e.stats.steps), (StopReason::StepLimit, 10));
}

/// With disordered radii every bond has its own `k` and reduced mass: the grid term's
/// collisions are the contact list's (the same step to the bit), and at a step of their own
/// (a sphere 1 % larger is stiffer and heavier) differ from the nominal lattice's.
#[test]
fn grid_time_scales_follow_each_bond() {
    let steel = Material::new(8000.0, 193e9, 0.3).unwrap();
    let hex = Hexagonal::new(7, 6, 9.525e-3);
    let mut seed = 0x5851_f42d_4c95_7f2du64;
    let radii: Vec<f64> = (0..hex.n_sites())
        .map(|_| 9.525e-3 * (1.0 + 0.01 * (uniform(&mut seed) - 0.5)))
        .collect();
    let build = |grid: bool, radii: &[f64]| {
        let mut b = SystemBuilder::new();
        let off = b
            .add_lattice(&hex, Vec2::zeros(), |s, _| Body::sphere(radii[s], steel))
            .unwrap();
        if grid {
            b.add_lattice_contacts(TensionCutoff(Hertz), &hex, off)
                .unwrap();
        } else {
            b.add_contacts(TensionCutoff(Hertz), &hex.contacts())
                .unwrap();
        }
        b.time_scales(0.8).unwrap()
    };
    let (g, l) = (build(true, &radii), build(false, &radii));
    assert_eq!(bits(&g), bits(&l));
    let nominal = build(true, &vec![9.525e-3; hex.n_sites()]);
    assert_ne!(bits(&g), bits(&nominal));
}

/// The model without its staged evaluation: velocity Verlet then runs its three passes.
struct Unstaged<'m>(&'m ForceModel);

impl ForceEval for Unstaged<'_> {
    fn eval_forces(&self, t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        self.0.eval_forces(t, pos, vel, out);
    }
}

/// A triangular packing large enough for the staged sweep (one block per row, one column each):
/// staged velocity Verlet steps are the three-pass steps bit for bit, on one thread and on two,
/// and follow the contact list's trajectory to 1e-12 of the lattice scale.
#[test]
fn staged_steps_on_the_hexagonal_grid() {
    use dem_core::Integrator;
    let hex = Hexagonal::new(50, 45, 4.76e-3);
    let mut seed = 0x1234_5678_9abc_def1u64;
    let jitter: Vec<(Vec2, Vec2)> = (0..hex.n_sites())
        .map(|_| {
            let mut u = || uniform(&mut seed) - 0.5;
            (Vec2::new(u(), u()) * 1e-8, Vec2::new(u(), u()) * 0.1)
        })
        .collect();
    let build = |grid: bool| {
        let (mut state, model) = steel_hex(&hex, grid).build();
        let (_, pos, vel, _) = state.kinematics_mut();
        for ((p, v), (dp, dv)) in pos.iter_mut().zip(vel.iter_mut()).zip(&jitter) {
            *p += dp;
            *v = *dv;
        }
        (state, model)
    };
    let (state, grid) = build(true);
    let (_, list) = build(false);
    assert!(state.len() >= dem_core::STAGED_MIN_PARTICLES);
    let steps = |model: &ForceModel, staged: bool, threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let (mut s, mut vv) = (state.clone(), VelocityVerlet::new());
                for _ in 0..30 {
                    if staged {
                        vv.step(model, &mut s, 2e-8);
                    } else {
                        vv.step(&Unstaged(model), &mut s, 2e-8);
                    }
                }
                s
            })
    };
    let state_bits = |s: &State| -> Vec<u64> {
        s.pos()
            .iter()
            .chain(s.vel())
            .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
            .collect()
    };
    let reference = steps(&grid, false, 1);
    assert_ne!(state_bits(&reference), state_bits(&state));
    for threads in [1, 2] {
        assert!(state_bits(&steps(&grid, true, threads)) == state_bits(&reference));
    }
    let by_list = steps(&list, false, 1);
    for (p, q) in reference.pos().iter().zip(by_list.pos()) {
        assert!((p - q).norm() < 1e-12 * 4.76e-3, "{p} vs {q}");
    }
    for (p, q) in reference.vel().iter().zip(by_list.vel()) {
        assert!((p - q).norm() < 1e-9, "{p} vs {q}");
    }
}

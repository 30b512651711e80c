//! In-process A/B timing of one force evaluation on the 100 × 100 steel–steel crystal: the
//! lattice's grid term against a contact list over the same pairs, at the initial state and after
//! a number of steps (`grid_probe [STEPS]`). For quick comparisons on a shared machine; the
//! criterion benches are the record.
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{ForceEval, Lattice, SystemBuilder, Vec2};
use dem_lattices::CenteredSquare;
use granular_crystal::model::extended::ExtendedScene;
use granular_crystal::run::extended::assemble_extended;
use std::time::Instant;

fn main() {
    let steps: u64 = std::env::args().nth(1).map_or(2500, |s| s.parse().unwrap());
    let scene = ExtendedScene::for_system("steel-steel", 100).unwrap();
    let sys = assemble_extended(&scene).unwrap();
    let mut sim = dem_core::Simulation::new(
        sys.state.clone(),
        sys.model.clone(),
        dem_integrators::VelocityVerlet::new(),
        1e-6,
    )
    .unwrap();
    sim.run(steps, &mut ()).unwrap();
    let pos = sim.state().pos().to_vec();
    let vel = sim.state().vel().to_vec();
    let lattice: CenteredSquare = scene.lattice();
    let mut b = SystemBuilder::new();
    for (i, body) in sys.active.bodies.iter().enumerate() {
        b.add_particle(*body, pos[i], vel[i], 0).unwrap();
    }
    b.add_contacts(TensionCutoff(Hertz), &lattice.contacts())
        .unwrap();
    let (_, list) = b.build();
    let grid = sys.model;
    let pairs = lattice.contacts();
    let touching = pairs
        .iter()
        .filter(|&&[a, b]| {
            let dc = sys.active.bodies[a].radius + sys.active.bodies[b].radius;
            (pos[b] - pos[a]).norm_squared() < dc * dc
        })
        .count();
    println!("{touching} of {} contacts touching", pairs.len());
    let mut out = vec![Vec2::zeros(); pos.len()];
    // The fastest of many short trials: on a loaded machine the minimum is what the code costs.
    let time = |m: &dem_core::ForceModel, out: &mut Vec<Vec2>| {
        (0..40)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..10 {
                    m.eval_forces(0.0, &pos, &vel, out);
                }
                t.elapsed().as_secs_f64() / 10.0 / pos.len() as f64 * 1e9
            })
            .fold(f64::INFINITY, f64::min)
    };
    for round in 0..5 {
        let g = time(&grid, &mut out);
        let l = time(&list, &mut out);
        println!("round {round}: grid {g:.2} ns/particle, list {l:.2} ns/particle");
    }
}

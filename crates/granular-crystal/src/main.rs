//! Demo: the 20 × 20 steel–steel centered-square crystal struck by a steel sphere.
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{Body, Lattice, Material, Simulation, SystemBuilder, Vec2};
use dem_integrators::VelocityVerlet;
use dem_lattices::{CYLINDER, CenteredSquare};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let steel = Material::new(8000.0, 193e9, 0.30)?;
    let r = 19.05e-3 / 2.0;
    let lattice = CenteredSquare::new(20, 20, r);
    let mut b = SystemBuilder::new();
    b.add_lattice(&lattice, Vec2::zeros(), |_, site| {
        if site.species == CYLINDER {
            Body::cylinder(site.radius, 2.0 * r, steel)
        } else {
            Body::sphere(site.radius, steel)
        }
    })?;
    let striker_pos = Vec2::new(-3f64.sqrt() * r, 19.0 * r);
    let striker = b.add_particle(
        Body::sphere(r, steel)?,
        striker_pos,
        Vec2::new(0.73, 0.0),
        0,
    )?;
    let mut pairs = lattice.contacts();
    pairs.push([striker, lattice.sphere_index(1, 10).unwrap()]);
    pairs.push([striker, lattice.sphere_index(1, 11).unwrap()]);
    b.add_contacts(TensionCutoff(Hertz), &pairs)?;
    let (state, model) = b.build();
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), 1e-7)?;
    let e0 = sim.energy();
    let p0 = sim.state().momentum();
    let stats = sim.run(2000, &mut ())?;
    println!(
        "steps {} t = {:.3e} s  E0 = {:.6e} J  E = {:.6e} J  max rel. energy error {:.2e}",
        stats.steps,
        sim.state().time(),
        e0,
        sim.energy(),
        stats.max_energy_error
    );
    println!(
        "momentum before {:?} after {:?}",
        p0,
        sim.state().momentum()
    );
    Ok(())
}

use crate::Vec2;
use serde::{Deserialize, Serialize};

/// Contacts grouped by the sorted species pair of their ends.
pub type ContactGroups = Vec<((u32, u32), Vec<[usize; 2]>)>;

/// One site of a lattice: where a particle sits, its nominal radius and which species it is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Site {
    /// Centre, m.
    pub position: Vec2,
    /// Nominal radius, m.
    pub radius: f64,
    /// Species id, an index into [`Lattice::species_names`].
    pub species: u32,
}

/// A geometry: sites and the candidate contacts between them (the pairs that can touch).
///
/// For a lattice the topology is known, so the force loop walks these fixed lists and never
/// searches for neighbours. Implement this in your own crate to add a geometry.
///
/// **Planar.** Sites are points of the plane ([`crate::Vec2`]) and the particles placed on them
/// are point masses with two translational degrees of freedom (no rotation, no third axis): the
/// framework models the 2D granular crystals of Leonard et al. 2012, spheres and cylinders whose
/// centres lie in one plane, struck in that plane, with normal (frictionless) contacts, where by
/// symmetry nothing leaves the plane and a contact without tangential force exerts no torque. A
/// 3D lattice (a simple cubic packing) cannot be written against this trait; a monolayer of
/// spheres is one, and so is a planar slice of a 3D packing if the motion stays in it.
pub trait Lattice {
    /// Names of the species, indexed by [`Site::species`].
    fn species_names(&self) -> Vec<String>;

    /// All sites.
    fn sites(&self) -> Vec<Site>;

    /// Candidate contacts as pairs of site indices, each unordered pair once.
    fn contacts(&self) -> Vec<[usize; 2]>;

    /// The lattice as blocks of particles and bond families ([`crate::GridStructure`]), when it
    /// is regular: its contacts are then exactly [`Lattice::contacts`] (as unordered pairs) and
    /// [`crate::SystemBuilder::add_lattice_contacts`] evaluates them with the column-by-column
    /// [`crate::GridContacts`] instead of a contact list. `None` (the default): not regular.
    fn grid(&self) -> Option<crate::GridStructure> {
        None
    }

    /// The lattice's repeating unit with its lattice vectors, at the lattice's own (touching)
    /// spacing, for band structures ([`crate::bloch`]); `None` (the default) for a lattice that
    /// has none (a finite cluster, a disordered packing).
    fn unit_cell(&self) -> Option<crate::bloch::UnitCell> {
        None
    }

    /// Candidate contacts grouped by the (sorted) species pair of their ends, e.g. to give
    /// sphere–sphere and sphere–cylinder contacts different laws.
    fn contacts_by_species(&self) -> ContactGroups {
        let sites = self.sites();
        let mut groups: ContactGroups = Vec::new();
        for pair in self.contacts() {
            let (a, b) = (sites[pair[0]].species, sites[pair[1]].species);
            let key = (a.min(b), a.max(b));
            match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, v)) => v.push(pair),
                None => groups.push((key, vec![pair])),
            }
        }
        groups
    }
}

use crate::{
    Body, Contact, ContactList, DemError, ForceModel, ForceTerm, GridContacts, GridStructure,
    Lattice, Material, NeighbourContacts, Result, Site, State, Vec2, Wall, WallList,
};
use std::collections::HashSet;

/// Assembles a system: particles (from lattices or one by one), contact lists (one per law),
/// walls and other force terms. Everything is validated here, so that the kernels stay infallible.
#[derive(Debug, Clone, Default)]
pub struct SystemBuilder {
    bodies: Vec<Body>,
    pos: Vec<Vec2>,
    vel: Vec<Vec2>,
    species: Vec<u32>,
    model: ForceModel,
    pairs_seen: TakenPairs,
    /// Species pairs a neighbour search covers (sorted keys), and the particle count it saw.
    searched: Vec<((u32, u32), usize)>,
}

fn check_vec(field: &'static str, index: usize, v: Vec2) -> Result<()> {
    if v.x.is_finite() && v.y.is_finite() {
        Ok(())
    } else {
        Err(DemError::NonFiniteVector {
            field,
            index,
            x: v.x,
            y: v.y,
        })
    }
}

impl SystemBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of particles so far.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// True when no particle was added.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// The bodies, indexed like the particles.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Positions so far.
    pub fn positions(&self) -> &[Vec2] {
        &self.pos
    }

    /// Adds one particle and returns its index.
    pub fn add_particle(
        &mut self,
        body: Body,
        position: Vec2,
        velocity: Vec2,
        species: u32,
    ) -> Result<usize> {
        body.validate()?;
        if matches!(body.shape, crate::Shape::Wall) {
            return Err(DemError::invalid(
                "particle.mass",
                body.mass,
                "a wall cannot be a particle; use add_walls",
            ));
        }
        let index = self.bodies.len();
        check_vec("position", index, position)?;
        check_vec("velocity", index, velocity)?;
        self.bodies.push(body);
        self.pos.push(position);
        self.vel.push(velocity);
        self.species.push(species);
        Ok(index)
    }

    /// Adds every site of `lattice` at rest, translated by `origin`, with the body `body_of(site)`
    /// (which may change the radius, e.g. for disorder). Returns the index of the first site:
    /// site `s` becomes particle `offset + s`.
    pub fn add_lattice<L: Lattice + ?Sized>(
        &mut self,
        lattice: &L,
        origin: Vec2,
        mut body_of: impl FnMut(usize, &Site) -> Result<Body>,
    ) -> Result<usize> {
        let offset = self.len();
        let sites = lattice.sites();
        // One allocation per array instead of a doubling series (a 10⁴-site lattice's bodies
        // were copied some fourteen times).
        self.bodies.reserve(sites.len());
        self.pos.reserve(sites.len());
        self.vel.reserve(sites.len());
        self.species.reserve(sites.len());
        for (s, site) in sites.iter().enumerate() {
            let body = body_of(s, site)?;
            self.add_particle(body, origin + site.position, Vec2::zeros(), site.species)?;
        }
        Ok(offset)
    }

    /// Sets the velocity of particle `index`.
    pub fn set_velocity(&mut self, index: usize, velocity: Vec2) -> Result<()> {
        let count = self.len();
        let v = self.vel.get_mut(index).ok_or(DemError::IndexOutOfRange {
            field: "velocity",
            index,
            count,
        })?;
        check_vec("velocity", index, velocity)?;
        *v = velocity;
        Ok(())
    }

    /// Adds a striker: `body` moving at `speed` (m/s) along `direction` onto particle `target`,
    /// touching it with zero overlap, so that time 0 is the moment of impact; its contact with
    /// `target` is listed with `law` (a contact list of its own). Returns the striker's index. The
    /// same as [`SystemBuilder::add_striker_with_gap`] with `gap = 0`.
    ///
    /// The striker sits at `x_target − n̂ d_c`, `n̂ = direction / |direction|` and `d_c` the law's
    /// contact distance ([`Contact::contact_distance`], the sum of radii unless the law says),
    /// with velocity `speed · n̂` and `target`'s species. It is refused
    /// ([`DemError::StrikerOverlap`]) where it would overlap another particle: it has no contact
    /// with any but `target`, and would pass through it silently.
    ///
    /// ```
    /// use dem_core::{Body, Contact, Material, SystemBuilder, Vec2};
    /// # #[derive(Debug, Clone, Copy)] struct Spring;
    /// # impl Contact for Spring {
    /// #     type Params = ();
    /// #     fn name(&self) -> &'static str { "spring" }
    /// #     fn pair_params(&self, _: &Body, _: &Body) -> dem_core::Result<()> { Ok(()) }
    /// #     fn force(&self, _: &(), d: f64) -> f64 { 1e6 * d }
    /// #     fn energy(&self, _: &(), d: f64) -> f64 { 0.5e6 * d * d }
    /// #     fn stiffness(&self, _: &(), _: f64) -> f64 { 1e6 }
    /// # }
    /// let steel = Material::new(8000.0, 193e9, 0.30)?;
    /// let mut b = SystemBuilder::new();
    /// let target = b.add_particle(Body::sphere(0.01, steel)?, Vec2::zeros(), Vec2::zeros(), 0)?;
    /// // A sphere of 5 mm coming from the left at 0.7 m/s.
    /// let s = b.add_striker(Body::sphere(0.005, steel)?, target, Vec2::new(1.0, 0.0), 0.7, Spring)?;
    /// assert_eq!(b.positions()[s], Vec2::new(-0.015, 0.0));
    /// # Ok::<(), dem_core::DemError>(())
    /// ```
    pub fn add_striker<C: Contact>(
        &mut self,
        body: Body,
        target: usize,
        direction: Vec2,
        speed: f64,
        law: C,
    ) -> Result<usize> {
        self.add_striker_with_gap(body, target, direction, speed, 0.0, law)
    }

    /// [`SystemBuilder::add_striker`] with the striker `gap` (m, ≥ 0) short of touching: it
    /// reaches `target` at `gap / speed`.
    pub fn add_striker_with_gap<C: Contact>(
        &mut self,
        body: Body,
        target: usize,
        direction: Vec2,
        speed: f64,
        gap: f64,
        law: C,
    ) -> Result<usize> {
        let count = self.len();
        if target >= count {
            return Err(DemError::IndexOutOfRange {
                field: "striker target",
                index: target,
                count,
            });
        }
        check_vec("striker direction", count, direction)?;
        let length = direction.norm();
        if !(length > 0.0 && length.is_finite()) {
            return Err(DemError::invalid(
                "striker direction length",
                length,
                "must be a finite, non-zero vector",
            ));
        }
        if !(speed.is_finite() && speed >= 0.0) {
            return Err(DemError::invalid(
                "striker speed",
                speed,
                "must be finite and >= 0 m/s (the direction says where it goes)",
            ));
        }
        if !(gap.is_finite() && gap >= 0.0) {
            return Err(DemError::invalid(
                "striker gap",
                gap,
                "must be finite and >= 0 m",
            ));
        }
        body.validate()?;
        let n = direction / length;
        let hit = self.bodies[target];
        // Asked before the particle is added, so that a refused pair leaves the builder as it was.
        law.pair_params(&body, &hit)?;
        let position = self.pos[target] - n * (law.contact_distance(&body, &hit) + gap);
        self.check_striker_clear(&body, position, target)?;
        let striker = self.add_particle(body, position, n * speed, self.species[target])?;
        self.add_contacts(law, &[[striker, target]])?;
        Ok(striker)
    }

    /// Refuses a striker at `position` that overlaps a particle other than `target` by more than
    /// rounding (a relative 10⁻¹², so that neighbours merely touching pass).
    fn check_striker_clear(&self, body: &Body, position: Vec2, target: usize) -> Result<()> {
        let overlap =
            |i: usize| body.radius + self.bodies[i].radius - (self.pos[i] - position).norm();
        let hit = (0..self.len())
            .filter(|&i| i != target)
            .find(|&i| overlap(i) > 1e-12 * (body.radius + self.bodies[i].radius));
        match hit {
            Some(particle) => Err(DemError::StrikerOverlap {
                particle,
                overlap: overlap(particle),
                target,
            }),
            None => Ok(()),
        }
    }

    /// Adds a contact list governed by `law`. Pairs are checked for range, self-contacts and
    /// duplicates, within this list and against every list added before.
    pub fn add_contacts<C: Contact>(&mut self, law: C, pairs: &[[usize; 2]]) -> Result<()> {
        self.add_contacts_with(law, pairs, |law, _, a, b| law.pair_params(a, b))
    }

    /// [`SystemBuilder::add_contacts`] with each contact's parameters from
    /// `params_of(law, c, a, b)` (`c` its index in `pairs`): see [`ContactList::with_params`].
    pub fn add_contacts_with<C: Contact>(
        &mut self,
        law: C,
        pairs: &[[usize; 2]],
        params_of: impl FnMut(&C, usize, &Body, &Body) -> Result<C::Params>,
    ) -> Result<()> {
        let list = ContactList::with_params(law, &self.bodies, pairs, params_of)?;
        self.refuse_searched(pairs)?;
        // Recorded only once the list is valid, so that a refused list leaves the builder as it
        // was.
        self.pairs_seen.record(pairs)?;
        self.model.push(Box::new(list));
        Ok(())
    }

    /// Adds the contacts of a regular lattice as one [`GridContacts`] term (column by column,
    /// vectorised, on several threads for large lattices).
    pub fn add_grid_contacts<C: Contact>(
        &mut self,
        law: C,
        structure: GridStructure,
    ) -> Result<()> {
        self.add_grid_contacts_with(law, structure, |law, a, b| law.pair_params(a, b))
    }

    /// [`SystemBuilder::add_grid_contacts`] with each bond's parameters from
    /// `params_of(law, a, b)`, a function of the two bodies: see [`GridContacts::with_params`].
    pub fn add_grid_contacts_with<C: Contact>(
        &mut self,
        law: C,
        structure: GridStructure,
        params_of: impl Fn(&C, &Body, &Body) -> Result<C::Params>,
    ) -> Result<()> {
        let pairs = structure.contacts();
        let term = GridContacts::with_params(law, &self.bodies, structure, params_of)?;
        self.refuse_searched(&pairs)?;
        self.pairs_seen.record(&pairs)?;
        self.model.push(Box::new(term));
        Ok(())
    }

    /// Adds the contacts of `lattice`, whose sites were added from particle `offset` on (what
    /// [`SystemBuilder::add_lattice`] returned), all with `law`: as a [`GridContacts`] term when
    /// the lattice is regular ([`Lattice::grid`]), else as a [`ContactList`].
    pub fn add_lattice_contacts<C: Contact, L: Lattice + ?Sized>(
        &mut self,
        law: C,
        lattice: &L,
        offset: usize,
    ) -> Result<()> {
        self.add_lattice_contacts_with(law, lattice, offset, |law, a, b| law.pair_params(a, b))
    }

    /// [`SystemBuilder::add_lattice_contacts`] with each contact's parameters from
    /// `params_of(law, a, b)`, a function of the two bodies (see
    /// [`GridContacts::with_params`]).
    pub fn add_lattice_contacts_with<C: Contact, L: Lattice + ?Sized>(
        &mut self,
        law: C,
        lattice: &L,
        offset: usize,
        params_of: impl Fn(&C, &Body, &Body) -> Result<C::Params>,
    ) -> Result<()> {
        match lattice.grid() {
            Some(mut grid) => {
                grid.blocks.iter_mut().for_each(|b| b.base += offset);
                self.add_grid_contacts_with(law, grid, params_of)
            }
            None => {
                let pairs: Vec<[usize; 2]> = lattice
                    .contacts()
                    .iter()
                    .map(|&[a, b]| [a + offset, b + offset])
                    .collect();
                self.add_contacts_with(law, &pairs, |law, _, a, b| params_of(law, a, b))
            }
        }
    }

    /// Adds a neighbour search ([`NeighbourContacts`]) over every particle added so far: the
    /// pairs whose species pair is in `species_pairs` (unordered) touch through `law` whenever
    /// they overlap, found by a cell list with a Verlet skin of `skin` m. Add it after the
    /// particles; a pair of species already searched, or already listed by a contact list, is
    /// refused ([`DemError::DuplicateContact`]), so that no pair is counted twice.
    ///
    /// ```
    /// use dem_core::{Body, Contact, Material, Result, SystemBuilder, Vec2};
    /// # #[derive(Debug, Clone)] struct Cut;
    /// # impl Contact for Cut {
    /// #     type Params = ();
    /// #     fn name(&self) -> &'static str { "cut" }
    /// #     fn pair_params(&self, _: &Body, _: &Body) -> Result<()> { Ok(()) }
    /// #     fn force(&self, _: &(), o: f64) -> f64 { 1e9 * o.max(0.0) }
    /// #     fn energy(&self, _: &(), o: f64) -> f64 { 0.5e9 * o.max(0.0).powi(2) }
    /// #     fn stiffness(&self, _: &(), o: f64) -> f64 { if o > 0.0 { 1e9 } else { 0.0 } }
    /// #     fn compressive_only(&self) -> bool { true }
    /// # }
    /// let steel = Material::new(8000.0, 193e9, 0.30)?;
    /// let mut b = SystemBuilder::new();
    /// let ball = Body::sphere(0.005, steel)?;
    /// for i in 0..10 {
    ///     b.add_particle(ball, Vec2::new(0.011 * i as f64, 0.0), Vec2::zeros(), 0)?;
    /// }
    /// // Every sphere against every other, a skin of a tenth of a diameter (`Cut` stands for a
    /// // law of dem-contacts such as `TensionCutoff<HertzSphereSphere>`).
    /// b.add_neighbour_contacts(Cut, &[(0, 0)], 0.001)?;
    /// # Ok::<(), dem_core::DemError>(())
    /// ```
    pub fn add_neighbour_contacts<C: Contact>(
        &mut self,
        law: C,
        species_pairs: &[(u32, u32)],
        skin: f64,
    ) -> Result<()> {
        let term = NeighbourContacts::new(law, &self.bodies, &self.species, species_pairs, skin)?;
        for &k in term.species_pairs() {
            if self.searched.iter().any(|&(s, _)| s == k) {
                return Err(DemError::invalid(
                    format!("neighbour search of species pair ({}, {})", k.0, k.1),
                    f64::from(k.0),
                    "that species pair is searched already",
                ));
            }
        }
        let n = self.len();
        let covered = |a: usize, b: usize| {
            let k = (
                self.species[a].min(self.species[b]),
                self.species[a].max(self.species[b]),
            );
            term.species_pairs().binary_search(&k).is_ok()
        };
        if let Some(&(a, b)) = self.pairs_seen.0.iter().find(|&&(a, b)| covered(a, b)) {
            return Err(DemError::DuplicateContact { a, b });
        }
        self.searched
            .extend(term.species_pairs().iter().map(|&k| (k, n)));
        self.model.push(Box::new(term));
        Ok(())
    }

    /// Refuses listed pairs that a neighbour search added before covers.
    fn refuse_searched(&self, pairs: &[[usize; 2]]) -> Result<()> {
        if self.searched.is_empty() {
            return Ok(());
        }
        for &[a, b] in pairs {
            let k = (
                self.species[a].min(self.species[b]),
                self.species[a].max(self.species[b]),
            );
            if (self.searched.iter()).any(|&(s, n)| s == k && a < n && b < n) {
                return Err(DemError::DuplicateContact { a, b });
            }
        }
        Ok(())
    }

    /// Adds fixed walls of `wall_material`, each acting on every particle in `particles` through `law`.
    pub fn add_walls<C: Contact>(
        &mut self,
        law: C,
        walls: Vec<Wall>,
        wall_material: Material,
        particles: &[usize],
    ) -> Result<()> {
        let wall = Body::wall(wall_material)?;
        let list = WallList::new(law, &self.bodies, walls, &wall, particles)?;
        self.model.push(Box::new(list));
        Ok(())
    }

    /// Adds any other force term (a body force, a damping, a user's own term).
    pub fn add_term(&mut self, term: Box<dyn ForceTerm>) {
        self.model.push(term);
    }

    /// Masses of all particles so far, kg (for body forces and damping).
    pub fn masses(&self) -> Vec<f64> {
        self.bodies.iter().map(|b| b.mass).collect()
    }

    /// The automatic time step of the system so far hit at `speed` (m/s): every contact's
    /// binary collision by [`crate::StepRule::DEFAULT`], with these bodies' masses (see
    /// [`crate::StepRule::time_scales`]). Call it before [`SystemBuilder::build`], or keep
    /// [`SystemBuilder::masses`] for [`ForceModel::time_scales`] after it.
    pub fn time_scales(&self, speed: f64) -> Result<crate::TimeScales> {
        self.model.time_scales(&self.masses(), speed)
    }

    /// Finishes: the state (at time 0) and the force model.
    pub fn build(self) -> (State, ForceModel) {
        let state = State {
            time: 0.0,
            inv_mass: self.bodies.iter().map(|b| 1.0 / b.mass).collect(),
            radius: self.bodies.iter().map(|b| b.radius).collect(),
            species: self.species,
            pos: self.pos,
            vel: self.vel,
        };
        (state, self.model)
    }
}

/// The contact pairs taken so far, as sorted `(min, max)` keys.
///
/// Sorted, not hashed: the extended run rebuilds its window's system about ten times, each time
/// checking 10⁴–10⁵ pairs, and the SipHash sets this replaced were 6 % of that whole run; a
/// lattice's pairs come in a few ascending runs, which a merge sort joins in near-linear time.
#[derive(Debug, Clone, Default)]
struct TakenPairs(Vec<(usize, usize)>);

impl TakenPairs {
    fn key(&[a, b]: &[usize; 2]) -> (usize, usize) {
        (a.min(b), a.max(b))
    }

    /// Records `pairs`, or refuses them all when one is taken already or repeats an earlier
    /// one: the error names the first such pair, in the order of `pairs`.
    fn record(&mut self, pairs: &[[usize; 2]]) -> Result<()> {
        let mut fresh: Vec<(usize, usize)> = pairs.iter().map(Self::key).collect();
        // A stable sort: it merges the ascending runs a lattice's pairs come in (one per bond
        // family), where an unstable one sorts from scratch.
        fresh.sort();
        let repeated = fresh.windows(2).any(|w| w[0] == w[1]);
        if repeated || fresh.iter().any(|k| self.contains(k)) {
            return Err(self.first_duplicate(pairs));
        }
        if self.0.is_empty() {
            self.0 = fresh;
        } else {
            self.0.extend(fresh);
            self.0.sort_unstable();
        }
        Ok(())
    }

    fn contains(&self, key: &(usize, usize)) -> bool {
        self.0.binary_search(key).is_ok()
    }

    /// The error for the first pair of `pairs` that is taken or repeated (only called when one
    /// is).
    fn first_duplicate(&self, pairs: &[[usize; 2]]) -> DemError {
        let mut within = HashSet::with_capacity(pairs.len());
        let first = pairs.iter().find(|p| {
            let k = Self::key(p);
            self.contains(&k) || !within.insert(k)
        });
        let &[a, b] = first.unwrap_or(&[usize::MAX, usize::MAX]);
        DemError::DuplicateContact { a, b }
    }
}

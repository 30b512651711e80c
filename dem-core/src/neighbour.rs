//! Contacts found by a neighbour search instead of listed up front: [`NeighbourContacts`].
use crate::cells::CellGrid;
use crate::contact::{ContactList, law_impact};
use crate::force::ForceTerm;
use crate::{Body, Contact, DemError, Result, Vec2};
use std::ops::ControlFlow;
use std::sync::Mutex;

/// Contacts that form and break as the particles move, all governed by one law: a cell list
/// with a Verlet skin, for scenes whose contacts nobody can list up front — loose packings, a
/// striker launched from a distance, oblique impacts, any geometry given by positions alone.
/// (A lattice whose contacts are known keeps its fixed [`ContactList`] or
/// [`crate::GridContacts`], which [`crate::Simulation`]'s overlap guard watches.)
///
/// **What it computes.** Every pair of particles whose sorted species pair is one of the term's
/// `species_pairs` is a contact of `law` while the two overlap, exactly as a [`ContactList`]
/// listing every such pair would give (the same law calls; the sums differ only in their order,
/// at the rounding level). Several laws (sphere–sphere, sphere–cylinder) are several terms, each
/// over its own species pairs, as with [`crate::Lattice::contacts_by_species`]; the law is a
/// type parameter, so the force loop is the contact list's, with no `dyn` per contact.
///
/// **How.** The candidate list holds every covered pair closer than its contact distance plus
/// the `skin`, found with a grid of cells no smaller than the largest contact distance plus the
/// skin, and is rebuilt when some particle has moved more than half the skin since the last
/// build: a pair outside the list was at least `d_c + skin` apart then, and its two ends have
/// since moved at most `skin/2` each, so it cannot touch yet. Each evaluation costs a pass over
/// the displacements and the candidate list's force loop; a rebuild, a sort of the particles
/// into cells and a visit of the pairs of adjacent cells. Per-pair constants
/// ([`Contact::pair_params`]) of pairs kept from the previous list are reused, not recomputed.
///
/// **Order, threads.** The search and the evaluation run on one thread and the candidate list
/// is sorted by particle pair, so the forces are a function of the positions and the list's
/// history alone: the same bits for any thread count.
///
/// The law must only push ([`Contact::compressive_only`], e.g. behind
/// `dem_contacts::TensionCutoff`): a searched pair that pulled would switch its force on and off
/// at the edge of the skin. Add the term after every particle it is to see
/// ([`crate::SystemBuilder::add_neighbour_contacts`]): particles added later are not searched
/// (the overlap guard still watches them).
#[derive(Debug)]
pub struct NeighbourContacts<C: Contact> {
    law: C,
    name: String,
    bodies: Vec<Body>,
    species: Vec<u32>,
    /// Sorted `(min, max)` species pairs.
    covered: Vec<(u32, u32)>,
    /// Particles of a species that appears in a covered pair, ascending.
    members: Vec<u32>,
    skin: f64,
    /// The largest contact distance of a covered pair (that of the largest bodies), m.
    reach: f64,
    inner: Mutex<Inner<C>>,
}

#[derive(Debug, Clone)]
struct Inner<C: Contact> {
    list: ContactList<C>,
    /// Positions of the first `bodies.len()` particles at the last build (empty: none yet).
    reference: Vec<Vec2>,
    rebuilds: u64,
    /// The first error met while rebuilding (a pair whose constants the law refused), which the
    /// force evaluation cannot return: [`crate::Simulation`] reports it after the step.
    fault: Option<DemError>,
}

impl<C: Contact> Clone for NeighbourContacts<C> {
    fn clone(&self) -> Self {
        NeighbourContacts {
            law: self.law.clone(),
            name: self.name.clone(),
            bodies: self.bodies.clone(),
            species: self.species.clone(),
            covered: self.covered.clone(),
            members: self.members.clone(),
            skin: self.skin,
            reach: self.reach,
            inner: Mutex::new(self.lock().clone()),
        }
    }
}

/// The sorted key of a species pair.
fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

impl<C: Contact> NeighbourContacts<C> {
    /// The term over particles `0 .. bodies.len()` (`bodies[i]` and `species[i]` describe
    /// particle `i`), searching the pairs whose species pair is in `species_pairs` (unordered),
    /// with a Verlet skin of `skin` m (finite and > 0; a tenth of a diameter is a good start: a
    /// smaller skin means more rebuilds, a larger one more candidates).
    ///
    /// Fails when the law is not compressive only, when the slices differ in length, when
    /// `species_pairs` is empty, and when the law refuses a pair of the bodies it may meet
    /// (checked on one body of each species and shape: e.g. a sphere–sphere law given a
    /// cylinder species).
    pub fn new(
        law: C,
        bodies: &[Body],
        species: &[u32],
        species_pairs: &[(u32, u32)],
        skin: f64,
    ) -> Result<Self> {
        if !law.compressive_only() {
            return Err(DemError::NotCompressive { law: law.name() });
        }
        if species.len() != bodies.len() {
            return Err(DemError::invalid(
                "neighbour search: species count",
                species.len() as f64,
                "must equal the number of bodies",
            ));
        }
        if bodies.len() > u32::MAX as usize {
            return Err(DemError::invalid(
                "particle count",
                bodies.len() as f64,
                "at most 2^32 - 1 particles",
            ));
        }
        crate::error::require_positive("neighbour search: skin", skin)?;
        let mut covered: Vec<(u32, u32)> = species_pairs.iter().map(|&(a, b)| key(a, b)).collect();
        covered.sort_unstable();
        covered.dedup();
        if covered.is_empty() {
            return Err(DemError::invalid(
                "neighbour search: species pairs",
                0.0,
                "give at least one species pair",
            ));
        }
        let in_pair = |s: u32| covered.iter().any(|&(a, b)| a == s || b == s);
        let members: Vec<u32> = (0..bodies.len() as u32)
            .filter(|&i| in_pair(species[i as usize]))
            .collect();
        let reach = check_classes(&law, bodies, species, &members, &covered)?;
        let list = ContactList::from_parts(law.clone(), Vec::new(), Vec::new(), Vec::new());
        Ok(NeighbourContacts {
            name: format!("neighbour search ({})", law.name()),
            law,
            bodies: bodies.to_vec(),
            species: species.to_vec(),
            covered,
            members,
            skin,
            reach,
            inner: Mutex::new(Inner {
                list,
                reference: Vec::new(),
                rebuilds: 0,
                fault: None,
            }),
        })
    }

    /// The law.
    pub fn law(&self) -> &C {
        &self.law
    }
    /// The Verlet skin, m.
    pub fn skin(&self) -> f64 {
        self.skin
    }
    /// The covered species pairs, sorted, each as `(smaller, larger)`.
    pub fn species_pairs(&self) -> &[(u32, u32)] {
        &self.covered
    }
    /// How many times the candidate list was built so far.
    pub fn rebuilds(&self) -> u64 {
        self.lock().rebuilds
    }
    /// The candidate pairs of the current list (closer than contact distance plus skin at the
    /// last build), sorted.
    pub fn candidates(&self) -> Vec<[usize; 2]> {
        (self.lock().list.pairs().iter())
            .map(|&[a, b]| [a as usize, b as usize])
            .collect()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Inner<C>> {
        // A panic elsewhere while the list was held leaves it whole (it is replaced, not
        // edited, by a rebuild), so a poisoned lock is still usable.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// True when particles `a` and `b` are a pair this term searches.
    fn covers(&self, a: usize, b: usize) -> bool {
        a < self.bodies.len()
            && b < self.bodies.len()
            && (self.covered)
                .binary_search(&key(self.species[a], self.species[b]))
                .is_ok()
    }

    /// The locked list, rebuilt first if it is stale at `pos`.
    fn current(&self, pos: &[Vec2]) -> std::sync::MutexGuard<'_, Inner<C>> {
        let mut inner = self.lock();
        if self.stale(&inner, pos) {
            self.rebuild(&mut inner, pos);
        }
        inner
    }

    /// True before the first build and once some particle has moved more than half the skin.
    fn stale(&self, inner: &Inner<C>, pos: &[Vec2]) -> bool {
        if inner.reference.is_empty() {
            return true;
        }
        let limit = 0.25 * self.skin * self.skin;
        // No early exit: a branch-free maximum over the members vectorises.
        let moved = (self.members.iter())
            .map(|&i| (pos[i as usize] - inner.reference[i as usize]).norm_squared())
            .fold(0.0, f64::max);
        // `f64::max` passes over a NaN displacement: a non-finite position is for the
        // simulation's finiteness check to report, not for a rebuild.
        moved.is_nan() || moved > limit
    }

    fn rebuild(&self, inner: &mut Inner<C>, pos: &[Vec2]) {
        let n = self.bodies.len();
        if pos.len() < n {
            inner.fault.get_or_insert(DemError::IndexOutOfRange {
                field: "neighbour search",
                index: n - 1,
                count: pos.len(),
            });
            return;
        }
        let max_cells = 4 * self.members.len() + 64;
        let Some(grid) = CellGrid::new(pos, &self.members, self.reach + self.skin, max_cells)
        else {
            // A non-finite position: keep the old list (the simulation's finiteness check
            // reports the particle).
            return;
        };
        // A hair beyond the skin, so that rounding in the distances cannot drop a pair the
        // argument of the type's documentation keeps.
        let widen = 1.0 + 1e-12;
        let mut found: Vec<([u32; 2], f64)> = Vec::new();
        grid.for_each_pair::<()>(|i, j| {
            let (a, b) = (i.min(j), i.max(j));
            if self.covers(a, b) {
                let dc = self.law.contact_distance(&self.bodies[a], &self.bodies[b]);
                let cut = (dc + self.skin) * widen;
                if (pos[b] - pos[a]).norm_squared() < cut * cut {
                    found.push(([a as u32, b as u32], dc));
                }
            }
            ControlFlow::Continue(())
        });
        found.sort_unstable_by_key(|&(p, _)| p);
        let old = &inner.list;
        let (old_pairs, old_params) = (old.pairs(), old.params());
        let mut at = 0;
        let mut pairs = Vec::with_capacity(found.len());
        let mut dcs = Vec::with_capacity(found.len());
        let mut params = Vec::with_capacity(found.len());
        for (p, dc) in found {
            // Both lists are sorted: a merge finds the pairs kept from the last build.
            while at < old_pairs.len() && old_pairs[at] < p {
                at += 1;
            }
            let kept = (at < old_pairs.len() && old_pairs[at] == p).then(|| old_params[at]);
            let (a, b) = (p[0] as usize, p[1] as usize);
            let prm = match kept {
                Some(prm) => prm,
                None => match self.new_pair(a, b, dc) {
                    Ok(prm) => prm,
                    Err(e) => {
                        inner.fault.get_or_insert(e);
                        continue;
                    }
                },
            };
            pairs.push(p);
            dcs.push(dc);
            params.push(prm);
        }
        inner.list = ContactList::from_parts(self.law.clone(), pairs, dcs, params);
        inner.reference.clear();
        inner.reference.extend_from_slice(&pos[..n]);
        inner.rebuilds += 1;
    }

    /// The constants of a pair met for the first time, or why the law refuses it.
    fn new_pair(&self, a: usize, b: usize, dc: f64) -> Result<C::Params> {
        if !(dc.is_finite() && dc > 0.0) {
            return Err(DemError::invalid(
                format!("contact distance of pair ({a}, {b})"),
                dc,
                "must be finite and > 0",
            ));
        }
        self.law.pair_params(&self.bodies[a], &self.bodies[b])
    }

    /// Per species, the members with the smallest and largest radius and mass.
    fn extremes(&self, s: u32) -> Vec<usize> {
        let of: Vec<usize> = (self.members.iter())
            .map(|&i| i as usize)
            .filter(|&i| self.species[i] == s)
            .collect();
        let by = |f: fn(&Body) -> f64| {
            let pick = |better: fn(f64, f64) -> bool| {
                of.iter().copied().reduce(|x, y| {
                    if better(f(&self.bodies[y]), f(&self.bodies[x])) {
                        y
                    } else {
                        x
                    }
                })
            };
            [pick(|a, b| a < b), pick(|a, b| a > b)]
        };
        let mut out: Vec<usize> = (by(|b| b.radius).into_iter())
            .chain(by(|b| b.mass))
            .flatten()
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// Checks the law on one body of each (species, shape) class of every covered species pair and
/// returns the largest contact distance among the classes' largest bodies.
fn check_classes<C: Contact>(
    law: &C,
    bodies: &[Body],
    species: &[u32],
    members: &[u32],
    covered: &[(u32, u32)],
) -> Result<f64> {
    // The largest body of each (species, shape kind) class.
    let mut classes: Vec<(u32, std::mem::Discriminant<crate::Shape>, usize)> = Vec::new();
    for &i in members {
        let i = i as usize;
        let kind = std::mem::discriminant(&bodies[i].shape);
        match (classes.iter_mut()).find(|(s, k, _)| *s == species[i] && *k == kind) {
            Some((_, _, best)) if bodies[i].radius > bodies[*best].radius => *best = i,
            Some(_) => {}
            None => classes.push((species[i], kind, i)),
        }
    }
    let mut reach: f64 = 0.0;
    for &(sa, sb) in covered {
        for &(s1, _, a) in &classes {
            for &(s2, _, b) in &classes {
                if (s1, s2) != (sa, sb) {
                    continue;
                }
                law.pair_params(&bodies[a], &bodies[b])?;
                let dc = law.contact_distance(&bodies[a], &bodies[b]);
                if !(dc.is_finite() && dc > 0.0) {
                    return Err(DemError::invalid(
                        format!("contact distance of pair ({a}, {b})"),
                        dc,
                        "must be finite and > 0",
                    ));
                }
                reach = reach.max(dc);
            }
        }
    }
    Ok(reach)
}

impl<C: Contact> ForceTerm for NeighbourContacts<C> {
    fn name(&self) -> &str {
        &self.name
    }

    fn accumulate(&self, t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        self.current(pos).list.accumulate(t, pos, vel, out);
    }

    fn potential_energy(&self, pos: &[Vec2]) -> f64 {
        self.current(pos).list.potential_energy(pos)
    }

    fn accumulate_force_squares(&self, pos: &[Vec2], out: &mut [f64]) {
        self.current(pos).list.accumulate_force_squares(pos, out);
    }

    fn accumulate_axial_forces(&self, pos: &[Vec2], axis: Vec2, out: &mut [f64]) {
        self.current(pos)
            .list
            .accumulate_axial_forces(pos, axis, out);
    }

    /// The current candidate pairs.
    fn contact_pairs(&self) -> Vec<[usize; 2]> {
        self.candidates()
    }

    fn searches(&self) -> bool {
        true
    }

    fn finds_pair(&self, a: usize, b: usize) -> bool {
        self.covers(a, b)
    }

    fn fault(&self) -> Option<DemError> {
        self.lock().fault.clone()
    }

    fn velocity_dependent(&self) -> bool {
        C::USES_VELOCITY
    }

    fn conservative(&self) -> bool {
        !C::USES_VELOCITY
    }

    fn dissipative(&self) -> bool {
        C::USES_VELOCITY
    }

    fn dissipation_power(&self, pos: &[Vec2], vel: &[Vec2]) -> f64 {
        self.current(pos).list.dissipation_power(pos, vel)
    }

    fn evaluated_power(&self) -> Option<f64> {
        self.lock().list.evaluated_power()
    }

    /// The pairs that may meet are not known before the run, so the collisions shown are those
    /// of every covered species pair between the members of each species with the smallest and
    /// the largest radius and mass (the extremes of a law that grows with size and mass, as
    /// Hertz does; up to 16 pairs per species pair).
    fn impact_scales(
        &self,
        masses: &[f64],
        speed: f64,
        visit: &mut dyn FnMut(crate::ImpactScale),
    ) -> Result<()> {
        for &(sa, sb) in &self.covered {
            let (ea, eb) = (self.extremes(sa), self.extremes(sb));
            for &a in &ea {
                for &b in &eb {
                    if a == b {
                        continue;
                    }
                    let prm = self.law.pair_params(&self.bodies[a], &self.bodies[b])?;
                    let (ma, mb) = crate::timestep::pair_masses(masses, a, b)?;
                    visit(law_impact(&self.law, &prm, ma, mb, speed)?);
                }
            }
        }
        Ok(())
    }

    fn clone_box(&self) -> Box<dyn ForceTerm> {
        Box::new(self.clone())
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

use crate::force::ForceTerm;
use crate::{Body, DemError, Result, Vec2};
use std::fmt::Debug;

/// A normal contact force law on the overlap `δ = d_c − |x_j − x_i|`, where `d_c` is the contact
/// distance (the sum of radii for two bodies in the plane).
///
/// Per-pair parameters are built once, at assembly, from the two bodies ([`Contact::pair_params`],
/// which may fail); [`Contact::force`] and [`Contact::energy`] are then plain infallible kernels.
/// The force is the repulsive magnitude `F(δ) = dU/dδ` (positive pushes apart).
///
/// A law is defined for negative overlaps too (e.g. a bonded spring pulls); wrap it in a tension
/// cut-off (see `dem-contacts`) for a contact that only pushes.
pub trait Contact: Clone + Send + Sync + Debug + 'static {
    /// Per-pair constants (e.g. the stiffness `k`).
    type Params: Copy + Send + Sync + Debug + 'static;

    /// A short name for messages.
    fn name(&self) -> &'static str;

    /// Builds the per-pair constants from two bodies, once.
    fn pair_params(&self, a: &Body, b: &Body) -> Result<Self::Params>;

    /// The centre distance at which the bodies start to touch. The default, the sum of radii,
    /// is right for spheres, cylinders with parallel axes and walls (radius 0).
    fn contact_distance(&self, a: &Body, b: &Body) -> f64 {
        a.radius + b.radius
    }

    /// Repulsive force magnitude at overlap `overlap` (m), N.
    fn force(&self, params: &Self::Params, overlap: f64) -> f64;

    /// Potential energy at overlap `overlap`, J, with `force = d(energy)/d(overlap)`.
    fn energy(&self, params: &Self::Params, overlap: f64) -> f64;

    /// Tangent stiffness `dF/dδ` at `overlap`, N/m (for choosing time steps, and the normal
    /// part of [`Contact::pair_stiffness`]).
    fn stiffness(&self, params: &Self::Params, overlap: f64) -> f64;

    /// The contact's 2×2 stiffness `∂²U/∂r∂r` at `overlap` (m), centre distance `dist` (m) and
    /// unit normal `n`: `K_n n nᵀ − (F/d)(I − n nᵀ)` with `K_n` = [`Contact::stiffness`] and
    /// `F` = [`Contact::force`] ([`crate::linear::pair_block`]; the geometric term as
    /// `geometric` says), N/m. Zero for an open contact of a law that only pushes, since its
    /// force and stiffness are. Provided from `force` and `stiffness`; a law whose energy is not
    /// a function of the overlap alone would override it.
    #[inline]
    fn pair_stiffness(
        &self,
        params: &Self::Params,
        overlap: f64,
        dist: f64,
        n: Vec2,
        geometric: crate::Geometric,
    ) -> crate::Mat2 {
        crate::linear::pair_block(
            self.stiffness(params, overlap),
            self.force(params, overlap),
            dist,
            n,
            geometric,
        )
    }

    /// True when [`Contact::force`] and [`Contact::energy`] are exactly zero for every
    /// `overlap ≤ 0` (a law that only pushes, e.g. behind a tension cut-off).
    ///
    /// A [`ContactList`] of such a law skips separated pairs by comparing the squared centre
    /// distance with the squared contact distance, before any square root; the forces are the
    /// same to the bit. The default, `false`, is always correct.
    fn compressive_only(&self) -> bool {
        false
    }

    /// The binary collision of a contact with constants `params` and reduced mass
    /// `reduced_mass` (kg) at approach speed `speed` (m/s, > 0): peak overlap, linearised
    /// frequency and contact time, for the automatic time step ([`crate::StepRule`]). `None`
    /// (the default): the law does not say, and the automatic step of a model using it fails
    /// with [`DemError::NoTimeScale`] instead of leaving its contacts out.
    fn impact_scale(
        &self,
        _params: &Self::Params,
        _reduced_mass: f64,
        _speed: f64,
    ) -> Option<crate::ImpactScale> {
        None
    }

    /// True when the law's force also depends on the rate of the overlap (a damped law, see
    /// [`Contact::force_at_rate`]). A constant, so that the force loops of [`ContactList`] and
    /// [`crate::GridContacts`] choose their velocity-free code at compile time: an elastic law
    /// (the default, `false`) compiles to the loops it had before velocities were known to them.
    const USES_VELOCITY: bool = false;

    /// Repulsive force magnitude at overlap `overlap` (m) when the overlap grows at `rate`
    /// (`dδ/dt`, m/s: positive while the bodies approach), N. Only called when
    /// [`Contact::USES_VELOCITY`]; the default is the elastic [`Contact::force`].
    ///
    /// [`Contact::force`] and [`Contact::energy`] stay the conservative part of the law (the
    /// potential), so that `force_at_rate − force` is the dissipative part, whose power
    /// [`Contact::dissipation_power`] gives.
    #[inline(always)]
    fn force_at_rate(&self, params: &Self::Params, overlap: f64, _rate: f64) -> f64 {
        self.force(params, overlap)
    }

    /// [`Contact::force_at_rate`] and [`Contact::dissipation_power`] together (a law can share
    /// their work: [`crate::GridContacts`] and [`ContactList`] sum the power as they evaluate
    /// the forces).
    #[inline(always)]
    fn force_and_power(&self, params: &Self::Params, overlap: f64, rate: f64) -> (f64, f64) {
        (
            self.force_at_rate(params, overlap, rate),
            self.dissipation_power(params, overlap, rate),
        )
    }

    /// Power taken out of the motion by the contact, W: `(force_at_rate − force) · rate`, which
    /// is `≥ 0` for a law whose dissipative part opposes the rate (and 0 for an elastic law).
    #[inline]
    fn dissipation_power(&self, params: &Self::Params, overlap: f64, rate: f64) -> f64 {
        if Self::USES_VELOCITY {
            (self.force_at_rate(params, overlap, rate) - self.force(params, overlap)) * rate
        } else {
            0.0
        }
    }
}

/// The overlap rate `dδ/dt = −d·(v_b − v_a)/|d|` of a pair at separation `d = x_b − x_a`
/// (distance `dist`) with relative velocity `dv = v_b − v_a`: positive while the pair
/// approaches. Written out in one order for every force path, so that they agree to the bit.
#[inline(always)]
pub fn overlap_rate(dx: f64, dy: f64, dvx: f64, dvy: f64, dist: f64) -> f64 {
    -(dx * dvx + dy * dvy) / dist
}

/// One contact's collision scale for [`ForceTerm::impact_scales`]: the law's, or the error
/// naming it.
pub(crate) fn law_impact<C: Contact>(
    law: &C,
    params: &C::Params,
    m1: f64,
    m2: f64,
    speed: f64,
) -> Result<crate::ImpactScale> {
    law.impact_scale(params, crate::reduced_mass(m1, m2), speed)
        .ok_or_else(|| DemError::NoTimeScale {
            term: law.name().to_string(),
        })
}

/// A fixed list of pair contacts, all governed by one law: the hot loop of a lattice simulation.
///
/// Stored as structure of arrays: particle pairs, contact distances and law parameters, each
/// computed once when the list is built.
#[derive(Debug, Clone)]
pub struct ContactList<C: Contact> {
    law: C,
    pairs: Vec<[u32; 2]>,
    contact_distance: Vec<f64>,
    params: Vec<C::Params>,
    /// The law is compressive only and every squared contact distance is a normal number, so
    /// `|d|² ≥ d_c²` proves `δ ≤ 0` (see [`ContactList::for_each_force`]).
    skip_separated: bool,
    /// A damped law's dissipated power at the last force evaluation, as `f64` bits.
    power: PowerCell,
}

/// An `f64` behind `&self` (the last evaluation's power), clonable.
#[derive(Debug, Default)]
struct PowerCell(std::sync::atomic::AtomicU64);

impl Clone for PowerCell {
    fn clone(&self) -> Self {
        PowerCell(std::sync::atomic::AtomicU64::new(
            self.0.load(std::sync::atomic::Ordering::Relaxed),
        ))
    }
}

impl PowerCell {
    fn set(&self, v: f64) {
        self.0
            .store(v.to_bits(), std::sync::atomic::Ordering::Relaxed);
    }
    fn get(&self) -> f64 {
        f64::from_bits(self.0.load(std::sync::atomic::Ordering::Relaxed))
    }
}

impl<C: Contact> ContactList<C> {
    /// Builds the list; `bodies[i]` describes particle `i`. Checks indices and self-contacts
    /// (duplicates across lists are checked by [`crate::SystemBuilder`]).
    pub fn new(law: C, bodies: &[Body], pairs: &[[usize; 2]]) -> Result<Self> {
        Self::with_params(law, bodies, pairs, |law, _, a, b| law.pair_params(a, b))
    }

    /// [`ContactList::new`] with each contact's parameters from `params_of(law, c, a, b)` (`c`
    /// the contact's index in `pairs`, `a` and `b` its bodies) instead of
    /// [`Contact::pair_params`]: one list whose contacts differ in more than their bodies (a
    /// damping constant per contact kind or material pair, as the stiffness is per pair), one
    /// loop, the same bits as [`ContactList::new`] when `params_of` gives the law's own.
    pub fn with_params(
        law: C,
        bodies: &[Body],
        pairs: &[[usize; 2]],
        mut params_of: impl FnMut(&C, usize, &Body, &Body) -> Result<C::Params>,
    ) -> Result<Self> {
        let n = bodies.len();
        if n > u32::MAX as usize {
            return Err(DemError::invalid(
                "particle count",
                n as f64,
                "at most 2^32 - 1 particles",
            ));
        }
        let mut out = ContactList {
            law,
            pairs: Vec::with_capacity(pairs.len()),
            contact_distance: Vec::with_capacity(pairs.len()),
            params: Vec::with_capacity(pairs.len()),
            skip_separated: false,
            power: PowerCell::default(),
        };
        let mut seen = std::collections::HashSet::with_capacity(pairs.len());
        for (c, &[a, b]) in pairs.iter().enumerate() {
            for idx in [a, b] {
                if idx >= n {
                    return Err(DemError::IndexOutOfRange {
                        field: "contact",
                        index: idx,
                        count: n,
                    });
                }
            }
            if a == b {
                return Err(DemError::SelfContact {
                    contact: c,
                    particle: a,
                });
            }
            if !seen.insert((a.min(b), a.max(b))) {
                return Err(DemError::DuplicateContact { a, b });
            }
            let (ba, bb) = (&bodies[a], &bodies[b]);
            out.params.push(params_of(&out.law, c, ba, bb)?);
            let d = out.law.contact_distance(ba, bb);
            if !(d.is_finite() && d > 0.0) {
                return Err(DemError::invalid(
                    format!("contact distance of pair ({a}, {b})"),
                    d,
                    "must be finite and > 0",
                ));
            }
            out.contact_distance.push(d);
            out.pairs.push([a as u32, b as u32]);
        }
        // d_c² must neither underflow (the test would then skip touching pairs) nor overflow.
        out.skip_separated =
            out.law.compressive_only() && out.contact_distance.iter().all(|&d| (d * d).is_normal());
        Ok(out)
    }

    /// A list from pairs, contact distances and parameters already computed and checked (the
    /// neighbour search's rebuilt list: [`crate::NeighbourContacts`]), with the same exact
    /// skip of separated pairs as [`ContactList::new`].
    pub(crate) fn from_parts(
        law: C,
        pairs: Vec<[u32; 2]>,
        contact_distance: Vec<f64>,
        params: Vec<C::Params>,
    ) -> Self {
        let skip_separated =
            law.compressive_only() && contact_distance.iter().all(|&d| (d * d).is_normal());
        ContactList {
            law,
            pairs,
            contact_distance,
            params,
            skip_separated,
            power: PowerCell::default(),
        }
    }

    /// The law.
    pub fn law(&self) -> &C {
        &self.law
    }
    /// The particle pairs.
    pub fn pairs(&self) -> &[[u32; 2]] {
        &self.pairs
    }
    /// Per-contact parameters, in the order of [`ContactList::pairs`].
    pub fn params(&self) -> &[C::Params] {
        &self.params
    }
    /// Per-contact contact distances, m.
    pub fn contact_distances(&self) -> &[f64] {
        &self.contact_distance
    }
    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }
    /// True when the list is empty.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Overlap of contact `c` at positions `pos`, m.
    #[inline]
    pub fn overlap(&self, c: usize, pos: &[Vec2]) -> f64 {
        let [a, b] = self.pairs[c];
        self.contact_distance[c] - (pos[b as usize] - pos[a as usize]).norm()
    }

    /// Calls `visit(a, b, force_on_b)` for every contact carrying a non-zero force.
    ///
    /// For a compressive-only law ([`Contact::compressive_only`]) a pair is skipped as soon as
    /// `|d|² ≥ fl(d_c²)`, before the square root of the distance: most contacts of a crystal are
    /// open or just touching ahead of a wave, and this early, cheap branch was measured to be
    /// faster than both the plain loop and a branch-free one (`tests/examples/force_loop_variants.rs`).
    /// The skip changes no result: the square root is correctly rounded and monotone, and
    /// `√fl(x²) = |x|` in binary floating point, so `|d|² ≥ fl(d_c²)` implies that the computed
    /// distance is `≥ d_c`, hence `δ ≤ 0` and a zero force, exactly as the full evaluation gives.
    #[inline]
    pub fn for_each_force(&self, pos: &[Vec2], visit: impl FnMut(usize, usize, Vec2)) {
        if self.skip_separated {
            self.for_each_force_impl::<true>(pos, visit);
        } else {
            self.for_each_force_impl::<false>(pos, visit);
        }
    }

    /// [`ContactList::for_each_force`] for a law that uses velocities
    /// ([`Contact::USES_VELOCITY`]): the force at each pair's overlap rate from `vel`.
    #[inline]
    pub fn for_each_force_at(
        &self,
        pos: &[Vec2],
        vel: &[Vec2],
        visit: impl FnMut(usize, usize, Vec2),
    ) {
        if self.skip_separated {
            self.for_each_damped_impl::<true>(pos, vel, visit);
        } else {
            self.for_each_damped_impl::<false>(pos, vel, visit);
        }
    }

    #[inline(always)]
    fn for_each_damped_impl<const SKIP: bool>(
        &self,
        pos: &[Vec2],
        vel: &[Vec2],
        mut visit: impl FnMut(usize, usize, Vec2),
    ) {
        // The contacts' dissipated power, summed as the forces are evaluated.
        let mut power = 0.0;
        for ((&[a, b], &dc), p) in self
            .pairs
            .iter()
            .zip(&self.contact_distance)
            .zip(&self.params)
        {
            let (a, b) = (a as usize, b as usize);
            let d = pos[b] - pos[a];
            let dist_sq = d.x * d.x + d.y * d.y;
            if SKIP && dist_sq >= dc * dc {
                continue;
            }
            let dist = dist_sq.sqrt();
            let dv = vel[b] - vel[a];
            let rate = overlap_rate(d.x, d.y, dv.x, dv.y, dist);
            let (f, pw) = self.law.force_and_power(p, dc - dist, rate);
            power += pw;
            let s = f / dist;
            if s != 0.0 {
                visit(a, b, Vec2::new(d.x * s, d.y * s));
            }
        }
        self.power.set(power);
    }

    /// Total power dissipated by the contacts at `pos`, `vel`, W ([`Contact::dissipation_power`]);
    /// 0 for an elastic law.
    pub fn dissipation_power(&self, pos: &[Vec2], vel: &[Vec2]) -> f64 {
        if !C::USES_VELOCITY {
            return 0.0;
        }
        let mut total = 0.0;
        for ((&[a, b], &dc), p) in self
            .pairs
            .iter()
            .zip(&self.contact_distance)
            .zip(&self.params)
        {
            let (a, b) = (a as usize, b as usize);
            let d = pos[b] - pos[a];
            let dist_sq = d.x * d.x + d.y * d.y;
            if self.skip_separated && dist_sq >= dc * dc {
                continue;
            }
            let dist = dist_sq.sqrt();
            let dv = vel[b] - vel[a];
            let rate = overlap_rate(d.x, d.y, dv.x, dv.y, dist);
            total += self.law.dissipation_power(p, dc - dist, rate);
        }
        total
    }

    #[inline(always)]
    fn for_each_force_impl<const SKIP: bool>(
        &self,
        pos: &[Vec2],
        mut visit: impl FnMut(usize, usize, Vec2),
    ) {
        for ((&[a, b], &dc), p) in self
            .pairs
            .iter()
            .zip(&self.contact_distance)
            .zip(&self.params)
        {
            let (a, b) = (a as usize, b as usize);
            let d = pos[b] - pos[a];
            let dist_sq = d.norm_squared();
            // A NaN distance fails this test and gets the full evaluation, as without the skip.
            if SKIP && dist_sq >= dc * dc {
                continue;
            }
            // Only one sqrt per contact for the distance; the law adds its own for δ^{3/2}.
            let dist = dist_sq.sqrt();
            let f = self.law.force(p, dc - dist);
            if f != 0.0 {
                visit(a, b, d * (f / dist));
            }
        }
    }
}

impl<C: Contact> ForceTerm for ContactList<C> {
    fn name(&self) -> &str {
        self.law.name()
    }

    fn accumulate(&self, _t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        if C::USES_VELOCITY {
            self.for_each_force_at(pos, vel, |a, b, f| {
                out[a] -= f;
                out[b] += f;
            });
        } else {
            self.for_each_force(pos, |a, b, f| {
                out[a] -= f;
                out[b] += f;
            });
        }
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
        ContactList::dissipation_power(self, pos, vel)
    }

    fn evaluated_power(&self) -> Option<f64> {
        C::USES_VELOCITY.then(|| self.power.get())
    }

    fn potential_energy(&self, pos: &[Vec2]) -> f64 {
        let skip = self.skip_separated;
        self.pairs
            .iter()
            .zip(&self.contact_distance)
            .zip(&self.params)
            .map(|((&[a, b], &dc), p)| {
                let dist_sq = (pos[b as usize] - pos[a as usize]).norm_squared();
                // Same exact skip as in `for_each_force`: the energy of a compressive-only law
                // is zero at δ ≤ 0.
                if skip && dist_sq >= dc * dc {
                    0.0
                } else {
                    self.law.energy(p, dc - dist_sq.sqrt())
                }
            })
            .sum()
    }

    fn accumulate_force_squares(&self, pos: &[Vec2], out: &mut [f64]) {
        self.for_each_force(pos, |a, b, f| {
            let s = f.norm_squared();
            out[a] += s;
            out[b] += s;
        });
    }

    fn accumulate_axial_forces(&self, pos: &[Vec2], axis: Vec2, out: &mut [f64]) {
        self.for_each_force(pos, |a, b, f| {
            let s = f.dot(&axis).abs();
            out[a] += s;
            out[b] += s;
        });
    }

    fn contact_pairs(&self) -> Vec<[usize; 2]> {
        self.pairs
            .iter()
            .map(|&[a, b]| [a as usize, b as usize])
            .collect()
    }

    fn add_hessian(
        &self,
        pos: &[Vec2],
        geometric: crate::Geometric,
        out: &mut crate::Hessian,
    ) -> Result<()> {
        for ((&[a, b], &dc), p) in self
            .pairs
            .iter()
            .zip(&self.contact_distance)
            .zip(&self.params)
        {
            let (a, b) = (a as usize, b as usize);
            let k = crate::linear::contact_block(&self.law, p, dc, pos[b] - pos[a], geometric);
            if k != crate::Mat2::zeros() {
                out.add_pair(a, b, k);
            }
        }
        Ok(())
    }

    fn impact_scales(
        &self,
        masses: &[f64],
        speed: f64,
        visit: &mut dyn FnMut(crate::ImpactScale),
    ) -> Result<()> {
        for (&[a, b], p) in self.pairs.iter().zip(&self.params) {
            let (ma, mb) = crate::timestep::pair_masses(masses, a as usize, b as usize)?;
            visit(law_impact(&self.law, p, ma, mb, speed)?);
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

/// A fixed flat wall: the half-plane `(x − point)·normal ≥ 0` is inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// A point on the wall, m.
    pub point: Vec2,
    /// Unit normal pointing into the domain.
    pub normal: Vec2,
}

impl Wall {
    /// A wall through `point` with inward normal `normal` (normalised here; must be non-zero and finite).
    pub fn new(point: Vec2, normal: Vec2) -> Result<Self> {
        let len = normal.norm();
        if !(point.x.is_finite() && point.y.is_finite()) {
            return Err(DemError::NonFiniteVector {
                field: "wall.point",
                index: 0,
                x: point.x,
                y: point.y,
            });
        }
        if !(len.is_finite() && len > 0.0) {
            return Err(DemError::invalid(
                "wall.normal length",
                len,
                "must be finite and > 0",
            ));
        }
        Ok(Wall {
            point,
            normal: normal / len,
        })
    }
}

/// Particle–wall contacts, all with one law. Walls are fixed and exert no reaction on anything.
#[derive(Debug, Clone)]
pub struct WallList<C: Contact> {
    law: C,
    walls: Vec<Wall>,
    /// (particle, wall) pairs.
    pairs: Vec<[u32; 2]>,
    contact_distance: Vec<f64>,
    params: Vec<C::Params>,
}

impl<C: Contact> WallList<C> {
    /// Every particle in `particles` against every wall in `walls` (a wall of material `wall_body`).
    pub fn new(
        law: C,
        bodies: &[Body],
        walls: Vec<Wall>,
        wall_body: &Body,
        particles: &[usize],
    ) -> Result<Self> {
        let mut out = WallList {
            law,
            walls,
            pairs: Vec::new(),
            contact_distance: Vec::new(),
            params: Vec::new(),
        };
        for &p in particles {
            if p >= bodies.len() {
                return Err(DemError::IndexOutOfRange {
                    field: "wall contact",
                    index: p,
                    count: bodies.len(),
                });
            }
            for w in 0..out.walls.len() {
                out.params.push(out.law.pair_params(&bodies[p], wall_body)?);
                out.contact_distance
                    .push(out.law.contact_distance(&bodies[p], wall_body));
                out.pairs.push([p as u32, w as u32]);
            }
        }
        Ok(out)
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    #[inline]
    fn for_each_force(&self, pos: &[Vec2], mut visit: impl FnMut(usize, Vec2)) {
        for ((&[p, w], &dc), prm) in self
            .pairs
            .iter()
            .zip(&self.contact_distance)
            .zip(&self.params)
        {
            let wall = &self.walls[w as usize];
            let gap = (pos[p as usize] - wall.point).dot(&wall.normal);
            let f = self.law.force(prm, dc - gap);
            if f != 0.0 {
                visit(p as usize, wall.normal * f);
            }
        }
    }
}

impl<C: Contact> WallList<C> {
    /// Calls `visit(particle, params, wall, overlap)` for every (particle, wall) contact.
    fn for_each_wall(&self, pos: &[Vec2], mut visit: impl FnMut(usize, &C::Params, &Wall, f64)) {
        for ((&[p, w], &dc), prm) in self
            .pairs
            .iter()
            .zip(&self.contact_distance)
            .zip(&self.params)
        {
            let wall = &self.walls[w as usize];
            let gap = (pos[p as usize] - wall.point).dot(&wall.normal);
            visit(p as usize, prm, wall, dc - gap);
        }
    }
}

impl<C: Contact> ForceTerm for WallList<C> {
    fn name(&self) -> &str {
        "walls"
    }

    fn accumulate(&self, _t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        if C::USES_VELOCITY {
            self.for_each_wall(pos, |p, prm, wall, overlap| {
                let rate = -vel[p].dot(&wall.normal);
                let f = self.law.force_at_rate(prm, overlap, rate);
                if f != 0.0 {
                    out[p] += wall.normal * f;
                }
            });
        } else {
            self.for_each_force(pos, |p, f| out[p] += f);
        }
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
        let mut total = 0.0;
        if C::USES_VELOCITY {
            self.for_each_wall(pos, |p, prm, wall, overlap| {
                let rate = -vel[p].dot(&wall.normal);
                total += self.law.dissipation_power(prm, overlap, rate);
            });
        }
        total
    }

    fn potential_energy(&self, pos: &[Vec2]) -> f64 {
        self.pairs
            .iter()
            .zip(&self.contact_distance)
            .zip(&self.params)
            .map(|((&[p, w], &dc), prm)| {
                let wall = &self.walls[w as usize];
                let gap = (pos[p as usize] - wall.point).dot(&wall.normal);
                self.law.energy(prm, dc - gap)
            })
            .sum()
    }

    fn accumulate_force_squares(&self, pos: &[Vec2], out: &mut [f64]) {
        self.for_each_force(pos, |p, f| out[p] += f.norm_squared());
    }

    fn accumulate_axial_forces(&self, pos: &[Vec2], axis: Vec2, out: &mut [f64]) {
        self.for_each_force(pos, |p, f| out[p] += f.dot(&axis).abs());
    }

    /// `K_n n nᵀ` per touching (particle, wall) pair: a flat wall's normal does not turn, so it
    /// has no geometric term.
    fn add_hessian(
        &self,
        pos: &[Vec2],
        _geometric: crate::Geometric,
        out: &mut crate::Hessian,
    ) -> Result<()> {
        self.for_each_wall(pos, |p, prm, wall, overlap| {
            let kn = self.law.stiffness(prm, overlap);
            if kn != 0.0 {
                out.add_diagonal(p, wall.normal * wall.normal.transpose() * kn);
            }
        });
        Ok(())
    }

    /// Each (particle, wall) contact with the particle's own mass (a wall does not move).
    fn impact_scales(
        &self,
        masses: &[f64],
        speed: f64,
        visit: &mut dyn FnMut(crate::ImpactScale),
    ) -> Result<()> {
        for (&[p, _], prm) in self.pairs.iter().zip(&self.params) {
            let (m, _) = crate::timestep::pair_masses(masses, p as usize, p as usize)?;
            visit(law_impact(&self.law, prm, m, f64::INFINITY, speed)?);
        }
        Ok(())
    }

    fn external(&self) -> bool {
        true
    }

    fn clone_box(&self) -> Box<dyn ForceTerm> {
        Box::new(self.clone())
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ForceTerm, Material};

    /// A compressive Hertz law whose `compressive_only` flag can be turned off, to compare the
    /// loop with the squared-distance skip against the full evaluation of every pair.
    #[derive(Debug, Clone)]
    struct CutHertz {
        skip: bool,
    }

    impl Contact for CutHertz {
        type Params = f64;
        fn name(&self) -> &'static str {
            "cut hertz"
        }
        fn pair_params(&self, _: &Body, _: &Body) -> Result<f64> {
            Ok(1e10)
        }
        fn force(&self, k: &f64, o: f64) -> f64 {
            if o > 0.0 { k * o * o.sqrt() } else { 0.0 }
        }
        fn energy(&self, k: &f64, o: f64) -> f64 {
            if o > 0.0 {
                0.4 * k * o * o * o.sqrt()
            } else {
                0.0
            }
        }
        fn stiffness(&self, k: &f64, o: f64) -> f64 {
            if o > 0.0 { 1.5 * k * o.sqrt() } else { 0.0 }
        }
        fn compressive_only(&self) -> bool {
            self.skip
        }
    }

    /// The skip gives the same forces and energy to the bit, in particular for pairs at exactly
    /// the contact distance and one or two ulps either side of it (where `|d|² ≥ fl(d_c²)` and
    /// `dist ≥ d_c` must agree), and for random overlaps and gaps of either sign.
    #[test]
    fn squared_distance_skip_is_exact() {
        let m = Material::new(8000.0, 193e9, 0.3).unwrap();
        let mut bodies = Vec::new();
        let mut pos = Vec::new();
        let mut pairs = Vec::new();
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for c in 0..4000 {
            let (ra, rb) = (0.005 + 0.01 * uniform(), 0.002 + 0.01 * uniform());
            let dc = ra + rb;
            let angle = std::f64::consts::TAU * uniform();
            let dist = match c % 4 {
                // exactly touching, then a few ulps inside and outside
                0 => dc,
                1 => f64::from_bits(dc.to_bits() + 1 + (c as u64 / 4) % 2),
                2 => f64::from_bits(dc.to_bits() - 1 - (c as u64 / 4) % 2),
                _ => dc * (1.0 + 1e-4 * (2.0 * uniform() - 1.0)),
            };
            let pa = Vec2::new(uniform(), uniform());
            let pb = pa + Vec2::new(angle.cos(), angle.sin()) * dist;
            bodies.push(Body::sphere(ra, m).unwrap());
            bodies.push(Body::sphere(rb, m).unwrap());
            pos.extend([pa, pb]);
            pairs.push([2 * c, 2 * c + 1]);
        }
        let fast = ContactList::new(CutHertz { skip: true }, &bodies, &pairs).unwrap();
        let full = ContactList::new(CutHertz { skip: false }, &bodies, &pairs).unwrap();
        assert!(fast.skip_separated && !full.skip_separated);
        let vel = vec![Vec2::zeros(); pos.len()];
        let (mut f1, mut f2) = (
            vec![Vec2::zeros(); pos.len()],
            vec![Vec2::zeros(); pos.len()],
        );
        fast.accumulate(0.0, &pos, &vel, &mut f1);
        full.accumulate(0.0, &pos, &vel, &mut f2);
        let touching = f2.iter().filter(|f| f.norm() > 0.0).count();
        assert!(
            touching > 2000 && touching < 6000,
            "{touching} particles with a force"
        );
        for (a, b) in f1.iter().zip(&f2) {
            assert_eq!(
                (a.x.to_bits(), a.y.to_bits()),
                (b.x.to_bits(), b.y.to_bits())
            );
        }
        assert_eq!(
            fast.potential_energy(&pos).to_bits(),
            full.potential_energy(&pos).to_bits()
        );
        // A NaN position is not skipped either: both loops hand it to the law alike.
        pos[0].x = f64::NAN;
        f1.fill(Vec2::zeros());
        f2.fill(Vec2::zeros());
        fast.accumulate(0.0, &pos, &vel, &mut f1);
        full.accumulate(0.0, &pos, &vel, &mut f2);
        for (a, b) in f1.iter().zip(&f2) {
            assert_eq!(
                (a.x.to_bits(), a.y.to_bits()),
                (b.x.to_bits(), b.y.to_bits())
            );
        }
    }

    /// The sensor force by hand on a 2-contact state: a sensor sphere touched head-on from the
    /// left (overlap δ₁ along x) and obliquely at 30° (δ₂): `F_s = ½ (k δ₁^{3/2} + k δ₂^{3/2}
    /// cos 30°)` along x, and `½ k δ₂^{3/2} sin 30°` along y; each neighbour reads half its own
    /// contact's component.
    #[test]
    fn sensor_force_by_hand_on_two_contacts() {
        let m = Material::new(8000.0, 193e9, 0.3).unwrap();
        let r = 0.01;
        let (d1, d2) = (2e-5, 5e-6);
        let th = std::f64::consts::PI / 6.0;
        let mut b = crate::SystemBuilder::new();
        let ball = Body::sphere(r, m).unwrap();
        b.add_particle(ball, Vec2::zeros(), Vec2::zeros(), 0)
            .unwrap();
        b.add_particle(ball, Vec2::new(-(2.0 * r - d1), 0.0), Vec2::zeros(), 0)
            .unwrap();
        let c = 2.0 * r - d2;
        b.add_particle(
            ball,
            Vec2::new(c * th.cos(), c * th.sin()),
            Vec2::zeros(),
            0,
        )
        .unwrap();
        b.add_contacts(CutHertz { skip: true }, &[[0, 1], [0, 2]])
            .unwrap();
        let (state, model) = b.build();
        let (f1, f2) = (1e10 * d1 * d1.sqrt(), 1e10 * d2 * d2.sqrt());
        let sx = model.sensor_force(&state, Vec2::new(1.0, 0.0));
        let want = [0.5 * (f1 + f2 * th.cos()), 0.5 * f1, 0.5 * f2 * th.cos()];
        for (got, want) in sx.iter().zip(want) {
            assert!((got - want).abs() <= 1e-6 * want, "{got} vs {want}");
        }
        let sy = model.sensor_force(&state, Vec2::new(0.0, 1.0));
        assert!((sy[0] - 0.5 * f2 * th.sin()).abs() <= 1e-6 * f2);
        assert_eq!(sy[1], 0.0);
    }
}

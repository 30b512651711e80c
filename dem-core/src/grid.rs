//! Contacts of a structured lattice, evaluated column by column: [`GridStructure`] describes the
//! lattice as rectangular blocks of particles and families of bonds between them, and
//! [`GridContacts`] is the force term that walks them.
//!
//! **Why.** In a regular lattice every contact of a family joins particle `(i, j)` of one block
//! to particle `(i + di, j + dj)` of another (or the same) block. Numbering each block column by
//! column makes both ends of a family's bonds in one column two contiguous runs of memory, so the
//! force loop needs no index lists: it reads two runs of positions and adds the column's forces
//! to two runs of forces, with vector instructions (the square roots and divisions of four
//! contacts at once; hand-written for AVX2, see the `kernel` module). A [`ContactList`](crate::ContactList)
//! instead gathers positions and scatters forces through per-contact indices, one contact at a
//! time.
//!
//! **One sweep.** The families are evaluated side by side: step `s` of the sweep takes every
//! family's bonds from column `s`, so the few columns around `s` are all the sweep touches at a
//! time and stay in cache (one family after another instead made one pass over the whole lattice
//! per family). An integrator can ride along ([`ForceTerm::accumulate_staged`]): velocity Verlet
//! kicks and drifts each column just ahead of the sweep and kicks it again just behind, so each
//! particle's data is read once per step instead of three times.
//!
//! **Order of the sums, and threads.** Each particle receives its contact forces in a fixed
//! order — by the sweep's step, then family by family, the "from" side of a column before its
//! "to" side — whatever the number of threads: the columns of every block are split into bands,
//! one per thread, each band adds only to its own particles, and a bond whose ends lie in two
//! bands is computed by both (the same arithmetic, hence the same bits) in that same order. So
//! the forces are bit-identical for any thread count, and a staged step is bit-identical to the
//! three separate passes (both tested). They differ from a [`ContactList`](crate::ContactList)
//! over the same pairs only by the order of each particle's sum, at the rounding level (tested
//! to 1e-12 over 100 steps).
use crate::force::{ForceTerm, Stages};
use crate::{Body, Contact, DemError, Result, Vec2};
use kernel::{Sink, column};
use std::ops::Range;

mod kernel;

/// A rectangular block of particles numbered column by column: particle `(i, j)`, column
/// `i < cols` and row `j < rows`, is `base + i·rows + j`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GridBlock {
    /// Index of particle `(0, 0)`.
    pub base: usize,
    /// Number of columns.
    pub cols: usize,
    /// Number of rows (particles per column).
    pub rows: usize,
}

impl GridBlock {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.cols * self.rows
    }
    /// True when the block has no particle.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Index of particle `(i, j)`.
    pub fn index(&self, i: usize, j: usize) -> usize {
        self.base + i * self.rows + j
    }
}

/// Every contact between particle `(i, j)` of block `from` and particle `(i + di, j + dj)` of
/// block `to`, for all `(i, j)` where both exist.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BondFamily {
    /// Block of the first end.
    pub from: usize,
    /// Block of the second end.
    pub to: usize,
    /// Column offset of the second end.
    pub di: isize,
    /// Row offset of the second end.
    pub dj: isize,
}

/// The index range `r` such that `r` and `r + d` both lie in `0..n_from` and `0..n_to`.
fn overlap_range(n_from: usize, n_to: usize, d: isize) -> Range<usize> {
    let lo = (-d).max(0) as usize;
    let hi = (n_to as isize - d).clamp(0, n_from as isize) as usize;
    lo..hi.max(lo)
}

impl BondFamily {
    /// The columns and rows `(i, j)` of the `from` block whose bond exists.
    fn ranges(&self, blocks: &[GridBlock]) -> (Range<usize>, Range<usize>) {
        let (a, b) = (blocks[self.from], blocks[self.to]);
        (
            overlap_range(a.cols, b.cols, self.di),
            overlap_range(a.rows, b.rows, self.dj),
        )
    }
}

/// A structured lattice: blocks of particles and the bond families between them, whose
/// contacts [`GridContacts`] evaluates. Given by a [`crate::Lattice`] that is regular
/// ([`crate::Lattice::grid`]).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct GridStructure {
    /// The blocks, disjoint.
    pub blocks: Vec<GridBlock>,
    /// The bond families, in the order their forces are added.
    pub families: Vec<BondFamily>,
}

impl GridStructure {
    /// Checks that the blocks are disjoint and inside `0..particles`, that the families name
    /// existing blocks and that no bond joins a particle to itself.
    pub fn validate(&self, particles: usize) -> Result<()> {
        let mut spans: Vec<Range<usize>> = Vec::new();
        for b in &self.blocks {
            let span = b.base..b.base + b.len();
            if span.end > particles {
                return Err(DemError::IndexOutOfRange {
                    field: "grid block",
                    index: span.end - 1,
                    count: particles,
                });
            }
            if spans
                .iter()
                .any(|o| !span.is_empty() && o.start < span.end && span.start < o.end)
            {
                return Err(DemError::invalid(
                    "grid block base",
                    b.base as f64,
                    "blocks must not overlap",
                ));
            }
            spans.push(span);
        }
        for f in &self.families {
            for blk in [f.from, f.to] {
                if blk >= self.blocks.len() {
                    return Err(DemError::IndexOutOfRange {
                        field: "grid bond family block",
                        index: blk,
                        count: self.blocks.len(),
                    });
                }
            }
            if f.from == f.to && f.di == 0 && f.dj == 0 {
                return Err(DemError::invalid(
                    "grid bond family offset",
                    0.0,
                    "a family within one block needs a non-zero offset",
                ));
            }
        }
        Ok(())
    }

    /// Every contact, as `[from, to]` particle pairs, family by family, column by column.
    pub fn contacts(&self) -> Vec<[usize; 2]> {
        let mut out = Vec::new();
        for f in &self.families {
            let (a, b) = (self.blocks[f.from], self.blocks[f.to]);
            let (ci, cj) = f.ranges(&self.blocks);
            for i in ci {
                for j in cj.clone() {
                    let (ti, tj) = ((i as isize + f.di) as usize, (j as isize + f.dj) as usize);
                    out.push([a.index(i, j), b.index(ti, tj)]);
                }
            }
        }
        out
    }

    /// The sub-lattice of the particles in `window[b]` (a rectangle of columns and rows of
    /// block `b`, clamped to the block), renumbered from 0 block by block in the original
    /// order, and the original index of each of its particles. With blocks ordered by `base`
    /// (as every lattice of this workspace gives them), the members come out ascending.
    pub fn window(&self, window: &[(Range<usize>, Range<usize>)]) -> (GridStructure, Vec<usize>) {
        let (sub, members, _) = self.window_with_origin(window);
        (sub, members)
    }

    /// [`GridStructure::window`], and per block the window's first column and row in the
    /// original block.
    fn window_with_origin(
        &self,
        window: &[(Range<usize>, Range<usize>)],
    ) -> (GridStructure, Vec<usize>, Vec<(isize, isize)>) {
        let mut members = Vec::new();
        let mut blocks = Vec::with_capacity(self.blocks.len());
        let mut origin = Vec::with_capacity(self.blocks.len());
        for (b, (ci, cj)) in self.blocks.iter().zip(window) {
            let ci = ci.start.min(b.cols)..ci.end.min(b.cols).max(ci.start.min(b.cols));
            let cj = cj.start.min(b.rows)..cj.end.min(b.rows).max(cj.start.min(b.rows));
            blocks.push(GridBlock {
                base: members.len(),
                cols: ci.len(),
                rows: cj.len(),
            });
            origin.push((ci.start as isize, cj.start as isize));
            for i in ci {
                members.extend(cj.clone().map(|j| b.index(i, j)));
            }
        }
        let families = self
            .families
            .iter()
            .map(|f| BondFamily {
                di: f.di + origin[f.from].0 - origin[f.to].0,
                dj: f.dj + origin[f.from].1 - origin[f.to].1,
                ..*f
            })
            .collect();
        (GridStructure { blocks, families }, members, origin)
    }
}

/// One bond family's evaluation data: the `from` columns `cols` and rows `rows` where its bonds
/// exist, and per bond (column by column) the contact distance and the law's parameters.
#[derive(Debug, Clone)]
struct Family<P> {
    from: GridBlock,
    to: GridBlock,
    di: isize,
    dj: isize,
    cols: Range<usize>,
    rows: Range<usize>,
    /// Every bond joins the same two bodies: `contact_distance` and `params` hold one value.
    uniform: bool,
    /// The law is compressive only and every squared contact distance is a normal number, so
    /// that `|d|² ≥ fl(d_c²)` proves a zero force (as in [`ContactList`](crate::ContactList)).
    skip_separated: bool,
    contact_distance: Vec<f64>,
    params: Vec<P>,
}

/// One column of a family's bonds: the first particle of each end, both ends' positions, and the
/// bonds' constants (one per bond, or one for all).
struct Column<'a, P> {
    a0: usize,
    b0: usize,
    a: &'a [Vec2],
    b: &'a [Vec2],
    dc: &'a [f64],
    params: &'a [P],
    /// See [`Family::skip_separated`].
    skip_separated: bool,
    /// Both ends' velocities, for a law that uses them ([`Contact::USES_VELOCITY`]); empty
    /// (and never read) for an elastic law.
    va: &'a [Vec2],
    vb: &'a [Vec2],
    /// Where a damped column adds its bonds' dissipated power (`None`: not wanted).
    power: Option<&'a std::cell::Cell<f64>>,
}

impl<P> Family<P> {
    /// Index of the first bond of `from` column `i` in the per-bond arrays.
    fn column_start(&self, i: usize) -> usize {
        if self.uniform {
            0
        } else {
            (i - self.cols.start) * self.rows.len()
        }
    }
    /// Number of bonds.
    fn len(&self) -> usize {
        self.cols.len() * self.rows.len()
    }
    /// `from` column `i`'s bonds at positions `pos`: both ends' positions, and the constants per
    /// bond, or the single value of a uniform family.
    fn column<'a>(&'a self, pos: &'a [Vec2], i: usize) -> Column<'a, P> {
        let len = self.rows.len();
        let (a0, b0) = self.ends(i);
        let c0 = self.column_start(i);
        let n = if self.uniform { 1 } else { len };
        Column {
            a0,
            b0,
            a: &pos[a0..a0 + len],
            b: &pos[b0..b0 + len],
            dc: &self.contact_distance[c0..c0 + n],
            params: &self.params[c0..c0 + n],
            skip_separated: self.skip_separated,
            va: &[],
            vb: &[],
            power: None,
        }
    }
    /// [`Family::column`] with both ends' velocities from `vel` (for a law that uses them).
    fn column_at<'a>(&'a self, pos: &'a [Vec2], vel: &'a [Vec2], i: usize) -> Column<'a, P> {
        let len = self.rows.len();
        let mut col = self.column(pos, i);
        col.va = &vel[col.a0..col.a0 + len];
        col.vb = &vel[col.b0..col.b0 + len];
        col
    }
    /// The per-bond `values` (this family's `contact_distance` or `params`) of the bonds from
    /// columns `cols` and rows `rows` of a window whose column `i`, row `j` is this family's
    /// `at(i, j)`; the single value of a uniform family.
    fn gather_bonds<T: Copy>(
        &self,
        values: &[T],
        cols: &Range<usize>,
        rows: &Range<usize>,
        at: impl Fn(usize, usize) -> (usize, usize),
    ) -> Vec<T> {
        if self.uniform {
            return values.to_vec();
        }
        let mut out = Vec::with_capacity(cols.len() * rows.len());
        for i in cols.clone() {
            let (pi, pj) = at(i, rows.start);
            let start = self.column_start(pi) + (pj - self.rows.start);
            out.extend_from_slice(&values[start..start + rows.len()]);
        }
        out
    }
    /// Index of the first particle of column `i`'s bonds, at the `from` and at the `to` end.
    fn ends(&self, i: usize) -> (usize, usize) {
        let j0 = self.rows.start;
        let ti = (i as isize + self.di) as usize;
        let tj = (j0 as isize + self.dj) as usize;
        (self.from.index(i, j0), self.to.index(ti, tj))
    }
}

/// Particles by which a staged sweep advances a column ahead of its first bond (rounded up to
/// whole columns). With none, the kernel's wide loads of the positions just written by the
/// drift (and of the forces just zeroed) waited on the stores; four columns of a hundred ahead,
/// the whole 1-thread `in.perf` run was 15–20 % faster. Counted in particles, not columns, so
/// that short columns keep the same distance (at 8 rows, 4 columns ahead made the 10²-particle
/// lattice 1.6× slower than the three separate passes).
const STAGE_LEAD_PARTICLES: usize = 400;
/// Particles by which a staged sweep completes a column after its last bond, for the same
/// reason (rounded up to whole columns).
const STAGE_LAG_PARTICLES: usize = 200;

/// [`STAGE_LEAD_PARTICLES`] and [`STAGE_LAG_PARTICLES`] in columns of the shortest block, at
/// most the widest block's columns (beyond that the sweep would only step through empty steps).
fn stage_distances(blocks: &[GridBlock]) -> (isize, isize) {
    let rows = blocks
        .iter()
        .map(|b| b.rows)
        .filter(|&r| r > 0)
        .min()
        .unwrap_or(1);
    let width = blocks.iter().map(|b| b.cols).max().unwrap_or(0).max(1);
    let cols = |n: usize| n.div_ceil(rows).min(width) as isize;
    (cols(STAGE_LEAD_PARTICLES), cols(STAGE_LAG_PARTICLES))
}

/// Lattices with fewer particles than this are not staged ([`ForceTerm::accumulate_staged`]
/// returns false): they sit in the core's caches, so the three passes cost little, and the
/// staged sweep's bookkeeping per column cost more (1.5–2× the step at 10² particles).
pub const STAGED_MIN_PARTICLES: usize = 2048;

/// Lattices with fewer particles than this are evaluated on one thread: below it a fork costs
/// more than it saves.
pub const PARALLEL_MIN_PARTICLES: usize = 2048;

/// The contacts of a [`GridStructure`], all with one law: the force term of a regular lattice.
///
/// Each family's bonds in one column are evaluated in one vectorised loop over two contiguous
/// runs of positions and added to two contiguous runs of forces, with no index lists. Large
/// lattices split their columns into one band per rayon thread; each particle receives its
/// forces in the same order whatever the split, so the results are the same bits for any thread
/// count. They differ from a [`ContactList`](crate::ContactList) over the same pairs only in the
/// order of each particle's sum.
#[derive(Debug, Clone)]
pub struct GridContacts<C: Contact> {
    law: C,
    structure: GridStructure,
    families: Vec<Family<C::Params>>,
    /// Per block, the least and greatest column offset `o` at which the sweep's step `s`
    /// reaches the block's column `s + o` (0 for a family's `from` end, `di` for its `to` end).
    offsets: Vec<(isize, isize)>,
    /// The particles in no block (a lattice placed after other particles).
    uncovered: Vec<Range<usize>>,
    /// Columns by which a staged sweep advances a column before its first bond and completes
    /// it after its last ([`stage_distances`]).
    stage: (isize, isize),
    particles: usize,
    /// A damped law's dissipated power per family and `from` column at the last force
    /// evaluation ([`ForceTerm::evaluated_power`]).
    power: PowerSlots,
    /// The sweeps' plans ([`GridContacts::plan`]).
    plans: SweepPlans,
}

/// One power per (family, `from` column), each written by the one band that owns the column,
/// read in a fixed order: a sum independent of the thread count.
#[derive(Debug, Default)]
struct PowerSlots {
    /// Per family, its first slot.
    base: Vec<usize>,
    bits: Vec<std::sync::atomic::AtomicU64>,
}

impl Clone for PowerSlots {
    fn clone(&self) -> Self {
        use std::sync::atomic::{AtomicU64, Ordering};
        PowerSlots {
            base: self.base.clone(),
            bits: (self.bits.iter())
                .map(|b| AtomicU64::new(b.load(Ordering::Relaxed)))
                .collect(),
        }
    }
}

impl PowerSlots {
    fn new<P>(families: &[Family<P>]) -> Self {
        let mut base = Vec::with_capacity(families.len());
        let mut n = 0;
        for f in families {
            base.push(n);
            n += f.cols.len();
        }
        PowerSlots {
            base,
            bits: (0..n).map(|_| Default::default()).collect(),
        }
    }
    fn set(&self, family: usize, slot: usize, power: f64) {
        let b = &self.bits[self.base[family] + slot];
        b.store(power.to_bits(), std::sync::atomic::Ordering::Relaxed);
    }
    fn total(&self) -> f64 {
        (self.bits.iter())
            .map(|b| f64::from_bits(b.load(std::sync::atomic::Ordering::Relaxed)))
            .sum()
    }
}

/// Positions as a band's sweep sees them: owned by the only band, which advances them during the
/// sweep, or shared by several bands, advanced beforehand.
enum Positions<'p> {
    Owned(&'p mut [Vec2]),
    Shared(&'p [Vec2]),
}

impl Positions<'_> {
    fn get(&self) -> &[Vec2] {
        match self {
            Positions::Owned(p) => p,
            Positions::Shared(p) => p,
        }
    }
}

/// The integrator's part in a band's sweep: its updates, and the band's velocities, split like
/// the band's forces.
struct Staging<'s, 'v> {
    stages: &'s dyn Stages,
    vel: &'s mut [&'v mut [Vec2]],
}

/// Per block, the range of column offsets at which the families reach it (see
/// [`GridContacts::sweep_range`]); `(0, 0)` for a block no family reaches.
fn block_offsets(structure: &GridStructure) -> Vec<(isize, isize)> {
    (0..structure.blocks.len())
        .map(|b| {
            let reach = structure.families.iter().flat_map(|f| {
                let from = (f.from == b).then_some(0);
                let to = (f.to == b).then_some(f.di);
                from.into_iter().chain(to)
            });
            reach.fold(None, |acc: Option<(isize, isize)>, o| {
                Some(acc.map_or((o, o), |(lo, hi)| (lo.min(o), hi.max(o))))
            })
        })
        .map(|r| r.unwrap_or((0, 0)))
        .collect()
}

/// The ranges of `0..particles` in no block.
fn uncovered(blocks: &[GridBlock], particles: usize) -> Vec<Range<usize>> {
    let mut spans: Vec<Range<usize>> = blocks.iter().map(|b| b.base..b.base + b.len()).collect();
    spans.sort_by_key(|r| r.start);
    let mut gaps = Vec::new();
    let mut at = 0;
    for r in spans
        .into_iter()
        .chain(std::iter::once(particles..particles))
    {
        if r.start > at {
            gaps.push(at..r.start);
        }
        at = at.max(r.end);
    }
    gaps
}

impl<C: Contact> GridContacts<C> {
    /// The term for `structure` over `bodies` (`bodies[i]` describes particle `i`); per-bond
    /// parameters and contact distances are computed here, once.
    pub fn new(law: C, bodies: &[Body], structure: GridStructure) -> Result<Self> {
        Self::with_params(law, bodies, structure, |law, a, b| law.pair_params(a, b))
    }

    /// [`GridContacts::new`] with each bond's parameters from `params_of(law, a, b)` instead of
    /// [`Contact::pair_params`] (a damping constant per contact kind or material pair). It must
    /// be a function of the two bodies alone, as `pair_params` is: a family whose bonds all join
    /// the same two bodies is evaluated once.
    pub fn with_params(
        law: C,
        bodies: &[Body],
        structure: GridStructure,
        params_of: impl Fn(&C, &Body, &Body) -> Result<C::Params>,
    ) -> Result<Self> {
        structure.validate(bodies.len())?;
        let mut families = Vec::with_capacity(structure.families.len());
        for f in &structure.families {
            let (cols, rows) = f.ranges(&structure.blocks);
            let mut fam = Family {
                from: structure.blocks[f.from],
                to: structure.blocks[f.to],
                di: f.di,
                dj: f.dj,
                cols: cols.clone(),
                rows: rows.clone(),
                uniform: false,
                skip_separated: false,
                contact_distance: Vec::with_capacity(cols.len() * rows.len()),
                params: Vec::with_capacity(cols.len() * rows.len()),
            };
            let mut ends = Vec::with_capacity(cols.len() * rows.len());
            for i in cols {
                let (a0, b0) = fam.ends(i);
                ends.extend((0..rows.len()).map(|k| (a0 + k, b0 + k)));
            }
            // Pair constants are a function of the two bodies: one pair of bodies, one value.
            fam.uniform = ends.first().is_some_and(|&(a, b)| {
                ends.iter()
                    .all(|&(x, y)| bodies[x] == bodies[a] && bodies[y] == bodies[b])
            });
            let evaluated = if fam.uniform { &ends[..1] } else { &ends[..] };
            for &(a, b) in evaluated {
                let (ba, bb) = (&bodies[a], &bodies[b]);
                let d = law.contact_distance(ba, bb);
                if !(d.is_finite() && d > 0.0) {
                    return Err(DemError::invalid(
                        format!("contact distance of pair ({a}, {b})"),
                        d,
                        "must be finite and > 0",
                    ));
                }
                fam.contact_distance.push(d);
                fam.params.push(params_of(&law, ba, bb)?);
            }
            fam.skip_separated = skips_separated(&law, &fam.contact_distance);
            families.push(fam);
        }
        Ok(Self::assemble(law, structure, families, bodies.len()))
    }

    fn assemble(
        law: C,
        structure: GridStructure,
        families: Vec<Family<C::Params>>,
        particles: usize,
    ) -> Self {
        GridContacts {
            power: PowerSlots::new(&families),
            law,
            offsets: block_offsets(&structure),
            uncovered: uncovered(&structure.blocks, particles),
            stage: stage_distances(&structure.blocks),
            structure,
            families,
            particles,
            plans: SweepPlans::default(),
        }
    }

    /// The term over the sub-lattice `window` ([`GridStructure::window`], whose members it
    /// returns too), with this term's law and per-bond constants: what [`GridContacts::new`]
    /// gives over the members' bodies, without a law call or a body comparison per bond. A
    /// window of a uniform family is uniform; one of a per-bond family keeps the bonds' own
    /// constants (the same values, so the same forces). Growing an active set this way costs
    /// a copy of the window's constants instead of a rebuild from the bodies.
    pub fn window(&self, window: &[(Range<usize>, Range<usize>)]) -> (Self, Vec<usize>) {
        let (sub, members, origin) = self.structure.window_with_origin(window);
        let families = (sub.families.iter().zip(&self.families))
            .map(|(f, parent)| {
                let (cols, rows) = f.ranges(&sub.blocks);
                let (oi, oj) = origin[f.from];
                let at =
                    |i: usize, j: usize| ((i as isize + oi) as usize, (j as isize + oj) as usize);
                let gather = |values| parent.gather_bonds(values, &cols, &rows, at);
                let contact_distance = gather(&parent.contact_distance);
                Family {
                    from: sub.blocks[f.from],
                    to: sub.blocks[f.to],
                    di: f.di,
                    dj: f.dj,
                    cols: cols.clone(),
                    rows: rows.clone(),
                    uniform: parent.uniform,
                    skip_separated: skips_separated(&self.law, &contact_distance),
                    params: parent.gather_bonds(&parent.params, &cols, &rows, at),
                    contact_distance,
                }
            })
            .collect();
        let n = members.len();
        (Self::assemble(self.law.clone(), sub, families, n), members)
    }

    /// The structure.
    pub fn structure(&self) -> &GridStructure {
        &self.structure
    }

    /// The law.
    pub fn law(&self) -> &C {
        &self.law
    }

    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.families.iter().map(|f| f.len()).sum()
    }

    /// True when there is no contact.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The bands of columns of every block for `bands` threads: band `t` of block `b` is
    /// `⌊t·cols/bands⌋ .. ⌊(t+1)·cols/bands⌋`.
    fn band(block: &GridBlock, t: usize, bands: usize) -> Range<usize> {
        block.cols * t / bands..block.cols * (t + 1) / bands
    }

    /// How many bands to split the columns into.
    fn band_count(&self) -> usize {
        let min_cols = self
            .structure
            .blocks
            .iter()
            .map(|b| b.cols)
            .filter(|&c| c > 0)
            .min()
            .unwrap_or(0);
        if self.particles < PARALLEL_MIN_PARTICLES {
            1
        } else {
            rayon::current_num_threads().clamp(1, (min_cols / 4).max(1))
        }
    }

    /// The sweep of band `t` of `bands`: adds the forces of every bond with an end among the
    /// band's columns to those ends (`forces[b]` holds the band's columns of block `b`), the
    /// columns of all families side by side (see [`GridContacts::sweep_range`]), and with
    /// `staging` hands each of the band's columns to the integrator before its positions are
    /// first read (only when `pos` is owned: one band) and once its forces are complete. The
    /// sweep's order is the band's [`SweepPlan`], made once per band count and mode.
    #[allow(clippy::too_many_arguments)]
    fn sweep_band(
        &self,
        pos: &mut Positions,
        vel: &[Vec2],
        t: usize,
        bands: usize,
        forces: &mut [&mut [Vec2]],
        mut staging: Option<Staging>,
        scratch: &mut Vec<Vec2>,
    ) {
        let mode = match (&staging, &*pos) {
            (None, _) => PlanMode::Forces,
            (Some(_), Positions::Owned(_)) => PlanMode::Staged,
            (Some(_), Positions::Shared(_)) => PlanMode::Completing,
        };
        let plan = self.plans.get(bands, t, mode, || self.plan(t, bands, mode));
        let blocks = &self.structure.blocks;
        for op in plan.iter() {
            match *op {
                SweepOp::Advance { block, first, off } => {
                    let (Some(st), Positions::Owned(p)) = (staging.as_mut(), &mut *pos) else {
                        unreachable!("a staged plan runs with staging and owned positions")
                    };
                    let (b, rows) = (block as usize, blocks[block as usize].rows);
                    st.stages.before(
                        first,
                        &mut p[first..first + rows],
                        &mut st.vel[b][off..off + rows],
                        &forces[b][off..off + rows],
                    );
                    forces[b][off..off + rows].fill(Vec2::zeros());
                }
                SweepOp::Bonds { family, i, sink } => {
                    let at = (pos.get(), vel);
                    self.family_column(family as usize, at, i as usize, sink, forces, scratch);
                }
                SweepOp::Complete { block, first, off } => {
                    let st = staging
                        .as_mut()
                        .expect("a completing plan runs with staging");
                    let (b, rows) = (block as usize, blocks[block as usize].rows);
                    st.stages.after(
                        first,
                        &mut st.vel[b][off..off + rows],
                        &forces[b][off..off + rows],
                    );
                }
            }
        }
    }

    /// The operations of band `t`'s sweep in `mode`, in order: at each step `s` of
    /// [`GridContacts::sweep_range`], the band's columns to advance, every family's bonds from
    /// column `s` with an end in the band (and where their forces go), then the band's columns
    /// now complete.
    fn plan(&self, t: usize, bands: usize, mode: PlanMode) -> Vec<SweepOp> {
        let blocks = &self.structure.blocks;
        let own: Vec<Range<usize>> = blocks.iter().map(|b| Self::band(b, t, bands)).collect();
        let mut ops = Vec::new();
        let staged = mode != PlanMode::Forces;
        for s in self.sweep_range(&own, staged) {
            if mode == PlanMode::Staged {
                for (b, blk) in blocks.iter().enumerate() {
                    let c = s + self.offsets[b].1 + self.stage.0;
                    if let Some((first, r)) = own_column(blk, &own[b], c) {
                        ops.push(SweepOp::Advance {
                            block: b as u32,
                            first,
                            off: r.start,
                        });
                    }
                }
            }
            for (fi, (f, fam)) in self
                .structure
                .families
                .iter()
                .zip(&self.families)
                .enumerate()
            {
                if s >= 0
                    && fam.cols.contains(&(s as usize))
                    && let Some(sink) = column_sink(f, fam, s as usize, &own)
                {
                    ops.push(SweepOp::Bonds {
                        family: fi as u32,
                        i: s as u32,
                        sink,
                    });
                }
            }
            if staged {
                for (b, blk) in blocks.iter().enumerate() {
                    let c = s + self.offsets[b].0 - self.stage.1;
                    if let Some((first, r)) = own_column(blk, &own[b], c) {
                        ops.push(SweepOp::Complete {
                            block: b as u32,
                            first,
                            off: r.start,
                        });
                    }
                }
            }
        }
        ops
    }

    /// The sweep's steps for a band owning columns `own[b]` of each block `b`: at step `s` every
    /// family evaluates its bonds from column `s`, which reach columns `s + o` of a block for
    /// `o` in that block's [`GridContacts::offsets`]; so column `c` is first read at step
    /// `c − max o` and last written at `c − min o`; a staged sweep advances it at step
    /// `c − max o − lead` and completes it at `c − min o + lag` (see [`stage_distances`]). The
    /// range covers every bond with an end in the band, and with `staged` every column's
    /// staging steps.
    fn sweep_range(&self, own: &[Range<usize>], staged: bool) -> Range<isize> {
        let (lead, lag) = if staged { self.stage } else { (0, 0) };
        let (mut lo, mut hi) = (isize::MAX, isize::MIN);
        for (r, &(min_o, max_o)) in own.iter().zip(&self.offsets) {
            if !r.is_empty() {
                lo = lo.min(r.start as isize - max_o - lead);
                hi = hi.max(r.end as isize - min_o + lag);
            }
        }
        lo.min(hi)..hi
    }

    /// Adds the forces of family `fi`'s bonds from column `i` to their ends among the band's
    /// pieces, as `sink` (planned by [`column_sink`]) says.
    fn family_column(
        &self,
        fi: usize,
        (pos, vel): (&[Vec2], &[Vec2]),
        i: usize,
        sink: ColumnSink,
        pieces: &mut [&mut [Vec2]],
        scratch: &mut Vec<Vec2>,
    ) {
        let (f, fam) = (&self.structure.families[fi], &self.families[fi]);
        let len = fam.rows.len();
        let in_a = !matches!(sink, ColumnSink::To { .. });
        // A damped column's power is counted by the band that owns its `from` end only.
        let power = std::cell::Cell::new(0.0);
        let col = if C::USES_VELOCITY {
            let mut col = fam.column_at(pos, vel, i);
            col.power = in_a.then_some(&power);
            col
        } else {
            fam.column(pos, i)
        };
        match sink {
            ColumnSink::Both { off_a, off_b } => {
                let (oa, ob) = two_runs(pieces, f.from, off_a, f.to, off_b, len)
                    .expect("planned as disjoint runs");
                column(&self.law, &col, Sink::Both(oa, ob));
            }
            ColumnSink::Overlapping { off_a, off_b } => {
                // Both ends in one column of one block: the runs overlap.
                scratch.resize(len, Vec2::zeros());
                column(&self.law, &col, Sink::Store(scratch));
                sub_then_add(pieces[f.from], off_a, off_b, scratch);
            }
            ColumnSink::From { off_a } => {
                let oa = &mut pieces[f.from][off_a..off_a + len];
                column(&self.law, &col, Sink::From(oa));
            }
            ColumnSink::To { off_b } => {
                let ob = &mut pieces[f.to][off_b..off_b + len];
                column(&self.law, &col, Sink::To(ob));
            }
        }
        if C::USES_VELOCITY && in_a {
            self.power.set(fi, i - fam.cols.start, power.get());
        }
    }

    /// Splits `out` into each band's columns of each block: `result[t][b]`.
    fn split_bands<'o>(&self, out: &'o mut [Vec2], bands: usize) -> Vec<Vec<&'o mut [Vec2]>> {
        let blocks = &self.structure.blocks;
        // Cut points in ascending particle order, each tagged with (band, block).
        let mut cuts: Vec<(usize, usize, usize, usize)> = Vec::new();
        for (b, blk) in blocks.iter().enumerate() {
            for t in 0..bands {
                let r = Self::band(blk, t, bands);
                cuts.push((
                    blk.base + r.start * blk.rows,
                    blk.base + r.end * blk.rows,
                    t,
                    b,
                ));
            }
        }
        cuts.sort_unstable();
        let mut result: Vec<Vec<Option<&'o mut [Vec2]>>> = (0..bands)
            .map(|_| (0..blocks.len()).map(|_| None).collect())
            .collect();
        let mut rest = out;
        let mut at = 0;
        for (start, end, t, b) in cuts {
            let tail = std::mem::take(&mut rest);
            let (_, tail) = tail.split_at_mut(start - at);
            let (piece, tail) = tail.split_at_mut(end - start);
            result[t][b] = Some(piece);
            rest = tail;
            at = end;
        }
        result
            .into_iter()
            .map(|v| v.into_iter().map(|p| p.unwrap_or_default()).collect())
            .collect()
    }

    /// Calls `visit(a, b, force_on_b)` for every bond, family by family, column by column.
    fn for_each_force(&self, pos: &[Vec2], mut visit: impl FnMut(usize, usize, Vec2)) {
        let mut forces = Vec::new();
        for fam in &self.families {
            forces.resize(fam.rows.len(), Vec2::zeros());
            for i in fam.cols.clone() {
                let col = fam.column(pos, i);
                column(&self.law, &col, Sink::Store(&mut forces));
                for (k, &f) in forces.iter().enumerate() {
                    visit(col.a0 + k, col.b0 + k, f);
                }
            }
        }
    }
}

/// Whether a family's bonds may be skipped when separated: the law is compressive only and every
/// squared contact distance is a normal number ([`Family::skip_separated`]).
fn skips_separated<C: Contact>(law: &C, contact_distance: &[f64]) -> bool {
    law.compressive_only() && contact_distance.iter().all(|&d| (d * d).is_normal())
}

/// Where a column's bond forces go in a band's pieces: offsets into the `from` end's and the
/// `to` end's pieces (only those of ends inside the band).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ColumnSink {
    /// Both ends in the band, in disjoint runs.
    Both { off_a: usize, off_b: usize },
    /// Both ends in the band, in overlapping runs of one piece (both ends in one column).
    Overlapping { off_a: usize, off_b: usize },
    /// Only the `from` end in the band.
    From { off_a: usize },
    /// Only the `to` end in the band.
    To { off_b: usize },
}

/// Where the bonds of family `f` from column `i` go for a band owning columns `own[b]` of each
/// block; `None` when the column is empty or neither end is the band's.
fn column_sink<P>(
    f: &BondFamily,
    fam: &Family<P>,
    i: usize,
    own: &[Range<usize>],
) -> Option<ColumnSink> {
    let len = fam.rows.len();
    let ti = (i as isize + fam.di) as usize;
    let (band_a, band_b) = (&own[f.from], &own[f.to]);
    let (in_a, in_b) = (band_a.contains(&i), band_b.contains(&ti));
    if len == 0 || !(in_a || in_b) {
        return None;
    }
    let tj = (fam.rows.start as isize + fam.dj) as usize;
    let off_a = in_a.then(|| (i - band_a.start) * fam.from.rows + fam.rows.start);
    let off_b = in_b.then(|| (ti - band_b.start) * fam.to.rows + tj);
    Some(match (off_a, off_b) {
        (Some(off_a), Some(off_b)) => {
            let disjoint = f.from != f.to || off_a + len <= off_b || off_b + len <= off_a;
            if disjoint {
                ColumnSink::Both { off_a, off_b }
            } else {
                ColumnSink::Overlapping { off_a, off_b }
            }
        }
        (Some(off_a), None) => ColumnSink::From { off_a },
        (None, Some(off_b)) => ColumnSink::To { off_b },
        (None, None) => unreachable!("one end is in the band"),
    })
}

/// One operation of a band's sweep ([`GridContacts::plan`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SweepOp {
    /// Hand block `block`'s column starting at particle `first` (at `off` in the band's piece)
    /// to the integrator before its positions are first read, then zero its forces.
    Advance {
        block: u32,
        first: usize,
        off: usize,
    },
    /// Family `family`'s bonds from column `i`.
    Bonds {
        family: u32,
        i: u32,
        sink: ColumnSink,
    },
    /// Hand the column to the integrator once its forces are complete.
    Complete {
        block: u32,
        first: usize,
        off: usize,
    },
}

/// What a sweep does besides the forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PlanMode {
    /// Forces only.
    Forces,
    /// One band owning the positions: advances and completes each column.
    Staged,
    /// Several bands, positions advanced beforehand: completes each column.
    Completing,
}

/// The plans of a term's sweeps, made on first use for each band count, band and mode (a
/// window of the active set lives a few hundred steps; the plan replaces per-step bookkeeping
/// of every family's columns).
#[derive(Debug, Default)]
struct SweepPlans {
    plans: std::sync::Mutex<Vec<PlanEntry>>,
}

type PlanEntry = ((usize, usize, PlanMode), std::sync::Arc<[SweepOp]>);

impl Clone for SweepPlans {
    /// An empty cache: plans are remade on first use.
    fn clone(&self) -> Self {
        SweepPlans::default()
    }
}

impl SweepPlans {
    fn get(
        &self,
        bands: usize,
        t: usize,
        mode: PlanMode,
        make: impl FnOnce() -> Vec<SweepOp>,
    ) -> std::sync::Arc<[SweepOp]> {
        let key = (bands, t, mode);
        let found = {
            let plans = self.plans.lock().unwrap_or_else(|e| e.into_inner());
            plans
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, p)| p.clone())
        };
        found.unwrap_or_else(|| {
            let plan: std::sync::Arc<[SweepOp]> = make().into();
            let mut plans = self.plans.lock().unwrap_or_else(|e| e.into_inner());
            plans.push((key, plan.clone()));
            plan
        })
    }
}

/// Column `c` of `blk` when it is one of the band's columns `own`: its first particle, and its
/// particles' range in the band's piece of the block.
fn own_column(blk: &GridBlock, own: &Range<usize>, c: isize) -> Option<(usize, Range<usize>)> {
    let c = usize::try_from(c).ok().filter(|c| own.contains(c))?;
    let off = (c - own.start) * blk.rows;
    Some((blk.index(c, 0), off..off + blk.rows))
}

crate::multiversioned! {
    /// `out[off_a + k] −= v[k]` for every `k`, then `out[off_b + k] += v[k]`: a column's forces
    /// on its two ends when the two runs overlap (multiversioned: the default target's two-lane
    /// loops cost a tenth of the whole step).
    fn sub_then_add(out: &mut [Vec2], off_a: usize, off_b: usize, v: &[Vec2]) {
        let oa = &mut out[off_a..off_a + v.len()];
        oa.iter_mut().zip(v).for_each(|(o, v)| *o -= v);
        let ob = &mut out[off_b..off_b + v.len()];
        ob.iter_mut().zip(v).for_each(|(o, v)| *o += v);
    }
}

/// Two disjoint runs of `len` forces: at `off_a` in piece `a` and at `off_b` in piece `b`;
/// `None` when they overlap (the same piece, overlapping offsets).
fn two_runs<'p>(
    pieces: &'p mut [&mut [Vec2]],
    a: usize,
    off_a: usize,
    b: usize,
    off_b: usize,
    len: usize,
) -> Option<(&'p mut [Vec2], &'p mut [Vec2])> {
    if a != b {
        let (pa, pb) = if a < b {
            let (l, r) = pieces.split_at_mut(b);
            (&mut *l[a], &mut *r[0])
        } else {
            let (l, r) = pieces.split_at_mut(a);
            (&mut *r[0], &mut *l[b])
        };
        return Some((&mut pa[off_a..off_a + len], &mut pb[off_b..off_b + len]));
    }
    let piece = &mut *pieces[a];
    if off_a + len <= off_b {
        let (l, r) = piece.split_at_mut(off_b);
        Some((&mut l[off_a..off_a + len], &mut r[..len]))
    } else if off_b + len <= off_a {
        let (l, r) = piece.split_at_mut(off_a);
        Some((&mut r[..len], &mut l[off_b..off_b + len]))
    } else {
        None
    }
}

impl<C: Contact> ForceTerm for GridContacts<C> {
    fn name(&self) -> &str {
        self.law.name()
    }

    fn accumulate(&self, _t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        let bands = self.band_count();
        let mut pieces = self.split_bands(out, bands);
        if bands == 1 {
            let mut pos = Positions::Shared(pos);
            self.sweep_band(&mut pos, vel, 0, 1, &mut pieces[0], None, &mut Vec::new());
        } else {
            use rayon::prelude::*;
            pieces.par_iter_mut().enumerate().for_each(|(t, p)| {
                let mut pos = Positions::Shared(pos);
                self.sweep_band(&mut pos, vel, t, bands, p, None, &mut Vec::new());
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

    fn evaluated_power(&self) -> Option<f64> {
        C::USES_VELOCITY.then(|| self.power.total())
    }

    /// Column by column, family by family (the order of [`GridStructure::contacts`]): each
    /// column's power summed in bond order, the columns' sums then added in that order, so that
    /// the result is the same bits for any thread count (large lattices sum the columns on
    /// several threads, each column on one).
    fn dissipation_power(&self, pos: &[Vec2], vel: &[Vec2]) -> f64 {
        if !C::USES_VELOCITY {
            return 0.0;
        }
        let columns: Vec<(usize, usize)> = (self.families.iter().enumerate())
            .flat_map(|(f, fam)| fam.cols.clone().map(move |i| (f, i)))
            .collect();
        let power = |&(f, i): &(usize, usize)| {
            let col = self.families[f].column_at(pos, vel, i);
            kernel::column_power(&self.law, &col)
        };
        let sums: Vec<f64> = if self.band_count() > 1 {
            use rayon::prelude::*;
            columns.par_iter().map(power).collect()
        } else {
            columns.iter().map(power).collect()
        };
        sums.iter().sum()
    }

    /// One band: a single sweep that advances each column just before it is first read and
    /// completes it just after its last bond. Several bands: every band's particles are advanced
    /// first (each band its own, in parallel), then each band sweeps, completing its columns as
    /// it goes; a band's sweep reads the neighbouring band's edge columns, which must be
    /// advanced already.
    fn accumulate_staged(
        &self,
        _t: f64,
        pos: &mut [Vec2],
        vel: &mut [Vec2],
        out: &mut [Vec2],
        stages: &dyn Stages,
    ) -> bool {
        // A damped law reads velocities, which a band's neighbour may be completing while the
        // band reads them: the separate passes then.
        if self.particles < STAGED_MIN_PARTICLES || C::USES_VELOCITY {
            return false;
        }
        for r in &self.uncovered {
            stages.before(
                r.start,
                &mut pos[r.clone()],
                &mut vel[r.clone()],
                &out[r.clone()],
            );
            out[r.clone()].fill(Vec2::zeros());
        }
        let bands = self.band_count();
        {
            let mut forces = self.split_bands(out, bands);
            let mut vels = self.split_bands(vel, bands);
            if bands == 1 {
                let staging = Staging {
                    stages,
                    vel: &mut vels[0],
                };
                let mut pos = Positions::Owned(pos);
                self.sweep_band(
                    &mut pos,
                    &[],
                    0,
                    1,
                    &mut forces[0],
                    Some(staging),
                    &mut Vec::new(),
                );
            } else {
                use rayon::prelude::*;
                let mut positions = self.split_bands(pos, bands);
                let blocks = &self.structure.blocks;
                (positions.par_iter_mut().zip(&mut vels).zip(&mut forces))
                    .enumerate()
                    .for_each(|(t, ((p, v), f))| {
                        for (b, blk) in blocks.iter().enumerate() {
                            let first = blk.base + Self::band(blk, t, bands).start * blk.rows;
                            stages.before(first, p[b], v[b], f[b]);
                            f[b].fill(Vec2::zeros());
                        }
                    });
                drop(positions);
                let pos = &*pos;
                (forces.par_iter_mut().zip(&mut vels))
                    .enumerate()
                    .for_each(|(t, (f, v))| {
                        let staging = Staging { stages, vel: v };
                        let mut pos = Positions::Shared(pos);
                        let scratch = &mut Vec::new();
                        self.sweep_band(&mut pos, &[], t, bands, f, Some(staging), scratch);
                    });
            }
        }
        for r in &self.uncovered {
            stages.after(r.start, &mut vel[r.clone()], &out[r.clone()]);
        }
        true
    }

    fn potential_energy(&self, pos: &[Vec2]) -> f64 {
        let mut e = 0.0;
        for fam in &self.families {
            for i in fam.cols.clone() {
                let col = fam.column(pos, i);
                for (k, (a, b)) in col.a.iter().zip(col.b).enumerate() {
                    let c = if fam.uniform { 0 } else { k };
                    e += self.law.energy(&col.params[c], col.dc[c] - (b - a).norm());
                }
            }
        }
        e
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
        self.structure.contacts()
    }

    fn add_hessian(
        &self,
        pos: &[Vec2],
        geometric: crate::Geometric,
        out: &mut crate::Hessian,
    ) -> Result<()> {
        for fam in &self.families {
            for i in fam.cols.clone() {
                let col = fam.column(pos, i);
                for (k, (a, b)) in col.a.iter().zip(col.b).enumerate() {
                    let c = if fam.uniform { 0 } else { k };
                    let blk = crate::linear::contact_block(
                        &self.law,
                        &col.params[c],
                        col.dc[c],
                        b - a,
                        geometric,
                    );
                    if blk != crate::Mat2::zeros() {
                        out.add_pair(col.a0 + k, col.b0 + k, blk);
                    }
                }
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
        for fam in &self.families {
            for i in fam.cols.clone() {
                let (a0, b0) = fam.ends(i);
                let c0 = fam.column_start(i);
                for k in 0..fam.rows.len() {
                    let p = &fam.params[if fam.uniform { 0 } else { c0 + k }];
                    let (ma, mb) = crate::timestep::pair_masses(masses, a0 + k, b0 + k)?;
                    visit(crate::contact::law_impact(&self.law, p, ma, mb, speed)?);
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

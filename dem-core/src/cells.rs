//! A uniform cell grid over particle positions, for the neighbour search
//! ([`crate::NeighbourContacts`]) and the overlap guard of [`crate::Simulation`]: every pair of
//! particles closer than the cell size lies in the same or in adjacent cells, so a sweep over
//! each cell and half of its eight neighbours visits every such pair exactly once.
use crate::Vec2;
use std::ops::ControlFlow;

/// Particles binned into square cells of side `h`, stored as one index array per cell
/// (compressed rows), in the order the particles were given: the pair order of a sweep is a
/// function of the positions alone, whatever the thread count.
#[derive(Debug, Clone)]
pub(crate) struct CellGrid {
    origin: Vec2,
    h: f64,
    nx: usize,
    ny: usize,
    /// `start[c] .. start[c + 1]` indexes `items` for cell `c = cy·nx + cx`.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl CellGrid {
    /// Bins `members` (particle indices into `pos`) into cells of side at least `min_h`,
    /// enlarged by doubling until there are at most `max_cells` cells (a far-away striker must
    /// not make the grid huge). `None` when a position is not finite (the finiteness check of
    /// the simulation reports those) or `min_h` is not finite and > 0.
    pub(crate) fn new(pos: &[Vec2], members: &[u32], min_h: f64, max_cells: usize) -> Option<Self> {
        if !(min_h.is_finite() && min_h > 0.0) {
            return None;
        }
        let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        for &i in members {
            let p = pos[i as usize];
            if !(p.x.is_finite() && p.y.is_finite()) {
                return None;
            }
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
        if members.is_empty() {
            lo = Vec2::zeros();
            hi = Vec2::zeros();
        }
        let span = hi - lo;
        // Finite positions 1e308 apart have an infinite span: no grid (a blown-up state).
        if !(span.x.is_finite() && span.y.is_finite()) {
            return None;
        }
        let mut h = min_h;
        // Counted in floating point, so that a huge span cannot overflow the integer product.
        let (nx, ny) = loop {
            let nx = (span.x / h).floor() + 1.0;
            let ny = (span.y / h).floor() + 1.0;
            if nx * ny <= max_cells.max(1) as f64 {
                break (nx as usize, ny as usize);
            }
            h *= 2.0;
        };
        let mut grid = CellGrid {
            origin: lo,
            h,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            items: vec![0; members.len()],
        };
        // A counting sort by cell: stable, so each cell lists its particles in `members` order.
        let cells: Vec<u32> = members
            .iter()
            .map(|&i| grid.cell_of(pos[i as usize]) as u32)
            .collect();
        for &c in &cells {
            grid.start[c as usize + 1] += 1;
        }
        for c in 0..nx * ny {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (&i, &c) in members.iter().zip(&cells) {
            grid.items[fill[c as usize] as usize] = i;
            fill[c as usize] += 1;
        }
        Some(grid)
    }

    /// The cell side actually used, m (at least the `min_h` asked for).
    pub(crate) fn h(&self) -> f64 {
        self.h
    }

    fn coords(&self, p: Vec2) -> (usize, usize) {
        let cx = (((p.x - self.origin.x) / self.h) as usize).min(self.nx - 1);
        let cy = (((p.y - self.origin.y) / self.h) as usize).min(self.ny - 1);
        (cx, cy)
    }

    fn cell_of(&self, p: Vec2) -> usize {
        let (cx, cy) = self.coords(p);
        cy * self.nx + cx
    }

    fn cell(&self, cx: usize, cy: usize) -> &[u32] {
        let c = cy * self.nx + cx;
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// Calls `visit(i, j)` once for every unordered pair of binned particles in the same or in
    /// adjacent cells (so every pair closer than [`CellGrid::h`], and some farther), cell by cell
    /// in a fixed order; stops early when `visit` breaks, returning its value.
    pub(crate) fn for_each_pair<B>(
        &self,
        mut visit: impl FnMut(usize, usize) -> ControlFlow<B>,
    ) -> Option<B> {
        // Half of the eight neighbours, so that each pair of cells is met once.
        const HALF: [(isize, isize); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];
        for cy in 0..self.ny {
            for cx in 0..self.nx {
                let here = self.cell(cx, cy);
                for (k, &i) in here.iter().enumerate() {
                    for &j in &here[k + 1..] {
                        if let ControlFlow::Break(b) = visit(i as usize, j as usize) {
                            return Some(b);
                        }
                    }
                }
                for (dx, dy) in HALF {
                    let (ox, oy) = (cx as isize + dx, cy as isize + dy);
                    if ox < 0 || oy < 0 || ox as usize >= self.nx || oy as usize >= self.ny {
                        continue;
                    }
                    let there = self.cell(ox as usize, oy as usize);
                    for &i in here {
                        for &j in there {
                            if let ControlFlow::Break(b) = visit(i as usize, j as usize) {
                                return Some(b);
                            }
                        }
                    }
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pair closer than the cell side is visited, exactly once, against a brute-force
    /// loop over all pairs; a cap on the cell count enlarges the cells instead of missing pairs.
    #[test]
    fn visits_every_close_pair_once() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let pos: Vec<Vec2> = (0..400)
            .map(|_| Vec2::new(uniform() * 1.0, uniform() * 0.5 - 3.0))
            .collect();
        let members: Vec<u32> = (0..400).collect();
        for (h, cap) in [(0.05, 10_000), (0.05, 7), (0.2, 10_000)] {
            let grid = CellGrid::new(&pos, &members, h, cap).unwrap();
            assert!(grid.h() >= h && grid.nx * grid.ny <= cap);
            let mut seen = std::collections::HashSet::new();
            grid.for_each_pair::<()>(|i, j| {
                assert!(seen.insert((i.min(j), i.max(j))), "pair ({i}, {j}) twice");
                ControlFlow::Continue(())
            });
            for i in 0..400 {
                for j in i + 1..400 {
                    if (pos[i] - pos[j]).norm() < grid.h() {
                        assert!(seen.contains(&(i, j)), "missed ({i}, {j}) at h {h}");
                    }
                }
            }
        }
        let mut bad = pos.clone();
        bad[3].y = f64::NAN;
        assert!(CellGrid::new(&bad, &members, 0.05, 100).is_none());
        // A blown-up state: spans far beyond any cell count, or beyond the largest float.
        bad[3].y = 1e300;
        let grid = CellGrid::new(&bad, &members, 0.05, 100).unwrap();
        assert!(grid.nx * grid.ny <= 100);
        bad[4].y = -1e308;
        bad[3].y = 1e308;
        assert!(CellGrid::new(&bad, &members, 0.05, 100).is_none());
    }
}

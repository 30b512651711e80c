//! Lattice topology: contact lists are valid, unique and complete (exactly the touching pairs),
//! the coordination numbers are the expected ones, the ideal lattices have zero initial overlap,
//! and the 100 × 100 crystal has the expected particle and contact counts.
mod common;

use common::proptest_config;
use dem_core::{Lattice, Site};
use dem_lattices::{CYLINDER, CenteredSquare, Chain, Hexagonal, SPHERE};
use proptest::prelude::*;
use std::collections::HashSet;

/// Relative tolerance on "just touching": positions are sums of a few multiples of R, so the
/// distance of touching neighbours equals the sum of radii to a few ulps.
const TOUCH_TOL: f64 = 1e-12;

/// Checks a lattice's contact list and returns the coordination (number of contacts) of each site.
fn check_topology<L: Lattice>(lat: &L) -> Result<Vec<Vec<usize>>, TestCaseError> {
    let sites: Vec<Site> = lat.sites();
    let contacts = lat.contacts();
    let n = sites.len();
    let mut seen = HashSet::new();
    let mut neighbours = vec![Vec::new(); n];
    for &[a, b] in &contacts {
        prop_assert!(a < n && b < n, "contact ({a}, {b}) out of range (n = {n})");
        prop_assert_ne!(a, b, "self contact");
        // Unordered uniqueness: (a, b) and (b, a) count as the same contact.
        prop_assert!(
            seen.insert((a.min(b), a.max(b))),
            "contact ({a}, {b}) listed twice"
        );
        neighbours[a].push(b);
        neighbours[b].push(a);
        let sum = sites[a].radius + sites[b].radius;
        let dist = (sites[a].position - sites[b].position).norm();
        prop_assert!(
            ((dist - sum) / sum).abs() <= TOUCH_TOL,
            "contact ({a}, {b}): overlap {:e} of {sum:e}",
            sum - dist
        );
    }
    // Completeness: no pair outside the list touches or overlaps.
    for a in 0..n {
        for b in a + 1..n {
            if seen.contains(&(a, b)) {
                continue;
            }
            let sum = sites[a].radius + sites[b].radius;
            let dist = (sites[a].position - sites[b].position).norm();
            prop_assert!(
                dist > sum * (1.0 + 1e-9),
                "sites {a}, {b} touch but are not listed"
            );
        }
    }
    // The grouping by species is a partition of the list, with correct keys.
    let groups = lat.contacts_by_species();
    let total: usize = groups.iter().map(|(_, v)| v.len()).sum();
    prop_assert_eq!(total, contacts.len());
    for ((s1, s2), pairs) in &groups {
        prop_assert!(s1 <= s2);
        for &[a, b] in pairs {
            let (x, y) = (sites[a].species, sites[b].species);
            prop_assert_eq!((x.min(y), x.max(y)), (*s1, *s2));
        }
    }
    Ok(neighbours)
}

proptest! {
    #![proptest_config(proptest_config(64, "proptest-regressions/lattice_topology.txt"))]

    #[test]
    fn centered_square_topology(nx in 0usize..9, ny in 0usize..9, intruders: bool, r in 1e-3..0.1f64) {
        let lat = CenteredSquare { intruders, ..CenteredSquare::new(nx, ny, r) };
        let nb = check_topology(&lat)?;
        let sites = lat.sites();
        prop_assert_eq!(sites.len(), lat.n_spheres() + lat.n_cylinders());
        for x in 1..=nx {
            for y in 1..=ny {
                let s = lat.sphere_index(x, y).unwrap();
                prop_assert_eq!(sites[s].position, lat.sphere_position(x, y));
                prop_assert_eq!(sites[s].species, SPHERE);
                let spheres = nb[s].iter().filter(|&&o| sites[o].species == SPHERE).count();
                let cylinders = nb[s].len() - spheres;
                let expect_s = [x > 1, x < nx, y > 1, y < ny].iter().filter(|&&b| b).count();
                let mut expect_c = 0;
                for (i, j) in [(x - 1, y - 1), (x - 1, y), (x, y - 1), (x, y)] {
                    if intruders && i >= 1 && i < nx && j >= 1 && j < ny {
                        expect_c += 1;
                    }
                }
                prop_assert_eq!(spheres, expect_s, "sphere ({}, {}) sphere neighbours", x, y);
                prop_assert_eq!(cylinders, expect_c, "sphere ({}, {}) cylinder neighbours", x, y);
                if x > 1 && x < nx && y > 1 && y < ny {
                    // Interior: 4 spheres (lattice directions) + 4 cylinders (diagonals), or 4 + 0.
                    prop_assert_eq!((spheres, cylinders), (4, if intruders { 4 } else { 0 }));
                }
            }
        }
        for i in 1..nx {
            for j in 1..ny {
                if let Some(c) = lat.cylinder_index(i, j) {
                    prop_assert_eq!(sites[c].species, CYLINDER);
                    prop_assert_eq!(sites[c].radius, lat.intruder_radius());
                    // Every cylinder touches exactly its four corner spheres.
                    prop_assert_eq!(nb[c].len(), 4);
                    prop_assert!(nb[c].iter().all(|&o| sites[o].species == SPHERE));
                }
            }
        }
    }

    #[test]
    fn hexagonal_topology(nx in 0usize..9, ny in 0usize..9, r in 1e-3..0.1f64) {
        let lat = Hexagonal { nx, ny, radius: r };
        let nb = check_topology(&lat)?;
        for j in 0..ny {
            for i in 0..nx {
                let s = j * nx + i;
                prop_assert!(nb[s].len() <= 6);
                if i >= 1 && i + 1 < nx && j >= 1 && j + 1 < ny {
                    prop_assert_eq!(nb[s].len(), 6, "interior site ({}, {})", i, j);
                }
            }
        }
    }

    #[test]
    fn chain_topology(n in 0usize..40, r in 1e-3..0.1f64) {
        let lat = Chain { n, radius: r };
        let nb = check_topology(&lat)?;
        prop_assert_eq!(lat.contacts().len(), n.saturating_sub(1));
        for (s, v) in nb.iter().enumerate() {
            let expect = if n == 1 { 0 } else if s == 0 || s + 1 == n { 1 } else { 2 };
            prop_assert_eq!(v.len(), expect);
        }
    }
}

#[test]
fn crystal_100_by_100_counts() {
    let lat = CenteredSquare::new(100, 100, common::R);
    let sites = lat.sites();
    let contacts = lat.contacts();
    assert_eq!(sites.len(), 19_801);
    assert_eq!(lat.n_spheres(), 10_000);
    assert_eq!(lat.n_cylinders(), 9_801);
    assert_eq!(contacts.len(), 59_004);
    let groups = lat.contacts_by_species();
    let count = |key| {
        groups
            .iter()
            .find(|(k, _)| *k == key)
            .map_or(0, |(_, v)| v.len())
    };
    // 2 · 100 · 99 sphere–sphere contacts and 4 · 99² sphere–cylinder contacts.
    assert_eq!(count((SPHERE, SPHERE)), 19_800);
    assert_eq!(count((SPHERE, CYLINDER)), 39_204);
    assert_eq!(count((CYLINDER, CYLINDER)), 0);
    // Unique, and every one just touching (the brute-force completeness check is for small sizes).
    let unique: HashSet<_> = contacts
        .iter()
        .map(|&[a, b]| (a.min(b), a.max(b)))
        .collect();
    assert_eq!(unique.len(), contacts.len());
    for &[a, b] in &contacts {
        let sum = sites[a].radius + sites[b].radius;
        let dist = (sites[a].position - sites[b].position).norm();
        assert!(((dist - sum) / sum).abs() <= TOUCH_TOL);
    }
}

#[test]
fn ideal_crystal_is_force_free() {
    // Zero overlap everywhere: no force and no stored energy in the assembled system.
    use dem_core::ForceEval;
    let (_, state, model) = common::crystal(8, 6, common::ptfe());
    let mut f = vec![dem_core::Vec2::zeros(); state.len()];
    model.eval_forces(0.0, state.pos(), state.vel(), &mut f);
    // A residual overlap of a few ulps of 2R gives at most k·(1e-17 m)^{3/2} ~ 1e-15 N.
    let max_f = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(
        max_f < 1e-12,
        "largest force in the ideal crystal: {max_f:e} N"
    );
    assert!(model.potential_energy(&state) < 1e-25);
}

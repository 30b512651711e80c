//! The precompressed crystal of `crystal --precompression F` (`[boundaries] precompression_n`):
//! the scene's crystal in a box of four flat walls (the box's material; the struck wall with
//! its opening for the striker), the walls pushing with `F` per row or column of spheres they
//! touch, solved to static equilibrium ([`dem_core::statics`], largest net force ≤ 1e-9 F), then
//! held where they came to rest while the striker hits.
//!
//! Why the walls are held after the solve: held at the equilibrium positions they carry exactly
//! the static load, so the crystal starts at rest; during the impact they behave as the rigid
//! box of an experiment's frame clamped after pressing (the load is not kept constant).
//!
//! The striker is placed touching the two middle edge spheres at their equilibrium positions
//! (zero overlap: time zero is still the moment of impact).
use crate::model::assemble::{Assembled, BoxWalls, assemble_with_placed};
use crate::model::error::{AppError, AppResult};
use crate::model::realization::Realization;
use crate::model::scene::Resolved;
use dem_contacts::{Hertz, HertzSphereWall, TensionCutoff};
use dem_core::statics::{self, Equilibrium};
use dem_core::{
    Body, Contact, Lattice, PressedWalls, StaticOptions, Vec2, Wall, WallLoad, WallPair,
};
use dem_lattices::CYLINDER;

/// Largest net force on any particle or wall at equilibrium, as a fraction of `F` (unless the
/// rounding of the positions is larger: [`crate::model::precompression::pressed_tolerance`],
/// warned about at resolve time).
pub const TOLERANCE: f64 = 1e-9;

/// The overlaps and forces of one family of contacts at equilibrium (closed contacts only).
#[derive(Debug, Clone, PartialEq)]
pub struct FamilyStats {
    /// `sphere-sphere`, `sphere-cylinder` or `wall`.
    pub family: &'static str,
    /// Closed contacts.
    pub count: usize,
    /// Smallest, mean and largest overlap, m.
    pub overlap_m: [f64; 3],
    /// Smallest, mean and largest force, N.
    pub force_n: [f64; 3],
}

/// A solved precompressed crystal.
#[derive(Debug, Clone)]
pub struct PressedCrystal {
    /// The load per row or column, N.
    pub force_per_row: f64,
    /// The assembled system at equilibrium, striker touching, walls held.
    pub assembled: Assembled,
    /// The walls at equilibrium: bottom, top, far, struck (as the box numbers them).
    pub walls: [Wall; 4],
    /// The force each of those walls carries, N.
    pub wall_forces: [f64; 4],
    /// Largest net force on a particle, N.
    pub particle_residual: f64,
    /// Largest `|force − load|` of a wall, N.
    pub wall_residual: f64,
    /// Newton steps.
    pub steps: usize,
    /// The largest net force allowed, N.
    pub tolerance: f64,
    /// Per family, its overlaps and forces.
    pub families: Vec<FamilyStats>,
}

/// The box of a precompressed crystal: the scene's wall material, all four sides closed.
fn pressed_box(s: &Resolved) -> AppResult<BoxWalls> {
    let (material, gap) = s.walls.ok_or_else(|| {
        AppError::invalid(
            "boundaries.precompression_n",
            crate::model::error::num(s.precompression.unwrap_or(f64::NAN)),
            "only with boundaries.kind = \"box\" (the walls push; --box on the command line)",
        )
    })?;
    Ok(BoxWalls {
        material,
        gap,
        struck_wall: true,
    })
}

/// Solves the scene's crystal under its precompression and assembles the impact from the
/// equilibrium. Fails when the scene has no precompression or no box, or the solver does not
/// reach the tolerance (the error gives the residual).
pub fn assemble_pressed(s: &Resolved) -> AppResult<PressedCrystal> {
    let f = s.precompression.ok_or_else(|| {
        AppError::invalid("boundaries.precompression_n", "(missing)", "a force > 0 N")
    })?;
    let w = pressed_box(s)?;
    let realization = Realization::nominal(s);
    let free_crystal = assemble_with_placed(s, &realization, None)?;
    let (eq, edge_walls, tolerance) = solve(s, &free_crystal, &w, f)?;
    let placed = [
        eq.walls[1][0],
        eq.walls[1][1],
        eq.walls[0][1],
        eq.walls[0][0],
    ];
    let wall_forces = [
        eq.wall_forces[1][0],
        eq.wall_forces[1][1],
        eq.wall_forces[0][1],
        eq.wall_forces[0][0],
    ];
    let mut a = assemble_with_placed(s, &realization, Some((w, placed)))?;
    let striker = a.striker;
    let touched = (a.sphere(1, s.ny / 2), a.sphere(1, s.ny / 2 + 1));
    {
        let (_, pos, _, _) = a.state.kinematics_mut();
        for (i, p) in pos.iter_mut().enumerate() {
            if Some(i) != striker {
                *p = eq.state.pos()[i];
            }
        }
        // With a force history there is no striker body to place.
        if let Some(k) = striker {
            pos[k] = striker_position(s.radius + s.striker.radius, pos[touched.0], pos[touched.1]);
        }
    }
    let families = families(s, &a, &edge_walls, &placed)?;
    Ok(PressedCrystal {
        force_per_row: f,
        assembled: a,
        walls: placed,
        wall_forces,
        particle_residual: eq.particle_residual,
        wall_residual: eq.wall_residual,
        steps: eq.steps,
        tolerance,
        families,
    })
}

/// The edge spheres of each wall: bottom, top, far, struck.
fn edge_spheres(s: &Resolved, a: &Assembled) -> [Vec<usize>; 4] {
    let column = |x: usize| (1..=s.ny).map(|y| a.sphere(x, y)).collect::<Vec<_>>();
    let row = |y: usize| (1..=s.nx).map(|x| a.sphere(x, y)).collect::<Vec<_>>();
    [row(1), row(s.ny), column(s.nx), column(1)]
}

/// Newton from the uniform squeeze (every sphere–sphere contact at `(F/k_ss)^{2/3}`, the walls
/// at `(F/k_sw)^{2/3}`), the striker held out of reach.
fn solve(
    s: &Resolved,
    a: &Assembled,
    w: &BoxWalls,
    f: f64,
) -> AppResult<(Equilibrium, [Vec<usize>; 4], f64)> {
    let r = s.radius;
    let sphere = Body::sphere(r, s.sphere).map_err(AppError::Model)?;
    let wall_body = Body::wall(w.material).map_err(AppError::Model)?;
    let kss = Hertz
        .pair_params(&sphere, &sphere)
        .map_err(AppError::Model)?
        .k;
    let ksw = (HertzSphereWall.pair_params(&sphere, &wall_body))
        .map_err(AppError::Model)?
        .k;
    let (dss, dsw) = ((f / kss).powf(2.0 / 3.0), (f / ksw).powf(2.0 / 3.0));
    let centre = Vec2::new((s.nx - 1) as f64 * r, 0.0);
    let squeeze = (2.0 * r - dss) / (2.0 * r);
    let mut start = a.state.clone();
    {
        let (_, pos, _, _) = start.kinematics_mut();
        for (i, p) in pos.iter_mut().enumerate() {
            *p = if Some(i) == a.striker {
                Vec2::new(-10.0 * r, 0.0)
            } else {
                centre + (*p - centre) * squeeze
            };
        }
    }
    let half =
        Vec2::new((s.nx - 1) as f64 * r, (s.ny - 1) as f64 * r) * squeeze + Vec2::repeat(r - dsw);
    let edges = edge_spheres(s, a);
    let mut touching: Vec<usize> = edges.iter().flatten().copied().collect();
    touching.sort_unstable();
    touching.dedup();
    let pairs = vec![
        WallPair {
            centre,
            normal: Vec2::new(1.0, 0.0),
            half_width: half.x,
            load: WallLoad::Force(f * s.ny as f64),
        },
        WallPair {
            centre,
            normal: Vec2::new(0.0, 1.0),
            half_width: half.y,
            load: WallLoad::Force(f * s.nx as f64),
        },
    ];
    let law = TensionCutoff(HertzSphereWall);
    let pressed =
        PressedWalls::new(law, &a.bodies, pairs, &wall_body, &touching).map_err(AppError::Model)?;
    let free: Vec<bool> = (0..2 * start.len())
        .map(|d| Some(d / 2) != a.striker)
        .collect();
    let (tolerance, _) =
        crate::model::precompression::pressed_tolerance(r, s.sphere, w.material, f, s.nx, s.ny)?;
    let options = StaticOptions {
        tolerance,
        max_steps: 60,
    };
    let eq = statics::solve(&a.model, &start, &free, &pressed, options).map_err(AppError::Model)?;
    Ok((eq, edges, tolerance))
}

/// The striker's centre touching both middle edge spheres (`ny/2`, `ny/2 + 1` of column 1) with
/// zero overlap, on the far side from the crystal: `contact` is the centre distance of a touch,
/// the sphere's radius plus the striker's (a striker of its own radius, [`crate::model::striker`]).
fn striker_position(contact: f64, p: Vec2, q: Vec2) -> Vec2 {
    let mid = (p + q) / 2.0;
    let half = (q - p).norm() / 2.0;
    let along = (q - p) / (2.0 * half);
    // The perpendicular pointing away from the crystal (−x).
    let mut out = Vec2::new(along.y, -along.x);
    if out.x > 0.0 {
        out = -out;
    }
    mid + out * (contact * contact - half * half).sqrt()
}

fn stats(family: &'static str, pairs: &[(f64, f64)]) -> FamilyStats {
    let n = pairs.len().max(1) as f64;
    let fold = |get: fn(&(f64, f64)) -> f64| {
        let lo = pairs.iter().map(get).fold(f64::INFINITY, f64::min);
        let hi = pairs.iter().map(get).fold(f64::NEG_INFINITY, f64::max);
        let mean = pairs.iter().map(get).sum::<f64>() / n;
        [lo, mean, hi]
    };
    FamilyStats {
        family,
        count: pairs.len(),
        overlap_m: fold(|p| p.0),
        force_n: fold(|p| p.1),
    }
}

/// Overlaps and forces of the closed contacts, per family.
fn families(
    s: &Resolved,
    a: &Assembled,
    edges: &[Vec<usize>; 4],
    walls: &[Wall; 4],
) -> AppResult<Vec<FamilyStats>> {
    let pos = a.state.pos();
    let law = TensionCutoff(Hertz);
    let (mut ss, mut sc) = (Vec::new(), Vec::new());
    for [i, j] in a.lattice.contacts() {
        let (bi, bj) = (&a.bodies[i], &a.bodies[j]);
        let p = law.pair_params(bi, bj).map_err(AppError::Model)?;
        let overlap = law.contact_distance(bi, bj) - (pos[j] - pos[i]).norm();
        if overlap > 0.0 {
            let cyl = a.state.species()[i] == CYLINDER || a.state.species()[j] == CYLINDER;
            let to = if cyl { &mut sc } else { &mut ss };
            to.push((overlap, law.force(&p, overlap)));
        }
    }
    let wl = TensionCutoff(HertzSphereWall);
    let wall_body =
        Body::wall(s.walls.map(|w| w.0).unwrap_or(s.sphere)).map_err(AppError::Model)?;
    let mut wall = Vec::new();
    for (wall_k, spheres) in walls.iter().zip(edges) {
        for &i in spheres {
            let p = wl
                .pair_params(&a.bodies[i], &wall_body)
                .map_err(AppError::Model)?;
            let overlap = a.bodies[i].radius - (pos[i] - wall_k.point).dot(&wall_k.normal);
            if overlap > 0.0 {
                wall.push((overlap, wl.force(&p, overlap)));
            }
        }
    }
    let mut out = vec![stats("sphere-sphere", &ss)];
    if s.intruders {
        out.push(stats("sphere-cylinder", &sc));
    }
    out.push(stats("wall", &wall));
    Ok(out)
}

impl PressedCrystal {
    /// The summary's `precompression` block.
    pub fn to_json(&self) -> serde_json::Value {
        let fam: Vec<serde_json::Value> = (self.families.iter())
            .map(|f| {
                serde_json::json!({
                    "family": f.family,
                    "closed_contacts": f.count,
                    "overlap_m": {"min": f.overlap_m[0], "mean": f.overlap_m[1], "max": f.overlap_m[2]},
                    "force_n": {"min": f.force_n[0], "mean": f.force_n[1], "max": f.force_n[2]},
                })
            })
            .collect();
        serde_json::json!({
            "force_per_row_n": self.force_per_row,
            "definition": "each wall pushes with force_per_row_n per row (x walls) or column (y walls) of spheres it touches; solved to static equilibrium (Newton on the exact Hessian, no-tension contacts) to the largest net force <= 1e-9 x force_per_row_n, then the walls are held where they came to rest",
            "walls": ["bottom", "top", "far", "struck"],
            "wall_forces_n": self.wall_forces,
            "wall_positions_m": self.walls.iter().map(|w| [w.point.x, w.point.y]).collect::<Vec<_>>(),
            "tolerance_n": self.tolerance,
            "tolerance_rule": "1e-9 x force_per_row_n, or 6 K ulp(x) (the rounding of the positions, K the stiffest contact's tangent stiffness) where that is larger (then warned)",
            "largest_net_force_n": self.particle_residual,
            "largest_wall_force_error_n": self.wall_residual,
            "newton_steps": self.steps,
            "families": fam,
        })
    }
}

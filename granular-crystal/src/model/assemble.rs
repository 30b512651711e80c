//! Scene → system: bodies, positions, one Hertz contact list (sphere–sphere and sphere–cylinder
//! alike, `k` per contact computed once here, damped when the scene says so, each contact with
//! its own dashpot constant from the scene's per-pair table), optional box walls, and the
//! striker.
//!
//! Geometry: the mirror line of the crystal is exactly `y = 0`. Sphere `(X, Y)` sits at
//! `x = 2(X−1)R`, `y = (2Y − ny − 1)R`, computed as an integer times `R`, so that the mirror image
//! `Y ↔ ny + 1 − Y` of every position is its exact negative (the symmetry test relies on it).
//! The striker's centre is at `(−√3 R, 0)` (for a striker of its own radius `R_s`,
//! `(−√((R + R_s)² − R²), 0)`, see [`crate::model::striker`]): it touches the two middle edge
//! spheres with zero overlap, so time zero is the moment of impact.
use crate::model::damping::{Damping, Kind};
use crate::model::error::{AppError, AppResult};
use crate::model::realization::Realization;
use crate::model::scene::Resolved;
use dem_contacts::{Hertz, HertzParams, HertzSphereWall, TensionCutoff};
use dem_core::{Body, Contact, ForceModel, Lattice, Material, State, SystemBuilder, Vec2, Wall};
use dem_lattices::{CYLINDER, CenteredSquare, SPHERE};

/// Species id of the striker.
pub const STRIKER: u32 = 2;

/// A contact's stiffness constant and reduced mass (for choosing the time step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactScale {
    /// Hertz constant `k`, N/m^{3/2}.
    pub k: f64,
    /// Reduced mass `m₁m₂/(m₁+m₂)` (the particle's mass against a wall), kg.
    pub mu: f64,
}

/// An assembled crystal.
#[derive(Debug, Clone)]
pub struct Assembled {
    /// Initial state (t = 0, the impact).
    pub state: State,
    /// Forces.
    pub model: ForceModel,
    /// Topology and indexing.
    pub lattice: CenteredSquare,
    /// Index of the striker (`None` with a force history: no striker body).
    pub striker: Option<usize>,
    /// Bodies, indexed like particles.
    pub bodies: Vec<Body>,
    /// Per contact (walls included): `k` and reduced mass.
    pub scales: Vec<ContactScale>,
    /// The striker's contact with an edge sphere.
    pub striker_contact: ContactScale,
}

impl Assembled {
    /// Particle index of sphere `(X, Y)`.
    pub fn sphere(&self, x: usize, y: usize) -> usize {
        self.lattice
            .sphere_index(x, y)
            .expect("sensor positions are validated against the lattice")
    }
}

impl Assembled {
    /// Each particle's lattice indices `[X, Y]`, as the trajectories carry them: a sphere its
    /// own (1-based, X from the struck edge, as the paper numbers them), a cylinder those of its
    /// cell (the cell between columns `X`, `X+1` and rows `Y`, `Y+1`, i.e. of the sphere at its
    /// lower left corner), the striker `[0, 0]` (it is no lattice site). Walls are not particles.
    pub fn lattice_indices(&self) -> Vec<[i32; 2]> {
        let (nx, ny) = (self.lattice.nx, self.lattice.ny);
        let mut ix = vec![[0, 0]; self.state.len()];
        for x in 1..=nx {
            for y in 1..=ny {
                ix[self.sphere(x, y)] = [x as i32, y as i32];
            }
        }
        for i in 1..nx {
            for j in 1..ny {
                if let Some(c) = self.lattice.cylinder_index(i, j) {
                    ix[c] = [i as i32, j as i32];
                }
            }
        }
        if let Some(k) = self.striker {
            ix[k] = [0, 0];
        }
        ix
    }
}

/// Position of sphere `(X, Y)` (1-based) with the mirror line at `y = 0`.
pub fn sphere_position(x: usize, y: usize, ny: usize, r: f64) -> Vec2 {
    Vec2::new(
        (2 * (x - 1)) as f64 * r,
        (2 * y as i64 - ny as i64 - 1) as f64 * r,
    )
}

/// Position of the cylinder in cell `(i, j)` (1-based).
pub fn cylinder_position(i: usize, j: usize, ny: usize, r: f64) -> Vec2 {
    Vec2::new(
        (2 * i - 1) as f64 * r,
        (2 * j as i64 - ny as i64) as f64 * r,
    )
}

/// The contact scale of bodies `a` and `b` under `law`: its Hertz constant and the reduced mass
/// (a wall, of infinite mass, leaves the other body's).
pub fn scale(
    law: &impl Contact<Params = HertzParams>,
    a: &Body,
    b: &Body,
) -> AppResult<ContactScale> {
    let p = law.pair_params(a, b).map_err(AppError::Model)?;
    Ok(ContactScale {
        k: p.k,
        mu: dem_core::reduced_mass(a.mass, b.mass),
    })
}

/// The confining box: flat walls at the nominal crystal's outline plus `gap`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxWalls {
    /// Wall material.
    pub material: Material,
    /// Clearance between each wall and the nominal crystal's outer spheres, m.
    pub gap: f64,
    /// Also close the struck edge (`x = −R − gap`) with a wall that has an opening for the
    /// striker on the mid-line: wider than the striker's section in the wall's plane (`1.37 R`
    /// at the moment of impact) and narrower than a sphere, so that every X1 sphere, the two the
    /// striker hits included, still rests on the wall (the two middle ones on the opening's rims)
    /// and the striker never touches it. Without it the struck edge is open (three walls).
    pub struck_wall: bool,
}

/// The scene's own box, if it has one: three walls, or four (the struck edge closed too) for a
/// precompressed crystal ([`crate::model::pressed`], whose walls then sit where they came to rest).
pub fn scene_walls(s: &Resolved) -> Option<BoxWalls> {
    s.walls.map(|(material, gap)| BoxWalls {
        material,
        gap,
        struck_wall: s.precompression.is_some(),
    })
}

/// Builds the system of a resolved scene: the ideal crystal, free or in the scene's three-wall box.
pub fn assemble(s: &Resolved) -> AppResult<Assembled> {
    assemble_with(s, &Realization::nominal(s), scene_walls(s))
}

/// Builds the system of a resolved scene with the radii of `realization` (spheres on the ideal
/// sites whatever their radii: the gaps and overlaps this leaves are what settling resolves) and
/// the given walls. Masses follow the radii; every contact's `k` comes from its own pair of radii.
pub fn assemble_with(
    s: &Resolved,
    realization: &Realization,
    walls: Option<BoxWalls>,
) -> AppResult<Assembled> {
    assemble_inner(s, realization, walls, None)
}

/// [`assemble_with`] with the box's four walls (bottom, top, far, struck) placed where given
/// instead of at the nominal outline plus the gap (a precompressed crystal's walls where they
/// came to rest: [`crate::model::pressed`]); `None`: no walls.
pub fn assemble_with_placed(
    s: &Resolved,
    realization: &Realization,
    walls: Option<(BoxWalls, [Wall; 4])>,
) -> AppResult<Assembled> {
    match walls {
        Some((w, placed)) => assemble_inner(s, realization, Some(w), Some(placed)),
        None => assemble_inner(s, realization, None, None),
    }
}

fn assemble_inner(
    s: &Resolved,
    realization: &Realization,
    walls: Option<BoxWalls>,
    placed: Option<[Wall; 4]>,
) -> AppResult<Assembled> {
    let r = s.radius;
    let lattice = CenteredSquare {
        intruders: s.intruders,
        ..CenteredSquare::new(s.nx, s.ny, r)
    };
    if realization.sphere_radii.len() != lattice.n_spheres()
        || realization.cylinder_radii.len() != lattice.n_cylinders()
    {
        return Err(AppError::invalid(
            "realization",
            format!(
                "{} spheres, {} cylinders",
                realization.sphere_radii.len(),
                realization.cylinder_radii.len()
            ),
            format!(
                "{} spheres, {} cylinders (the scene's lattice)",
                lattice.n_spheres(),
                lattice.n_cylinders()
            ),
        ));
    }
    let mut b = SystemBuilder::new();
    // Same particle order as `CenteredSquare` (and the LAMMPS peer): spheres column by column,
    // then cylinders, so the lattice's contact list applies unchanged.
    for (site_index, &ri) in realization.sphere_radii.iter().enumerate() {
        let (x, y) = (site_index / s.ny + 1, site_index % s.ny + 1);
        let body = match &s.sensor_body {
            Some(sb) if s.sensors.iter().any(|p| (p.x, p.y) == (x, y)) => sb.body(ri),
            _ => Body::sphere(ri, s.sphere).map_err(AppError::Model),
        }?;
        b.add_particle(body, sphere_position(x, y, s.ny, r), Vec2::zeros(), SPHERE)
            .map_err(AppError::Model)?;
    }
    if s.intruders {
        let mut radii = realization.cylinder_radii.iter();
        for i in 1..s.nx {
            for j in 1..s.ny {
                let ri = *radii.next().expect("length checked above");
                // The height stays nominal: the tolerance is on the diameter.
                let cyl = Body::cylinder(ri, 2.0 * r, s.cylinder).map_err(AppError::Model)?;
                b.add_particle(
                    cyl,
                    cylinder_position(i, j, s.ny, r),
                    Vec2::zeros(),
                    CYLINDER,
                )
                .map_err(AppError::Model)?;
            }
        }
    }
    debug_assert_eq!(b.len(), lattice.n_spheres() + lattice.n_cylinders());
    let mut pairs = lattice.contacts();
    let struck = [
        lattice.sphere_index(1, s.ny / 2).expect("ny >= 2"),
        lattice.sphere_index(1, s.ny / 2 + 1).expect("ny >= 2"),
    ];
    let law = TensionCutoff(Hertz);
    let striker = match &s.force_history {
        // No striker body: the record's force on the two spheres it would hit.
        Some(record) => {
            let from = s.striker.centre(r);
            let targets = struck
                .iter()
                .map(|&i| {
                    let n = (b.positions()[i] - from).normalize();
                    (i, n * (0.5 / n.x))
                })
                .collect();
            b.add_term(Box::new(crate::model::force_history::ForceHistoryTerm {
                record: record.clone(),
                targets,
            }));
            None
        }
        None => {
            let i = b
                .add_particle(
                    s.striker.body()?,
                    s.striker.centre(r),
                    Vec2::new(s.striker_velocity, 0.0),
                    STRIKER,
                )
                .map_err(AppError::Model)?;
            pairs.extend(struck.map(|j| [i, j]));
            Some(i)
        }
    };
    let bodies = b.bodies().to_vec();
    let mut scales = pairs
        .iter()
        .map(|&[i, j]| scale(&law, &bodies[i], &bodies[j]))
        .collect::<AppResult<Vec<_>>>()?;
    // The striker's contact (with a force history, the paper's striker's: the scales' reference).
    let striker_contact = match striker {
        Some(_) => *scales.last().expect("the striker's two contacts are last"),
        None => scale(&law, &s.striker.body()?, &bodies[struck[0]])?,
    };
    let laws = contact_laws(s, &bodies, &pairs, striker);
    crate::model::damping::add_contacts_each(&mut b, law, &pairs, &laws)?;
    if let Some(w) = walls {
        add_box(&mut b, s, &lattice, &w, placed, &mut scales)?;
    }
    let (state, model) = b.build();
    Ok(Assembled {
        state,
        model,
        lattice,
        striker,
        bodies,
        scales,
        striker_contact,
    })
}

/// Each contact's damping law by the scene's table: the striker's contacts (those of particle
/// `striker`) are of kind striker, the others sphere–sphere or sphere–cylinder by their bodies.
pub fn contact_laws(
    s: &Resolved,
    bodies: &[Body],
    pairs: &[[usize; 2]],
    striker: Option<usize>,
) -> Vec<Option<Damping>> {
    pairs
        .iter()
        .map(|&[i, j]| {
            let kind = if striker.is_some_and(|k| i == k || j == k) {
                Kind::Striker
            } else {
                Kind::of_bodies(&bodies[i], &bodies[j])
            };
            s.damping.for_kind(kind)
        })
        .collect()
}

/// Adds the box's walls. Only spheres can touch them (the intruders sit inside the cells); each
/// edge sphere gets a contact with every wall (a contact that never closes costs one distance).
fn add_box(
    b: &mut SystemBuilder,
    s: &Resolved,
    lattice: &CenteredSquare,
    w: &BoxWalls,
    placed: Option<[Wall; 4]>,
    scales: &mut Vec<ContactScale>,
) -> AppResult<()> {
    let r = s.radius;
    let gap = w.gap;
    let ext = s.ny as f64 * r + gap;
    let far = (2 * s.nx - 1) as f64 * r + gap;
    let mut walls = vec![
        Wall::new(Vec2::new(0.0, -ext), Vec2::new(0.0, 1.0)).map_err(AppError::Model)?,
        Wall::new(Vec2::new(0.0, ext), Vec2::new(0.0, -1.0)).map_err(AppError::Model)?,
        Wall::new(Vec2::new(far, 0.0), Vec2::new(-1.0, 0.0)).map_err(AppError::Model)?,
    ];
    if let Some(p) = placed {
        walls.copy_from_slice(&p[..3]);
    }
    let edge: Vec<usize> = (1..=s.nx)
        .flat_map(|x| (1..=s.ny).map(move |y| (x, y)))
        .filter(|&(x, y)| x == s.nx || y == 1 || y == s.ny)
        .map(|(x, y)| lattice.sphere_index(x, y).expect("inside"))
        .collect();
    let wall_body = Body::wall(w.material).map_err(AppError::Model)?;
    let sphere = Body::sphere(r, s.sphere).map_err(AppError::Model)?;
    scales.push(scale(&TensionCutoff(HertzSphereWall), &sphere, &wall_body)?);
    if let Some(sb) = &s.sensor_body {
        // A sensor particle may sit on the edge: its own wall contact's time scale.
        scales.push(scale(
            &TensionCutoff(HertzSphereWall),
            &sb.body(r)?,
            &wall_body,
        )?);
    }
    // The wall contacts take each sphere's own radius from its body (a bigger sphere is stiffer).
    let damping = s.damping.for_kind(Kind::Wall);
    let law = TensionCutoff(HertzSphereWall);
    crate::model::damping::add_walls(b, law, damping, walls.clone(), w.material, &edge)?;
    if w.struck_wall {
        walls.clear();
        walls.push(match placed {
            Some(p) => p[3],
            None => {
                Wall::new(Vec2::new(-r - gap, 0.0), Vec2::new(1.0, 0.0)).map_err(AppError::Model)?
            }
        });
        let struck: Vec<usize> = (1..=s.ny)
            .map(|y| lattice.sphere_index(1, y).expect("inside"))
            .collect();
        crate::model::damping::add_walls(b, law, damping, walls, w.material, &struck)?;
    }
    Ok(())
}

//! Physical sense of a scene's numbers, before anything runs: what cannot be right is refused,
//! what looks implausible is a warning (with the unit slip that would explain it).
//!
//! **Refused: strains beyond Hertz.** For every contact kind of a scene (sphere–sphere, the
//! striker on an edge sphere, sphere–cylinder, sphere–wall) the binary Hertz collision at the
//! striker speed `V` gives the peak overlap `δ_max = (5 μ V² / (4 k))^{2/5}`. Inside the crystal
//! relative speeds stay below `V` (the striker's own contact sees `V` exactly), so this bounds every
//! overlap the run can see. Hertz's theory is the small-strain limit: the contact radius
//! `a = √(R* δ)` must stay small against the radii (Johnson, *Contact Mechanics*, §4.2: `a ≪ R`);
//! the force is the leading term in `a/R`, its corrections of order `(a/R)²`. A peak overlap above
//! [`MAX_OVERLAP_FRACTION`] (5 %) of the smaller radius of the pair is refused: there
//! `a/R ≈ 0.16` for two equal spheres, so the neglected terms reach a few per cent of the force, and
//! real solids yield long before (the bound is on the elastic model, not on plasticity, which the
//! tool does not model at any speed). The message names the speed, the overlap and the largest
//! speed allowed (`δ_max ∝ V^{4/5}`, so `V_max = V (0.05 / (δ_max / R))^{5/4}`). The paper's scenes
//! reach 1.55 % (delrin–PTFE's sphere–cylinder contact at 0.92 m/s, against the cylinder's radius;
//! sphere–sphere contacts 0.17–0.51 %): the largest speeds allowed are 3.8 m/s (steel–PTFE),
//! 4.0 (delrin–PTFE), 7.1 (delrin–steel) and 28 m/s (steel–steel).
//!
//! **Warned: values far outside engineering solids** ([`RANGES`]): the sphere radius, each
//! user material's Young's modulus, density and Poisson ratio, and the striker speed. A unit slip
//! (mm for m, GPa or MPa for Pa, g/cm³ for kg/m³, mm/s for m/s) that brings the value into range is
//! named: "did you mean …". The ranges hold every material of Table I, rubber-like solids
//! (E ≈ 1–10 MPa, ρ ≈ 1100 kg/m³, ν ≈ 0.49) and the paper's speeds with a wide margin.
use crate::model::error::{AppError, AppResult, num};
use dem_contacts::{Hertz, HertzSphereWall, hertz_impact};
use dem_core::{Body, Contact, Material};

/// Largest binary-collision peak overlap allowed, as a fraction of the smaller radius of the pair.
pub const MAX_OVERLAP_FRACTION: f64 = 0.05;

/// A quantity whose plausible range is checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A sphere radius, m.
    Radius,
    /// Young's modulus, Pa.
    Modulus,
    /// Density, kg/m³.
    Density,
    /// Poisson's ratio.
    Poisson,
    /// The striker's (or excited spheres') speed, m/s.
    Speed,
}

/// A plausible range and the unit slips that explain a value outside it.
#[derive(Debug, Clone, Copy)]
pub struct Range {
    /// The quantity.
    pub quantity: Quantity,
    /// Smallest plausible value.
    pub low: f64,
    /// Largest plausible value.
    pub high: f64,
    /// The SI unit, for messages.
    pub unit: &'static str,
    /// What the range spans, for messages.
    pub why: &'static str,
    /// Unit slips: `(factor to SI, the unit the user may have meant)`.
    pub slips: &'static [(f64, &'static str)],
}

/// The ranges: wide (engineering solids, from soft rubber to diamond, from fine powder grains to
/// boulders), so that only a value off by orders of magnitude, as a unit slip makes it, warns.
pub const RANGES: [Range; 5] = [
    Range {
        quantity: Quantity::Radius,
        low: 1e-4,
        high: 0.5,
        unit: "m",
        why: "0.1 mm to 0.5 m grains",
        slips: &[(1e-3, "mm"), (1e-2, "cm"), (1e-6, "um")],
    },
    Range {
        quantity: Quantity::Modulus,
        low: 1e5,
        high: 1.5e12,
        unit: "Pa",
        why: "soft rubber 0.1 MPa to diamond 1.2 TPa",
        slips: &[(1e9, "GPa"), (1e6, "MPa"), (1e3, "kPa")],
    },
    Range {
        quantity: Quantity::Density,
        low: 100.0,
        high: 23000.0,
        unit: "kg/m^3",
        why: "cork to osmium",
        slips: &[(1e3, "g/cm^3"), (1e-3, "g/m^3")],
    },
    Range {
        quantity: Quantity::Poisson,
        low: 0.0,
        high: 0.5,
        unit: "",
        why: "non-auxetic solids, 0 (cork) to 0.5 (rubber)",
        slips: &[],
    },
    Range {
        quantity: Quantity::Speed,
        low: 1e-4,
        high: 50.0,
        unit: "m/s",
        why: "0.1 mm/s to 50 m/s impacts (beyond, plasticity and fracture dominate)",
        slips: &[(1e-3, "mm/s"), (1e-2, "cm/s")],
    },
];

/// `v` to four significant digits, as [`num`] writes it (messages only).
fn short(v: f64) -> String {
    num(format!("{v:.3e}").parse().unwrap_or(v))
}

/// The range of `q`.
pub fn range(q: Quantity) -> &'static Range {
    RANGES
        .iter()
        .find(|r| r.quantity == q)
        .expect("every quantity has a range")
}

/// The warning for `field = value` of quantity `q`, if the value is outside its range; with the
/// unit slips that bring it into range as "did you mean …".
pub fn check(field: &str, q: Quantity, value: f64) -> Option<String> {
    let r = range(q);
    if (r.low..=r.high).contains(&value) {
        return None;
    }
    let unit = if r.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", r.unit)
    };
    let mut w = format!(
        "{field} = {}{unit} is far outside engineering solids ({}..{}{unit}: {})",
        num(value),
        num(r.low),
        num(r.high),
        r.why
    );
    let meant: Vec<String> = r
        .slips
        .iter()
        .filter(|(f, _)| (r.low..=r.high).contains(&(value * f)))
        .map(|(f, u)| format!("{} {u} (= {}{unit})", num(value), short(value * f)))
        .collect();
    if !meant.is_empty() {
        w.push_str(&format!("; did you mean {}?", meant.join(" or ")));
    }
    Some(w)
}

/// The warnings of a material's three numbers (`prefix` names it, e.g. `materials.rubber`).
pub fn material_warnings(
    prefix: &str,
    density: f64,
    youngs_modulus: f64,
    poisson: f64,
) -> Vec<String> {
    [
        ("density", Quantity::Density, density),
        ("youngs_modulus", Quantity::Modulus, youngs_modulus),
        ("poisson_ratio", Quantity::Poisson, poisson),
    ]
    .iter()
    .filter_map(|(k, q, v)| check(&format!("{prefix}.{k}"), *q, *v))
    .collect()
}

/// One contact kind of a scene: its name and two representative bodies (a wall as `b`).
#[derive(Debug, Clone, Copy)]
pub struct ContactKind {
    /// `sphere-sphere`, `striker-sphere`, `sphere-cylinder`, `sphere-wall`, …
    pub name: &'static str,
    /// The first body (a sphere).
    pub a: Body,
    /// The second body (a sphere, a cylinder or a wall).
    pub b: Body,
}

/// The binary-collision estimate of one contact kind at speed `v`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OverlapEstimate {
    /// Peak overlap, m.
    pub overlap: f64,
    /// The smaller radius of the pair, m (a wall has none: the sphere's).
    pub radius: f64,
    /// Largest speed whose peak overlap is [`MAX_OVERLAP_FRACTION`] of `radius`, m/s.
    pub max_speed: f64,
}

impl ContactKind {
    /// The binary Hertz collision of this pair at approach speed `v`.
    pub fn estimate(&self, v: f64) -> AppResult<OverlapEstimate> {
        let wall = self.b.mass.is_infinite();
        let k = if wall {
            HertzSphereWall.pair_params(&self.a, &self.b)
        } else {
            Hertz.pair_params(&self.a, &self.b)
        }
        .map_err(AppError::Model)?
        .k;
        let mu = dem_core::reduced_mass(self.a.mass, self.b.mass);
        let overlap = hertz_impact(k, mu, v).peak_overlap;
        let radius = if wall {
            self.a.radius
        } else {
            self.a.radius.min(self.b.radius)
        };
        // δ_max = (5 μ V² / (4 k))^{2/5} = f R solved for V (no overflow at absurd speeds).
        let max_speed = (4.0 * k * (MAX_OVERLAP_FRACTION * radius).powf(2.5) / (5.0 * mu)).sqrt();
        Ok(OverlapEstimate {
            overlap,
            radius,
            max_speed,
        })
    }
}

/// Refuses a speed at which any of `kinds` overlaps beyond [`MAX_OVERLAP_FRACTION`] of its
/// smaller radius (`field` names the speed). `warnings` (the scene's implausible values, which
/// usually explain it) are appended to the message.
pub fn check_overlaps(
    field: &str,
    v: f64,
    kinds: &[ContactKind],
    warnings: &[String],
) -> AppResult<()> {
    let mut worst: Option<(&ContactKind, OverlapEstimate)> = None;
    for c in kinds {
        let e = c.estimate(v)?;
        if worst.is_none_or(|(_, w)| e.max_speed < w.max_speed) {
            worst = Some((c, e));
        }
    }
    let Some((c, e)) = worst else { return Ok(()) };
    if e.overlap.is_finite() && e.overlap <= MAX_OVERLAP_FRACTION * e.radius {
        return Ok(());
    }
    let mut allowed = format!(
        "at most {} m/s: the binary {} collision at {} m/s overlaps by {:.3e} m = {:.1} % of \
         the smaller radius {} m, beyond Hertz's small-strain range ({} %)",
        short(e.max_speed),
        c.name,
        num(v),
        e.overlap,
        100.0 * e.overlap / e.radius,
        short(e.radius),
        100.0 * MAX_OVERLAP_FRACTION
    );
    if !warnings.is_empty() {
        allowed.push_str(&format!("; note: {}", warnings.join("; ")));
    }
    Err(AppError::invalid(field, format!("{} m/s", num(v)), allowed))
}

/// The contact kinds of a crystal of spheres of `radius` and `sphere` material: sphere–sphere
/// (the striker, a sphere like the others, on an edge sphere included), sphere–cylinder when
/// there are intruders (`cylinder`), sphere–wall in a box (`wall`).
pub fn crystal_kinds(
    radius: f64,
    sphere: Material,
    cylinder: Option<Material>,
    wall: Option<Material>,
) -> AppResult<Vec<ContactKind>> {
    let s = Body::sphere(radius, sphere).map_err(AppError::Model)?;
    let mut kinds = vec![ContactKind {
        name: "sphere-sphere (and striker-sphere)",
        a: s,
        b: s,
    }];
    if let Some(c) = cylinder {
        let r = crate::model::ratios::CYLINDER_RADIUS_FACTOR * radius;
        kinds.push(ContactKind {
            name: "sphere-cylinder",
            a: s,
            b: Body::cylinder(r, 2.0 * radius, c).map_err(AppError::Model)?,
        });
    }
    if let Some(w) = wall {
        kinds.push(ContactKind {
            name: "sphere-wall",
            a: s,
            b: Body::wall(w).map_err(AppError::Model)?,
        });
    }
    Ok(kinds)
}

/// The review of a scene's numbers: the warnings of its user materials (`materials`, by name),
/// its sphere radius and its speed, then the refusal of a speed that overlaps any of `kinds`
/// beyond the bound. `fields` names the radius and the speed as the user gave them.
pub fn review(
    fields: [&str; 2],
    radius: f64,
    speed: f64,
    materials: &[(String, Material)],
    kinds: &[ContactKind],
) -> AppResult<Vec<String>> {
    let mut w: Vec<String> = materials
        .iter()
        .flat_map(|(n, m)| material_warnings(n, m.density, m.youngs_modulus, m.poisson_ratio))
        .collect();
    w.extend(check(fields[0], Quantity::Radius, radius));
    w.extend(check(fields[1], Quantity::Speed, speed));
    check_overlaps(fields[1], speed, kinds, &w)?;
    Ok(w)
}

/// With `strict`, warnings are errors: the first is refused (exit 2), the others named after it.
pub fn enforce(strict: bool, warnings: &[String]) -> AppResult<()> {
    match warnings.split_first() {
        Some((first, rest)) if strict => Err(AppError::invalid(
            "--strict",
            first,
            if rest.is_empty() {
                "no warning (drop --strict to run anyway)".to_string()
            } else {
                format!(
                    "no warning (drop --strict to run anyway); also: {}",
                    rest.join("; ")
                )
            },
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::materials::BUILTIN;

    fn mat(name: &str) -> Material {
        let b = BUILTIN.iter().find(|b| b.0 == name).unwrap();
        Material::new(b.1, b.2, b.3).unwrap()
    }

    /// Every material of Table I, rubber-like solids and the paper's speeds and radius raise
    /// nothing; the issue's slips each warn with the unit that explains them.
    #[test]
    fn ranges_hold_the_paper_and_rubber_and_catch_the_slips() {
        for b in BUILTIN {
            assert!(material_warnings(b.0, b.1, b.2, b.3).is_empty(), "{}", b.0);
        }
        for (e, rho, nu) in [
            (1e6, 1100.0, 0.49),
            (10e6, 1200.0, 0.499),
            (3e6, 950.0, 0.45),
        ] {
            assert!(material_warnings("rubber", rho, e, nu).is_empty());
        }
        for v in [0.73, 0.92, 0.5, 0.1, 5.0] {
            assert_eq!(check("v", Quantity::Speed, v), None);
        }
        assert_eq!(check("r", Quantity::Radius, 19.05e-3 / 2.0), None);
        let w = check("lattice.sphere_radius", Quantity::Radius, 9.525).unwrap();
        assert!(w.contains("did you mean 9.525 mm (= 0.009525 m)"), "{w}");
        let w = check("m.youngs_modulus", Quantity::Modulus, 2.7).unwrap();
        assert!(w.contains("2.7 GPa (= 2.7e9 Pa)"), "{w}");
        let w = check("m.density", Quantity::Density, 1.14).unwrap();
        assert!(w.contains("1.14 g/cm^3 (= 1140 kg/m^3)"), "{w}");
        let w = check("v", Quantity::Speed, 920.0).unwrap();
        assert!(w.contains("920 mm/s (= 0.92 m/s)"), "{w}");
        assert!(check("nu", Quantity::Poisson, -0.2).is_some());
    }

    /// The paper's contacts stay well inside the bound, and the limit speed is where the bound
    /// is met exactly (an independent evaluation of the 4/5 power law).
    #[test]
    fn paper_contacts_inside_the_bound_and_the_limit_speed_is_exact() {
        let r = 19.05e-3 / 2.0;
        let cyl_r = (2f64.sqrt() - 1.0) * r;
        let mut largest: f64 = 0.0;
        for (s, c, v) in [
            ("steel", "ptfe", 0.73),
            ("delrin", "ptfe", 0.92),
            ("steel", "steel", 0.73),
            ("delrin", "steel", 0.92),
        ] {
            let sphere = Body::sphere(r, mat(s)).unwrap();
            let kinds = [
                ContactKind {
                    name: "sphere-sphere",
                    a: sphere,
                    b: sphere,
                },
                ContactKind {
                    name: "sphere-cylinder",
                    a: sphere,
                    b: Body::cylinder(cyl_r, 2.0 * r, mat(c)).unwrap(),
                },
                ContactKind {
                    name: "sphere-wall",
                    a: sphere,
                    b: Body::wall(mat(s)).unwrap(),
                },
            ];
            check_overlaps("v", v, &kinds, &[]).unwrap();
            for k in &kinds {
                let e = k.estimate(v).unwrap();
                largest = largest.max(e.overlap / e.radius);
                let at = k.estimate(e.max_speed).unwrap();
                assert!((at.overlap / at.radius / MAX_OVERLAP_FRACTION - 1.0).abs() < 1e-12);
            }
        }
        // 1.55 % (delrin–PTFE sphere–cylinder at 0.92 m/s): a margin of three.
        assert!(largest < MAX_OVERLAP_FRACTION / 3.0, "{largest}");
    }
}

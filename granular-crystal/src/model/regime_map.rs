//! The regime map's parameters (what `map.json` holds): the ratio lists, size, material and shard.
//! The map itself runs in [`crate::study::regime_map`].
use crate::model::error::{AppError, AppResult, num};
use crate::model::extended::{ExtendedScene, check_ratio, check_size};
use crate::model::materials::{MaterialSpec, MaterialTable};
use crate::model::scene::Scene;
use dem_core::Material;
use serde::{Deserialize, Serialize};

/// Ratios read back from a folder's JSON files match the map's to this relative tolerance:
/// serde_json's default number parser may land one unit in the last place off the written value.
pub const RATIO_TOLERANCE: f64 = 1e-12;

/// Whether two ratios agree to [`RATIO_TOLERANCE`].
pub fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= RATIO_TOLERANCE * a.abs().max(b.abs())
}

/// Largest number of values in one ratio list.
pub const MAX_LIST: usize = 1000;

/// Parses a ratio list: comma-separated values, or `log:MIN:MAX:COUNT` (COUNT values spaced
/// evenly in log between MIN and MAX, both included; COUNT = 1 gives MIN, which must then equal
/// MAX). Every value must be finite and > 0.
pub fn parse_list(field: &str, text: &str) -> AppResult<Vec<f64>> {
    let t = text.trim();
    if t.is_empty() {
        return Err(AppError::invalid(
            field,
            "(empty)",
            "comma-separated ratios > 0, or log:MIN:MAX:COUNT",
        ));
    }
    if let Some(spec) = t.strip_prefix("log:") {
        let parts: Vec<&str> = spec.split(':').collect();
        let bad = || {
            AppError::invalid(
                field,
                text,
                "log:MIN:MAX:COUNT with 0 < MIN < MAX finite and COUNT an integer in 2..=1000",
            )
        };
        if parts.len() != 3 {
            return Err(bad());
        }
        let lo: f64 = parts[0].trim().parse().map_err(|_| bad())?;
        let hi: f64 = parts[1].trim().parse().map_err(|_| bad())?;
        let n: usize = parts[2].trim().parse().map_err(|_| bad())?;
        let valid = lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo;
        if !valid || !(2..=MAX_LIST).contains(&n) {
            return Err(bad());
        }
        let (a, b) = (lo.ln(), hi.ln());
        return Ok((0..n)
            .map(|k| match k {
                0 => lo,
                k if k == n - 1 => hi,
                k => (a + (b - a) * k as f64 / (n - 1) as f64).exp(),
            })
            .collect());
    }
    let mut out = Vec::new();
    for item in t.split(',') {
        let v: f64 = item.trim().parse().map_err(|_| {
            AppError::invalid(
                field,
                format!("'{}'", item.trim()),
                "comma-separated numbers > 0, or log:MIN:MAX:COUNT",
            )
        })?;
        out.push(check_ratio(field, v)?);
    }
    if out.len() > MAX_LIST {
        return Err(AppError::invalid(
            field,
            format!("{} values", out.len()),
            format!("at most {MAX_LIST} values"),
        ));
    }
    for w in out.windows(2) {
        if w[0] == w[1] {
            return Err(AppError::invalid(
                field,
                num(w[0]),
                "distinct values (this one is repeated)",
            ));
        }
    }
    Ok(out)
}

/// A shard `K/N`: this run does the points whose index `p` (row-major over mass × stiffness) has
/// `p mod N == K − 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based shard number.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

impl Shard {
    /// The whole map.
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N` with `1 ≤ K ≤ N`.
    pub fn parse(field: &str, text: &str) -> AppResult<Shard> {
        let bad = || AppError::invalid(field, text, "K/N with integers 1 <= K <= N");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Whether point `p` belongs to this shard.
    pub fn holds(&self, p: usize) -> bool {
        p % self.n == self.k - 1
    }
}

/// The parameters of a map (what `map.json` holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapSpec {
    /// Mass ratios `m_c/m_s`.
    pub mass_ratios: Vec<f64>,
    /// Stiffness ratios `E_c/E_s`.
    pub stiffness_ratios: Vec<f64>,
    /// Spheres per side.
    pub size: usize,
    /// Sphere material.
    pub sphere_material: String,
    /// The sphere material's numbers when it is a user's (`--scene` with `[materials]`); absent
    /// for a built-in name (so a built-in map's `map.json` is what it was).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sphere: Option<MaterialSpec>,
    /// This folder's shard.
    pub shard: Shard,
    /// Run each point with the active set ([`crate::run::active`]; the default, exact).
    pub active_set: bool,
    /// `--accuracy` of every point (none: the automatic step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<f64>,
}

impl MapSpec {
    /// Validates the parts.
    pub fn new(
        mass_ratios: Vec<f64>,
        stiffness_ratios: Vec<f64>,
        size: usize,
        sphere_material: &str,
        shard: Shard,
    ) -> AppResult<Self> {
        check_size("--size", size)?;
        // Resolves the material name (and fails early on an unknown one).
        let probe = ExtendedScene::for_ratios(sphere_material, 1.0, 1.0, None, size)?;
        Ok(MapSpec {
            mass_ratios,
            stiffness_ratios,
            size,
            sphere_material: probe.sphere_name,
            sphere: None,
            shard,
            active_set: true,
            accuracy: None,
        })
    }

    /// A map over the spheres of a crystal's scene file (its sphere material, built-in or its
    /// own `[materials]` entry).
    pub fn for_scene(
        mass_ratios: Vec<f64>,
        stiffness_ratios: Vec<f64>,
        size: usize,
        scene: &Scene,
        shard: Shard,
    ) -> AppResult<Self> {
        let name = &scene.lattice.sphere_material;
        MaterialTable::new(&scene.materials)?.get("lattice.sphere_material", name)?;
        let mut spec = match scene.materials.get(name) {
            Some(_) => MapSpec::new(mass_ratios, stiffness_ratios, size, "steel", shard)?,
            None => MapSpec::new(mass_ratios, stiffness_ratios, size, name, shard)?,
        };
        if let Some(m) = scene.materials.get(name) {
            spec.sphere_material = name.clone();
            spec.sphere = Some(*m);
        }
        Ok(spec)
    }

    /// The extended scene at ratios `(m, k)` over this map's spheres.
    pub fn scene_at(&self, m: f64, k: f64) -> AppResult<ExtendedScene> {
        let mut s = match &self.sphere {
            None => ExtendedScene::for_ratios(&self.sphere_material, m, k, None, self.size)?,
            Some(spec) => {
                let mat = Material::new(spec.density, spec.youngs_modulus, spec.poisson_ratio)
                    .map_err(AppError::Model)?;
                ExtendedScene::for_ratios_of(&self.sphere_material, mat, m, k, None, self.size)?
            }
        };
        s.active_set = self.active_set;
        s.accuracy = self.accuracy;
        Ok(s)
    }

    /// The physical sense of every point of the map ([`ExtendedScene::review`]) and of a user's
    /// sphere material: the warnings, each once, or the refusal of the first point whose
    /// contacts the excitation would strain beyond Hertz (before any point runs).
    pub fn review(&self) -> AppResult<Vec<String>> {
        let mut w = match &self.sphere {
            Some(m) => crate::model::sense::material_warnings(
                &format!("materials.{}", self.sphere_material),
                m.density,
                m.youngs_modulus,
                m.poisson_ratio,
            ),
            None => Vec::new(),
        };
        for &m in &self.mass_ratios {
            for &k in &self.stiffness_ratios {
                for x in self.scene_at(m, k)?.review()? {
                    if !w.contains(&x) {
                        w.push(x);
                    }
                }
            }
        }
        Ok(w)
    }

    /// Number of points of the whole map.
    pub fn len(&self) -> usize {
        self.mass_ratios.len() * self.stiffness_ratios.len()
    }

    /// True for a map without points (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `(i, j)` of point `p` (row-major: mass ratio outer).
    pub fn indices(&self, p: usize) -> (usize, usize) {
        (
            p / self.stiffness_ratios.len(),
            p % self.stiffness_ratios.len(),
        )
    }

    /// The scene of point `p`.
    pub fn scene(&self, p: usize) -> AppResult<ExtendedScene> {
        let (i, j) = self.indices(p);
        self.scene_at(self.mass_ratios[i], self.stiffness_ratios[j])
    }

    /// Same ratios (to [`RATIO_TOLERANCE`]), size and material.
    pub fn same_map(&self, other: &MapSpec) -> bool {
        let lists = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| close(*x, *y))
        };
        lists(&self.mass_ratios, &other.mass_ratios)
            && lists(&self.stiffness_ratios, &other.stiffness_ratios)
            && self.size == other.size
            && self.sphere_material == other.sphere_material
            && self.sphere == other.sphere
            && self.accuracy == other.accuracy
    }

    /// The same map and the same shard.
    pub fn same_as(&self, other: &MapSpec) -> bool {
        self.same_map(other) && self.shard == other.shard
    }
}

/// A point drawn on the map: `--mark NAME=M,K`, or a scene file's pair (`--mark-scene FILE`).
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// Label.
    pub name: String,
    /// `m_c/m_s`.
    pub mass_ratio: f64,
    /// `E_c/E_s`.
    pub stiffness_ratio: f64,
}

impl Mark {
    /// Parses `NAME=M,K` (a non-empty name; `M`, `K` finite and > 0).
    pub fn parse(field: &str, text: &str) -> AppResult<Mark> {
        let bad = || {
            AppError::invalid(
                field,
                text,
                "NAME=M,K with a non-empty NAME and M (mass ratio), K (stiffness ratio) finite \
                 numbers > 0, e.g. brass-al=0.082,0.7",
            )
        };
        let (name, ratios) = text.split_once('=').ok_or_else(bad)?;
        let (m, k) = ratios.split_once(',').ok_or_else(bad)?;
        let m: f64 = m.trim().parse().map_err(|_| bad())?;
        let k: f64 = k.trim().parse().map_err(|_| bad())?;
        let name = name.trim();
        if name.is_empty() || !(m.is_finite() && m > 0.0 && k.is_finite() && k > 0.0) {
            return Err(bad());
        }
        Ok(Mark {
            name: name.to_string(),
            mass_ratio: m,
            stiffness_ratio: k,
        })
    }

    /// The pair of a crystal's scene file, named after the scene.
    pub fn of_scene(scene: &Scene) -> AppResult<Mark> {
        let r = crate::model::extended::scene_ratios(scene)?;
        Ok(Mark {
            name: scene.name.clone(),
            mass_ratio: r.mass_ratio,
            stiffness_ratio: r.stiffness_ratio,
        })
    }
}

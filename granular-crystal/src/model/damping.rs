//! Contact damping of a scene: none (the paper's elastic model, the default), Tsuji's dashpot
//! given by a restitution coefficient, or Kuwabara–Kono's viscoelastic Hertz law given by its
//! material damping time (see `dem_contacts::Damped`). `[damping]` in a scene file, or
//! `--damping` with `--restitution` / `--damping-time` on the command line: one law for every
//! contact of the scene, or, with `[[damping.pair]]` entries (`--damping-pair`), a law per
//! contact kind and material pair ([`DampingTable`]; precedence: kind and materials, then
//! materials, then kind, then the table's default).
use crate::model::error::{AppError, AppResult, num};
use dem_contacts::{Damped, KuwabaraKono, PowerLawScaling, Tsuji};
use dem_core::{SystemBuilder, Wall};
use serde::{Deserialize, Serialize};

/// The damping models by name, for messages.
pub const MODELS: &str = "none, tsuji, kuwabara-kono";

/// `[damping]` in a scene file. Equality ignores `flags` (where the spec came from), so that a
/// scene made from flags equals itself written and read back (an ensemble's resume check).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// `"none"`, `"tsuji"` or `"kuwabara-kono"`: the law of every contact no `pair` entry
    /// matches.
    pub model: String,
    /// Tsuji: the restitution coefficient, in (0, 1].
    pub restitution: Option<f64>,
    /// Kuwabara–Kono: the material damping time `A`, s (≥ 0).
    pub damping_time_s: Option<f64>,
    /// `[[damping.pair]]`: laws for contacts of one kind and/or material pair.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pair: Vec<PairSpec>,
    /// Made from the command line's flags (messages name `--damping-pair`, not `damping.pair`).
    #[serde(skip)]
    pub flags: bool,
}

impl PartialEq for DampingSpec {
    fn eq(&self, other: &Self) -> bool {
        (
            &self.model,
            self.restitution,
            self.damping_time_s,
            &self.pair,
        ) == (
            &other.model,
            other.restitution,
            other.damping_time_s,
            &other.pair,
        )
    }
}

/// One `[[damping.pair]]` entry: the contacts it applies to (`kind`, `materials`, or both;
/// at least one) and their law (`model`, or inferred: `restitution` alone is Tsuji,
/// `damping_time_s` alone Kuwabara–Kono).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairSpec {
    /// The two materials in contact, in either order (names as in the scene).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub materials: Option<Vec<String>>,
    /// `"sphere-sphere"`, `"sphere-cylinder"`, `"striker"` (the striker's contacts) or
    /// `"wall"` (the box's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// `"none"`, `"tsuji"` or `"kuwabara-kono"` (default: from the constant given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// Tsuji: the restitution coefficient, in (0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restitution: Option<f64>,
    /// Kuwabara–Kono: the material damping time `A`, s (≥ 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_time_s: Option<f64>,
}

/// The kinds of contact a crystal scene has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    /// Two crystal spheres.
    SphereSphere,
    /// A crystal sphere and an intruder.
    SphereCylinder,
    /// The striker and an edge sphere.
    Striker,
    /// A sphere and a box wall.
    Wall,
}

/// The kinds by name, for messages.
pub const KINDS: &str = "sphere-sphere, sphere-cylinder, striker, wall";

impl Kind {
    /// The kind's name in scene files.
    pub fn name(self) -> &'static str {
        match self {
            Kind::SphereSphere => "sphere-sphere",
            Kind::SphereCylinder => "sphere-cylinder",
            Kind::Striker => "striker",
            Kind::Wall => "wall",
        }
    }

    /// Parses a kind's name (`field` names it in the message).
    pub fn parse(field: &str, name: &str) -> AppResult<Kind> {
        [
            Kind::SphereSphere,
            Kind::SphereCylinder,
            Kind::Striker,
            Kind::Wall,
        ]
        .into_iter()
        .find(|k| k.name() == name)
        .ok_or_else(|| AppError::invalid(field, name, KINDS))
    }

    /// The kind of a lattice contact between `a` and `b` (two spheres, or a sphere and an
    /// intruder): the grid path, where the bodies alone tell the kind.
    pub fn of_bodies(a: &dem_core::Body, b: &dem_core::Body) -> Kind {
        let sphere = |x: &dem_core::Body| matches!(x.shape, dem_core::Shape::Sphere);
        if sphere(a) && sphere(b) {
            Kind::SphereSphere
        } else {
            Kind::SphereCylinder
        }
    }
}

/// One kind of contact of a scene and the two materials it joins (sorted by name).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ContactClass {
    /// The kind.
    pub kind: Kind,
    /// The two material names, sorted.
    pub materials: [String; 2],
}

impl ContactClass {
    /// The class of `kind` between materials `a` and `b` (in either order).
    pub fn new(kind: Kind, a: &str, b: &str) -> Self {
        let mut materials = [a.to_string(), b.to_string()];
        materials.sort();
        ContactClass { kind, materials }
    }
}

/// A resolved `[[damping.pair]]` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct PairRule {
    /// The kind it narrows to, if any.
    pub kind: Option<Kind>,
    /// The material pair it narrows to (sorted), if any.
    pub materials: Option<[String; 2]>,
    /// Its law (`None`: elastic).
    pub damping: Option<Damping>,
}

impl PairRule {
    /// How specific the rule is for a contact of `class`: `None` when it does not apply, else
    /// 3 (kind and materials), 2 (materials), 1 (kind): the precedence.
    fn rank(&self, class: &ContactClass) -> Option<u8> {
        let kind = self.kind.map(|k| k == class.kind);
        let mats = self.materials.as_ref().map(|m| *m == class.materials);
        match (kind, mats) {
            (Some(true), Some(true)) => Some(3),
            (None, Some(true)) => Some(2),
            (Some(true), None) => Some(1),
            _ => None,
        }
    }
}

/// The most specific rule for `class` (its index from 0) and its law, else `default`: the
/// precedence (kind and materials, materials, kind), the earlier entry on a tie.
fn law_of(
    rules: &[PairRule],
    default: Option<Damping>,
    class: &ContactClass,
) -> (Option<usize>, Option<Damping>) {
    let best = (rules.iter().enumerate())
        .filter_map(|(i, r)| r.rank(class).map(|k| (k, i)))
        .max_by_key(|&(k, i)| (k, std::cmp::Reverse(i)));
    (
        best.map(|(_, i)| i),
        best.map_or(default, |(_, i)| rules[i].damping),
    )
}

/// A scene's class of contact with the law it runs under.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassLaw {
    /// The contacts.
    pub class: ContactClass,
    /// The index (from 0) of the `[[damping.pair]]` entry that matched (`None`: the table's
    /// default); `summary.json` counts entries from 1, as the messages do.
    pub rule: Option<usize>,
    /// The law (`None`: elastic).
    pub damping: Option<Damping>,
}

/// The damping of a scene's contacts: the default law, the per-pair entries and, resolved
/// against the scene, each of its contact classes with the law it takes. Without entries it
/// is one law for every contact, exactly as before the table existed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DampingTable {
    /// The law of contacts no entry matches (`None`: elastic).
    pub default: Option<Damping>,
    /// The `[[damping.pair]]` entries, in the scene's order.
    pub rules: Vec<PairRule>,
    /// The scene's contact classes and their laws (empty for a table without entries).
    pub classes: Vec<ClassLaw>,
}

impl DampingTable {
    /// One law for every contact.
    pub fn uniform(damping: Option<Damping>) -> Self {
        DampingTable {
            default: damping,
            ..Default::default()
        }
    }

    /// The law of the contacts of `kind` (the scene has one material pair per kind): its
    /// class's, or the default for a kind the scene was not resolved with.
    pub fn for_kind(&self, kind: Kind) -> Option<Damping> {
        self.classes
            .iter()
            .find(|c| c.class.kind == kind)
            .map_or(self.default, |c| c.damping)
    }

    /// The law of contacts of `class` by the table's precedence, whether or not the scene it
    /// was resolved with has such contacts (`collision --scene` asks for any pair).
    pub fn for_class(&self, class: &ContactClass) -> Option<Damping> {
        law_of(&self.rules, self.default, class).1
    }

    /// Every law some contact runs under (the default when there are no entries).
    fn laws(&self) -> Vec<Option<Damping>> {
        if self.rules.is_empty() {
            vec![self.default]
        } else {
            self.classes.iter().map(|c| c.damping).collect()
        }
    }

    /// True when some contact has a dashpot (even one that dissipates nothing).
    pub fn is_damped(&self) -> bool {
        self.laws().iter().any(Option::is_some)
    }

    /// True when some contact's dashpot takes energy out of the motion.
    pub fn dissipates(&self) -> bool {
        self.laws().iter().flatten().any(Damping::dissipates)
    }

    /// The dissipating law furthest from what the damped step's error model measured (for its
    /// note): Kuwabara–Kono if any contact has it, else the lowest Tsuji restitution.
    pub fn worst(&self) -> Option<Damping> {
        let laws: Vec<Damping> = self
            .laws()
            .into_iter()
            .flatten()
            .filter(Damping::dissipates)
            .collect();
        laws.iter()
            .find(|d| d.restitution().is_none())
            .or_else(|| {
                laws.iter().min_by(|a, b| {
                    a.restitution()
                        .unwrap_or(1.0)
                        .total_cmp(&b.restitution().unwrap_or(1.0))
                })
            })
            .copied()
    }

    /// For `summary.json`: `"none"` or the one law's constants as before, and with entries the
    /// default, the entries as given and every contact class of the scene with the entry that
    /// matched it and the constants it ran with.
    pub fn json(&self) -> serde_json::Value {
        let law = |d: &Option<Damping>| d.map_or(serde_json::json!("none"), |d| d.json());
        if self.rules.is_empty() {
            return law(&self.default);
        }
        let rules: Vec<_> = self
            .rules
            .iter()
            .enumerate()
            .map(|(i, r)| {
                serde_json::json!({
                    "entry": i + 1,
                    "kind": r.kind.map(Kind::name),
                    "materials": r.materials,
                    "law": law(&r.damping),
                })
            })
            .collect();
        let classes: Vec<_> = self
            .classes
            .iter()
            .map(|c| {
                serde_json::json!({
                    "kind": c.class.kind.name(),
                    "materials": c.class.materials,
                    "matched": c.rule.map_or(serde_json::json!("default"), |i| serde_json::json!(i + 1)),
                    "law": law(&c.damping),
                })
            })
            .collect();
        serde_json::json!({
            "model": "per contact",
            "default": law(&self.default),
            "pair": rules,
            "contacts": classes,
            "precedence": "an entry with kind and materials, then one with materials, then one with kind, then the default",
        })
    }
}

/// A resolved damping: the law's dashpot, ready to build contacts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// Tsuji's dashpot (α solved once, here).
    Tsuji(Tsuji),
    /// Kuwabara–Kono.
    KuwabaraKono(KuwabaraKono),
}

impl Damping {
    /// False for a dashpot that applies no force (Tsuji with `e = 1`, Kuwabara–Kono with
    /// `A = 0`: the elastic law's forces to the bit), which the step rule treats as elastic.
    pub fn dissipates(&self) -> bool {
        match self {
            Damping::Tsuji(t) => t.restitution() < 1.0,
            Damping::KuwabaraKono(k) => k.damping_time() > 0.0,
        }
    }
    /// The restitution coefficient a Tsuji dashpot was made for; `None` for Kuwabara–Kono,
    /// whose restitution depends on the impact speed.
    pub fn restitution(&self) -> Option<f64> {
        match self {
            Damping::Tsuji(t) => Some(t.restitution()),
            Damping::KuwabaraKono(_) => None,
        }
    }
}

/// The law `model` names, with its constants checked (`field` names a constant's field in
/// messages, `model_field` the model's).
fn law(
    model: &str,
    restitution: Option<f64>,
    damping_time_s: Option<f64>,
    field: &dyn Fn(&str) -> String,
    model_field: &str,
) -> AppResult<Option<Damping>> {
    let stray = |name: &str, given: bool, model_name: &str| {
        if given {
            Err(AppError::invalid(
                field(name),
                "given",
                format!("only with the damping model that uses it, not with {model_name}"),
            ))
        } else {
            Ok(())
        }
    };
    match model {
        "none" => {
            stray("restitution", restitution.is_some(), "none")?;
            stray("damping_time_s", damping_time_s.is_some(), "none")?;
            Ok(None)
        }
        "tsuji" => {
            stray("damping_time_s", damping_time_s.is_some(), "tsuji")?;
            let e = restitution.ok_or_else(|| {
                AppError::invalid(field("restitution"), "(missing)", "a number in (0, 1]")
            })?;
            if !(e > 0.0 && e <= 1.0) {
                return Err(AppError::invalid(
                    field("restitution"),
                    num(e),
                    "a number in (0, 1]",
                ));
            }
            let t = Tsuji::from_restitution(e).map_err(AppError::Model)?;
            Ok(Some(Damping::Tsuji(t)))
        }
        "kuwabara-kono" => {
            stray("restitution", restitution.is_some(), "kuwabara-kono")?;
            let a = damping_time_s.ok_or_else(|| {
                AppError::invalid(
                    field("damping_time_s"),
                    "(missing)",
                    "a finite number >= 0 s (the material damping time A)",
                )
            })?;
            if !(a.is_finite() && a >= 0.0) {
                return Err(AppError::invalid(
                    field("damping_time_s"),
                    num(a),
                    "a finite number >= 0 s (the material damping time A)",
                ));
            }
            let k = KuwabaraKono::new(a).map_err(AppError::Model)?;
            Ok(Some(Damping::KuwabaraKono(k)))
        }
        other => Err(AppError::invalid(model_field, other, MODELS)),
    }
}

impl DampingSpec {
    /// Validates the one law of the spec (`flags`: its fields are named as the command line's
    /// `--damping` flags, else as `damping.` in a scene file). `None` for model `none`. A spec
    /// with `pair` entries is refused: those need the scene's contacts
    /// ([`DampingSpec::resolve_table`]).
    pub fn resolve(&self, flags: bool) -> AppResult<Option<Damping>> {
        let flags = flags || self.flags;
        if !self.pair.is_empty() {
            return Err(AppError::invalid(
                if flags {
                    "--damping-pair"
                } else {
                    "damping.pair"
                },
                format!("{} entries", self.pair.len()),
                "none here: a per-pair table is for crystal scenes (one law for every contact of this run)",
            ));
        }
        let field = |name: &str| {
            if flags {
                format!("--{}", name.replace('_', "-").trim_end_matches("-s"))
            } else {
                format!("damping.{name}")
            }
        };
        let model = if flags { "--damping" } else { "damping.model" };
        law(
            &self.model,
            self.restitution,
            self.damping_time_s,
            &field,
            model,
        )
    }

    /// Validates the spec against a scene whose contacts are `classes` (one per kind), whose
    /// material names are `materials`, and whose names `canonical` normalises: the default
    /// law, each entry (materials of the scene, a known kind, at least one of the two, no two
    /// entries for the same contacts, matching some contact) and each class's law by the
    /// precedence. `flags`: messages name `--damping-pair` entries instead of `damping.pair`.
    pub fn resolve_table(
        &self,
        classes: &[ContactClass],
        materials: &[String],
        canonical: &dyn Fn(&str) -> String,
        flags: bool,
    ) -> AppResult<DampingTable> {
        let flags = flags || self.flags;
        let default = DampingSpec {
            pair: Vec::new(),
            ..self.clone()
        }
        .resolve(flags)?;
        let mut rules: Vec<PairRule> = Vec::with_capacity(self.pair.len());
        for (i, p) in self.pair.iter().enumerate() {
            let name = if flags {
                format!("--damping-pair[{}]", i + 1)
            } else {
                format!("damping.pair[{}]", i + 1)
            };
            let rule = p.resolve(&name, materials, canonical)?;
            if let Some(j) = rules
                .iter()
                .position(|r| r.kind == rule.kind && r.materials == rule.materials)
            {
                return Err(AppError::invalid(
                    name,
                    p.describe(),
                    format!(
                        "contacts no earlier entry names (entry {} names them already)",
                        j + 1
                    ),
                ));
            }
            if !classes.iter().any(|c| rule.rank(c).is_some()) {
                let have: Vec<String> = classes
                    .iter()
                    .map(|c| format!("{} {}-{}", c.kind.name(), c.materials[0], c.materials[1]))
                    .collect();
                return Err(AppError::invalid(
                    name,
                    p.describe(),
                    format!("contacts this scene has: {}", have.join(", ")),
                ));
            }
            rules.push(rule);
        }
        let classes = if rules.is_empty() {
            Vec::new()
        } else {
            classes
                .iter()
                .map(|c| {
                    let (rule, damping) = law_of(&rules, default, c);
                    ClassLaw {
                        class: c.clone(),
                        rule,
                        damping,
                    }
                })
                .collect()
        };
        Ok(DampingTable {
            default,
            rules,
            classes,
        })
    }
}

impl PairSpec {
    /// The entry as written, for messages.
    fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(k) = &self.kind {
            parts.push(format!("kind = {k}"));
        }
        if let Some(m) = &self.materials {
            parts.push(format!("materials = [{}]", m.join(", ")));
        }
        parts.join(", ")
    }

    /// Validates the entry (`name` names it in messages).
    fn resolve(
        &self,
        name: &str,
        materials: &[String],
        canonical: &dyn Fn(&str) -> String,
    ) -> AppResult<PairRule> {
        let kind = self
            .kind
            .as_deref()
            .map(|k| Kind::parse(&format!("{name}.kind"), k))
            .transpose()?;
        let mats = match &self.materials {
            None => None,
            Some(m) => {
                let field = format!("{name}.materials");
                if m.len() != 2 {
                    return Err(AppError::invalid(
                        field,
                        format!("[{}]", m.join(", ")),
                        "two material names (the two bodies in contact)",
                    ));
                }
                let mut pair = [canonical(&m[0]), canonical(&m[1])];
                for (given, c) in m.iter().zip(&pair) {
                    if !materials.contains(c) {
                        return Err(AppError::invalid(
                            field,
                            given,
                            format!("a material of this scene: {}", materials.join(", ")),
                        ));
                    }
                }
                pair.sort();
                Some(pair)
            }
        };
        if kind.is_none() && mats.is_none() {
            return Err(AppError::invalid(
                name,
                "(neither kind nor materials)",
                format!("kind ({KINDS}) and/or materials = [a, b]"),
            ));
        }
        let model = match (&self.model, self.restitution, self.damping_time_s) {
            (Some(m), _, _) => m.as_str(),
            (None, Some(_), None) => "tsuji",
            (None, None, Some(_)) => "kuwabara-kono",
            (None, Some(_), Some(_)) => "tsuji", // `law` names the stray constant
            (None, None, None) => {
                return Err(AppError::invalid(
                    format!("{name}.restitution"),
                    "(missing)",
                    "restitution (tsuji), damping_time_s (kuwabara-kono) or model = \"none\"",
                ));
            }
        };
        let field = |f: &str| format!("{name}.{f}");
        let damping = law(
            model,
            self.restitution,
            self.damping_time_s,
            &field,
            &format!("{name}.model"),
        )?;
        Ok(PairRule {
            kind,
            materials: mats,
            damping,
        })
    }
}

/// The damping the command-line flags give: `--damping` (default none), `--restitution`,
/// `--damping-time`.
pub fn from_flags(
    model: Option<&str>,
    restitution: Option<f64>,
    damping_time: Option<f64>,
) -> AppResult<Option<Damping>> {
    DampingSpec {
        model: model.unwrap_or("none").to_string(),
        restitution,
        damping_time_s: damping_time,
        pair: Vec::new(),
        flags: true,
    }
    .resolve(true)
}

impl Damping {
    /// The model's name.
    pub fn name(&self) -> &'static str {
        match self {
            Damping::Tsuji(_) => "tsuji",
            Damping::KuwabaraKono(_) => "kuwabara-kono",
        }
    }

    /// For `summary.json`.
    pub fn json(&self) -> serde_json::Value {
        match self {
            Damping::Tsuji(t) => serde_json::json!({
                "model": "tsuji",
                "restitution": t.restitution(),
                "alpha": t.alpha(),
                "law": "F = max(0, k d^1.5 + alpha sqrt(m* k) d^0.25 d_dot) in contact",
            }),
            Damping::KuwabaraKono(k) => serde_json::json!({
                "model": "kuwabara-kono",
                "damping_time_s": k.damping_time(),
                "law": "F = max(0, k d^1.5 + 1.5 A k d^0.5 d_dot) in contact",
            }),
        }
    }
}

/// Adds `pairs` under `law`, damped by `damping` if any.
pub fn add_contacts<L>(
    b: &mut SystemBuilder,
    law: L,
    damping: Option<Damping>,
    pairs: &[[usize; 2]],
) -> AppResult<()>
where
    L: PowerLawScaling,
{
    match damping {
        None => b.add_contacts(law, pairs),
        Some(Damping::Tsuji(t)) => b.add_contacts(Damped::new(law, t), pairs),
        Some(Damping::KuwabaraKono(k)) => b.add_contacts(Damped::new(law, k), pairs),
    }
    .map_err(AppError::Model)
}

/// Adds the walls under `law`, damped by `damping` if any.
pub fn add_walls<L>(
    b: &mut SystemBuilder,
    law: L,
    damping: Option<Damping>,
    walls: Vec<Wall>,
    material: dem_core::Material,
    particles: &[usize],
) -> AppResult<()>
where
    L: PowerLawScaling,
{
    match damping {
        None => b.add_walls(law, walls, material, particles),
        Some(Damping::Tsuji(t)) => b.add_walls(Damped::new(law, t), walls, material, particles),
        Some(Damping::KuwabaraKono(k)) => {
            b.add_walls(Damped::new(law, k), walls, material, particles)
        }
    }
    .map_err(AppError::Model)
}

/// Adds a lattice's contacts (the grid when regular) under `law`, damped by `damping` if any.
pub fn add_lattice_contacts<L, T>(
    b: &mut SystemBuilder,
    law: L,
    damping: Option<Damping>,
    lattice: &T,
    offset: usize,
) -> AppResult<()>
where
    L: PowerLawScaling,
    T: dem_core::Lattice + ?Sized,
{
    match damping {
        None => b.add_lattice_contacts(law, lattice, offset),
        Some(Damping::Tsuji(t)) => b.add_lattice_contacts(Damped::new(law, t), lattice, offset),
        Some(Damping::KuwabaraKono(k)) => {
            b.add_lattice_contacts(Damped::new(law, k), lattice, offset)
        }
    }
    .map_err(AppError::Model)
}

/// Adds `pairs` under `law`, contact `c` damped by `laws[c]` (`None`: elastic): one list per
/// model present (elastic, Tsuji, Kuwabara–Kono, in that order), each contact with its own
/// dashpot constant. When every contact has the same model this is one list in `pairs`' order,
/// the same bits as [`add_contacts`] with that law when the constants agree too.
pub fn add_contacts_each<L>(
    b: &mut SystemBuilder,
    law: L,
    pairs: &[[usize; 2]],
    laws: &[Option<Damping>],
) -> AppResult<()>
where
    L: PowerLawScaling,
{
    debug_assert_eq!(pairs.len(), laws.len());
    let group = |keep: &dyn Fn(&Option<Damping>) -> bool| -> (Vec<[usize; 2]>, Vec<Damping>) {
        let (p, l): (Vec<_>, Vec<_>) = pairs
            .iter()
            .zip(laws)
            .filter(|(_, d)| keep(d))
            .map(|(p, d)| (*p, *d))
            .unzip();
        (p, l.into_iter().flatten().collect())
    };
    let (elastic, _) = group(&|d| d.is_none());
    if !elastic.is_empty() {
        b.add_contacts(law.clone(), &elastic)
            .map_err(AppError::Model)?;
    }
    let (tsuji, t_laws) = group(&|d| matches!(d, Some(Damping::Tsuji(_))));
    if !tsuji.is_empty() {
        let dashpots: Vec<Tsuji> = t_laws
            .iter()
            .map(|d| match d {
                Damping::Tsuji(t) => *t,
                Damping::KuwabaraKono(_) => unreachable!("grouped by model"),
            })
            .collect();
        add_damped_each(b, &law, &tsuji, &dashpots)?;
    }
    let (kk, k_laws) = group(&|d| matches!(d, Some(Damping::KuwabaraKono(_))));
    if !kk.is_empty() {
        let dashpots: Vec<KuwabaraKono> = k_laws
            .iter()
            .map(|d| match d {
                Damping::KuwabaraKono(k) => *k,
                Damping::Tsuji(_) => unreachable!("grouped by model"),
            })
            .collect();
        add_damped_each(b, &law, &kk, &dashpots)?;
    }
    Ok(())
}

/// One list of `law` damped by `dashpots[c]` at contact `c`: the law is calibrated once per
/// distinct dashpot (a Tsuji α re-solved for a power law costs milliseconds), and each
/// contact's constant `c` is its own dashpot's, from its own pair's `k` and reduced mass.
fn add_damped_each<L, D>(
    b: &mut SystemBuilder,
    law: &L,
    pairs: &[[usize; 2]],
    dashpots: &[D],
) -> AppResult<()>
where
    L: PowerLawScaling,
    D: dem_contacts::Dashpot + PartialEq + Copy,
{
    let mut distinct: Vec<(D, Damped<L, D>)> = Vec::new();
    for d in dashpots {
        if !distinct.iter().any(|(x, _)| x == d) {
            distinct.push((*d, Damped::new(law.clone(), *d)));
        }
    }
    let calibrated = |d: &D| {
        &distinct
            .iter()
            .find(|(x, _)| x == d)
            .expect("collected above")
            .1
    };
    let list_law = calibrated(&dashpots[0]).clone();
    b.add_contacts_with(list_law, pairs, |_, c, x, y| {
        dem_core::Contact::pair_params(calibrated(&dashpots[c]), x, y)
    })
    .map_err(AppError::Model)
}

/// Adds a lattice's contacts (the grid when regular) under `law`, each kind
/// ([`Kind::of_bodies`]: sphere–sphere, sphere–cylinder) damped as `table` says for it. One
/// term: the kinds' dashpots must be of one model, a kind without one taking that model's
/// dashpot that applies no force (Tsuji at `e = 1`, Kuwabara–Kono at `A = 0`: the elastic
/// forces, bit for bit); Tsuji on one kind and Kuwabara–Kono on another is refused.
pub fn add_lattice_contacts_table<L, T>(
    b: &mut SystemBuilder,
    law: L,
    table: &DampingTable,
    lattice: &T,
    offset: usize,
) -> AppResult<()>
where
    L: PowerLawScaling,
    T: dem_core::Lattice + ?Sized,
{
    let ss = table.for_kind(Kind::SphereSphere);
    let sc = table.for_kind(Kind::SphereCylinder);
    if ss == sc {
        return add_lattice_contacts(b, law, ss, lattice, offset);
    }
    match (ss, sc) {
        (Some(Damping::KuwabaraKono(_)), Some(Damping::Tsuji(_)))
        | (Some(Damping::Tsuji(_)), Some(Damping::KuwabaraKono(_))) => Err(AppError::invalid(
            "damping.pair",
            "tsuji on one lattice contact kind, kuwabara-kono on the other",
            "one model for the lattice's sphere-sphere and sphere-cylinder contacts on this path (the grid holds one law)",
        )),
        (Some(Damping::KuwabaraKono(k)), _) | (_, Some(Damping::KuwabaraKono(k))) => {
            let idle = KuwabaraKono::new(0.0).map_err(AppError::Model)?;
            let pick = |d: Option<Damping>| match d {
                Some(Damping::KuwabaraKono(x)) => x,
                _ => idle,
            };
            add_lattice_each(b, &law, [pick(ss), pick(sc)], k, lattice, offset)
        }
        (Some(Damping::Tsuji(t)), _) | (_, Some(Damping::Tsuji(t))) => {
            let idle = Tsuji::from_restitution(1.0).map_err(AppError::Model)?;
            let pick = |d: Option<Damping>| match d {
                Some(Damping::Tsuji(x)) => x,
                _ => idle,
            };
            add_lattice_each(b, &law, [pick(ss), pick(sc)], t, lattice, offset)
        }
        (None, None) => unreachable!("equal, handled above"),
    }
}

/// The grid with dashpot `by_kind[0]` on sphere–sphere bonds, `by_kind[1]` on sphere–cylinder
/// ones (`first` calibrates the term's own law).
fn add_lattice_each<L, D, T>(
    b: &mut SystemBuilder,
    law: &L,
    by_kind: [D; 2],
    first: D,
    lattice: &T,
    offset: usize,
) -> AppResult<()>
where
    L: PowerLawScaling,
    D: dem_contacts::Dashpot + Copy,
    T: dem_core::Lattice + ?Sized,
{
    let laws = by_kind.map(|d| Damped::new(law.clone(), d));
    let term_law = Damped::new(law.clone(), first);
    b.add_lattice_contacts_with(term_law, lattice, offset, |_, x, y| {
        let k = match Kind::of_bodies(x, y) {
            Kind::SphereSphere => &laws[0],
            _ => &laws[1],
        };
        dem_core::Contact::pair_params(k, x, y)
    })
    .map_err(AppError::Model)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn classes() -> Vec<ContactClass> {
        vec![
            ContactClass::new(Kind::SphereSphere, "steel", "steel"),
            ContactClass::new(Kind::SphereCylinder, "steel", "ptfe"),
            ContactClass::new(Kind::Striker, "steel", "steel"),
            ContactClass::new(Kind::Wall, "steel", "delrin"),
        ]
    }

    fn pair(kind: Option<&str>, materials: Option<[&str; 2]>, e: f64) -> PairSpec {
        PairSpec {
            materials: materials.map(|m| m.iter().map(|x| x.to_string()).collect()),
            kind: kind.map(str::to_string),
            model: None,
            restitution: Some(e),
            damping_time_s: None,
        }
    }

    fn table(pairs: Vec<PairSpec>) -> AppResult<DampingTable> {
        let spec = DampingSpec {
            model: "tsuji".into(),
            restitution: Some(0.9),
            damping_time_s: None,
            pair: pairs,
            flags: false,
        };
        let mats = ["steel", "ptfe", "delrin"].map(String::from);
        spec.resolve_table(&classes(), &mats, &|n: &str| n.to_ascii_lowercase(), false)
    }

    fn e(t: &DampingTable, k: Kind) -> f64 {
        t.for_kind(k).and_then(|d| d.restitution()).unwrap_or(1.0)
    }

    /// Kind and materials over materials over kind over the default, whatever the order of
    /// the entries.
    #[test]
    fn precedence_is_kind_and_materials_then_materials_then_kind() {
        let entries = [
            pair(Some("striker"), None, 0.8),
            pair(None, Some(["steel", "steel"]), 0.7),
            pair(Some("sphere-sphere"), Some(["steel", "steel"]), 0.6),
            pair(Some("wall"), None, 0.5),
        ];
        for order in [[0, 1, 2, 3], [3, 2, 1, 0], [1, 3, 0, 2]] {
            let t = table(order.iter().map(|&i| entries[i].clone()).collect()).unwrap();
            // sphere-sphere steel-steel: kind + materials (0.6) beats materials (0.7).
            assert_eq!(e(&t, Kind::SphereSphere), 0.6, "{order:?}");
            // striker steel-steel: materials (0.7) beats kind (0.8).
            assert_eq!(e(&t, Kind::Striker), 0.7, "{order:?}");
            // wall: kind (0.5) beats the default.
            assert_eq!(e(&t, Kind::Wall), 0.5, "{order:?}");
            // sphere-cylinder: nothing matches, the default.
            assert_eq!(e(&t, Kind::SphereCylinder), 0.9, "{order:?}");
            let sc = t
                .classes
                .iter()
                .find(|c| c.class.kind == Kind::SphereCylinder)
                .unwrap();
            assert_eq!(sc.rule, None);
        }
    }

    /// Materials in either order and any spelling the scene's names normalise; a table without
    /// entries is the one law, and its summary is the law's as before.
    #[test]
    fn materials_in_either_order_and_the_one_law_case() {
        let t = table(vec![pair(None, Some(["PTFE", "steel"]), 0.65)]).unwrap();
        assert_eq!(e(&t, Kind::SphereCylinder), 0.65);
        assert_eq!(e(&t, Kind::SphereSphere), 0.9);
        let one = table(Vec::new()).unwrap();
        assert!(one.classes.is_empty() && one.rules.is_empty());
        assert_eq!(one.json(), one.default.unwrap().json());
        assert_eq!(e(&one, Kind::Wall), 0.9);
    }

    /// The refusals of the issue, each naming the entry and what is allowed.
    #[test]
    fn bad_entries_are_refused_with_the_field() {
        let msg = |p: Vec<PairSpec>| table(p).unwrap_err().to_string();
        let m = msg(vec![pair(None, Some(["steel", "brass"]), 0.7)]);
        assert!(
            m.contains("damping.pair[1].materials") && m.contains("brass"),
            "{m}"
        );
        let m = msg(vec![
            pair(None, Some(["steel", "ptfe"]), 0.7),
            pair(None, Some(["ptfe", "steel"]), 0.6),
        ]);
        assert!(
            m.contains("damping.pair[2]") && m.contains("entry 1"),
            "{m}"
        );
        let m = msg(vec![pair(Some("sphere-sphere"), None, 1.5)]);
        assert!(
            m.contains("damping.pair[1].restitution") && m.contains("1.5"),
            "{m}"
        );
        let m = msg(vec![pair(Some("sphere-sphere"), None, 0.0)]);
        assert!(m.contains("(0, 1]"), "{m}");
        let m = msg(vec![pair(Some("cylinder-cylinder"), None, 0.5)]);
        assert!(
            m.contains("damping.pair[1].kind") && m.contains(KINDS),
            "{m}"
        );
        let m = msg(vec![pair(None, None, 0.5)]);
        assert!(m.contains("damping.pair[1]") && m.contains("kind"), "{m}");
        // Materials of the scene that no contact joins (no ptfe-ptfe contact).
        let m = msg(vec![pair(None, Some(["ptfe", "ptfe"]), 0.5)]);
        assert!(m.contains("contacts this scene has"), "{m}");
    }
}

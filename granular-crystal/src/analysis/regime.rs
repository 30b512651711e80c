//! Regime classification of an extended crystal's force field (Fig. 3): *directional*, *2D pulsed*,
//! *2D transitional*, and the front's shape, from quantitative metrics of one snapshot of the eq. 3
//! total compressive force field taken before the front reaches the boundary region.
//!
//! **Coordinates.** Each particle's initial centre, relative to the central cylinder, gives its
//! distance `ρ` in sphere spacings (`2R`) and its *folded angle* `φ = atan(min(|x|,|y|) / max(|x|,|y|))`
//! in `[0°, 45°]`: 0° on a lattice axis (the sphere rows and columns through the centre), 45° on a
//! diagonal. Folding makes every metric invariant under the eight symmetries of the square lattice
//! by construction, to the last bit.
//!
//! **Metrics** (all reported, see [`Metrics`]):
//! * the field's largest force `F_max`; a particle is *reached* when `F > FRONT_LEVEL · F_max`;
//! * per sector, axis (`φ < SECTOR_HALF_WIDTH_DEG`) and diagonal (`φ > 45° − SECTOR_HALF_WIDTH_DEG`):
//!   the front's *reach* `ρ_s` (largest `ρ` of a reached particle); the radial profile `P(k)`, the
//!   largest force in each unit shell `k ≤ ρ < k + 1`; the *leading-front force* `L_s`, the largest
//!   `P` within [`LEAD_DEPTH`] spacings behind the reach; and the *trough* `T_s`, the smallest `P`
//!   in the [`TROUGH_WINDOW`] shells behind those; particles closer to the centre than
//!   [`SOURCE_RADIUS`] (the source) are left out of all of these;
//! * `axis_share = L_axis / (L_axis + L_diag)`: 1 when the front's force runs only along the lattice
//!   axes, ½ when axes and diagonals carry alike;
//! * `lead_over_trough = min(L_axis/T_axis, L_diag/T_diag)`: large when, in both directions, the
//!   field falls nearly to zero between the leading pulse and its wake (capped at [`RATIO_CAP`]);
//! * `reach_ratio = ρ_diag / ρ_axis`: 1 for a circle, √2 for a square with sides across the axes,
//!   1/√2 for a diamond;
//! * `convexity`: area of the front polygon (the reach in [`ANGLE_BINS`] folded-angle bins, unfolded
//!   to the full circle) over the area of its convex hull: 1 for a convex front, small for a cross.
//!
//! **Rules**: directional if `axis_share ≥ DIRECTIONAL_AXIS_SHARE`; else pulsed if
//! `lead_over_trough ≥ DISTINCT_LEAD` and `convexity ≥ CONVEX_MIN`; else transitional. Front shape:
//! *cross* when directional, else *square* if `reach_ratio ≥ SQUARE_MIN_RATIO`, *diamond* if
//! `reach_ratio ≤ DIAMOND_MAX_RATIO`, else *circular*.
use dem_core::Vec2;
use serde::{Deserialize, Serialize};

/// A particle counts as reached by the wave when its force exceeds this fraction of the field's
/// largest: a Hertzian pulse's precursor decays faster than exponentially, so 1 % of the peak is
/// already the front, while rounding-level forces ahead of it (1e-12 relative) never count.
pub const FRONT_LEVEL: f64 = 0.01;
/// Half-width of the axis and diagonal sectors, degrees: wide enough to hold several particles per
/// shell at the radii measured, narrow enough (a third of the 45° between axis and diagonal) that
/// the two sectors never share a particle.
pub const SECTOR_HALF_WIDTH_DEG: f64 = 15.0;
/// Depth of the leading front behind the reach, spacings: a Hertzian solitary pulse spans about five
/// particles, its peak within the first two to three behind its precursor.
pub const LEAD_DEPTH: f64 = 3.0;
/// Shells searched for the trough behind the leading front: a pulse that has separated from its
/// wake leaves a gap of several particles (about eight at the default size in the pulsed corner),
/// while the excitation zone at the centre stays out of the window until the front is past
/// `LEAD_DEPTH + TROUGH_WINDOW` = 11 spacings.
pub const TROUGH_WINDOW: usize = 8;
/// Particles closer than this (spacings) are the source, the four excited spheres (at 0.71) and
/// their neighbours (at 1.58), not the wave: they are left out of every metric but `max_force_n`
/// (the level that defines the front is relative to the whole field).
pub const SOURCE_RADIUS: f64 = 2.0;
/// Cap of the lead-over-trough ratios (a sector whose trough is exactly zero).
pub const RATIO_CAP: f64 = 1e3;
/// Folded-angle bins of the front polygon (5° each).
pub const ANGLE_BINS: usize = 9;
/// Directional when the axes carry at least this share of the leading front's force: the diagonal
/// front then carries at most a quarter of the axial one, i.e. the pulses run along the rows.
pub const DIRECTIONAL_AXIS_SHARE: f64 = 0.8;
/// A distinct leading pulse: in both sectors the profile behind it falls below 1/20 of its peak, so
/// the pulse is separated from the trailing field. A front that merges into its wake keeps troughs
/// of 10–40 % of its peak (all four experimental systems), a separated one falls to well below 1 %.
pub const DISTINCT_LEAD: f64 = 20.0;
/// A convex front: the front polygon fills at least this share of its convex hull (a circle or a
/// square sampled in 5° bins stays above 0.95; a cross of axis pulses is far below).
pub const CONVEX_MIN: f64 = 0.9;
/// Square front when the diagonal reach is at least this multiple of the axial one: about the
/// geometric middle (2^¼ = 1.19) between a circle's 1 and a square's √2.
pub const SQUARE_MIN_RATIO: f64 = 1.2;
/// Diamond front when the diagonal reach is at most this multiple of the axial one: about the
/// geometric middle (2^−¼ = 0.84) between a circle's 1 and a diamond's 1/√2.
pub const DIAMOND_MAX_RATIO: f64 = 0.85;

/// The definitions, for `summary.json`.
pub const DEFINITIONS: &str = "rho = distance from the central cylinder in sphere spacings 2R; \
folded angle phi = atan(min(|x|,|y|)/max(|x|,|y|)) in [0,45] deg; reached: F > 0.01 F_max; \
sectors: axis phi < 15 deg, diagonal phi > 30 deg; reach = largest rho of a reached particle; \
profile = largest F per unit shell of rho in the sector; lead = largest profile value within 3 \
spacings behind the reach; trough = smallest profile value in the 8 shells behind those; particles at rho < 2 (the source) are left out; \
axis_share = lead_axis/(lead_axis+lead_diagonal); lead_over_trough = min over sectors of \
lead/trough (cap 1e3); reach_ratio = reach_diagonal/reach_axis; convexity = area of the front \
polygon (reach in 9 folded 5-deg bins, unfolded) / area of its convex hull. directional if \
axis_share >= 0.8; else pulsed if lead_over_trough >= 20 and convexity >= 0.9; else transitional. \
front shape: cross if directional, else square if reach_ratio >= 1.2, diamond if <= 0.85, else \
circular. Measured on the last force-field snapshot before the front reached the boundary region.";

/// Propagation regime (Fig. 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Regime {
    /// Pulses along the lattice directions.
    Directional,
    /// A convex front with a distinct leading pulse.
    Pulsed,
    /// No distinct leading pulse.
    Transitional,
}

impl Regime {
    /// Name as written in files.
    pub fn name(self) -> &'static str {
        match self {
            Regime::Directional => "directional",
            Regime::Pulsed => "pulsed",
            Regime::Transitional => "transitional",
        }
    }
    /// Parses a name written by [`Regime::name`].
    pub fn parse(s: &str) -> Option<Self> {
        [Regime::Directional, Regime::Pulsed, Regime::Transitional]
            .into_iter()
            .find(|r| r.name() == s)
    }
}

/// Shape of the front.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FrontShape {
    /// Pulses along the axes only.
    Cross,
    /// Farther along the diagonals (sides across the axes).
    Square,
    /// Alike in all directions.
    Circular,
    /// Farther along the axes.
    Diamond,
}

impl FrontShape {
    /// Name as written in files.
    pub fn name(self) -> &'static str {
        match self {
            FrontShape::Cross => "cross",
            FrontShape::Square => "square",
            FrontShape::Circular => "circular",
            FrontShape::Diamond => "diamond",
        }
    }
}

/// The metrics behind a classification (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Metrics {
    /// Largest force of the field, N.
    pub max_force_n: f64,
    /// Reach of the front along the axes, spacings.
    pub reach_axis: f64,
    /// Reach along the diagonals, spacings.
    pub reach_diagonal: f64,
    /// `reach_diagonal / reach_axis`.
    pub reach_ratio: f64,
    /// Leading-front force on the axes, N.
    pub lead_axis_n: f64,
    /// Leading-front force on the diagonals, N.
    pub lead_diagonal_n: f64,
    /// Trough behind the leading front on the axes, N.
    pub trough_axis_n: f64,
    /// Trough on the diagonals, N.
    pub trough_diagonal_n: f64,
    /// `lead_axis / (lead_axis + lead_diagonal)`.
    pub axis_share: f64,
    /// `min(lead/trough)` over the two sectors.
    pub lead_over_trough: f64,
    /// Front polygon area over its convex hull's.
    pub convexity: f64,
}

impl Metrics {
    /// Names of the metrics, in [`Metrics::values`] order (CSV header).
    pub const NAMES: [&'static str; 11] = [
        "max_force_n",
        "reach_axis",
        "reach_diagonal",
        "reach_ratio",
        "lead_axis_n",
        "lead_diagonal_n",
        "trough_axis_n",
        "trough_diagonal_n",
        "axis_share",
        "lead_over_trough",
        "convexity",
    ];
    /// The values, in [`Metrics::NAMES`] order.
    pub fn values(&self) -> [f64; 11] {
        [
            self.max_force_n,
            self.reach_axis,
            self.reach_diagonal,
            self.reach_ratio,
            self.lead_axis_n,
            self.lead_diagonal_n,
            self.trough_axis_n,
            self.trough_diagonal_n,
            self.axis_share,
            self.lead_over_trough,
            self.convexity,
        ]
    }
}

/// A regime, a front shape and the metrics that gave them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Classification {
    /// The regime.
    pub regime: Regime,
    /// The front shape.
    pub shape: FrontShape,
    /// The metrics.
    pub metrics: Metrics,
}

/// Distance (spacings) and folded angle (degrees) of a point relative to the centre.
fn polar(p: Vec2, spacing: f64) -> (f64, f64) {
    let (a, b) = (p.x.abs(), p.y.abs());
    let (lo, hi) = (a.min(b), a.max(b));
    let phi = if hi == 0.0 {
        0.0
    } else {
        (lo / hi).atan().to_degrees()
    };
    ((a * a + b * b).sqrt() / spacing, phi)
}

/// Reach, lead and trough of the particles whose folded angle satisfies `inside`: the field's
/// radial profile in the sector is the largest force per unit-width shell of `ρ`.
fn sector(pts: &[(f64, f64, f64)], level: f64, inside: impl Fn(f64) -> bool) -> (f64, f64, f64) {
    let reach = pts
        .iter()
        .filter(|&&(_, phi, f)| inside(phi) && f > level)
        .map(|p| p.0)
        .fold(0.0f64, f64::max);
    let shells = reach.floor() as usize + 1;
    let mut profile: Vec<Option<f64>> = vec![None; shells];
    for &(rho, _, f) in pts.iter().filter(|p| inside(p.1) && p.0 <= reach) {
        let k = (rho.floor() as usize).min(shells - 1);
        profile[k] = Some(profile[k].map_or(f, |m: f64| m.max(f)));
    }
    let lead_from = (reach - LEAD_DEPTH).floor().max(0.0) as usize;
    let lead = profile[lead_from..]
        .iter()
        .flatten()
        .fold(0.0f64, |a, &b| a.max(b));
    let trough_from = lead_from.saturating_sub(TROUGH_WINDOW);
    let trough = profile[trough_from..lead_from]
        .iter()
        .flatten()
        .fold(f64::INFINITY, |a, &b| a.min(b));
    (reach, lead, if trough.is_finite() { trough } else { 0.0 })
}

fn ratio(lead: f64, trail: f64) -> f64 {
    if trail > 0.0 {
        (lead / trail).min(RATIO_CAP)
    } else if lead > 0.0 {
        RATIO_CAP
    } else {
        0.0
    }
}

/// Area of a polygon (shoelace), vertices in order.
fn area(v: &[(f64, f64)]) -> f64 {
    let n = v.len();
    0.5 * (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum::<f64>()
        .abs()
}

/// Convex hull (monotone chain), counter-clockwise.
fn hull(mut p: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    p.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut h: Vec<(f64, f64)> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

/// The front polygon's convexity from the reach per folded-angle bin.
fn convexity(pts: &[(f64, f64, f64)], level: f64) -> f64 {
    let width = 45.0 / ANGLE_BINS as f64;
    let mut reach = [0.0f64; ANGLE_BINS];
    for &(rho, phi, f) in pts {
        if f > level {
            let b = ((phi / width) as usize).min(ANGLE_BINS - 1);
            reach[b] = reach[b].max(rho);
        }
    }
    // Unfold: bin centres in [0°, 45°], mirrored to [45°, 90°], then to the four quadrants.
    let mut angles: Vec<(f64, f64)> = (0..ANGLE_BINS)
        .map(|b| ((b as f64 + 0.5) * width, reach[b]))
        .collect();
    let mirrored: Vec<(f64, f64)> = angles.iter().rev().map(|&(a, r)| (90.0 - a, r)).collect();
    angles.extend(mirrored);
    let quarter = angles.clone();
    for q in 1..4 {
        angles.extend(quarter.iter().map(|&(a, r)| (a + 90.0 * q as f64, r)));
    }
    let poly: Vec<(f64, f64)> = angles
        .iter()
        .map(|&(a, r)| (r * a.to_radians().cos(), r * a.to_radians().sin()))
        .collect();
    let h = area(&hull(poly.clone()));
    if h > 0.0 { area(&poly) / h } else { 0.0 }
}

/// Classifies the force field `force` (N per particle) of an extended crystal whose initial
/// positions (central cylinder at the origin) are `pos` and whose sphere spacing (`2R`) is `spacing`.
pub fn classify_field(spacing: f64, pos: &[Vec2], force: &[f64]) -> Classification {
    // The source (the excited spheres and their neighbours) is not part of the wave.
    let pts: Vec<(f64, f64, f64)> = pos
        .iter()
        .zip(force)
        .map(|(&p, &f)| {
            let (rho, phi) = polar(p, spacing);
            (rho, phi, f)
        })
        .filter(|p| p.0 >= SOURCE_RADIUS)
        .collect();
    let max_force = force.iter().cloned().fold(0.0f64, f64::max);
    let level = FRONT_LEVEL * max_force;
    let (ra, la, ta) = sector(&pts, level, |phi| phi < SECTOR_HALF_WIDTH_DEG);
    let (rd, ld, td) = sector(&pts, level, |phi| phi > 45.0 - SECTOR_HALF_WIDTH_DEG);
    let metrics = Metrics {
        max_force_n: max_force,
        reach_axis: ra,
        reach_diagonal: rd,
        reach_ratio: if ra > 0.0 { rd / ra } else { 0.0 },
        lead_axis_n: la,
        lead_diagonal_n: ld,
        trough_axis_n: ta,
        trough_diagonal_n: td,
        axis_share: if la + ld > 0.0 { la / (la + ld) } else { 0.0 },
        lead_over_trough: ratio(la, ta).min(ratio(ld, td)),
        convexity: convexity(&pts, level),
    };
    let (regime, shape) = decide(&metrics);
    Classification {
        regime,
        shape,
        metrics,
    }
}

/// The rules of the module documentation: the regime and the front shape that `metrics` give.
pub fn decide(metrics: &Metrics) -> (Regime, FrontShape) {
    let regime = if metrics.axis_share >= DIRECTIONAL_AXIS_SHARE {
        Regime::Directional
    } else if metrics.lead_over_trough >= DISTINCT_LEAD && metrics.convexity >= CONVEX_MIN {
        Regime::Pulsed
    } else {
        Regime::Transitional
    };
    let shape = if regime == Regime::Directional {
        FrontShape::Cross
    } else if metrics.reach_ratio >= SQUARE_MIN_RATIO {
        FrontShape::Square
    } else if metrics.reach_ratio <= DIAMOND_MAX_RATIO {
        FrontShape::Diamond
    } else {
        FrontShape::Circular
    };
    (regime, shape)
}

/// One finished point (what `points/m<i>_k<j>.json` holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    /// Index into the mass ratios.
    pub i: usize,
    /// Index into the stiffness ratios.
    pub j: usize,
    /// `m_c/m_s`.
    pub mass_ratio: f64,
    /// `E_c/E_s`.
    pub stiffness_ratio: f64,
    /// Regime name.
    pub regime: String,
    /// Front shape name.
    pub front_shape: String,
    /// Metrics, in [`Metrics::NAMES`] order.
    pub metrics: Vec<f64>,
    /// Time the metrics were measured at, s.
    pub analysis_time_s: f64,
    /// Steps.
    pub steps: u64,
    /// Step, s.
    pub dt_s: f64,
    /// Why the run stopped.
    pub stop_reason: String,
    /// Wall time of the time loop, s.
    pub wall_time_s: f64,
}

impl PointResult {
    /// The regime.
    pub fn regime(&self) -> Option<Regime> {
        Regime::parse(&self.regime)
    }
}

/// Front shape of a stored point.
pub fn shape_of(p: &PointResult) -> Option<FrontShape> {
    [
        FrontShape::Cross,
        FrontShape::Square,
        FrontShape::Circular,
        FrontShape::Diamond,
    ]
    .into_iter()
    .find(|s| s.name() == p.front_shape)
}

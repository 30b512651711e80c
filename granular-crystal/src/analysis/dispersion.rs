//! The record of a band-structure computation (`granular-crystal dispersion`), in Hz and in
//! units of π/a, as the report presents it.
use serde::Serialize;

/// One contact family of the cell at the static state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilyLoad {
    /// e.g. `sphere-sphere`, `sphere-cylinder`, `sphere 1-sphere 2`.
    pub family: String,
    /// Contacts of the family per cell.
    pub per_cell: usize,
    /// Static compressive force of each, N.
    pub force_n: f64,
    /// Static overlap of each, m.
    pub overlap_m: f64,
}

/// A gap between two bands along the path, Hz.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GapHz {
    /// The band below the gap (1-based, as in the CSV's columns).
    pub below_band: usize,
    /// Top of the band below, Hz.
    pub lower_hz: f64,
    /// Bottom of the band above, Hz.
    pub upper_hz: f64,
    /// Width, Hz.
    pub width_hz: f64,
}

/// The bands of a precompressed periodic lattice.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DispersionRecord {
    /// What lattice of which materials.
    pub system: String,
    /// The path's name, e.g. `Γ–X–M–Γ`.
    pub path: String,
    /// Static force of each sphere–sphere contact, N.
    pub precompression_n: f64,
    /// Whether the geometric stiffness of the loaded contacts is included.
    pub geometric_stiffness: bool,
    /// The lattice constant (length of the first lattice vector), m.
    pub lattice_constant_m: f64,
    /// Per contact family: per-cell count, force and overlap.
    pub contacts: Vec<FamilyLoad>,
    /// The path's corners and their distance along it, π/a.
    pub ticks: Vec<(String, f64)>,
    /// Distance along the path of each wave vector, π/a.
    pub distance: Vec<f64>,
    /// The wave vectors, π/a per axis.
    pub q: Vec<[f64; 2]>,
    /// Per wave vector, the band frequencies ascending, Hz (negative: ω² < 0).
    pub frequency_hz: Vec<Vec<f64>>,
    /// The gaps along the path.
    pub gaps: Vec<GapHz>,
    /// Long-wave speed of each acoustic branch along the path's first segment (from ω/q at
    /// q = 1e-4 π/a), m/s; a negative value: the branch is unstable there.
    pub long_wave_speeds_m_per_s: Vec<f64>,
    /// Frequencies at the wave vector asked for with `--q` (π/a per axis), Hz.
    pub at_q: Option<([f64; 2], Vec<f64>)>,
    /// One line per thing that looks wrong (negative ω² bands).
    pub warnings: Vec<String>,
}

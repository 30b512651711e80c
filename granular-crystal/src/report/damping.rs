//! The damping entries of a run's `summary.json`: written only for a damped run, so that an
//! elastic run's summary stays what it was, byte for byte.
use crate::model::damping::DampingTable;

/// Adds `damping` (the law and its constants, or the per-pair table as run: see
/// [`DampingTable::json`]) and `dissipated_energy_j` to `summary` when some contact was damped.
pub fn annotate(summary: &mut serde_json::Value, damping: &DampingTable, dissipated_j: f64) {
    if let (true, Some(map)) = (damping.is_damped(), summary.as_object_mut()) {
        map.insert("damping".into(), damping.json());
        map.insert("dissipated_energy_j".into(), dissipated_j.into());
        map.insert(
            "energy_error_definition".into(),
            "largest |E - E0| / E0 with E = kinetic + potential + dissipated energy".into(),
        );
    }
}

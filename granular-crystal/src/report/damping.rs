//! The damping entries of a run's `summary.json`: written only for a damped run, so that an
//! elastic run's summary stays what it was, byte for byte.
use crate::model::damping::Damping;

/// Adds `damping` (the law and its constants) and `dissipated_energy_j` to `summary` when the
/// run was damped.
pub fn annotate(summary: &mut serde_json::Value, damping: Option<Damping>, dissipated_j: f64) {
    if let (Some(d), Some(map)) = (damping, summary.as_object_mut()) {
        map.insert("damping".into(), d.json());
        map.insert("dissipated_energy_j".into(), dissipated_j.into());
        map.insert(
            "energy_error_definition".into(),
            "largest |E - E0| / E0 with E = kinetic + potential + dissipated energy".into(),
        );
    }
}

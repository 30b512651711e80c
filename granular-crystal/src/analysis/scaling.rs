//! One row of the scaling study (time per step and memory at one size and thread count) and the
//! rates derived from it.

/// One measurement: one size at one thread count.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingRow {
    /// Spheres per side.
    pub size: usize,
    /// Particles, `N² + (N − 1)²`.
    pub particles: usize,
    /// Contacts.
    pub contacts: usize,
    /// rayon threads.
    pub threads: usize,
    /// Timed steps (all blocks).
    pub steps: u64,
    /// Median block's wall time per step, ns.
    pub ns_per_step: f64,
    /// Fraction of the contacts closed at the end of the last timed block.
    pub closed_fraction: f64,
    /// Resident memory per particle, bytes (`None` where `/proc/self/status` cannot be read).
    pub bytes_per_particle: Option<f64>,
}

impl ScalingRow {
    /// Wall time per particle-step, ns.
    pub fn ns_per_particle_step(&self) -> f64 {
        self.ns_per_step / self.particles as f64
    }
    /// Wall time per contact-step, ns.
    pub fn ns_per_contact_step(&self) -> f64 {
        self.ns_per_step / self.contacts as f64
    }
}

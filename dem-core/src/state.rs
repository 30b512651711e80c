use crate::Vec2;

/// Particle state in structure-of-arrays form.
///
/// **Planar point masses.** Every particle has a position and a velocity in the plane
/// ([`crate::Vec2`]) and a mass: two translational degrees of freedom, no orientation, no spin.
/// That is all the crystals this framework was built for need: spheres and cylinders with their
/// centres in one plane, struck in it, with normal, frictionless contacts (forces along the line
/// of centres), so that the motion stays in the plane and no contact exerts a torque. Tangential
/// friction, rolling or out-of-plane motion would need rotational and third-axis state that is
/// not here (see [`crate::Lattice`]).
///
/// Positions and velocities change during a run; inverse masses, radii and species are fixed at
/// assembly (contact parameters were derived from them), so they are read-only here.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub(crate) time: f64,
    pub(crate) pos: Vec<Vec2>,
    pub(crate) vel: Vec<Vec2>,
    pub(crate) inv_mass: Vec<f64>,
    pub(crate) radius: Vec<f64>,
    pub(crate) species: Vec<u32>,
}

impl State {
    /// The particles `members` of this state, in that order, at its time: the state of a
    /// sub-system (an active set's window) without re-validating bodies already validated.
    ///
    /// # Panics
    /// When a member is not a particle of this state.
    pub fn subset(&self, members: &[usize]) -> State {
        State {
            time: self.time,
            pos: members.iter().map(|&i| self.pos[i]).collect(),
            vel: members.iter().map(|&i| self.vel[i]).collect(),
            inv_mass: members.iter().map(|&i| self.inv_mass[i]).collect(),
            radius: members.iter().map(|&i| self.radius[i]).collect(),
            species: members.iter().map(|&i| self.species[i]).collect(),
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Positions, m.
    pub fn pos(&self) -> &[Vec2] {
        &self.pos
    }
    /// Velocities, m/s.
    pub fn vel(&self) -> &[Vec2] {
        &self.vel
    }
    /// Inverse masses, 1/kg.
    pub fn inv_mass(&self) -> &[f64] {
        &self.inv_mass
    }
    /// Radii, m.
    pub fn radius(&self) -> &[f64] {
        &self.radius
    }
    /// Species ids (as given at assembly).
    pub fn species(&self) -> &[u32] {
        &self.species
    }

    /// Mutable views for integrators: `(time, positions, velocities, inverse masses)`.
    pub fn kinematics_mut(&mut self) -> (&mut f64, &mut [Vec2], &mut [Vec2], &[f64]) {
        (&mut self.time, &mut self.pos, &mut self.vel, &self.inv_mass)
    }

    /// Kinetic energy `Σ ½ m v²`, J.
    pub fn kinetic_energy(&self) -> f64 {
        self.vel
            .iter()
            .zip(&self.inv_mass)
            .map(|(v, im)| 0.5 * v.norm_squared() / im)
            .sum()
    }

    /// Total linear momentum `Σ m v`, kg·m/s.
    pub fn momentum(&self) -> Vec2 {
        self.vel
            .iter()
            .zip(&self.inv_mass)
            .fold(Vec2::zeros(), |acc, (v, im)| acc + v / *im)
    }

    /// Index of the first particle whose position or velocity is not finite, with which one it was.
    pub fn first_non_finite(&self) -> Option<(usize, &'static str)> {
        for (i, (x, v)) in self.pos.iter().zip(&self.vel).enumerate() {
            if !(x.x.is_finite() && x.y.is_finite()) {
                return Some((i, "position"));
            }
            if !(v.x.is_finite() && v.y.is_finite()) {
                return Some((i, "velocity"));
            }
        }
        None
    }

    /// Index of the fastest particle.
    pub fn fastest_particle(&self) -> usize {
        let mut best = (0, -1.0);
        for (i, v) in self.vel.iter().enumerate() {
            let s = v.norm_squared();
            if s > best.1 {
                best = (i, s);
            }
        }
        best.0
    }
}

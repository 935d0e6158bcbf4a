//! Energy bookkeeping.

use glam::DVec3;
use snow_core::{MotionKind, Particles};

/// The energies of a scene, J.
///
/// `dissipated` is found from the balance
/// E_dissipated = E_initial + W_walls − (E_kin + E_rot + E_pot + E_stored):
/// everything the contacts and damping took out. It includes the (bounded,
/// O(Δt²)) energy error of the integrator; a negative value larger than that
/// error means energy was created.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyReport {
    /// Translational kinetic energy Σ ½ m v² of the free grains, J.
    pub kinetic: f64,
    /// Rotational kinetic energy Σ ½ I ω² of the free grains, J.
    pub rotational: f64,
    /// Gravitational potential energy −Σ m g·x of the free grains, J.
    pub potential: f64,
    /// Elastic energy stored in the contacts and bonds, J.
    pub stored: f64,
    /// Work done on the grains by moving walls since the start, J.
    pub wall_work: f64,
    /// Energy dissipated since the start (by balance), J.
    pub dissipated: f64,
}

impl EnergyReport {
    /// Measures the energies of `particles`.
    pub fn measure(p: &Particles, gravity: DVec3, stored: f64, wall_work: f64, initial: f64) -> Self {
        let mut r = EnergyReport {
            stored,
            wall_work,
            ..Self::default()
        };
        for i in 0..p.len() {
            if p.motion()[i] != MotionKind::Free {
                continue;
            }
            let m = p.mass()[i];
            r.kinetic += 0.5 * m * p.velocity[i].length_squared();
            r.rotational += 0.5 * p.inertia()[i] * p.angular_velocity[i].length_squared();
            r.potential -= m * gravity.dot(p.position[i]);
        }
        r.dissipated = initial + wall_work - r.mechanical();
        r
    }

    /// Kinetic, rotational, potential and stored energy together, J.
    pub fn mechanical(&self) -> f64 {
        self.kinetic + self.rotational + self.potential + self.stored
    }
}

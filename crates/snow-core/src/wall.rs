//! Walls: infinite planes that move with a prescribed velocity.

use glam::DVec3;

use crate::error::{check_finite_vec, ParamError};
use crate::material::MaterialId;

/// An infinite plane wall. Grains live on the side its normal points to.
///
/// Walls have infinite mass: their motion is prescribed, never computed.
/// They become the platens of the compression experiment.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Wall {
    point: DVec3,
    normal: DVec3,
    /// Velocity of the wall, m/s.
    pub velocity: DVec3,
    /// Material of the wall (for laws that mix material constants).
    pub material: MaterialId,
}

impl Wall {
    /// A wall through `point` (m) with unit `normal` pointing into the grains.
    /// The normal is normalised; a zero or non-finite normal is an error.
    pub fn new(point: DVec3, normal: DVec3) -> Result<Self, ParamError> {
        check_finite_vec("wall point", point)?;
        check_finite_vec("wall normal", normal)?;
        let len = normal.length();
        if len <= 1e-300 {
            return Err(ParamError::Inconsistent(format!(
                "wall normal {normal} has zero length; give a non-zero direction"
            )));
        }
        Ok(Self {
            point,
            normal: normal / len,
            velocity: DVec3::ZERO,
            material: 0,
        })
    }

    /// Sets the prescribed velocity (m/s).
    pub fn with_velocity(mut self, velocity: DVec3) -> Result<Self, ParamError> {
        self.velocity = check_finite_vec("wall velocity", velocity)?;
        Ok(self)
    }

    /// Sets the material index.
    pub fn with_material(mut self, material: MaterialId) -> Self {
        self.material = material;
        self
    }

    /// A point on the plane, m.
    pub fn point(&self) -> DVec3 {
        self.point
    }

    /// Unit normal pointing into the grains.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// Signed distance of `x` from the plane, m (positive on the grains' side).
    #[inline]
    pub fn distance(&self, x: DVec3) -> f64 {
        (x - self.point).dot(self.normal)
    }

    /// Moves the wall by `velocity * dt` (dt in s).
    pub fn advance(&mut self, dt: f64) {
        self.point += self.velocity * dt;
    }
}

/// An axis-aligned box, m. Used to bound a scene; grains leaving it are reported.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Domain {
    /// Lower corner, m.
    pub min: DVec3,
    /// Upper corner, m.
    pub max: DVec3,
}

impl Domain {
    /// A box from its corners; each component of `min` must be below `max`.
    pub fn new(min: DVec3, max: DVec3) -> Result<Self, ParamError> {
        check_finite_vec("domain min", min)?;
        check_finite_vec("domain max", max)?;
        if !(min.cmplt(max).all()) {
            return Err(ParamError::Inconsistent(format!(
                "domain min {min} must be below max {max} in every component"
            )));
        }
        Ok(Self { min, max })
    }

    /// True if `x` lies inside the box (boundary included).
    #[inline]
    pub fn contains(&self, x: DVec3) -> bool {
        x.cmpge(self.min).all() && x.cmple(self.max).all()
    }

    /// The six walls of the box, normals pointing inwards.
    pub fn walls(&self) -> [Wall; 6] {
        let mk = |p: DVec3, n: DVec3| Wall {
            point: p,
            normal: n,
            velocity: DVec3::ZERO,
            material: 0,
        };
        [
            mk(self.min, DVec3::X),
            mk(self.max, -DVec3::X),
            mk(self.min, DVec3::Y),
            mk(self.max, -DVec3::Y),
            mk(self.min, DVec3::Z),
            mk(self.max, -DVec3::Z),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_normal_is_rejected() {
        assert!(Wall::new(DVec3::ZERO, DVec3::ZERO).is_err());
        assert!(Wall::new(DVec3::ZERO, DVec3::new(f64::NAN, 0.0, 1.0)).is_err());
    }

    #[test]
    fn distance_is_signed_along_the_normal() {
        let w = Wall::new(DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.0, 0.0, 2.0)).expect("valid");
        assert_eq!(w.distance(DVec3::new(5.0, 3.0, 1.5)), 0.5);
        assert_eq!(w.distance(DVec3::new(0.0, 0.0, 0.0)), -1.0);
    }

    #[test]
    fn inverted_domain_is_rejected() {
        assert!(Domain::new(DVec3::ONE, DVec3::ZERO).is_err());
    }
}

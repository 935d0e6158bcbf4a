//! Grains as a structure of arrays.

use glam::{DQuat, DVec3};

use crate::error::{check_finite_vec, check_positive, ParamError};
use crate::material::{MaterialId, MaterialTable};

/// Stable identity of a grain. Unlike its dense index, it never changes when
/// the particle store is reordered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ParticleTag(pub u32);

/// How a grain moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum MotionKind {
    /// Moves under the forces and torques acting on it.
    #[default]
    Free,
    /// Never moves; forces on it are still recorded.
    Fixed,
    /// Moves with its current velocity and angular velocity, whatever the forces.
    Prescribed,
}

/// Everything needed to add one grain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleSpec {
    /// Centre position, m.
    pub position: DVec3,
    /// Radius, m.
    pub radius: f64,
    /// Index into the material table; the density gives the mass.
    pub material: MaterialId,
    /// Initial velocity, m/s.
    pub velocity: DVec3,
    /// Initial angular velocity, rad/s.
    pub angular_velocity: DVec3,
    /// How the grain moves.
    pub motion: MotionKind,
}

impl ParticleSpec {
    /// A free grain at rest.
    pub fn new(position: DVec3, radius: f64) -> Self {
        Self {
            position,
            radius,
            material: 0,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::ZERO,
            motion: MotionKind::Free,
        }
    }

    /// Sets the initial velocity (m/s).
    pub fn with_velocity(mut self, v: DVec3) -> Self {
        self.velocity = v;
        self
    }

    /// Sets the initial angular velocity (rad/s).
    pub fn with_angular_velocity(mut self, w: DVec3) -> Self {
        self.angular_velocity = w;
        self
    }

    /// Sets the material index.
    pub fn with_material(mut self, m: MaterialId) -> Self {
        self.material = m;
        self
    }

    /// Sets the motion kind.
    pub fn with_motion(mut self, motion: MotionKind) -> Self {
        self.motion = motion;
        self
    }
}

/// The grains of a scene, stored as a structure of arrays indexed by a
/// dense index `0..len()`.
///
/// Kinematic state (position, velocity, ...) is public for integrators and
/// observers. Properties with invariants (radius, mass, motion kind, tag)
/// are read through accessors and changed through methods that keep them
/// consistent. For grains that are not [`MotionKind::Free`] the *dynamic*
/// inverse mass and inverse inertia are zero (they act as infinitely heavy);
/// [`Particles::mass`] keeps the real mass.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Particles {
    /// Centre positions, m.
    pub position: Vec<DVec3>,
    /// Velocities, m/s.
    pub velocity: Vec<DVec3>,
    /// Angular velocities, rad/s.
    pub angular_velocity: Vec<DVec3>,
    /// Orientations as unit quaternions (body to world).
    pub orientation: Vec<DQuat>,
    /// Total force of the current step, N.
    pub force: Vec<DVec3>,
    /// Total torque of the current step, N m.
    pub torque: Vec<DVec3>,
    radius: Vec<f64>,
    mass: Vec<f64>,
    inv_mass: Vec<f64>,
    inertia: Vec<f64>,
    inv_inertia: Vec<f64>,
    material: Vec<MaterialId>,
    motion: Vec<MotionKind>,
    tag: Vec<ParticleTag>,
    index_of_tag: Vec<u32>,
}

impl Particles {
    /// An empty store.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of grains.
    #[inline]
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True if there are no grains.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Adds a solid sphere: mass m = 4/3 π r³ ρ, moment of inertia 2/5 m r².
    /// Returns its tag. Rejects a non-positive or non-finite radius, a
    /// non-finite position or velocity and an unknown material.
    pub fn add(&mut self, spec: ParticleSpec, materials: &MaterialTable) -> Result<ParticleTag, ParamError> {
        check_positive("radius", spec.radius, "m")?;
        check_finite_vec("position", spec.position)?;
        check_finite_vec("velocity", spec.velocity)?;
        check_finite_vec("angular velocity", spec.angular_velocity)?;
        let density = materials.get(spec.material)?.density;
        let mass = 4.0 / 3.0 * std::f64::consts::PI * spec.radius.powi(3) * density;
        let inertia = 0.4 * mass * spec.radius * spec.radius;
        let tag = ParticleTag(self.index_of_tag.len() as u32);
        self.index_of_tag.push(self.len() as u32);
        self.position.push(spec.position);
        self.velocity.push(spec.velocity);
        self.angular_velocity.push(spec.angular_velocity);
        self.orientation.push(DQuat::IDENTITY);
        self.force.push(DVec3::ZERO);
        self.torque.push(DVec3::ZERO);
        self.radius.push(spec.radius);
        self.mass.push(mass);
        self.inertia.push(inertia);
        self.inv_mass.push(0.0);
        self.inv_inertia.push(0.0);
        self.material.push(spec.material);
        self.motion.push(spec.motion);
        self.tag.push(tag);
        let i = self.len() - 1;
        self.refresh_inverse(i);
        Ok(tag)
    }

    fn refresh_inverse(&mut self, i: usize) {
        let free = self.motion[i] == MotionKind::Free;
        self.inv_mass[i] = if free { 1.0 / self.mass[i] } else { 0.0 };
        self.inv_inertia[i] = if free { 1.0 / self.inertia[i] } else { 0.0 };
    }

    /// Whether the store is whole (for a store read from a saved state):
    /// every column as long as the store, the tags and their index a
    /// permutation of each other. Says what is not.
    pub fn check_consistent(&self) -> Result<(), String> {
        let n = self.len();
        let columns = [
            self.velocity.len(),
            self.angular_velocity.len(),
            self.orientation.len(),
            self.force.len(),
            self.torque.len(),
            self.radius.len(),
            self.mass.len(),
            self.inv_mass.len(),
            self.inertia.len(),
            self.inv_inertia.len(),
            self.material.len(),
            self.motion.len(),
            self.tag.len(),
        ];
        if columns.iter().any(|&c| c != n) {
            return Err(format!("grain columns of lengths {columns:?} for {n} grains"));
        }
        let tags = self.index_of_tag.len();
        let indexed = self
            .tag
            .iter()
            .enumerate()
            .all(|(i, t)| (t.0 as usize) < tags && self.index_of_tag[t.0 as usize] as usize == i);
        if !indexed {
            return Err("grain tags that do not match their index".into());
        }
        Ok(())
    }

    /// Radii, m.
    #[inline]
    pub fn radius(&self) -> &[f64] {
        &self.radius
    }

    /// Masses, kg.
    #[inline]
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// Dynamic inverse masses, 1/kg (zero for grains that are not free).
    #[inline]
    pub fn inv_mass(&self) -> &[f64] {
        &self.inv_mass
    }

    /// Moments of inertia about the centre, kg m².
    #[inline]
    pub fn inertia(&self) -> &[f64] {
        &self.inertia
    }

    /// Dynamic inverse moments of inertia, 1/(kg m²) (zero if not free).
    #[inline]
    pub fn inv_inertia(&self) -> &[f64] {
        &self.inv_inertia
    }

    /// Material indices.
    #[inline]
    pub fn material(&self) -> &[MaterialId] {
        &self.material
    }

    /// Motion kinds.
    #[inline]
    pub fn motion(&self) -> &[MotionKind] {
        &self.motion
    }

    /// Stable tags, by dense index.
    #[inline]
    pub fn tag(&self) -> &[ParticleTag] {
        &self.tag
    }

    /// Dense index of the grain with `tag`, if it exists.
    #[inline]
    pub fn index_of(&self, tag: ParticleTag) -> Option<usize> {
        self.index_of_tag.get(tag.0 as usize).map(|&i| i as usize)
    }

    /// Changes how grain `i` moves.
    pub fn set_motion(&mut self, i: usize, motion: MotionKind) {
        self.motion[i] = motion;
        self.refresh_inverse(i);
    }

    /// Sets all forces and torques to zero.
    pub fn clear_forces(&mut self) {
        self.force.iter_mut().for_each(|f| *f = DVec3::ZERO);
        self.torque.iter_mut().for_each(|t| *t = DVec3::ZERO);
    }

    /// Reorders the store so that new index `k` holds the grain that was at
    /// `order[k]`. `order` must be a permutation of `0..len()`; tags follow
    /// their grains.
    pub fn permute(&mut self, order: &[u32]) -> Result<(), ParamError> {
        let n = self.len();
        if order.len() != n {
            return Err(ParamError::Inconsistent(format!(
                "permutation has {} entries for {n} grains",
                order.len()
            )));
        }
        let mut seen = vec![false; n];
        for &o in order {
            let o = o as usize;
            if o >= n || seen[o] {
                return Err(ParamError::Inconsistent(format!(
                    "order is not a permutation of 0..{n}: entry {o} repeated or out of range"
                )));
            }
            seen[o] = true;
        }
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let new: Vec<T> = order.iter().map(|&o| v[o as usize]).collect();
            *v = new;
        }
        apply(&mut self.position, order);
        apply(&mut self.velocity, order);
        apply(&mut self.angular_velocity, order);
        apply(&mut self.orientation, order);
        apply(&mut self.force, order);
        apply(&mut self.torque, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.inv_mass, order);
        apply(&mut self.inertia, order);
        apply(&mut self.inv_inertia, order);
        apply(&mut self.material, order);
        apply(&mut self.motion, order);
        apply(&mut self.tag, order);
        for (k, t) in self.tag.iter().enumerate() {
            self.index_of_tag[t.0 as usize] = k as u32;
        }
        Ok(())
    }

    /// Disjoint borrows of the state an integrator changes and the
    /// properties it reads.
    pub fn kinematics_mut(&mut self) -> KinematicsMut<'_> {
        KinematicsMut {
            position: &mut self.position,
            velocity: &mut self.velocity,
            angular_velocity: &mut self.angular_velocity,
            orientation: &mut self.orientation,
            force: &mut self.force,
            torque: &mut self.torque,
            radius: &self.radius,
            mass: &self.mass,
            inv_mass: &self.inv_mass,
            inv_inertia: &self.inv_inertia,
            motion: &self.motion,
        }
    }

    /// Largest radius, m (0 for an empty store).
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }
}

/// Mutable kinematic state and read-only properties of all grains, borrowed
/// at once (see [`Particles::kinematics_mut`]).
#[derive(Debug)]
pub struct KinematicsMut<'a> {
    /// Positions, m.
    pub position: &'a mut [DVec3],
    /// Velocities, m/s.
    pub velocity: &'a mut [DVec3],
    /// Angular velocities, rad/s.
    pub angular_velocity: &'a mut [DVec3],
    /// Orientations.
    pub orientation: &'a mut [DQuat],
    /// Forces, N.
    pub force: &'a mut [DVec3],
    /// Torques, N m.
    pub torque: &'a mut [DVec3],
    /// Radii, m.
    pub radius: &'a [f64],
    /// Masses, kg.
    pub mass: &'a [f64],
    /// Dynamic inverse masses, 1/kg.
    pub inv_mass: &'a [f64],
    /// Dynamic inverse moments of inertia, 1/(kg m²).
    pub inv_inertia: &'a [f64],
    /// Motion kinds.
    pub motion: &'a [MotionKind],
}

impl<'a> KinematicsMut<'a> {
    /// Number of grains.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True if there are no grains.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// The same borrows for a shorter time (to pass them on and use them
    /// again afterwards).
    pub fn reborrow(&mut self) -> KinematicsMut<'_> {
        KinematicsMut {
            position: self.position,
            velocity: self.velocity,
            angular_velocity: self.angular_velocity,
            orientation: self.orientation,
            force: self.force,
            torque: self.torque,
            radius: self.radius,
            mass: self.mass,
            inv_mass: self.inv_mass,
            inv_inertia: self.inv_inertia,
            motion: self.motion,
        }
    }

    /// Splits into the grains `..mid` and `mid..`; the first part has all
    /// the grains if there are no more than `mid` (the arrays cut to the
    /// shortest).
    pub fn split_at(self, mid: usize) -> (KinematicsMut<'a>, KinematicsMut<'a>) {
        let mid = [
            self.velocity.len(),
            self.angular_velocity.len(),
            self.orientation.len(),
            self.force.len(),
            self.torque.len(),
            self.radius.len(),
            self.mass.len(),
            self.inv_mass.len(),
            self.inv_inertia.len(),
            self.motion.len(),
        ]
        .into_iter()
        .fold(self.len().min(mid), usize::min);
        let (position, position_rest) = self.position.split_at_mut(mid);
        let (velocity, velocity_rest) = self.velocity.split_at_mut(mid);
        let (angular_velocity, angular_velocity_rest) = self.angular_velocity.split_at_mut(mid);
        let (orientation, orientation_rest) = self.orientation.split_at_mut(mid);
        let (force, force_rest) = self.force.split_at_mut(mid);
        let (torque, torque_rest) = self.torque.split_at_mut(mid);
        let (radius, radius_rest) = self.radius.split_at(mid);
        let (mass, mass_rest) = self.mass.split_at(mid);
        let (inv_mass, inv_mass_rest) = self.inv_mass.split_at(mid);
        let (inv_inertia, inv_inertia_rest) = self.inv_inertia.split_at(mid);
        let (motion, motion_rest) = self.motion.split_at(mid);
        let head = KinematicsMut {
            position,
            velocity,
            angular_velocity,
            orientation,
            force,
            torque,
            radius,
            mass,
            inv_mass,
            inv_inertia,
            motion,
        };
        let tail = KinematicsMut {
            position: position_rest,
            velocity: velocity_rest,
            angular_velocity: angular_velocity_rest,
            orientation: orientation_rest,
            force: force_rest,
            torque: torque_rest,
            radius: radius_rest,
            mass: mass_rest,
            inv_mass: inv_mass_rest,
            inv_inertia: inv_inertia_rest,
            motion: motion_rest,
        };
        (head, tail)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;

    fn table() -> MaterialTable {
        MaterialTable::single(Material::ICE).expect("valid")
    }

    #[test]
    fn mass_and_inertia_of_a_solid_sphere() {
        let mut p = Particles::new();
        p.add(ParticleSpec::new(DVec3::ZERO, 0.5e-3), &table()).expect("valid");
        let m = 4.0 / 3.0 * std::f64::consts::PI * 0.5e-3f64.powi(3) * 917.0;
        assert!((p.mass()[0] / m - 1.0).abs() < 1e-14);
        assert!((p.inertia()[0] / (0.4 * m * 0.25e-6) - 1.0).abs() < 1e-14);
        assert!((p.mass()[0] - 4.8014e-7).abs() < 1e-10);
    }

    #[test]
    fn bad_particles_are_rejected() {
        let mut p = Particles::new();
        let t = table();
        assert!(matches!(
            p.add(ParticleSpec::new(DVec3::ZERO, 0.0), &t),
            Err(ParamError::OutOfRange { field: "radius", .. })
        ));
        assert!(matches!(
            p.add(ParticleSpec::new(DVec3::ZERO, -1.0), &t),
            Err(ParamError::OutOfRange { field: "radius", .. })
        ));
        assert!(matches!(
            p.add(ParticleSpec::new(DVec3::new(f64::NAN, 0.0, 0.0), 1.0), &t),
            Err(ParamError::NotFinite { field: "position", .. })
        ));
        assert!(matches!(
            p.add(ParticleSpec::new(DVec3::ZERO, 1.0).with_material(2), &t),
            Err(ParamError::BadIndex { field: "material", .. })
        ));
        assert!(p.is_empty());
    }

    #[test]
    fn permutation_keeps_tags_with_their_grains() {
        let mut p = Particles::new();
        let t = table();
        for k in 0..5 {
            p.add(ParticleSpec::new(DVec3::splat(k as f64), 1.0 + k as f64), &t)
                .expect("valid");
        }
        p.permute(&[4, 2, 0, 1, 3]).expect("permutation");
        for k in 0..5 {
            let i = p.index_of(ParticleTag(k)).expect("exists");
            assert_eq!(p.position[i], DVec3::splat(k as f64));
            assert_eq!(p.radius()[i], 1.0 + k as f64);
        }
        assert!(p.permute(&[0, 0, 1, 2, 3]).is_err());
        assert!(p.permute(&[0, 1]).is_err());
    }

    #[test]
    fn fixed_grains_have_zero_dynamic_inverse_mass() {
        let mut p = Particles::new();
        p.add(
            ParticleSpec::new(DVec3::ZERO, 1.0).with_motion(MotionKind::Fixed),
            &table(),
        )
        .expect("valid");
        assert_eq!(p.inv_mass()[0], 0.0);
        assert!(p.mass()[0] > 0.0);
        p.set_motion(0, MotionKind::Free);
        assert!(p.inv_mass()[0] > 0.0);
    }
}

//! Materials: the bulk properties of grain and wall matter.

use crate::error::{check_half_open, check_non_negative, check_open, check_positive, ParamError};

/// Index of a material in a [`MaterialTable`].
pub type MaterialId = u32;

/// Bulk properties of one material.
///
/// | field | symbol | unit | ice (default) |
/// |---|---|---|---|
/// | `density` | ρ | kg/m³ | 917 |
/// | `youngs_modulus` | E | Pa | 9.0e9 |
/// | `poisson_ratio` | ν | 1 | 0.32 |
/// | `friction` | μ | 1 | 0.3 |
/// | `restitution` | e | 1 | 0.5 |
///
/// Ice values: Petrovic 2003 (E, ν), Schulson & Fortt 2012 (μ in the slow,
/// creep-controlled branch), Higa et al. 1996 (e, spread 0.3–0.9).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Material {
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson ratio ν, dimensionless, in (-1, 0.5).
    pub poisson_ratio: f64,
    /// Coulomb friction coefficient μ, dimensionless, ≥ 0.
    pub friction: f64,
    /// Normal coefficient of restitution e, dimensionless, in (0, 1].
    pub restitution: f64,
}

impl Material {
    /// Polycrystalline ice near 0 °C (see the table above).
    pub const ICE: Material = Material {
        density: 917.0,
        youngs_modulus: 9.0e9,
        poisson_ratio: 0.32,
        friction: 0.3,
        restitution: 0.5,
    };

    /// Checks every field; the error names the first one out of range.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_positive("density", self.density, "kg/m^3")?;
        check_positive("youngs_modulus", self.youngs_modulus, "Pa")?;
        check_open("poisson_ratio", self.poisson_ratio, -1.0, 0.5, "1", "(-1, 0.5)")?;
        check_non_negative("friction", self.friction, "1")?;
        check_half_open("restitution", self.restitution, 0.0, 1.0, "1", "(0, 1]")?;
        Ok(())
    }

    /// Shear modulus G = E / (2 (1 + ν)), Pa.
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }
}

impl Default for Material {
    fn default() -> Self {
        Self::ICE
    }
}

/// Contact constants of a pair of materials, mixed once when the table is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaterialPair {
    /// Effective Young's modulus E* = [(1-ν₁²)/E₁ + (1-ν₂²)/E₂]⁻¹, Pa.
    pub effective_youngs_modulus: f64,
    /// Effective shear modulus G* = [2(2-ν₁)(1+ν₁)/E₁ + 2(2-ν₂)(1+ν₂)/E₂]⁻¹, Pa.
    pub effective_shear_modulus: f64,
    /// Friction coefficient of the pair: the smaller of the two, dimensionless.
    pub friction: f64,
    /// Restitution of the pair: the smaller of the two, dimensionless.
    pub restitution: f64,
}

impl MaterialPair {
    /// Mixes two materials. A material with a very large Young's modulus
    /// (e.g. 1e30 Pa) acts as rigid.
    pub fn mix(a: &Material, b: &Material) -> Self {
        let compliance = |m: &Material| (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus;
        let shear = |m: &Material| 2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.youngs_modulus;
        MaterialPair {
            effective_youngs_modulus: 1.0 / (compliance(a) + compliance(b)),
            effective_shear_modulus: 1.0 / (shear(a) + shear(b)),
            friction: a.friction.min(b.friction),
            restitution: a.restitution.min(b.restitution),
        }
    }
}

/// The materials of a scene, with every pair mixed in advance.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialTable {
    materials: Vec<Material>,
    pairs: Vec<MaterialPair>,
}

impl MaterialTable {
    /// Builds a table; each material is validated.
    pub fn new(materials: Vec<Material>) -> Result<Self, ParamError> {
        if materials.is_empty() {
            return Err(ParamError::Inconsistent(
                "a material table needs at least one material".into(),
            ));
        }
        for m in &materials {
            m.validate()?;
        }
        let n = materials.len();
        let mut pairs = Vec::with_capacity(n * n);
        for a in &materials {
            for b in &materials {
                pairs.push(MaterialPair::mix(a, b));
            }
        }
        Ok(Self { materials, pairs })
    }

    /// A table holding one material.
    pub fn single(material: Material) -> Result<Self, ParamError> {
        Self::new(vec![material])
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// Always false: a table holds at least one material.
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// The material with index `id`, or an error naming the valid indices.
    pub fn get(&self, id: MaterialId) -> Result<&Material, ParamError> {
        self.materials.get(id as usize).ok_or_else(|| ParamError::BadIndex {
            field: "material",
            value: id as usize,
            valid: format!("0..{}", self.materials.len()),
        })
    }

    /// All materials in index order.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// Index of the pair (a, b) into [`MaterialTable::pair_by_index`].
    #[inline]
    pub fn pair_index(&self, a: MaterialId, b: MaterialId) -> u32 {
        a * self.materials.len() as u32 + b
    }

    /// Mixed constants of the pair with index from [`MaterialTable::pair_index`].
    #[inline]
    pub fn pair_by_index(&self, index: u32) -> &MaterialPair {
        &self.pairs[index as usize]
    }

    /// Mixed constants of materials `a` and `b` (must be valid indices).
    #[inline]
    pub fn pair(&self, a: MaterialId, b: MaterialId) -> &MaterialPair {
        self.pair_by_index(self.pair_index(a, b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ice_is_valid_and_shear_modulus_matches_formula() {
        Material::ICE.validate().expect("ice is valid");
        let g = Material::ICE.shear_modulus();
        assert!((g - 9.0e9 / 2.64).abs() < 1.0);
    }

    #[test]
    fn bad_materials_are_rejected_with_the_field_named() {
        let cases: [(Material, &str); 5] = [
            (
                Material {
                    density: 0.0,
                    ..Material::ICE
                },
                "density",
            ),
            (
                Material {
                    youngs_modulus: -1.0,
                    ..Material::ICE
                },
                "youngs_modulus",
            ),
            (
                Material {
                    poisson_ratio: 0.5,
                    ..Material::ICE
                },
                "poisson_ratio",
            ),
            (
                Material {
                    friction: -0.1,
                    ..Material::ICE
                },
                "friction",
            ),
            (
                Material {
                    restitution: 0.0,
                    ..Material::ICE
                },
                "restitution",
            ),
        ];
        for (m, name) in cases {
            match m.validate() {
                Err(ParamError::OutOfRange { field, .. }) => assert_eq!(field, name),
                other => panic!("expected OutOfRange for {name}, got {other:?}"),
            }
        }
        let nan = Material {
            restitution: f64::NAN,
            ..Material::ICE
        };
        assert!(matches!(
            nan.validate(),
            Err(ParamError::NotFinite {
                field: "restitution",
                ..
            })
        ));
    }

    #[test]
    fn mixing_two_equal_materials_halves_the_compliance() {
        let p = MaterialPair::mix(&Material::ICE, &Material::ICE);
        let e_star = Material::ICE.youngs_modulus / (2.0 * (1.0 - 0.32f64.powi(2)));
        assert!((p.effective_youngs_modulus / e_star - 1.0).abs() < 1e-12);
    }

    #[test]
    fn unknown_material_index_is_an_error() {
        let t = MaterialTable::single(Material::ICE).expect("valid");
        assert!(matches!(t.get(3), Err(ParamError::BadIndex { value: 3, .. })));
    }
}

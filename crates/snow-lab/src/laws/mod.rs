//! Laws an experiment takes: [`LawBundle`] (the contact and bond laws of a
//! rig), [`SnowLaws`] (the parameters of the default snow laws, with their
//! units and sources) and [`LawRegistry`] (law kinds by name, so that a
//! scene file can name its laws).
//!
//! # Scene files
//!
//! A scene names laws in the tables `[contact.normal]`,
//! `[contact.tangential]`, `[bond.law]`, `[bond.creep]`,
//! `[bond.sintering]`, `[bond.rupture]` and `[bond.formation]`, each with a
//! `kind` and that kind's keys (SI units). A section left out keeps the
//! snow law; a key left out takes the default given below (the snow
//! value for the snow laws' own kinds). Unknown sections, kinds and keys
//! are refused with the valid ones listed; a value of the wrong type or
//! out of range is refused with its key, its value and the valid range.
//!
//! ```toml
//! [contact.normal]
//! kind = "walton_braun"
//! k1 = 2e5            # N/m
//! restitution = 0.5   # or k2 (N/m), not both
//!
//! [bond.rupture]
//! kind = "mohr_coulomb"
//! cohesion = 1.1e6        # Pa
//! friction_angle = 0.5    # rad
//! tensile_strength = 1.1e6
//!
//! [bond.creep]
//! kind = "glen"
//! enhancement = 10
//! scheme = "backward_euler"   # or "forward_euler"
//! ```
//!
//! | section | kind | keys (default) |
//! |---|---|---|
//! | `contact.normal` | `walton_braun` | `k1` N/m (2e5), `restitution` (0.5) or `k2` N/m |
//! | | `linear_spring_dashpot` | `k` N/m (required), `restitution` or `damping_rate` 1/s (one required), `attraction` (false) |
//! | | `hertz` | `restitution` (the material pair's) |
//! | `contact.tangential` | `coulomb_spring` | `k_t` N/m (2/7 × 2e5), `friction` (0.3), `damping_rate` 1/s (0) |
//! | | `walton_braun_friction` | `k_t0` N/m (2/7 × 2e5), `friction` (0.3), `exponent` (1/3) |
//! | | `mindlin` | `restitution` (the material pair's) |
//! | | `frictionless` | – |
//! | `bond.law` | `beam` | `youngs_modulus` Pa (9e9), `poisson_ratio` (0.32), `shear` (`"timoshenko"` or `"euler_bernoulli"`), `neck_length` over bond radius (0: centre distance), `sintered_neck` (false; true: the neck of two sintered spheres), `damping_ratio` (0) |
//! | `bond.creep` | `glen` | `exponent` (3), `rate_factor` Pa⁻ⁿ s⁻¹ (3.5e-25), `reference_temperature` K (263.15), `activation_energy_cold` J/mol (60e3), `activation_energy_warm` J/mol (115e3), `enhancement` (1) |
//! | | `glen_table` | `exponent` (3), `knots` = [[T K, A Pa⁻ⁿ s⁻¹], ...] (required) |
//! | | `sinha` | Sinha's transient creep: `c1` (9), `unit_grain_size` m (1e-3), `grain_size` m (1e-3), `exponent_b` in [0.2, 0.8] (0.34), `retardation_rate` 1/s (2.5e-4), `viscous_rate` 1/s (1.76e-7), `unit_stress` Pa (1e6), `viscous_exponent` ≥ 1 (3), `reference_temperature` K (263.15), `activation_energy` J/mol (67e3) |
//! | | `none` | – |
//! | | (every kind) | `scheme`: `"backward_euler"` (default) or `"forward_euler"` |
//! | `bond.sintering` | `hobbs_mason` | `n` (5), `m` (3), `rate` m^m/s (3.5e-18), `reference_temperature` K (263.15), `activation_energy` J/mol (41.4e3), `max_ratio` (1), `pressure` (a table: `factor` c_h (1) and the keys of `glen`; given: pressure sintering) |
//! | | `none` | – |
//! | `bond.rupture` | `max_stress` | `tensile_strength` Pa (1.1e6), `shear_strength` Pa (1.1e6) |
//! | | `mohr_coulomb` | `cohesion` Pa, `friction_angle` rad, `tensile_strength` Pa (all required) |
//! | | `tension_compression` | `tensile_strength` Pa (1.1e6), `compressive_strength` Pa (5e6), `shear_strength` Pa (1.1e6) |
//! | | `unbreakable` | – |
//! | `bond.formation` | `sustained_contact` | `duration` s (1), `min_overlap` over R* (1e-4), `radius_factor` (1) |
//! | | `none` | – |
//!
//! A downstream crate adds its own kinds with `LawRegistry::register_*`.

mod builtin;
mod bundle;
pub mod pieces;
mod registry;
mod toml_de;

pub use builtin::{
    BeamParams, CoulombSpringParams, GlenParams, GlenTableParams, HobbsMasonParams, MaxStressParams, MohrCoulombParams,
    NoParams, PressureParams, RestitutionParams, ShearName, SinteredContactParams, SpringDashpotParams,
    SustainedContactParams, TensionCompressionParams, WaltonBraunFrictionParams, WaltonBraunParams,
};
pub use bundle::{LawBundle, LawNames, Sintering, SnowLaws, CALIBRATED_NECK_STRENGTH};
pub use pieces::{
    BondLawPiece, CreepPiece, FormationPiece, NormalPiece, RupturePiece, SinteringPiece, TangentialPiece,
};
pub use registry::{LawError, LawRegistry, Slot};

#[cfg(test)]
mod tests;

//! What a test records: the series of its records and its summary.

use super::*;

/// One row of the stress–strain series.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CompressionRecord {
    /// Axial strain (platen displacement / initial height).
    pub strain: f64,
    /// Axial stress: top platen force / initial cross-section, Pa
    /// (compression positive).
    pub stress_pa: f64,
    /// Axial force on the top platen, N.
    pub top_force_n: f64,
    /// Axial force on the bottom platen, N.
    pub bottom_force_n: f64,
    /// Bonds broken so far.
    pub broken_bonds: usize,
    /// Of those, broken in tension, in shear, in more than one mode at
    /// once, and in compression.
    pub broken_by_mode: [usize; 4],
    /// Intact bonds.
    pub bonds: usize,
    /// Bonds formed during the test so far.
    pub formed_bonds: usize,
    /// Kinetic energy, translational and rotational, J.
    pub kinetic_j: f64,
    /// Of it, the rotational kinetic energy Σ ½ I ω², J.
    pub rotational_j: f64,
    /// Elastic energy in contacts and bonds, J.
    pub stored_j: f64,
    /// Energy dissipated so far, J.
    pub dissipated_j: f64,
    /// Inertial number I = S ε̇ d √(ρ_p / p), with ρ_p the grain density and p the running peak stress.
    pub inertial_number: f64,
    /// Physical time, s.
    pub physical_time_s: f64,
    /// Time-scaling factor S at the record.
    pub time_scale: f64,
}

/// The series' column names, in order.
pub const RECORD_COLUMNS: [&str; 18] = [
    "strain",
    "stress_pa",
    "top_force_n",
    "bottom_force_n",
    "broken_bonds",
    "broken_tension",
    "broken_shear",
    "broken_mixed",
    "broken_compression",
    "bonds",
    "formed_bonds",
    "kinetic_j",
    "rotational_j",
    "stored_j",
    "dissipated_j",
    "inertial_number",
    "physical_time_s",
    "time_scale",
];

impl CompressionRecord {
    /// The values in the order of [`RECORD_COLUMNS`].
    pub fn values(&self) -> [f64; 18] {
        [
            self.strain,
            self.stress_pa,
            self.top_force_n,
            self.bottom_force_n,
            self.broken_bonds as f64,
            self.broken_by_mode[0] as f64,
            self.broken_by_mode[1] as f64,
            self.broken_by_mode[2] as f64,
            self.broken_by_mode[3] as f64,
            self.bonds as f64,
            self.formed_bonds as f64,
            self.kinetic_j,
            self.rotational_j,
            self.stored_j,
            self.dissipated_j,
            self.inertial_number,
            self.physical_time_s,
            self.time_scale,
        ]
    }
}

/// What a test found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompressionSummary {
    /// Largest axial stress, Pa.
    pub peak_stress_pa: f64,
    /// Strain at the largest stress.
    pub strain_at_peak: f64,
    /// Mean stress over the last quarter of the strain range, Pa.
    pub plateau_stress_pa: f64,
    /// Fracture drops: stress drops deeper than [`DROP_DEPTH`] of the
    /// running peak during which at least [`FRACTURE_SHARE`] of the bonds
    /// broke (see [`stress_drops`]).
    pub stress_drops: usize,
    /// Deepest stress drop, as a fraction of the running peak before it.
    pub deepest_drop: f64,
    /// Deepest stress drop after the stress first came within 5 % of its
    /// final peak (after yield), as a fraction of the running peak.
    pub deepest_drop_after_yield: f64,
    /// Ruptures over the bonds at the start (above 1 when bonds formed
    /// during the test broke as well).
    pub broken_fraction: f64,
    /// Brittle (at least [`BRITTLE_DROPS`] fracture drops, or one deeper
    /// than [`FAILURE_DEPTH`] of the running peak) or ductile.
    pub regime: Regime,
    /// Time-scaling factor used: at the end of the test, the largest (an
    /// adaptive S only grows).
    pub time_scale: f64,
    /// Time-scaling factor at the start (equal to `time_scale` unless
    /// adaptive).
    pub time_scale_start: f64,
    /// Enhancement factor on Glen's A of the spec's snow laws
    /// ([`CompressionSpec::creep_enhancement`]).
    pub creep_enhancement: f64,
    /// The laws of the test.
    pub laws: LawNames,
    /// Density scaling factor f used (grain masses × f²).
    pub density_scaling: f64,
    /// Time step as a fraction of the critical step
    /// ([`CompressionSpec::time_step_safety`]).
    pub time_step_safety: f64,
    /// Steps between two looks at the slow laws
    /// ([`CompressionSpec::slow_law_interval`]).
    pub slow_law_interval: u64,
    /// Largest inertial number met.
    pub max_inertial_number: f64,
    /// Share of the kinetic energy in the grains' rotation, over the
    /// whole test: Σ rotational / Σ kinetic energy of the records (0 if
    /// nothing moved).
    pub rotational_energy_share: f64,
    /// Records above the inertial limit (with [`OnInertia::Warn`]).
    pub inertia_warnings: usize,
    /// Grains.
    pub grains: usize,
    /// Bonds at the start.
    pub bonds: usize,
    /// Bonds broken.
    pub broken_bonds: usize,
    /// Steps taken.
    pub steps: u64,
    /// Time step, s.
    pub dt: f64,
    /// Wall-clock time of the loading, s.
    pub wall_time_s: f64,
    /// The sample as generated.
    pub sample: SampleReport,
}

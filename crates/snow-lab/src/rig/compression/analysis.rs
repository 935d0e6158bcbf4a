//! What a test's records say: stress drops, the regime, the
//! ductile–brittle transition of a sweep, the summary.

use super::*;

/// Depth of a counted stress drop, as a fraction of the running peak.
pub const DROP_DEPTH: f64 = 0.1;
/// Counted drops that make a test brittle.
pub const BRITTLE_DROPS: usize = 2;
/// Depth of a single fracture drop that makes a test brittle on its own
/// (a sample that fails through at once), as a fraction of the running
/// peak.
pub const FAILURE_DEPTH: f64 = 0.5;
/// Share of the initial bonds that must break during a drop for it to be
/// a fracture (at least one bond): a fall of the stress without ruptures
/// is relaxation by creep, not brittle failure.
pub const FRACTURE_SHARE: f64 = 1e-3;

/// One fall of the axial stress: from a local maximum to the following
/// minimum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StressDrop {
    /// Strain at the maximum.
    pub strain: f64,
    /// Stress at the maximum, Pa.
    pub from_pa: f64,
    /// Stress at the minimum, Pa.
    pub to_pa: f64,
    /// Depth (from − to) over the running peak at the maximum.
    pub depth: f64,
    /// Bonds that broke during the fall.
    pub ruptures: usize,
}

/// The falls of the stress in `records` (with the bonds that broke in
/// each), found as the swings of a zigzag
/// with a reversal threshold of 2 % of the running peak: a fall ends where
/// the stress has risen again by that much, so noise neither splits a
/// fall nor counts as one. Only falls deeper than 2 % are listed.
pub fn stress_drops(records: &[CompressionRecord]) -> Vec<StressDrop> {
    const REVERSAL: f64 = 0.02;
    let mut out = Vec::new();
    // (strain, stress, broken bonds) at the last maximum and minimum
    let (mut peak, mut high, mut low) = (0.0f64, (0.0, 0.0f64, 0usize), (0.0, f64::INFINITY, 0usize));
    let mut falling = false;
    let drop = |high: (f64, f64, usize), low: (f64, f64, usize), peak: f64| StressDrop {
        strain: high.0,
        from_pa: high.1,
        to_pa: low.1,
        depth: (high.1 - low.1) / peak.max(f64::MIN_POSITIVE),
        ruptures: low.2.saturating_sub(high.2),
    };
    for r in records {
        let s = r.stress_pa;
        peak = peak.max(s);
        let h = REVERSAL * peak;
        let here = (r.strain, s, r.broken_bonds);
        if falling {
            if s < low.1 {
                low = here;
            }
            if s > low.1 + h {
                // the fall from `high` to `low` is over
                out.push(drop(high, low, peak));
                falling = false;
                high = here;
            }
        } else if s >= high.1 {
            high = here;
        } else if s < high.1 - h {
            falling = true;
            low = here;
        }
    }
    if falling {
        out.push(drop(high, low, peak));
    }
    out.retain(|d| d.depth > REVERSAL);
    out
}

/// Where a set of tests at different strain rates changes from ductile
/// to brittle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Transition {
    /// Ductile at and below `ductile`, brittle at and above `brittle`
    /// (1/s); `estimate` is their geometric mean.
    Between {
        /// Fastest ductile rate, 1/s.
        ductile: f64,
        /// Slowest brittle rate, 1/s.
        brittle: f64,
        /// √(ductile × brittle), 1/s.
        estimate: f64,
    },
    /// Every rate brittle: the transition lies below the slowest.
    BelowSlowest,
    /// Every rate ductile: the transition lies above the fastest.
    AboveFastest,
    /// Brittle and ductile rates interleave.
    NotMonotone,
}

/// The ductile–brittle transition of tests given as (strain rate in 1/s,
/// summary).
pub fn transition(runs: &[(f64, &CompressionSummary)]) -> Transition {
    let mut sorted: Vec<(f64, bool)> = runs.iter().map(|(r, s)| (*r, s.regime == Regime::Brittle)).collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let changes = sorted.windows(2).filter(|w| w[0].1 != w[1].1).count();
    match (sorted.first(), changes) {
        (None, _) => Transition::NotMonotone,
        (Some(&(_, true)), 0) => Transition::BelowSlowest,
        (Some(&(_, false)), 0) => Transition::AboveFastest,
        (Some(&(_, false)), 1) => {
            let k = sorted.windows(2).position(|w| w[0].1 != w[1].1).unwrap_or(0);
            let (ductile, brittle) = (sorted[k].0, sorted[k + 1].0);
            Transition::Between {
                ductile,
                brittle,
                estimate: (ductile * brittle).sqrt(),
            }
        }
        _ => Transition::NotMonotone,
    }
}

/// Bonds broken so far in tension, in shear, in more than one mode at
/// once and in compression (a mode of a criterion of another kind counts
/// as mixed).
pub(super) fn ruptures_by_mode(sim: &Simulation) -> [usize; 4] {
    sim.ruptures().iter().fold([0; 4], |mut n, e| {
        n[match e.mode {
            RuptureMode::Tension => 0,
            RuptureMode::Shear => 1,
            RuptureMode::Compression => 3,
            _ => 2,
        }] += 1;
        n
    })
}

/// Σ rotational / Σ kinetic energy over `records` (0 if nothing moved).
fn rotational_share(records: &[CompressionRecord]) -> f64 {
    let kinetic: f64 = records.iter().map(|r| r.kinetic_j).sum();
    let rotational: f64 = records.iter().map(|r| r.rotational_j).sum();
    if kinetic > 0.0 {
        rotational / kinetic
    } else {
        0.0
    }
}

#[allow(clippy::too_many_arguments)]
pub(super) fn summarise(
    records: &[CompressionRecord],
    spec: &CompressionSpec,
    [start_scale, scale]: [f64; 2],
    max_inertial: f64,
    warnings: usize,
    report: &SampleReport,
    bonds: usize,
    steps: u64,
    dt: f64,
    wall: f64,
    laws: LawNames,
) -> CompressionSummary {
    let (mut peak, mut at) = (0.0f64, 0.0);
    for r in records {
        if r.stress_pa > peak {
            peak = r.stress_pa;
            at = r.strain;
        }
    }
    let last = records.last().map_or(0.0, |r| r.strain);
    let tail: Vec<f64> = records
        .iter()
        .filter(|r| r.strain >= 0.75 * last)
        .map(|r| r.stress_pa)
        .collect();
    let plateau = if tail.is_empty() {
        0.0
    } else {
        tail.iter().sum::<f64>() / tail.len() as f64
    };
    let drops = stress_drops(records);
    let fractures = (FRACTURE_SHARE * bonds as f64).ceil().max(1.0) as usize;
    let fracture: Vec<&StressDrop> = drops
        .iter()
        .filter(|d| d.depth > DROP_DEPTH && d.ruptures >= fractures)
        .collect();
    let counted = fracture.len();
    let failed_through = fracture.iter().any(|d| d.depth > FAILURE_DEPTH);
    let deepest = drops.iter().map(|d| d.depth).fold(0.0, f64::max);
    // yield: the stress first within 5 % of its peak
    let yield_strain = records
        .iter()
        .find(|r| r.stress_pa >= 0.95 * peak)
        .map_or(0.0, |r| r.strain);
    let after_yield = drops
        .iter()
        .filter(|d| d.strain >= yield_strain)
        .map(|d| d.depth)
        .fold(0.0, f64::max);
    let broken = records.last().map_or(0, |r| r.broken_bonds);
    let regime = if counted >= BRITTLE_DROPS || failed_through {
        Regime::Brittle
    } else {
        Regime::Ductile
    };
    CompressionSummary {
        peak_stress_pa: peak,
        strain_at_peak: at,
        plateau_stress_pa: plateau,
        stress_drops: counted,
        deepest_drop: deepest,
        deepest_drop_after_yield: after_yield,
        broken_fraction: broken as f64 / bonds.max(1) as f64,
        regime,
        time_scale: scale,
        time_scale_start: start_scale,
        creep_enhancement: spec.creep_enhancement,
        laws,
        density_scaling: spec.density_scaling,
        time_step_safety: spec.time_step_safety,
        slow_law_interval: spec.slow_law_interval,
        max_inertial_number: max_inertial,
        rotational_energy_share: rotational_share(records),
        inertia_warnings: warnings,
        grains: report.grains,
        bonds,
        broken_bonds: broken,
        steps,
        dt,
        wall_time_s: wall,
        sample: report.clone(),
    }
}

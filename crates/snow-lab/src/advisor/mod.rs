//! The model advisor: the cheapest model a compression test needs.
//!
//! From the scene alone (strain rate, final strain, temperature, grain
//! size, neck ratio and strength), [`advise`] computes the numbers that
//! decide which slow physics matters over the test, and switches off each
//! law whose predicted effect on the result stays under a tolerance:
//!
//! - **creep**: the share of its stress that a neck loaded to its strength
//!   σ_t relaxes over the test's physical duration T, by the closed form of
//!   Glen relaxation, 1 − (1 + (n−1) E b σ_tⁿ⁻¹ T)^(−1/(n−1)) (with it the
//!   Deborah number τ_r/T, τ_r = 1/(n E b σ_tⁿ⁻¹)). The neck at its strength
//!   is the one that relaxes fastest, so this bounds every neck's share.
//! - **sintering**: twice the relative growth of the sample's necks over T
//!   by free sintering (Hobbs–Mason's closed form from the sample's neck
//!   ratio): a neck's stiffness and strength go as its radius squared.
//! - **bond formation**: a test shorter than the formation time forms no
//!   bond at all, so the rule is switched off exactly.
//! - **rotation** is kept: the bonds' bending and twisting moments turn
//!   the grains whatever rotation's share of the kinetic energy, which the
//!   run measures.
//!
//! The tolerance is shared in three equal parts: the laws switched off
//! (their predicted effects summed), the time step and the slow-law
//! interval; what their predicted errors leave goes to the time scale.
//! Then it picks the numerics:
//!
//! - **time step**: the largest fraction of the critical step whose error
//!   the `compression-step` study measured at or below its share
//!   ([`PACKING_STEP_ERRORS`]); never above [`MAX_PACKING_SAFETY`], a
//!   margin below the fraction at which that study's packing fails.
//! - **slow-law interval** k: a law looked at every k-th step lags by up to
//!   k − 1 steps; with creep, the predicted error is
//!   [`LAG_COEFFICIENT`] (k − 1) S Δt / τ_r, the relaxation a neck at its
//!   strength misses between two looks, the coefficient fitted to the
//!   `slow-laws` study; with only sintering or formation left,
//!   (k − 1) S Δt over the formation time. The largest power of two up to
//!   [`MAX_SLOW_INTERVAL`] within the share.
//! - **time scale** S: with an automatic S, the largest whose predicted
//!   error against S = 1 ([`TIME_SCALE_ERRORS`], the `time-scale` study,
//!   as a function of the inertial number at the reference stress) is
//!   within what the laws, the step and the interval left of the
//!   tolerance, and whose inertial number stays within the limit; never
//!   below the rig's S (the largest keeping I at half its limit), whose
//!   own predicted error the advice reports beside it.
//!
//! What it switched off and set, and why, is in [`Advice::decisions`] and
//! [`Advice::settings`]; `snow-dem compress --advise` applies it and
//! writes `advice.json` beside the summary. [`advise_collision`] advises
//! the time step of a binary collision from the `collision-step` study's
//! envelope of the restitution error.
//! The advisor predicts; docs/accuracy.md reports what it saves and what
//! it costs in accuracy on measured runs.

use serde::Serialize;
use snow_bond::creep::{relaxation_time, relaxed_stress, CreepLaw, ZERO_CELSIUS};
use snow_core::error::{check_half_open, check_positive};
use snow_core::ParamError;

use crate::laws::Sintering;
use crate::rig::compression::{inertial_number_at, time_scale_for, CompressionSpec};

mod collision;
mod numerics;

pub use collision::{
    advise_collision, CollisionAdvice, CollisionScene, RESTITUTION_STEP_ENVELOPE, RESTITUTION_STEP_SCAN,
};
pub use numerics::{
    time_scale_error, LAG_COEFFICIENT, MAX_PACKING_SAFETY, MAX_SLOW_INTERVAL, PACKING_STEP_ERRORS, TIME_SCALE_ERRORS,
};

/// The tolerance of `snow-dem compress --advise` unless given: 2 % of the
/// key result.
pub const DEFAULT_TOLERANCE: f64 = 0.02;

/// One law kept or switched off, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decision {
    /// The law: `"creep"`, `"sintering"`, `"bond formation"` or
    /// `"rotation"`.
    pub law: &'static str,
    /// Whether the advised model keeps it.
    pub kept: bool,
    /// The reason, with the numbers.
    pub why: String,
}

/// A numerical setting the advisor chose, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Setting {
    /// The setting: `"time step / critical step"` or `"slow-law interval"`.
    pub name: &'static str,
    /// Its value (a fraction, or steps).
    pub value: f64,
    /// Its predicted error of the key result, 1.
    pub predicted_error: f64,
    /// The reason, with the numbers.
    pub why: String,
}

/// What the advisor found for a test, and the test it advises.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Advice {
    /// Largest predicted change of the result, 1 (e.g. 0.02 = 2 %).
    pub tolerance: f64,
    /// Physical duration of the test, final strain over strain rate, s.
    pub duration_s: f64,
    /// Relaxation time of a neck at its strength, τ_r = 1/(n E b σ_tⁿ⁻¹), s.
    pub relaxation_time_s: f64,
    /// Deborah number of bond creep, τ_r / T.
    pub creep_deborah: f64,
    /// Share of its stress a neck at its strength relaxes over the test.
    pub creep_relaxation: f64,
    /// Relative growth of the sample's necks by free sintering over the test.
    pub neck_growth: f64,
    /// Time scale S of the test.
    pub time_scale: f64,
    /// Inertial number at S and the reference stress.
    pub inertial_number: f64,
    /// Each slow law, kept or switched off.
    pub decisions: Vec<Decision>,
    /// Critical step of a bond of the sample's neck ratio between two of
    /// its grains, √(m/k) with k = E π r_b² / (2 r), s: the advisor's
    /// estimate of the rig's.
    pub critical_step_s: f64,
    /// The time step and the slow-law interval chosen.
    pub settings: Vec<Setting>,
    /// The advised test: `spec` with the laws switched off.
    #[serde(skip)]
    pub spec: CompressionSpec,
}

impl Advice {
    /// The laws the advised model switched off.
    pub fn switched_off(&self) -> impl Iterator<Item = &Decision> {
        self.decisions.iter().filter(|d| !d.kept)
    }
}

impl std::fmt::Display for Advice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "advice (tolerance {:.3} %): test of {:.4e} s, Deborah number of creep {:.3e}, inertial number {:.2e} at S = {:.4e}",
            100.0 * self.tolerance,
            self.duration_s,
            self.creep_deborah,
            self.inertial_number,
            self.time_scale
        )?;
        for d in &self.decisions {
            writeln!(
                f,
                "  {} {}: {}",
                if d.kept { "keeps" } else { "switches off" },
                d.law,
                d.why
            )?;
        }
        for s in &self.settings {
            writeln!(f, "  sets {} = {}: {}", s.name, format_setting(s.value), s.why)?;
        }
        Ok(())
    }
}

/// The advice for `spec` at `tolerance` (in (0, 1]), relative change of
/// the key result (peak or plateau stress) that a switched-off law may
/// cause. A spec whose strain rate, final strain, neck strength, grain
/// radius or neck ratio is out of range is refused, naming the field.
pub fn advise(spec: &CompressionSpec, tolerance: f64) -> Result<Advice, ParamError> {
    check_half_open("advisor tolerance", tolerance, 0.0, 1.0, "1", "(0, 1]")?;
    check_positive("strain rate", spec.strain_rate, "1/s")?;
    check_half_open("final strain", spec.final_strain, 0.0, 0.9, "1", "(0, 0.9]")?;
    check_positive("bond strength", spec.bond_strength, "Pa")?;
    check_positive("grain radius", spec.sample.grain_radius, "m")?;
    check_positive("bond radius / grain radius", spec.sample.bond_ratio, "1")?;
    let laws = spec.snow_laws();
    let duration = spec.final_strain / spec.strain_rate;
    let temperature = ZERO_CELSIUS + spec.temperature_celsius;
    let ice = laws.ice_creep()?;
    let (modulus, n) = (laws.bond_youngs_modulus, ice.exponent());
    let b = ice.uniaxial_coefficient(temperature);
    let strength = spec.bond_strength;
    let tau = relaxation_time(modulus, b, n, strength);
    let relaxation = 1.0 - relaxed_stress(strength, modulus, b, n, duration) / strength;
    let r = spec.sample.grain_radius;
    let neck = spec.sample.bond_ratio * r;
    let growth = match laws.sintering_law()? {
        Some(law) => law.grown_radius(neck, r, duration, temperature) / neck - 1.0,
        None => 0.0,
    };
    let mut advised = spec.clone();
    let share = tolerance / 3.0;
    let mut decisions = Vec::with_capacity(3);
    let mut used = 0.0;
    decisions.push(creep_decision(&mut advised, share, &mut used, relaxation, tau));
    decisions.push(sintering_decision(&mut advised, share, &mut used, growth));
    decisions.push(formation_decision(&mut advised, duration));
    decisions.push(rotation_decision());
    let scale = time_scale_for(spec);
    let critical = numerics::critical_step(spec, laws.bond_youngs_modulus);
    let step = numerics::step_setting(&mut advised, share);
    let lag = numerics::Lag {
        scaled_step_s: scale * advised.time_step_safety * critical,
        relaxation_time_s: advised.creep.then_some(tau),
        formation_time_s: (advised.formation_time > 0.0).then_some(advised.formation_time),
        sintering: (advised.sintering != Sintering::None).then_some((2.0 * growth, duration)),
    };
    let mut interval = numerics::interval_setting(&mut advised, share, &lag);
    let left = tolerance - used - step.predicted_error - interval.predicted_error;
    let time_scale = numerics::time_scale_setting(&mut advised, left);
    if time_scale.value > scale {
        // the slow laws lag more at the larger S: the interval again, within
        // what the time scale left
        let lag = numerics::Lag {
            scaled_step_s: lag.scaled_step_s * time_scale.value / scale,
            ..lag
        };
        let rest = tolerance - used - step.predicted_error - time_scale.predicted_error;
        interval = numerics::interval_setting(&mut advised, rest.min(share), &lag);
    }
    Ok(Advice {
        tolerance,
        duration_s: duration,
        relaxation_time_s: tau,
        creep_deborah: tau / duration,
        creep_relaxation: relaxation,
        neck_growth: growth,
        time_scale: scale,
        inertial_number: inertial_number_at(spec, scale, spec.strain_rate, spec.reference_stress),
        decisions,
        critical_step_s: critical,
        settings: vec![step, interval, time_scale],
        spec: advised,
    })
}

/// A setting's value as written: exact when short (0.7, 128), to five
/// digits otherwise (a time scale).
fn format_setting(value: f64) -> String {
    let short = format!("{value}");
    if short.len() <= 6 {
        short
    } else {
        format!("{value:.4e}")
    }
}

pub(crate) fn percent(x: f64) -> String {
    format!("{:.3} %", 100.0 * x)
}

/// Creep off if a neck at its strength relaxes (`relaxation`) less than
/// what is left of the laws' share `share` of the tolerance after `used`
/// (which then grows by it); `tau` its relaxation time, s.
fn creep_decision(spec: &mut CompressionSpec, share: f64, used: &mut f64, relaxation: f64, tau: f64) -> Decision {
    if !spec.creep {
        return off("creep", "off in the test as given".into());
    }
    let why = format!(
        "a neck at its strength ({:.4e} Pa) relaxes {} of its stress over the test (τ_r = {tau:.3e} s)",
        spec.bond_strength,
        percent(relaxation)
    );
    if *used + relaxation < share {
        *used += relaxation;
        spec.creep = false;
        off("creep", format!("{why}, below its share of the tolerance"))
    } else {
        kept("creep", why)
    }
}

/// Sintering off if the necks' stiffness and strength grow (twice the
/// radius growth `growth`) by less than what is left of the laws' share
/// `share` of the tolerance after `used` (which then grows by it).
fn sintering_decision(spec: &mut CompressionSpec, share: f64, used: &mut f64, growth: f64) -> Decision {
    if spec.sintering == Sintering::None {
        return off("sintering", "off in the test as given".into());
    }
    let grows = format!(
        "necks of r_b/r_g = {} grow {} over the test (stiffness and strength {})",
        spec.sample.bond_ratio,
        percent(growth),
        percent(2.0 * growth)
    );
    if *used + 2.0 * growth < share {
        *used += 2.0 * growth;
        spec.sintering = Sintering::None;
        off("sintering", format!("{grows}, below its share of the tolerance"))
    } else {
        kept("sintering", grows)
    }
}

/// Bond formation off if the test (`duration`, s) is shorter than the
/// formation time: exact, no bond could form.
fn formation_decision(spec: &mut CompressionSpec, duration: f64) -> Decision {
    if spec.formation_time <= 0.0 {
        return off("bond formation", "off in the test as given".into());
    }
    let lasts = format!(
        "the test lasts {duration:.3e} s, formation takes {:.3e} s",
        spec.formation_time
    );
    if duration < spec.formation_time {
        spec.formation_time = 0.0;
        off("bond formation", format!("{lasts}: no bond can form"))
    } else {
        kept("bond formation", lasts)
    }
}

/// Rotation is kept in a bonded sample, whatever its share of the kinetic
/// energy: a bond carries bending and twisting moments, and they turn its
/// grains. The share is not known before the sample breaks; the run
/// measures it.
fn rotation_decision() -> Decision {
    kept(
        "rotation",
        "bonds carry bending and twisting moments, which turn the grains, whatever rotation's share of the kinetic \
         energy (measured in the run: the summary's rotational_energy_share)"
            .into(),
    )
}

fn off(law: &'static str, why: String) -> Decision {
    Decision { law, kept: false, why }
}

fn kept(law: &'static str, why: String) -> Decision {
    Decision { law, kept: true, why }
}

//! The advisor's numerics: the time step and the slow-law interval of a
//! compression test, from the error models of the studies.

use crate::rig::compression::{inertial_number_at, time_scale_for, CompressionSpec, TimeScale, TIME_STEP_SAFETY};
use snow_core::Material;

use super::{percent, Setting};

/// Error of the stress–strain curve of a bonded packing at each fraction
/// of the critical step, against a run at 0.1: the `compression-step`
/// study (reduced grown sample, 4e-2 1/s, to 0.3 %; docs/accuracy.md). The
/// advisor takes the largest fraction whose error is within its share.
pub const PACKING_STEP_ERRORS: [(f64, f64); 5] = [
    (0.2, 7.3e-4),
    (0.35, 2.5e-3),
    (0.5, 4.2e-3),
    (0.6, 4.5e-3),
    (0.7, 4.4e-3),
];

/// Largest fraction of the critical step the advisor sets: the packing of
/// the `compression-step` study fails between 0.8 and 0.9 (its curve off
/// by 37 % at 0.9), a grain of the bonded cantilever between 0.7 and 0.9.
pub const MAX_PACKING_SAFETY: f64 = 0.7;

/// Coefficient c of the lag error of creep looked at every k-th step,
/// c (k − 1) S Δt / τ_r: the largest ratio of the measured curve error to
/// (k − 1) S Δt / τ_r over the `slow-laws` study at 4.6e-5 1/s for
/// k = 16 … 256, with Δt the advisor's estimate of the step.
pub const LAG_COEFFICIENT: f64 = 0.07;

/// Largest slow-law interval the advisor sets, steps.
pub const MAX_SLOW_INTERVAL: u64 = 256;

/// Error of the stress–strain curve up to its peak against the time
/// scale, against a run at S = 1: the `time-scale` study (reduced grown
/// sample, 4e-2 1/s, to 0.3 %; docs/accuracy.md) at S = 2, 4, 8, 16, 32
/// and 64, each S given as its inertial number at the reference stress,
/// I = S ε̇ d √(ρ_p/p_ref) with ε̇ = 4e-2 1/s, d = 1 mm, ρ_p = 917 kg/m³ and
/// p_ref = 1 kPa, so that the table carries over to other rates and grain
/// sizes. The brittle test is where inertia matters most: a bound for a
/// ductile one.
pub const TIME_SCALE_ERRORS: [(f64, f64); 6] = [
    (7.661e-5, 1.424e-4),
    (1.532e-4, 8.793e-4),
    (3.064e-4, 2.347e-3),
    (6.129e-4, 2.081e-2),
    (1.226e-3, 3.074e-2),
    (2.452e-3, 5.536e-2),
];

/// The time-scaling error at inertial number `i` (at the reference
/// stress): [`TIME_SCALE_ERRORS`] interpolated log-log, extended below its
/// first point along its first segment; infinite past its last point.
pub fn time_scale_error(i: f64) -> f64 {
    match TIME_SCALE_ERRORS.iter().position(|&(x, _)| x >= i) {
        Some(k) => {
            let ((x0, e0), slope) = segment(k);
            e0 * (i / x0).powf(slope)
        }
        None => f64::INFINITY,
    }
}

/// The inertial number at which [`time_scale_error`] reaches `error`
/// (the table's last point at most).
fn inertia_for_error(error: f64) -> f64 {
    let t = &TIME_SCALE_ERRORS;
    match t.iter().position(|&(_, e)| e >= error) {
        Some(k) => {
            let ((x0, e0), slope) = segment(k);
            x0 * (error / e0).powf(1.0 / slope)
        }
        None => t[t.len() - 1].0,
    }
}

/// The segment of [`TIME_SCALE_ERRORS`] that ends at its point `k` (the
/// first segment for `k` = 0): its first point and its log-log slope.
fn segment(k: usize) -> ((f64, f64), f64) {
    let t = &TIME_SCALE_ERRORS;
    let ((x0, e0), (x1, e1)) = if k == 0 { (t[0], t[1]) } else { (t[k - 1], t[k]) };
    ((x0, e0), (e1 / e0).ln() / (x1 / x0).ln())
}

/// The time scale: with an automatic S, the largest S whose predicted
/// time-scaling error (against S = 1, [`time_scale_error`] at its inertial
/// number at the reference stress) is within `left`, the tolerance the
/// laws, the step and the interval left, and whose inertial number at the
/// reference stress stays within the limit; never below the rig's own S
/// (whose predicted error the full model carries too, and the advice
/// reports). A fixed or adaptive S is the user's and is kept.
pub(crate) fn time_scale_setting(spec: &mut CompressionSpec, left: f64) -> Setting {
    let rig = time_scale_for(spec);
    let given = spec.clone();
    let inertia = |s: f64| inertial_number_at(&given, s, given.strain_rate, given.reference_stress);
    let own = time_scale_error(inertia(rig));
    let (value, why) = if spec.time_scale != TimeScale::Auto {
        (rig, "the time scale given is kept".to_string())
    } else {
        let target = inertia_for_error(left).min(spec.inertial_limit);
        let best = (rig * target / inertia(rig)).max(rig);
        spec.time_scale = TimeScale::Fixed(best);
        let chosen = if best > rig {
            format!(
                "raised to the largest S within the {} of the tolerance left",
                percent(left)
            )
        } else {
            format!(
                "kept: no larger S is within the {} of the tolerance left",
                percent(left)
            )
        };
        (best, chosen)
    };
    let error = time_scale_error(inertia(value));
    Setting {
        name: "time scale S",
        value,
        predicted_error: error,
        why: format!(
            "{why}; the time-scale study predicts {} against S = 1 at I = {:.2e} (the rig's S = {rig:.4e}: {})",
            percent(error),
            inertia(value),
            percent(own)
        ),
    }
}

/// Estimate of the rig's critical step for `spec`: √(m/k) of a grain of
/// the sample's radius on a bond of its neck ratio spanning the centre
/// distance, k = E π r_b² / (2 r) with E `youngs_modulus` (Pa) of the
/// bond law, m under density scaling; s.
pub(crate) fn critical_step(spec: &CompressionSpec, youngs_modulus: f64) -> f64 {
    let r = spec.sample.grain_radius;
    let rb = spec.sample.bond_ratio * r;
    let f2 = spec.density_scaling * spec.density_scaling;
    let mass = Material::ICE.density * f2 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let stiffness = youngs_modulus * std::f64::consts::PI * rb * rb / (2.0 * r);
    (mass / stiffness).sqrt()
}

/// The time step: the largest fraction of [`PACKING_STEP_ERRORS`] within
/// `share` of the tolerance and at most [`MAX_PACKING_SAFETY`]; the spec's
/// own if larger fractions do not fit (the spec is changed to it).
pub(crate) fn step_setting(spec: &mut CompressionSpec, share: f64) -> Setting {
    let given = spec.time_step_safety;
    let error_at = |f: f64| {
        PACKING_STEP_ERRORS
            .iter()
            .find(|(g, _)| *g >= f)
            .map_or(f64::INFINITY, |(_, e)| *e)
    };
    let best = PACKING_STEP_ERRORS
        .iter()
        .filter(|(f, e)| *e <= share && *f <= MAX_PACKING_SAFETY && *f > given)
        .map(|(f, _)| *f)
        .fold(given, f64::max);
    spec.time_step_safety = best;
    let why = if best > given {
        format!(
            "the compression-step study measures {} at {best} of the critical step, within the step's share {}",
            percent(error_at(best)),
            percent(share)
        )
    } else {
        format!(
            "no larger step in the compression-step study is within the step's share {} (default {TIME_STEP_SAFETY})",
            percent(share)
        )
    };
    Setting {
        name: "time step / critical step",
        value: best,
        predicted_error: error_at(best),
        why,
    }
}

/// What a slow law looked at every k-th step lags behind.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lag {
    /// Scaled time of one step, S Δt, s.
    pub scaled_step_s: f64,
    /// Relaxation time of a neck at its strength, if bonds creep, s.
    pub relaxation_time_s: Option<f64>,
    /// Formation time, if bonds form, s.
    pub formation_time_s: Option<f64>,
    /// Predicted growth of the necks' stiffness over the test and the
    /// test's duration (s), if necks sinter.
    pub sintering: Option<(f64, f64)>,
}

impl Lag {
    /// Predicted error of the result with the slow laws looked at every
    /// `k`-th step. With creep, the fitted creep lag (the study it was
    /// fitted to had formation and sintering on as well); without, the
    /// share of the formation time a new bond waits longer plus the share
    /// of the test's neck growth that comes late.
    fn error(&self, k: u64) -> f64 {
        let missed = (k - 1) as f64 * self.scaled_step_s;
        match self.relaxation_time_s {
            Some(tau) => LAG_COEFFICIENT * missed / tau,
            None => {
                self.formation_time_s.map_or(0.0, |t| missed / t)
                    + self
                        .sintering
                        .map_or(0.0, |(growth, duration)| growth * missed / duration)
            }
        }
    }
}

/// The slow-law interval: the largest power of two up to
/// [`MAX_SLOW_INTERVAL`] whose predicted lag error is within `share` of
/// the tolerance (1 with no slow law left: nothing to look at).
pub(crate) fn interval_setting(spec: &mut CompressionSpec, share: f64, lag: &Lag) -> Setting {
    let slow = lag.relaxation_time_s.is_some() || lag.formation_time_s.is_some() || lag.sintering.is_some();
    let mut k = 1;
    while slow && k < MAX_SLOW_INTERVAL && lag.error(2 * k) <= share {
        k *= 2;
    }
    spec.slow_law_interval = k;
    let why = if slow {
        format!(
            "the slow laws lag {} steps of S dt = {:.3e} s, a predicted {} within the interval's share {}",
            k - 1,
            lag.scaled_step_s,
            percent(lag.error(k)),
            percent(share)
        )
    } else {
        "no slow law left to look at".into()
    };
    Setting {
        name: "slow-law interval",
        value: k as f64,
        predicted_error: lag.error(k),
        why,
    }
}

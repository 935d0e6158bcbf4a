//! The creep-update study on a creeping bond.
//!
//! A Maxwell element (the axial creep of an ice neck: E of ice, Glen's
//! law of Cuffey & Paterson 2010 at −2 °C, n = 3) is stretched at once to
//! 1 MPa and then held: it relaxes as σ(t) = σ₀ (1 + (n−1) E b σ₀ⁿ⁻¹ t)^(−1/(n−1))
//! (the closed form of dσ/dt = −E b σⁿ). The error of a run is the
//! relative error of σ, and with it of the creep rate b σⁿ (n times as
//! large), after 10 relaxation times τ_r = 1/(n E b σ₀ⁿ⁻¹) of the start.
//! Backward Euler (implicit, the default) is stable at any step; forward
//! Euler only below Δt = 2 τ_r (`snow-bond/tests/creep.rs`), a limit that
//! grows as the stress relaxes (to 15 τ_r of the start by the end). The
//! steps run from 0.01 τ_r to 10 τ_r, across that limit. Each run advances
//! 10,000 such bonds, a sample's worth, so that its wall time is
//! measurable.

use snow_bond::creep::{maxwell_step, relaxation_time, relaxed_stress, CreepLaw, CreepScheme, GlenCreep, ZERO_CELSIUS};
use snow_core::Material;

use super::{relative_error, timed, timing, StudyError, StudyPoint, StudySize, StudyTable};

const START_PA: f64 = 1.0e6;
const BONDS: usize = 10_000;
const DURATION_TAU: f64 = 10.0;

/// The study: relaxed stress after 10 τ_r against the step, both schemes.
pub fn creep_update(size: StudySize) -> Result<StudyTable, StudyError> {
    let steps: &[f64] = match size {
        StudySize::Full => &[0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 1.5, 1.9, 2.5, 3.3, 5.0, 10.0],
        StudySize::Reduced => &[0.1, 5.0],
    };
    let modulus = Material::ICE.youngs_modulus;
    let ice = GlenCreep::cuffey_paterson();
    let (n, b) = (ice.exponent(), ice.uniaxial_coefficient(ZERO_CELSIUS - 2.0));
    let tau = relaxation_time(modulus, b, n, START_PA);
    let t_end = DURATION_TAU * tau;
    let exact = relaxed_stress(START_PA, modulus, b, n, t_end);
    let (reps, seconds) = timing(size);
    let mut points = Vec::new();
    for (method, scheme) in [
        ("backward Euler", CreepScheme::BackwardEuler),
        ("forward Euler", CreepScheme::ForwardEuler),
    ] {
        for &h in steps {
            let count = (DURATION_TAU / h).round() as usize;
            let dt = t_end / count as f64;
            let (stress, wall_s) = timed(reps, seconds, || {
                let mut bonds = vec![START_PA; BONDS];
                for _ in 0..count {
                    for s in bonds.iter_mut() {
                        *s = maxwell_step(scheme, *s, 0.0, modulus, b, n, dt).stress;
                    }
                }
                bonds[BONDS - 1]
            });
            points.push(StudyPoint::measured(method, h, relative_error(stress, exact), wall_s));
        }
    }
    Ok(StudyTable {
        name: "creep-update",
        setting: "time step / relaxation time τ_r at the start",
        setting_column: "dt_over_tau_r",
        error: "relaxed stress after 10 τ_r",
        points,
    })
}

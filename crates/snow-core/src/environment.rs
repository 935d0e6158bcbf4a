//! The environment every law sees: temperature and time scaling.

use crate::error::{check_finite, ParamError};

/// 0 °C in kelvin.
const ZERO_CELSIUS: f64 = 273.15;

/// Temperature of the scene and the time-scaling factor S of its rate laws.
///
/// Time scaling: a quasi-static test whose loading is run S times faster
/// than in the laboratory reproduces the slow test as a function of strain
/// if every time-dependent material rate (creep, sintering, bond-formation
/// waiting times) is multiplied by the same S, as long as inertia stays
/// negligible (small inertial number). Rate laws therefore advance by
/// [`crate::StepContext::rate_dt`] = S Δt.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Environment {
    temperature_k: f64,
    time_scale: f64,
}

impl Default for Environment {
    /// −10 °C, no time scaling.
    fn default() -> Self {
        Self {
            temperature_k: ZERO_CELSIUS - 10.0,
            time_scale: 1.0,
        }
    }
}

impl Environment {
    /// An environment at `temperature_k` (K, in (0, 273.15]) with time
    /// scale `time_scale` (≥ 1).
    pub fn new(temperature_k: f64, time_scale: f64) -> Result<Self, ParamError> {
        check_finite("temperature", temperature_k)?;
        if !(temperature_k > 0.0 && temperature_k <= ZERO_CELSIUS) {
            return Err(ParamError::OutOfRange {
                field: "temperature",
                value: temperature_k,
                unit: "K",
                valid: "(0, 273.15] (ice below its melting point)",
            });
        }
        check_finite("time-scaling factor S", time_scale)?;
        if time_scale < 1.0 {
            return Err(ParamError::OutOfRange {
                field: "time-scaling factor S",
                value: time_scale,
                unit: "1",
                valid: "[1, inf)",
            });
        }
        Ok(Self {
            temperature_k,
            time_scale,
        })
    }

    /// An environment at `celsius` (°C, in (−273.15, 0]) with time scale
    /// `time_scale` (≥ 1).
    pub fn celsius(celsius: f64, time_scale: f64) -> Result<Self, ParamError> {
        Self::new(celsius + ZERO_CELSIUS, time_scale)
    }

    /// Temperature, K.
    pub fn temperature_k(&self) -> f64 {
        self.temperature_k
    }

    /// Temperature, °C.
    pub fn temperature_celsius(&self) -> f64 {
        self.temperature_k - ZERO_CELSIUS
    }

    /// Time-scaling factor S of the rate laws.
    pub fn time_scale(&self) -> f64 {
        self.time_scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn environment_validates_temperature_and_scale() {
        let e = Environment::celsius(-2.0, 100.0).expect("valid");
        assert!((e.temperature_k() - 271.15).abs() < 1e-12);
        assert!((e.temperature_celsius() + 2.0).abs() < 1e-12);
        assert_eq!(e.time_scale(), 100.0);
        let warm = Environment::celsius(5.0, 1.0).expect_err("above melting");
        assert!(warm.to_string().contains("273.15"), "{warm}");
        assert!(Environment::new(263.15, 0.5).is_err());
        assert!(Environment::new(f64::NAN, 1.0).is_err());
        let ctx = crate::StepContext::new(1e-7, 0.0).in_environment(e);
        assert!((ctx.rate_dt() - 1e-5).abs() < 1e-20);
    }
}

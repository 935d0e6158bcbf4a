//! Growth of ice necks: free sintering and pressure sintering.

use std::fmt::Debug;

use snow_core::error::{check_non_negative, check_positive};
use snow_core::{ParamError, StepContext};

use crate::creep::{CreepLaw, GlenCreep, GAS_CONSTANT, ZERO_CELSIUS};

/// What a sintering law needs to know about one neck.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Neck {
    /// Neck (bond) radius x, m.
    pub radius: f64,
    /// Radius r of the smaller grain, m.
    pub grain_radius: f64,
    /// Effective radius R* = r_i r_j / (r_i + r_j), m.
    pub effective_radius: f64,
    /// Compressive axial force on the neck, N (0 in tension).
    pub compression: f64,
}

impl Neck {
    /// A `Neck` of these fields, in the order they are declared (units as
    /// documented on each field). The struct is `#[non_exhaustive]`: a
    /// field added later gets a default here, so code that builds it with
    /// `new` keeps compiling.
    #[inline]
    pub const fn new(radius: f64, grain_radius: f64, effective_radius: f64, compression: f64) -> Self {
        Self {
            radius,
            grain_radius,
            effective_radius,
            compression,
        }
    }
}

/// Grows the neck of a bond with time; the bond's stiffness and strength
/// follow from the new radius.
pub trait SinteringLaw: Send + Sync + Debug {
    /// Name of the law.
    fn name(&self) -> &'static str;

    /// The neck radius (m) after a time `duration` (s, already multiplied
    /// by the time-scaling factor) in the step `ctx` (the temperature is
    /// its environment's). Never smaller than `neck.radius`. The engine
    /// applies sintering over several steps at once, so `duration` is not
    /// `ctx.rate_dt()` in general.
    fn grow(&self, neck: &Neck, ctx: &StepContext, duration: f64) -> f64;
}

/// Radius of the circle in which two spheres of radii `ri` and `rj` (m)
/// at centre distance `distance` (m) intersect, m; 0 when they do not
/// overlap, and at most the smaller radius (one sphere inside the other).
///
/// A neck is never narrower than this lens: the grains' ice is there. As
/// creep draws two bonded grains together, the neck widens with their
/// overlap h; for equal spheres a² = r h − h²/4.
///
/// # Example
/// ```
/// use snow_bond::sintering::lens_radius;
/// // equal spheres overlapping by h = 0.1 r: a² = r h − h²/4
/// let (r, h) = (1.0e-3, 1.0e-4);
/// let a = lens_radius(r, r, 2.0 * r - h);
/// assert!((a * a - (r * h - h * h / 4.0)).abs() < 1e-18);
/// assert_eq!(lens_radius(r, r, 2.0 * r), 0.0);
/// ```
pub fn lens_radius(ri: f64, rj: f64, distance: f64) -> f64 {
    if distance >= ri + rj {
        return 0.0;
    }
    if distance <= (ri - rj).abs() {
        return ri.min(rj);
    }
    // a = √(4 d² rᵢ² − (d² − rⱼ² + rᵢ²)²) / (2 d)
    let d2 = distance * distance;
    let k = d2 - rj * rj + ri * ri;
    ((4.0 * d2 * ri * ri - k * k).max(0.0)).sqrt() / (2.0 * distance)
}

/// `HobbsMason`: neck growth by vapour transport in the Kuczynski form
/// (x/r)ⁿ = B(T) t / r^m, optionally with pressure sintering by power-law
/// creep of the neck, bounded by x ≤ χ_max r.
///
/// # Model
/// Free sintering, in rate form for a changing temperature:
/// d(xⁿ)/dt = B(T) r^(n−m), B(T) = B* exp(−(Q/R)(1/T − 1/T*)); over a step
/// at constant T it is integrated exactly. Pressure sintering (Wilkinson &
/// Ashby form, calibrated by c_h ≈ 1): a neck under compressive force F
/// flattens at the creep rate of ice under σ_c = F/(π x²), so
/// ẋ = (c_h R*/2) b (F/(π x²))^k with b and k the uniaxial coefficient and
/// exponent of a [`CreepLaw`]; for constant F this makes x^(2k+1) grow
/// linearly, which is again integrated exactly. Both parts only grow the
/// neck, and any step is stable.
///
/// # Parameters
/// | symbol | unit | default | source |
/// |---|---|---|---|
/// | n, m | 1 | 5, 3 | Hobbs & Mason 1964 |
/// | Q | J/mol | 41.4e3 | Bahaloo et al. 2022 |
/// | B* at T* = −10 °C | m^m/s | 3.5e-18 | illustrative: x/r = 0.3 after one day for r = 0.5 mm; calibrate |
/// | χ_max | 1 | 1 (neck as wide as the grain) | geometric bound |
/// | c_h | 1 | 1 | order-one calibration |
///
/// # Validity
/// Dry snow below 0 °C; the measured exponent on snow, r_b/r ∝ t^0.18
/// (van Herwijnen & Miller 2013), is close to n = 5.6.
///
/// # References
/// Kuczynski, Trans. AIME 185 (1949) 169; Hobbs & Mason, Phil. Mag. 9
/// (1964) 181; Bahaloo et al., J. Appl. Phys. (2022),
/// doi 10.1063/5.0073824; Wilkinson & Ashby, Acta Metall. 23 (1975) 1277.
#[derive(Debug, Clone, PartialEq)]
pub struct HobbsMason {
    n: f64,
    m: f64,
    b_ref: f64,
    t_ref: f64,
    activation_energy: f64,
    max_ratio: f64,
    pressure: Option<(GlenCreep, f64)>,
}

impl Default for HobbsMason {
    fn default() -> Self {
        Self {
            n: 5.0,
            m: 3.0,
            b_ref: 3.5e-18,
            t_ref: ZERO_CELSIUS - 10.0,
            activation_energy: 41.4e3,
            max_ratio: 1.0,
            pressure: None,
        }
    }
}

impl HobbsMason {
    /// Exponents `n` (> 1) and `m` (≥ 0), rate `b_ref` (m^m/s) at `t_ref`
    /// (K), activation energy `activation_energy` (J/mol, ≥ 0).
    pub fn new(n: f64, m: f64, b_ref: f64, t_ref: f64, activation_energy: f64) -> Result<Self, ParamError> {
        if !(n.is_finite() && n > 1.0) {
            return Err(ParamError::OutOfRange {
                field: "neck-growth exponent n",
                value: n,
                unit: "1",
                valid: "(1, inf)",
            });
        }
        Ok(Self {
            n,
            m: check_non_negative("neck-growth exponent m", m, "1")?,
            b_ref: check_positive("neck-growth rate B*", b_ref, "m^m/s")?,
            t_ref: check_positive("reference temperature T*", t_ref, "K")?,
            activation_energy: check_non_negative("sintering activation energy", activation_energy, "J/mol")?,
            ..Self::default()
        })
    }

    /// The same law with the bound x ≤ `ratio` × grain radius (in (0, 1]).
    pub fn with_max_ratio(mut self, ratio: f64) -> Result<Self, ParamError> {
        self.max_ratio =
            snow_core::error::check_half_open("largest neck / grain radius", ratio, 0.0, 1.0, "1", "(0, 1]")?;
        Ok(self)
    }

    /// The same law with pressure sintering by the creep of `creep`, with
    /// calibration factor `c_h` (> 0).
    pub fn with_pressure_sintering(mut self, creep: GlenCreep, c_h: f64) -> Result<Self, ParamError> {
        self.pressure = Some((creep, check_positive("pressure-sintering factor c_h", c_h, "1")?));
        Ok(self)
    }

    /// Growth rate B(T), m^m/s.
    pub fn rate(&self, temperature_k: f64) -> f64 {
        self.b_ref * (-(self.activation_energy / GAS_CONSTANT) * (1.0 / temperature_k - 1.0 / self.t_ref)).exp()
    }

    /// Exponent n.
    pub fn exponent(&self) -> f64 {
        self.n
    }

    /// Neck radius (m) of a neck of radius `radius` (m) between grains of
    /// radius `grain_radius` (m) after free sintering for `duration` (s) at
    /// `temperature_k` (K): the closed form (xⁿ + B rⁿ⁻ᵐ t)^(1/n), bounded by
    /// the largest neck ratio.
    pub fn grown_radius(&self, radius: f64, grain_radius: f64, duration: f64, temperature_k: f64) -> f64 {
        self.free_growth(radius, grain_radius, duration, temperature_k)
            .clamp(radius, (self.max_ratio * grain_radius).max(radius))
    }

    /// (xⁿ + B(T) rⁿ⁻ᵐ t)^(1/n), unbounded, m.
    fn free_growth(&self, radius: f64, grain_radius: f64, duration: f64, temperature_k: f64) -> f64 {
        let b = self.rate(temperature_k);
        (radius.powf(self.n) + b * grain_radius.powf(self.n - self.m) * duration).powf(1.0 / self.n)
    }
}

impl SinteringLaw for HobbsMason {
    fn name(&self) -> &'static str {
        "HobbsMason"
    }

    fn grow(&self, neck: &Neck, ctx: &StepContext, dt: f64) -> f64 {
        let temperature_k = ctx.environment.temperature_k();
        let bound = self.max_ratio * neck.grain_radius;
        if neck.radius >= bound || dt <= 0.0 {
            return neck.radius;
        }
        let mut x = self.free_growth(neck.radius, neck.grain_radius, dt, temperature_k);
        if let Some((creep, c_h)) = &self.pressure {
            if neck.compression > 0.0 && x > 0.0 {
                let k = creep.exponent();
                let b = creep.uniaxial_coefficient(temperature_k);
                let rate = 0.5 * c_h * neck.effective_radius * b * (neck.compression / std::f64::consts::PI).powf(k);
                let p = 2.0 * k + 1.0;
                x = (x.powf(p) + p * rate * dt).powf(1.0 / p);
            }
        }
        x.clamp(neck.radius, bound)
    }
}

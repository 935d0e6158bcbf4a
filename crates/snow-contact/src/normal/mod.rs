//! Built-in normal laws.

mod hertz;
mod spring_dashpot;
mod walton_braun;

pub use hertz::Hertz;
pub use spring_dashpot::{Damping, LinearSpringDashpot};
pub use walton_braun::WaltonBraun;

/// Damping ratio ζ of a linear oscillator whose coefficient of restitution
/// is `e`: ζ = −ln e / √(π² + ln² e) (0 for e = 1).
#[inline]
pub fn damping_ratio(e: f64) -> f64 {
    let l = e.ln();
    -l / (std::f64::consts::PI * std::f64::consts::PI + l * l).sqrt()
}

use snow_core::error::{check_half_open, check_positive};
use snow_core::{HistoryField, ParamError, StepContext};

use crate::batch::{GeometryBatch, Lanes, NormalBatch};
use crate::geometry::ContactGeometry;
use crate::law::{NormalForce, NormalLaw, StiffnessQuery};

/// Walton–Braun linear hysteretic (elastic–plastic) normal contact.
///
/// # Model
/// With overlap α and its largest value so far α_max:
/// - loading (α ≥ α_max): F = K₁ α;
/// - unloading and reloading: F = K₂ (α − α₀), α₀ = α_max (1 − K₁/K₂), the
///   permanent (plastic) overlap;
/// - F is clipped to [0, K₁ α]: never tensile, and reloading rejoins the
///   loading line at α_max.
///
/// A binary collision at speed v₀ rebounds at e v₀ with e = √(K₁/K₂)
/// exactly, whatever v₀; the force acts for t_c = (π/2)√(m*/K₁)(1 + e).
///
/// # Parameters
/// | symbol | unit | meaning |
/// |---|---|---|
/// | K₁ | N/m | loading stiffness |
/// | K₂ | N/m | unloading/reloading stiffness, K₂ ≥ K₁ |
///
/// # State
/// `max_overlap` (m): α_max, reset when the grains separate (α ≤ 0).
///
/// # Elastic energy
/// The energy recovered on unloading, F²/(2 K₂).
///
/// # Validity
/// Rate-independent restitution; stiffness independent of overlap (no
/// Hertzian stiffening). Walton (1993) lets K₂ grow with α_max for
/// velocity-dependent restitution; not modelled here.
///
/// # References
/// Walton & Braun 1986, J. Rheol. 30(5):949; Walton 1993, Mech. Mater. 16:239.
///
/// # Example
/// ```
/// use snow_contact::normal::WaltonBraun;
/// let law = WaltonBraun::from_restitution(1.0e5, 0.5).unwrap();
/// assert!((law.unloading_stiffness() - 4.0e5).abs() < 1e-6);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaltonBraun {
    k1: f64,
    k2: f64,
}

const FIELDS: [HistoryField; 1] = [HistoryField::new("max_overlap", "m")];

impl WaltonBraun {
    /// From loading stiffness `k1` and unloading stiffness `k2` (N/m, 0 < k1 ≤ k2).
    pub fn new(k1: f64, k2: f64) -> Result<Self, ParamError> {
        check_positive("loading stiffness k1", k1, "N/m")?;
        check_positive("unloading stiffness k2", k2, "N/m")?;
        if k2 < k1 {
            return Err(ParamError::OutOfRange {
                field: "unloading stiffness k2",
                value: k2,
                unit: "N/m",
                valid: "[k1, inf): k2 must not be below k1",
            });
        }
        Ok(Self { k1, k2 })
    }

    /// From loading stiffness `k1` (N/m) and restitution `e` in (0, 1]: K₂ = K₁/e².
    pub fn from_restitution(k1: f64, e: f64) -> Result<Self, ParamError> {
        check_half_open("restitution", e, 0.0, 1.0, "1", "(0, 1]")?;
        Self::new(k1, k1 / (e * e))
    }

    /// Loading stiffness K₁, N/m.
    pub fn loading_stiffness(&self) -> f64 {
        self.k1
    }

    /// Unloading stiffness K₂, N/m.
    pub fn unloading_stiffness(&self) -> f64 {
        self.k2
    }

    /// Coefficient of restitution √(K₁/K₂).
    pub fn restitution(&self) -> f64 {
        (self.k1 / self.k2).sqrt()
    }

    /// The law at overlap δ (m) after a largest overlap so far of
    /// `max_overlap` (m): the force and the new largest overlap. Branch
    /// free: the loading branch K₁δ is the lesser of the two lines while
    /// loading, the unloading line K₂(δ − δ₀) while unloading, and the
    /// force is never tensile.
    #[inline(always)]
    fn kernel(&self, overlap: f64, max_overlap: f64) -> (NormalForce, f64) {
        let max_overlap = max_overlap.max(overlap);
        let plastic = max_overlap * (1.0 - self.k1 / self.k2);
        let loading = self.k1 * overlap;
        let unloading = self.k2 * (overlap - plastic);
        let force = loading.min(unloading).max(0.0);
        let stiffness = if unloading >= loading {
            self.k1
        } else if unloading > 0.0 {
            self.k2
        } else {
            0.0
        };
        let f = NormalForce {
            force,
            stiffness,
            energy: 0.5 * force * force / self.k2,
        };
        (f, max_overlap)
    }
}

impl NormalLaw for WaltonBraun {
    fn name(&self) -> &'static str {
        "WaltonBraun"
    }

    fn history_fields(&self) -> &'static [HistoryField] {
        &FIELDS
    }

    fn max_stiffness(&self, _q: &StiffnessQuery) -> f64 {
        self.k2
    }

    /// A permanent overlap α₀ is the plastic overlap of a maximum overlap
    /// α_max = α₀ / (1 − K₁/K₂): the contact carries no force at α₀ and
    /// reloads along K₂. Not possible for K₂ = K₁ (no plastic overlap).
    fn start_history(&self, overlap: f64, history: &mut [f64]) -> bool {
        let plastic_share = 1.0 - self.k1 / self.k2;
        match history.first_mut() {
            Some(h) if plastic_share > 0.0 && overlap > 0.0 => {
                *h = overlap / plastic_share;
                true
            }
            _ => false,
        }
    }

    /// On the loading line K₁α the whole overlap α; on the unloading line
    /// K₂(α − α₀) the part α − α₀ above the plastic overlap α₀ (none below
    /// it). A pair that a creeping bond pressed together keeps its overlap
    /// as α₀ when the bond breaks, so it does not count.
    fn elastic_overlap(&self, overlap: f64, history: &[f64]) -> f64 {
        let max_overlap = history.first().map_or(overlap, |m| m.max(overlap));
        let plastic = max_overlap * (1.0 - self.k1 / self.k2);
        if self.k2 * (overlap - plastic) >= self.k1 * overlap {
            overlap
        } else {
            (overlap - plastic).max(0.0)
        }
    }

    fn force(&self, g: &ContactGeometry, history: &mut [f64], _ctx: &StepContext) -> NormalForce {
        let (f, max_overlap) = self.kernel(g.overlap, history[0]);
        history[0] = max_overlap;
        f
    }

    fn force_batch(&self, g: &GeometryBatch, history: &mut [Lanes], ctx: &StepContext, out: &mut NormalBatch) {
        let n = g.len();
        let (maxima, overlap) = (&mut history[0][..n], &g.overlap[..n]);
        out.fill(
            n,
            ctx.energy,
            #[inline(always)]
            |k| {
                let (f, max_overlap) = self.kernel(overlap[k], maxima[k]);
                maxima[k] = max_overlap;
                f
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(law: &WaltonBraun, overlap: f64, h: &mut [f64]) -> f64 {
        let (f, m) = law.kernel(overlap, h[0]);
        h[0] = m;
        f.force
    }

    #[test]
    fn loading_unloading_and_reloading_paths() {
        let law = WaltonBraun::new(1.0, 4.0).expect("valid");
        let mut h = [0.0];
        assert_eq!(at(&law, 1.0, &mut h), 1.0);
        assert_eq!(at(&law, 2.0, &mut h), 2.0);
        // unloading along K2 about α0 = 2 (1 − 1/4) = 1.5
        assert!((at(&law, 1.75, &mut h) - 1.0).abs() < 1e-12);
        assert_eq!(at(&law, 1.5, &mut h), 0.0);
        assert_eq!(at(&law, 1.2, &mut h), 0.0);
        // reloading along K2 rejoins K1 at α_max, then loads along K1
        assert!((at(&law, 1.9, &mut h) - 1.6).abs() < 1e-12);
        assert!((at(&law, 2.0, &mut h) - 2.0).abs() < 1e-12);
        assert!((at(&law, 2.5, &mut h) - 2.5).abs() < 1e-12);
        assert_eq!(h[0], 2.5);
    }

    /// The elastic overlap is α on the loading line and α − α₀ on the
    /// unloading line, α₀ = α_max (1 − K₁/K₂); an inherited permanent
    /// overlap carries none.
    #[test]
    fn elastic_overlap_leaves_out_the_plastic_overlap() {
        let law = WaltonBraun::new(1.0, 4.0).expect("valid");
        let mut h = [0.0];
        at(&law, 2.0, &mut h);
        assert_eq!(law.elastic_overlap(2.0, &h), 2.0);
        // α0 = 1.5: unloading to 1.75 leaves 0.25, the force 1.0 over K2
        at(&law, 1.75, &mut h);
        assert!((law.elastic_overlap(1.75, &h) - 0.25).abs() < 1e-12);
        assert_eq!(law.elastic_overlap(1.2, &h), 0.0);
        let mut inherited = [0.0];
        assert!(law.start_history(3.0, &mut inherited));
        assert!(law.elastic_overlap(3.0, &inherited).abs() < 1e-12);
        assert!((law.elastic_overlap(3.4, &inherited) - 0.4).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_rejected() {
        assert!(WaltonBraun::new(2.0, 1.0).is_err());
        assert!(WaltonBraun::new(0.0, 1.0).is_err());
        assert!(WaltonBraun::new(f64::INFINITY, 1.0).is_err());
        assert!(WaltonBraun::from_restitution(1.0, 0.0).is_err());
        assert!(WaltonBraun::from_restitution(1.0, 1.2).is_err());
        let law = WaltonBraun::from_restitution(2.0, 0.5).expect("valid");
        assert_eq!(law.unloading_stiffness(), 8.0);
    }
}

//! Scene helpers: deterministic grain placement and packing files.

use std::path::Path;

use glam::DVec3;

/// SplitMix64: a small, fast, deterministic generator for scene set-up
/// (not for statistics).
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// Centres of up to `count` grains of radius `radius` (m) on a simple cubic
/// lattice of spacing `spacing` (m, ≥ 2 r) filling the box from `min`
/// upwards in z, each jittered by up to `jitter` (m) per axis, layer by layer.
pub fn jittered_lattice(
    min: DVec3,
    max: DVec3,
    radius: f64,
    spacing: f64,
    jitter: f64,
    count: usize,
    seed: u64,
) -> Vec<DVec3> {
    let mut rng = SplitMix64::new(seed);
    let n_axis = |lo: f64, hi: f64| (((hi - lo - 2.0 * radius) / spacing).floor() as usize) + 1;
    let (nx, ny) = (n_axis(min.x, max.x), n_axis(min.y, max.y));
    // capacity only: at most this many layers fit (a NaN extent gives one)
    let extent = (max.z - min.z) / spacing;
    let layers = if extent.is_finite() {
        extent.clamp(0.0, 1e9) as usize + 1
    } else {
        1
    };
    let mut out = Vec::with_capacity(count.min(nx.saturating_mul(ny).saturating_mul(layers)));
    let mut layer = 0;
    while out.len() < count {
        let z = min.z + radius + layer as f64 * spacing;
        if z > max.z - radius {
            break;
        }
        for b in 0..ny {
            for a in 0..nx {
                if out.len() == count {
                    break;
                }
                let j = DVec3::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5, rng.next_f64() - 0.5) * (2.0 * jitter);
                out.push(
                    DVec3::new(
                        min.x + radius + a as f64 * spacing,
                        min.y + radius + b as f64 * spacing,
                        z,
                    ) + j,
                );
            }
        }
        layer += 1;
    }
    out
}

/// One grain of a packing file: centre (m), radius (m), density (kg/m³).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackedGrain {
    /// Centre, m.
    pub position: DVec3,
    /// Radius, m.
    pub radius: f64,
    /// Density, kg/m³.
    pub density: f64,
}

/// Reads the `Atoms # sphere` section of a LAMMPS data file (columns
/// `id type diameter density x y z`), as used by the peer benchmarks.
pub fn read_lammps_spheres(path: &Path) -> Result<Vec<PackedGrain>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut lines = text.lines().enumerate();
    for (_, line) in lines.by_ref() {
        if line.trim_start().starts_with("Atoms") {
            break;
        }
    }
    let mut out = Vec::new();
    for (no, line) in lines {
        let line = line.trim();
        if line.is_empty() {
            if out.is_empty() {
                continue;
            }
            break;
        }
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|t| t.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{}:{}: {e} in {line:?}", path.display(), no + 1))?;
        if v.len() < 7 {
            return Err(format!(
                "{}:{}: expected `id type diameter density x y z`, got {line:?}",
                path.display(),
                no + 1
            ));
        }
        out.push(PackedGrain {
            position: DVec3::new(v[4], v[5], v[6]),
            radius: 0.5 * v[2],
            density: v[3],
        });
    }
    if out.is_empty() {
        return Err(format!("{}: no `Atoms` section with grains found", path.display()));
    }
    Ok(out)
}

//! Snow samples: cylinders of bonded ice grains at a given density, number
//! of bonds per grain and bond-to-grain radius ratio.
//!
//! Snow near 400 kg/m³ has a solid fraction of 0.445, below any random
//! packing of spheres (0.55–0.64), so a sample is a tenuous bonded
//! structure rather than a packing. The generator:
//!
//! 1. fills the cylinder with the sites of a face-centred cubic lattice
//!    whose neighbours are 2r (1 + 1 %) apart, jittered by 0.5 % of r, so no
//!    two grains overlap;
//! 2. occupies as many randomly chosen sites as the density asks for, keeps
//!    the largest connected cluster (neighbours closer than 1.05 (r_i + r_j))
//!    and tops it up with random free sites that touch it;
//! 3. bonds a random spanning tree of the neighbour pairs (every grain is
//!    held; two bonds per grain on average) and then random further pairs
//!    until the mean number of bonds per grain reaches the target;
//! 4. gives each bond the radius r_b = (r_b/r_g) × the smaller grain radius.
//!
//! Everything is drawn from one seeded generator, so a seed gives the same
//! sample every time. Bonds are made at rest, so the sample is stress-free.
//! The lattice leaves a trace of crystalline order: the structure is
//! tenuous and random in which sites and bonds it keeps, not in where its
//! sites are.

use glam::DVec3;
use snow_core::error::{check_half_open, check_positive};
use snow_core::{MaterialTable, ParamError, ParticleSpec, ParticleTag, Particles};

use crate::scene::SplitMix64;

/// What sample to build.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SampleSpec {
    /// Cylinder diameter, m.
    pub diameter: f64,
    /// Cylinder height, m.
    pub height: f64,
    /// Bulk density of the snow, kg/m³ (solid fraction = density / ice density).
    pub density: f64,
    /// Grain radius, m.
    pub grain_radius: f64,
    /// Mean bonds per grain N_b (≥ 2, for a connected sample).
    pub bonds_per_grain: f64,
    /// Bond-to-grain radius ratio r_b/r_g, in (0, 1].
    pub bond_ratio: f64,
    /// Seed of the random choices.
    pub seed: u64,
}

impl Default for SampleSpec {
    /// A 408 kg/m³ cylinder of 2,000 grains of 0.5 mm with height twice
    /// the diameter (D = 11.43 mm, H = 22.86 mm), four bonds per grain,
    /// r_b/r_g = 0.3.
    fn default() -> Self {
        Self {
            diameter: 11.43e-3,
            height: 22.86e-3,
            density: 408.0,
            grain_radius: 0.5e-3,
            bonds_per_grain: 4.0,
            bond_ratio: 0.3,
            seed: 1,
        }
    }
}

/// What the generator reached.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SampleReport {
    /// Grains.
    pub grains: usize,
    /// Bonds.
    pub bonds: usize,
    /// Bulk density: grain mass over cylinder volume, kg/m³.
    pub density: f64,
    /// Solid fraction (grain volume over cylinder volume).
    pub solid_fraction: f64,
    /// Mean bonds per grain, 2 × bonds / grains.
    pub bonds_per_grain: f64,
    /// Grains with k bonds, at index k.
    pub histogram: Vec<usize>,
    /// Bond-to-grain radius ratio.
    pub bond_ratio: f64,
}

/// A generated sample: grains, the bonds to make (tags and neck radius, m),
/// and the report.
#[derive(Debug, Clone)]
pub struct Sample {
    /// The grains (material 0), centred on the cylinder axis (z), bottom at z = 0.
    pub particles: Particles,
    /// Bonds to make at rest: grain tags and neck radius, m.
    pub bonds: Vec<(ParticleTag, ParticleTag, f64)>,
    /// What was reached.
    pub report: SampleReport,
}

/// Union–find over grain indices.
struct Components(Vec<u32>);

impl Components {
    fn new(n: usize) -> Self {
        Self((0..n as u32).collect())
    }
    fn root(&mut self, mut a: u32) -> u32 {
        while self.0[a as usize] != a {
            let up = self.0[self.0[a as usize] as usize];
            self.0[a as usize] = up;
            a = up;
        }
        a
    }
    /// Joins the sets of a and b; false if they were one already.
    fn join(&mut self, a: u32, b: u32) -> bool {
        let (ra, rb) = (self.root(a), self.root(b));
        if ra == rb {
            return false;
        }
        self.0[ra as usize] = rb;
        true
    }
}

fn shuffle<T>(v: &mut [T], rng: &mut SplitMix64) {
    for k in (1..v.len()).rev() {
        let j = (rng.next_u64() % (k as u64 + 1)) as usize;
        v.swap(k, j);
    }
}

/// Neighbour pairs (i < j) of `sites` closer than `reach`, by a cell list.
fn neighbour_pairs(sites: &[DVec3], reach: f64) -> Vec<[u32; 2]> {
    use std::collections::HashMap;
    let key = |x: DVec3| {
        let c = (x / reach).floor();
        (c.x as i64, c.y as i64, c.z as i64)
    };
    let mut cells: HashMap<(i64, i64, i64), Vec<u32>> = HashMap::new();
    for (i, &x) in sites.iter().enumerate() {
        cells.entry(key(x)).or_default().push(i as u32);
    }
    let mut out = Vec::new();
    for (i, &x) in sites.iter().enumerate() {
        let (a, b, c) = key(x);
        for da in -1..=1 {
            for db in -1..=1 {
                for dc in -1..=1 {
                    if let Some(list) = cells.get(&(a + da, b + db, c + dc)) {
                        for &j in list {
                            if (j as usize) > i && (sites[j as usize] - x).length_squared() < reach * reach {
                                out.push([i as u32, j]);
                            }
                        }
                    }
                }
            }
        }
    }
    out.sort_unstable();
    out
}

/// Builds the sample `spec` of ice grains of material 0 of `materials`.
pub fn generate(spec: &SampleSpec, materials: &MaterialTable) -> Result<Sample, ParamError> {
    let r = check_positive("grain radius", spec.grain_radius, "m")?;
    let diameter = check_positive("sample diameter", spec.diameter, "m")?;
    let height = check_positive("sample height", spec.height, "m")?;
    check_positive("snow density", spec.density, "kg/m^3")?;
    check_half_open("bond radius / grain radius", spec.bond_ratio, 0.0, 1.0, "1", "(0, 1]")?;
    let ice = materials
        .materials()
        .first()
        .copied()
        .ok_or(ParamError::Inconsistent("the material table is empty".into()))?;
    let solid_fraction = spec.density / ice.density;
    if !(solid_fraction > 0.0 && solid_fraction < 0.7) {
        return Err(ParamError::OutOfRange {
            field: "snow density / ice density (solid fraction)",
            value: solid_fraction,
            unit: "1",
            valid: "(0, 0.7): above it the lattice cannot hold the grains",
        });
    }
    if diameter < 6.0 * r || height < 6.0 * r {
        return Err(ParamError::Inconsistent(format!(
            "a sample of diameter {diameter:e} m and height {height:e} m is too small for grains of radius {r:e} m; \
             it needs at least 6 grain radii each way"
        )));
    }
    let volume = std::f64::consts::PI * 0.25 * diameter * diameter * height;
    let grain_volume = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let target = (solid_fraction * volume / grain_volume).round() as usize;

    // 1. FCC sites inside the cylinder, neighbours 2r(1.01) apart
    let a = 2.0 * std::f64::consts::SQRT_2 * r * 1.01;
    let basis = [
        DVec3::ZERO,
        DVec3::new(0.5, 0.5, 0.0),
        DVec3::new(0.5, 0.0, 0.5),
        DVec3::new(0.0, 0.5, 0.5),
    ];
    let mut rng = SplitMix64::new(spec.seed);
    let radius = 0.5 * diameter;
    let n_xy = (diameter / a).ceil() as i64 + 1;
    let n_z = (height / a).ceil() as i64 + 1;
    let mut sites = Vec::new();
    for k in 0..n_z {
        for j in -n_xy..=n_xy {
            for i in -n_xy..=n_xy {
                for b in &basis {
                    let x = (DVec3::new(i as f64, j as f64, k as f64) + *b) * a + DVec3::new(0.0, 0.0, r);
                    let inside = x.x * x.x + x.y * x.y <= (radius - r) * (radius - r) && x.z <= height - r;
                    if inside {
                        let jitter = DVec3::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5, rng.next_f64() - 0.5);
                        sites.push(x + jitter * (0.01 * r));
                    }
                }
            }
        }
    }
    if target > sites.len() {
        return Err(ParamError::Inconsistent(format!(
            "{target} grains do not fit the lattice of {} sites in this cylinder",
            sites.len()
        )));
    }
    let reach = 1.05 * 2.0 * r;
    let pairs = neighbour_pairs(&sites, reach);
    let mut neighbours = vec![Vec::new(); sites.len()];
    for &[i, j] in &pairs {
        neighbours[i as usize].push(j);
        neighbours[j as usize].push(i);
    }

    // 2. random occupation, largest cluster, topped up with touching sites
    let mut order: Vec<u32> = (0..sites.len() as u32).collect();
    shuffle(&mut order, &mut rng);
    let mut used = vec![false; sites.len()];
    for &s in &order[..target] {
        used[s as usize] = true;
    }
    let mut comps = Components::new(sites.len());
    for &[i, j] in &pairs {
        if used[i as usize] && used[j as usize] {
            comps.join(i, j);
        }
    }
    let mut size = std::collections::HashMap::new();
    for s in 0..sites.len() as u32 {
        if used[s as usize] {
            *size.entry(comps.root(s)).or_insert(0usize) += 1;
        }
    }
    let biggest = size
        .iter()
        .max_by_key(|(root, n)| (**n, std::cmp::Reverse(**root)))
        .map(|(root, _)| *root);
    let mut member = vec![false; sites.len()];
    for s in 0..sites.len() as u32 {
        if used[s as usize] && Some(comps.root(s)) == biggest {
            member[s as usize] = true;
        }
    }
    let mut count = member.iter().filter(|&&m| m).count();
    // top up: random free sites that touch the cluster
    let mut pass = 0;
    while count < target && pass < 100 {
        pass += 1;
        for &s in &order {
            if count == target {
                break;
            }
            let s = s as usize;
            if !member[s] && neighbours[s].iter().any(|&t| member[t as usize]) {
                member[s] = true;
                count += 1;
            }
        }
    }
    if count < target {
        return Err(ParamError::Inconsistent(format!(
            "could only connect {count} of {target} grains"
        )));
    }
    let chosen: Vec<usize> = (0..sites.len()).filter(|&s| member[s]).collect();
    let mut index = vec![u32::MAX; sites.len()];
    for (k, &s) in chosen.iter().enumerate() {
        index[s] = k as u32;
    }

    // 3. bonds: a random spanning tree, then random further pairs
    let mut candidates: Vec<[u32; 2]> = pairs
        .iter()
        .filter(|&&[i, j]| member[i as usize] && member[j as usize])
        .map(|&[i, j]| [index[i as usize], index[j as usize]])
        .collect();
    shuffle(&mut candidates, &mut rng);
    let n = chosen.len();
    let max_nb = 2.0 * candidates.len() as f64 / n as f64;
    let min_nb = 2.0 * (n as f64 - 1.0) / n as f64;
    if !(spec.bonds_per_grain >= min_nb - 1e-12 && spec.bonds_per_grain <= max_nb) {
        return Err(ParamError::OutOfRange {
            field: "bonds per grain N_b",
            value: spec.bonds_per_grain,
            unit: "1",
            valid: "[2 (2 (N-1)/N, a connected sample), the number of touching neighbours (about 7 here)]",
        });
    }
    let wanted = (spec.bonds_per_grain * n as f64 / 2.0).round() as usize;
    let mut tree = Components::new(n);
    let mut bonded = vec![false; candidates.len()];
    let mut nbonds = 0;
    for (c, &[i, j]) in candidates.iter().enumerate() {
        if tree.join(i, j) {
            bonded[c] = true;
            nbonds += 1;
        }
    }
    for b in bonded.iter_mut() {
        if nbonds >= wanted {
            break;
        }
        if !*b {
            *b = true;
            nbonds += 1;
        }
    }

    // 4. grains and bonds
    let mut particles = Particles::new();
    let mut tags = Vec::with_capacity(n);
    for &s in &chosen {
        tags.push(particles.add(ParticleSpec::new(sites[s], r), materials)?);
    }
    let mut per_grain = vec![0usize; n];
    let mut bonds = Vec::with_capacity(nbonds);
    for (c, &[i, j]) in candidates.iter().enumerate() {
        if bonded[c] {
            per_grain[i as usize] += 1;
            per_grain[j as usize] += 1;
            bonds.push((tags[i as usize], tags[j as usize], spec.bond_ratio * r));
        }
    }
    let mut histogram = vec![0usize; per_grain.iter().copied().max().unwrap_or(0) + 1];
    for &k in &per_grain {
        histogram[k] += 1;
    }
    let solid = n as f64 * grain_volume / volume;
    Ok(Sample {
        particles,
        report: SampleReport {
            grains: n,
            bonds: bonds.len(),
            density: solid * ice.density,
            solid_fraction: solid,
            bonds_per_grain: 2.0 * bonds.len() as f64 / n as f64,
            histogram,
            bond_ratio: spec.bond_ratio,
        },
        bonds,
    })
}

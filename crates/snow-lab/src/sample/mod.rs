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
//! 2. occupies randomly chosen sites until the grains' volume reaches the
//!    density, keeps the largest connected cluster (lattice neighbours) and
//!    tops it up with random free sites that touch it; each grain's radius
//!    is drawn from the size distribution when its site is taken, capped so
//!    that it overlaps no grain already placed (so the largest radii of a
//!    wide distribution are cut, and the report gives the radii reached);
//! 3. bonds a random spanning tree of the neighbour pairs (every grain is
//!    held; two bonds per grain on average) and then random further pairs
//!    until the mean number of bonds per grain reaches the target;
//! 4. gives each bond the radius r_b = (r_b/r_g) × the smaller grain radius
//!    (between polydisperse grains a bond may span a small gap).
//!
//! Everything is drawn from one seeded generator, so a seed gives the same
//! sample every time. Bonds are made at rest, so the sample is stress-free.
//! The lattice leaves a trace of crystalline order: the structure is
//! tenuous and random in which sites and bonds it keeps, not in where its
//! sites are.
//!
//! That is the default generator, [`Generator::Lattice`].
//! [`Generator::Deposition`] grows the sample instead, by cohesive
//! ballistic deposition with rolling ([`deposition`]), and sinters every
//! contact at rest. [`StructureReport`] measures either (`docs/microstructure.md`).

use glam::DVec3;
use snow_core::error::{check_closed, check_half_open, check_positive};
use snow_core::{MaterialTable, ParamError, ParticleSpec, ParticleTag, Particles};

use snow_core::SplitMix64;

pub mod deposition;
mod grown;
mod sintering;
pub mod structure;

pub use deposition::Rules;
pub use grown::{GrowthReport, BONDS_TOLERANCE, DENSITY_TOLERANCE};
pub use structure::StructureReport;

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
    /// Grain radius (the median of the distribution), m.
    pub grain_radius: f64,
    /// How grain radii are distributed about `grain_radius`.
    pub sizes: GrainSizes,
    /// Mean bonds per grain N_b (≥ 2, for a connected sample).
    pub bonds_per_grain: f64,
    /// Bond-to-grain radius ratio r_b/r_g, in (0, 1].
    pub bond_ratio: f64,
    /// Seed of the random choices.
    pub seed: u64,
    /// How the grains are placed (default: the lattice).
    pub generator: Generator,
}

/// How a sample's grains are placed and bonded.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Generator {
    /// Sites of a jittered face-centred cubic lattice, randomly occupied,
    /// bonded along a spanning tree and further random neighbour pairs
    /// (this module's documentation).
    #[default]
    Lattice,
    /// Cohesive ballistic deposition with rolling and settling
    /// ([`deposition`]), every contact bonded and sintered at rest. Unless
    /// both probabilities are given, they are searched so that the sample
    /// reaches `SampleSpec::density` within ±2 % and
    /// `SampleSpec::bonds_per_grain` within ±0.2. Unless the age is given,
    /// it is found so that the mean neck ratio is `SampleSpec::bond_ratio`.
    Deposition {
        /// Probability that a grain rolls on from its first contact to a
        /// second, in [0, 1] (None: searched; give both or neither).
        #[serde(default)]
        p_roll: Option<f64>,
        /// Probability that a rolled grain settles on to a third contact,
        /// in [0, 1] (None: searched; give both or neither).
        #[serde(default)]
        p_settle: Option<f64>,
        /// Sintering age at rest, s, ≥ 0 (None: found from the bond ratio).
        #[serde(default)]
        age: Option<f64>,
        /// Temperature of the sintering at rest, °C, in (−273.15, 0].
        #[serde(default = "default_sintering_celsius")]
        temperature: f64,
    },
}

/// −10 °C, the reference temperature of the default sintering law.
fn default_sintering_celsius() -> f64 {
    -10.0
}

impl Generator {
    /// Grown by deposition, with the rule searched from the targets, the
    /// age from the bond ratio, sintering at −10 °C.
    pub const fn deposition() -> Self {
        Generator::Deposition {
            p_roll: None,
            p_settle: None,
            age: None,
            temperature: -10.0,
        }
    }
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
            sizes: GrainSizes::Monodisperse,
            bonds_per_grain: 4.0,
            bond_ratio: 0.3,
            seed: 1,
            generator: Generator::Lattice,
        }
    }
}

impl SampleSpec {
    /// The reduced grown sample of the CI tests, the studies and the
    /// advisor's tests: a 7 mm × 14 mm cylinder of the default snow
    /// (408 kg/m³, grains of 0.5 mm, r_b/r_g = 0.3) grown by deposition
    /// with 4.5 bonds per grain, about 460 grains.
    pub fn reduced_grown() -> Self {
        Self {
            diameter: 7.0e-3,
            height: 14.0e-3,
            bonds_per_grain: 4.5,
            generator: Generator::deposition(),
            ..Self::default()
        }
    }
}

/// A distribution of grain radii about the median r.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum GrainSizes {
    /// Every grain of radius r.
    Monodisperse,
    /// Radii uniform in [r (1 − spread), r (1 + spread)], spread in [0, 0.5].
    Uniform {
        /// Relative half-width.
        spread: f64,
    },
    /// ln radius normal about ln r with deviation σ (in [0, 0.3]),
    /// truncated at two deviations.
    LogNormal {
        /// Deviation of ln r.
        sigma: f64,
    },
}

impl GrainSizes {
    /// Checks the parameter; the error names the valid range.
    fn validate(&self) -> Result<(), ParamError> {
        match *self {
            GrainSizes::Monodisperse => Ok(()),
            GrainSizes::Uniform { spread } => {
                check_closed("grain-size spread", spread, 0.0, 0.5, "1", "[0, 0.5]").map(|_| ())
            }
            GrainSizes::LogNormal { sigma } => {
                check_closed("grain-size deviation sigma", sigma, 0.0, 0.3, "1", "[0, 0.3]").map(|_| ())
            }
        }
    }

    /// Largest radius over the median.
    pub(crate) fn max_ratio(&self) -> f64 {
        match *self {
            GrainSizes::Monodisperse => 1.0,
            GrainSizes::Uniform { spread } => 1.0 + spread,
            GrainSizes::LogNormal { sigma } => (2.0 * sigma).exp(),
        }
    }

    /// A radius over the median, drawn from `rng`.
    pub(crate) fn draw(&self, rng: &mut SplitMix64) -> f64 {
        match *self {
            GrainSizes::Monodisperse => 1.0,
            GrainSizes::Uniform { spread } => 1.0 + spread * (2.0 * rng.next_f64() - 1.0),
            GrainSizes::LogNormal { sigma } => loop {
                // Box–Muller, truncated at two deviations
                let (u, v) = (rng.next_f64().max(1e-300), rng.next_f64());
                let z = (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos();
                if z.abs() <= 2.0 {
                    break (sigma * z).exp();
                }
            },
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
    /// Smallest, mean and largest grain radius, m.
    pub radii: [f64; 3],
    /// The structure reached (coordination, necks, fabric, connectivity).
    pub structure: StructureReport,
    /// How a grown sample was made (None for the lattice).
    pub growth: Option<GrowthReport>,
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

/// Volume of a sphere of radius `radius`, m³.
fn sphere(radius: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * radius * radius * radius
}

/// The checked geometry of a sample: grain radius, cylinder, the grains'
/// material density and the solid volume to reach.
struct Plan {
    /// Median grain radius, m.
    r: f64,
    /// Cylinder diameter and height, m.
    diameter: f64,
    height: f64,
    /// Density of the grains' material, kg/m³.
    ice_density: f64,
    /// Solid fraction asked for.
    solid_fraction: f64,
    /// Cylinder volume, m³.
    volume: f64,
    /// Solid volume to reach, m³.
    target: f64,
}

impl Plan {
    /// Checks `spec` against the grains' material (material 0 of
    /// `materials`): every error names the parameter and its valid range.
    fn of(spec: &SampleSpec, materials: &MaterialTable) -> Result<Self, ParamError> {
        let r = check_positive("grain radius", spec.grain_radius, "m")?;
        let diameter = check_positive("sample diameter", spec.diameter, "m")?;
        let height = check_positive("sample height", spec.height, "m")?;
        check_positive("snow density", spec.density, "kg/m^3")?;
        check_half_open("bond radius / grain radius", spec.bond_ratio, 0.0, 1.0, "1", "(0, 1]")?;
        spec.sizes.validate()?;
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
        Ok(Self {
            r,
            diameter,
            height,
            ice_density: ice.density,
            solid_fraction,
            volume,
            target: solid_fraction * volume,
        })
    }
}

/// The lattice sites of a sample and their neighbours.
struct Lattice {
    /// Site centres, m.
    sites: Vec<DVec3>,
    /// Neighbour pairs (i < j), sorted.
    pairs: Vec<[u32; 2]>,
    /// Neighbours of each site.
    neighbours: Vec<Vec<u32>>,
}

impl Lattice {
    /// Step 1: the sites of a face-centred cubic lattice inside the
    /// cylinder (also for the largest grains of the distribution), whose
    /// neighbours are 2r (1 + 1 %) apart, each jittered by 0.5 % of r with
    /// draws from `rng`; and the pairs of sites closer than 1.05 × 2r.
    fn fill(spec: &SampleSpec, plan: &Plan, rng: &mut SplitMix64) -> Self {
        let r = plan.r;
        let a = 2.0 * std::f64::consts::SQRT_2 * r * 1.01;
        // larger grains must stay inside the cylinder too
        let r_max = r * spec.sizes.max_ratio();
        let basis = [
            DVec3::ZERO,
            DVec3::new(0.5, 0.5, 0.0),
            DVec3::new(0.5, 0.0, 0.5),
            DVec3::new(0.0, 0.5, 0.5),
        ];
        let radius = 0.5 * plan.diameter;
        let n_xy = (plan.diameter / a).ceil() as i64 + 1;
        let n_z = (plan.height / a).ceil() as i64 + 1;
        let mut sites = Vec::new();
        for k in 0..n_z {
            for j in -n_xy..=n_xy {
                for i in -n_xy..=n_xy {
                    for b in &basis {
                        let x = (DVec3::new(i as f64, j as f64, k as f64) + *b) * a + DVec3::new(0.0, 0.0, r_max);
                        let inside =
                            x.x * x.x + x.y * x.y <= (radius - r_max) * (radius - r_max) && x.z <= plan.height - r_max;
                        if inside {
                            let jitter = DVec3::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5, rng.next_f64() - 0.5);
                            sites.push(x + jitter * (0.01 * r));
                        }
                    }
                }
            }
        }
        let reach = 1.05 * 2.0 * r;
        let pairs = neighbour_pairs(&sites, reach);
        let mut neighbours = vec![Vec::new(); sites.len()];
        for &[i, j] in &pairs {
            neighbours[i as usize].push(j);
            neighbours[j as usize].push(i);
        }
        Self {
            sites,
            pairs,
            neighbours,
        }
    }

    /// Puts a grain on `site`: its radius drawn from the size
    /// distribution of `spec` with `rng` and capped so that it overlaps no
    /// grain already placed (`radii` > 0). Returns its volume, m³.
    fn place(&self, spec: &SampleSpec, site: usize, radii: &mut [f64], rng: &mut SplitMix64) -> f64 {
        let mut x = spec.grain_radius * spec.sizes.draw(rng);
        for &t in &self.neighbours[site] {
            let t = t as usize;
            if radii[t] > 0.0 {
                x = x.min(((self.sites[t] - self.sites[site]).length() - radii[t]) * (1.0 - 1e-9));
            }
        }
        radii[site] = x;
        sphere(x)
    }
}

/// The grains of a sample on their sites: which sites are taken and the
/// radii (0 on free sites).
struct Occupation {
    /// Whether each site holds a grain of the sample.
    member: Vec<bool>,
    /// Grain radius on each site, m (0: free).
    radii: Vec<f64>,
}

/// Step 2a: takes sites in the random order `order` until the grains'
/// volume reaches the target; which sites are used, and their radii.
fn occupy_randomly(
    spec: &SampleSpec,
    plan: &Plan,
    lattice: &Lattice,
    order: &[u32],
    rng: &mut SplitMix64,
) -> Result<(Vec<bool>, Vec<f64>), ParamError> {
    let n = lattice.sites.len();
    let mut radii = vec![0.0f64; n];
    let mut used = vec![false; n];
    let mut filled = 0.0;
    for &s in order {
        if filled >= plan.target {
            break;
        }
        used[s as usize] = true;
        filled += lattice.place(spec, s as usize, &mut radii, rng);
    }
    if filled < plan.target {
        return Err(ParamError::Inconsistent(format!(
            "a solid fraction of {:.4} does not fit the {} lattice sites in this cylinder (reached {:.4})",
            plan.solid_fraction,
            n,
            filled / plan.volume
        )));
    }
    Ok((used, radii))
}

/// Step 2b: the sites of the largest cluster of `used` sites (connected
/// through lattice neighbours; ties to the lowest root).
fn largest_cluster(lattice: &Lattice, used: &[bool]) -> Vec<bool> {
    let n = lattice.sites.len();
    let mut comps = Components::new(n);
    for &[i, j] in &lattice.pairs {
        if used[i as usize] && used[j as usize] {
            comps.join(i, j);
        }
    }
    let mut size = std::collections::HashMap::new();
    for s in 0..n as u32 {
        if used[s as usize] {
            *size.entry(comps.root(s)).or_insert(0usize) += 1;
        }
    }
    let biggest = size
        .iter()
        .max_by_key(|(root, n)| (**n, std::cmp::Reverse(**root)))
        .map(|(root, _)| *root);
    let mut member = vec![false; n];
    for s in 0..n as u32 {
        if used[s as usize] && Some(comps.root(s)) == biggest {
            member[s as usize] = true;
        }
    }
    member
}

/// Step 2: random occupation, the largest cluster, topped up (in up to
/// 100 passes over `order`) with free sites that touch it, until the
/// solid volume reaches the target.
fn occupy(spec: &SampleSpec, plan: &Plan, lattice: &Lattice, rng: &mut SplitMix64) -> Result<Occupation, ParamError> {
    let n = lattice.sites.len();
    let mut order: Vec<u32> = (0..n as u32).collect();
    shuffle(&mut order, rng);
    let (used, mut radii) = occupy_randomly(spec, plan, lattice, &order, rng)?;
    let mut member = largest_cluster(lattice, &used);
    // grains outside the cluster leave
    for s in 0..n {
        if !member[s] {
            radii[s] = 0.0;
        }
    }
    let mut solid: f64 = (0..n).filter(|&s| member[s]).map(|s| sphere(radii[s])).sum();
    // top up: random free sites that touch the cluster
    let mut pass = 0;
    while solid < plan.target && pass < 100 {
        pass += 1;
        for &s in &order {
            if solid >= plan.target {
                break;
            }
            let s = s as usize;
            if !member[s] && lattice.neighbours[s].iter().any(|&t| member[t as usize]) {
                member[s] = true;
                solid += lattice.place(spec, s, &mut radii, rng);
            }
        }
    }
    if solid < plan.target {
        return Err(ParamError::Inconsistent(format!(
            "could only connect a solid fraction of {:.4} of the {:.4} asked for",
            solid / plan.volume,
            plan.solid_fraction
        )));
    }
    Ok(Occupation { member, radii })
}

/// The bonds of a sample, as indices into its grains.
struct Bonding {
    /// Neighbour pairs of grains, in the random order drawn.
    candidates: Vec<[u32; 2]>,
    /// Whether each candidate is bonded.
    bonded: Vec<bool>,
    /// Bonds made.
    count: usize,
}

/// Step 3: the neighbour pairs of the `n` grains (`index`: grain of each
/// site) shuffled with `rng`; bonds along a random spanning tree (every
/// grain held), then along further pairs in that order until the mean
/// bonds per grain reach `spec.bonds_per_grain`.
fn choose_bonds(
    spec: &SampleSpec,
    lattice: &Lattice,
    occupation: &Occupation,
    index: &[u32],
    n: usize,
    rng: &mut SplitMix64,
) -> Result<Bonding, ParamError> {
    let member = &occupation.member;
    let mut candidates: Vec<[u32; 2]> = lattice
        .pairs
        .iter()
        .filter(|&&[i, j]| member[i as usize] && member[j as usize])
        .map(|&[i, j]| [index[i as usize], index[j as usize]])
        .collect();
    shuffle(&mut candidates, rng);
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
    let mut count = 0;
    for (c, &[i, j]) in candidates.iter().enumerate() {
        if tree.join(i, j) {
            bonded[c] = true;
            count += 1;
        }
    }
    for b in bonded.iter_mut() {
        if count >= wanted {
            break;
        }
        if !*b {
            *b = true;
            count += 1;
        }
    }
    Ok(Bonding {
        candidates,
        bonded,
        count,
    })
}

/// Step 4: the grains of the sites `chosen` (material 0 of `materials`)
/// and their bonds, each of radius r_b/r_g × the smaller grain radius, and
/// the report of what was reached.
fn assemble(
    spec: &SampleSpec,
    plan: &Plan,
    lattice: &Lattice,
    radii: &[f64],
    chosen: &[usize],
    bonding: &Bonding,
    materials: &MaterialTable,
) -> Result<Sample, ParamError> {
    let n = chosen.len();
    let mut particles = Particles::new();
    let mut tags = Vec::with_capacity(n);
    for &s in chosen {
        tags.push(particles.add(ParticleSpec::new(lattice.sites[s], radii[s]), materials)?);
    }
    let mut per_grain = vec![0usize; n];
    let mut bonds = Vec::with_capacity(bonding.count);
    for (c, &[i, j]) in bonding.candidates.iter().enumerate() {
        if bonding.bonded[c] {
            per_grain[i as usize] += 1;
            per_grain[j as usize] += 1;
            let smaller = radii[chosen[i as usize]].min(radii[chosen[j as usize]]);
            bonds.push((tags[i as usize], tags[j as usize], spec.bond_ratio * smaller));
        }
    }
    let mut histogram = vec![0usize; per_grain.iter().copied().max().unwrap_or(0) + 1];
    for &k in &per_grain {
        histogram[k] += 1;
    }
    let grain_radii: Vec<f64> = chosen.iter().map(|&s| radii[s]).collect();
    let solid = grain_radii.iter().map(|&x| sphere(x)).sum::<f64>() / plan.volume;
    let mean = grain_radii.iter().sum::<f64>() / n as f64;
    let (smallest, largest) = grain_radii
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    let structure = StructureReport::measure(&particles, &bonds, plan.volume);
    Ok(Sample {
        particles,
        report: SampleReport {
            grains: n,
            bonds: bonds.len(),
            density: solid * plan.ice_density,
            solid_fraction: solid,
            bonds_per_grain: 2.0 * bonds.len() as f64 / n as f64,
            histogram,
            bond_ratio: spec.bond_ratio,
            radii: [smallest, mean, largest],
            structure,
            growth: None,
        },
        bonds,
    })
}

/// Builds the sample `spec` of ice grains of material 0 of `materials`:
/// by the four steps of the module documentation for the lattice, or
/// grown by deposition ([`Generator::Deposition`]), all drawn from one
/// generator seeded with `spec.seed`.
pub fn generate(spec: &SampleSpec, materials: &MaterialTable) -> Result<Sample, ParamError> {
    let plan = Plan::of(spec, materials)?;
    if let Generator::Deposition {
        p_roll,
        p_settle,
        age,
        temperature,
    } = spec.generator
    {
        let growth = grown::Growth {
            p_roll,
            p_settle,
            age,
            temperature,
        };
        return grown::generate(spec, &plan, growth, materials);
    }
    let mut rng = SplitMix64::new(spec.seed);
    let lattice = Lattice::fill(spec, &plan, &mut rng);
    let occupation = occupy(spec, &plan, &lattice, &mut rng)?;
    let n_sites = lattice.sites.len();
    let chosen: Vec<usize> = (0..n_sites).filter(|&s| occupation.member[s]).collect();
    let mut index = vec![u32::MAX; n_sites];
    for (k, &s) in chosen.iter().enumerate() {
        index[s] = k as u32;
    }
    let bonding = choose_bonds(spec, &lattice, &occupation, &index, chosen.len(), &mut rng)?;
    assemble(spec, &plan, &lattice, &occupation.radii, &chosen, &bonding, materials)
}

//! Cohesive ballistic deposition: grains rain one by one into the cylinder
//! and stick, roll or settle where they land.
//!
//! Each grain (radius drawn from the size distribution) falls vertically
//! from above the deposit at a random point of the disc its centre may
//! reach (within D/2 − r of the axis, so no grain crosses the side wall)
//! until it touches the floor (z = r) or a deposited grain. Then one rule
//! of two draws decides what it does:
//!
//! - with probability `p_roll` it rolls under gravity over the grain it
//!   hit, along the steepest descent that keeps the contact, until it
//!   touches a second grain, the floor or the wall (past the equator of
//!   the grain it leaves contact and falls on);
//! - having made that second contact, with probability `p_settle` it rolls
//!   on in the groove of the two until it touches a third grain, the floor
//!   or the wall: a stable position, as in the sequential packing of
//!   Visscher & Bolsterli (1972); when its weight would lift it off one of
//!   the two, it rolls on over the other, and when its weight falls
//!   outside the three contacts, it rolls on in the groove of the two
//!   that hold it;
//! - otherwise it sticks (cohesion holds it) where it is.
//!
//! Sticking at first contact is classic ballistic deposition (solid
//! fraction about 0.15 for spheres in 3D, Lubachevsky, Privman & Roy 1993);
//! rolling to stability packs to about 0.58. Each grain adds about
//! 1 + p_roll + p_roll p_settle contacts, so the mean contacts per grain
//! is about twice that.
//!
//! Every move stops at its first contact, solved in closed form on the
//! circle of the move (the side wall by bisection), so no two grains
//! overlap. Neighbours are found in a cell grid of cells 2 r_max wide:
//! about 40 µs a grain in a release build, so 10,000–50,000 grains
//! deposit in one to two seconds.

use glam::DVec3;
use snow_core::SplitMix64;

use super::GrainSizes;

/// The restructuring rule of a deposit: the probabilities of rolling to a
/// second contact and of settling on to a third.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Rules {
    /// Probability that a grain rolls over the grain it hit, in [0, 1].
    pub p_roll: f64,
    /// Probability that a rolled grain settles in the groove of its two
    /// contacts, in [0, 1].
    pub p_settle: f64,
}

/// Most moves (falls, rolls, groove rolls) one grain makes before it
/// sticks where it is.
const MAX_MOVES: usize = 64;

/// A deposit: grain centres and radii, in a cell grid.
pub struct Deposit {
    /// Grain centres, m (floor at z = 0, axis at x = y = 0).
    pub(crate) x: Vec<DVec3>,
    /// Grain radii, m.
    pub(crate) r: Vec<f64>,
    /// Cylinder radius, m.
    wall: f64,
    /// Largest grain radius, m.
    r_max: f64,
    /// Cell size, m (2 r_max).
    cell: f64,
    /// Cells per side in x and y.
    n: usize,
    /// Grains of each cell, index (iz n + iy) n + ix; layers added as the
    /// deposit grows.
    cells: Vec<Vec<u32>>,
    /// Highest grain top in each column (iy n + ix), m.
    tops: Vec<f64>,
}

/// What stops a move along an arc.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Event {
    /// A grain is touched.
    Grain(u32),
    /// The floor or the side wall is touched.
    Boundary,
    /// The arc ends without a contact.
    End,
}

/// A circular path p(ψ) = c + ρ (cos ψ w0 + sin ψ t0), ψ in [0, end].
struct Arc {
    c: DVec3,
    rho: f64,
    w0: DVec3,
    t0: DVec3,
    end: f64,
}

impl Arc {
    fn at(&self, psi: f64) -> DVec3 {
        self.c + self.rho * (psi.cos() * self.w0 + psi.sin() * self.t0)
    }
}

/// The first ψ in [0, `end`] at which a cos ψ + b sin ψ falls through `k`
/// (from above), if any: 0 if it starts at `k` (within 1e-9 of its
/// amplitude: a contact met in an earlier move, or the floor) or below
/// and falls, so that a grain touching another as it sets off cannot
/// roll into it.
fn first_fall_through(a: f64, b: f64, k: f64, end: f64) -> Option<f64> {
    let m = a.hypot(b);
    if a <= k + 1e-9 * m && b < 0.0 {
        return Some(0.0);
    }
    if m == 0.0 || k.abs() > m {
        return None;
    }
    let psi = (b.atan2(a) + (k / m).acos()).rem_euclid(std::f64::consts::TAU);
    (psi > 1e-12 && psi <= end).then_some(psi)
}

/// Which grain to follow in a state of the descent.
#[derive(Debug, Clone, Copy)]
enum State {
    /// Falling vertically, not touching the grain given.
    Falling(Option<u32>),
    /// Rolling over one grain.
    Rolling(u32),
    /// Rolling in the groove of two grains.
    Groove(u32, u32),
}

impl Deposit {
    /// Grain centres, m (floor at z = 0, axis at x = y = 0), in the order
    /// they fell.
    pub fn centres(&self) -> &[DVec3] {
        &self.x
    }

    /// Grain radii, m.
    pub fn radii(&self) -> &[f64] {
        &self.r
    }

    /// Solid fraction of the core of the deposit: the volume of the grains
    /// whose centres lie within `radius` (m) of the axis and between the
    /// heights `z` (m), over the volume of that cylinder.
    pub fn core_solid_fraction(&self, radius: f64, z: [f64; 2]) -> f64 {
        let solid: f64 = self
            .x
            .iter()
            .zip(&self.r)
            .filter(|(p, _)| p.x.hypot(p.y) <= radius && p.z >= z[0] && p.z <= z[1])
            .map(|(_, &a)| super::sphere(a))
            .sum();
        solid / (std::f64::consts::PI * radius * radius * (z[1] - z[0]))
    }

    /// An empty cylinder of radius `wall` (m) for grains up to `r_max` (m).
    pub(crate) fn new(wall: f64, r_max: f64) -> Self {
        let cell = 2.0 * r_max;
        let n = ((2.0 * wall / cell).ceil() as usize).max(1);
        Self {
            x: Vec::new(),
            r: Vec::new(),
            wall,
            r_max,
            cell,
            n,
            cells: Vec::new(),
            tops: vec![0.0; n * n],
        }
    }

    /// Cell coordinates (ix, iy, iz) of `x`, clamped to the grid in x, y.
    fn cell_of(&self, x: DVec3) -> (usize, usize, usize) {
        let f = |v: f64| (((v + self.wall) / self.cell).floor().max(0.0) as usize).min(self.n - 1);
        (f(x.x), f(x.y), (x.z / self.cell).floor().max(0.0) as usize)
    }

    fn layers(&self) -> usize {
        self.cells.len() / (self.n * self.n)
    }

    /// Adds a grain of radius `r` at `x`.
    pub(crate) fn insert(&mut self, x: DVec3, r: f64) {
        let (ix, iy, iz) = self.cell_of(x);
        while self.layers() <= iz {
            self.cells
                .extend(std::iter::repeat_with(Vec::new).take(self.n * self.n));
        }
        self.cells[(iz * self.n + iy) * self.n + ix].push(self.x.len() as u32);
        let top = &mut self.tops[iy * self.n + ix];
        *top = top.max(x.z + r);
        self.x.push(x);
        self.r.push(r);
    }

    /// Grains of the cells within `reach` (m) of `x` in x, y and z, into `out`.
    fn near(&self, x: DVec3, reach: f64, out: &mut Vec<u32>) {
        out.clear();
        let span = (reach / self.cell).ceil() as i64;
        let (ix, iy, iz) = self.cell_of(x);
        let layers = self.layers() as i64;
        let n = self.n as i64;
        for kz in (iz as i64 - span).max(0)..=(iz as i64 + span).min(layers - 1) {
            for ky in (iy as i64 - span).max(0)..=(iy as i64 + span).min(n - 1) {
                for kx in (ix as i64 - span).max(0)..=(ix as i64 + span).min(n - 1) {
                    out.extend_from_slice(&self.cells[((kz * n + ky) * n + kx) as usize]);
                }
            }
        }
    }

    /// Height of the lowest column top among the columns wholly inside
    /// the disc the grain centres reach, m.
    pub(crate) fn lowest_top(&self) -> f64 {
        let mut lowest = f64::INFINITY;
        for iy in 0..self.n {
            for ix in 0..self.n {
                let corner = |i: usize| {
                    let lo = -self.wall + i as f64 * self.cell;
                    lo.abs().max((lo + self.cell).abs())
                };
                if corner(ix).hypot(corner(iy)) <= self.wall - self.r_max {
                    lowest = lowest.min(self.tops[iy * self.n + ix]);
                }
            }
        }
        if lowest.is_finite() {
            lowest
        } else {
            self.tops.iter().copied().fold(f64::INFINITY, f64::min)
        }
    }

    /// Highest grain top, m.
    pub(crate) fn highest_top(&self) -> f64 {
        self.tops.iter().copied().fold(0.0, f64::max)
    }

    /// Falls a grain of radius `r` vertically from `p` (not touching
    /// `skip`): its centre height at the first contact and the grain hit
    /// (None: the floor).
    fn fall(&self, p: DVec3, r: f64, skip: Option<u32>) -> (f64, Option<u32>) {
        let (mut best, mut hit) = (r, None);
        let reach = r + self.r_max;
        let (ix, iy, iz) = self.cell_of(p);
        let n = self.n as i64;
        let top = (iz + 1).min(self.layers());
        for kz in (0..top).rev() {
            // grains of this layer and below touch no higher than (kz + 1) cell + reach
            if best >= (kz + 1) as f64 * self.cell + reach {
                break;
            }
            for ky in (iy as i64 - 1).max(0)..=(iy as i64 + 1).min(n - 1) {
                for kx in (ix as i64 - 1).max(0)..=(ix as i64 + 1).min(n - 1) {
                    for &j in &self.cells[((kz as i64 * n + ky) * n + kx) as usize] {
                        if Some(j) == skip {
                            continue;
                        }
                        let d = self.x[j as usize] - p;
                        let s = r + self.r[j as usize];
                        let h2 = d.x * d.x + d.y * d.y;
                        if h2 < s * s {
                            let z = self.x[j as usize].z + (s * s - h2).sqrt();
                            if z > best && z <= p.z + 1e-9 * r {
                                (best, hit) = (z, Some(j));
                            }
                        }
                    }
                }
            }
        }
        (best, hit)
    }

    /// The first contact of a grain of radius `r` moving along `arc`
    /// (grains `skip` are the ones it rolls on): where, and what.
    fn first_event(&self, arc: &Arc, r: f64, skip: [u32; 2], scratch: &mut Vec<u32>) -> (f64, Event) {
        let (mut best, mut what) = (arc.end, Event::End);
        self.near(arc.c, arc.rho + r + self.r_max, scratch);
        for &j in scratch.iter() {
            if skip.contains(&j) {
                continue;
            }
            let d = arc.c - self.x[j as usize];
            let s = r + self.r[j as usize];
            let k = (s * s - d.length_squared() - arc.rho * arc.rho) / (2.0 * arc.rho);
            if let Some(psi) = first_fall_through(d.dot(arc.w0), d.dot(arc.t0), k, best) {
                (best, what) = (psi, Event::Grain(j));
            }
        }
        let k = (r - arc.c.z) / arc.rho;
        if let Some(psi) = first_fall_through(arc.w0.z, arc.t0.z, k, best) {
            (best, what) = (psi, Event::Boundary);
        }
        if let Some(psi) = self.wall_crossing(arc, r, best) {
            (best, what) = (psi, Event::Boundary);
        }
        (best, what)
    }

    /// The first ψ in (0, `end`] at which a grain of radius `r` on `arc`
    /// touches the side wall, by 64 steps and bisection.
    fn wall_crossing(&self, arc: &Arc, r: f64, end: f64) -> Option<f64> {
        let limit = self.wall - r;
        if arc.c.x.hypot(arc.c.y) + arc.rho <= limit {
            return None;
        }
        let out = |psi: f64| {
            let p = arc.at(psi);
            p.x.hypot(p.y) - limit
        };
        let steps = 64;
        let mut lo = 0.0;
        for k in 1..=steps {
            let hi = end * k as f64 / steps as f64;
            if out(hi) >= 0.0 {
                let (mut a, mut b) = (lo, hi);
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    if out(m) >= 0.0 {
                        b = m;
                    } else {
                        a = m;
                    }
                }
                return (a > 1e-12).then_some(a);
            }
            lo = hi;
        }
        None
    }

    /// Rolls a grain of radius `r` at `p` over grain `a` down its steepest
    /// descent: the new position and what stopped it (`End`: the equator,
    /// where it leaves `a` and falls).
    fn roll(&self, p: DVec3, r: f64, a: u32, scratch: &mut Vec<u32>) -> (DVec3, Event) {
        let c = self.x[a as usize];
        let rho = r + self.r[a as usize];
        let w0 = (p - c) / rho;
        if w0.z <= 0.0 {
            return (p, Event::End);
        }
        let down = DVec3::new(0.0, 0.0, -1.0) + w0.z * w0;
        if down.length() < 1e-12 {
            return (p, Event::Boundary);
        }
        let t0 = down.normalize();
        let end = w0.z.atan2(-t0.z);
        let arc = Arc { c, rho, w0, t0, end };
        let (psi, what) = self.first_event(&arc, r, [a, a], scratch);
        (arc.at(psi), what)
    }

    /// Rolls a grain of radius `r` at `p` in the groove of grains `a` and
    /// `b` towards the lowest point of its circle: the new position, what
    /// stopped it, and the grain it keeps when its weight lifts it off the
    /// other (`End` with that grain).
    fn groove(&self, p: DVec3, r: f64, [a, b]: [u32; 2], scratch: &mut Vec<u32>) -> (DVec3, Event, Option<u32>) {
        let (ca, cb) = (self.x[a as usize], self.x[b as usize]);
        let (ra, rb) = (r + self.r[a as usize], r + self.r[b as usize]);
        let l = (cb - ca).length();
        let e = (cb - ca) / l;
        let alpha = (l * l + ra * ra - rb * rb) / (2.0 * l);
        let beta = l - alpha;
        let c = ca + alpha * e;
        let rho = (ra * ra - alpha * alpha).max(0.0).sqrt();
        let lowest = DVec3::new(0.0, 0.0, -1.0) + e.z * e;
        if rho <= 0.0 || lowest.length() < 1e-12 {
            return (p, Event::Boundary, None);
        }
        let u = lowest.normalize();
        let w0 = ((p - c) - (p - c).dot(e) * e).normalize();
        let toward = u - u.dot(w0) * w0;
        if toward.length() < 1e-12 {
            return (p, Event::Boundary, None);
        }
        let t0 = toward.normalize();
        let mut arc = Arc {
            c,
            rho,
            w0,
            t0,
            end: w0.dot(u).clamp(-1.0, 1.0).acos(),
        };
        // the weight presses on a with β s + e_z ≥ 0 and on b with α s − e_z ≥ 0,
        // s = w_z / ρ; the grain leaves the one whose share falls through 0
        let (ez, wz, tz) = (e.z, w0.z, t0.z);
        let lift_a = first_fall_through(beta * wz, beta * tz, -ez * rho, arc.end);
        let lift_b = first_fall_through(alpha * wz, alpha * tz, ez * rho, arc.end);
        let (on_a, on_b) = (beta * wz + ez * rho >= 0.0, alpha * wz - ez * rho >= 0.0);
        if !on_a || !on_b {
            return (p, Event::End, Some(if on_a { a } else { b }));
        }
        let mut keep = None;
        for (lift, other) in [(lift_a, b), (lift_b, a)] {
            if let Some(psi) = lift.filter(|&psi| psi < arc.end) {
                arc.end = psi;
                keep = Some(other);
            }
        }
        let (psi, what) = self.first_event(&arc, r, [a, b], scratch);
        let keep = if what == Event::End { keep } else { None };
        (arc.at(psi), what, keep)
    }

    /// Whether a grain at `p` resting on the three grains `on` is held by
    /// them: None if its weight lies in the cone of the three contact
    /// normals, else the two it rolls on (the one whose share is most
    /// negative is left).
    fn unstable(&self, p: DVec3, on: [u32; 3]) -> Option<[u32; 2]> {
        let n = on.map(|k| (p - self.x[k as usize]).normalize());
        let m = glam::DMat3::from_cols(n[0], n[1], n[2]);
        if m.determinant().abs() < 1e-12 {
            return None;
        }
        let share = m.inverse() * DVec3::Z;
        let (k, least) = [share.x, share.y, share.z]
            .into_iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        if least >= 0.0 {
            return None;
        }
        let rest: Vec<u32> = (0..3).filter(|&i| i != k).map(|i| on[i]).collect();
        Some([rest[0], rest[1]])
    }

    /// Where a grain of radius `r` dropped at `start` comes to rest under
    /// the rule drawn (`roll`, `settle`).
    fn land(&self, start: DVec3, r: f64, roll: bool, settle: bool, scratch: &mut Vec<u32>) -> DVec3 {
        let mut p = start;
        let mut state = State::Falling(None);
        for _ in 0..MAX_MOVES {
            state = match state {
                State::Falling(skip) => match self.fall(p, r, skip) {
                    (z, Some(j)) if roll => {
                        p.z = z;
                        State::Rolling(j)
                    }
                    (z, _) => return DVec3::new(p.x, p.y, z),
                },
                State::Rolling(a) => match self.roll(p, r, a, scratch) {
                    (q, Event::Grain(b)) if settle => {
                        p = q;
                        State::Groove(a, b)
                    }
                    (q, Event::End) => {
                        p = q;
                        State::Falling(Some(a))
                    }
                    (q, _) => return q,
                },
                State::Groove(a, b) => match self.groove(p, r, [a, b], scratch) {
                    (q, Event::End, Some(keep)) => {
                        p = q;
                        State::Rolling(keep)
                    }
                    (q, Event::Grain(c), _) => match self.unstable(q, [a, b, c]) {
                        Some([i, j]) => {
                            p = q;
                            State::Groove(i, j)
                        }
                        None => return q,
                    },
                    (q, _, _) => return q,
                },
            };
        }
        p
    }
}

/// Deposits grains of median radius `radius` (m, sizes `sizes`) by the
/// rule `rules` into a cylinder of radius `wall` (m) until every column
/// stands higher than `height` (m), with draws from `rng` (four numbers
/// a grain and the size draws, whatever the rule, so deposits of one seed
/// under different rules share their random numbers). None if more than
/// `max_grains` would be needed.
pub fn deposit(
    wall: f64,
    height: f64,
    radius: f64,
    sizes: &GrainSizes,
    rules: Rules,
    max_grains: usize,
    rng: &mut SplitMix64,
) -> Option<Deposit> {
    let r_max = radius * sizes.max_ratio();
    let mut deposit = Deposit::new(wall, r_max);
    let mut scratch = Vec::new();
    while deposit.lowest_top() < height {
        if deposit.x.len() >= max_grains {
            return None;
        }
        let r = radius * sizes.draw(rng);
        let (u, v) = (rng.next_f64(), rng.next_f64());
        let (roll, settle) = (rng.next_f64() < rules.p_roll, rng.next_f64() < rules.p_settle);
        let (s, phi) = ((wall - r) * u.sqrt(), std::f64::consts::TAU * v);
        let start = DVec3::new(s * phi.cos(), s * phi.sin(), deposit.highest_top() + 2.0 * r_max + r);
        let x = deposit.land(start, r, roll, settle, &mut scratch);
        deposit.insert(x, r);
    }
    Some(deposit)
}

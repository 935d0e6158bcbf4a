//! Bond bookkeeping and the bond force pass.
//!
//! Bonds live in a [`BondStore`], independent of the neighbour lists: a
//! bond is never dropped by a rebuild, however far its grains move, and
//! [`BondEngine::remap`] refreshes its grain indices after the grains are
//! reordered (and puts the bonds in the order of their grains). Bonded pairs
//! are no contact candidates; a broken bond's pair becomes one again. The
//! force pass runs over chunks of [`BATCH`] bonds with one virtual call of
//! the bond law per chunk, in store order on one thread, so it is
//! deterministic. A bond whose stresses
//! reach the rupture criterion transmits nothing in that step and is removed
//! by the lifecycle pass that follows, with its event logged.

use glam::DVec3;
use snow_bond::batch::{measure, DeformationBatch, ForceBatch, KinematicsBatch, BATCH};
use snow_bond::creep::relax_bond;
use snow_bond::{
    Bond, BondEnd, BondKinematics, BondModel, BondOrigin, BondStiffness, BondStore, ContactState, Neck, RuptureEvent,
    RuptureMode,
};
use snow_core::error::check_finite;
use snow_core::{KinematicsMut, PairKey, ParamError, ParticleTag, Particles, StepContext};

/// What the last bond pass found.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BondStats {
    /// Intact bonds before the pass.
    pub bonds: usize,
    /// Elastic energy stored in the bonds, J.
    pub stored_energy: f64,
    /// Bonds that broke in this pass.
    pub broke: usize,
    /// Largest peak tensile stress σ_max of an intact bond, Pa.
    pub max_tensile_stress: f64,
    /// Largest peak shear stress τ_max of an intact bond, Pa.
    pub max_shear_stress: f64,
    /// Bonds whose neck grew in this pass (sintering).
    pub grew: usize,
    /// Bonds that crept in this pass.
    pub crept: usize,
}

/// The arrays a chunk of bonds is computed in (boxed: they are a few kB).
#[derive(Debug, Default)]
struct BondScratch {
    kinematics: Box<KinematicsBatch>,
    out: Box<ForceBatch>,
    broken: Vec<(usize, RuptureMode)>,
    grown: Vec<(usize, Bond)>,
    deformation: Box<DeformationBatch>,
    crept: Vec<(usize, Bond)>,
    /// Bonds of a chunk whose creep is due.
    due: Vec<usize>,
}

/// The bonds of a simulation with their laws.
#[derive(Debug)]
pub(crate) struct BondEngine {
    model: BondModel,
    store: BondStore,
    broken: Vec<(usize, RuptureEvent)>,
    scratch: BondScratch,
    formed: usize,
    slow: SlowClocks,
}

/// Scaled time accumulated since sintering was last applied.
///
/// Creep and sintering are slow against the step: they are applied only
/// once their effect has grown to [`SLOW_STEP`] (backward-Euler creep and
/// exact sintering are stable and accurate for such steps), which keeps
/// their cost off the steps in which they would change nothing. Creep
/// keeps a clock per bond (the store's pending creep time), because its
/// rate varies as σ^(n−1) from bond to bond; sintering one clock for the
/// thinnest neck.
#[derive(Debug, Clone, Copy, Default)]
struct SlowClocks {
    sintering: f64,
    /// Thinnest neck and its grain radius at the last sintering, m.
    thinnest: Option<(f64, f64)>,
}

/// Largest relative change a slow process makes in one application.
const SLOW_STEP: f64 = 1e-3;

/// Effective mass and moment of inertia of grains `a` and `b`.
fn pair_inertia(p: &Particles, a: usize, b: usize) -> (f64, f64) {
    let (ma, mb) = (p.mass()[a], p.mass()[b]);
    let (ia, ib) = (p.inertia()[a], p.inertia()[b]);
    (ma * mb / (ma + mb), ia * ib / (ia + ib))
}

/// The kinematics of grains `a` (lower tag) and `b`.
fn pair_kinematics(p: &Particles, a: usize, b: usize) -> BondKinematics {
    let end = |i: usize| BondEnd {
        position: p.position[i],
        orientation: p.orientation[i],
        velocity: p.velocity[i],
        angular_velocity: p.angular_velocity[i],
    };
    BondKinematics { i: end(a), j: end(b) }
}

impl BondEngine {
    pub(crate) fn new(model: BondModel) -> Self {
        let width = model.law().history_len();
        Self {
            model,
            store: BondStore::new(width),
            broken: Vec::new(),
            scratch: BondScratch::default(),
            formed: 0,
            slow: SlowClocks::default(),
        }
    }

    pub(crate) fn model(&self) -> &BondModel {
        &self.model
    }

    pub(crate) fn store(&self) -> &BondStore {
        &self.store
    }

    /// Bonds formed during the run so far.
    pub(crate) fn formed(&self) -> usize {
        self.formed
    }

    /// A bond between the grains with tags `a` and `b`, at rest in their
    /// current state, with neck radius `radius` (m). Returns false if the
    /// pair is already bonded.
    pub(crate) fn bond(
        &mut self,
        p: &Particles,
        a: ParticleTag,
        b: ParticleTag,
        radius: f64,
        time: f64,
    ) -> Result<bool, ParamError> {
        let (key, ends, bond, origin) = self.make(p, a, b, radius, time)?;
        Ok(self.store.insert(key, ends, bond, origin))
    }

    /// Many bonds at once (see [`BondEngine::bond`]); returns how many
    /// were added.
    pub(crate) fn bond_all(
        &mut self,
        p: &Particles,
        pairs: &[(ParticleTag, ParticleTag, f64)],
        time: f64,
    ) -> Result<usize, ParamError> {
        let mut new = Vec::with_capacity(pairs.len());
        for &(a, b, r) in pairs {
            new.push(self.make(p, a, b, r, time)?);
        }
        Ok(self.store.extend(new))
    }

    fn make(
        &self,
        p: &Particles,
        a: ParticleTag,
        b: ParticleTag,
        radius: f64,
        time: f64,
    ) -> Result<(PairKey, [u32; 2], Bond, BondOrigin), ParamError> {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        if a == b {
            return Err(ParamError::Inconsistent(format!("grain {} cannot bond to itself", a.0)));
        }
        let index = |t: ParticleTag| {
            p.index_of(t).ok_or_else(|| ParamError::BadIndex {
                field: "grain tag of a bond",
                value: t.0 as usize,
                valid: format!("0..{}", p.len()),
            })
        };
        let (ia, ib) = (index(a)?, index(b)?);
        let (m, i) = pair_inertia(p, ia, ib);
        let kinematics = pair_kinematics(p, ia, ib);
        let bond = Bond::at_rest(&kinematics, radius, m, i)?;
        check_finite("bond birth time", time)?;
        let origin = BondOrigin::of(&kinematics, time);
        Ok((PairKey::of_tags(a, b), [ia as u32, ib as u32], bond, origin))
    }

    /// Refreshes grain indices after the grains were reordered.
    pub(crate) fn remap(&mut self, p: &Particles) {
        self.store.remap(|t| p.index_of(t));
    }

    /// Largest stiffness any bond presents, for the critical time step:
    /// the binding √(m/k) and √(I/k_r) over all bonds.
    pub(crate) fn critical_time_step(&self, p: &Particles) -> (f64, f64) {
        let law = self.model.law();
        let (mut trans, mut rot) = (f64::INFINITY, f64::INFINITY);
        for (b, &[i, j]) in self.store.bonds().iter().zip(self.store.ends()) {
            let BondStiffness {
                translational,
                rotational,
            } = law.stiffness(b);
            let (i, j) = (i as usize, j as usize);
            let m = p.mass()[i].min(p.mass()[j]);
            let inertia = p.inertia()[i].min(p.inertia()[j]);
            if translational > 0.0 {
                trans = trans.min((m / translational).sqrt());
            }
            if rotational > 0.0 {
                rot = rot.min((inertia / rotational).sqrt());
            }
        }
        (trans, rot)
    }

    /// Adds every bond's force and moments to the grains, and marks the
    /// bonds that break.
    pub(crate) fn compute(&mut self, ctx: &StepContext, k: &mut KinematicsMut<'_>) -> BondStats {
        let law = self.model.law();
        let rupture = self.model.rupture();
        let w = self.store.width();
        let columns = self.store.columns_mut();
        let mut stats = BondStats {
            bonds: columns.bonds.len(),
            ..BondStats::default()
        };
        self.broken.clear();
        let BondScratch {
            kinematics,
            out,
            broken,
            grown,
            deformation,
            crept,
            due,
        } = &mut self.scratch;
        grown.clear();
        crept.clear();
        // creep needs the law's moduli; each bond keeps its own clock
        let (temperature, rate_dt) = (ctx.environment.temperature_k(), ctx.rate_dt());
        let slow = &mut self.slow;
        let creep = self
            .model
            .creep()
            .and_then(|(c, scheme)| law.moduli().map(|m| (c, scheme, m)));
        // sintering, when the thinnest neck would grow by a relative SLOW_STEP
        slow.sintering += rate_dt;
        let sintering = self.model.sintering().filter(|law| match slow.thinnest {
            None => true,
            Some((x, r)) => {
                let neck = Neck {
                    radius: x,
                    grain_radius: r,
                    effective_radius: 0.5 * r,
                    compression: 0.0,
                };
                law.grow(&neck, temperature, slow.sintering) >= x * (1.0 + SLOW_STEP)
            }
        });
        let sinter_dt = slow.sintering;
        if sintering.is_some() {
            slow.sintering = 0.0;
            slow.thinnest = None;
        }
        let velocities = law.uses_velocities();
        let mut history_rest: &mut [f64] = columns.history;
        for (c, (bonds, ends)) in columns.bonds.chunks(BATCH).zip(columns.ends.chunks(BATCH)).enumerate() {
            let n = bonds.len();
            let (history, rest) = std::mem::take(&mut history_rest).split_at_mut(n * w);
            history_rest = rest;
            kinematics.set_len(n);
            for (b, &[i, j]) in ends.iter().enumerate() {
                for (g, set_i) in [(i as usize, true), (j as usize, false)] {
                    let end = BondEnd {
                        position: k.position[g],
                        orientation: k.orientation[g],
                        velocity: k.velocity[g],
                        angular_velocity: k.angular_velocity[g],
                    };
                    if set_i {
                        kinematics.set_i(b, &end, velocities);
                    } else {
                        kinematics.set_j(b, &end, velocities);
                    }
                }
            }
            law.force_batch(bonds, kinematics, history, ctx, out);
            let base = c * BATCH;
            if let Some((creep_law, scheme, (youngs, shear))) = creep {
                // a bond creeps once its relaxation has grown to SLOW_STEP:
                // E b t σ_eq^(n−1) with t its pending (scaled) time
                let rate = creep_law.uniaxial_coefficient(temperature);
                let exponent = creep_law.exponent();
                let stiffest = youngs.max(3.0 * shear);
                let pending = &mut columns.pending_creep[base..base + n];
                due.clear();
                for (b, (t, bond)) in pending.iter_mut().zip(bonds).enumerate() {
                    *t += rate_dt;
                    let (normal, shear_stress) = out.load(b).creep_stress(bond.radius());
                    let squared = normal * normal + 3.0 * shear_stress * shear_stress;
                    let power = if exponent == 3.0 {
                        squared
                    } else {
                        squared.powf(0.5 * (exponent - 1.0))
                    };
                    if stiffest * rate * *t * power >= SLOW_STEP {
                        due.push(b);
                    }
                }
                if !due.is_empty() {
                    // backward Euler: the loads of this step are the relaxed ones
                    measure(bonds, kinematics, deformation);
                }
                for &b in due.iter() {
                    let bond = &bonds[b];
                    let (normal, shear_stress) = out.load(b).creep_stress(bond.radius());
                    let f = relax_bond(scheme, normal, shear_stress, youngs, shear, rate, exponent, pending[b]);
                    pending[b] = 0.0;
                    if f.normal < 1.0 || f.twist < 1.0 {
                        scale_loads(out, b, &deformation.get(b).axis, f.normal, f.twist);
                        let mut relaxed = *bond;
                        relaxed.relax(&kinematics.get(b), &deformation.get(b), f.normal, f.twist);
                        crept.push((base + b, relaxed));
                    }
                }
            }
            let stress = &mut columns.stress[base..base + n];
            for (b, (s, bond)) in stress.iter_mut().zip(bonds).enumerate() {
                *s = bond.stress(&out.load(b));
            }
            broken.clear();
            rupture.check_batch(bonds, out, stress, broken);
            let mut next_broken = broken.iter().peekable();
            for (b, &[i, j]) in ends.iter().enumerate() {
                if let Some(&(_, mode)) = next_broken.next_if(|(k, _)| *k == b) {
                    let key = columns.keys[base + b];
                    self.broken.push((
                        base + b,
                        RuptureEvent {
                            time: ctx.time,
                            key,
                            grains: [ParticleTag(key.first()), ParticleTag(key.second())],
                            mode,
                            stress: stress[b],
                            load: out.load(b),
                        },
                    ));
                    continue;
                }
                let f = DVec3::new(out.force[0][b], out.force[1][b], out.force[2][b]);
                let (i, j) = (i as usize, j as usize);
                k.force[i] -= f;
                k.force[j] += f;
                k.torque[i] += DVec3::new(out.torque_i[0][b], out.torque_i[1][b], out.torque_i[2][b]);
                k.torque[j] += DVec3::new(out.torque_j[0][b], out.torque_j[1][b], out.torque_j[2][b]);
                stats.stored_energy += out.energy[b];
                stats.max_tensile_stress = stats.max_tensile_stress.max(stress[b].tensile);
                stats.max_shear_stress = stats.max_shear_stress.max(stress[b].shear);
                if let Some(sinter) = sintering {
                    let (ri, rj) = (k.radius[i], k.radius[j]);
                    let bond = &bonds[b];
                    let neck = Neck {
                        radius: bond.radius(),
                        grain_radius: ri.min(rj),
                        effective_radius: ri * rj / (ri + rj),
                        compression: (-out.axial[b]).max(0.0),
                    };
                    let r = sinter.grow(&neck, temperature, sinter_dt);
                    if r > neck.radius {
                        // grow the crept rest state if the bond crept in this pass
                        let now = match crept.last() {
                            Some(&(k, relaxed)) if k == base + b => relaxed,
                            _ => *bond,
                        };
                        if let Ok(thicker) = law.grown(&now, &kinematics.get(b), r) {
                            grown.push((base + b, thicker));
                        }
                    }
                    let thinnest = self.slow.thinnest.get_or_insert((r, neck.grain_radius));
                    if r < thinnest.0 {
                        *thinnest = (r, neck.grain_radius);
                    }
                }
            }
        }
        // the rest states move after the pass (a broken bond's is dropped anyway)
        let bonds = self.store.bonds_mut();
        for &(b, relaxed) in crept.iter() {
            bonds[b] = relaxed;
        }
        stats.crept = crept.len();
        // necks grown by sintering, deposited without stress
        for &(b, thicker) in grown.iter() {
            bonds[b] = thicker;
        }
        stats.grew = grown.len();
        stats.broke = self.broken.len();
        stats
    }

    /// Calls `visit(i, j, load)` for every bond, with the load its law
    /// gives in the current state (on copies of the history).
    pub(crate) fn visit_forces(
        &self,
        ctx: &StepContext,
        p: &Particles,
        visit: &mut dyn FnMut(usize, usize, &snow_bond::BondForce),
    ) {
        let law = self.model.law();
        let mut history = vec![0.0; self.store.width()];
        for (b, (bond, &[i, j])) in self.store.bonds().iter().zip(self.store.ends()).enumerate() {
            history.copy_from_slice(self.store.history_of(b));
            let (i, j) = (i as usize, j as usize);
            visit(i, j, &law.force(bond, &pair_kinematics(p, i, j), &mut history, ctx));
        }
    }

    /// Grows every bond's neck by the sintering law over `duration` (s of
    /// scaled time) at `temperature_k` (K), without load (ageing a sample
    /// at rest). Returns how many necks grew.
    pub(crate) fn age(&mut self, p: &Particles, temperature_k: f64, duration: f64) -> usize {
        let Some(law) = self.model.sintering() else {
            return 0;
        };
        let radius = p.radius();
        let (ends, bonds) = (self.store.ends().to_vec(), self.store.bonds_mut());
        let mut grew = 0;
        for (bond, &[i, j]) in bonds.iter_mut().zip(&ends) {
            let (ri, rj) = (radius[i as usize], radius[j as usize]);
            let neck = Neck {
                radius: bond.radius(),
                grain_radius: ri.min(rj),
                effective_radius: ri * rj / (ri + rj),
                compression: 0.0,
            };
            let r = law.grow(&neck, temperature_k, duration);
            if r > neck.radius && bond.set_radius(r).is_ok() {
                grew += 1;
            }
        }
        grew
    }

    /// Removes the bonds that broke in the last pass and returns their keys
    /// with the dense indices of their grains (lower tag first).
    pub(crate) fn remove_broken(&mut self) -> Vec<(PairKey, [u32; 2])> {
        if self.broken.is_empty() {
            return Vec::new();
        }
        let ends = self.store.ends();
        let removed = self.broken.iter().map(|(b, e)| (e.key, ends[*b])).collect();
        self.store.remove(&self.broken);
        self.broken.clear();
        removed
    }

    /// Asks the formation rule about each sustained contact (with its
    /// candidate index) and bonds the pairs it accepts. Returns the candidate
    /// indices of the new bonds.
    pub(crate) fn form(&mut self, p: &Particles, contacts: &[(usize, ContactState)], time: f64) -> Vec<usize> {
        let Some(rule) = self.model.formation() else {
            return Vec::new();
        };
        let mut formed = Vec::new();
        let mut new = Vec::new();
        for (pair, c) in contacts {
            if self.store.contains(c.key) {
                continue;
            }
            if let Some(r) = rule.bond_radius(c) {
                let (a, b) = (ParticleTag(c.key.first()), ParticleTag(c.key.second()));
                if let Ok(made) = self.make(p, a, b, r, time) {
                    new.push(made);
                    formed.push(*pair);
                }
            }
        }
        if !new.is_empty() {
            self.formed += self.store.extend(new);
        }
        formed
    }
}

/// Scales the loads of bond `b` in `out` to what creep leaves: the force
/// and the bending moments by `normal`, the twisting moment (the part of
/// the moments along `axis`) by `twist`, the stored energy by the larger
/// square. Balance is kept: the bending moments and the force scale
/// together, the twisting moments cancel on their own.
fn scale_loads(out: &mut ForceBatch, b: usize, axis: &DVec3, normal: f64, twist: f64) {
    let get = |a: &[[f64; BATCH]; 3]| DVec3::new(a[0][b], a[1][b], a[2][b]);
    let set = |a: &mut [[f64; BATCH]; 3], v: DVec3| {
        a[0][b] = v.x;
        a[1][b] = v.y;
        a[2][b] = v.z;
    };
    let split = |t: DVec3| {
        let along = t.dot(*axis) * *axis;
        normal * (t - along) + twist * along
    };
    let (f, ti, tj) = (get(&out.force), get(&out.torque_i), get(&out.torque_j));
    set(&mut out.force, normal * f);
    set(&mut out.torque_i, split(ti));
    set(&mut out.torque_j, split(tj));
    out.axial[b] *= normal;
    out.shear[b] *= normal;
    out.bending[b] *= normal;
    out.twisting[b] *= twist;
    let keep = normal.abs().max(twist.abs());
    out.energy[b] *= keep * keep;
}

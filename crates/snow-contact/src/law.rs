//! The plugin traits for contact laws and the model that composes them.

use std::fmt::Debug;

use glam::DVec3;
use snow_core::{HistoryField, MaterialTable, ParamError, StepContext};

use crate::batch::{for_each_lane, GeometryBatch, Lanes, NormalBatch, PairForceBatch, TangentialBatch};
use crate::geometry::ContactGeometry;

/// What a normal law returns for one contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
pub struct NormalForce {
    /// Normal force on j along the normal, N; positive pushes the pair apart.
    pub force: f64,
    /// Current tangent stiffness dF/dδ, N/m (tangential laws may scale with it).
    pub stiffness: f64,
    /// Elastic energy stored in the contact (recoverable on unloading), J.
    pub energy: f64,
}

impl NormalForce {
    /// A `NormalForce` of these fields, in the order they are declared (units as
    /// documented on each field). The struct is `#[non_exhaustive]`: a
    /// field added later gets a default here, so code that builds it with
    /// `new` keeps compiling.
    #[inline]
    pub const fn new(force: f64, stiffness: f64, energy: f64) -> Self {
        Self {
            force,
            stiffness,
            energy,
        }
    }
}

/// What a tangential law returns for one contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
pub struct TangentialForce {
    /// Tangential force on j, N (in the tangent plane).
    pub force: DVec3,
    /// Elastic energy stored in the tangential spring, J.
    pub energy: f64,
    /// True if the contact slides (the Coulomb limit is active).
    pub sliding: bool,
}

impl TangentialForce {
    /// A `TangentialForce` of these fields, in the order they are declared (units as
    /// documented on each field). The struct is `#[non_exhaustive]`: a
    /// field added later gets a default here, so code that builds it with
    /// `new` keeps compiling.
    #[inline]
    pub const fn new(force: DVec3, energy: f64, sliding: bool) -> Self {
        Self { force, energy, sliding }
    }
}

/// Scale of a pair, for stiffness estimates behind the critical time step.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct StiffnessQuery {
    /// Effective radius, m.
    pub effective_radius: f64,
    /// Effective mass, kg.
    pub effective_mass: f64,
    /// Material pair index.
    pub material_pair: u32,
    /// Largest overlap expected, m (for laws whose stiffness grows with overlap).
    pub max_overlap: f64,
}

impl StiffnessQuery {
    /// A `StiffnessQuery` of these fields, in the order they are declared (units as
    /// documented on each field). The struct is `#[non_exhaustive]`: a
    /// field added later gets a default here, so code that builds it with
    /// `new` keeps compiling.
    #[inline]
    pub const fn new(effective_radius: f64, effective_mass: f64, material_pair: u32, max_overlap: f64) -> Self {
        Self {
            effective_radius,
            effective_mass,
            material_pair,
            max_overlap,
        }
    }
}

/// A normal contact law: the force along the line of centres.
///
/// A law declares its per-contact history ([`NormalLaw::history_fields`]);
/// the engine keeps one slice of that length per contact, zeroed when the
/// contact first touches and reset when the grains separate. The per-contact
/// method [`NormalLaw::force`] is the law; [`NormalLaw::force_batch`] is the
/// one the engine calls, once per chunk of contacts. Built-in laws override
/// it with a tight loop over the same kernel, so there is one implementation.
pub trait NormalLaw: Send + Sync + Debug {
    /// Name of the law, e.g. `"WaltonBraun"`.
    fn name(&self) -> &'static str;

    /// Per-contact history, with units.
    fn history_fields(&self) -> &'static [HistoryField] {
        &[]
    }

    /// Number of history values per contact.
    fn history_len(&self) -> usize {
        self.history_fields().len()
    }

    /// Reads what the law needs from the material table (mixing rules) and
    /// validates it. Called once by the simulation builder.
    fn prepare(&mut self, _materials: &MaterialTable) -> Result<(), ParamError> {
        Ok(())
    }

    /// Largest stiffness the law can reach for a pair of this scale, N/m.
    fn max_stiffness(&self, query: &StiffnessQuery) -> f64;

    /// Sets the history of a contact that begins at `overlap` (m) without
    /// force, the overlap being permanent: grains that a creeping bond had
    /// pressed into each other, when the bond breaks. Returns false if the
    /// law has no permanent overlap (the provided method); the contact then
    /// starts with the force of its overlap.
    fn start_history(&self, _overlap: f64, _history: &mut [f64]) -> bool {
        false
    }

    /// The part of `overlap` (m) that carries force on the branch the
    /// contact is on, given its `history` after the force pass: the
    /// overlap the stability monitor judges. A permanent (plastic)
    /// overlap, which carries no force, is left out. The provided method
    /// is the whole overlap (a law without permanent overlap).
    fn elastic_overlap(&self, overlap: f64, _history: &[f64]) -> f64 {
        overlap
    }

    /// Force of one contact; may update its history slice.
    fn force(&self, geometry: &ContactGeometry, history: &mut [f64], ctx: &StepContext) -> NormalForce;

    /// Forces of a batch of contacts, contact `k` being lane `k` of every
    /// array: `history` has one array per history field (`history[f][k]`
    /// is field f of contact k), `out` receives one result per contact.
    /// The provided method calls [`NormalLaw::force`] lane by lane.
    fn force_batch(&self, geometry: &GeometryBatch, history: &mut [Lanes], ctx: &StepContext, out: &mut NormalBatch) {
        for_each_lane(geometry.len(), history, |k, row| {
            out.set(k, &self.force(&geometry.get(k), row, ctx));
        });
    }
}

/// A tangential contact law: friction in the tangent plane.
///
/// It receives the normal law's result as an argument (never through shared
/// state), so the call order is explicit. Same history and batch contract
/// as [`NormalLaw`].
pub trait TangentialLaw: Send + Sync + Debug {
    /// Name of the law, e.g. `"CoulombSpring"`.
    fn name(&self) -> &'static str;

    /// Per-contact history, with units.
    fn history_fields(&self) -> &'static [HistoryField] {
        &[]
    }

    /// Number of history values per contact.
    fn history_len(&self) -> usize {
        self.history_fields().len()
    }

    /// See [`NormalLaw::prepare`].
    fn prepare(&mut self, _materials: &MaterialTable) -> Result<(), ParamError> {
        Ok(())
    }

    /// Largest tangential stiffness for a pair of this scale, N/m.
    fn max_stiffness(&self, query: &StiffnessQuery) -> f64;

    /// Tangential force of one contact.
    fn force(
        &self,
        geometry: &ContactGeometry,
        normal: &NormalForce,
        history: &mut [f64],
        ctx: &StepContext,
    ) -> TangentialForce;

    /// Tangential forces of a batch of contacts, with the normal law's
    /// results of the same batch (see [`NormalLaw::force_batch`]).
    fn force_batch(
        &self,
        geometry: &GeometryBatch,
        normal: &NormalBatch,
        history: &mut [Lanes],
        ctx: &StepContext,
        out: &mut TangentialBatch,
    ) {
        for_each_lane(geometry.len(), history, |k, row| {
            out.set(k, &self.force(&geometry.get(k), &normal.get(k), row, ctx));
        });
    }
}

/// No friction: the tangential force is always zero.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Frictionless;

impl TangentialLaw for Frictionless {
    fn name(&self) -> &'static str {
        "Frictionless"
    }

    fn max_stiffness(&self, _query: &StiffnessQuery) -> f64 {
        0.0
    }

    fn force(&self, _g: &ContactGeometry, _n: &NormalForce, _h: &mut [f64], _ctx: &StepContext) -> TangentialForce {
        TangentialForce::default()
    }

    fn force_batch(
        &self,
        g: &GeometryBatch,
        _n: &NormalBatch,
        _h: &mut [Lanes],
        _ctx: &StepContext,
        out: &mut TangentialBatch,
    ) {
        let n = g.len();
        for f in &mut out.force {
            f[..n].fill(0.0);
        }
        out.energy[..n].fill(0.0);
        out.sliding[..n].fill(false);
    }
}

/// Force and torques of one pair, as the engine applies them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
pub struct PairForce {
    /// Force on j, N (its opposite acts on i).
    pub force: DVec3,
    /// Torque on i about its centre, N m.
    pub torque_first: DVec3,
    /// Torque on j about its centre, N m.
    pub torque_second: DVec3,
}

impl PairForce {
    /// A `PairForce` of these fields, in the order they are declared (units as
    /// documented on each field). The struct is `#[non_exhaustive]`: a
    /// field added later gets a default here, so code that builds it with
    /// `new` keeps compiling.
    #[inline]
    pub const fn new(force: DVec3, torque_first: DVec3, torque_second: DVec3) -> Self {
        Self {
            force,
            torque_first,
            torque_second,
        }
    }
}

impl PairForce {
    /// Applies a normal and tangential force at the contact point of `g`.
    /// Torques follow from the lever arms, so that
    /// `τ_i + τ_j + x_i × (−F) + x_j × F = 0` (moment balance) holds.
    #[inline]
    pub fn at_contact(g: &ContactGeometry, normal: f64, tangential: DVec3) -> Self {
        Self::from_parts(g.normal, g.lever, normal, tangential)
    }

    /// [`PairForce::at_contact`] from the unit normal and the lever arms
    /// (m) of the contact.
    #[inline(always)]
    pub fn from_parts(unit_normal: DVec3, lever: [f64; 2], normal: f64, tangential: DVec3) -> Self {
        let force = normal * unit_normal + tangential;
        let m = unit_normal.cross(tangential);
        PairForce {
            force,
            torque_first: -lever[0] * m,
            torque_second: -lever[1] * m,
        }
    }
}

/// Reusable per-thread buffers for [`ContactModel::evaluate`].
#[derive(Debug, Clone, Default)]
pub struct ContactScratch {
    normal: Box<NormalBatch>,
    tangential: Box<TangentialBatch>,
}

/// A contact law composed of one normal and one tangential sub-law.
///
/// The history of a contact is the normal law's fields followed by the
/// tangential law's ([`ContactModel::history_fields`]).
#[derive(Debug)]
pub struct ContactModel {
    normal: Box<dyn NormalLaw>,
    tangential: Box<dyn TangentialLaw>,
}

impl ContactModel {
    /// Composes a normal and a tangential law.
    pub fn new(normal: Box<dyn NormalLaw>, tangential: Box<dyn TangentialLaw>) -> Self {
        Self { normal, tangential }
    }

    /// The normal law.
    pub fn normal(&self) -> &dyn NormalLaw {
        self.normal.as_ref()
    }

    /// The tangential law.
    pub fn tangential(&self) -> &dyn TangentialLaw {
        self.tangential.as_ref()
    }

    /// Writes into `row` (one contact's history, normal then tangential)
    /// the state of a contact that begins at `overlap` (m) without force
    /// ([`NormalLaw::start_history`]); the tangential part starts fresh.
    /// Returns whether the normal law could represent it.
    pub fn start_history(&self, overlap: f64, row: &mut [f64]) -> bool {
        row.fill(0.0);
        let n = self.normal.history_len().min(row.len());
        self.normal.start_history(overlap, &mut row[..n])
    }

    /// The force-carrying part of a contact's `overlap` (m), `row` being
    /// its history (normal then tangential; [`NormalLaw::elastic_overlap`]).
    pub fn elastic_overlap(&self, overlap: f64, row: &[f64]) -> f64 {
        let n = self.normal.history_len().min(row.len());
        self.normal.elastic_overlap(overlap, &row[..n])
    }

    /// History values of the normal law per contact.
    pub fn normal_history_len(&self) -> usize {
        self.normal.history_len()
    }

    /// History values of the tangential law per contact.
    pub fn tangential_history_len(&self) -> usize {
        self.tangential.history_len()
    }

    /// All history fields: normal first, then tangential.
    pub fn history_fields(&self) -> Vec<HistoryField> {
        let mut v = self.normal.history_fields().to_vec();
        v.extend_from_slice(self.tangential.history_fields());
        v
    }

    /// Prepares both laws for the materials of a scene.
    pub fn prepare(&mut self, materials: &MaterialTable) -> Result<(), ParamError> {
        self.normal.prepare(materials)?;
        self.tangential.prepare(materials)
    }

    /// Largest normal and tangential stiffness for a pair of this scale, N/m.
    pub fn max_stiffness(&self, query: &StiffnessQuery) -> (f64, f64) {
        (self.normal.max_stiffness(query), self.tangential.max_stiffness(query))
    }

    /// Forces of a batch of touching contacts: one virtual call per sub-law.
    /// `normal_history` and `tangential_history` hold each law's history,
    /// one array per field. The result holds what the laws returned and
    /// gives each contact's force and torques ([`BatchForces::pair_force`]).
    pub fn evaluate<'a>(
        &self,
        geometry: &'a GeometryBatch,
        normal_history: &mut [Lanes],
        tangential_history: &mut [Lanes],
        ctx: &StepContext,
        scratch: &'a mut ContactScratch,
    ) -> BatchForces<'a> {
        let normal = &mut *scratch.normal;
        let tangential = &mut *scratch.tangential;
        self.normal.force_batch(geometry, normal_history, ctx, normal);
        self.tangential
            .force_batch(geometry, normal, tangential_history, ctx, tangential);
        BatchForces {
            geometry,
            normal,
            tangential,
        }
    }
}

/// What the laws of a [`ContactModel`] returned for a batch of contacts.
#[derive(Debug, Clone, Copy)]
pub struct BatchForces<'a> {
    geometry: &'a GeometryBatch,
    normal: &'a NormalBatch,
    tangential: &'a TangentialBatch,
}

impl BatchForces<'_> {
    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.geometry.len()
    }

    /// True if the batch is empty.
    pub fn is_empty(&self) -> bool {
        self.geometry.is_empty()
    }

    /// The normal law's results.
    pub fn normal(&self) -> &NormalBatch {
        self.normal
    }

    /// The tangential law's results.
    pub fn tangential(&self) -> &TangentialBatch {
        self.tangential
    }

    /// Force and torques of every contact of the batch into `out`
    /// ([`PairForce::at_contact`] lane by lane, as vector code).
    #[inline]
    pub fn pair_forces(&self, out: &mut PairForceBatch) {
        for k in 0..self.len() {
            out.set(k, &self.pair_force(k));
        }
    }

    /// Force and torques of contact `k` ([`PairForce::at_contact`]).
    #[inline(always)]
    pub fn pair_force(&self, k: usize) -> PairForce {
        let (g, t) = (self.geometry, &self.tangential.force);
        PairForce::from_parts(
            g.normal_of(k),
            [g.lever[0][k], g.lever[1][k]],
            self.normal.force[k],
            DVec3::new(t[0][k], t[1][k], t[2][k]),
        )
    }

    /// Elastic energy stored in the batch's contacts, J.
    pub fn stored_energy(&self) -> f64 {
        (0..self.len())
            .map(|k| self.normal.energy[k] + self.tangential.energy[k])
            .sum()
    }
}

//! The core engines: neighbour update, contact forces, gather, gravity,
//! damping, integration, stability watch.

use std::cell::RefCell;
use std::rc::Rc;

use super::{Context, Localization, Stage, StepError};
use crate::model::contacts::UnbondedLaw;
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::step_error::{fastest_disk, unstable};
use crate::model::{Disks, World};
use crate::physics::contact_law::linear_params;
use crate::physics::neighbours::{NeighbourGrid, PairParams};
use crate::physics::{forces, integrator};
use crate::scene::Material;

/// Contact parameters from the disks' own radii and materials (read at
/// each rebuild: no per-disk copy).
pub struct MaterialPairs {
    pub materials: Vec<Material>,
}

impl PairParams for MaterialPairs {
    fn params(&self, d: &Disks, i: usize, j: usize) -> (f64, f64, f64) {
        linear_params(d.r[i], d.r[j], &self.materials[d.material[i] as usize], &self.materials[d.material[j] as usize])
    }
    /// `linear_params` gives ks = kn / 1 = kn when every kappa is 1, and
    /// the smaller of two equal frictions is that friction.
    fn law(&self) -> UnbondedLaw {
        let Some(first) = self.materials.first() else { return UnbondedLaw::PerContact };
        let shared = self.materials.iter().all(|m| m.kappa == 1.0 && m.friction.to_bits() == first.friction.to_bits());
        if shared {
            UnbondedLaw::ShearIsNormal { friction: first.friction }
        } else {
            UnbondedLaw::PerContact
        }
    }
}

pub struct NeighbourUpdate {
    pub grid: NeighbourGrid,
    pub first: usize,
    pub pairs: MaterialPairs,
    /// For the plan's text only: the run reads the world's.
    pub period: Option<crate::model::Period>,
}

impl Stage for NeighbourUpdate {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Neutral
    }
    fn name(&self) -> String {
        "neighbour grid".into()
    }
    fn detail(&self) -> String {
        let mut s = format!(
            "cell grid, skin {:.4} m, rebuilt when a disk moves skin/2 (measured only once the steps' dt max|v| add up to it)",
            self.grid.skin
        );
        if let Some(p) = &self.period {
            let axes: Vec<String> =
                (0..2).filter(|&a| p.is_periodic(a)).map(|a| format!("{} every {:.6} m", ["x", "y"][a], p.length[a])).collect();
            s += &format!("; periodic ({}), pairs by minimum image", axes.join(", "));
        }
        s
    }
    fn counter(&self, name: &str) -> Option<u64> {
        match name {
            "rebuilds" => Some(self.grid.rebuilds),
            "measurements" => Some(self.grid.measurements),
            _ => None,
        }
    }
    fn save(&self, w: &mut StateWriter) {
        self.grid.save_state(w);
    }
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        self.grid.restore_state(r)
    }
    /// A grid of its own for the rank's disks: it rebuilds at its first step.
    fn localized(&self, loc: &Localization) -> Result<Box<dyn Stage>, String> {
        let w = loc.world;
        Ok(Box::new(NeighbourUpdate {
            grid: NeighbourGrid::new(self.grid.skin, w.disks.len(), &w.contacts),
            first: w.bonds.len(),
            pairs: MaterialPairs { materials: self.pairs.materials.clone() },
            period: self.period,
        }))
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        if self.grid.needs_rebuild(&w.disks, w.travel) {
            self.grid.rebuild(&w.disks, w.period.as_ref(), &mut w.contacts, self.first, &self.pairs);
        }
        Ok(())
    }
}

pub struct BondedForces;
impl Stage for BondedForces {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::BondedKernel
    }
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(BondedForces))
    }
    fn name(&self) -> String {
        "bonded contacts".into()
    }
    fn detail(&self) -> String {
        "linear contact + parallel bond, per contact in parallel".into()
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        crate::physics::bonded_kernel::bonded_forces(w);
        Ok(())
    }
}

/// The unbonded contacts' forces; `law` is how their parameters are held
/// (for the plan's text: the kernel reads the list's own).
pub struct UnbondedForces {
    pub law: UnbondedLaw,
}
impl Stage for UnbondedForces {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Contacts
    }
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(UnbondedForces { law: self.law }))
    }
    fn name(&self) -> String {
        "contacts".into()
    }
    fn detail(&self) -> String {
        format!("linear contact with Coulomb friction ({}), per contact in parallel", self.law.held())
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let first = w.bonds.len();
        forces::unbonded_forces(w, first);
        Ok(())
    }
}

pub struct Gather;
impl Stage for Gather {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Neutral
    }
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(Gather))
    }
    fn name(&self) -> String {
        "gather forces".into()
    }
    fn detail(&self) -> String {
        "sum contact forces per disk in fixed order (deterministic)".into()
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        forces::gather(w);
        Ok(())
    }
}

pub struct Gravity(pub [f64; 2]);
impl Stage for Gravity {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Forces(crate::stage::Term::Gravity)
    }
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(Gravity(self.0)))
    }
    fn name(&self) -> String {
        "gravity".into()
    }
    fn detail(&self) -> String {
        format!("g = ({}, {}) m/s2", self.0[0], self.0[1])
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let d = &mut w.disks;
        for k in 0..d.len() {
            d.fx[k] += d.mass[k] * self.0[0];
            d.fy[k] += d.mass[k] * self.0[1];
        }
        Ok(())
    }
}

pub struct LocalDamping(pub f64);
impl Stage for LocalDamping {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Forces(crate::stage::Term::Local)
    }
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(LocalDamping(self.0)))
    }
    fn name(&self) -> String {
        "local damping".into()
    }
    fn detail(&self) -> String {
        format!("alpha = {}", self.0)
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        integrator::local_damping(w, self.0);
        Ok(())
    }
}

pub struct VelocityUpdate;
impl Stage for VelocityUpdate {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Update
    }
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(VelocityUpdate))
    }
    fn name(&self) -> String {
        "velocity update".into()
    }
    fn detail(&self) -> String {
        "central difference, v(t+dt/2) = v(t-dt/2) + F dt / m".into()
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        integrator::update_velocities(w);
        Ok(())
    }
}

/// The velocity and position updates fused: either no stage acts between
/// them, or those that do replace the velocities of known disks (boundary
/// dashpots, drives), whose positions before the step are kept for
/// `DriftCorrection`.
#[derive(Default)]
pub struct Integrate {
    pub keep: Option<KeptPositions>,
}

/// The disks whose velocity stages after `Integrate` replace, and their
/// positions before the step (shared by `Integrate` and `DriftCorrection`).
#[derive(Clone)]
pub struct KeptPositions {
    pub disks: Rc<Vec<u32>>,
    pub start: SavedPerDisk<2>,
}

impl KeptPositions {
    pub fn new(disks: Vec<u32>) -> Self {
        let (disks, start) = disk_set(disks);
        KeptPositions { disks, start }
    }
}

/// `disks` sorted without repeats, and room for `N` numbers of each, shared
/// between the stage that saves them and the one that reads them.
pub(super) type SavedPerDisk<const N: usize> = Rc<RefCell<Vec<[f64; N]>>>;

pub(super) fn disk_set<const N: usize>(mut disks: Vec<u32>) -> (Rc<Vec<u32>>, SavedPerDisk<N>) {
    disks.sort_unstable();
    disks.dedup();
    let n = disks.len();
    (Rc::new(disks), Rc::new(RefCell::new(vec![[0.0; N]; n])))
}

impl KeptPositions {
    pub(super) fn save(keep: &Option<KeptPositions>, w: &World) {
        if let Some(k) = keep {
            for (p, &d) in k.start.borrow_mut().iter_mut().zip(k.disks.iter()) {
                *p = [w.disks.x[d as usize], w.disks.y[d as usize]];
            }
        }
    }
    /// The rank's twin: its owned disks of the set (one twin for the
    /// stages that share the set).
    pub(super) fn localized(keep: &Option<KeptPositions>, loc: &Localization) -> Option<KeptPositions> {
        keep.as_ref().map(|k| loc.shared(Rc::as_ptr(&k.disks) as *const (), || KeptPositions::new(loc.owned_of(&k.disks).0)))
    }
    pub(super) fn describe(keep: &Option<KeptPositions>) -> String {
        keep.as_ref()
            .map(|k| format!("; keeps the start positions of the {} disks whose velocity the stages below replace", k.disks.len()))
            .unwrap_or_default()
    }
}

impl Stage for Integrate {
    fn localized(&self, loc: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(Integrate { keep: KeptPositions::localized(&self.keep, loc) }))
    }
    fn name(&self) -> String {
        "integrate".into()
    }
    fn detail(&self) -> String {
        format!("central difference, velocity and position in one pass{}", KeptPositions::describe(&self.keep))
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        KeptPositions::save(&self.keep, w);
        integrator::update_velocities_and_positions(w);
        Ok(())
    }
}

/// After the stages that replaced some disks' velocities past a fused
/// `Integrate`: moves those disks from their start by their final
/// velocity, `x = x_start + dt v` (the same bits as a separate position
/// update), and adds their travel to the world's bound.
pub struct DriftCorrection(pub KeptPositions);

impl Stage for DriftCorrection {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Neutral
    }
    fn localized(&self, loc: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(DriftCorrection(KeptPositions::localized(&Some(self.0.clone()), loc).expect("kept disks"))))
    }
    fn name(&self) -> String {
        "drift correction".into()
    }
    fn detail(&self) -> String {
        format!("x = x_start + dt v on those {} disks", self.0.disks.len())
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let dt = w.dt;
        let d = &mut w.disks;
        let mut fastest2 = 0.0f64;
        for (p, &k) in self.0.start.borrow().iter().zip(self.0.disks.iter()) {
            let k = k as usize;
            d.x[k] = p[0] + dt * d.vx[k];
            d.y[k] = p[1] + dt * d.vy[k];
            fastest2 = fastest2.max(d.vx[k] * d.vx[k] + d.vy[k] * d.vy[k]);
        }
        w.travel += dt * fastest2.sqrt();
        Ok(())
    }
}

pub struct PositionUpdate;
impl Stage for PositionUpdate {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Neutral
    }
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(PositionUpdate))
    }
    fn name(&self) -> String {
        "position update".into()
    }
    fn detail(&self) -> String {
        "x(t+dt) = x(t) + v(t+dt/2) dt".into()
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        integrator::update_positions(w);
        Ok(())
    }
}

pub struct Record;
impl Stage for Record {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Reads
    }
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(Record))
    }
    fn name(&self) -> String {
        "monitors".into()
    }
    fn detail(&self) -> String {
        "record declared monitor quantities at their intervals".into()
    }
    fn apply(&mut self, w: &mut World, ctx: &mut Context) -> Result<(), StepError> {
        match &mut ctx.recorder {
            Some(r) => r.record(w),
            None => Ok(()),
        }
    }
}

/// The scene's snapshots, when one is due (its own stage, so its cost
/// shows in the plan's timers).
pub struct Snapshots {
    pub detail: String,
}
impl Stage for Snapshots {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Reads
    }
    fn name(&self) -> String {
        "snapshots".into()
    }
    fn detail(&self) -> String {
        self.detail.clone()
    }
    /// On ranks rank 0 writes them from the whole model's disks (`plan::ranks`).
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(Snapshots { detail: self.detail.clone() }))
    }
    fn apply(&mut self, w: &mut World, ctx: &mut Context) -> Result<(), StepError> {
        match &mut ctx.recorder {
            Some(r) => r.snapshot(w, w.t + w.dt),
            None => Ok(()),
        }
    }
}

/// Stops a run that is blowing up before it writes non-finite numbers.
pub struct StabilityWatch {
    pub every: u64,
    /// The stage's last step, checked too: a run shorter than `every` steps
    /// (or one blowing up in its last steps) must not finish unchecked.
    pub last: u64,
    /// Speed no disk reaches in a sane run: the fastest wave speed of the
    /// model's materials (a strain of order one).
    pub v_limit: f64,
    /// On a rank: the local disks it owns and every local disk's global
    /// index (it watches its own disks and names them as one process would).
    pub share: Option<(Vec<u32>, Vec<u32>)>,
}

impl Stage for StabilityWatch {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Reads
    }
    fn name(&self) -> String {
        "stability watch".into()
    }
    fn detail(&self) -> String {
        format!("every {} steps: finite, |v| < {:.4e} m/s (records are checked as written)", self.every, self.v_limit)
    }
    fn localized(&self, loc: &Localization) -> Result<Box<dyn Stage>, String> {
        let owned = (0..loc.gid.len() as u32).filter(|&k| loc.owned[k as usize]).collect();
        Ok(Box::new(StabilityWatch { every: self.every, last: self.last, v_limit: self.v_limit, share: Some((owned, loc.gid.to_vec())) }))
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        if !(w.step + 1).is_multiple_of(self.every) && w.step + 1 != self.last {
            return Ok(());
        }
        match &self.share {
            None => check_stability(w, self.v_limit),
            Some((owned, gid)) => match crate::model::step_error::fastest_of(w, owned) {
                Some((k, v)) if v >= self.v_limit => {
                    Err(crate::model::step_error::unstable_as(w, k, gid[k] as usize, &format!("above the limit {:.4e} m/s", self.v_limit)))
                }
                _ => Ok(()),
            },
        }
    }
}

pub fn check_stability(w: &World, v_limit: f64) -> Result<(), StepError> {
    match fastest_disk(w) {
        Some((k, v)) if v >= v_limit => Err(unstable(w, k, &format!("above the limit {v_limit:.4e} m/s"))),
        _ => Ok(()),
    }
}

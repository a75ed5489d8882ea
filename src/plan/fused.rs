//! The fused step: the contact stages, the gather and the update in one
//! stage (`BlockedStep`), block by block where the list allows, and the
//! redo of the few disks that loads and boundary stages add forces to after it.

use std::rc::Rc;
use std::time::{Duration, Instant};

use super::engines::{disk_set, KeptPositions, SavedPerDisk};
use super::{Context, Localization, Stage, StepError};
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::World;
use crate::physics::blocked::{blocked_step, min_disks, BlockLayout, Blocking, InCache, MIN_DISKS};
use crate::physics::integrator::InverseMasses;
use crate::physics::record_ring::RecordRings;
use crate::physics::{forces, integrator};

/// `Gather` and `Integrate` in one pass, when no stage adds forces between
/// them (a part of `BlockedStep`). Unless `store_forces`, the disk forces
/// are stored only for the disks whose forces a later stage reads: the
/// kept disks (the dashpots after it read theirs) and the loaded ones
/// (`LoadRedo` adds to theirs); the rest are made from the contact list
/// when something asks (`Compiled::refresh_forces`).
pub struct GatherIntegrate {
    pub keep: Option<KeptPositions>,
    pub store_forces: bool,
    /// The disks whose update `LoadRedo` redoes, and their state before it.
    pub loaded: Option<LoadedDisks>,
    /// The kept and the loaded disks, sorted, once each.
    force_disks: Vec<u32>,
}

impl GatherIntegrate {
    pub fn new(keep: Option<KeptPositions>, store_forces: bool, loaded: Option<LoadedDisks>) -> Self {
        let mut force_disks: Vec<u32> =
            keep.iter().map(|k| &k.disks[..]).chain(loaded.iter().map(|l| &l.disks[..])).flatten().copied().collect();
        force_disks.sort_unstable();
        force_disks.dedup();
        GatherIntegrate { keep, store_forces, loaded, force_disks }
    }

    fn detail(&self) -> String {
        let stored = if self.store_forces { "" } else { "; disk forces stored only where a later stage reads them" };
        format!(
            "sum contact forces per disk in fixed order, then central difference, velocity and position, in one pass{}{stored}",
            KeptPositions::describe(&self.keep)
        )
    }

    /// The forces of the disks a later stage reads them of, when the update
    /// did not store every disk's.
    fn kept_forces(&self, w: &mut World) {
        if !self.store_forces {
            let (c, d) = (&w.contacts, &mut w.disks);
            for &k in &self.force_disks {
                let k = k as usize;
                [d.fx[k], d.fy[k], d.torque[k]] = forces::disk_force(&c.adj_start, &c.adj, &forces::ForceRecords::of(c), k, &d.r);
            }
        }
    }
}

/// The contact stages and `GatherIntegrate` in one: block by block of
/// disks when the contact list is banded (`physics::blocked`), else the
/// separate passes. The same bits either way.
pub struct BlockedStep {
    pub gather: GatherIntegrate,
    pub bonded: bool,
    /// How the unbonded contacts hold their parameters (for the plan's text).
    law: crate::model::contacts::UnbondedLaw,
    layout: Option<BlockLayout>,
    /// Whether it blocks by size (always, but in a bench's comparison).
    blocking: Blocking,
    /// How the update reads the inverse masses, and every disk's radius
    /// when they are all the same (the blocked step's kernels read it from
    /// a register).
    masses: InverseMasses,
    one_r: Option<f64>,
    /// Why there is no layout, for the plan's text.
    unblocked_why: &'static str,
    /// Time in the separate passes: bonded contacts, contacts, gather +
    /// integrate (the blocked step is timed as the stage).
    pass_times: [Duration; 3],
    /// The list the layout (or its absence) was worked out for.
    checked: Option<(u64, usize, usize)>,
    /// Where the records stay on steps after which nothing reads them
    /// (none without a layout, or for a periodic list).
    rings: Option<RecordRings>,
}

impl BlockedStep {
    pub fn new(gather: GatherIntegrate, w: &World) -> Self {
        let mut s = BlockedStep {
            gather,
            bonded: !w.bonds.is_empty(),
            law: w.contacts.law,
            layout: None,
            blocking: Blocking::current(),
            masses: InverseMasses::PerDisk,
            one_r: None,
            unblocked_why: "",
            pass_times: [Duration::ZERO; 3],
            checked: None,
            rings: None,
        };
        s.lay_out(w);
        s
    }

    fn lay_out(&mut self, w: &World) {
        let c = &w.contacts;
        let key = (c.generation, c.bonded, c.len());
        if self.checked != Some(key) {
            self.layout = BlockLayout::with_blocking(c, w.disks.len(), rayon::current_num_threads(), self.blocking);
            self.unblocked_why = if self.blocking == Blocking::Never {
                "blocks turned off, to measure them"
            } else if self.blocking == Blocking::BySize && w.disks.len() < min_disks(c) {
                if min_disks(c) == MIN_DISKS {
                    "under 100 000 disks the separate passes are as fast: the model stays in the last-level cache, and the blocks' seams cost what the blocks save"
                } else {
                    "a periodic list mostly of unbonded contacts blocks from 400 000 disks: its records cannot stay in cache only, and below that the separate passes are as fast or faster"
                }
            } else {
                "the pairs are too far apart in disk order for blocks that fit a core's cache"
            };
            self.masses = InverseMasses::of(&w.disks);
            self.one_r = crate::physics::same_value(&w.disks.r);
            self.rings = self.layout.as_ref().and_then(RecordRings::for_layout);
            self.checked = Some(key);
        }
    }
}

impl Stage for BlockedStep {
    fn name(&self) -> String {
        "contacts + integrate".into()
    }
    fn parts(&self) -> Vec<(&'static str, Duration)> {
        ["bonded contacts", "contacts", "gather + integrate"].into_iter().zip(self.pass_times).collect()
    }
    fn reset_parts(&mut self) {
        self.pass_times = [Duration::ZERO; 3];
    }
    /// Laid out again for the rank's contact list (its blocks by its size).
    fn localized(&self, loc: &Localization) -> Result<Box<dyn Stage>, String> {
        let g = &self.gather;
        let keep = KeptPositions::localized(&g.keep, loc);
        let loaded = g.loaded.as_ref().map(|l| l.localized(loc));
        let mut s = BlockedStep::new(GatherIntegrate::new(keep, g.store_forces, loaded), loc.world);
        if s.blocking != self.blocking {
            s.blocking = self.blocking;
            s.checked = None;
            s.lay_out(loc.world);
        }
        Ok(Box::new(s))
    }
    fn detail(&self) -> String {
        let bonded = if self.bonded { "bonded contacts (linear contact + parallel bond), " } else { "" };
        let what = format!("{bonded}contacts (linear, Coulomb friction; {})", self.law.held());
        let how = match &self.layout {
            Some(l) => format!(
                "block by block of {} disks in {} run(s) of {} blocks, each block's forces summed while in cache{}",
                l.block,
                l.tasks,
                l.per_task,
                if self.rings.is_some() {
                    " (and, but on a run's last step, their records kept there only, never written to memory)"
                } else {
                    ""
                }
            ),
            None => format!("in separate passes ({})", self.unblocked_why),
        };
        let mass = match self.masses {
            InverseMasses::Uniform(_) => "; one inverse mass for every disk",
            InverseMasses::Isotropic => "; one inverse mass a disk for x and y",
            InverseMasses::PerDisk => "",
        };
        let radius = if self.layout.is_some() && self.one_r.is_some() { "; one radius for every disk" } else { "" };
        format!("{what}, then {}: {how}{mass}{radius}", self.gather.detail())
    }
    fn apply(&mut self, w: &mut World, ctx: &mut Context) -> Result<(), StepError> {
        self.lay_out(w);
        KeptPositions::save(&self.gather.keep, w);
        if let Some(l) = &self.gather.loaded {
            l.save(w);
        }
        let (store, masses, one_r) = (self.gather.store_forces, self.masses, self.one_r);
        match &self.layout {
            Some(l) => {
                let cache = match &mut self.rings {
                    Some(rings) if !ctx.keep_records => Some(InCache { rings, kept: &self.gather.force_disks }),
                    _ => None,
                };
                let in_cache = cache.is_some();
                let fastest2 = if store {
                    blocked_step::<true>(w, l, masses, one_r, cache)
                } else {
                    blocked_step::<false>(w, l, masses, one_r, cache)
                };
                w.travel += w.dt * fastest2.sqrt();
                if in_cache {
                    // The records are stale; the step stored the kept
                    // disks' forces itself (or every disk's).
                    return Ok(());
                }
            }
            None => {
                let mut clock = Instant::now();
                let mut lap = |k: usize| {
                    let now = Instant::now();
                    self.pass_times[k] += now - clock;
                    clock = now;
                };
                if self.bonded {
                    crate::physics::bonded_kernel::bonded_forces(w);
                    lap(0);
                }
                forces::unbonded_forces(w, w.bonds.len());
                lap(1);
                integrator::gather_and_integrate(w, store, masses);
                lap(2);
            }
        }
        self.gather.kept_forces(w);
        Ok(())
    }
}

/// The disks that stages add forces to past a fused gather, and their
/// positions and velocities before the step's update.
#[derive(Clone)]
pub struct LoadedDisks {
    pub disks: Rc<Vec<u32>>,
    state: SavedPerDisk<5>,
}

impl LoadedDisks {
    pub fn new(disks: Vec<u32>) -> Self {
        let (disks, state) = disk_set(disks);
        LoadedDisks { disks, state }
    }
    /// The rank's twin: its owned disks of the set (one twin for the stages that share it).
    pub fn localized(&self, loc: &Localization) -> Self {
        loc.shared(Rc::as_ptr(&self.disks) as *const (), || LoadedDisks::new(loc.owned_of(&self.disks).0))
    }
    fn save(&self, w: &World) {
        let d = &w.disks;
        for (s, &k) in self.state.borrow_mut().iter_mut().zip(self.disks.iter()) {
            let k = k as usize;
            *s = [d.x[k], d.y[k], d.vx[k], d.vy[k], d.spin[k]];
        }
    }
}

/// Stages that add forces to their own disks only, from nothing of the
/// model's state but those disks' (point loads, boundary springs, incident
/// waves, the free-field column), past a fused gather and update: their
/// disks are put back to their state before the update (their gathered
/// forces are stored: a fused step with loads stores every disk's), the
/// stages add their forces and torques, and the update is done again for
/// those disks. The same bits as the stages between a separate gather and
/// update.
pub struct LoadRedo {
    pub loaded: LoadedDisks,
    pub stages: Vec<Box<dyn Stage>>,
}

impl Stage for LoadRedo {
    fn name(&self) -> String {
        "loads and boundary forces".into()
    }
    fn detail(&self) -> String {
        let what: Vec<String> = self.stages.iter().map(|s| format!("{}: {}", s.name(), s.detail())).collect();
        format!("{}; then the update of those {} disks redone with these forces", what.join("; "), self.loaded.disks.len())
    }
    fn save(&self, w: &mut StateWriter) {
        super::save_stages(w, self.stages.iter());
    }
    fn inner(&self) -> Vec<&dyn Stage> {
        self.stages.iter().map(|s| s.as_ref()).collect()
    }
    fn inner_mut(&mut self) -> Vec<&mut dyn Stage> {
        self.stages.iter_mut().map(|s| s.as_mut() as &mut dyn Stage).collect()
    }
    fn localized(&self, loc: &Localization) -> Result<Box<dyn Stage>, String> {
        let stages = self.stages.iter().map(|s| s.localized(loc)).collect::<Result<_, _>>()?;
        Ok(Box::new(LoadRedo { loaded: self.loaded.localized(loc), stages }))
    }
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        super::restore_stages(r, self.stages.iter_mut())
    }
    fn apply(&mut self, w: &mut World, ctx: &mut Context) -> Result<(), StepError> {
        {
            let d = &mut w.disks;
            for (s, &k) in self.loaded.state.borrow().iter().zip(self.loaded.disks.iter()) {
                let k = k as usize;
                [d.x[k], d.y[k], d.vx[k], d.vy[k], d.spin[k]] = *s;
            }
        }
        for s in self.stages.iter_mut() {
            s.apply(w, ctx)?;
        }
        let fastest2 = integrator::update_disks(w, &self.loaded.disks);
        w.travel += w.dt * fastest2.sqrt();
        Ok(())
    }
}

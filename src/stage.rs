//! The step plan's parts: the [`Stage`] trait (one effect of the step),
//! its [`Context`], and the [`Plan`], the ordered list of stages with a
//! timer each. The compiler that builds a plan, and the loop that runs it,
//! are `plan`'s; boundaries and other effects need only this.

use std::any::Any;
use std::time::{Duration, Instant};

use crate::io::record::Recorder;
pub use crate::localize::{Carried, Keys, Localization};
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::World;

pub use crate::ledger::{EnergyRole, Ledger};
pub use crate::model::energy::Term;
pub use crate::model::StepError;

/// What stages may use besides the world.
pub struct Context {
    pub recorder: Option<Recorder>,
    /// Whether this step must leave every contact's force record in the
    /// list, for whatever reads them after it. A run's loop clears it for
    /// all steps but its last: the blocked step may then keep records in
    /// cache only (`physics::record_ring`).
    pub keep_records: bool,
}

impl Context {
    pub fn new(recorder: Option<Recorder>) -> Self {
        Context { recorder, keep_records: true }
    }
}

/// One effect of the step. Besides what it does (`apply`) a stage may
/// declare how the compiler's fusion pass may merge it with its
/// neighbours (`fusion`); one that declares nothing is left as it is.
pub trait Stage: Any {
    fn name(&self) -> String;
    /// One line for `demwave plan`: what it acts on and its settings.
    fn detail(&self) -> String;
    fn apply(&mut self, w: &mut World, ctx: &mut Context) -> Result<(), StepError>;
    /// Named counters for reports (e.g. neighbour-grid rebuilds).
    fn counter(&self, _name: &str) -> Option<u64> {
        None
    }
    /// What the fusion pass (`plan::fusion`) may do with the stage.
    fn fusion(&self) -> Fusion<'_> {
        Fusion::None
    }
    /// For a stage that runs several effects in one: the time each took
    /// (reported in its stead; what the parts leave of its time is
    /// reported under its own name).
    fn parts(&self) -> Vec<(&'static str, Duration)> {
        Vec::new()
    }
    fn reset_parts(&mut self) {}
    /// For checkpoints: what the stage carries from one step to the next
    /// that building the scene again does not give (a spring's start
    /// positions, a column's model, a script's store). A stage that keeps
    /// such state must write it here and read it back in `restore`;
    /// stateless stages keep the defaults.
    fn save(&self, _: &mut StateWriter) {}
    fn restore(&mut self, _: &mut StateReader) -> StateResult<()> {
        Ok(())
    }
    /// On more than one rank: the stage's twin for the rank's share of the
    /// model (its disks those the rank owns, by `loc`), made from this one,
    /// built for the whole model. A stage that cannot act on a share says
    /// so, and the run is refused before it starts.
    fn localized(&self, _loc: &Localization) -> Result<Box<dyn Stage>, String> {
        Err(format!("`{}` does not run on more than one rank yet", self.name()))
    }
    /// On ranks: the state the stage carries per disk or per bond (a
    /// stage with such state and a twin must say it here, or a rebuild
    /// would lose it).
    fn carried(&self) -> Option<Carried> {
        None
    }
    /// The whole model's values of what [`Stage::carried`] gave (in its
    /// keys' order), made from every rank's: the stage built for the whole
    /// model takes them, and its next twins start from them.
    fn set_carried(&mut self, _values: Vec<f64>, _scalars: &[f64]) {}
    /// Whether it reads disks besides those it changes, as the stages
    /// before it in the step left them (a bond's two disks): on ranks the
    /// ghosts are refreshed before it.
    fn reads_others(&self) -> bool {
        false
    }
    /// Forces it adds to each contact beside the contact law's (material
    /// damping's dashpots and mechanisms), as records by contact index, for
    /// what reads a contact's whole force (the free-field column's seam).
    fn contact_forces(&self) -> Option<&dyn crate::physics::forces::Records> {
        None
    }
    /// What it does to the model's energy, for the energy budget's ledger
    /// (`plan::ledger`). A stage that says nothing is one the books cannot
    /// account for: a scene that records a budget quantity with it in its
    /// plan is refused, naming it.
    fn energy(&self) -> EnergyRole {
        EnergyRole::Unaccounted
    }
    /// Stages it runs inside it, in order (the loads past a fused update).
    fn inner(&self) -> Vec<&dyn Stage> {
        Vec::new()
    }
    fn inner_mut(&mut self) -> Vec<&mut dyn Stage> {
        Vec::new()
    }
}

/// A stage's declaration to the fusion pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fusion<'a> {
    /// Nothing: the stage stays where it is, and the updates around it apart.
    None,
    /// Between the velocity and the position update, it replaces the
    /// velocities of these disks only, known in advance: the two updates
    /// fuse and those disks' positions are corrected after it.
    ReplacesVelocities(&'a [u32]),
    /// Between the gather and the update, it adds forces to these disks
    /// only, reading only their own state: the gather and the update fuse
    /// and those disks' update is redone after it (`LoadRedo`).
    AddsForcesTo(&'a [u32]),
}

impl<'a> Fusion<'a> {
    pub fn replaced_velocities(self) -> Option<&'a [u32]> {
        match self {
            Fusion::ReplacesVelocities(d) => Some(d),
            _ => None,
        }
    }
    pub fn loaded_disks(self) -> Option<&'a [u32]> {
        match self {
            Fusion::AddsForcesTo(d) => Some(d),
            _ => None,
        }
    }
}

/// Whether a stage is a `T` (the fusion pass and checkpoints find stages
/// by what they are).
pub fn is<T: Stage>(s: &dyn Stage) -> bool {
    (s as &dyn Any).is::<T>()
}

pub struct Plan {
    /// Run once before the first step and once after the last (callbacks).
    pub at_start: Vec<Box<dyn Stage>>,
    pub at_end: Vec<Box<dyn Stage>>,
    pub stages: Vec<Box<dyn Stage>>,
    pub timers: Vec<Duration>,
    /// Set-up effects folded into data (fixes as zero inverse mass), listed
    /// so the plan shows them though they cost nothing per step.
    pub folded: Vec<String>,
    /// The step leaves the disk force arrays unwritten (a fused gather that
    /// nothing in the step reads them from): `Compiled::refresh_forces`
    /// makes them from the contact list.
    pub forces_on_demand: bool,
    /// Disks whose forces the step's own stages leave final (the loaded
    /// disks, which `LoadRedo` adds to): `refresh_forces` keeps theirs.
    pub final_forces: Vec<u32>,
    /// The energy budget's ledger, when the scene records a budget
    /// quantity (then the stages run apart, each booked by its role).
    pub ledger: Option<Ledger>,
    /// The ledger's own time.
    pub ledger_time: Duration,
}

impl Plan {
    pub fn new() -> Self {
        Plan {
            at_start: Vec::new(),
            at_end: Vec::new(),
            stages: Vec::new(),
            timers: Vec::new(),
            folded: Vec::new(),
            forces_on_demand: false,
            final_forces: Vec::new(),
            ledger: None,
            ledger_time: Duration::ZERO,
        }
    }
    pub fn push(&mut self, s: impl Stage + 'static) {
        self.push_boxed(Box::new(s));
    }
    pub fn push_boxed(&mut self, s: Box<dyn Stage>) {
        if let Some(ledger) = self.ledger.as_mut() {
            ledger.take_in(s.energy());
        }
        self.stages.push(s);
        self.timers.push(Duration::ZERO);
    }
    /// Appends `stages`, in order.
    pub fn push_all(&mut self, stages: impl IntoIterator<Item = Box<dyn Stage>>) {
        for s in stages {
            self.push_boxed(s);
        }
    }
    /// Puts `s` at position `at` (the static stage's reactions, after the core).
    pub fn insert(&mut self, at: usize, s: impl Stage + 'static) {
        if let Some(ledger) = self.ledger.as_mut() {
            ledger.take_in(s.energy());
        }
        self.stages.insert(at, Box::new(s));
        self.timers.insert(at, Duration::ZERO);
    }
    pub fn step(&mut self, w: &mut World, ctx: &mut Context) -> Result<(), StepError> {
        if let Some(ledger) = self.ledger.as_mut() {
            let booking = Instant::now();
            ledger.begin_step(w);
            self.ledger_time += booking.elapsed();
            for (s, t) in self.stages.iter_mut().zip(self.timers.iter_mut()) {
                let role = s.energy();
                let booking = Instant::now();
                ledger.before(role, w);
                self.ledger_time += booking.elapsed();
                let start = Instant::now();
                s.apply(w, ctx)?;
                *t += start.elapsed();
                let booking = Instant::now();
                ledger.after(role, w);
                self.ledger_time += booking.elapsed();
            }
            let booking = Instant::now();
            ledger.end_step(w);
            self.ledger_time += booking.elapsed();
            w.t += w.dt;
            w.step += 1;
            return Ok(());
        }
        for (s, t) in self.stages.iter_mut().zip(self.timers.iter_mut()) {
            let start = Instant::now();
            s.apply(w, ctx)?;
            *t += start.elapsed();
        }
        w.t += w.dt;
        w.step += 1;
        Ok(())
    }
    pub fn describe(&self) -> String {
        let mut out = String::new();
        for s in &self.at_start {
            out.push_str(&format!("  at start: {:<24} {}\n", s.name(), s.detail()));
        }
        for (k, s) in self.stages.iter().enumerate() {
            out.push_str(&format!("  {:>2}. {:<28} {}\n", k + 1, s.name(), s.detail()));
        }
        for s in &self.at_end {
            out.push_str(&format!("  at end:   {:<24} {}\n", s.name(), s.detail()));
        }
        if self.ledger.is_some() {
            out.push_str(
                "      (each step) energy ledger: each stage's work booked by its role (forces and velocity changes as impulses times \
                 the step's mean velocity, bond stages as the strain energy they add), the stages apart (no fused passes)\n",
            );
        }
        for f in &self.folded {
            out.push_str(&format!("      (set-up) {f}\n"));
        }
        out
    }
    /// Sum of a named counter over the stages.
    pub fn counter(&self, name: &str) -> u64 {
        self.stages.iter().filter_map(|s| s.counter(name)).sum()
    }
    pub fn stage_seconds(&self) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        for (s, t) in self.stages.iter().zip(&self.timers) {
            let parts = s.parts();
            let in_parts: Duration = parts.iter().map(|p| p.1).sum();
            out.extend(parts.into_iter().filter(|p| !p.1.is_zero()).map(|(n, d)| (n.to_string(), d.as_secs_f64())));
            if parts_left(*t, in_parts) || in_parts.is_zero() {
                out.push((s.name(), t.saturating_sub(in_parts).as_secs_f64()));
            }
        }
        if self.ledger.is_some() {
            out.push(("energy ledger".into(), self.ledger_time.as_secs_f64()));
        }
        out
    }
    /// Every stage's state, each under its name (checkpoints).
    pub fn save_state(&self, w: &mut StateWriter) {
        w.section("plan");
        let all = || self.at_start.iter().chain(&self.stages).chain(&self.at_end);
        w.value(all().count() as u64);
        save_stages(w, all());
    }
    /// Reads a state saved by `save_state` into the plan built again from
    /// the same scene.
    pub fn restore_state(&mut self, r: &mut StateReader) -> StateResult<()> {
        r.section("plan")?;
        let n = r.value::<u64>()?;
        let here = self.at_start.len() + self.stages.len() + self.at_end.len();
        if n != here as u64 {
            return Err(format!("{n} stages saved, the plan has {here}"));
        }
        restore_stages(r, self.at_start.iter_mut().chain(self.stages.iter_mut()).chain(self.at_end.iter_mut()))
    }
    /// Zeroes every stage timer (and stages' part timers).
    pub fn reset_timers(&mut self) {
        self.timers.iter_mut().for_each(|t| *t = Duration::ZERO);
        self.ledger_time = Duration::ZERO;
        self.stages.iter_mut().for_each(|s| s.reset_parts());
    }
}

/// Every stage of `stages` and the stages inside them, in order.
pub fn visit(stages: &[Box<dyn Stage>], f: &mut dyn FnMut(&dyn Stage)) {
    fn one(s: &dyn Stage, f: &mut dyn FnMut(&dyn Stage)) {
        f(s);
        for c in s.inner() {
            one(c, f);
        }
    }
    for s in stages {
        one(s.as_ref(), f);
    }
}

pub fn visit_mut(stages: &mut [Box<dyn Stage>], f: &mut dyn FnMut(&mut dyn Stage)) {
    fn one(s: &mut dyn Stage, f: &mut dyn FnMut(&mut dyn Stage)) {
        f(s);
        for c in s.inner_mut() {
            one(c, f);
        }
    }
    for s in stages {
        one(s.as_mut(), f);
    }
}

/// Each stage's state under its name, in order (a plan's, or the stages
/// one stage runs inside it).
pub(crate) fn save_stages<'a>(w: &mut StateWriter, stages: impl Iterator<Item = &'a Box<dyn Stage>>) {
    for s in stages {
        w.section(&s.name());
        s.save(w);
    }
}

/// Reads what `save_stages` wrote into the same stages built again.
pub(crate) fn restore_stages<'a>(r: &mut StateReader, stages: impl Iterator<Item = &'a mut Box<dyn Stage>>) -> StateResult<()> {
    for s in stages {
        r.section(&s.name())?;
        s.restore(r)?;
    }
    Ok(())
}

/// Whether a stage's own time beyond its parts is worth a line (more than
/// a hundredth of it).
fn parts_left(total: Duration, in_parts: Duration) -> bool {
    total.saturating_sub(in_parts) > total / 100
}

impl Default for Plan {
    fn default() -> Self {
        Self::new()
    }
}

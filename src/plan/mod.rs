//! The step plan: an explicit, ordered list of stages (YADE's engines,
//! LAMMPS's fixes). Each declared effect is one stage with its own timer;
//! nothing the scene does not declare is in the list.

pub mod callbacks;
pub mod checkpoint;
pub mod compile;
pub mod drives;
pub mod engines;
pub mod fused;
pub mod keep_warm;
pub mod run;
pub mod statics;
pub mod time_step;

use std::time::{Duration, Instant};

use crate::io::record::Recorder;
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::World;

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

pub trait Stage {
    fn name(&self) -> String;
    /// One line for `demwave plan`: what it acts on and its settings.
    fn detail(&self) -> String;
    fn apply(&mut self, w: &mut World, ctx: &mut Context) -> Result<(), StepError>;
    /// Named counters for reports (e.g. neighbour-grid rebuilds).
    fn counter(&self, _name: &str) -> Option<u64> {
        None
    }
    /// For a stage between the velocity and the position update: the disks
    /// whose velocity it replaces, if it can tell in advance (then the plan
    /// fuses the two updates and corrects those disks' positions after it).
    fn replaces_velocities(&self) -> Option<&[u32]> {
        None
    }
    /// For a stage between the gather and the update: the disks whose
    /// forces it adds to, if only theirs and reading only their own state
    /// (then the plan fuses the gather and the update and redoes those
    /// disks' update after it, `LoadRedo`).
    fn adds_forces_to(&self) -> Option<&[u32]> {
        None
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
        }
    }
    pub fn push(&mut self, s: impl Stage + 'static) {
        self.push_boxed(Box::new(s));
    }
    pub fn push_boxed(&mut self, s: Box<dyn Stage>) {
        self.stages.push(s);
        self.timers.push(Duration::ZERO);
    }
    pub fn step(&mut self, w: &mut World, ctx: &mut Context) -> Result<(), StepError> {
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
        self.stages.iter_mut().for_each(|s| s.reset_parts());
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

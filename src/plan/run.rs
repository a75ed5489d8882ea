//! Running a compiled scene: the static stage (if declared), the dynamic
//! stage, outputs and the summary.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::callbacks::CallbackBuilder;
use super::compile::{compile, Compiled};
use super::{checkpoint, Context, StepError};
use crate::diag::Diag;
use crate::io::h5::{Attr, ParamAttr};
use crate::io::interrupt;
use crate::io::record::Recorder;
use crate::io::{commit, summary};
use crate::model::World;
use crate::scene::Scene;

#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Output folder; `None` keeps everything in memory.
    pub out: Option<PathBuf>,
    pub quiet: bool,
    /// `--checkpoint-every`: wall time between checkpoints (with `out`).
    pub checkpoint_wall: Option<std::time::Duration>,
    /// Share the model out over the job's ranks (`demwave run` and
    /// `resume` under `mpirun`); the runs made inside others (a pack's
    /// wave speeds measured, a study's) run as one process on each rank.
    pub ranks: bool,
}

#[derive(Debug)]
pub enum RunError {
    /// Bad input found while building (exit 2).
    Input(Diag),
    /// The run blew up or could not write its output (exit 3).
    Failed(String),
    /// A script callback failed (exit 2); the message has the script's line.
    Script(String),
    /// SIGINT or SIGTERM stopped the run at the end of a step (exit 130):
    /// what was recorded is written, marked incomplete; the message says
    /// where it stopped and where the files are.
    Interrupted(String),
}

pub struct Outcome {
    pub recorder: Recorder,
    pub world: World,
    pub summary: serde_json::Value,
    pub out: Option<PathBuf>,
}

pub fn default_out_dir(scene: &Scene) -> PathBuf {
    Path::new("out").join(scene.stem())
}

pub(super) fn attrs(scene: &Scene, c: &Compiled, steps: u64, t_end: f64) -> Vec<(String, Attr)> {
    vec![
        ("scene".into(), Attr::Text(scene.text.clone())),
        ("scene_path".into(), Attr::Text(scene.path.clone())),
        ("dt".into(), Attr::Number(c.dt)),
        ("steps".into(), Attr::Integer(steps as i64)),
        ("t_end".into(), Attr::Number(t_end)),
        ("demwave_version".into(), Attr::Text(env!("CARGO_PKG_VERSION").to_string())),
    ]
}

/// The params as `/params` holds them: numbers in SI with their unit, text as text.
pub(super) fn param_attrs(scene: &Scene) -> Vec<ParamAttr> {
    scene
        .params
        .iter()
        .enumerate()
        .map(|(k, (name, v))| ParamAttr {
            name: name.clone(),
            value: match v {
                crate::scene::ParamValue::Number(x) => Attr::Number(*x),
                crate::scene::ParamValue::Text(t) => Attr::Text(t.clone()),
            },
            unit: scene.param_units.get(k).cloned().unwrap_or_default(),
        })
        .collect()
}

/// The static stage (if declared): `statics::settle` on the compiled model.
pub fn run_static(c: &mut Compiled) -> Result<(u64, f64), StepError> {
    match c.statics.as_mut() {
        None => Ok((0, 0.0)),
        Some(st) => super::statics::settle(&mut c.world, st, &mut c.plan, c.reaction_slot),
    }
}

/// Compiles and runs `scene`, its callbacks built by `callbacks`
/// (`demwave::run` passes the scripting layer's).
pub fn run(scene: &Scene, opts: &RunOptions, callbacks: &dyn CallbackBuilder) -> Result<Outcome, RunError> {
    let mut c = compile(scene, callbacks).map_err(RunError::Input)?;
    run_compiled(scene, &mut c, opts)
}

pub fn new_recorder(c: &Compiled) -> Recorder {
    let every_min = c.monitors.iter().map(|m| m.every).min().unwrap_or(1);
    let mut r = Recorder::new(c.monitors.clone(), (c.steps / every_min + 2) as usize);
    let packs: Vec<usize> = c.packs.iter().map(|p| p.disks).collect();
    r.snapshots = c.snapshot.clone().map(|s| crate::io::snapshot::SnapshotWriter::new(s, packs));
    r
}

/// The static stage (if declared), then the callbacks due at start.
pub fn start(c: &mut Compiled) -> Result<(u64, f64), StepError> {
    let r = run_static(c)?;
    let mut ctx = Context::new(None);
    for s in c.plan.at_start.iter_mut() {
        s.apply(&mut c.world, &mut ctx)?;
    }
    Ok(r)
}

/// Runs a compiled scene; the outcome takes the final world (`c.world` is left empty).
pub fn run_compiled(scene: &Scene, c: &mut Compiled, opts: &RunOptions) -> Result<Outcome, RunError> {
    let start_time = Instant::now();
    // On ranks: every rank builds and settles the model; rank 0 alone
    // writes (`ranks`).
    let root = !opts.ranks || crate::comm::is_root();
    if let Some(why) = super::ranks::refused(scene, c, opts) {
        return Err(RunError::Input(Diag::bare(why)));
    }
    let fingerprint = checkpoint::fingerprint(c);
    let (static_steps, static_ratio) = start(c).map_err(failed)?;
    let mut recorder = new_recorder(c);
    if let Some(dir) = opts.out.as_ref().filter(|_| root) {
        std::fs::create_dir_all(dir).map_err(|e| RunError::Failed(format!("cannot create {}: {e}", dir.display())))?;
        for stale in ["histories.csv", "result.h5", "summary.json", "snapshots.pvd", checkpoint::FILE] {
            let _ = std::fs::remove_file(dir.join(stale));
        }
        // An earlier run's snapshots would mix with this one's.
        let _ = std::fs::remove_dir_all(dir.join("snapshots"));
        recorder.open_files(dir, &attrs(scene, c, c.steps, scene.run.duration), &param_attrs(scene)).map_err(RunError::Failed)?;
    }
    if !c.monitors.is_empty() && root {
        recorder.record_initial(&c.world).map_err(failed)?;
    }
    recorder.snapshot(&c.world, c.world.t).map_err(failed)?;
    let wall_every = opts.checkpoint_wall.map(|d| d.as_secs_f64()).unwrap_or(0.0);
    let begun = checkpoint::RunStart { fingerprint, static_steps, static_ratio, wall_every };
    go(scene, c, recorder, opts, begun, start_time)
}

/// Goes on with the run whose checkpoint is in `dir`: builds its scene
/// again (from the checkpoint's text and `--set` values), reads the state
/// into it and runs to the end, writing into `dir` as the run would have.
/// `compile` is the one the run used (`demwave::compile`: measured speeds
/// resolved, the scripting layer's callbacks). Returns the scene too, for
/// the caller's messages.
pub fn resume(dir: &Path, opts: &RunOptions, compile: &dyn Fn(&Scene) -> Result<Compiled, Diag>) -> Result<(Scene, Outcome), RunError> {
    let start_time = Instant::now();
    let refused = |m: String| RunError::Input(Diag::bare(format!("cannot resume: {m}")));
    let cp = checkpoint::read(dir).map_err(refused)?;
    let location = cp.scene_location();
    let mut scene = crate::lang::check(&location.to_string_lossy(), &cp.scene_text, &cp.overrides, crate::boundary::READERS)
        .map_err(|d| refused(format!("the checkpoint's scene no longer checks: {}", d.render(&cp.scene_path, &cp.scene_text))))?;
    // As the run named it (its outputs say so).
    scene.path = cp.scene_path.clone();
    scene.limits = cp.limits;
    let mut c = compile(&scene)
        .map_err(|d| refused(format!("the checkpoint's scene no longer builds: {}", crate::lang::provenance::render(&scene, d))))?;
    let mut recorder = new_recorder(&c);
    if let Some(why) = super::ranks::refused(&scene, &c, opts) {
        return Err(RunError::Input(Diag::bare(why)));
    }
    // On ranks, rank 0 alone puts the partial files back.
    let root = !opts.ranks || crate::comm::is_root();
    cp.restore(&mut c, &mut recorder, root.then_some(dir)).map_err(refused)?;
    if !opts.quiet && root {
        eprintln!("resuming {} at step {} of {} (t = {:.6e} s)", dir.display(), c.world.step, c.steps, c.world.t);
    }
    let mut begun = cp.start.clone();
    if let Some(d) = opts.checkpoint_wall {
        begun.wall_every = d.as_secs_f64();
    }
    let opts = RunOptions { out: Some(dir.to_path_buf()), ..opts.clone() };
    let outcome = go(&scene, &mut c, recorder, &opts, begun, start_time)?;
    Ok((scene, outcome))
}

pub(super) fn failed(e: StepError) -> RunError {
    if e.bad_input {
        RunError::Script(e.message)
    } else {
        RunError::Failed(e.message)
    }
}

/// When the next checkpoint is due: every `sim` of simulated time (the
/// scene's block) and every `wall` of wall time (`--checkpoint-every`).
pub(super) struct CheckpointClock {
    sim: Option<f64>,
    next_sim: f64,
    wall: Option<std::time::Duration>,
    last: Instant,
}

impl CheckpointClock {
    pub(super) fn new(scene: &Scene, begun: &checkpoint::RunStart, t: f64, dt: f64) -> Self {
        let sim = scene.checkpoint_every;
        // The first multiple of the interval after `t` (a resumed run's
        // times are the uninterrupted run's).
        let next_sim = sim.map(|e| ((t + 0.5 * dt) / e).floor() * e + e).unwrap_or(f64::INFINITY);
        let wall = (begun.wall_every > 0.0).then(|| std::time::Duration::from_secs_f64(begun.wall_every));
        CheckpointClock { sim, next_sim, wall, last: Instant::now() }
    }
    pub(super) fn enabled(&self) -> bool {
        self.sim.is_some() || self.wall.is_some()
    }
    pub(super) fn due(&mut self, t: f64, dt: f64) -> bool {
        let mut due = false;
        if let Some(e) = self.sim {
            if t >= self.next_sim - 0.5 * dt {
                due = true;
                self.next_sim += e;
                // A step longer than the interval passes several at once:
                // the next is the first multiple after `t`, found at once
                // (counting them up would take t / e additions, for ever
                // where `e` is lost beside `t`).
                if t >= self.next_sim - 0.5 * dt {
                    self.next_sim = ((t + 0.5 * dt) / e).floor() * e + e;
                }
            }
        }
        if self.wall.is_some_and(|w| self.last.elapsed() >= w) {
            due = true;
        }
        if due {
            self.last = Instant::now();
        }
        due
    }
}

/// The dynamic stage from the world's step to the end, then the outputs.
fn go(
    scene: &Scene,
    c: &mut Compiled,
    recorder: Recorder,
    opts: &RunOptions,
    begun: checkpoint::RunStart,
    start_time: Instant,
) -> Result<Outcome, RunError> {
    let comm = crate::comm::world();
    if opts.ranks && comm.size() > 1 {
        return super::ranks::go(scene, c, recorder, opts, begun, start_time, comm);
    }
    let steps = c.steps;
    let first = c.world.step;
    let mut ctx = Context::new(Some(recorder));
    let mut clock = CheckpointClock::new(scene, &begun, c.world.t, c.dt);
    let checkpoints = opts.out.as_ref().filter(|_| clock.enabled());
    let mut progress = Progress::new(!opts.quiet, std::io::stderr().is_terminal(), steps, first);
    let (mut checkpoint_time, mut checkpoints_written) = (std::time::Duration::ZERO, 0u64);
    let dyn_start = Instant::now();
    let warm = super::keep_warm::KeepWarm::start();
    // A signal stops the run at the end of a step; no step is cut short.
    let mut done = if interrupt::requested() { first } else { steps };
    for s in first..done {
        // Only the last step's records are read (the final world's forces),
        // and a bonds snapshot's.
        ctx.keep_records = s + 1 == steps || ctx.recorder.as_ref().is_some_and(|r| r.needs_records(c.world.t + c.dt, c.dt));
        c.plan.step(&mut c.world, &mut ctx).map_err(failed)?;
        progress.tick(s + 1, c.world.t);
        let stop = interrupt::requested();
        if let Some(dir) = checkpoints {
            // At a stop too: `demwave resume` then goes on from here.
            if (clock.due(c.world.t, c.dt) || stop) && s + 1 < steps {
                let began = Instant::now();
                let recorder = ctx.recorder.as_mut().expect("the run's recorder");
                checkpoint::write(dir, scene, c, recorder, &begun).map_err(RunError::Failed)?;
                checkpoint_time += began.elapsed();
                checkpoints_written += 1;
            }
        }
        if stop {
            done = s + 1;
            break;
        }
    }
    let complete = done == steps;
    ctx.keep_records = true;
    drop(warm);
    progress.done();
    for s in c.plan.at_end.iter_mut() {
        s.apply(&mut c.world, &mut ctx).map_err(failed)?;
    }
    let wall = dyn_start.elapsed().as_secs_f64();
    let mut recorder = ctx.recorder.take().unwrap();
    let mut outputs = recorder.finish(&c.world, &attrs(scene, c, done, c.world.t), complete).map_err(failed)?;
    let facts = summary::RunFacts {
        world: &c.world,
        packs: &c.packs,
        dt: c.dt,
        dt_limit: c.dt_limit,
        dt_bound: c.step.bound,
        steps: done,
        first_step: first,
        complete,
        t_end: c.world.t,
        stage_seconds: {
            // Checkpoints are no stage of the step, but they cost its time.
            let mut st = c.plan.stage_seconds();
            if checkpoints_written > 0 {
                st.push((format!("checkpoints ({checkpoints_written})"), checkpoint_time.as_secs_f64()));
            }
            st
        },
        neighbour_rebuilds: c.plan.counter("rebuilds"),
        static_steps: begun.static_steps,
        static_ratio: begun.static_ratio,
        wall,
        total_wall: start_time.elapsed().as_secs_f64(),
    };
    let summary = summary::summary(scene, &facts, &recorder.peaks());
    if let Some(dir) = &opts.out {
        let target = dir.join("summary.json");
        let partial = commit::write_partial(&target, &serde_json::to_string_pretty(&summary).unwrap()).map_err(RunError::Failed)?;
        outputs.push((partial, target));
        commit::commit_outputs(&outputs).map_err(RunError::Failed)?;
        if complete {
            // Its outputs are whole: nothing is left to resume.
            let _ = std::fs::remove_file(dir.join(checkpoint::FILE));
        }
    }
    c.refresh_forces();
    if !complete {
        return Err(interrupted(c.world.t, done, steps, checkpoints, opts));
    }
    // Moved, not copied: a copy would double the model's memory at the end.
    Ok(Outcome { recorder, world: std::mem::take(&mut c.world), summary, out: opts.out.clone() })
}

/// What a run stopped by a signal at `t` (after step `done` of `steps`)
/// says: where its outputs are, and how to go on.
pub(super) fn interrupted(t: f64, done: u64, steps: u64, checkpoints: Option<&std::path::PathBuf>, opts: &RunOptions) -> RunError {
    let at = format!("t = {t:.6e} s, step {done} of {steps}");
    let resume = match checkpoints {
        Some(dir) => format!("; `demwave resume {}` goes on from there", dir.display()),
        None => String::new(),
    };
    RunError::Interrupted(match &opts.out {
        Some(dir) => format!("interrupted at {at}: what was recorded is in {}, marked \"complete\": false{resume}", dir.display()),
        None => format!("interrupted at {at}"),
    })
}

/// Progress on stderr: a bar redrawn on a terminal; off one (a log, a
/// pipe), a line 2 s in and then every `LINE_EVERY`; nothing with `--quiet`.
pub(super) struct Progress {
    bar: bool,
    lines: bool,
    steps: u64,
    first: u64,
    start: Instant,
    last: Instant,
    drawn: bool,
}

const LINE_EVERY: std::time::Duration = std::time::Duration::from_secs(10);

impl Progress {
    /// `first`: the step the run starts from (a resumed run's rate and
    /// ETA count its own steps).
    pub(super) fn new(show: bool, terminal: bool, steps: u64, first: u64) -> Self {
        let start = Instant::now();
        Progress { bar: show && terminal, lines: show && !terminal, steps, first, start, last: start, drawn: false }
    }
    pub(super) fn tick(&mut self, step: u64, t: f64) {
        if !(self.bar || self.lines) || !step.is_multiple_of(64) {
            return;
        }
        let el = self.start.elapsed().as_secs_f64();
        let frac = step as f64 / self.steps as f64;
        let own = (step - self.first) as f64 / (self.steps - self.first).max(1) as f64;
        let eta = el / own.max(1e-9) - el;
        if self.lines {
            // The first line early (2 s in), then every LINE_EVERY.
            let due = if self.drawn { LINE_EVERY } else { std::time::Duration::from_secs(2) };
            if self.last.elapsed() >= due {
                self.drawn = true;
                self.last = Instant::now();
                eprintln!(
                    "progress: {:5.1} %, t = {t:.4e} s, step {step} of {}, {:.0} steps/s, eta {eta:.0} s",
                    100.0 * frac,
                    self.steps,
                    (step - self.first) as f64 / el
                );
            }
            return;
        }
        // Only runs longer than a second get a bar.
        if el < 1.0 || self.last.elapsed().as_millis() < 200 {
            return;
        }
        self.last = Instant::now();
        let n = (frac * 30.0) as usize;
        eprint!("\r[{}{}] {:5.1}%  t = {:.4e} s  eta {:.0} s ", "#".repeat(n), " ".repeat(30 - n), 100.0 * frac, t, eta);
        self.drawn = true;
    }
    pub(super) fn done(&self) {
        if self.drawn && self.bar {
            eprintln!();
        }
    }
}

//! What a run in one process (`run`) and a run over ranks (`ranks`)
//! share: its options and outcome, the HDF5 attributes, the checkpoint
//! clock, the progress line, the messages of a failure and of a stop.

use std::path::PathBuf;
use std::time::Instant;

use super::checkpoint;
use super::compile::Compiled;
use super::StepError;
use crate::diag::Diag;
use crate::io::h5::{Attr, ParamAttr};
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

pub fn attrs(scene: &Scene, c: &Compiled, steps: u64, t_end: f64) -> Vec<(String, Attr)> {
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
pub fn param_attrs(scene: &Scene) -> Vec<ParamAttr> {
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

pub fn failed(e: StepError) -> RunError {
    if e.bad_input {
        RunError::Script(e.message)
    } else {
        RunError::Failed(e.message)
    }
}

/// When the next checkpoint is due: every `sim` of simulated time (the
/// scene's block) and every `wall` of wall time (`--checkpoint-every`).
pub struct CheckpointClock {
    sim: Option<f64>,
    next_sim: f64,
    wall: Option<std::time::Duration>,
    last: Instant,
}

impl CheckpointClock {
    pub fn new(scene: &Scene, begun: &checkpoint::RunStart, t: f64, dt: f64) -> Self {
        let sim = scene.checkpoint_every;
        // The first multiple of the interval after `t` (a resumed run's
        // times are the uninterrupted run's).
        let next_sim = sim.map(|e| ((t + 0.5 * dt) / e).floor() * e + e).unwrap_or(f64::INFINITY);
        let wall = (begun.wall_every > 0.0).then(|| std::time::Duration::from_secs_f64(begun.wall_every));
        CheckpointClock { sim, next_sim, wall, last: Instant::now() }
    }
    pub fn enabled(&self) -> bool {
        self.sim.is_some() || self.wall.is_some()
    }
    pub fn due(&mut self, t: f64, dt: f64) -> bool {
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

/// What a run stopped by a signal at `t` (after step `done` of `steps`)
/// says: where its outputs are, and how to go on.
pub fn interrupted(t: f64, done: u64, steps: u64, checkpoints: Option<&std::path::PathBuf>, opts: &RunOptions) -> RunError {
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
pub struct Progress {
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
    pub fn new(show: bool, terminal: bool, steps: u64, first: u64) -> Self {
        let start = Instant::now();
        Progress { bar: show && terminal, lines: show && !terminal, steps, first, start, last: start, drawn: false }
    }
    pub fn tick(&mut self, step: u64, t: f64) {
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
    pub fn done(&self) {
        if self.drawn && self.bar {
            eprintln!();
        }
    }
}

/// How a run's dynamic stage ended, for its outputs.
pub struct Ending {
    /// Steps done (the last), the first of this process's, whether all.
    pub done: u64,
    pub first: u64,
    pub complete: bool,
    pub stage_seconds: Vec<(String, f64)>,
    /// Checkpoints written, and their time (no stage of the step, but they cost its time).
    pub checkpoints: (u64, std::time::Duration),
    pub neighbour_rebuilds: u64,
    /// Wall seconds of the dynamic stage.
    pub wall: f64,
}

/// Completes the run's outputs from `world` (the whole model's, as it
/// ends): the recorder's files, the summary (`extra`: a field it adds),
/// all committed together; a complete run's checkpoint removed. Returns
/// the summary.
#[allow(clippy::too_many_arguments)] // the run's parts, each its own
pub fn write_outputs(
    scene: &Scene,
    c: &Compiled,
    world: &World,
    recorder: &mut Recorder,
    e: Ending,
    begun: &checkpoint::RunStart,
    start_time: Instant,
    opts: &RunOptions,
    extra: Option<(&str, serde_json::Value)>,
) -> Result<serde_json::Value, RunError> {
    let mut outputs = recorder.finish(world, &attrs(scene, c, e.done, world.t), e.complete).map_err(failed)?;
    let mut stage_seconds = e.stage_seconds;
    let (written, time) = e.checkpoints;
    if written > 0 {
        stage_seconds.push((format!("checkpoints ({written})"), time.as_secs_f64()));
    }
    let facts = summary::RunFacts {
        world,
        packs: &c.packs,
        dt: c.dt,
        dt_limit: c.dt_limit,
        dt_bound: c.step.bound,
        steps: e.done,
        first_step: e.first,
        complete: e.complete,
        t_end: world.t,
        stage_seconds,
        neighbour_rebuilds: e.neighbour_rebuilds,
        static_steps: begun.static_steps,
        static_ratio: begun.static_ratio,
        wall: e.wall,
        total_wall: start_time.elapsed().as_secs_f64(),
    };
    let mut summary = summary::summary(scene, &facts, &recorder.peaks());
    if let Some((key, value)) = extra {
        summary[key] = value;
    }
    let breakable = world.bonds.strength.is_some();
    if breakable {
        summary["cracks"] = crate::io::cracks::summary(&world.cracks);
    }
    if let Some(dir) = &opts.out {
        if breakable {
            let target = dir.join(crate::io::cracks::FILE);
            let text = crate::io::cracks::table(&world.cracks).map_err(RunError::Failed)?;
            outputs.push((commit::write_partial(&target, &text).map_err(RunError::Failed)?, target));
        }
        let target = dir.join("summary.json");
        let partial = commit::write_partial(&target, &serde_json::to_string_pretty(&summary).unwrap()).map_err(RunError::Failed)?;
        outputs.push((partial, target));
        commit::commit_outputs(&outputs).map_err(RunError::Failed)?;
        if e.complete {
            // Its outputs are whole: nothing is left to resume.
            let _ = std::fs::remove_file(dir.join(checkpoint::FILE));
        }
    }
    Ok(summary)
}

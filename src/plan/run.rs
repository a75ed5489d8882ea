//! Running a compiled scene: the static stage (if declared), the dynamic
//! stage, outputs and the summary.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::callbacks::CallbackBuilder;
use super::compile::{compile, Compiled};
use super::run_parts::{attrs, failed, interrupted, param_attrs, write_outputs, CheckpointClock, Ending, Progress};
pub use super::run_parts::{Outcome, RunError, RunOptions};
use super::{checkpoint, Context, StepError};
use crate::diag::Diag;
use crate::io::interrupt;
use crate::io::record::Recorder;
use crate::scene::Scene;

pub fn default_out_dir(scene: &Scene) -> PathBuf {
    Path::new("out").join(scene.stem())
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
    super::budget::open_books(&mut c.world);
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
        for stale in [
            "histories.csv",
            "result.h5",
            "summary.json",
            "snapshots.pvd",
            "bonds.pvd",
            "cracks.pvd",
            crate::io::cracks::FILE,
            checkpoint::FILE,
        ] {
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
    let ending = Ending {
        done,
        first,
        complete,
        stage_seconds: c.plan.stage_seconds(),
        checkpoints: (checkpoints_written, checkpoint_time),
        neighbour_rebuilds: c.plan.counter("rebuilds"),
        wall,
    };
    let summary = write_outputs(scene, c, &c.world, &mut recorder, ending, &begun, start_time, opts, None)?;
    c.refresh_forces();
    if !complete {
        return Err(interrupted(c.world.t, done, steps, checkpoints, opts));
    }
    // Moved, not copied: a copy would double the model's memory at the end.
    Ok(Outcome { recorder, world: std::mem::take(&mut c.world), summary, out: opts.out.clone() })
}

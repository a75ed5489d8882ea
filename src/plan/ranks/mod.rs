//! One model over many ranks (MPI): each rank steps its share of the
//! model (`share`), cut into slabs (`split`), with ghost copies of its
//! neighbours' disks refreshed every step. Every disk's forces are summed
//! as in one process: a contact across a seam is computed on both sides,
//! from the same inputs, and each rank keeps only its own disks' sums; the
//! contact list on each rank is in one process's order (its disks are in
//! ascending global index). Rank 0 records the monitors and writes every
//! output, the files one process writes.

pub mod share;
pub mod split;

use std::io::IsTerminal;
use std::time::Instant;

use super::checkpoint::RunStart;
use super::compile::Compiled;
use super::engines::NeighbourUpdate;
use super::run_parts::{failed, interrupted, write_outputs, CheckpointClock, Ending, Outcome, Progress, RunError, RunOptions};
use super::Context;
use crate::comm::Comm;
use crate::diag::Diag;
use crate::io::interrupt;
use crate::io::record::{Recorder, Target};
use crate::scene::Scene;
use share::Share;

/// Why a compiled scene cannot run on the ranks it was started on (None:
/// it can, or there is one).
pub fn refused(scene: &Scene, c: &Compiled, opts: &RunOptions) -> Option<String> {
    if !opts.ranks || crate::comm::world().size() < 2 {
        return None;
    }
    let why = if scene.snapshot.as_ref().is_some_and(|s| s.bonds) {
        "snapshots of the bonds"
    } else if !c.plan.at_start.is_empty() || !c.plan.at_end.is_empty() {
        "script callbacks at the start or end"
    } else if c.monitors.iter().any(|m| matches!(m.target, Target::Global)) {
        "a monitor of the whole model's energy"
    } else {
        // A stage without a twin says so when the model is shared out.
        return None;
    };
    Some(format!("this scene has {why}, which does not run on more than one rank yet: run it as one process (docs/parallel.md)"))
}

/// For `demwave plan`: how the model splits over `ranks` (the disks each
/// owns, the ghosts it holds, and the numbers its neighbours send it each
/// step).
pub fn split_report(c: &Compiled, ranks: usize) -> String {
    let split = split::Split::new(&c.world.disks, c.world.period.as_ref(), ranks);
    let margin = share::ghost_margin(&c.world, skin(c));
    let (at, owner) = split.deal(&c.world.disks);
    let mut out = format!(
        "on {ranks} ranks: {}; a ghost is a disk within {margin:.4} m of the slab (2 r_max + skin) or bonded to one it owns\n",
        split.describe()
    );
    for r in 0..ranks {
        let (held, bonds) = share::holds(&split, &c.world, margin, &at, &owner, r);
        let own = owner.iter().filter(|&&o| o == r).count();
        let ghosts = held.iter().filter(|&&h| h).count() - own;
        out += &format!("  rank {r}: {own} disks, {ghosts} ghosts ({} numbers in each step), {} bonds\n", 5 * ghosts, bonds.len());
    }
    out
}

fn skin(c: &Compiled) -> f64 {
    c.plan.stages.iter().find_map(|s| (s.as_ref() as &dyn std::any::Any).downcast_ref::<NeighbourUpdate>()).map_or(0.0, |n| n.grid.skin)
}

/// The global indices of the disks the monitors read, ascending.
fn monitor_disks(c: &Compiled) -> Vec<u32> {
    let mut v: Vec<u32> = c
        .monitors
        .iter()
        .flat_map(|m| match &m.target {
            Target::Disk(k) => vec![*k as u32],
            Target::Group(g) => g.clone(),
            _ => Vec::new(),
        })
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// The dynamic stage on the ranks of `comm` (more than one) from the
/// world's step to the end, then the outputs (rank 0's): as
/// `run::go` in one process, `recorder` rank 0's.
pub fn go(
    scene: &Scene,
    c: &mut Compiled,
    recorder: Recorder,
    opts: &RunOptions,
    begun: RunStart,
    start_time: Instant,
    comm: &'static dyn Comm,
) -> Result<Outcome, RunError> {
    let root = comm.rank() == 0;
    // The other ranks follow the snapshots' times (to send rank 0 their disks then).
    let mut recorder = recorder;
    let mut snapshot_times = if root { None } else { recorder.snapshots.take() };
    let mut recorder = root.then_some(recorder);

    let watched = monitor_disks(c);
    let skin = skin(c);
    let template = std::mem::take(&mut c.plan);
    let store = std::mem::take(&mut c.world);
    let mut share = Share::new(comm, store, template, skin, watched).map_err(|m| RunError::Input(Diag::bare(m)))?;

    let steps = c.steps;
    let first = share.world.step;
    let mut clock = CheckpointClock::new(scene, &begun, share.world.t, c.dt);
    let checkpoints = opts.out.as_ref().filter(|_| clock.enabled());
    let (mut checkpoint_time, mut checkpoints_written) = (std::time::Duration::ZERO, 0u64);
    let mut progress = Progress::new(root && !opts.quiet, std::io::stderr().is_terminal(), steps, first);
    let mut ctx = Context::new(None);
    let dyn_start = Instant::now();
    let mut done = steps;
    let mut rebuild = false;
    let mut unrecorded = None;
    let mut stop = interrupt::requested();
    for s in first..steps {
        if stop {
            done = s;
            break;
        }
        if rebuild {
            share.rebuild().map_err(|m| RunError::Failed(format!("rank {}: {m}", comm.rank())))?;
        }
        ctx.keep_records = s + 1 == steps;
        let t_before = share.world.t;
        // Rank 0's failure to record the last step ends every rank here.
        let own_error = share.step(&mut ctx).err().or(unrecorded.take());
        // Rank 0's clock says when a checkpoint is due (the ranks' wall clocks differ).
        let due = root && checkpoints.is_some() && clock.due(share.world.t, c.dt);
        let status = share
            .end_step(&[own_error.is_some() as u8 as f64, interrupt::requested() as u8 as f64, share.moved2(), due as u8 as f64], true);
        if status[0] > 0.0 {
            return Err(first_error(comm, own_error));
        }
        // Rank 0 records what the exchange brought.
        if let Some(r) = recorder.as_mut() {
            share.store.t = t_before;
            share.store.step = s;
            unrecorded = r.record(&share.store).err();
        }
        // A snapshot due at the step's end: every rank's disks to rank 0, which writes it.
        let t = share.world.t;
        let due_snapshot = match (&recorder, &snapshot_times) {
            (Some(r), _) => r.snapshots.as_ref().is_some_and(|w| w.due(t, c.dt)),
            (None, Some(w)) => w.due(t, c.dt),
            _ => false,
        };
        if due_snapshot {
            share.gather_store(false);
            match (recorder.as_mut(), snapshot_times.as_mut()) {
                (Some(r), _) if unrecorded.is_none() => unrecorded = r.snapshot(&share.store, t).err(),
                // Counted only: it has no folder to write to.
                (None, Some(w)) => w.write(&share.store, t, &[]).map(|_| ()).unwrap_or(()),
                _ => {}
            }
        }
        rebuild = share.rebuild_due(status[2]);
        stop = status[1] > 0.0;
        progress.tick(s + 1, share.world.t);
        if let Some(dir) = checkpoints {
            // At a stop too: `demwave resume` then goes on from here.
            if (status[3] > 0.0 || stop) && s + 1 < steps {
                let began = Instant::now();
                let written = share.write_checkpoint(dir, scene, c, recorder.as_mut(), &begun);
                if comm.max(&[written.is_err() as u8 as f64])[0] > 0.0 {
                    return Err(RunError::Failed(written.err().unwrap_or_else(|| "rank 0 could not write a checkpoint".into())));
                }
                checkpoint_time += began.elapsed();
                checkpoints_written += 1;
            }
        }
        if stop && s + 1 < steps {
            done = s + 1;
            break;
        }
    }
    if comm.max(&[unrecorded.is_some() as u8 as f64])[0] > 0.0 {
        return Err(first_error(comm, unrecorded));
    }
    let complete = done == steps;
    progress.done();
    // Each rank's own disks' forces, where the step leaves them unwritten.
    super::compile::refresh_forces(&share.plan, &mut share.world);
    // Rank 0 alone writes: the others send it theirs and are done.
    share.gather_store(false);
    let wall = dyn_start.elapsed().as_secs_f64();
    let per_rank = rank_facts(&share, done - first);
    let Some(mut recorder) = recorder else {
        if !complete {
            return Err(interrupted(share.world.t, done, steps, checkpoints, opts));
        }
        return Ok(Outcome {
            recorder: Recorder::new(Vec::new(), 0),
            world: Default::default(),
            summary: serde_json::Value::Null,
            out: None,
        });
    };
    let world = std::mem::take(&mut share.store);
    let ending = Ending {
        done,
        first,
        complete,
        stage_seconds: share.plan.stage_seconds(),
        checkpoints: (checkpoints_written, checkpoint_time),
        neighbour_rebuilds: share.rebuilds,
        wall,
    };
    let summary = write_outputs(scene, c, &world, &mut recorder, ending, &begun, start_time, opts, Some(("ranks", per_rank)))?;
    if !complete {
        return Err(interrupted(world.t, done, steps, checkpoints, opts));
    }
    Ok(Outcome { recorder, world, summary, out: opts.out.clone() })
}

/// The message one process would give, on every rank (rank 0 prints
/// it): of blow-ups, the first non-finite disk's, else the fastest's (by
/// global index among equals); else the first failing rank's.
fn first_error(comm: &dyn Comm, own: Option<crate::model::StepError>) -> RunError {
    // [failed, blow-up, non-finite, speed, index], then the message's bytes.
    let mut mine = vec![0.0; 5];
    if let Some(e) = &own {
        mine[0] = 1.0;
        if let Some((speed, k)) = e.worst {
            mine[1..5].copy_from_slice(&[1.0, (!speed.is_finite()) as u8 as f64, if speed.is_finite() { speed } else { 0.0 }, k as f64]);
        }
        mine.extend(e.message.bytes().map(f64::from));
    }
    let all = comm.all_gather(&mine);
    let failing = all.iter().enumerate().filter(|(_, m)| m[0] > 0.0);
    // One process names the first non-finite disk, else the fastest.
    let rank_of = |(r, m): (usize, &Vec<f64>)| (m[1] == 0.0, m[2] == 0.0, -m[3], m[4], r);
    let pick = failing.min_by(|a, b| rank_of(*a).partial_cmp(&rank_of(*b)).unwrap_or(std::cmp::Ordering::Equal));
    let message = match pick {
        Some((_, m)) => String::from_utf8_lossy(&m[5..].iter().map(|&b| b as u8).collect::<Vec<u8>>()).into_owned(),
        None => String::from("a rank failed"),
    };
    let bad_input = own.is_some_and(|e| e.bad_input);
    failed(crate::model::StepError { message, bad_input, worst: None })
}

/// Per rank: disks owned and ghosts, bytes sent and time exchanging per step.
fn rank_facts(share: &Share, steps: u64) -> serde_json::Value {
    let (own, ghosts) = share.counts();
    let per_step = steps.max(1) as f64;
    let mine = [own as f64, ghosts as f64, share.bytes_sent as f64 / per_step, share.wait.as_secs_f64() / per_step, share.received as f64];
    let peak = crate::io::memory::peak_rss().unwrap_or(0) as f64;
    let mine = [&mine[..], &[peak]].concat();
    let all = share.comm.all_gather(&mine);
    let col = |k: usize| all.iter().map(|m| m[k]).collect::<Vec<f64>>();
    serde_json::json!({
        "count": share.comm.size(),
        "split": share.split.describe(),
        "disks": col(0),
        "ghost_disks": col(1),
        "bytes_sent_per_step": col(2),
        "exchange_seconds_per_step": col(3),
        "disks_received": col(4),
        "peak_rss_bytes": col(5),
    })
}

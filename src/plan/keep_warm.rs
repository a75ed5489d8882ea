//! Keeps the pool's other workers polling for the step's parallel passes
//! while a run's step loop goes on, instead of letting them fall asleep
//! between passes.
//!
//! Why: rayon puts an idle worker to sleep after about 32 rounds of looking
//! for work (tens of microseconds), and waking it again costs a futex call
//! and, on a virtual machine, the host's rescheduling of a halted vCPU. A
//! step has a few passes and some serial stages between them, so a worker
//! slept and woke about once a step on the 10k-disk lattice (4 400 context
//! switches in 10 000 steps) and four times a step on the 160k one, each
//! wake-up costing more than a small model's pass gains by being split.
//!
//! A worker kept warm runs a loop that takes pending pool work
//! (`rayon::yield_now`) until the guard is dropped, so it picks up a pass's
//! stolen half within a fraction of a microsecond. The work each worker does
//! is what it would have stolen anyway: results do not depend on it.
//!
//! The loop must run at the bottom of its worker's stack, never inside a
//! job: a worker waiting in a job's join takes pending work, a loop among
//! it, and the job could then not end before the loop, nor the loop before
//! the run that waits for the job (a deadlock `demwave bench` met with
//! guards started back to back). So `start` waits until every loop runs
//! (before the run's first pass, when nothing else is in the pool), and
//! `drop` until they have all ended; a loop that starts after its guard
//! stopped returns at once, wherever it is.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How many workers are in the polling loop now (for the tests).
static SPINNING: AtomicUsize = AtomicUsize::new(0);

/// What a guard and its loops share.
#[derive(Default)]
struct Loops {
    stop: AtomicBool,
    started: AtomicUsize,
    ended: AtomicUsize,
}

/// While alive, the pool's other workers poll for work instead of sleeping.
/// Made only on a pool worker of a pool with more than one thread (a run
/// started from a thread outside any pool gets none), and not when the
/// environment sets `DEMWAVE_NO_KEEP_WARM`.
pub struct KeepWarm {
    loops: Option<Arc<Loops>>,
}

/// How long `start` waits for the other workers to take up their loops
/// (they are idle, so microseconds) before it goes on without them.
const TAKE_UP: Duration = Duration::from_millis(50);

impl KeepWarm {
    pub fn start() -> Self {
        let here = match rayon::current_thread_index() {
            Some(i) if rayon::current_num_threads() > 1 => i,
            _ => return KeepWarm { loops: None },
        };
        // For a machine shared with other work, where a polling core is
        // worth more to the others than the wake-ups cost this run.
        if std::env::var_os("DEMWAVE_NO_KEEP_WARM").is_some() {
            return KeepWarm { loops: None };
        }
        let others = rayon::current_num_threads() - 1;
        let loops = Arc::new(Loops::default());
        let shared = loops.clone();
        rayon::spawn_broadcast(move |ctx| {
            // The calling worker's own copy runs when it next looks for work:
            // it has the step to run, and returns at once.
            if ctx.index() == here || shared.stop.load(Ordering::Acquire) {
                return;
            }
            shared.started.fetch_add(1, Ordering::AcqRel);
            poll_until(&shared.stop);
            shared.ended.fetch_add(1, Ordering::AcqRel);
        });
        let since = Instant::now();
        while loops.started.load(Ordering::Acquire) < others {
            if since.elapsed() > TAKE_UP {
                // Whichever loop has not started by now returns when it does.
                loops.stop.store(true, Ordering::Release);
                break;
            }
            std::thread::yield_now();
        }
        KeepWarm { loops: Some(loops) }
    }
}

/// Takes pending pool work until `stop`.
fn poll_until(stop: &AtomicBool) {
    SPINNING.fetch_add(1, Ordering::Relaxed);
    let mut idle = 0u32;
    while !stop.load(Ordering::Acquire) {
        if rayon::yield_now() == Some(rayon::Yield::Executed) {
            idle = 0;
            continue;
        }
        // A few pauses between polls, so that polling does not keep pulling
        // the owner's deque out of its cache; now and then the core is
        // offered to the OS, for other processes (a test suite's) when there
        // are more than cores. With nothing else to run it comes straight
        // back.
        idle += 1;
        if idle.is_multiple_of(64) {
            std::thread::yield_now();
        } else {
            for _ in 0..8 {
                std::hint::spin_loop();
            }
        }
    }
    SPINNING.fetch_sub(1, Ordering::Relaxed);
}

/// Workers polling now, of every pool.
pub fn spinning() -> usize {
    SPINNING.load(Ordering::Relaxed)
}

impl Drop for KeepWarm {
    fn drop(&mut self) {
        let Some(loops) = &self.loops else { return };
        loops.stop.store(true, Ordering::Release);
        // Every loop that started is at the bottom of its worker's stack with
        // no work left in the pool: it ends within a poll.
        let started = loops.started.load(Ordering::Acquire);
        while loops.ended.load(Ordering::Acquire) < started {
            std::hint::spin_loop();
        }
    }
}

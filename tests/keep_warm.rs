//! The guard that keeps the pool's other workers polling during a run's
//! step loop: it starts one polling loop per other worker, only on a pool
//! worker of a pool of more than one thread, and the loops end when it is
//! dropped. (That the histories are the same with it is the bit-identity
//! tests' part: they run their two-thread case on a pool worker.)

// For its own, empty speeds cache (tests/common/mod.rs).
mod common;

use std::time::{Duration, Instant};

use demwave::plan::keep_warm::{spinning, KeepWarm};

/// The tests count every pool's polling loops: one test at a time.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn wait_for(n: usize) -> bool {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(10) {
        if spinning() == n {
            return true;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    false
}

#[test]
fn the_guard_keeps_the_other_worker_polling_and_lets_it_go() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    // Outside any pool, and on a one-thread pool: nothing to keep warm.
    drop(KeepWarm::start());
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    one.install(|| drop(KeepWarm::start()));
    assert_eq!(spinning(), 0);

    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    two.install(|| {
        let warm = KeepWarm::start();
        assert!(wait_for(1), "the other worker is not polling: {} loops", spinning());
        // While it polls, the pool's parallel passes still run on both.
        let sum: u64 = rayon::iter::ParallelIterator::sum(rayon::iter::IntoParallelIterator::into_par_iter(0..1_000_000u64));
        assert_eq!(sum, 999_999 * 1_000_000 / 2);
        drop(warm);
        assert!(wait_for(0), "the polling loop did not end: {} loops", spinning());
    });
}

/// Guards started back to back around passes with nested joins (as the
/// bench's interleaved segments and the static stage before a run do): a
/// polling loop taken up inside a job's join would never end, and the
/// pass waiting for that job neither. Each guard must see its loops start
/// at the bottom of the worker's stack and end before the next.
#[test]
fn guards_back_to_back_never_deadlock() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    use rayon::prelude::*;
    let (done, finished) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        pool.install(|| {
            let mut v = vec![1.0f64; 4096];
            for _ in 0..100_000 {
                let warm = KeepWarm::start();
                v.par_chunks_mut(256).for_each(|c| c.iter_mut().for_each(|x| *x = (*x * 1.000001).sqrt()));
                drop(warm);
            }
        });
        done.send(()).unwrap();
    });
    assert!(finished.recv_timeout(Duration::from_secs(120)).is_ok(), "back-to-back guards deadlocked");
}

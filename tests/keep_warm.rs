//! The guard that keeps the pool's other workers polling during a run's
//! step loop: it starts one polling loop per other worker, only on a pool
//! worker of a pool of more than one thread, and the loops end when it is
//! dropped. (That the histories are the same with it is the bit-identity
//! tests' part: they run their two-thread case on a pool worker.)

use std::time::{Duration, Instant};

use demwave::plan::keep_warm::{spinning, KeepWarm};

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

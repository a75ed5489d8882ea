//! Honest interruption: SIGINT and SIGTERM set a flag that the run loop
//! reads at the end of each step (one relaxed atomic load), instead of
//! killing the process mid-write. The run then flushes what it recorded
//! and finishes its files marked as interrupted; the REPL stops the
//! running advance and returns to its prompt.
//!
//! The flag is the process's, as signals are: under MPI each rank would
//! catch its own and agree on the step to stop at.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
/// A signal also stops a running script (the REPL's commands); in a run a
/// callback finishes its call and the step loop stops.
static STOPS_SCRIPTS: AtomicBool = AtomicBool::new(false);

/// Lets a signal stop a running script too.
pub fn stop_scripts_too() {
    STOPS_SCRIPTS.store(true, Ordering::Relaxed);
}

/// A signal arrived and scripts are to stop on one (then it is handled).
#[inline]
pub fn take_for_script() -> bool {
    if STOPS_SCRIPTS.load(Ordering::Relaxed) && requested() {
        clear();
        true
    } else {
        false
    }
}

/// Catches SIGINT and SIGTERM from now on (once per process; later calls
/// do nothing). Without it a signal ends the process as usual.
pub fn catch_signals() -> Result<(), String> {
    if FLAG.get().is_some() {
        return Ok(());
    }
    let flag = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, Arc::clone(&flag)).map_err(|e| format!("cannot catch signal {signal}: {e}"))?;
    }
    let _ = FLAG.set(flag);
    Ok(())
}

/// A signal arrived since the last [`clear`] (false when signals are not caught).
#[inline]
pub fn requested() -> bool {
    FLAG.get().is_some_and(|f| f.load(Ordering::Relaxed))
}

/// Forgets a handled signal (the REPL, back at its prompt).
pub fn clear() {
    if let Some(f) = FLAG.get() {
        f.store(false, Ordering::Relaxed);
    }
}

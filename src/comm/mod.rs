//! How ranks talk: the [`Comm`] trait, one process's [`Serial`], and MPI's
//! (`mpi.rs`, behind the `mpi` feature). The model's layers name only the
//! trait; which one a run has is chosen once, in `main` ([`set_world`]).
//!
//! Every operation is collective: each rank calls it at the same point of
//! the run, in the same order. Sums are never reduced here (a float sum
//! reduced across ranks depends on their count): ranks send their terms
//! and whoever sums does so in one process's order.

use std::sync::OnceLock;

#[cfg(feature = "mpi")]
pub mod mpi;

pub trait Comm: Send + Sync {
    fn rank(&self) -> usize;
    fn size(&self) -> usize;
    /// `sends[r]` to rank `r` (the rank's own too); returns what each rank sent this one.
    fn exchange(&self, sends: &[Vec<f64>]) -> Vec<Vec<f64>>;
    /// As [`Comm::exchange`] when each rank knows how many numbers each
    /// other sends it (`counts[r]`): one collective, no counts to trade.
    fn exchange_known(&self, sends: &[Vec<f64>], _counts: &[usize]) -> Vec<Vec<f64>> {
        self.exchange(sends)
    }
    /// The largest of every rank's `v`, element by element.
    fn max(&self, v: &[f64]) -> Vec<f64>;
    /// Every rank's `v`, in rank order, on every rank.
    fn all_gather(&self, v: &[f64]) -> Vec<Vec<f64>> {
        let sends: Vec<Vec<f64>> = (0..self.size()).map(|_| v.to_vec()).collect();
        self.exchange(&sends)
    }
    /// Every rank's `v` at rank 0 (empty elsewhere).
    fn gather(&self, v: &[f64]) -> Vec<Vec<f64>> {
        let sends: Vec<Vec<f64>> = (0..self.size()).map(|r| if r == 0 { v.to_vec() } else { Vec::new() }).collect();
        let got = self.exchange(&sends);
        if self.rank() == 0 {
            got
        } else {
            Vec::new()
        }
    }
}

/// One process: rank 0 of 1.
pub struct Serial;

impl Comm for Serial {
    fn rank(&self) -> usize {
        0
    }
    fn size(&self) -> usize {
        1
    }
    fn exchange(&self, sends: &[Vec<f64>]) -> Vec<Vec<f64>> {
        sends.to_vec()
    }
    fn max(&self, v: &[f64]) -> Vec<f64> {
        v.to_vec()
    }
}

static WORLD: OnceLock<Box<dyn Comm>> = OnceLock::new();

/// Sets the run's ranks (once, before anything asks; later calls are ignored).
pub fn set_world(c: Box<dyn Comm>) {
    let _ = WORLD.set(c);
}

/// The run's ranks: one process unless `main` set MPI's.
pub fn world() -> &'static dyn Comm {
    WORLD.get_or_init(|| Box::new(Serial)).as_ref()
}

/// Whether this process is the one that prints and writes (rank 0).
pub fn is_root() -> bool {
    world().rank() == 0
}

/// Integers through the f64 messages: exact below 2^53, which every count
/// and index here is.
pub fn to_f64(v: usize) -> f64 {
    v as f64
}
pub fn from_f64(v: f64) -> usize {
    v as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_process_exchanges_with_itself() {
        let s = Serial;
        assert_eq!(s.exchange(&[vec![1.0, 2.0]]), vec![vec![1.0, 2.0]]);
        assert_eq!(s.max(&[3.0, -1.0]), vec![3.0, -1.0]);
        assert_eq!(s.gather(&[5.0]), vec![vec![5.0]]);
        assert_eq!(from_f64(to_f64(123_456_789)), 123_456_789);
    }
}

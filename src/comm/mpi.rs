//! The ranks of an MPI job (rsmpi over the system's MPI).

use mpi::datatype::{Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;

use super::Comm;

pub struct Mpi {
    world: SimpleCommunicator,
}

// SAFETY: MPI is initialised with `Serialized`: any thread may call it,
// one at a time. Every call comes from the run's loop, one thread (a
// worker of the pool, `main`'s `on_worker`), never from parallel passes.
unsafe impl Send for Mpi {}
unsafe impl Sync for Mpi {}

/// Starts MPI when the process was launched by `mpirun`/`srun` (an MPI
/// launcher sets the environment this checks); the universe must live
/// until the end of `main` (dropping it finalises MPI).
pub fn start() -> Option<mpi::environment::Universe> {
    let launched = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS", "SLURM_STEP_NUM_TASKS"]
        .iter()
        .any(|v| std::env::var_os(v).is_some());
    if !launched {
        return None;
    }
    let (universe, _threading) = mpi::initialize_with_threading(mpi::Threading::Serialized)?;
    let world = universe.world();
    super::set_world(Box::new(Mpi { world }));
    Some(universe)
}

fn offsets(counts: &[Count]) -> Vec<Count> {
    counts
        .iter()
        .scan(0, |acc, &c| {
            let at = *acc;
            *acc += c;
            Some(at)
        })
        .collect()
}

impl Comm for Mpi {
    fn rank(&self) -> usize {
        self.world.rank() as usize
    }
    fn size(&self) -> usize {
        self.world.size() as usize
    }
    fn exchange(&self, sends: &[Vec<f64>]) -> Vec<Vec<f64>> {
        // The counts first, then the numbers.
        let send_counts: Vec<Count> = sends.iter().map(|s| s.len() as Count).collect();
        let mut recv_counts = vec![0 as Count; self.size()];
        self.world.all_to_all_into(&send_counts[..], &mut recv_counts[..]);
        let counts: Vec<usize> = recv_counts.iter().map(|&c| c as usize).collect();
        self.exchange_known(sends, &counts)
    }
    fn exchange_known(&self, sends: &[Vec<f64>], counts: &[usize]) -> Vec<Vec<f64>> {
        let send_counts: Vec<Count> = sends.iter().map(|s| s.len() as Count).collect();
        let recv_counts: Vec<Count> = counts.iter().map(|&c| c as Count).collect();
        let flat: Vec<f64> = sends.concat();
        let mut got = vec![0.0f64; counts.iter().sum()];
        {
            let send_at = offsets(&send_counts);
            let recv_at = offsets(&recv_counts);
            let s = Partition::new(&flat[..], &send_counts[..], &send_at[..]);
            let mut r = PartitionMut::new(&mut got[..], &recv_counts[..], &recv_at[..]);
            self.world.all_to_all_varcount_into(&s, &mut r);
        }
        let mut out = Vec::with_capacity(counts.len());
        let mut at = 0;
        for &c in counts {
            out.push(got[at..at + c].to_vec());
            at += c;
        }
        out
    }
    fn max(&self, v: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0f64; v.len()];
        self.world.all_reduce_into(v, &mut out[..], mpi::collective::SystemOperation::max());
        out
    }
}

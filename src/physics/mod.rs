//! Contact laws, forces, time integration, time step, neighbour search.

pub mod block_layout;
pub mod blocked;
pub mod bond_relaxation;
pub mod bonded_kernel;
pub mod cell_grid;
pub mod contact_law;
pub mod contact_losses;
pub mod critical_step;
pub mod dashpot_work;
pub mod forces;
pub mod integrator;
pub mod neighbours;
pub mod record_ring;
pub mod timestep;

/// Elements per parallel task: about 32 tasks, so that two threads balance
/// on small models too (a 10 000-disk model in 4096-disk chunks is three
/// tasks), but at least 512 so that a task's cost stays small beside its
/// work. Only per-element work and exact reductions (max) are chunked, so
/// the results do not depend on it.
pub fn chunk_len(n: usize) -> usize {
    (n / 32).clamp(512, 4096)
}

/// The one value every element of `a` holds, to the bit, if there is one
/// (every disk's radius, or inverse mass, when they are all the same).
pub fn same_value(a: &[f64]) -> Option<f64> {
    let first = *a.first()?;
    a.iter().all(|x| x.to_bits() == first.to_bits()).then_some(first)
}

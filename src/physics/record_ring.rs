//! Force records held in cache only, for the blocked step.
//!
//! A contact's force record is read twice, by the gathers of the blocks of
//! its two disks, and those are the block it is computed in and the next.
//! Written to the list's full record arrays, every record also goes out to
//! memory and its line is read in first to be written: on a model larger
//! than the cache, some 100 B a disk and step of memory traffic for data
//! that is dead two blocks later. So the blocked step can write the
//! records of the blocks a task computes in its pipeline to a small ring
//! of its own, which stays in the core's cache, slot `k mod len` for
//! record `k`: two blocks' records are alive at a time, and the ring holds
//! any two neighbouring blocks'. The blocks computed before the pipelines
//! (the last of each run, read by the next task) stay in the full arrays
//! and are copied into the ring just before they are read.
//!
//! The full arrays are then stale, so the step does this only when the
//! step's caller says nothing reads them after it (`Context::keep_records`
//! false: every step of a run but its last), and the forces of the kept
//! disks (drives and dashpots, which the stages after the step read) are
//! summed in the pipeline, while their records are in the ring.

use rayon::prelude::*;

use super::block_layout::BlockLayout;
use super::forces::Records;

/// Every task's ring of bonded and of unbonded records.
#[derive(Clone, Debug, Default)]
pub struct RecordRings {
    bonded: Vec<[f64; 4]>,
    free: Vec<[f64; 3]>,
    /// Slots per task for each kind: a power of two (1, never read, for a
    /// kind the list does not hold, so that every task has a ring of each).
    per_task: [usize; 2],
    made_for: (usize, usize),
}

impl RecordRings {
    /// Rings for `layout`, or none when its list has pairs across a
    /// periodic edge (their records, outside every block, are read by
    /// blocks at both ends of the model).
    pub fn for_layout(layout: &BlockLayout) -> Option<RecordRings> {
        if !layout.tail().is_empty() {
            return None;
        }
        let (bonded_at, unbonded_at) = layout.starts();
        // The most records any two neighbouring blocks have.
        let pair = |at: &[usize]| (0..layout.n_blocks).map(|b| at[(b + 2).min(layout.n_blocks)] - at[b]).max().unwrap_or(0);
        let slots = |n: usize| n.max(1).next_power_of_two();
        let per_task = [slots(pair(bonded_at)), slots(pair(unbonded_at))];
        Some(RecordRings {
            bonded: vec![[0.0; 4]; per_task[0] * layout.tasks],
            free: vec![[0.0; 3]; per_task[1] * layout.tasks],
            per_task,
            made_for: (layout.tasks, layout.n_blocks),
        })
    }

    /// Whether these rings were made for `layout`.
    pub fn fits(&self, layout: &BlockLayout) -> bool {
        self.made_for == (layout.tasks, layout.n_blocks)
    }

    /// One ring per task, in task order, for the tasks to take in parallel.
    pub fn tasks(&mut self) -> impl IndexedParallelIterator<Item = TaskRing<'_>> {
        let [nb, nf] = self.per_task;
        self.bonded.par_chunks_mut(nb).zip(self.free.par_chunks_mut(nf)).map(|(bonded, free)| TaskRing { bonded, free })
    }
}

/// One task's ring: record `k` of a kind at slot `k mod len` (at least one
/// slot of each kind).
pub struct TaskRing<'a> {
    pub bonded: &'a mut [[f64; 4]],
    pub free: &'a mut [[f64; 3]],
}

impl TaskRing<'_> {
    /// The records in the ring, as the gather reads them (`bonded`, `free`:
    /// the list's counts of each kind).
    pub fn records(&self, bonded: usize, free: usize) -> RingRecords<'_> {
        RingRecords { bonded, free, ring_b: self.bonded, ring_f: self.free, mask_b: self.bonded.len() - 1, mask_f: self.free.len() - 1 }
    }
}

/// A ring read as the records of the list.
pub struct RingRecords<'a> {
    bonded: usize,
    free: usize,
    ring_b: &'a [[f64; 4]],
    ring_f: &'a [[f64; 3]],
    mask_b: usize,
    mask_f: usize,
}

impl Records for RingRecords<'_> {
    #[inline(always)]
    fn bonded(&self) -> usize {
        self.bonded
    }
    #[inline(always)]
    fn free(&self) -> usize {
        self.free
    }
    #[inline(always)]
    fn bonded_at(&self, k: usize) -> &[f64; 4] {
        &self.ring_b[k & self.mask_b]
    }
    #[inline(always)]
    fn free_at(&self, p: usize) -> &[f64; 3] {
        &self.ring_f[p & self.mask_f]
    }
}

/// The contiguous runs of ring slots that records `r` take: `(first
/// record, slots)`, split where the ring wraps (`len`: a power of two).
pub fn slot_runs(r: std::ops::Range<usize>, len: usize) -> impl Iterator<Item = (usize, std::ops::Range<usize>)> {
    let mut k = r.start;
    std::iter::from_fn(move || {
        (k < r.end).then(|| {
            let slot = k & (len - 1);
            let n = (r.end - k).min(len - slot);
            let first = k;
            k += n;
            (first, slot..slot + n)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::slot_runs;

    #[test]
    fn slot_runs_split_where_the_ring_wraps() {
        let runs: Vec<_> = slot_runs(5..20, 8).collect();
        assert_eq!(runs, vec![(5, 5..8), (8, 0..8), (16, 0..4)]);
        assert_eq!(slot_runs(3..3, 8).count(), 0);
    }
}

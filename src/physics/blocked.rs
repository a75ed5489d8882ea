//! The blocked step: contact forces, gather and update block by block of
//! disks, so that each block's force records are summed while they are
//! still in cache. On large models the step is bound by memory traffic,
//! and writing the records out and reading them back is a third of it.
//! On the steps after which nothing reads the records, they need not go
//! out to memory at all: see `record_ring`.
//!
//! The disks are cut into blocks of at least the list's bandwidth (the
//! largest `j - i` of a pair), so a contact whose lower disk is in block
//! `b` has its upper disk in `b` or `b + 1`. Going up the blocks, block
//! `b`'s contacts are computed (they read blocks `b` and `b + 1`, neither
//! moved yet), then block `b`'s disks are gathered and moved (their
//! contacts, those of blocks `b - 1` and `b`, are all computed by then).
//! Every contact and every disk takes the same operations in the same
//! order as in the separate passes: the results are the same bits.
//!
//! Tasks take runs of blocks. The last block of a run (whose contacts reach
//! into the next run, which another task moves) and the periodic tail are
//! computed first, in a phase of their own before any disk moves.

use std::ops::Range;

use rayon::prelude::*;

pub use super::block_layout::{min_disks, BlockLayout, Blocking, MAX_BLOCK, MIN_BLOCK, MIN_DISKS, MIN_DISKS_PERIODIC};
use super::bonded_kernel::with_bonded_kernel;
use super::contact_law::DiskView;
use super::forces::{disk_force, split_contacts, ContactSpan, Records, SpanOutput, UnbondedKernel};
use super::integrator::{DiskSpan, GatherReads, InverseMasses};
use super::record_ring::{slot_runs, RecordRings, TaskRing};
use crate::model::period::Open;
use crate::model::World;

/// A slice that tasks write in disjoint spans and read where no task
/// writes: the contact state during the blocked step.
struct Shared<T> {
    ptr: *mut T,
    len: usize,
}

// SAFETY: `Shared` hands out spans only under the layout's rules (see
// `span` and `at`), which keep tasks off each other's elements.
unsafe impl<T: Send> Send for Shared<T> {}
unsafe impl<T: Send> Sync for Shared<T> {}

impl<T> Shared<T> {
    fn new(s: &mut [T]) -> Self {
        Shared { ptr: s.as_mut_ptr(), len: s.len() }
    }

    /// Elements `r`, for writing.
    ///
    /// SAFETY: while the span lives, no other span or record reference to
    /// any of its elements may exist, in this task or another.
    #[allow(clippy::mut_from_ref)]
    unsafe fn span(&self, r: Range<usize>) -> &mut [T] {
        assert!(r.start <= r.end && r.end <= self.len, "span {r:?} outside {}", self.len);
        // SAFETY: in bounds (checked); exclusive by the caller's promise.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(r.start), r.len()) }
    }

    /// Element `k`, for reading.
    ///
    /// SAFETY: no span over it may be alive.
    #[inline(always)]
    unsafe fn at(&self, k: usize) -> &T {
        assert!(k < self.len);
        // SAFETY: in bounds (checked); no writer, by the caller's promise.
        unsafe { &*self.ptr.add(k) }
    }
}

/// The force records, read by the gather: a disk's contacts are those of
/// its own block and the block below, which no task writes by then.
impl Records for SharedState {
    #[inline(always)]
    fn bonded(&self) -> usize {
        self.out.len
    }
    #[inline(always)]
    fn free(&self) -> usize {
        self.free.len
    }
    #[inline(always)]
    fn bonded_at(&self, k: usize) -> &[f64; 4] {
        // SAFETY: the layout guarantees the record is written (by this
        // task, or before the pipelines) and that no span over it is alive.
        unsafe { self.out.at(k) }
    }
    #[inline(always)]
    fn free_at(&self, p: usize) -> &[f64; 3] {
        // SAFETY: as for `bonded_at`.
        unsafe { self.free.at(p) }
    }
}

/// The contact state as shared slices.
struct SharedState {
    out: Shared<[f64; 4]>,
    free: Shared<[f64; 3]>,
    shear: Shared<f64>,
    state: Shared<[f64; 2]>,
    broken: Shared<bool>,
    /// The bonds' relaxation memory, `width` numbers a bond (0: none).
    memory: Shared<f64>,
    width: usize,
}

impl SharedState {
    /// Runs `kernel` over contacts `r` (bonded when `bonded`).
    ///
    /// SAFETY: as `Shared::span`, for contacts `r`.
    unsafe fn run(&self, kernel: &dyn ContactSpan, view: &DiskView, d0: usize, r: Range<usize>, bonded: bool) {
        if r.is_empty() {
            return;
        }
        // SAFETY: passed on from the caller.
        let nb = self.out.len;
        let span = unsafe {
            SpanOutput {
                out: if bonded { self.out.span(r.clone()) } else { &mut [] },
                free: if bonded { &mut [] } else { self.free.span(r.start - nb..r.end - nb) },
                shear: self.shear.span(r.clone()),
                state: if bonded { self.state.span(r.clone()) } else { &mut [] },
                broken: if bonded { self.broken.span(r.clone()) } else { &mut [] },
                memory: if bonded { self.memory.span(r.start * self.width..r.end * self.width) } else { &mut [] },
            }
        };
        kernel.run(view, d0, r.start, span);
    }
}

impl SharedState {
    /// Runs `kernel` over contacts `r` (bonded when `bonded`), their
    /// records into `ring`.
    ///
    /// SAFETY: as `Shared::span`, for contacts `r` of the state arrays.
    unsafe fn run_into(&self, kernel: &dyn ContactSpan, view: &DiskView, d0: usize, r: Range<usize>, bonded: bool, ring: &mut TaskRing) {
        let nb = self.out.len;
        let (len, from) = if bonded { (ring.bonded.len(), 0) } else { (ring.free.len(), nb) };
        for (k, slots) in slot_runs(r.start - from..r.end - from, len) {
            let k = k + from;
            let e = k + slots.len();
            // SAFETY: passed on from the caller.
            let span = unsafe {
                SpanOutput {
                    out: if bonded { &mut ring.bonded[slots.clone()] } else { &mut [] },
                    free: if bonded { &mut [] } else { &mut ring.free[slots] },
                    shear: self.shear.span(k..e),
                    state: if bonded { self.state.span(k..e) } else { &mut [] },
                    broken: if bonded { self.broken.span(k..e) } else { &mut [] },
                    memory: if bonded { self.memory.span(k * self.width..e * self.width) } else { &mut [] },
                }
            };
            kernel.run(view, d0, k, span);
        }
    }

    /// Copies the records of contacts `r` (bonded when `bonded`) from the
    /// full arrays into `ring`.
    ///
    /// SAFETY: as `Shared::at`, for records `r`.
    unsafe fn copy_into(&self, r: Range<usize>, bonded: bool, ring: &mut TaskRing) {
        let nb = self.out.len;
        if bonded {
            let mask = ring.bonded.len() - 1;
            for k in r {
                // SAFETY: passed on from the caller.
                ring.bonded[k & mask] = unsafe { *self.out.at(k) };
            }
        } else {
            let mask = ring.free.len() - 1;
            for k in r {
                // SAFETY: passed on from the caller.
                ring.free[(k - nb) & mask] = unsafe { *self.free.at(k - nb) };
            }
        }
    }
}

/// The kernels for one block's contacts.
struct BlockContacts<'a> {
    layout: &'a BlockLayout,
    shared: &'a SharedState,
    bonded: &'a dyn ContactSpan,
    band: &'a dyn ContactSpan,
}

impl BlockContacts<'_> {
    /// Computes the contacts whose lower disk is in block `b` (`view`
    /// holds the disks from `d0` on).
    fn run(&self, view: &DiskView, d0: usize, b: usize) {
        let l = self.layout;
        // SAFETY: block b's contacts are written once per step, by one task
        // or phase, and read only after that (by the gather of blocks b and
        // b + 1, in the same task or a later phase).
        unsafe {
            self.shared.run(self.bonded, view, d0, l.bonded_at[b]..l.bonded_at[b + 1], true);
            self.shared.run(self.band, view, d0, l.unbonded_at[b]..l.unbonded_at[b + 1], false);
        }
    }

    /// As `run`, the records into `ring`; or, for a block computed before
    /// the pipelines (`computed_first`), its records copied there.
    fn run_into(&self, view: &DiskView, d0: usize, b: usize, ring: &mut TaskRing) {
        let l = self.layout;
        let (bonded, unbonded) = (l.bonded_at[b]..l.bonded_at[b + 1], l.unbonded_at[b]..l.unbonded_at[b + 1]);
        if l.computed_first(b) {
            self.copy_into(b, ring);
            return;
        }
        // SAFETY: as in `run`.
        unsafe {
            self.shared.run_into(self.bonded, view, d0, bonded, true, ring);
            self.shared.run_into(self.band, view, d0, unbonded, false, ring);
        }
    }

    /// Copies the records of block `b`, one computed before the pipelines,
    /// into `ring`.
    fn copy_into(&self, b: usize, ring: &mut TaskRing) {
        let l = self.layout;
        debug_assert!(l.computed_first(b));
        // SAFETY: computed before the pipelines, and only read after.
        unsafe {
            self.shared.copy_into(l.bonded_at[b]..l.bonded_at[b + 1], true, ring);
            self.shared.copy_into(l.unbonded_at[b]..l.unbonded_at[b + 1], false, ring);
        }
    }
}

/// What the blocked step needs to keep the records of its pipelines in
/// cache only (see `record_ring`): the rings, and the kept disks (sorted)
/// whose forces it stores meanwhile.
pub struct InCache<'a> {
    pub rings: &'a mut RecordRings,
    pub kept: &'a [u32],
}

/// One step's contact forces, gather and update over `layout` (which must
/// fit the world's list); returns the largest `|v|^2` of the moved disks.
/// Disk forces are stored only when `STORE`.
/// `masses` as for `integrator::gather_and_integrate`; `one_r`, every
/// disk's radius when they are all the same (`physics::same_value`),
/// for the kernels to read from a register. With `cache`
/// (rings made for `layout`), the records of the pipelines' blocks stay in
/// the rings and the list's record arrays are left stale there; the kept
/// disks' forces are summed and stored meanwhile (when not `STORE`).
pub fn blocked_step<const STORE: bool>(
    w: &mut World,
    layout: &BlockLayout,
    masses: InverseMasses,
    one_r: Option<f64>,
    cache: Option<InCache>,
) -> f64 {
    assert!(layout.fits(&w.contacts), "the blocked layout is stale");
    let (period, dt, n) = (w.period, w.dt, w.disks.len());
    let (nb, nf) = (w.contacts.bonded, w.contacts.len() - w.contacts.bonded);
    if let Some(r) = w.bonds.relaxation.as_mut() {
        r.prepare(dt);
    }
    let (reads, state) = split_contacts(&mut w.contacts, &mut w.bonds);
    let width = state.memory.len() / nb.max(1);
    let shared = SharedState {
        out: Shared::new(state.out),
        free: Shared::new(state.free),
        shear: Shared::new(state.shear),
        state: Shared::new(state.state),
        broken: Shared::new(state.broken),
        memory: Shared::new(state.memory),
        width,
    };
    let (adj_start, adj) = (reads.adj_start, reads.adj);
    let (gather, disks) = GatherReads::split(dt, adj_start, adj, &mut w.disks, masses);
    let r = gather.r;
    let run_disks = layout.per_task * layout.block;
    let (rings, kept) = match cache {
        Some(c) => {
            assert!(c.rings.fits(layout), "the rings are stale");
            assert_eq!(n.div_ceil(run_disks), layout.tasks, "a ring for every run");
            (Some(c.rings), c.kept)
        }
        None => (None, &[][..]),
    };
    with_bonded_kernel(period, dt, reads, |bonded| {
        let band = UnbondedKernel { img: Open, dt, reads };
        let blocks = BlockContacts { layout, shared: &shared, bonded, band: &band };
        // Before any disk moves: the last block of each run but the last,
        // and the pairs across a periodic edge.
        {
            let view = disks.view(r, one_r);
            (0..layout.tasks).into_par_iter().for_each(|t| {
                let last = layout.run_of(t).end - 1;
                if layout.computed_first(last) {
                    blocks.run(&view, 0, last);
                }
                if t + 1 == layout.tasks {
                    if let Some(p) = period {
                        let tail = UnbondedKernel { img: p, dt, reads };
                        // SAFETY: the tail is outside every block's span.
                        unsafe { shared.run(&tail, &view, 0, layout.tail.clone(), false) };
                    }
                }
            });
        }
        // The pipelines: each task up its run, a block's contacts then its
        // disks.
        let plain = |t: usize, mut own: DiskSpan| {
            let d0 = t * run_disks;
            let mut fastest2 = 0.0f64;
            for b in layout.run_of(t) {
                if !layout.computed_first(b) {
                    blocks.run(&own.view(&r[d0..], one_r), d0, b);
                }
                let disks_b = layout.disks_of(b, n);
                let local = disks_b.start - d0..disks_b.end - d0;
                fastest2 = fastest2.max(gather.span::<STORE>(&shared, disks_b.start, own.sub(local)));
            }
            fastest2
        };
        // The same with the records in the task's ring, and the kept
        // disks' forces summed from there and stored.
        let in_ring = |t: usize, mut own: DiskSpan, mut ring: TaskRing| {
            let d0 = t * run_disks;
            let mut fastest2 = 0.0f64;
            let run = layout.run_of(t);
            if run.start > 0 {
                blocks.copy_into(run.start - 1, &mut ring);
            }
            let at = |d: usize| kept.partition_point(|&x| (x as usize) < d);
            let kept = &kept[at(d0)..at(d0 + run_disks)];
            let mut next_kept = 0;
            for b in run {
                blocks.run_into(&own.view(&r[d0..], one_r), d0, b, &mut ring);
                let disks_b = layout.disks_of(b, n);
                let local = disks_b.start - d0..disks_b.end - d0;
                let records = ring.records(nb, nf);
                fastest2 = fastest2.max(gather.span::<STORE>(&records, disks_b.start, own.sub(local)));
                while !STORE && next_kept < kept.len() && (kept[next_kept] as usize) < disks_b.end {
                    let k = kept[next_kept] as usize;
                    let l = k - d0;
                    [own.fx[l], own.fy[l], own.tq[l]] = disk_force(adj_start, adj, &records, k, r);
                    next_kept += 1;
                }
            }
            fastest2
        };
        match rings {
            None => disks.par_chunks(run_disks).enumerate().map(|(t, own)| plain(t, own)).reduce(|| 0.0, f64::max),
            Some(rings) => disks
                .par_chunks(run_disks)
                .zip(rings.tasks())
                .enumerate()
                .map(|(t, (own, ring))| in_ring(t, own, ring))
                .reduce(|| 0.0, f64::max),
        }
    })
}

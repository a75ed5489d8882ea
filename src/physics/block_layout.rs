//! How the blocked step (`physics::blocked`) cuts a contact list into
//! blocks of disks and runs of blocks, and from what size it pays.

use std::ops::Range;

use crate::model::Contacts;

/// Smallest block: below it the per-block overhead shows, and a block of
/// about 500 disks with its contacts is already well inside a core's L2.
pub const MIN_BLOCK: usize = 512;

/// Largest block worth it. A block, the one above it and the records of
/// the one below, at about 250 B a disk each, must stay in a core's L2
/// cache (2 MB here) for the records to be summed from cache; towards
/// 2000 disks they do not, and the step only pays for its seams (the full
/// bar, whose 2000-disk rows make 2000-disk blocks, ran 5-30 % slower
/// blocked than in separate passes), while 800-disk blocks of the 640k
/// lattice ran 10-35 % faster, and 1282-disk blocks of the 640k random
/// pack (numbered strip by strip) 3-25 % faster.
pub const MAX_BLOCK: usize = 1536;

/// Fewest disks worth it. Measured blocked (its records kept in cache,
/// `record_ring`) against separate passes in one process, the two models'
/// steps interleaved (`demwave bench --only blocked`: ABBA, 60 pairs of
/// segments, median ratios; runs in separate processes cannot tell 5 %
/// apart on this machine), separate over blocked time, one thread / two:
/// 160k bonded lattice 1.33 / 1.06-1.09, 160k random pack 1.16-1.18 /
/// 0.99; 40k lattice and pack 1.01-1.02 / 0.92-0.94; 20k 0.99 / 0.70-0.75
/// (runs of 3 blocks: a third of the contacts are seams, computed out of
/// cache). Before the records stayed in cache, the tunnel (88k, Pattern
/// C with its free-field column) ran 4-6 % slower blocked on two threads.
pub const MIN_DISKS: usize = 100_000;

/// Fewest disks worth it for a list mostly of unbonded contacts with
/// pairs across a periodic edge, whose records cannot stay in cache only
/// (their wrapped tail is read at both ends of the model): the periodic
/// reference lattice at 160k ran 0.96 / 0.90 blocked; without the ring,
/// the 640k random pack ran 1.25 / 1.18.
pub const MIN_DISKS_PERIODIC: usize = 400_000;

/// The fewest disks for which the step blocks list `c`.
pub fn min_disks(c: &Contacts) -> usize {
    let periodic = c.wrapped_from < c.len();
    if periodic && 2 * c.bonded < c.len() {
        MIN_DISKS_PERIODIC
    } else {
        MIN_DISKS
    }
}

/// When the step goes block by block: from `min_disks` where the list
/// allows (what every run does), or, set by `demwave bench --only blocked`
/// to measure one way against the other, wherever it allows, or never.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blocking {
    BySize,
    Always,
    Never,
}

static BLOCKING: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

impl Blocking {
    /// What the step stages built from now on use.
    pub fn set(self) {
        BLOCKING.store(self as u8, std::sync::atomic::Ordering::Relaxed);
    }
    pub fn current() -> Blocking {
        match BLOCKING.load(std::sync::atomic::Ordering::Relaxed) {
            1 => Blocking::Always,
            2 => Blocking::Never,
            _ => Blocking::BySize,
        }
    }
}

/// Runs of blocks per thread (see `BlockLayout::cut`).
const RUNS_PER_THREAD: usize = 8;

/// How one contact list is cut into blocks and runs of blocks.
#[derive(Clone, Debug)]
pub struct BlockLayout {
    /// The list it was made for: its generation, bond count and length.
    pub(super) made_for: (u64, usize, usize),
    /// Disks per block (the last block may be shorter).
    pub block: usize,
    pub n_blocks: usize,
    /// Blocks per task (the last task may have fewer), and tasks.
    pub per_task: usize,
    pub tasks: usize,
    /// The bonded contacts whose lower disk is in block `b` are
    /// `bonded_at[b]..bonded_at[b + 1]`; the same for the unbonded ones.
    pub(super) bonded_at: Vec<usize>,
    pub(super) unbonded_at: Vec<usize>,
    /// Pairs across a periodic edge (the list's tail): outside the band.
    pub(super) tail: Range<usize>,
}

impl BlockLayout {
    /// The layout the step uses for `c` over `n_disks` disks on `threads`
    /// threads: none for a model too small to gain or a list whose blocks
    /// would not fit a core's cache (then the separate passes run).
    pub fn of(c: &Contacts, n_disks: usize, threads: usize) -> Option<BlockLayout> {
        Self::with_blocking(c, n_disks, threads, Blocking::BySize)
    }

    /// As `of`, or, for measuring one way against the other, wherever the
    /// list allows or nowhere.
    pub fn with_blocking(c: &Contacts, n_disks: usize, threads: usize, blocking: Blocking) -> Option<BlockLayout> {
        if blocking == Blocking::Never || (blocking == Blocking::BySize && n_disks < min_disks(c)) {
            return None;
        }
        Self::cut(c, n_disks, threads).filter(|l| l.block <= MAX_BLOCK)
    }

    /// A layout for any list that is sorted by lower disk and has enough
    /// blocks for `threads`, whatever its size.
    pub fn cut(c: &Contacts, n_disks: usize, threads: usize) -> Option<BlockLayout> {
        let (nb, n) = (c.bonded, c.len());
        let wrap = c.wrapped_from.clamp(nb, n);
        let sorted = |r: Range<usize>| c.i[r].windows(2).all(|w| w[0] <= w[1]);
        if n_disks == 0 || !sorted(0..nb) || !sorted(nb..wrap) {
            return None;
        }
        let width = (0..wrap).map(|k| (c.j[k] - c.i[k]) as usize).max().unwrap_or(0);
        let block = width.max(MIN_BLOCK);
        let n_blocks = n_disks.div_ceil(block);
        // A run's last block is computed outside the pipeline: runs of at
        // least 3 blocks keep that share small, and 8 runs per thread let
        // rayon balance runs of uneven work (a random pack's, a tunnel's)
        // and a core slowed by something else. Against 4 runs a thread
        // (interleaved, 2 threads): the 640k and 160k random packs 7-8 %
        // faster, the tunnel blocked 7 %, the 160k lattice 2 %.
        let per_task = if threads <= 1 { n_blocks } else { n_blocks.div_ceil(RUNS_PER_THREAD * threads).max(3) };
        let tasks = n_blocks.div_ceil(per_task);
        if threads > 1 && tasks < threads {
            return None;
        }
        let at = |r: Range<usize>, b: usize| r.start + c.i[r].partition_point(|&i| (i as usize) < b * block);
        Some(BlockLayout {
            made_for: (c.generation, nb, n),
            block,
            n_blocks,
            per_task,
            tasks,
            bonded_at: (0..=n_blocks).map(|b| at(0..nb, b)).collect(),
            unbonded_at: (0..=n_blocks).map(|b| at(nb..wrap, b)).collect(),
            tail: wrap..n,
        })
    }

    /// Where each block's bonded and unbonded contacts start (by lower disk).
    pub fn starts(&self) -> (&[usize], &[usize]) {
        (&self.bonded_at, &self.unbonded_at)
    }

    /// The pairs across a periodic edge.
    pub fn tail(&self) -> Range<usize> {
        self.tail.clone()
    }

    /// Whether this layout was made for `c` as it is now.
    pub fn fits(&self, c: &Contacts) -> bool {
        self.made_for == (c.generation, c.bonded, c.len())
    }

    pub(super) fn disks_of(&self, b: usize, n_disks: usize) -> Range<usize> {
        b * self.block..((b + 1) * self.block).min(n_disks)
    }

    /// The run of blocks task `t` moves.
    pub(super) fn run_of(&self, t: usize) -> Range<usize> {
        t * self.per_task..((t + 1) * self.per_task).min(self.n_blocks)
    }

    /// Whether block `b`'s contacts are computed before the pipelines:
    /// the last block of every run but the last.
    pub(super) fn computed_first(&self, b: usize) -> bool {
        (b + 1).is_multiple_of(self.per_task) && b + 1 < self.n_blocks
    }
}

//! Per-contact forces in parallel into the flat contact list, then a gather
//! per disk in fixed adjacency order: bit-identical on any thread count.
//!
//! Each kernel works on a span of the list (`ContactSpan`), so one compiled
//! loop serves both the parallel passes here and the blocked step
//! (`physics::blocked`).

use rayon::prelude::*;

use super::contact_law::{geometry, linear_force, relative_velocity, DiskView};
use crate::model::contacts::{BondStiffness, BondStrengths, BondValues, Contacts, UnbondedLaw, J_BIT};
use crate::model::period::{Image, Open};
use crate::model::World;

use super::bond_relaxation::RelaxationReads;
use super::chunk_len;

/// The writable state of a span of contacts: force records and shear
/// slots, and for bonded spans the bond state and broken flags. A bonded
/// span's records are `out` (`free` empty), an unbonded span's `free`
/// (`out`, `state` and `broken` empty); the span's length is theirs.
pub struct SpanOutput<'a> {
    pub out: &'a mut [[f64; 4]],
    pub free: &'a mut [[f64; 3]],
    pub shear: &'a mut [f64],
    pub state: &'a mut [[f64; 2]],
    pub broken: &'a mut [bool],
    /// The bonds' relaxation memory (empty without active mechanisms).
    pub memory: &'a mut [f64],
}

/// A contact kernel compiled for one image, stiffness storage and
/// breakability. `view` holds the disks from `d0` on: contact indices are
/// taken less `d0`, so that a span can read a task's own slice of disks.
pub trait ContactSpan: Sync {
    fn run(&self, view: &DiskView, d0: usize, k0: usize, span: SpanOutput);
}

/// `view` with every array cut to the same length, so that one check of
/// a pair's indices covers all its reads (the compiler drops the rest).
#[inline(always)]
pub(super) fn even<'a>(view: &DiskView<'a>) -> DiskView<'a> {
    let n = view.x.len();
    DiskView { x: view.x, y: &view.y[..n], vx: &view.vx[..n], vy: &view.vy[..n], spin: &view.spin[..n], r: &view.r[..n], one_r: view.one_r }
}

/// The disk arrays a force kernel reads, from disk 0.
pub fn disk_view(d: &crate::model::Disks) -> DiskView<'_> {
    DiskView { x: &d.x, y: &d.y, vx: &d.vx, vy: &d.vy, spin: &d.spin, r: &d.r, one_r: None }
}

/// What the contact kernels read of the contact list, apart from what
/// they write (a `SpanOutput` over the whole list).
#[derive(Clone, Copy)]
pub struct ContactReads<'a> {
    pub bonded: usize,
    pub ci: &'a [u32],
    pub cj: &'a [u32],
    /// The per-disk adjacency, for the gather.
    pub adj_start: &'a [u32],
    pub adj: &'a [u32],
    pub(super) kn: &'a [f64],
    pub(super) ks: &'a [f64],
    pub(super) friction: &'a [f64],
    pub(super) law: UnbondedLaw,
    pub(super) ref_overlap: &'a BondValues<f64>,
    pub(super) strength: Option<&'a BondStrengths>,
    pub(super) stiffness: &'a BondStiffness,
    /// The bonds' Rayleigh `beta` (none: elastic).
    pub(super) beta: Option<&'a BondValues<f64>>,
    /// The bonds' relaxation mechanisms (none: elastic, or not yet acting).
    pub(super) relaxation: Option<RelaxationReads<'a>>,
}

/// The contact list and bonds of `w`, split into what the kernels read and
/// what they write, with the disks to read.
pub fn split(w: &mut World) -> (DiskView<'_>, ContactReads<'_>, SpanOutput<'_>) {
    let (reads, state) = split_contacts(&mut w.contacts, &mut w.bonds);
    (disk_view(&w.disks), reads, state)
}

/// A contact list and its bonds split into what the kernels read and what
/// they write (the whole list as one span: `state` and `broken` are by
/// bond, which is the same index for the bonded contacts).
pub fn split_contacts<'a>(c: &'a mut Contacts, b: &'a mut crate::model::Bonds) -> (ContactReads<'a>, SpanOutput<'a>) {
    let (relaxation, memory) = RelaxationReads::split(b.relaxation.as_mut());
    let reads = ContactReads {
        bonded: c.bonded,
        ci: &c.i,
        cj: &c.j,
        adj_start: &c.adj_start,
        adj: &c.adj,
        kn: &c.kn,
        ks: &c.ks,
        friction: &c.friction,
        law: c.law,
        ref_overlap: &b.ref_overlap,
        strength: b.strength.as_ref(),
        stiffness: &b.stiffness,
        beta: b.beta.as_ref(),
        relaxation,
    };
    let state = SpanOutput {
        out: &mut c.bonded_out,
        free: &mut c.free_out,
        shear: &mut c.shear,
        state: &mut b.state,
        broken: &mut b.broken,
        memory,
    };
    (reads, state)
}

/// Unbonded contacts: the linear law with Coulomb friction (contact `k`'s
/// parameters at `k - bonded`).
pub struct UnbondedKernel<'a, I: Image> {
    pub img: I,
    pub dt: f64,
    pub reads: ContactReads<'a>,
}

impl<I: Image> ContactSpan for UnbondedKernel<'_, I> {
    fn run(&self, view: &DiskView, d0: usize, k0: usize, span: SpanOutput) {
        let c = &self.reads;
        let (p, q) = (k0 - c.bonded, k0 - c.bonded + span.free.len());
        let kn = &c.kn[p..q];
        match c.law {
            UnbondedLaw::PerContact => {
                let (ks, mu) = (&c.ks[p..q], &c.friction[p..q]);
                self.run_with(view, d0, k0, span, |l| (kn[l], ks[l], mu[l]))
            }
            UnbondedLaw::ShearIsNormal { friction } => self.run_with(view, d0, k0, span, |l| (kn[l], kn[l], friction)),
        }
    }
}

impl<I: Image> UnbondedKernel<'_, I> {
    /// The kernel's loop, compiled once for each way the law's parameters
    /// are held (`law(l)`: kn, ks and friction of the span's contact `l`).
    #[inline(always)]
    fn run_with(&self, view: &DiskView, d0: usize, k0: usize, span: SpanOutput, law: impl Fn(usize) -> (f64, f64, f64)) {
        let SpanOutput { free: out, shear, .. } = span;
        let (dt, c) = (self.dt, &self.reads);
        let end = k0 + out.len();
        let (ci, cj) = (&c.ci[k0..end], &c.cj[k0..end]);
        let shear = &mut shear[..out.len()];
        let view = &even(view);
        for l in 0..out.len() {
            let (i, j) = (ci[l] as usize - d0, cj[l] as usize - d0);
            assert!(i < view.x.len() && j < view.x.len());
            let (n, overlap) = geometry(view, &self.img, i, j);
            if overlap <= 0.0 {
                // A neighbour within the skin but not touching.
                shear[l] = 0.0;
                out[l] = [0.0; 3];
                continue;
            }
            let (_vn, vt) = relative_velocity(view, i, j, n);
            let (kn, ks, mu) = law(l);
            let fnormal = linear_force(overlap, vt, dt, kn, ks, mu, &mut shear[l]);
            let fs = shear[l];
            out[l] = [fnormal * n[0] - fs * n[1], fnormal * n[1] + fs * n[0], fs];
        }
    }
}

/// Runs an unbonded kernel over the contacts `k0..k0 + free.len()` in
/// parallel chunks.
fn par_unbonded(view: &DiskView, kernel: &dyn ContactSpan, k0: usize, free: &mut [[f64; 3]], shear: &mut [f64]) {
    let size = chunk_len(free.len());
    free.par_chunks_mut(size).zip(shear.par_chunks_mut(size)).enumerate().for_each(|(chunk, (free, shear))| {
        kernel.run(view, 0, k0 + chunk * size, SpanOutput { out: &mut [], free, shear, state: &mut [], broken: &mut [], memory: &mut [] })
    });
}

/// Linear contact forces for the unbonded contacts `first..`. In a
/// periodic model only the wrapped tail takes the minimum image: on every
/// other pair it would be wasted work.
pub fn unbonded_forces(w: &mut World, first: usize) {
    let n = w.contacts.len();
    let (period, dt) = (w.period, w.dt);
    let wrap = match period {
        Some(_) => w.contacts.wrapped_from.clamp(first, n),
        None => n,
    };
    let (view, reads, st) = split(w);
    let nb = reads.bonded;
    let (out, shear) = (&mut st.free[first - nb..n - nb], &mut st.shear[first..n]);
    let (out_head, out_tail) = out.split_at_mut(wrap - first);
    let (shear_head, shear_tail) = shear.split_at_mut(wrap - first);
    par_unbonded(&view, &UnbondedKernel { img: Open, dt, reads }, first, out_head, shear_head);
    if let Some(p) = period {
        par_unbonded(&view, &UnbondedKernel { img: p, dt, reads }, wrap, out_tail, shear_tail);
    }
}

/// Contact force records by contact index: the list's own, or (in the
/// blocked step) shared views of lists that tasks write in disjoint spans.
/// Bonded contacts come first: `bonded_at(k)` for `k < bonded()`, then
/// `free_at(k - bonded())`.
pub trait Records {
    fn bonded(&self) -> usize;
    fn free(&self) -> usize;
    fn bonded_at(&self, k: usize) -> &[f64; 4];
    fn free_at(&self, p: usize) -> &[f64; 3];
    /// Which kinds of contact the list holds (`ONLY_BONDED`, `ONLY_FREE`,
    /// `BOTH_KINDS`): the gather is compiled for each, so that a model of
    /// one kind pays nothing for the other.
    #[inline(always)]
    fn kinds(&self) -> u8 {
        if self.free() == 0 {
            ONLY_BONDED
        } else if self.bonded() == 0 {
            ONLY_FREE
        } else {
            BOTH_KINDS
        }
    }
}

/// Contact `k`'s record in `out` as a bonded one's `[fx, fy, torque on i,
/// torque on j]` (an unbonded one's torques `-r fs`; zero for a contact
/// `out` does not hold). `r_i`, `r_j`: its disks' radii.
pub fn record_of(out: &dyn Records, k: usize, r_i: f64, r_j: f64) -> [f64; 4] {
    let nb = out.bonded();
    if k < nb {
        *out.bonded_at(k)
    } else if k - nb < out.free() {
        let [fx, fy, fs] = *out.free_at(k - nb);
        [fx, fy, -r_i * fs, -r_j * fs]
    } else {
        [0.0; 4]
    }
}

pub const ONLY_BONDED: u8 = 0;
pub const ONLY_FREE: u8 = 1;
pub const BOTH_KINDS: u8 = 2;

/// The list's own records.
#[derive(Clone, Copy)]
pub struct ForceRecords<'a> {
    pub bonded: &'a [[f64; 4]],
    pub free: &'a [[f64; 3]],
}

impl<'a> ForceRecords<'a> {
    pub fn of(c: &'a Contacts) -> Self {
        ForceRecords { bonded: &c.bonded_out, free: &c.free_out }
    }
}

impl Records for ForceRecords<'_> {
    #[inline(always)]
    fn bonded(&self) -> usize {
        self.bonded.len()
    }
    #[inline(always)]
    fn free(&self) -> usize {
        self.free.len()
    }
    #[inline(always)]
    fn bonded_at(&self, k: usize) -> &[f64; 4] {
        &self.bonded[k]
    }
    #[inline(always)]
    fn free_at(&self, p: usize) -> &[f64; 3] {
        &self.free[p]
    }
}

/// Sums each disk's contact forces in adjacency order and overwrites the
/// disk force and torque arrays.
pub fn gather(w: &mut World) {
    match ForceRecords::of(&w.contacts).kinds() {
        ONLY_BONDED => gather_with::<ONLY_BONDED>(w),
        ONLY_FREE => gather_with::<ONLY_FREE>(w),
        _ => gather_with::<BOTH_KINDS>(w),
    }
}

fn gather_with<const KINDS: u8>(w: &mut World) {
    let (c, d) = (&w.contacts, &mut w.disks);
    let (start, adj, out) = (&c.adj_start, &c.adj, &ForceRecords::of(c));
    let size = chunk_len(d.len());
    let r = &d.r;
    d.fx.par_chunks_mut(size).zip(d.fy.par_chunks_mut(size)).zip(d.torque.par_chunks_mut(size)).enumerate().for_each(
        |(chunk, ((fx, fy), tq))| {
            let (base, n) = (chunk * size, fx.len());
            // Cut to the chunk: one bound for all the chunk's reads.
            let (start, fy, tq, r) = (&start[base..base + n + 1], &mut fy[..n], &mut tq[..n], &r[base..base + n]);
            for (l, list) in entry_lists(start, adj).enumerate() {
                [fx[l], fy[l], tq[l]] = disk_force_of::<KINDS>(list, out, r, l);
            }
        },
    );
}

/// Force and torque on `disk` (`r`: the disks' radii): its contacts'
/// outputs summed in adjacency order.
#[inline(always)]
pub fn disk_force(start: &[u32], adj: &[u32], out: &(impl Records + ?Sized), disk: usize, r: &[f64]) -> [f64; 3] {
    disk_force_of::<BOTH_KINDS>(&adj[start[disk] as usize..start[disk + 1] as usize], out, r, disk)
}

/// The adjacency entries of each disk of a span, in order (`start`: the
/// span's starts and its end), taken from the front of the span's entries:
/// one bound check a disk instead of a range's three.
#[inline(always)]
pub fn entry_lists<'a>(start: &'a [u32], adj: &'a [u32]) -> impl Iterator<Item = &'a [u32]> + 'a {
    let mut rest = &adj[start[0] as usize..start[start.len() - 1] as usize];
    start.windows(2).map(move |w| {
        let (list, tail) = rest.split_at((w[1] - w[0]) as usize);
        rest = tail;
        list
    })
}

/// Force and torque on a disk from its own adjacency entries `list`, for a
/// list holding the contact kinds `KINDS` (`Records::kinds`); the disk is
/// `d` of `r` (its radius is read only if it has unbonded contacts).
#[inline(always)]
pub fn disk_force_of<const KINDS: u8>(list: &[u32], out: &(impl Records + ?Sized), r: &[f64], d: usize) -> [f64; 3] {
    let (mut sx, mut sy, mut st) = (0.0, 0.0, 0.0);
    let bonded = out.bonded();
    // One entry's force into the sums. Branch-free in i/j (the i/j pattern
    // of a random pack defeats prediction); `a + (-1) b` is `a - b` to the
    // bit. An unbonded contact's torque on either disk is `-r fs`, as the
    // kernel would have written it.
    macro_rules! add_bonded {
        ($e:expr, $o:expr) => {{
            let (e, o) = ($e, $o);
            let is_j = (e >> 31) as usize;
            let sign = if is_j == 1 { 1.0 } else { -1.0 };
            sx += sign * o[0];
            sy += sign * o[1];
            st += o[2 + is_j];
        }};
    }
    macro_rules! add_free {
        ($e:expr, $o:expr, $minus_r:expr) => {{
            let (e, o) = ($e, $o);
            let sign = if e & J_BIT != 0 { 1.0 } else { -1.0 };
            sx += sign * o[0];
            sy += sign * o[1];
            st += $minus_r * o[2];
        }};
    }
    // The adjacency is in contact order, bonded contacts first: a disk's
    // bonded entries, then its unbonded ones.
    if KINDS == BOTH_KINDS {
        // Entry by entry: the kind's branch goes one way for a disk's
        // bonded entries, then the other for its unbonded ones.
        for &e in list {
            let k = (e & !J_BIT) as usize;
            if k < bonded {
                add_bonded!(e, out.bonded_at(k));
            } else {
                add_free!(e, out.free_at(k - bonded), -r[d]);
            }
        }
    } else if KINDS == ONLY_BONDED {
        for &e in list {
            add_bonded!(e, out.bonded_at((e & !J_BIT) as usize));
        }
    } else if !list.is_empty() {
        let minus_r = -r[d];
        for &e in list {
            add_free!(e, out.free_at((e & !J_BIT) as usize - bonded), minus_r);
        }
    }
    [sx, sy, st]
}

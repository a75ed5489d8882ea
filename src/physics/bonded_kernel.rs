//! The bonded contacts' kernel: linear contact plus parallel bond, with a
//! bond's Rayleigh dashpots and relaxation mechanisms where its material
//! declares them, compiled once for each way the model holds its bonds'
//! values (one for every bond, or one per bond), its image (open or
//! periodic) and whether a bond can break.

use rayon::prelude::*;

use super::bond_relaxation::{NoRelax, Relax, RelaxationReads};
use super::chunk_len;
use super::contact_law::{kinematics, linear_force, DiskView};
use super::forces::{even, split, ContactReads, ContactSpan, SpanOutput};
use crate::model::contacts::{BondSet, BondStiffness, BondValues};
use crate::model::period::{Image, Open};
use crate::model::{Period, World};

/// Stiffnesses of bonded contact `k` (a `BondSet`), so that the kernel is
/// compiled once for a shared set and once for per-bond sets.
pub trait SetOf: Sync {
    fn at(&self, k: usize) -> BondSet;
}

/// One set for every bond (equal disks of one material, as Pattern A).
impl SetOf for BondSet {
    #[inline(always)]
    fn at(&self, _: usize) -> BondSet {
        *self
    }
}

impl SetOf for [BondSet] {
    #[inline(always)]
    fn at(&self, k: usize) -> BondSet {
        self[k]
    }
}

/// The overlaps at bonding of a span of bonded contacts (`cut`, then
/// `at(l)` for the span's contact `l`), so that the kernel is compiled once
/// for one value shared by every bond and once for one per bond.
pub trait OverlapOf: Sync {
    fn cut(&self, k: std::ops::Range<usize>) -> &Self;
    fn at(&self, l: usize) -> f64;
}

impl OverlapOf for f64 {
    #[inline(always)]
    fn cut(&self, _: std::ops::Range<usize>) -> &Self {
        self
    }
    #[inline(always)]
    fn at(&self, _: usize) -> f64 {
        *self
    }
}

impl OverlapOf for [f64] {
    #[inline(always)]
    fn cut(&self, k: std::ops::Range<usize>) -> &Self {
        &self[k]
    }
    #[inline(always)]
    fn at(&self, l: usize) -> f64 {
        self[l]
    }
}

/// Bonded contacts: linear contact plus parallel bond, compiled for the
/// image, the stiffness storage, whether a bond can break at all and
/// whether it has Rayleigh dashpots (`beta k` beside each spring, on the
/// relative velocities the step reads).
pub struct BondedKernel<
    'a,
    I: Image,
    S: SetOf + ?Sized,
    O: OverlapOf + ?Sized,
    B: OverlapOf + ?Sized,
    X: Relax,
    const BREAKABLE: bool,
    const DAMPED: bool,
> {
    img: I,
    dt: f64,
    reads: ContactReads<'a>,
    stiffness: &'a S,
    ref_overlap: &'a O,
    /// The dashpots' `beta`: one for every bond, or one per bond.
    beta: &'a B,
    /// The bonds' relaxation mechanisms, if any.
    relax: X,
}

/// Runs `f` with the bonded kernel for this model: stiffnesses and
/// overlaps at bonding from registers instead of per-bond arrays when
/// every bond shares them; without strengths no bond can break, and the
/// kernel has no broken-bond path to test for (20-30 % of the bonded stage
/// on one thread).
pub fn with_bonded_kernel<R>(period: Option<Period>, dt: f64, reads: ContactReads, f: impl FnOnce(&dyn ContactSpan) -> R) -> R {
    match reads.ref_overlap {
        BondValues::Uniform(o) => by_stiffness(period, dt, reads, o, f),
        BondValues::PerBond(v) => by_stiffness(period, dt, reads, v.as_slice(), f),
    }
}

fn by_stiffness<'a, O: OverlapOf + ?Sized, R>(
    period: Option<Period>,
    dt: f64,
    reads: ContactReads<'a>,
    ref_overlap: &'a O,
    f: impl FnOnce(&dyn ContactSpan) -> R,
) -> R {
    match reads.stiffness {
        BondStiffness::Uniform(u) => by_image(period, dt, reads, u, ref_overlap, f),
        BondStiffness::PerBond(v) => by_image(period, dt, reads, v.as_slice(), ref_overlap, f),
    }
}

fn by_image<'a, S: SetOf + ?Sized, O: OverlapOf + ?Sized, R>(
    period: Option<Period>,
    dt: f64,
    reads: ContactReads<'a>,
    stiffness: &'a S,
    ref_overlap: &'a O,
    f: impl FnOnce(&dyn ContactSpan) -> R,
) -> R {
    let parts = (period, dt, reads, stiffness, ref_overlap);
    match reads.beta {
        None => by_breakability::<S, O, f64, false, R>(parts, &0.0, f),
        Some(BondValues::Uniform(b)) => by_breakability::<S, O, f64, true, R>(parts, b, f),
        Some(BondValues::PerBond(v)) => by_breakability::<S, O, [f64], true, R>(parts, v.as_slice(), f),
    }
}

/// What a bonded kernel is made of besides its dashpots' `beta`.
type KernelParts<'a, S, O> = (Option<Period>, f64, ContactReads<'a>, &'a S, &'a O);

fn by_breakability<'a, S: SetOf + ?Sized, O: OverlapOf + ?Sized, B: OverlapOf + ?Sized, const DAMPED: bool, R>(
    (period, dt, reads, stiffness, ref_overlap): KernelParts<'a, S, O>,
    beta: &'a B,
    f: impl FnOnce(&dyn ContactSpan) -> R,
) -> R {
    match reads.relaxation {
        None => by_relaxation::<S, O, B, NoRelax, DAMPED, R>((period, dt, reads, stiffness, ref_overlap), beta, NoRelax, f),
        Some(r) => by_relaxation::<S, O, B, RelaxationReads, DAMPED, R>((period, dt, reads, stiffness, ref_overlap), beta, r, f),
    }
}

fn by_relaxation<'a, S: SetOf + ?Sized, O: OverlapOf + ?Sized, B: OverlapOf + ?Sized, X: Relax, const DAMPED: bool, R>(
    (period, dt, reads, stiffness, ref_overlap): KernelParts<'a, S, O>,
    beta: &'a B,
    relax: X,
    f: impl FnOnce(&dyn ContactSpan) -> R,
) -> R {
    match (period, reads.strength.is_some()) {
        (None, true) => f(&BondedKernel::<_, S, O, B, X, true, DAMPED> { img: Open, dt, reads, stiffness, ref_overlap, beta, relax }),
        (None, false) => f(&BondedKernel::<_, S, O, B, X, false, DAMPED> { img: Open, dt, reads, stiffness, ref_overlap, beta, relax }),
        (Some(p), true) => f(&BondedKernel::<_, S, O, B, X, true, DAMPED> { img: p, dt, reads, stiffness, ref_overlap, beta, relax }),
        (Some(p), false) => f(&BondedKernel::<_, S, O, B, X, false, DAMPED> { img: p, dt, reads, stiffness, ref_overlap, beta, relax }),
    }
}

/// Linear plus parallel-bond forces for the bonded contacts `0..bonds.len()`.
pub fn bonded_forces(w: &mut World) {
    if let Some(r) = w.bonds.relaxation.as_mut() {
        r.prepare(w.dt);
    }
    let nb = w.bonds.len();
    let (period, dt) = (w.period, w.dt);
    let (view, reads, st) = split(w);
    let span = SpanOutput {
        out: &mut st.out[..nb],
        free: &mut [],
        shear: &mut st.shear[..nb],
        state: st.state,
        broken: st.broken,
        memory: st.memory,
    };
    with_bonded_kernel(period, dt, reads, |kernel| par_bonded(&view, kernel, span));
}

/// Runs a bonded kernel over the bonded contacts (`0..out.len()`) in
/// parallel chunks.
fn par_bonded(view: &DiskView, kernel: &dyn ContactSpan, span: SpanOutput) {
    let SpanOutput { out, shear, state, broken, memory, .. } = span;
    let size = chunk_len(out.len());
    // Each chunk's bonds' memory: `width` numbers a bond (none without
    // mechanisms, when each chunk's is empty).
    let width = memory.len() / out.len().max(1);
    let memory = if width == 0 {
        rayon::iter::Either::Left((0..out.len().div_ceil(size)).into_par_iter().map(|_| -> &mut [f64] { &mut [] }))
    } else {
        rayon::iter::Either::Right(memory.par_chunks_mut(size * width))
    };
    out.par_chunks_mut(size)
        .zip(shear.par_chunks_mut(size))
        .zip(state.par_chunks_mut(size))
        .zip(broken.par_chunks_mut(size))
        .zip(memory)
        .enumerate()
        .for_each(|(chunk, ((((out, shear), state), broken), memory))| {
            kernel.run(view, 0, chunk * size, SpanOutput { out, free: &mut [], shear, state, broken, memory })
        });
}

impl<I: Image, S: SetOf + ?Sized, O: OverlapOf + ?Sized, B: OverlapOf + ?Sized, X: Relax, const BREAKABLE: bool, const DAMPED: bool>
    ContactSpan for BondedKernel<'_, I, S, O, B, X, BREAKABLE, DAMPED>
{
    fn run(&self, view: &DiskView, d0: usize, k0: usize, span: SpanOutput) {
        let SpanOutput { out, shear, state, broken, memory, .. } = span;
        let width = self.relax.width();
        let memory = if X::ON { &mut memory[..width * out.len()] } else { memory };
        let (dt, c) = (self.dt, &self.reads);
        let end = k0 + out.len();
        let (ci, cj, ref_overlap) = (&c.ci[k0..end], &c.cj[k0..end], self.ref_overlap.cut(k0..end));
        let beta = self.beta.cut(k0..end);
        let (shear, state) = (&mut shear[..out.len()], &mut state[..out.len()]);
        let broken = if BREAKABLE { &mut broken[..out.len()] } else { broken };
        let view = &even(view);
        for l in 0..out.len() {
            let k = k0 + l;
            let (i, j) = (ci[l] as usize - d0, cj[l] as usize - d0);
            assert!(i < view.x.len() && j < view.x.len());
            let [kn, ks, mu, kna, ksa, kni] = self.stiffness.at(k);
            let (n, overlap, vn, vt) = kinematics(view, &self.img, i, j);
            let (mut fnormal, mut fs, mut moment) = (0.0, 0.0, 0.0);
            if !BREAKABLE || !broken[l] {
                // Intact: the linear spring is two-sided about the bonding
                // state and the bond holds it against sliding. The normal
                // force comes from the change of overlap, not summed from
                // `vn dt`: that sum over-counts the stretch by (sideways
                // relative step)^2 / 2d every step, as the normal turns, a
                // self-stress growing with time. The contact's and the
                // bond's shear springs take the same increments, so one sum
                // holds both (`state[0]`, with ks + kbs Ab): the contact's
                // own shear slot is neither read nor written while the bond
                // holds.
                let stretch = overlap - ref_overlap.at(l);
                let st = &mut state[l];
                st[0] -= (ks + ksa) * vt * dt;
                st[1] -= kni * (view.spin[j] - view.spin[i]) * dt;
                let failed =
                    if BREAKABLE { c.strength.and_then(|s| s.fails(k, kna * stretch, bond_share(st[0], ks, ksa), st[1])) } else { None };
                if let Some(mode) = failed {
                    broken[l] = true;
                    // A broken bond's state is not read again: it keeps how it broke.
                    *st = [mode.mark(), 0.0];
                    shear[l] = 0.0;
                    if X::ON {
                        memory[l * width..(l + 1) * width].fill(0.0);
                    }
                } else {
                    fnormal = (kn + kna) * stretch;
                    fs = st[0];
                    moment = st[1];
                    if X::ON {
                        // The springs give back their mechanisms' `sum z`.
                        let back = self.relax.relax(k, &mut memory[l * width..(l + 1) * width], [fnormal, fs, moment]);
                        fnormal += back[0];
                        fs += back[1];
                        moment += back[2];
                    }
                    if DAMPED {
                        // The dashpots beside the springs (not in the bond's
                        // state, nor in its strength test).
                        let b = beta.at(l);
                        fnormal -= b * (kn + kna) * vn;
                        fs -= b * (ks + ksa) * vt;
                        moment -= b * kni * (view.spin[j] - view.spin[i]);
                    }
                }
            }
            if BREAKABLE && broken[l] {
                fnormal = linear_force(overlap, vt, dt, kn, ks, mu, &mut shear[l]);
                fs = shear[l];
                if DAMPED && overlap > 0.0 {
                    fnormal -= beta.at(l) * kn * vn;
                    fs -= beta.at(l) * ks * vt;
                }
            }
            out[l] = [fnormal * n[0] - fs * n[1], fnormal * n[1] + fs * n[0], -view.radius(i) * fs - moment, -view.radius(j) * fs + moment];
        }
    }
}

/// The bond's part of an intact bond's shear force `total` (the contact's
/// spring ks and the bond's kbs Ab share it by stiffness).
#[inline(always)]
pub fn bond_share(total: f64, ks: f64, ksa: f64) -> f64 {
    if ks + ksa > 0.0 {
        total * (ksa / (ks + ksa))
    } else {
        0.0
    }
}

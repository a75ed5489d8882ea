//! Per-contact forces in parallel into the flat contact list, then a gather
//! per disk in fixed adjacency order: bit-identical on any thread count.

use rayon::prelude::*;

use super::contact_law::{geometry, kinematics, linear_force, relative_velocity, DiskView};
use crate::model::contacts::{BondSet, BondStiffness, BondStrengths, J_BIT};
use crate::model::period::{Image, Open};
use crate::model::World;

use super::chunk_len;

/// Linear contact forces for the unbonded contacts `first..`. In a
/// periodic model only the wrapped tail takes the minimum image: on every
/// other pair it would be wasted work.
pub fn unbonded_forces(w: &mut World, first: usize) {
    let n = w.contacts.len();
    match w.period {
        Some(p) => {
            let wrap = w.contacts.wrapped_from.clamp(first, n);
            unbonded_kernel(w, first..wrap, &Open);
            unbonded_kernel(w, wrap..n, &p);
        }
        None => unbonded_kernel(w, first..n, &Open),
    }
}

fn unbonded_kernel(w: &mut World, range: std::ops::Range<usize>, img: &impl Image) {
    let first = range.start;
    let dt = w.dt;
    let d = &w.disks;
    let view = DiskView { x: &d.x, y: &d.y, vx: &d.vx, vy: &d.vy, spin: &d.spin, r: &d.r };
    let c = &mut w.contacts;
    let p = first - c.bonded;
    let (ci, cj, kn, ks, mu) = (&c.i[first..], &c.j[first..], &c.kn[p..], &c.ks[p..], &c.friction[p..]);
    let size = chunk_len(range.len());
    c.out[range.clone()].par_chunks_mut(size).zip(c.shear[range].par_chunks_mut(size)).enumerate().for_each(|(chunk, (out, shear))| {
        let base = chunk * size;
        for l in 0..out.len() {
            let k = base + l;
            let (i, j) = (ci[k] as usize, cj[k] as usize);
            let (n, overlap) = geometry(&view, img, i, j);
            if overlap <= 0.0 {
                // A neighbour within the skin but not touching.
                shear[l] = 0.0;
                out[l] = [0.0; 4];
                continue;
            }
            let (_vn, vt) = relative_velocity(&view, i, j, n);
            let fnormal = linear_force(overlap, vt, dt, kn[k], ks[k], mu[k], &mut shear[l]);
            let fs = shear[l];
            out[l] = [fnormal * n[0] - fs * n[1], fnormal * n[1] + fs * n[0], -view.r[i] * fs, -view.r[j] * fs];
        }
    });
}

/// Stiffnesses of bonded contact `k` (a `BondSet`), so that the kernel is
/// compiled once for a shared set and once for per-bond sets.
trait SetOf: Sync {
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

/// What the bonded kernel reads besides the disks and the stiffnesses.
struct BondedInput<'a> {
    dt: f64,
    ci: &'a [u32],
    cj: &'a [u32],
    ref_overlap: &'a [f64],
    strength: Option<&'a BondStrengths>,
}

/// What it writes.
struct BondedOutput<'a> {
    out: &'a mut [[f64; 4]],
    shear: &'a mut [f64],
    state: &'a mut [[f64; 2]],
    broken: &'a mut [bool],
}

/// Linear plus parallel-bond forces for the bonded contacts `0..bonds.len()`.
pub fn bonded_forces(w: &mut World) {
    let nb = w.bonds.len();
    let d = &w.disks;
    let view = DiskView { x: &d.x, y: &d.y, vx: &d.vx, vy: &d.vy, spin: &d.spin, r: &d.r };
    let (c, b) = (&mut w.contacts, &mut w.bonds);
    let input = BondedInput { dt: w.dt, ci: &c.i[..nb], cj: &c.j[..nb], ref_overlap: &b.ref_overlap, strength: b.strength.as_ref() };
    let output = BondedOutput { out: &mut c.out[..nb], shear: &mut c.shear[..nb], state: &mut b.state, broken: &mut b.broken };
    // Stiffnesses from registers instead of per-bond sets when every bond
    // shares one; without strengths no bond can break, and the kernel has
    // no broken-bond path to test for (20-30 % of this stage on one thread).
    match &b.stiffness {
        BondStiffness::Uniform(u) => bonded_kernel_for(&view, w.period, &input, u, output),
        BondStiffness::PerBond(v) => bonded_kernel_for(&view, w.period, &input, v.as_slice(), output),
    }
}

/// The bonded kernel compiled for the image (open or periodic) and for
/// whether a bond can break at all.
fn bonded_kernel_for(
    view: &DiskView,
    period: Option<crate::model::Period>,
    input: &BondedInput,
    stiffness: &(impl SetOf + ?Sized),
    output: BondedOutput,
) {
    match (period, input.strength.is_some()) {
        (None, true) => bonded_kernel::<true>(view, &Open, input, stiffness, output),
        (None, false) => bonded_kernel::<false>(view, &Open, input, stiffness, output),
        (Some(p), true) => bonded_kernel::<true>(view, &p, input, stiffness, output),
        (Some(p), false) => bonded_kernel::<false>(view, &p, input, stiffness, output),
    }
}

fn bonded_kernel<const BREAKABLE: bool>(
    view: &DiskView,
    img: &impl Image,
    input: &BondedInput,
    stiffness: &(impl SetOf + ?Sized),
    output: BondedOutput,
) {
    let BondedInput { dt, ci, cj, ref_overlap, strength } = *input;
    let BondedOutput { out, shear, state, broken } = output;
    let size = chunk_len(out.len());
    out.par_chunks_mut(size)
        .zip(shear.par_chunks_mut(size))
        .zip(state.par_chunks_mut(size))
        .zip(broken.par_chunks_mut(size))
        .enumerate()
        .for_each(|(chunk, (((out, shear), state), broken))| {
            let base = chunk * size;
            for l in 0..out.len() {
                let k = base + l;
                let (i, j) = (ci[k] as usize, cj[k] as usize);
                let [kn, ks, mu, kna, ksa, kni] = stiffness.at(k);
                let (n, overlap, _vn, vt) = kinematics(view, img, i, j);
                let (mut fnormal, mut fs, mut moment) = (0.0, 0.0, 0.0);
                if !BREAKABLE || !broken[l] {
                    // Intact: the linear spring is two-sided about the
                    // bonding state and the bond holds it against sliding.
                    // The normal force comes from the change of overlap, not
                    // summed from `vn dt`: that sum over-counts the stretch
                    // by (sideways relative step)^2 / 2d every step, as the
                    // normal turns, a self-stress growing with time.
                    // The contact's and the bond's shear springs take the
                    // same increments, so one sum holds both (`state[0]`,
                    // with ks + kbs Ab): the contact's own shear slot is
                    // neither read nor written while the bond holds.
                    let stretch = overlap - ref_overlap[k];
                    let st = &mut state[l];
                    st[0] -= (ks + ksa) * vt * dt;
                    st[1] -= kni * (view.spin[j] - view.spin[i]) * dt;
                    if BREAKABLE && strength.is_some_and(|s| s.fails(k, kna * stretch, bond_share(st[0], ks, ksa), st[1])) {
                        broken[l] = true;
                        *st = [0.0; 2];
                        shear[l] = 0.0;
                    } else {
                        fnormal = (kn + kna) * stretch;
                        fs = st[0];
                        moment = st[1];
                    }
                }
                if BREAKABLE && broken[l] {
                    fnormal = linear_force(overlap, vt, dt, kn, ks, mu, &mut shear[l]);
                    fs = shear[l];
                }
                out[l] = [fnormal * n[0] - fs * n[1], fnormal * n[1] + fs * n[0], -view.r[i] * fs - moment, -view.r[j] * fs + moment];
            }
        });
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

/// Sums each disk's contact forces in adjacency order and overwrites the
/// disk force and torque arrays.
pub fn gather(w: &mut World) {
    let c = &w.contacts;
    let d = &mut w.disks;
    let (start, adj, out) = (&c.adj_start, &c.adj, &c.out);
    let size = chunk_len(d.len());
    d.fx.par_chunks_mut(size).zip(d.fy.par_chunks_mut(size)).zip(d.torque.par_chunks_mut(size)).enumerate().for_each(
        |(chunk, ((fx, fy), tq))| {
            let base = chunk * size;
            for l in 0..fx.len() {
                [fx[l], fy[l], tq[l]] = disk_force(start, adj, out, base + l);
            }
        },
    );
}

/// Force and torque on `disk`: its contacts' outputs summed in adjacency order.
#[inline(always)]
pub fn disk_force(start: &[u32], adj: &[u32], out: &[[f64; 4]], disk: usize) -> [f64; 3] {
    let (mut sx, mut sy, mut st) = (0.0, 0.0, 0.0);
    for &e in &adj[start[disk] as usize..start[disk + 1] as usize] {
        let o = &out[(e & !J_BIT) as usize];
        // Branch-free (the i/j pattern of a random pack defeats
        // prediction); `a + (-1) b` is `a - b` to the bit.
        let is_j = (e >> 31) as usize;
        let sign = if is_j == 1 { 1.0 } else { -1.0 };
        sx += sign * o[0];
        sy += sign * o[1];
        st += o[2 + is_j];
    }
    [sx, sy, st]
}

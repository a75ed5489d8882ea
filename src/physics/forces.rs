//! Per-contact forces in parallel into the flat contact list, then a gather
//! per disk in fixed adjacency order: bit-identical on any thread count.

use rayon::prelude::*;

use super::contact_law::{geometry, kinematics, linear_force, relative_velocity, DiskView};
use crate::model::contacts::J_BIT;
use crate::model::World;

const CHUNK: usize = 2048;

/// Linear contact forces for the unbonded contacts `first..`.
pub fn unbonded_forces(w: &mut World, first: usize) {
    let dt = w.dt;
    let d = &w.disks;
    let view = DiskView { x: &d.x, y: &d.y, vx: &d.vx, vy: &d.vy, spin: &d.spin, r: &d.r };
    let c = &mut w.contacts;
    let (ci, cj, kn, ks, mu) = (&c.i[first..], &c.j[first..], &c.kn[first..], &c.ks[first..], &c.friction[first..]);
    c.out[first..].par_chunks_mut(CHUNK).zip(c.shear[first..].par_chunks_mut(CHUNK)).enumerate().for_each(|(chunk, (out, shear))| {
        let base = chunk * CHUNK;
        for l in 0..out.len() {
            let k = base + l;
            let (i, j) = (ci[k] as usize, cj[k] as usize);
            let (n, overlap) = geometry(&view, i, j);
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

/// Linear plus parallel-bond forces for the bonded contacts `0..bonds.len()`.
pub fn bonded_forces(w: &mut World) {
    let dt = w.dt;
    let nb = w.bonds.len();
    let d = &w.disks;
    let view = DiskView { x: &d.x, y: &d.y, vx: &d.vx, vy: &d.vy, spin: &d.spin, r: &d.r };
    let c = &mut w.contacts;
    let b = &mut w.bonds;
    let (ci, cj, kn, ks, mu) = (&c.i[..nb], &c.j[..nb], &c.kn[..nb], &c.ks[..nb], &c.friction[..nb]);
    let (kna, ksa, kni, ref_overlap) = (&b.kn_area, &b.ks_area, &b.kn_inertia, &b.ref_overlap);
    let strength = b.strength.as_ref();
    c.out[..nb]
        .par_chunks_mut(CHUNK)
        .zip(c.shear[..nb].par_chunks_mut(CHUNK))
        .zip(b.state.par_chunks_mut(CHUNK))
        .zip(b.broken.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(chunk, (((out, shear), state), broken))| {
            let base = chunk * CHUNK;
            for l in 0..out.len() {
                let k = base + l;
                let (i, j) = (ci[k] as usize, cj[k] as usize);
                let (n, overlap, _vn, vt) = kinematics(&view, i, j);
                let (mut fnormal, mut fs, mut moment) = (0.0, 0.0, 0.0);
                if !broken[l] {
                    // Intact: the linear spring is two-sided about the
                    // bonding state and the bond holds it against sliding.
                    // The normal force comes from the change of overlap, not
                    // summed from `vn dt`: that sum over-counts the stretch
                    // by (sideways relative step)^2 / 2d every step, as the
                    // normal turns, a self-stress growing with time.
                    let stretch = overlap - ref_overlap[k];
                    shear[l] -= ks[k] * vt * dt;
                    let st = &mut state[l];
                    st[0] -= ksa[k] * vt * dt;
                    st[1] -= kni[k] * (view.spin[j] - view.spin[i]) * dt;
                    if strength.is_some_and(|s| s.fails(k, kna[k] * stretch, st[0], st[1])) {
                        broken[l] = true;
                        *st = [0.0; 2];
                        shear[l] = 0.0;
                    } else {
                        fnormal = (kn[k] + kna[k]) * stretch;
                        fs = shear[l] + st[0];
                        moment = st[1];
                    }
                }
                if broken[l] {
                    fnormal = linear_force(overlap, vt, dt, kn[k], ks[k], mu[k], &mut shear[l]);
                    fs = shear[l];
                }
                out[l] = [fnormal * n[0] - fs * n[1], fnormal * n[1] + fs * n[0], -view.r[i] * fs - moment, -view.r[j] * fs + moment];
            }
        });
}

/// Sums each disk's contact forces in adjacency order and overwrites the
/// disk force and torque arrays.
pub fn gather(w: &mut World) {
    let c = &w.contacts;
    let d = &mut w.disks;
    let (start, adj, out) = (&c.adj_start, &c.adj, &c.out);
    d.fx.par_chunks_mut(CHUNK).zip(d.fy.par_chunks_mut(CHUNK)).zip(d.torque.par_chunks_mut(CHUNK)).enumerate().for_each(
        |(chunk, ((fx, fy), tq))| {
            let base = chunk * CHUNK;
            for l in 0..fx.len() {
                let disk = base + l;
                let (mut sx, mut sy, mut st) = (0.0, 0.0, 0.0);
                for &e in &adj[start[disk] as usize..start[disk + 1] as usize] {
                    let o = &out[(e & !J_BIT) as usize];
                    if e & J_BIT != 0 {
                        sx += o[0];
                        sy += o[1];
                        st += o[3];
                    } else {
                        sx -= o[0];
                        sy -= o[1];
                        st += o[2];
                    }
                }
                fx[l] = sx;
                fy[l] = sy;
                tq[l] = st;
            }
        },
    );
}

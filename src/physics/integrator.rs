//! Central-difference integration (as PFC): `v(t+dt/2) = v(t-dt/2) + F dt/m`,
//! `x(t+dt) = x(t) + v(t+dt/2) dt`.

use rayon::prelude::*;

use crate::model::World;

use super::chunk_len;

/// The central-difference kick `v += F dt / m` (and the same for spin).
struct Kick<'a> {
    dt: f64,
    f: [&'a [f64]; 3],
    inv_m: [&'a [f64]; 3],
}

impl Kick<'_> {
    #[inline(always)]
    fn apply(&self, k: usize, vx: &mut f64, vy: &mut f64, spin: &mut f64) {
        *vx += self.dt * self.f[0][k] * self.inv_m[0][k];
        *vy += self.dt * self.f[1][k] * self.inv_m[1][k];
        *spin += self.dt * self.f[2][k] * self.inv_m[2][k];
    }
}

pub fn update_velocities(w: &mut World) {
    let d = &mut w.disks;
    let kick = Kick { dt: w.dt, f: [&d.fx, &d.fy, &d.torque], inv_m: [&d.inv_mx, &d.inv_my, &d.inv_i] };
    let size = chunk_len(d.len());
    d.vx.par_chunks_mut(size).zip(d.vy.par_chunks_mut(size)).zip(d.spin.par_chunks_mut(size)).enumerate().for_each(
        |(chunk, ((vx, vy), w))| {
            let base = chunk * size;
            for l in 0..vx.len() {
                kick.apply(base + l, &mut vx[l], &mut vy[l], &mut w[l]);
            }
        },
    );
}

/// Velocity and position update in one pass, when no stage acts between them.
pub fn update_velocities_and_positions(w: &mut World) {
    let dt = w.dt;
    let d = &mut w.disks;
    let kick = Kick { dt, f: [&d.fx, &d.fy, &d.torque], inv_m: [&d.inv_mx, &d.inv_my, &d.inv_i] };
    let size = chunk_len(d.len());
    let fastest2 =
        d.vx.par_chunks_mut(size)
            .zip(d.vy.par_chunks_mut(size))
            .zip(d.spin.par_chunks_mut(size))
            .zip(d.x.par_chunks_mut(size).zip(d.y.par_chunks_mut(size)))
            .enumerate()
            .map(|(chunk, (((vx, vy), w), (x, y)))| {
                let base = chunk * size;
                for l in 0..vx.len() {
                    kick.apply(base + l, &mut vx[l], &mut vy[l], &mut w[l]);
                    x[l] += dt * vx[l];
                    y[l] += dt * vy[l];
                }
                fastest_squared(vx, vy)
            })
            .reduce(|| 0.0, f64::max);
    w.travel += dt * fastest2.sqrt();
}

/// Gather and the fused update in one pass over the disks, when no stage
/// adds forces between them: each disk's force is summed and used at once,
/// and stored in the disk force arrays only when `store_forces` (a monitor
/// records them; otherwise the writes are a tenth of the pass's memory
/// traffic for nothing). The same bits as `forces::gather` followed by
/// `update_velocities_and_positions`.
pub fn gather_and_integrate(w: &mut World, store_forces: bool) {
    if store_forces {
        gather_and_integrate_with::<true>(w)
    } else {
        gather_and_integrate_with::<false>(w)
    }
}

fn gather_and_integrate_with<const STORE: bool>(w: &mut World) {
    let dt = w.dt;
    let c = &w.contacts;
    let (start, adj, out) = (&c.adj_start, &c.adj, &c.out);
    let d = &mut w.disks;
    let inv_m = [&d.inv_mx, &d.inv_my, &d.inv_i];
    let size = chunk_len(d.len());
    let fastest2 =
        d.fx.par_chunks_mut(size)
            .zip(d.fy.par_chunks_mut(size))
            .zip(d.torque.par_chunks_mut(size))
            .zip(d.vx.par_chunks_mut(size).zip(d.vy.par_chunks_mut(size)).zip(d.spin.par_chunks_mut(size)))
            .zip(d.x.par_chunks_mut(size).zip(d.y.par_chunks_mut(size)))
            .enumerate()
            .map(|(chunk, ((((fx, fy), tq), ((vx, vy), spin)), (x, y)))| {
                let base = chunk * size;
                for l in 0..fx.len() {
                    let k = base + l;
                    let f = crate::physics::forces::disk_force(start, adj, out, k);
                    if STORE {
                        [fx[l], fy[l], tq[l]] = f;
                    }
                    vx[l] += dt * f[0] * inv_m[0][k];
                    vy[l] += dt * f[1] * inv_m[1][k];
                    spin[l] += dt * f[2] * inv_m[2][k];
                    x[l] += dt * vx[l];
                    y[l] += dt * vy[l];
                }
                fastest_squared(vx, vy)
            })
            .reduce(|| 0.0, f64::max);
    w.travel += dt * fastest2.sqrt();
}

/// Largest `vx^2 + vy^2`, in four explicit lanes so that it vectorises
/// (a plain max-reduction does not: the compiler may not reorder it). A NaN
/// is passed over: the stability watch reports those.
fn fastest_squared(vx: &[f64], vy: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 4];
    let (cx, cy) = (vx.chunks_exact(4), vy.chunks_exact(4));
    let (rx, ry) = (cx.remainder(), cy.remainder());
    for (a, b) in cx.zip(cy) {
        for k in 0..4 {
            let s = a[k] * a[k] + b[k] * b[k];
            lanes[k] = if s > lanes[k] { s } else { lanes[k] };
        }
    }
    for (a, b) in rx.iter().zip(ry) {
        lanes[0] = lanes[0].max(a * a + b * b);
    }
    lanes.into_iter().fold(0.0, f64::max)
}

pub fn update_positions(w: &mut World) {
    let dt = w.dt;
    let d = &mut w.disks;
    let (vx, vy) = (&d.vx, &d.vy);
    let size = chunk_len(d.len());
    let fastest2 =
        d.x.par_chunks_mut(size)
            .zip(d.y.par_chunks_mut(size))
            .enumerate()
            .map(|(chunk, (x, y))| {
                let base = chunk * size;
                let (vx, vy) = (&vx[base..base + x.len()], &vy[base..base + x.len()]);
                for l in 0..x.len() {
                    x[l] += dt * vx[l];
                    y[l] += dt * vy[l];
                }
                fastest_squared(vx, vy)
            })
            .reduce(|| 0.0, f64::max);
    w.travel += dt * fastest2.sqrt();
}

/// PFC local damping: each force component reduced by `alpha |F|` against
/// the velocity's sign.
pub fn local_damping(w: &mut World, alpha: f64) {
    let d = &mut w.disks;
    let damp = |f: &mut f64, v: f64| {
        if v != 0.0 {
            *f -= alpha * f.abs() * v.signum();
        }
    };
    for k in 0..d.len() {
        damp(&mut d.fx[k], d.vx[k]);
        damp(&mut d.fy[k], d.vy[k]);
        damp(&mut d.torque[k], d.spin[k]);
    }
}

/// Semi-implicit dashpot `F = -c v` on one degree of freedom, applied after
/// the explicit update produced `v_explicit = v_old + dt F_other / m`:
/// `v_new = ((1 - a) v_old + dt F_other / m) / (1 + a)`, `a = c dt / (2 m)`,
/// stable for every `c` (physics.md §3).
#[inline(always)]
pub fn dashpot(v_explicit: f64, f_other: f64, inv_m: f64, c: f64, dt: f64) -> f64 {
    let v_old = v_explicit - dt * f_other * inv_m;
    let a = 0.5 * c * dt * inv_m;
    (v_explicit - a * v_old) / (1.0 + a)
}

//! Central-difference integration (as PFC): `v(t+dt/2) = v(t-dt/2) + F dt/m`,
//! `x(t+dt) = x(t) + v(t+dt/2) dt`.

use rayon::prelude::*;

use crate::model::World;
use crate::physics::contact_law::DiskView;
use crate::physics::forces::{disk_force_of, entry_lists, ForceRecords, Records, BOTH_KINDS, ONLY_BONDED, ONLY_FREE};

use super::chunk_len;

/// The central-difference kick `v += F dt / m` (and the same for spin).
struct Kick<'a> {
    dt: f64,
    f: [&'a [f64]; 3],
    inv_m: [&'a [f64]; 3],
}

impl<'a> Kick<'a> {
    /// The kick for disks `base..base + len`, indexed from 0: every array
    /// cut to the span, so that one bound covers all reads.
    fn span(&self, base: usize, len: usize) -> Kick<'a> {
        let cut = |a: &'a [f64]| &a[base..base + len];
        Kick { dt: self.dt, f: self.f.map(cut), inv_m: self.inv_m.map(cut) }
    }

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
            let n = vx.len();
            let (kick, vy, w) = (kick.span(chunk * size, n), &mut vy[..n], &mut w[..n]);
            for l in 0..n {
                kick.apply(l, &mut vx[l], &mut vy[l], &mut w[l]);
            }
        },
    );
}

/// The central-difference update (velocity, spin, then position) of the
/// listed disks alone; returns the fastest one's `vx^2 + vy^2`.
pub fn update_disks(w: &mut World, disks: &[u32]) -> f64 {
    let dt = w.dt;
    let d = &mut w.disks;
    let kick = Kick { dt, f: [&d.fx, &d.fy, &d.torque], inv_m: [&d.inv_mx, &d.inv_my, &d.inv_i] };
    let mut fastest2 = 0.0f64;
    for &k in disks {
        let k = k as usize;
        kick.apply(k, &mut d.vx[k], &mut d.vy[k], &mut d.spin[k]);
        d.x[k] += dt * d.vx[k];
        d.y[k] += dt * d.vy[k];
        fastest2 = fastest2.max(d.vx[k] * d.vx[k] + d.vy[k] * d.vy[k]);
    }
    fastest2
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
                let n = vx.len();
                let (kick, vy, w, x, y) = (kick.span(chunk * size, n), &mut vy[..n], &mut w[..n], &mut x[..n], &mut y[..n]);
                for l in 0..n {
                    kick.apply(l, &mut vx[l], &mut vy[l], &mut w[l]);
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
/// `update_velocities_and_positions`. `masses`: how the inverse masses are
/// read (`InverseMasses::of`).
pub fn gather_and_integrate(w: &mut World, store_forces: bool, masses: InverseMasses) {
    if store_forces {
        gather_and_integrate_with::<true>(w, masses)
    } else {
        gather_and_integrate_with::<false>(w, masses)
    }
}

/// How the fused gather and update reads the disks' inverse masses (x, y,
/// rotation), which are set when a scene compiles and not changed by the
/// step. Each form gives the same bits; the fewer arrays, the less memory
/// traffic on a model larger than the cache.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InverseMasses {
    /// The same for every disk (equal disks, fixed alike: the paper's
    /// bar), from registers.
    Uniform([f64; 3]),
    /// x and y the same for each disk (no disk fixed in one direction
    /// only: random packs), from two arrays.
    Isotropic,
    /// From three arrays.
    PerDisk,
}

impl InverseMasses {
    /// The form that holds for `d`.
    pub fn of(d: &crate::model::Disks) -> InverseMasses {
        use super::same_value;
        if let (Some(mx), Some(my), Some(i)) = (same_value(&d.inv_mx), same_value(&d.inv_my), same_value(&d.inv_i)) {
            InverseMasses::Uniform([mx, my, i])
        } else if !d.inv_mx.is_empty() && d.inv_mx.iter().zip(&d.inv_my).all(|(x, y)| x.to_bits() == y.to_bits()) {
            InverseMasses::Isotropic
        } else {
            InverseMasses::PerDisk
        }
    }
}

fn gather_and_integrate_with<const STORE: bool>(w: &mut World, masses: InverseMasses) {
    let (reads, span) = GatherReads::split(w.dt, &w.contacts.adj_start, &w.contacts.adj, &mut w.disks, masses);
    let out = ForceRecords::of(&w.contacts);
    let size = chunk_len(span.x.len());
    let fastest2 = span.par_chunks(size).enumerate().map(|(chunk, s)| reads.span::<STORE>(&out, chunk * size, s)).reduce(|| 0.0, f64::max);
    w.travel += w.dt * fastest2.sqrt();
}

/// The disk arrays the fused gather and update writes, for the disks from
/// some `d0` on.
pub struct DiskSpan<'a> {
    pub fx: &'a mut [f64],
    pub fy: &'a mut [f64],
    pub tq: &'a mut [f64],
    pub vx: &'a mut [f64],
    pub vy: &'a mut [f64],
    pub spin: &'a mut [f64],
    pub x: &'a mut [f64],
    pub y: &'a mut [f64],
}

impl<'a> DiskSpan<'a> {
    /// The span cut into consecutive spans of `size` disks (the last shorter).
    pub fn par_chunks(self, size: usize) -> impl IndexedParallelIterator<Item = DiskSpan<'a>> {
        let DiskSpan { fx, fy, tq, vx, vy, spin, x, y } = self;
        fx.par_chunks_mut(size)
            .zip(fy.par_chunks_mut(size))
            .zip(tq.par_chunks_mut(size))
            .zip(vx.par_chunks_mut(size).zip(vy.par_chunks_mut(size)).zip(spin.par_chunks_mut(size)))
            .zip(x.par_chunks_mut(size).zip(y.par_chunks_mut(size)))
            .map(|((((fx, fy), tq), ((vx, vy), spin)), (x, y))| DiskSpan { fx, fy, tq, vx, vy, spin, x, y })
    }

    /// What a force kernel reads of these disks (`r` from the same disk on;
    /// `one_r` as in `DiskView`).
    pub fn view<'b>(&'b self, r: &'b [f64], one_r: Option<f64>) -> DiskView<'b> {
        DiskView { x: self.x, y: self.y, vx: self.vx, vy: self.vy, spin: self.spin, r, one_r }
    }

    /// Disks `range` of this span (indices relative to its start).
    pub fn sub(&mut self, range: std::ops::Range<usize>) -> DiskSpan<'_> {
        DiskSpan {
            fx: &mut self.fx[range.clone()],
            fy: &mut self.fy[range.clone()],
            tq: &mut self.tq[range.clone()],
            vx: &mut self.vx[range.clone()],
            vy: &mut self.vy[range.clone()],
            spin: &mut self.spin[range.clone()],
            x: &mut self.x[range.clone()],
            y: &mut self.y[range],
        }
    }
}

/// What the fused gather and update reads besides the force records: the
/// adjacency, the radii and the inverse masses, from disk 0.
pub struct GatherReads<'a> {
    pub dt: f64,
    /// Radii, for the force kernels and the unbonded contacts' torques
    /// (the update does not write them).
    pub r: &'a [f64],
    start: &'a [u32],
    adj: &'a [u32],
    inv_m: [&'a [f64]; 3],
    masses: InverseMasses,
}

/// Inverse masses of a span's disks, by the disk's place in the span.
trait InverseMass {
    fn at(&self, l: usize) -> [f64; 3];
}

struct PerDisk<'a>([&'a [f64]; 3]);

impl InverseMass for PerDisk<'_> {
    #[inline(always)]
    fn at(&self, l: usize) -> [f64; 3] {
        [self.0[0][l], self.0[1][l], self.0[2][l]]
    }
}

/// x and y from one array, rotation from another.
struct Isotropic<'a>([&'a [f64]; 2]);

impl InverseMass for Isotropic<'_> {
    #[inline(always)]
    fn at(&self, l: usize) -> [f64; 3] {
        let m = self.0[0][l];
        [m, m, self.0[1][l]]
    }
}

struct Uniform([f64; 3]);

impl InverseMass for Uniform {
    #[inline(always)]
    fn at(&self, _: usize) -> [f64; 3] {
        self.0
    }
}

impl<'a> GatherReads<'a> {
    /// An adjacency (`start`, `adj`) and the disks' inverse masses, and
    /// every disk as a span.
    /// `masses` as for `gather_and_integrate`.
    pub fn split(
        dt: f64,
        start: &'a [u32],
        adj: &'a [u32],
        d: &'a mut crate::model::Disks,
        masses: InverseMasses,
    ) -> (GatherReads<'a>, DiskSpan<'a>) {
        let reads = GatherReads { dt, r: &d.r, start, adj, inv_m: [&d.inv_mx, &d.inv_my, &d.inv_i], masses };
        let span = DiskSpan {
            fx: &mut d.fx,
            fy: &mut d.fy,
            tq: &mut d.torque,
            vx: &mut d.vx,
            vy: &mut d.vy,
            spin: &mut d.spin,
            x: &mut d.x,
            y: &mut d.y,
        };
        (reads, span)
    }

    /// Gathers and integrates the disks `d0..d0 + span.x.len()`; returns
    /// their largest `|v|^2`. Disk forces are stored only when `STORE`.
    pub fn span<const STORE: bool>(&self, out: &(impl Records + ?Sized), d0: usize, span: DiskSpan) -> f64 {
        let m = span.x.len();
        let cut = |a: &'a [f64]| &a[d0..d0 + m];
        match self.masses {
            InverseMasses::Uniform(u) => self.span_kinds::<STORE>(out, d0, span, &Uniform(u)),
            InverseMasses::Isotropic => self.span_kinds::<STORE>(out, d0, span, &Isotropic([cut(self.inv_m[0]), cut(self.inv_m[2])])),
            InverseMasses::PerDisk => self.span_kinds::<STORE>(out, d0, span, &PerDisk(self.inv_m.map(cut))),
        }
    }

    #[inline(always)]
    fn span_kinds<const STORE: bool>(&self, out: &(impl Records + ?Sized), d0: usize, span: DiskSpan, inv_m: &impl InverseMass) -> f64 {
        match out.kinds() {
            ONLY_BONDED => self.span_with::<STORE, ONLY_BONDED>(out, d0, span, inv_m),
            ONLY_FREE => self.span_with::<STORE, ONLY_FREE>(out, d0, span, inv_m),
            _ => self.span_with::<STORE, BOTH_KINDS>(out, d0, span, inv_m),
        }
    }

    #[inline(never)]
    fn span_with<const STORE: bool, const KINDS: u8>(
        &self,
        out: &(impl Records + ?Sized),
        d0: usize,
        span: DiskSpan,
        inv_m: &impl InverseMass,
    ) -> f64 {
        let DiskSpan { fx, fy, tq, vx, vy, spin, x, y } = span;
        // Every array cut to the span's length: one bound for all reads.
        let m = x.len();
        let (vx, vy, spin, y) = (&mut vx[..m], &mut vy[..m], &mut spin[..m], &mut y[..m]);
        let (fx, fy, tq) = if STORE { (&mut fx[..m], &mut fy[..m], &mut tq[..m]) } else { (fx, fy, tq) };
        let (start, r) = (&self.start[d0..d0 + m + 1], &self.r[d0..d0 + m]);
        let dt = self.dt;
        for (l, list) in entry_lists(start, self.adj).enumerate() {
            let f = disk_force_of::<KINDS>(list, out, r, l);
            if STORE {
                [fx[l], fy[l], tq[l]] = f;
            }
            let inv = inv_m.at(l);
            vx[l] += dt * f[0] * inv[0];
            vy[l] += dt * f[1] * inv[1];
            spin[l] += dt * f[2] * inv[2];
            x[l] += dt * vx[l];
            y[l] += dt * vy[l];
        }
        fastest_squared(vx, vy)
    }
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
/// stable for every `c` (docs/method.md §3).
#[inline(always)]
pub fn dashpot(v_explicit: f64, f_other: f64, inv_m: f64, c: f64, dt: f64) -> f64 {
    let v_old = v_explicit - dt * f_other * inv_m;
    let a = 0.5 * c * dt * inv_m;
    (v_explicit - a * v_old) / (1.0 + a)
}

#[cfg(test)]
mod tests {
    use super::InverseMasses;
    use crate::model::Disks;

    #[test]
    fn the_inverse_masses_take_the_fewest_arrays_that_hold_them() {
        let mut d = Disks::default();
        assert_eq!(InverseMasses::of(&d), InverseMasses::PerDisk);
        for k in 0..4 {
            d.push(k as f64, 0.0, 0.5, 2.0, 0);
        }
        assert_eq!(InverseMasses::of(&d), InverseMasses::Uniform([0.5, 0.5, 4.0]));
        d.push(9.0, 0.0, 0.7, 3.0, 0);
        assert_eq!(InverseMasses::of(&d), InverseMasses::Isotropic);
        // One disk fixed in y only: x and y differ there.
        d.inv_my[2] = 0.0;
        assert_eq!(InverseMasses::of(&d), InverseMasses::PerDisk);
    }
}

//! Critical time step of the central-difference scheme.

use crate::model::{Bonds, Contacts, Disks};

/// Fraction of the estimated limit used when `dt = auto`.
pub const DEFAULT_SAFETY: f64 = 0.8;

/// `min over disks of sqrt(m / sum k)` (translational, normal plus shear
/// springs of every contact and bond) and `sqrt(I / sum k_rot)` (rotational).
/// Dashpots are integrated semi-implicitly and do not limit it; boundary
/// springs (`extra`: disk, stiffness) are explicit and do.
pub fn stability_limit(disks: &Disks, contacts: &Contacts, bonds: &Bonds, extra: &[(u32, f64, f64)]) -> f64 {
    stability_limit_of(disks, contacts, bonds, extra, |_| true)
}

/// [`stability_limit`] over the disks `of` keeps.
pub fn stability_limit_of(disks: &Disks, contacts: &Contacts, bonds: &Bonds, extra: &[(u32, f64, f64)], of: impl Fn(usize) -> bool) -> f64 {
    // Per disk over its adjacency (contacts in ascending order, as a pass
    // over the contact list would add them), so no per-disk sums are held:
    // this runs at the memory peak of compiling.
    let mut extra: Vec<(u32, f64)> = extra.iter().map(|&(k, kx, ky)| (k, kx + ky)).collect();
    extra.sort_by_key(|e| e.0); // stable: a disk's springs stay in order
    let springs = |c: usize| -> (f64, f64, f64) {
        if c < contacts.bonded {
            let [kn, ks, _, kna, ksa, kni] = bonds.stiffness.at(c);
            ((kn + ks) + (kna + ksa), ks + ksa, kni)
        } else {
            let (kn, ks, _) = contacts.unbonded_params(c);
            (kn + ks, ks, 0.0)
        }
    };
    let mut next_extra = 0;
    let mut dt = f64::INFINITY;
    for d in 0..disks.len() {
        let (mut k_t, mut k_r) = (0.0, 0.0);
        while next_extra < extra.len() && extra[next_extra].0 as usize == d {
            k_t += extra[next_extra].1;
            next_extra += 1;
        }
        if !of(d) {
            continue;
        }
        for &e in &contacts.adj[contacts.adj_start[d] as usize..contacts.adj_start[d + 1] as usize] {
            let (kt, ks, kr) = springs((e & !crate::model::contacts::J_BIT) as usize);
            k_t += kt;
            k_r += ks * disks.r[d] * disks.r[d] + kr;
        }
        // A consistent-mass boundary disk moves with less than its mass.
        let mut m = disks.mass[d];
        for inv in [disks.inv_mx[d], disks.inv_my[d]] {
            if inv > 0.0 {
                m = m.min(1.0 / inv);
            }
        }
        if k_t > 0.0 {
            dt = dt.min((m / k_t).sqrt());
        }
        if k_r > 0.0 {
            dt = dt.min((disks.inertia(d) / k_r).sqrt());
        }
    }
    dt
}

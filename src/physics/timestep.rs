//! Critical time step of the central-difference scheme.

use crate::model::{Bonds, Contacts, Disks};

/// Fraction of the estimated limit used when `dt = auto`.
pub const DEFAULT_SAFETY: f64 = 0.8;

/// `min over disks of sqrt(m / sum k)` (translational, normal plus shear
/// springs of every contact and bond) and `sqrt(I / sum k_rot)` (rotational).
/// Dashpots are integrated semi-implicitly and do not limit it; boundary
/// springs (`extra`: disk, stiffness) are explicit and do.
pub fn stability_limit(disks: &Disks, contacts: &Contacts, bonds: &Bonds, extra: &[(u32, f64)]) -> f64 {
    let n = disks.len();
    let mut k_t = vec![0.0; n];
    for &(d, k) in extra {
        k_t[d as usize] += k;
    }
    let mut k_r = vec![0.0; n];
    for c in 0..contacts.len() {
        let (i, j) = (contacts.i[c] as usize, contacts.j[c] as usize);
        let (kt, ks, kr) = if c < contacts.bonded {
            let [kn, ks, _, kna, ksa, kni] = bonds.stiffness.at(c);
            ((kn + ks) + (kna + ksa), ks + ksa, kni)
        } else {
            let p = c - contacts.bonded;
            (contacts.kn[p] + contacts.ks[p], contacts.ks[p], 0.0)
        };
        k_t[i] += kt;
        k_t[j] += kt;
        k_r[i] += ks * disks.r[i] * disks.r[i] + kr;
        k_r[j] += ks * disks.r[j] * disks.r[j] + kr;
    }
    let mut dt = f64::INFINITY;
    for d in 0..n {
        // A consistent-mass boundary disk moves with less than its mass.
        let mut m = disks.mass[d];
        for inv in [disks.inv_mx[d], disks.inv_my[d]] {
            if inv > 0.0 {
                m = m.min(1.0 / inv);
            }
        }
        if k_t[d] > 0.0 {
            dt = dt.min((m / k_t[d]).sqrt());
        }
        if k_r[d] > 0.0 {
            dt = dt.min((disks.inertia[d] / k_r[d]).sqrt());
        }
    }
    dt
}

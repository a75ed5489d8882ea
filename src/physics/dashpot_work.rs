//! The work the bonds' dashpots (Rayleigh damping's `beta k`) and
//! relaxation mechanisms (frequency-independent damping), both in the
//! bonded kernel, did over a step, computed from the step's two
//! velocities apart from the kernel: the energy budget's account of what
//! the kernel's forces dissipate.

use super::contact_law::{kinematics, DiskView};
use crate::model::period::{Image, Open};
use crate::model::World;

/// The dashpots' work over the step: each bond's dashpot forces (a
/// broken one's contact's while it presses), from the velocities the kernel read (`old`: vx, vy and
/// spin before the update), times its relative motion at the step's mean
/// velocity (`mean`, the old and the updated one's mean) and dt, at the
/// positions the kernel read (`at`: x and y). Negative: the dashpots take
/// energy. Summed in bond order.
pub fn bond_dashpot_work(w: &World, at: [&[f64]; 2], old: [&[f64]; 3], mean: [&[f64]; 3]) -> f64 {
    match &w.period {
        Some(p) => work(w, at, old, mean, p),
        None => work(w, at, old, mean, &Open),
    }
}

fn work(w: &World, [x, y]: [&[f64]; 2], old: [&[f64]; 3], [mx, my, ms]: [&[f64]; 3], img: &impl Image) -> f64 {
    let d = &w.disks;
    let then = DiskView { x, y, vx: old[0], vy: old[1], spin: old[2], r: &d.r, one_r: None };
    let across = DiskView { x, y, vx: mx, vy: my, spin: ms, r: &d.r, one_r: None };
    let c = &w.contacts;
    let mut total = 0.0;
    if let Some(r) = w.bonds.relaxation.as_ref().filter(|r| r.active) {
        // The mechanisms' forces of the step (zero on a broken bond).
        for b in 0..w.bonds.len() {
            let [fnormal, fs, moment] = r.forces_of(b);
            if fnormal == 0.0 && fs == 0.0 && moment == 0.0 {
                continue;
            }
            let (_, _, vn_mean, vt_mean) = kinematics(&across, img, c.i[b] as usize, c.j[b] as usize);
            total += fnormal * vn_mean + fs * vt_mean + moment * (ms[c.j[b] as usize] - ms[c.i[b] as usize]);
        }
    }
    let Some(beta) = &w.bonds.beta else { return total * w.dt };
    for b in 0..w.bonds.len() {
        let bb = beta.at(b);
        if bb == 0.0 {
            continue;
        }
        let (i, j) = (c.i[b] as usize, c.j[b] as usize);
        let [kn, ks, _, kna, ksa, kni] = w.bonds.stiffness.at(b);
        let (_, overlap, vn, vt) = kinematics(&then, img, i, j);
        let (_, _, vn_mean, vt_mean) = kinematics(&across, img, i, j);
        if w.bonds.broken[b] {
            // A broken bond's contact keeps its dashpots while it presses.
            if overlap > 0.0 {
                total -= bb * (kn * vn * vn_mean + ks * vt * vt_mean);
            }
            continue;
        }
        let turn = old[2][j] - old[2][i];
        let turn_mean = ms[j] - ms[i];
        total -= bb * ((kn + kna) * vn * vn_mean + (ks + ksa) * vt * vt_mean + kni * turn * turn_mean);
    }
    total * w.dt
}

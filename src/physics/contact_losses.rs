//! What the contact law takes out of the model in a step, computed from
//! the state before and after the contact stages apart from the kernels
//! (the energy budget's friction and broken-bond accounts): a shear spring
//! capped by friction, a shear spring that lets go as its contact opens,
//! and a bond's strain energy as it breaks.

use super::contact_law::{kinematics, DiskView};
use crate::model::period::{Image, Open};
use crate::model::World;

/// The energy a contact's shear spring lost this step: capped by friction,
/// the friction force times the slip, the part of its elastic trial
/// `before - ks vt dt` beyond the cap (`|now| (|trial| - |now|) / ks`);
/// opened, all it held. `now` is its shear force after the step's update.
#[inline]
fn shear_loss(overlap: f64, vt: f64, dt: f64, ks: f64, before: f64, now: f64) -> f64 {
    if ks <= 0.0 {
        return 0.0;
    }
    if overlap <= 0.0 {
        return 0.5 * before * before / ks;
    }
    let trial = before - ks * vt * dt;
    if trial.abs() > now.abs() {
        now.abs() * (trial.abs() - now.abs()) / ks
    } else {
        0.0
    }
}

/// The unbonded contacts' shear losses this step (`before`: their shear
/// forces before the unbonded stage, from the first unbonded contact on),
/// the disks as the stage read them. Summed in contact order.
pub fn unbonded_shear_loss(w: &World, before: &[f64]) -> f64 {
    match &w.period {
        Some(p) => unbonded(w, before, p),
        None => unbonded(w, before, &Open),
    }
}

fn unbonded(w: &World, before: &[f64], img: &impl Image) -> f64 {
    let (c, view) = (&w.contacts, super::forces::disk_view(&w.disks));
    let first = c.bonded;
    let mut lost = 0.0;
    for (n, &was) in before.iter().enumerate().take(c.len() - first) {
        let k = first + n;
        let (_, ks, _) = c.unbonded_params(k);
        let (_, overlap, _, vt) = kinematics(&view, img, c.i[k] as usize, c.j[k] as usize);
        lost += shear_loss(overlap, vt, w.dt, ks, was, c.shear[k]);
    }
    lost
}

/// What the bonded stage took this step: the broken bonds' contacts'
/// shear losses (friction), and the strain energy of the bonds that broke
/// (their springs' energy at the state the step began with, less what
/// their contact holds with its shear spring new), from the bonds' state
/// (`state`), broken flags (`broken`) and contact shear (`shear`) before
/// the stage. Returns (friction, broken), summed in bond order.
pub fn bonded_losses(w: &World, state: &[[f64; 2]], broken: &[bool], shear: &[f64]) -> (f64, f64) {
    match &w.period {
        Some(p) => bonded(w, state, broken, shear, p),
        None => bonded(w, state, broken, shear, &Open),
    }
}

fn bonded(w: &World, state: &[[f64; 2]], broken: &[bool], shear: &[f64], img: &impl Image) -> (f64, f64) {
    let (c, b, view): (_, _, DiskView) = (&w.contacts, &w.bonds, super::forces::disk_view(&w.disks));
    let (mut friction, mut released) = (0.0, 0.0);
    for k in 0..b.len() {
        if !b.broken[k] {
            continue;
        }
        let [kn, ks, _, kna, ksa, kni] = b.stiffness.at(k);
        let (_, overlap, _, vt) = kinematics(&view, img, c.i[k] as usize, c.j[k] as usize);
        if broken[k] {
            friction += shear_loss(overlap, vt, w.dt, ks, shear[k], c.shear[k]);
            continue;
        }
        // At the half step the step began from (positions taken back by
        // dt/2), where the strain energy is measured: the scheme's spring
        // last acted over the step before, and what it held there is what
        // its breaking takes.
        let half = half_step_overlap(w, img, c.i[k] as usize, c.j[k] as usize);
        let stretch = half - b.ref_overlap.at(k);
        let part = |f: f64, k: f64| if k > 0.0 { 0.5 * f * f / k } else { 0.0 };
        let [s, m] = state[k];
        let held = 0.5 * (kn + kna) * stretch * stretch + part(s, ks + ksa) + part(m, kni);
        let contact = if half > 0.0 { 0.5 * kn * half * half } else { 0.0 };
        released += held - contact;
        friction += shear_loss(overlap, vt, w.dt, ks, 0.0, c.shear[k]);
    }
    (friction, released)
}

/// The overlap of disks `i` and `j` at the half step before the disks'
/// positions (taken back by dt/2 along their velocities).
fn half_step_overlap(w: &World, img: &impl Image, i: usize, j: usize) -> f64 {
    let (d, back) = (&w.disks, 0.5 * w.dt);
    let at = |k: usize| (d.x[k] - back * d.vx[k], d.y[k] - back * d.vy[k]);
    let ((xi, yi), (xj, yj)) = (at(i), at(j));
    let (dx, dy) = img.image(xj - xi, yj - yi);
    d.r[i] + d.r[j] - (dx * dx + dy * dy).sqrt()
}

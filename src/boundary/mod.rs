//! Artificial boundaries, one file per kind (each adds its stages through
//! `sides::add_side`), and the static-to-dynamic switch. `fixed` folds
//! into zero inverse masses and `free` is no stage at all.

pub mod absorbing_layer;
pub mod column_coupling;
pub mod dashpots;
pub mod fixed;
pub mod free_field;
pub mod sides;
pub mod stages;
pub mod static_switch;
pub mod viscous;
pub mod viscous_spring;

use crate::model::period::separation;
use crate::model::World;

/// The side disks a dashpot can hold: those with a bond or a touching
/// neighbour. A loose disk (no bond, no contact; a random pack can leave
/// one in a void at its edge) would take a dashpot and carry none of the
/// wave; it is left out, and the count is returned for `demwave plan`.
pub fn connected(disks: &[u32], w: &World) -> (Vec<u32>, usize) {
    let (d, c) = (&w.disks, &w.contacts);
    let mut held = vec![false; d.len()];
    for k in 0..c.i.len() {
        let (i, j) = (c.i[k] as usize, c.j[k] as usize);
        let touching = k < c.bonded || {
            let (dx, dy) = separation(w.period.as_ref(), d.x[j] - d.x[i], d.y[j] - d.y[i]);
            (dx * dx + dy * dy).sqrt() <= d.r[i] + d.r[j]
        };
        if touching {
            held[i] = true;
            held[j] = true;
        }
    }
    let kept: Vec<u32> = disks.iter().copied().filter(|&k| held[k as usize]).collect();
    let dropped = disks.len() - kept.len();
    (kept, dropped)
}

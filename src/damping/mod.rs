//! Material damping: what a scene's materials declare in their `damping`
//! blocks, as a stage of the step, and its effect on the stable step.
//!
//! Rayleigh damping `C = alpha M + beta K` (`rayleigh`): the damping
//! ratio `alpha / (2 w) + beta w / 2` at the angular frequency `w`. With
//! the same `alpha` and `beta` on every disk and spring of a material,
//! the particle model's equations of motion become `M a + C v + K u = f`
//! exactly, so a wave in it is the elastic one with `w^2` replaced by
//! `(w^2 - i w alpha) / (1 + i w beta)`: the closed forms of a
//! Kelvin-Voigt continuum with mass drag apply.
//!
//! Frequency-independent damping (`ratio` over a `band`): a generalized
//! Maxwell body on each bond spring (`constant_q`), stepped in the bonded
//! kernel.

mod constant_q;
mod rayleigh;

pub use constant_q::{begin_dynamic, constant_q};
pub use rayleigh::{rayleigh_stages, MassDrag, UnbondedDashpots};

use rayon::prelude::*;

use crate::model::World;
use crate::physics::chunk_len;
use crate::physics::forces::{disk_force_of, entry_lists, Records, BOTH_KINDS};

/// The stable step of the central difference with the damping ratio
/// `xi` at the highest frequency, over the undamped one's `2 / w_max`:
/// `sqrt(1 + xi^2) - xi`, taken as `1 / (sqrt(1 + xi^2) + xi)` (no
/// cancellation, and no overflow for a huge `xi`: the step then comes out
/// tiny, and the run's step count refuses it).
pub fn step_factor(xi: f64) -> f64 {
    1.0 / (xi.hypot(1.0) + xi)
}

/// Adds each disk's damping forces `records` (summed in its adjacency
/// order, as the contact forces are) to its force and torque.
pub(crate) fn add_to_disks<R: Records + Sync>(w: &mut World, records: &R) {
    let (c, d) = (&w.contacts, &mut w.disks);
    let size = chunk_len(d.len());
    let (start, adj, r) = (&c.adj_start, &c.adj, &d.r);
    d.fx.par_chunks_mut(size).zip(d.fy.par_chunks_mut(size)).zip(d.torque.par_chunks_mut(size)).enumerate().for_each(
        |(chunk, ((fx, fy), tq))| {
            let base = chunk * size;
            for (l, list) in entry_lists(&start[base..base + fx.len() + 1], adj).enumerate() {
                let [sx, sy, st] = disk_force_of::<BOTH_KINDS>(list, records, r, base + l);
                fx[l] += sx;
                fy[l] += sy;
                tq[l] += st;
            }
        },
    );
}

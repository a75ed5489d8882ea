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
//! Maxwell body on each bond spring (`ConstantQDamping`).

mod constant_q;
mod rayleigh;

pub use constant_q::ConstantQDamping;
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
/// order, as the contact forces are) and, with `drag` (each material's
/// `alpha`), the drag `alpha m v` to its force and torque. The drag's mass
/// is the one the update divides by (`1 / inv_m`: a held degree of
/// freedom takes none).
pub(crate) fn add_to_disks<R: Records + Sync>(w: &mut World, records: Option<&R>, drag: Option<&[f64]>) {
    if records.is_none() && drag.is_none() {
        return;
    }
    let (c, d) = (&w.contacts, &mut w.disks);
    let size = chunk_len(d.len());
    let (start, adj) = (&c.adj_start, &c.adj);
    let (r, material) = (&d.r, &d.material);
    let (v, inv_m) = ([&d.vx, &d.vy, &d.spin], [&d.inv_mx, &d.inv_my, &d.inv_i]);
    let drag = |k: usize, dof: usize| match drag {
        Some(alpha) if inv_m[dof][k] > 0.0 => alpha[material[k] as usize] * v[dof][k] / inv_m[dof][k],
        _ => 0.0,
    };
    d.fx.par_chunks_mut(size).zip(d.fy.par_chunks_mut(size)).zip(d.torque.par_chunks_mut(size)).enumerate().for_each(
        |(chunk, ((fx, fy), tq))| {
            let base = chunk * size;
            match records {
                Some(rec) => {
                    for (l, list) in entry_lists(&start[base..base + fx.len() + 1], adj).enumerate() {
                        let k = base + l;
                        let [sx, sy, st] = disk_force_of::<BOTH_KINDS>(list, rec, r, k);
                        fx[l] += sx - drag(k, 0);
                        fy[l] += sy - drag(k, 1);
                        tq[l] += st - drag(k, 2);
                    }
                }
                None => {
                    for l in 0..fx.len() {
                        let k = base + l;
                        fx[l] -= drag(k, 0);
                        fy[l] -= drag(k, 1);
                        tq[l] -= drag(k, 2);
                    }
                }
            }
        },
    );
}

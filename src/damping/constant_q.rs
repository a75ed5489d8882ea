//! Frequency-independent damping: a generalized Maxwell body on each
//! spring of the damped bonds (`scene::ConstantQ`), its memory variables
//! kept beside the bonds (`model::relaxation`) and stepped in the bonded
//! kernel's pass.

use crate::model::contacts::BondValues;
use crate::model::period::{Image, Open};
use crate::model::relaxation::{Mechanisms, Relaxation, ELASTIC};
use crate::model::World;
use crate::physics::contact_law::geometry;
use crate::physics::forces::disk_view;
use crate::scene::{ConstantQ, Scene};

/// Puts the mechanisms of `scene`'s frequency-independent materials on
/// their bonds in `w` (nothing if no bond is of one), each damped bond's
/// stiffness made its unrelaxed one so that the declared modulus holds
/// at the band's middle; returns the plan's note of them.
///
/// Each damped bond's springs give back `sum z_l` of their elastic forces
/// `F_el` (normal `(kn + kbn Ab) stretch`, shear, moment), `dz_l/dt = w_l
/// (Y_l (F_el - F_start) - z_l)` taken exactly over the step with `F_el`
/// at its end. A bond between two materials takes the more damped one's
/// mechanisms; unbonded contacts (and broken bonds) are elastic. After a
/// static stage, `F_start` is each bond's forces when the dynamic stage
/// began ([`begin_dynamic`]), so a state at rest under gravity does not
/// creep; without one the bonds start at rest unloaded (`F_start = 0`).
pub fn constant_q(scene: &Scene, w: &mut World) -> Option<String> {
    let fit_of: Vec<Option<ConstantQ>> = scene.materials.iter().map(|m| m.damping.and_then(|d| d.constant())).collect();
    if fit_of.iter().all(Option::is_none) {
        return None;
    }
    let fits: Vec<ConstantQ> = fit_of.iter().flatten().copied().collect();
    let index = |m: u16| fit_of[m as usize].map(|q| fits.iter().position(|f| *f == q).expect("listed") as u8);
    let (c, d) = (&w.contacts, &w.disks);
    let (mut bonds, mut fit) = (Vec::new(), Vec::new());
    let mut of_bond = vec![ELASTIC; w.bonds.len()];
    for (b, of_b) in of_bond.iter_mut().enumerate() {
        let (mi, mj) = (d.material[c.i[b] as usize], d.material[c.j[b] as usize]);
        let chosen = match (index(mi), index(mj)) {
            (Some(a), Some(b)) => Some(if fits[b as usize].ratio > fits[a as usize].ratio { b } else { a }),
            (a, b) => a.or(b),
        };
        if let Some(f) = chosen {
            bonds.push(b as u32);
            fit.push(f);
            *of_b = f;
        }
    }
    if bonds.is_empty() {
        // No bond of these materials: their contacts are elastic.
        return None;
    }
    unrelax(w, &bonds, &fit, &fits);
    let mechanisms = fits.iter().map(|q| Mechanisms { omega: q.omega, weight: q.weight }).collect();
    w.bonds.relaxation = Some(Relaxation::new(mechanisms, of_bond, scene.static_stage.is_some()));
    let lines: Vec<String> = scene
        .materials
        .iter()
        .filter_map(|m| m.damping.and_then(|d| d.constant()).map(|q| format!("material {}: {}", m.name, q.describe())))
        .collect();
    Some(format!(
        "material damping (frequency-independent): {}; on {} bonds, a generalized Maxwell body on each spring (normal, shear, moment){}, stepped in the bonded kernel; unbonded contacts elastic",
        lines.join("; "),
        bonds.len(),
        if scene.static_stage.is_some() { " acting on its change since the dynamic stage began" } else { "" }
    ))
}

/// The dynamic stage begins (after a static stage): each bond's mechanisms
/// start at rest from its forces now.
pub fn begin_dynamic(w: &mut World) {
    let Some(mut r) = w.bonds.relaxation.take() else { return };
    if !r.active {
        let start = |b: usize| match &w.period {
            Some(p) => elastic_forces(w, p, b),
            None => elastic_forces(w, &Open, b),
        };
        r.begin(start);
    }
    w.bonds.relaxation = Some(r);
}

/// Bond `b`'s springs' forces now: normal `(kn + kbn Ab) stretch`, shear, moment.
fn elastic_forces(w: &World, img: &impl Image, b: usize) -> [f64; 3] {
    let (c, bonds) = (&w.contacts, &w.bonds);
    let (_, overlap) = geometry(&disk_view(&w.disks), img, c.i[b] as usize, c.j[b] as usize);
    let [kn, _, _, kna, _, _] = bonds.stiffness.at(b);
    let [shear, moment] = bonds.state[b];
    [(kn + kna) * (overlap - bonds.ref_overlap.at(b)), shear, moment]
}

/// Scales the damped bonds' stiffness (contact and bond springs, not the
/// friction) to the unrelaxed one (`bonds` not empty).
fn unrelax(w: &mut World, bonds: &[u32], fit: &[u8], fits: &[ConstantQ]) {
    let scale = |set: &mut [f64; 6], s: f64| {
        for k in [0, 1, 3, 4, 5] {
            set[k] *= s;
        }
    };
    let nb = w.bonds.len();
    let all_one_fit = bonds.len() == nb && fit.iter().all(|&f| f == fit[0]);
    match &mut w.bonds.stiffness {
        BondValues::Uniform(set) if all_one_fit => scale(set, fits[fit[0] as usize].unrelaxed),
        stiffness => {
            let mut sets: Vec<[f64; 6]> = (0..nb).map(|b| stiffness.at(b)).collect();
            for (&b, &f) in bonds.iter().zip(fit) {
                scale(&mut sets[b as usize], fits[f as usize].unrelaxed);
            }
            *stiffness = BondValues::PerBond(sets);
        }
    }
}

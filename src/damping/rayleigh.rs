//! Rayleigh damping's stages: the dashpots of unbonded contacts (before
//! the velocity update) and the drag (after the positions). A bond's
//! dashpots are the bonded kernel's (`Bonds::beta`).

use rayon::prelude::*;

use super::add_to_disks;
use crate::localize::Localization;
use crate::model::contacts::BondValues;
use crate::model::period::{Image, Open};
use crate::model::{Contacts, World};
use crate::physics::chunk_len;
use crate::physics::contact_law::{geometry, relative_velocity, DiskView};
use crate::physics::forces::{disk_view, Records};
use crate::scene::Scene;
use crate::stage::{Context, Stage, StepError};

/// Rayleigh damping `C = alpha M + beta K` of the scene's materials: the
/// bonds' dashpots `beta k` in the bonded kernel (`Bonds::beta`, set in
/// `w`), the unbonded contacts' in [`UnbondedDashpots`] (only where a pack
/// is unbonded: in a bonded pack every touching pair is a bond), the drag
/// `alpha m v` in [`MassDrag`]. Nothing for an elastic scene.
pub fn rayleigh_stages(scene: &Scene, w: &mut World) -> (Option<UnbondedDashpots>, Option<MassDrag>) {
    let ms = &scene.materials;
    let rayleigh = |k: usize| ms[k].damping.and_then(|d| d.rayleigh());
    let n = ms.len();
    let coefficient = |k: usize| rayleigh(k).map_or((0.0, 0.0), |d| (d.alpha, d.beta));
    let alpha: Vec<f64> = (0..n).map(|k| coefficient(k).0).collect();
    let beta: Vec<f64> = (0..n * n).map(|ab| 0.5 * (coefficient(ab / n).1 + coefficient(ab % n).1)).collect();
    let describe = |what: &str| {
        let lines: Vec<String> = (0..n).filter_map(|k| rayleigh(k).map(|d| format!("material {}: {}", ms[k].name, d.describe()))).collect();
        format!("{}; {what}", lines.join("; "))
    };
    let stiff = beta.iter().any(|&b| b > 0.0);
    if stiff && !w.bonds.is_empty() {
        let (c, m) = (&w.contacts, &w.disks.material);
        let per_bond: Vec<f64> = (0..w.bonds.len()).map(|b| beta[m[c.i[b] as usize] as usize * n + m[c.j[b] as usize] as usize]).collect();
        // One `beta` for every bond is held once (read from a register);
        // none at all when it is zero (the bonds' materials are elastic).
        w.bonds.beta = match crate::physics::same_value(&per_bond) {
            Some(0.0) => None,
            Some(b) => Some(BondValues::Uniform(b)),
            None => Some(BondValues::PerBond(per_bond)),
        };
    }
    let dashpots = (stiff && scene.packs.iter().any(|p| !p.bonds)).then(|| UnbondedDashpots {
        detail: describe("dashpots beta k beside each unbonded contact's springs while its disks touch (across an interface the mean beta), from v(t - dt/2); the bonds' are the bonded kernel's"),
        beta: beta.clone(),
        materials: n,
        free: Vec::new(),
        bonded: 0,
    });
    let drag = alpha.iter().any(|&a| a > 0.0).then(|| MassDrag {
        detail: describe("the drag alpha m v on each disk of the material, as the exact decay exp(-alpha dt) of its velocity and spin over the step (its position moved to match)"),
        alpha,
        decay: Vec::new(),
        decay_for: 0,
    });
    (dashpots, drag)
}

/// Before the velocity update: the dashpots `beta k` of the unbonded
/// contacts whose disks touch, from the velocities `v(t - dt/2)` the
/// contacts read.
pub struct UnbondedDashpots {
    /// Each pair of materials' `beta` (`beta[a * n + b]`).
    beta: Vec<f64>,
    materials: usize,
    detail: String,
    /// The dashpots' force records, as the contact list's (kept, not
    /// allocated each step), and how many bonded contacts precede them.
    free: Vec<[f64; 3]>,
    bonded: usize,
}

impl Stage for UnbondedDashpots {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Forces(crate::stage::Term::Damped)
    }
    fn name(&self) -> String {
        "material damping".into()
    }
    fn detail(&self) -> String {
        self.detail.clone()
    }
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        let (beta, materials, detail) = (self.beta.clone(), self.materials, self.detail.clone());
        Ok(Box::new(UnbondedDashpots { beta, materials, detail, free: Vec::new(), bonded: 0 }))
    }
    fn contact_forces(&self) -> Option<&dyn Records> {
        Some(self)
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let c = &w.contacts;
        self.bonded = c.bonded;
        self.free.resize(c.len() - c.bonded, [0.0; 3]);
        let table = PairBeta { beta: &self.beta, n: self.materials, material: &w.disks.material };
        let view = disk_view(&w.disks);
        match &w.period {
            None => dashpot_records(&Open, &view, c, &table, &mut self.free),
            Some(p) => dashpot_records(p, &view, c, &table, &mut self.free),
        }
        add_to_disks(w, &*self);
        Ok(())
    }
}

/// After the positions: each damped material's drag `alpha m v`, the exact
/// decay of its disks' velocities and spins over the step (unconditionally
/// stable: the step's limit is the dashpots'), positions moved to match.
pub struct MassDrag {
    /// Each material's `alpha`, and its `exp(-alpha dt)` for the step
    /// `decay_for` (its bits).
    alpha: Vec<f64>,
    decay: Vec<f64>,
    decay_for: u64,
    detail: String,
}

impl Stage for MassDrag {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Velocities(crate::stage::Term::Damped)
    }
    fn name(&self) -> String {
        "material damping drag".into()
    }
    fn detail(&self) -> String {
        self.detail.clone()
    }
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(MassDrag { alpha: self.alpha.clone(), decay: Vec::new(), decay_for: 0, detail: self.detail.clone() }))
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let dt = w.dt;
        if self.decay_for != dt.to_bits() {
            self.decay = self.alpha.iter().map(|a| (-a * dt).exp()).collect();
            self.decay_for = dt.to_bits();
        }
        let d = &mut w.disks;
        let (decay, material) = (&self.decay, &d.material);
        let size = chunk_len(d.len());
        d.vx.par_chunks_mut(size)
            .zip(d.vy.par_chunks_mut(size))
            .zip(d.spin.par_chunks_mut(size))
            .zip(d.x.par_chunks_mut(size).zip(d.y.par_chunks_mut(size)))
            .enumerate()
            .for_each(|(chunk, (((vx, vy), spin), (x, y)))| {
                let base = chunk * size;
                for l in 0..vx.len() {
                    let e = decay[material[base + l] as usize];
                    if e == 1.0 {
                        continue;
                    }
                    let (ux, uy) = (e * vx[l], e * vy[l]);
                    x[l] += dt * (ux - vx[l]);
                    y[l] += dt * (uy - vy[l]);
                    (vx[l], vy[l]) = (ux, uy);
                    spin[l] *= e;
                }
            });
        Ok(())
    }
}

/// Each pair of materials' `beta`.
struct PairBeta<'a> {
    beta: &'a [f64],
    n: usize,
    material: &'a [u16],
}

impl PairBeta<'_> {
    #[inline(always)]
    fn of(&self, i: usize, j: usize) -> f64 {
        self.beta[self.material[i] as usize * self.n + self.material[j] as usize]
    }
}

/// The dashpots' forces of the unbonded contacts, `[fx, fy, fs]` on the
/// second disk.
fn dashpot_records<I: Image>(img: &I, view: &DiskView, c: &Contacts, beta: &PairBeta, free: &mut [[f64; 3]]) {
    let nb = c.bonded;
    let size = chunk_len(free.len());
    free.par_chunks_mut(size).enumerate().for_each(|(chunk, out)| {
        for (l, rec) in out.iter_mut().enumerate() {
            let k = nb + chunk * size + l;
            let (i, j) = (c.i[k] as usize, c.j[k] as usize);
            let beta = beta.of(i, j);
            let (n, overlap) = geometry(view, img, i, j);
            if beta == 0.0 || overlap <= 0.0 {
                *rec = [0.0; 3];
                continue;
            }
            let (vn, vt) = relative_velocity(view, i, j, n);
            let (kn, ks, _) = c.unbonded_params(k);
            let (fnormal, fs) = (-beta * kn * vn, -beta * ks * vt);
            *rec = [fnormal * n[0] - fs * n[1], fnormal * n[1] + fs * n[0], fs];
        }
    });
}

const NONE: [f64; 4] = [0.0; 4];

/// The unbonded contacts' dashpot forces of the last step, by contact
/// index (the bonds' are in the contact list's own records).
impl Records for UnbondedDashpots {
    fn bonded(&self) -> usize {
        self.bonded
    }
    fn free(&self) -> usize {
        self.free.len()
    }
    fn bonded_at(&self, _: usize) -> &[f64; 4] {
        &NONE
    }
    fn free_at(&self, p: usize) -> &[f64; 3] {
        &self.free[p]
    }
}

//! The stage of frequency-independent damping: a generalized Maxwell body
//! on each spring of the damped bonds (`scene::ConstantQ`), its memory
//! variables kept per bond.

use rayon::prelude::*;

use super::add_to_disks;
use crate::localize::{Carried, Keys, Localization};
use crate::model::contacts::BondValues;
use crate::model::period::{Image, Open};
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::World;
use crate::physics::chunk_len;
use crate::physics::contact_law::geometry;
use crate::physics::forces::{disk_view, Records};
use crate::scene::{ConstantQ, Scene, MECHANISMS};
use crate::stage::{Context, Stage, StepError};

/// Numbers kept per damped bond: the memory variables `z_l` of its normal
/// force, shear force and moment, then (after a static stage) those three
/// when the dynamic stage began: the mechanisms act on their change since,
/// so a state at rest under gravity does not creep. Without a static
/// stage the bonds start at rest unloaded, and the start is not kept.
const MEMORY: usize = 3 * MECHANISMS;
const START: usize = MEMORY;
const WITH_START: usize = MEMORY + 3;

/// Before the velocity update: each damped bond's springs give back `sum
/// z_l` of their elastic forces `F_el` (normal `(kn + kbn Ab) stretch`,
/// shear, moment), `dz_l/dt = w_l (Y_l (F_el - F_start) - z_l)` taken
/// exactly over the step with `F_el` at its end. A bond between two
/// materials takes the more damped one's mechanisms; unbonded contacts
/// (and broken bonds) are elastic.
pub struct ConstantQDamping {
    fits: Vec<ConstantQ>,
    /// The damped bonds (ascending) and the fit each takes.
    bonds: Vec<u32>,
    fit: Vec<u8>,
    /// Per damped bond, `width` numbers (empty before the first step):
    /// [`MEMORY`], or [`WITH_START`] after a static stage.
    memory: Vec<f64>,
    width: usize,
    /// Per fit, `exp(-w_l dt)`, and the step it is for (its bits).
    decay: Vec<[f64; MECHANISMS]>,
    decay_for: u64,
    /// Each bond's place in `bonds` (`u32::MAX`: not damped), and the
    /// damped bonds' force records, in `bonds`' order.
    slot: Vec<u32>,
    records: Vec<[f64; 4]>,
    detail: String,
}

impl ConstantQDamping {
    /// The stage for `scene`'s frequency-independent materials (none if no
    /// bond is of one): each damped bond's stiffness is made its unrelaxed
    /// one in `w`, so that the declared modulus holds at the band's middle.
    pub fn of(scene: &Scene, w: &mut World) -> Option<ConstantQDamping> {
        let fit_of: Vec<Option<ConstantQ>> = scene.materials.iter().map(|m| m.damping.and_then(|d| d.constant())).collect();
        if fit_of.iter().all(Option::is_none) {
            return None;
        }
        let fits: Vec<ConstantQ> = fit_of.iter().flatten().copied().collect();
        let index = |m: u16| fit_of[m as usize].map(|q| fits.iter().position(|f| *f == q).expect("listed") as u8);
        let (c, d) = (&w.contacts, &w.disks);
        let (mut bonds, mut fit) = (Vec::new(), Vec::new());
        for b in 0..w.bonds.len() {
            let (mi, mj) = (d.material[c.i[b] as usize], d.material[c.j[b] as usize]);
            let chosen = match (index(mi), index(mj)) {
                (Some(a), Some(b)) => Some(if fits[b as usize].ratio > fits[a as usize].ratio { b } else { a }),
                (a, b) => a.or(b),
            };
            if let Some(f) = chosen {
                bonds.push(b as u32);
                fit.push(f);
            }
        }
        if bonds.is_empty() {
            // No bond of these materials: their contacts are elastic.
            return None;
        }
        unrelax(w, &bonds, &fit, &fits);
        let lines: Vec<String> = scene
            .materials
            .iter()
            .filter_map(|m| m.damping.and_then(|d| d.constant()).map(|q| format!("material {}: {}", m.name, q.describe())))
            .collect();
        let detail = format!(
            "{}; on {} bonds, a generalized Maxwell body on each spring (normal, shear, moment) acting on its change since the dynamic stage began; unbonded contacts elastic",
            lines.join("; "),
            bonds.len()
        );
        Some(ConstantQDamping {
            fits,
            bonds,
            fit,
            memory: Vec::new(),
            width: if scene.static_stage.is_some() { WITH_START } else { MEMORY },
            decay: Vec::new(),
            decay_for: 0,
            slot: Vec::new(),
            records: Vec::new(),
            detail,
        })
    }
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

impl Stage for ConstantQDamping {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Forces(crate::stage::Term::Damped)
    }
    fn name(&self) -> String {
        "material damping (frequency-independent)".into()
    }
    fn detail(&self) -> String {
        self.detail.clone()
    }
    fn save(&self, w: &mut StateWriter) {
        w.values(&self.memory);
    }
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        self.memory = r.values()?;
        let (saved, kept) = (self.memory.len(), self.width * self.bonds.len());
        if saved != 0 && saved != kept {
            return Err(format!("{saved} damping memory values saved, the {} damped bonds keep {kept}", self.bonds.len()));
        }
        Ok(())
    }
    /// Its bonds that the rank holds (with a disk it owns), their memory as
    /// the whole model's.
    fn localized(&self, loc: &Localization) -> Result<Box<dyn Stage>, String> {
        let Some(local_bonds) = loc.bonds else { return Err("no bond map".into()) };
        let (mut bonds, mut fit, mut memory) = (Vec::new(), Vec::new(), Vec::new());
        for (n, &b) in self.bonds.iter().enumerate() {
            if let Ok(lb) = local_bonds.binary_search(&b) {
                bonds.push(lb as u32);
                fit.push(self.fit[n]);
                if !self.memory.is_empty() {
                    memory.extend_from_slice(&self.memory[n * self.width..(n + 1) * self.width]);
                }
            }
        }
        let (fits, detail) = (self.fits.clone(), self.detail.clone());
        Ok(Box::new(ConstantQDamping {
            fits,
            bonds,
            fit,
            memory,
            width: self.width,
            decay: Vec::new(),
            decay_for: 0,
            slot: Vec::new(),
            records: Vec::new(),
            detail,
        }))
    }
    fn carried(&self) -> Option<Carried> {
        Some(Carried { keys: Keys::Bonds(self.bonds.clone()), width: self.width, values: self.memory.clone(), scalars: Vec::new() })
    }
    fn set_carried(&mut self, values: Vec<f64>, _: &[f64]) {
        if values.len() == self.width * self.bonds.len() {
            self.memory = values;
        }
    }
    fn contact_forces(&self) -> Option<&dyn Records> {
        Some(self)
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let nb = w.bonds.len();
        if self.slot.len() != nb {
            self.slot = vec![u32::MAX; nb];
            for (n, &b) in self.bonds.iter().enumerate() {
                self.slot[b as usize] = n as u32;
            }
            self.records = vec![[0.0; 4]; self.bonds.len()];
        }
        if self.decay_for != w.dt.to_bits() {
            self.decay = self.fits.iter().map(|q| q.omega.map(|wl| (-wl * w.dt).exp())).collect();
            self.decay_for = w.dt.to_bits();
        }
        let first = self.memory.is_empty();
        if first {
            self.memory = vec![0.0; self.width * self.bonds.len()];
        }
        let pass = Pass { fits: &self.fits, decay: &self.decay, bonds: &self.bonds, fit: &self.fit, first };
        match (&w.period, self.width == WITH_START) {
            (None, false) => pass.run::<_, false>(&Open, w, &mut self.memory, &mut self.records),
            (None, true) => pass.run::<_, true>(&Open, w, &mut self.memory, &mut self.records),
            (Some(p), false) => pass.run::<_, false>(p, w, &mut self.memory, &mut self.records),
            (Some(p), true) => pass.run::<_, true>(p, w, &mut self.memory, &mut self.records),
        }
        // Every bond damped: the records are in the list's order.
        let slot = (self.bonds.len() != nb).then_some(&self.slot[..]);
        add_to_disks(w, &BondRecords { slot, records: &self.records, free: w.contacts.len() - nb });
        Ok(())
    }
}

/// One step of the memory variables and the records they give.
struct Pass<'a> {
    fits: &'a [ConstantQ],
    decay: &'a [[f64; MECHANISMS]],
    bonds: &'a [u32],
    fit: &'a [u8],
    /// The dynamic stage's first step: each bond's forces now are its start.
    first: bool,
}

impl Pass<'_> {
    /// `START_KEPT`: each bond's start is kept after its memory (and
    /// taken on the first step), else the start is zero.
    fn run<I: Image, const START_KEPT: bool>(&self, img: &I, w: &World, memory: &mut [f64], records: &mut [[f64; 4]]) {
        let width = if START_KEPT { WITH_START } else { MEMORY };
        let (c, b) = (&w.contacts, &w.bonds);
        let view = disk_view(&w.disks);
        let size = chunk_len(self.bonds.len());
        memory.par_chunks_mut(size * width).zip(records.par_chunks_mut(size)).enumerate().for_each(|(chunk, (memory, records))| {
            for (l, (z, rec)) in memory.chunks_exact_mut(width).zip(records.iter_mut()).enumerate() {
                let n = chunk * size + l;
                let k = self.bonds[n] as usize;
                if b.broken[k] {
                    z.fill(0.0);
                    *rec = [0.0; 4];
                    continue;
                }
                let (i, j) = (c.i[k] as usize, c.j[k] as usize);
                let (normal, overlap) = geometry(&view, img, i, j);
                let [kn, _, _, kna, _, _] = b.stiffness.at(k);
                let [shear, moment] = b.state[k];
                let elastic = [(kn + kna) * (overlap - b.ref_overlap.at(k)), shear, moment];
                if START_KEPT && self.first {
                    z[START..].copy_from_slice(&elastic);
                }
                let (q, decay) = (&self.fits[self.fit[n] as usize], &self.decay[self.fit[n] as usize]);
                let mut back = [0.0; 3];
                for (part, sum) in back.iter_mut().enumerate() {
                    let change = if START_KEPT { elastic[part] - z[START + part] } else { elastic[part] };
                    for m in 0..MECHANISMS {
                        let slot = &mut z[3 * m + part];
                        *slot = decay[m] * *slot + (1.0 - decay[m]) * q.weight[m] * change;
                        *sum += *slot;
                    }
                }
                // The springs give back `sum z`: forces opposite to it.
                let (fnormal, fs, m) = (-back[0], -back[1], -back[2]);
                *rec =
                    [fnormal * normal[0] - fs * normal[1], fnormal * normal[1] + fs * normal[0], -view.r[i] * fs - m, -view.r[j] * fs + m];
            }
        });
    }
}

/// The damped bonds' records by contact index (`slot`: each bond's place
/// among them; none when every bond is damped, in the list's order); zero
/// for the others and for unbonded contacts.
struct BondRecords<'a> {
    slot: Option<&'a [u32]>,
    records: &'a [[f64; 4]],
    free: usize,
}

const NONE: [f64; 4] = [0.0; 4];
const NONE_FREE: [f64; 3] = [0.0; 3];

/// Bond `k`'s record of `records`, placed by `slot`.
#[inline(always)]
fn slot_record<'a>(slot: Option<&[u32]>, records: &'a [[f64; 4]], k: usize) -> &'a [f64; 4] {
    match slot.map_or(k as u32, |s| s[k]) {
        u32::MAX => &NONE,
        n => &records[n as usize],
    }
}

impl Records for BondRecords<'_> {
    fn bonded(&self) -> usize {
        self.slot.map_or(self.records.len(), |s| s.len())
    }
    fn free(&self) -> usize {
        self.free
    }
    #[inline(always)]
    fn bonded_at(&self, k: usize) -> &[f64; 4] {
        slot_record(self.slot, self.records, k)
    }
    fn free_at(&self, _: usize) -> &[f64; 3] {
        &NONE_FREE
    }
}

/// The mechanisms' forces of the last step, by contact index (none for
/// unbonded contacts).
impl Records for ConstantQDamping {
    fn bonded(&self) -> usize {
        self.slot.len()
    }
    fn free(&self) -> usize {
        0
    }
    fn bonded_at(&self, k: usize) -> &[f64; 4] {
        slot_record(Some(&self.slot), &self.records, k)
    }
    fn free_at(&self, _: usize) -> &[f64; 3] {
        &NONE_FREE
    }
}

//! The relaxation of the layer's bonds: each bond with a layer disk is a
//! Maxwell element (with a shift, a standard linear solid), its reference
//! overlap, shear force and moment relaxing at the bond's mean `sigma`
//! (plus `alpha`) towards their values when the dynamic stage began (plus
//! `alpha / (alpha + sigma)` of their elastic change since).
//!
//! The pass is one stream per bond through the layer's own arrays (the
//! bond, its disks and their radii's sum beside its rates; its start
//! values), with the disks' positions and the bond's state the only reads
//! out of the model. Which values a bond keeps, and whether a free field's
//! part is taken out, are fixed when the layer is built: each case is its
//! own compiled loop, with no work for what it does not have.

use crate::localize::{Carried, Keys};
use super::SERIAL_SPAN;
use crate::boundary::column_coupling::{SharedFreeField, NO_BOND};
use crate::diag::num;
use crate::model::contacts::BondValues;
use crate::model::period::separation;
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::World;
use crate::stage::{Context, Stage, StepError};
use crate::scene::Side;

/// After the positions: the layer's displacements and bond forces decay.
pub struct LayerRelaxation {
    side: Side,
    /// Bonds with a layer disk (ascending), as the pass reads them.
    bonds: Vec<LayerBond>,
    /// Their mean `sigma`, read only when the rates are made.
    sigma: Vec<f64>,
    /// The shift `alpha` (1/s), zero for none.
    shift: f64,
    /// Per bond, `slots()` values from when the dynamic stage began: its
    /// stretch, shear force and moment then ([`START`]); with a shift, the
    /// overlap then and the shear force and moment as they would be
    /// without the decay ([`OVERLAP`], [`ELASTIC`]); last, the shear force,
    /// moment and overlap as the last step left them. Without a shift the
    /// middle three are never read, and are not kept.
    start: Vec<f64>,
    /// The time step (its bits) the bonds' rates are for.
    rates_for: u64,
    /// `closure = free_field`: per bond, the free field's part of its
    /// change, which the relaxation leaves alone (bonds no column bond
    /// repeats are not relaxed).
    free_field: Option<SharedFreeField>,
    /// On a rank: the column bond repeating each of its bonds, picked once
    /// from the free field's list (which is in the whole layer's order).
    repeats: Option<Vec<(u32, f64)>>,
}

/// A bond with a layer disk: the bond, its disks, the sum of their radii
/// (its overlap is `reach - |x_j - x_i|`) and its rates over a step,
/// `[keep, kept, late]`.
#[derive(Clone, Copy)]
struct LayerBond {
    bond: u32,
    i: u32,
    j: u32,
    reach: f64,
    rates: [f64; 3],
}

/// Where [`LayerRelaxation::start`] keeps each of a bond's `N` values:
/// the start's stretch, shear force and moment; with a shift (`N` =
/// [`SHIFTED`]) the start's overlap and the elastic shear force and
/// moment; last, the last step's shear force, moment and overlap.
const START: usize = 0;
const OVERLAP: usize = 3;
const ELASTIC: usize = 4;
const PLAIN: usize = 6;
const SHIFTED: usize = 9;

impl LayerRelaxation {
    /// The relaxation of `bonds` (ascending), `sigma` their mean damping.
    pub fn new(side: Side, bonds: &[u32], sigma: Vec<f64>, shift: f64, free_field: Option<SharedFreeField>, w: &World) -> Self {
        let (c, r) = (&w.contacts, &w.disks.r);
        let bonds = bonds
            .iter()
            .map(|&bond| {
                let (i, j) = (c.i[bond as usize], c.j[bond as usize]);
                LayerBond { bond, i, j, reach: r[i as usize] + r[j as usize], rates: [0.0; 3] }
            })
            .collect();
        LayerRelaxation { side, bonds, sigma, shift, start: Vec::new(), rates_for: 0, free_field, repeats: None }
    }

    fn slots(&self) -> usize {
        if self.shift > 0.0 {
            SHIFTED
        } else {
            PLAIN
        }
    }

    /// Each value's change since the start decays towards `kept` of its
    /// elastic change (none without a shift): dF/dt = k v_rel - (sigma +
    /// alpha) (F - kept k u), exact over the step (`keep` in (0, 1] for any
    /// sigma: a huge damping_max holds the layer still instead of flipping
    /// its forces' sign).
    fn make_rates(&mut self, dt: f64) {
        let alpha = self.shift;
        for (b, &s) in self.bonds.iter_mut().zip(&self.sigma) {
            let (keep, kept) = ((-(s + alpha) * dt).exp(), alpha / (alpha + s));
            b.rates = [keep, kept, ((-0.5 * (s + alpha) * dt).exp() - keep) * (1.0 - kept)];
        }
        self.rates_for = dt.to_bits();
    }
}

impl Stage for LayerRelaxation {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Bonds(crate::stage::Term::Layers)
    }
    fn name(&self) -> String {
        format!("absorbing layer relaxation {}", self.side.name())
    }
    fn detail(&self) -> String {
        let how = if self.shift > 0.0 {
            format!("relax at their mean sigma + alpha ({} /s), keeping alpha / (alpha + sigma) of their elastic change", num(self.shift))
        } else {
            "relax at their mean sigma".to_string()
        };
        let how = how + " (a step's own increment from mid-step)";
        format!("stretch, shear force and moment of {} bonds with a layer disk {how}", self.bonds.len())
    }
    fn save(&self, w: &mut StateWriter) {
        w.values(&self.start);
    }
    /// Its bonds that have a disk the rank owns (their values as the whole
    /// model's, once made).
    fn localized(&self, loc: &crate::stage::Localization) -> Result<Box<dyn Stage>, String> {
        let Some(local_bonds) = loc.bonds else { return Err("no bond map".into()) };
        let (mut bonds, mut sigma, mut start, mut places) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let field = self.free_field.as_ref().map(|f| f.lock().expect("the layer's free field"));
        let width = self.slots();
        for (n, b) in self.bonds.iter().enumerate() {
            if let Ok(lb) = local_bonds.binary_search(&b.bond) {
                let c = &loc.world.contacts;
                bonds.push(LayerBond { bond: lb as u32, i: c.i[lb], j: c.j[lb], ..*b });
                sigma.push(self.sigma[n]);
                places.push(n);
                if !self.start.is_empty() {
                    start.extend_from_slice(&self.start[n * width..(n + 1) * width]);
                }
            }
        }
        let repeats = field.map(|f| places.iter().map(|&n| f.column_bond[n]).collect());
        let free_field = self.free_field.clone();
        Ok(Box::new(LayerRelaxation { side: self.side, bonds, sigma, shift: self.shift, start, rates_for: 0, free_field, repeats }))
    }
    fn reads_others(&self) -> bool {
        true
    }
    fn carried(&self) -> Option<Carried> {
        let keys = Keys::Bonds(self.bonds.iter().map(|b| b.bond).collect());
        Some(Carried { keys, width: self.slots(), values: self.start.clone(), scalars: Vec::new() })
    }
    fn set_carried(&mut self, values: Vec<f64>, _: &[f64]) {
        if values.len() == self.slots() * self.bonds.len() {
            self.start = values;
        }
    }
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        self.start = r.values()?;
        let (saved, kept) = (self.start.len(), self.bonds.len() * self.slots());
        if saved != 0 && saved != kept {
            return Err(format!("{saved} values of layer bonds saved, the layer's {} bonds keep {kept}", self.bonds.len()));
        }
        Ok(())
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let (dt, d, period) = (w.dt, &w.disks, w.period.as_ref());
        let BondValues::PerBond(reference) = &mut w.bonds.ref_overlap else {
            return Ok(()); // no bond in the layer: made per bond otherwise
        };
        let state = &mut w.bonds.state;
        let overlap = |b: &LayerBond| {
            let (i, j) = (b.i as usize, b.j as usize);
            let (dx, dy) = separation(period, d.x[j] - d.x[i], d.y[j] - d.y[i]);
            b.reach - (dx * dx + dy * dy).sqrt()
        };
        if self.start.is_empty() {
            let shifted = self.slots() == SHIFTED;
            self.start = Vec::with_capacity(self.bonds.len() * self.slots());
            for b in &self.bonds {
                let (o, [shear, moment]) = (overlap(b), state[b.bond as usize]);
                self.start.extend_from_slice(&[o - reference[b.bond as usize], shear, moment]);
                if shifted {
                    self.start.extend_from_slice(&[o, shear, moment]);
                }
                self.start.extend_from_slice(&[shear, moment, o]);
            }
        }
        if self.rates_for != dt.to_bits() {
            self.make_rates(dt);
        }
        // Each bond on its own, in parallel over ranges of bonds (the same
        // bits on any thread count).
        let field = self.free_field.as_ref().map(|f| f.lock().expect("the layer's free field"));
        let model = Model { reference, state, base: 0 };
        let shifted = self.slots() == SHIFTED;
        let (bonds, start) = (&self.bonds[..], &mut self.start);
        match (field.as_ref(), shifted) {
            (None, false) => relax_span::<PLAIN, _>(bonds, start.as_chunks_mut().0, Whole, model, &overlap),
            (None, true) => relax_span::<SHIFTED, _>(bonds, start.as_chunks_mut().0, Whole, model, &overlap),
            (Some(f), shifted) => {
                let repeats = self.repeats.as_deref().unwrap_or(&f.column_bond);
                let part = Scattered { change: &f.bond_change, repeats };
                if shifted {
                    relax_span::<SHIFTED, _>(bonds, start.as_chunks_mut().0, part, model, &overlap)
                } else {
                    relax_span::<PLAIN, _>(bonds, start.as_chunks_mut().0, part, model, &overlap)
                }
            }
        }
        Ok(())
    }
}

/// What of a bond's change relaxes.
trait Relaxing: Copy + Send + Sync {
    /// Whether a free field's part is taken out ([`Scattered`]).
    const FREE: bool;
    /// For the span's `n`th bond: the free field's part of its stretch,
    /// shear force and moment, then of this step's change of each; `None`
    /// for a bond that is not relaxed.
    fn part(&self, n: usize) -> Option<[f64; 6]>;
    fn split_at(self, mid: usize) -> (Self, Self);
}

/// Without a free field: the whole change.
#[derive(Clone, Copy)]
struct Whole;

impl Relaxing for Whole {
    const FREE: bool = false;
    #[inline(always)]
    fn part(&self, _: usize) -> Option<[f64; 6]> {
        Some([0.0; 6])
    }
    fn split_at(self, _: usize) -> (Self, Self) {
        (Whole, Whole)
    }
}

/// Closed by the free field: the change less the change of the column
/// bond repeating the bond. `change` per column bond (stretch, shear force,
/// moment; and this step's part of each), `repeats` per layer bond the
/// column bond (or [`NO_BOND`]) and its moment's sign.
#[derive(Clone, Copy)]
struct Scattered<'a> {
    change: &'a [[f64; 6]],
    repeats: &'a [(u32, f64)],
}

impl Relaxing for Scattered<'_> {
    const FREE: bool = true;
    #[inline(always)]
    fn part(&self, n: usize) -> Option<[f64; 6]> {
        let (column_bond, sign) = self.repeats[n];
        if column_bond == NO_BOND {
            return None;
        }
        let c = &self.change[column_bond as usize];
        Some([c[0], c[1], sign * c[2], c[3], c[4], sign * c[5]])
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (r0, r1) = self.repeats.split_at(mid);
        (Scattered { repeats: r0, ..self }, Scattered { repeats: r1, ..self })
    }
}

/// The bonds' values in the model, from bond `base` on.
struct Model<'a> {
    reference: &'a mut [f64],
    state: &'a mut [[f64; 2]],
    base: usize,
}

/// The relaxation of `bonds` (ascending), each with its `N` values in
/// `at`: halves in parallel down to a few thousand bonds, each half with
/// its own part of the model's arrays.
fn relax_span<const N: usize, R: Relaxing>(
    bonds: &[LayerBond],
    at: &mut [[f64; N]],
    relaxing: R,
    model: Model,
    overlap: &(impl Fn(&LayerBond) -> f64 + Sync),
) {
    if bonds.len() > SERIAL_SPAN {
        let mid = bonds.len() / 2;
        let Model { reference, state, base } = model;
        let cut = bonds[mid].bond as usize - base;
        let ((r0, r1), (s0, s1)) = (reference.split_at_mut(cut), state.split_at_mut(cut));
        let ((b0, b1), (a0, a1), (p0, p1)) = (bonds.split_at(mid), at.split_at_mut(mid), relaxing.split_at(mid));
        rayon::join(
            || relax_span(b0, a0, p0, Model { reference: r0, state: s0, base }, overlap),
            || relax_span(b1, a1, p1, Model { reference: r1, state: s1, base: base + cut }, overlap),
        );
        return;
    }
    let shifted = N == SHIFTED;
    let (last, overlap_last) = (N - 3, N - 1);
    for (n, (b, at)) in bonds.iter().zip(at).enumerate() {
        let Some(f) = relaxing.part(n) else { continue };
        // `x + f[k]`, `x - f[k]`: the free field's part, none without one.
        let plus = |x: f64, k: usize| if R::FREE { x + f[k] } else { x };
        let less = |x: f64, k: usize| if R::FREE { x - f[k] } else { x };
        let [keep, kept, late] = b.rates;
        let o = overlap(b);
        let local = b.bond as usize - model.base;
        let mut target = plus(at[START], 0);
        if shifted {
            target += kept * less(o - at[OVERLAP], 0);
        }
        let stretch = target + (o - model.reference[local] - target) * keep + late * less(o - at[overlap_last], 3);
        model.reference[local] = o - stretch;
        at[overlap_last] = o;
        let st = &mut model.state[local];
        for k in 0..2 {
            let step = st[k] - at[last + k];
            let start = at[START + 1 + k];
            let mut target = plus(start, 1 + k);
            if shifted {
                at[ELASTIC + k] += step;
                target += kept * less(at[ELASTIC + k] - start, 1 + k);
            }
            st[k] = target + (st[k] - target) * keep + late * less(step, 4 + k);
            at[last + k] = st[k];
        }
    }
}

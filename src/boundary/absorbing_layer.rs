//! The absorbing layer: disks outside the region of interest (the packs
//! were extended by the layer's width when the scene was checked) in which
//! time runs "damped": with `S = d/dt + sigma` in place of `d/dt`, both
//! the motion and the contacts' forces decay at the rate `sigma`,
//!
//! ```text
//! m S v = F,   S F = k v_rel,
//! ```
//!
//! a perfectly matched layer's time form for the particle model. For a
//! uniform `sigma` the solution is the undamped one times `e^(-sigma t)`:
//! the impedance is unchanged at every frequency, so the layer reflects
//! only where `sigma` changes (more so at oblique incidence, where this
//! unsplit form is not matched to the gradient), and it grows smoothly from zero at
//! the region's edge to `damping_max` at the outer edge, where viscous
//! dashpots (and with `closure = viscous_spring` springs) close the layer.
//!
//! With a shift `alpha > 0` (the complex-frequency-shifted form) the
//! damping acts on what changes faster than `alpha` only:
//! `S = d/dt + sigma (d/dt) / (d/dt + alpha)`. Slow motion then sees an
//! elastic layer keeping `alpha / (alpha + sigma)` of its stiffness, so
//! a quasi-static field (a load's settlement, the long tail of a 2D
//! pulse) reaches the closing springs instead of sinking into a layer that
//! holds nothing. Parts, each per disk or per bond, none in the contact
//! loop:
//! - the velocity's decay: a semi-implicit dashpot `c = m sigma` on x, y,
//!   and with a shift the force `+c w`, `w` the velocity low-passed at
//!   `alpha` (the dashpot acts on `v - w`);
//! - the bonds' forces' decay: each bond with a layer disk is a Maxwell
//!   element (with a shift, a standard linear solid), its reference
//!   overlap, shear force and moment relaxing at the bond's mean `sigma`
//!   (plus `alpha`) towards their values when the dynamic stage began
//!   (plus `alpha / (alpha + sigma)` of their elastic change since): a
//!   static state under gravity is kept. Unbonded contacts keep their
//!   forces: the layer is for bonded packs, and a layer none of whose
//!   disks is bonded is refused (it would be the mass-proportional damping
//!   alone, below).
//!
//! Closed by the free field (`closure = free_field`), both parts act on
//! the scattered field only: the dashpot on `v - v_ff`, the bonds'
//! relaxation on their change less the change of the column bond they
//! repeat (`column_coupling`), and a free-field side closes the layer.
//!
//! A pure mass-proportional damping (the first part alone) is not matched
//! at low frequency: it pins the layer against the displacement a pulse
//! leaves behind, and reflected 12-25 % of the paper's raised-cosine pulse
//! on the bars of `tests/absorbing_layer.rs` with layers one wavelength wide.

use super::column_coupling::{LayerRequest, SharedFreeField, NO_BOND};
use super::dashpots::ViscousBoundary;
use super::viscous_spring::BoundarySprings;
use crate::lang::diag::{num, Diag};
use crate::model::contacts::BondValues;
use crate::model::period::separation;
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::World;
use crate::plan::{Context, Stage, StepError};
use crate::scene::{AbsorbingLayer, Boundary, BoundarySpring, Side};

/// An absorbing layer side: the closing dashpots (and springs) on the
/// side's (outer) disks, and after the positions are updated the layer's
/// dashpots `m sigma` and the relaxation of its bonds. Refused where the
/// layer has disks but no bond.
pub fn add_side(spec: &Boundary, outer: Vec<u32>, w: &mut World, out: &mut super::stages::BoundaryStages) -> Result<(), Diag> {
    let layer = spec.layer.as_ref().expect("an absorbing_layer boundary has its layer");
    let free_field = layer.free_field.then(SharedFreeField::default);
    if free_field.is_some() {
        // The free-field side's dashpots on v - v_ff and the column's seam force.
        super::free_field::add_side(spec, outer, w, out);
    } else {
        out.held.extend_from_slice(&outer);
        if let Some(springs) = &layer.springs {
            // The closing springs stand at the layer's outer edge.
            let at_edge = BoundarySpring { distance: springs.distance + layer.width, ..springs.clone() };
            let springs = BoundarySprings::new(spec.side, &at_edge, outer.clone(), w, None, None);
            out.stiffness.extend(springs.stiffness());
            out.forces.push(Box::new(springs));
        }
        out.dashpots.push(ViscousBoundary::new(spec, outer, w));
    }
    let d = &w.disks;
    let sigma: Vec<f64> = (0..d.len()).map(|k| layer.damping_at(layer.depth(spec.side, d.x[k], d.y[k]))).collect();
    let disks: Vec<u32> = (0..d.len() as u32).filter(|&k| sigma[k as usize] > 0.0).collect();
    let layer_sigma = disks.iter().map(|&k| sigma[k as usize]).collect();
    out.after_positions.push(Box::new(LayerDamping::new(spec.side, layer, layer_sigma, disks.clone(), free_field.clone())));
    let ci = &w.contacts;
    let (bonds, bond_sigma): (Vec<u32>, Vec<f64>) = (0..w.bonds.state.len())
        .filter_map(|b| {
            let s = 0.5 * (sigma[ci.i[b] as usize] + sigma[ci.j[b] as usize]);
            (s > 0.0).then_some((b as u32, s))
        })
        .unzip();
    if bonds.is_empty() && !disks.is_empty() {
        return Err(Diag::at(
            spec.span,
            format!(
                "absorbing layer {}: none of its {} disks is bonded; the layer absorbs by relaxing its bonds, and without them it is a mass-proportional damping alone, which pins the layer against a pulse's displacement (it reflected 12-25 % of one on the test bars)",
                spec.side.name(),
                disks.len()
            ),
        )
        .with_help("bond the pack (`bond { E_b = ... }` in its material), or take `kind = viscous` on an unbonded pack"));
    }
    if !bonds.is_empty() {
        // The layer's bonds creep: their reference overlaps become their own.
        if let BondValues::Uniform(r) = w.bonds.ref_overlap {
            w.bonds.ref_overlap = BondValues::PerBond(vec![r; w.bonds.state.len()]);
        }
    }
    if let Some(shared) = &free_field {
        out.free_field_layers.push(LayerRequest { side: spec.side, disks, bonds: bonds.clone(), shared: shared.clone() });
    }
    out.after_positions.push(Box::new(LayerRelaxation {
        side: spec.side,
        bonds,
        sigma: bond_sigma,
        shift: layer.shift,
        start: Vec::new(),
        rates: Vec::new(),
        rates_for: 0,
        free_field,
    }));
    Ok(())
}

fn describe(side: Side, layer: &AbsorbingLayer, disks: usize) -> String {
    let mut s = format!(
        "semi-implicit dashpots m sigma on {disks} disks, made from the update's kick, sigma = {:.1} /s (d / {:.3} m)^{} (d from {} = {:.3} m)",
        layer.damping_max,
        layer.width,
        num(layer.power),
        ["x", "y"][side.normal_axis()],
        layer.inner,
    );
    if layer.shift > 0.0 {
        s += &format!(", on v - w, w the velocity low-passed at the shift alpha = {} /s", num(layer.shift));
    }
    if layer.free_field {
        s += &format!(
            ", on v - v_ff, v_ff the free-field column's (see `free-field column`); closed by the free-field side {}",
            side.name()
        );
        return s;
    }
    s += &format!("; closed by the dashpots of `viscous boundary {}`", side.name());
    if layer.springs.is_some() {
        s += &format!(" and `boundary springs {}`", side.name());
    }
    s
}

/// After the positions: each layer disk's velocity update is made a
/// semi-implicit dashpot `m sigma` (with a shift, on `v - w`, `w` the
/// velocity low-passed at `alpha`), and its position moved to match. The
/// kick `F dt / m` is what the update added to the velocity this stage
/// left last step, so no disk's force is kept for it:
/// `v = ((1 - a) v_last + kick + dt sigma w) / (1 + a)`, `a = sigma dt / 2`.
pub struct LayerDamping {
    side: Side,
    detail: String,
    disks: Vec<u32>,
    sigma: Vec<f64>,
    alpha: f64,
    /// Per disk: its velocity as this stage left it, x and y (zero before
    /// the first step: the dynamic stage starts at rest), and `w`.
    last: Vec<[f64; 2]>,
    w: Vec<[f64; 2]>,
    /// `closure = free_field`: the free field's velocity per disk, which
    /// the dashpot leaves alone (it damps `v - v_ff`).
    free_field: Option<SharedFreeField>,
}

impl LayerDamping {
    fn new(side: Side, layer: &AbsorbingLayer, sigma: Vec<f64>, disks: Vec<u32>, free_field: Option<SharedFreeField>) -> Self {
        let detail = describe(side, layer, disks.len());
        let n = disks.len();
        LayerDamping { side, detail, disks, sigma, alpha: layer.shift, last: vec![[0.0; 2]; n], w: vec![[0.0; 2]; n], free_field }
    }
}

impl Stage for LayerDamping {
    fn name(&self) -> String {
        format!("absorbing layer {}", self.side.name())
    }
    fn detail(&self) -> String {
        self.detail.clone()
    }
    fn save(&self, w: &mut StateWriter) {
        w.values(&self.last);
        w.values(&self.w);
    }
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        r.fill(&mut self.last, "layer velocities")?;
        r.fill(&mut self.w, "low-passed layer velocities")
    }
    fn apply(&mut self, world: &mut World, _: &mut Context) -> Result<(), StepError> {
        let dt = world.dt;
        let d = &mut world.disks;
        let gain = 1.0 - (-self.alpha * dt).exp();
        let arrays = DiskArrays { vx: &mut d.vx, vy: &mut d.vy, x: &mut d.x, y: &mut d.y };
        let field = self.free_field.as_ref().map(|f| f.lock().expect("the layer's free field"));
        let v_ff = field.as_ref().map(|f| f.velocity.as_slice());
        let layer = LayerSpan { disks: &self.disks, sigma: &self.sigma, v_ff };
        let fastest2 = damp_span(layer, &mut self.last, &mut self.w, arrays, 0, [dt, gain]);
        // The neighbour grid's bound on how far a disk went: these moved
        // by their damped velocity, which the update did not count.
        world.travel += dt * fastest2.sqrt();
        Ok(())
    }
}

/// The disk arrays [`damp_span`] changes, from disk `base` on.
struct DiskArrays<'a> {
    vx: &'a mut [f64],
    vy: &'a mut [f64],
    x: &'a mut [f64],
    y: &'a mut [f64],
}

/// The layer disks [`damp_span`] damps (ascending), their `sigma` and
/// (closed by the free field) their free field's velocity.
#[derive(Clone, Copy)]
struct LayerSpan<'a> {
    disks: &'a [u32],
    sigma: &'a [f64],
    v_ff: Option<&'a [[f64; 2]]>,
}

impl<'a> LayerSpan<'a> {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (d0, d1) = self.disks.split_at(mid);
        let (s0, s1) = self.sigma.split_at(mid);
        let (f0, f1) = match self.v_ff {
            Some(f) => {
                let (f0, f1) = f.split_at(mid);
                (Some(f0), Some(f1))
            }
            None => (None, None),
        };
        (LayerSpan { disks: d0, sigma: s0, v_ff: f0 }, LayerSpan { disks: d1, sigma: s1, v_ff: f1 })
    }
}

/// The damping of `layer`'s disks, halves in parallel down to a few
/// thousand disks; returns their largest damped `|v|^2` (the same bits on
/// any thread count). `[dt, gain]`: the step and `w`'s gain over it.
fn damp_span(layer: LayerSpan, last: &mut [[f64; 2]], w: &mut [[f64; 2]], arrays: DiskArrays, base: usize, [dt, gain]: [f64; 2]) -> f64 {
    if layer.disks.len() > SERIAL_SPAN {
        let mid = layer.disks.len() / 2;
        let cut = layer.disks[mid] as usize - base;
        let DiskArrays { vx, vy, x, y } = arrays;
        let ((vx0, vx1), (vy0, vy1), (x0, x1), (y0, y1)) =
            (vx.split_at_mut(cut), vy.split_at_mut(cut), x.split_at_mut(cut), y.split_at_mut(cut));
        let ((l0, l1), (w0, w1)) = (last.split_at_mut(mid), w.split_at_mut(mid));
        let (first, second) = layer.split_at(mid);
        let (a, b) = rayon::join(
            || damp_span(first, l0, w0, DiskArrays { vx: vx0, vy: vy0, x: x0, y: y0 }, base, [dt, gain]),
            || damp_span(second, l1, w1, DiskArrays { vx: vx1, vy: vy1, x: x1, y: y1 }, base + cut, [dt, gain]),
        );
        return a.max(b);
    }
    let DiskArrays { vx, vy, x, y } = arrays;
    let mut fastest2 = 0.0f64;
    for (n_disk, (((&k, &sigma), last), w)) in layer.disks.iter().zip(layer.sigma).zip(last).zip(w).enumerate() {
        let k = k as usize - base;
        let a = 0.5 * sigma * dt;
        for (n, (v, x)) in [(&mut vx[k], &mut x[k]), (&mut vy[k], &mut y[k])].into_iter().enumerate() {
            let kick = *v - last[n];
            // The dashpot on `v - v_ff` (the scattered velocity; without a
            // free field, `v`), `w` low-passing it with a shift.
            let v_ff = layer.v_ff.map_or(0.0, |f| f[n_disk][n]);
            w[n] += gain * (last[n] - v_ff - w[n]);
            let damped = ((1.0 - a) * last[n] + kick + dt * sigma * (v_ff + w[n])) / (1.0 + a);
            *x += dt * (damped - *v);
            *v = damped;
            last[n] = damped;
        }
        fastest2 = fastest2.max(last[0] * last[0] + last[1] * last[1]);
    }
    fastest2
}

/// After the positions: the layer's displacements and bond forces decay.
pub struct LayerRelaxation {
    side: Side,
    /// Bonds with a layer disk (ascending).
    bonds: Vec<u32>,
    /// Their mean `sigma`, read only when the rates are made (the step's
    /// pass streams `bonds`, `start` and `rates`: it is bound by memory).
    sigma: Vec<f64>,
    /// The shift `alpha` (1/s), zero for none.
    shift: f64,
    /// Per bond, from when the dynamic stage began: its stretch, shear
    /// force and moment then ([`START`]); the overlap then; the shear force
    /// and moment as they would be without the decay ([`ELASTIC`]), and as
    /// the last step left them ([`LAST`]).
    start: Vec<[f64; 9]>,
    /// Per bond, `[keep, kept, late]` for the time step `rates_for` (its bits).
    rates: Vec<[f64; 3]>,
    rates_for: u64,
    /// `closure = free_field`: per bond, the free field's part of its
    /// change, which the relaxation leaves alone (bonds no column bond
    /// repeats are not relaxed).
    free_field: Option<SharedFreeField>,
}

/// Where [`LayerRelaxation::start`] keeps each value.
const START: usize = 0;
const OVERLAP: usize = 3;
const ELASTIC: usize = 4;
const LAST: usize = 6;
const OVERLAP_LAST: usize = 8;

impl Stage for LayerRelaxation {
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
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        self.start = r.values()?;
        if !self.start.is_empty() && self.start.len() != self.bonds.len() {
            return Err(format!("{} layer bonds saved, the layer has {}", self.start.len(), self.bonds.len()));
        }
        Ok(())
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let (dt, d, c) = (w.dt, &w.disks, &w.contacts);
        let BondValues::PerBond(reference) = &mut w.bonds.ref_overlap else {
            return Ok(()); // no bond in the layer: made per bond otherwise
        };
        let state = &mut w.bonds.state;
        let overlap = |b: usize| {
            let (i, j) = (c.i[b] as usize, c.j[b] as usize);
            let (dx, dy) = separation(w.period.as_ref(), d.x[j] - d.x[i], d.y[j] - d.y[i]);
            d.r[i] + d.r[j] - (dx * dx + dy * dy).sqrt()
        };
        if self.start.is_empty() {
            self.start = self
                .bonds
                .iter()
                .map(|&b| {
                    let b = b as usize;
                    let (o, [shear, moment]) = (overlap(b), state[b]);
                    [o - reference[b], shear, moment, o, shear, moment, shear, moment, o]
                })
                .collect();
        }
        if self.rates_for != dt.to_bits() {
            // Each value's change since the start decays towards `kept` of
            // its elastic change (none without a shift): dF/dt = k v_rel -
            // (sigma + alpha) (F - kept k u), exact over the step (`keep`
            // in (0, 1] for any sigma: a huge damping_max holds the layer
            // still instead of flipping its forces' sign).
            let alpha = self.shift;
            self.rates = self
                .sigma
                .iter()
                .map(|&s| {
                    let (keep, kept) = ((-(s + alpha) * dt).exp(), alpha / (alpha + s));
                    [keep, kept, ((-0.5 * (s + alpha) * dt).exp() - keep) * (1.0 - kept)]
                })
                .collect();
            self.rates_for = dt.to_bits();
        }
        // Each bond on its own, in parallel over ranges of bonds (the same
        // bits on any thread count).
        let field = self.free_field.as_ref().map(|f| f.lock().expect("the layer's free field"));
        let ff = field.as_ref().map(|f| (f.bond_change.as_slice(), f.column_bond.as_slice()));
        relax_span(&self.bonds, &mut self.start, &self.rates, ff, reference, state, 0, &overlap);
        Ok(())
    }
}

/// Per column bond, the free field's change (stretch, shear force,
/// moment; and this step's part of each), and per layer bond the column
/// bond repeating it (or [`NO_BOND`]) and its moment's sign.
type BondFreeField<'a> = Option<(&'a [[f64; 6]], &'a [(u32, f64)])>;

/// The relaxation of `bonds` (ascending), whose values `reference` and
/// `state` hold from bond `base` on: halves in parallel down to a few
/// thousand bonds, each half with its own part of the arrays.
#[allow(clippy::too_many_arguments)]
fn relax_span(
    bonds: &[u32],
    at: &mut [[f64; 9]],
    rates: &[[f64; 3]],
    ff: BondFreeField,
    reference: &mut [f64],
    state: &mut [[f64; 2]],
    base: usize,
    overlap: &(impl Fn(usize) -> f64 + Sync),
) {
    if bonds.len() > SERIAL_SPAN {
        let mid = bonds.len() / 2;
        let cut = bonds[mid] as usize - base;
        let (r0, r1) = reference.split_at_mut(cut);
        let (s0, s1) = state.split_at_mut(cut);
        let (a0, a1) = at.split_at_mut(mid);
        let (f0, f1) = match ff {
            Some((change, repeats)) => {
                let (p0, p1) = repeats.split_at(mid);
                (Some((change, p0)), Some((change, p1)))
            }
            None => (None, None),
        };
        rayon::join(
            || relax_span(&bonds[..mid], a0, &rates[..mid], f0, r0, s0, base, overlap),
            || relax_span(&bonds[mid..], a1, &rates[mid..], f1, r1, s1, base + cut, overlap),
        );
        return;
    }
    for (n_bond, ((at, &b), &[keep, kept, late])) in at.iter_mut().zip(bonds).zip(rates).enumerate() {
        let (b, local) = (b as usize, b as usize - base);
        let o = overlap(b);
        // With a free field, only the scattered part (the change less the
        // column bond's) relaxes; without, the whole change.
        let f = match ff {
            None => [0.0; 6],
            Some((change, repeats)) => {
                let (column_bond, sign) = repeats[n_bond];
                if column_bond == NO_BOND {
                    continue;
                }
                let c = &change[column_bond as usize];
                [c[0], c[1], sign * c[2], c[3], c[4], sign * c[5]]
            }
        };
        let target = at[START] + f[0] + kept * (o - at[OVERLAP] - f[0]);
        let stretch = target + (o - reference[local] - target) * keep + late * (o - at[OVERLAP_LAST] - f[3]);
        reference[local] = o - stretch;
        at[OVERLAP_LAST] = o;
        let st = &mut state[local];
        for n in 0..2 {
            let step = st[n] - at[LAST + n];
            at[ELASTIC + n] += step;
            let start = at[START + 1 + n];
            let target = start + f[1 + n] + kept * (at[ELASTIC + n] - start - f[1 + n]);
            st[n] = target + (st[n] - target) * keep + late * (step - f[4 + n]);
            at[LAST + n] = st[n];
        }
    }
}

/// Bonds (or disks) done in one task.
const SERIAL_SPAN: usize = 4096;

//! The absorbing layer: disks outside the region of interest (the packs
//! were extended by the layer's width when the scene was checked) in which
//! time runs "damped": with `s = d/dt + sigma` in place of `d/dt`, both
//! the motion and the contacts' forces decay at the rate `sigma`,
//!
//! ```text
//! m (d/dt + sigma) v = F,   (d/dt + sigma) F = k v_rel,
//! ```
//!
//! a perfectly matched layer's time form for the particle model. For a
//! uniform `sigma` the solution is the undamped one times `e^(-sigma t)`:
//! the impedance is unchanged at every frequency, so the layer reflects
//! only where `sigma` changes (more so at oblique incidence, where this
//! unsplit form is not matched to the gradient), and it grows smoothly from zero at
//! the region's edge to `damping_max` at the outer edge, where viscous
//! dashpots close the layer. Three parts, each per disk or per bond, none
//! in the contact loop:
//! - the velocity's decay: a semi-implicit dashpot `c = m sigma` on x, y;
//! - the bonds' forces' decay: each bond with a layer disk is a Maxwell
//!   element, its reference overlap, shear force and moment relaxing at
//!   the bond's mean `sigma` (their changes since the dynamic stage began
//!   decay; the state it began in, a static one under gravity, is kept).
//!   Unbonded contacts keep their forces: the layer is for bonded packs.
//!
//! A pure mass-proportional damping (the first part alone) is not matched
//! at low frequency: it pins the layer against the displacement a pulse
//! leaves behind, and reflected 12-25 % of the paper's raised-cosine pulse
//! on the bars of `tests/absorbing_layer.rs` with layers one wavelength wide.

use super::dashpots::ViscousBoundary;
use crate::lang::diag::num;
use crate::model::contacts::BondValues;
use crate::model::period::separation;
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::World;
use crate::plan::{Context, Stage, StepError};
use crate::scene::{AbsorbingLayer, Boundary, Side};

/// An absorbing layer side: the closing dashpots on the side's (outer)
/// disks and the layer's dashpots `m sigma` (for the compiler's dashpot
/// pass, which merges them with other sides' at shared disks), and the
/// relaxation of the layer's bonds, after the positions are updated.
pub fn add_side(spec: &Boundary, outer: Vec<u32>, w: &mut World, out: &mut super::stages::BoundaryStages) {
    let layer = spec.layer.as_ref().expect("an absorbing_layer boundary has its layer");
    out.held.extend_from_slice(&outer);
    out.dashpots.push(ViscousBoundary::new(spec, outer, w));
    let d = &w.disks;
    let sigma: Vec<f64> = (0..d.len()).map(|k| layer.damping_at(layer.depth(spec.side, d.x[k], d.y[k]))).collect();
    let disks: Vec<u32> = (0..d.len() as u32).filter(|&k| sigma[k as usize] > 0.0).collect();
    let c: Vec<f64> = disks.iter().map(|&k| d.mass[k as usize] * sigma[k as usize]).collect();
    let label = Some((format!("absorbing layer {}", spec.side.name()), describe(spec.side, layer, disks.len())));
    out.dashpots.push(ViscousBoundary {
        side: spec.side,
        disks,
        cx: c.clone(),
        cy: c,
        beta_p: 0.0,
        beta_s: 0.0,
        summed: 0,
        handed_over: 0,
        label,
    });
    let ci = &w.contacts;
    let bonds: Vec<(u32, f64)> = (0..w.bonds.state.len())
        .filter_map(|b| {
            let s = 0.5 * (sigma[ci.i[b] as usize] + sigma[ci.j[b] as usize]);
            (s > 0.0).then_some((b as u32, s))
        })
        .collect();
    if !bonds.is_empty() {
        // The layer's bonds creep: their reference overlaps become their own.
        if let BondValues::Uniform(r) = w.bonds.ref_overlap {
            w.bonds.ref_overlap = BondValues::PerBond(vec![r; w.bonds.state.len()]);
        }
    }
    out.after_positions.push(Box::new(LayerRelaxation { side: spec.side, bonds, start: Vec::new() }));
}

fn describe(side: Side, layer: &AbsorbingLayer, disks: usize) -> String {
    format!(
        "velocity decay m sigma v on {disks} disks, sigma = {} /s (d / {} m)^{} (d from {} = {} m); closed by the dashpots of `viscous boundary {}`",
        num(layer.damping_max),
        num(layer.width),
        num(layer.power),
        ["x", "y"][side.normal_axis()],
        num(layer.inner),
        side.name()
    )
}

/// After the positions: the layer's displacements and bond forces decay.
pub struct LayerRelaxation {
    side: Side,
    /// Bonds with a layer disk, and their mean `sigma`.
    bonds: Vec<(u32, f64)>,
    /// Their stretch, shear force and moment when the dynamic stage began.
    start: Vec<[f64; 3]>,
}

impl Stage for LayerRelaxation {
    fn name(&self) -> String {
        format!("absorbing layer relaxation {}", self.side.name())
    }
    fn detail(&self) -> String {
        format!("stretch, shear force and moment of {} bonds with a layer disk relax at their mean sigma", self.bonds.len())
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
                .map(|&(b, _)| {
                    let b = b as usize;
                    [overlap(b) - reference[b], state[b][0], state[b][1]]
                })
                .collect();
        }
        for (&(b, s), start) in self.bonds.iter().zip(&self.start) {
            let b = b as usize;
            // dF/dt = -sigma F for the change since the start, exact over
            // the step (in (0, 1] for any sigma: a huge damping_max holds
            // the layer still instead of flipping its forces' sign).
            let keep = (-s * dt).exp();
            let o = overlap(b);
            let stretch = start[0] + (o - reference[b] - start[0]) * keep;
            reference[b] = o - stretch;
            let st = &mut state[b];
            st[0] = start[1] + (st[0] - start[1]) * keep;
            st[1] = start[2] + (st[1] - start[2]) * keep;
        }
        Ok(())
    }
}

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

mod damping;
mod relaxation;
mod spec;

pub use damping::LayerDamping;
pub use relaxation::LayerRelaxation;
pub use spec::{extend_packs, AbsorbingLayer, AbsorbingLayerKind, DEFAULT_POWER, DEFAULT_STRENGTH};

use super::column_coupling::{LayerRequest, SharedFreeField};
use super::dashpots::ViscousBoundary;
use super::kind::BoundaryKind;
use super::stages::BoundaryStages;
use super::springs::{BoundarySpring, BoundarySprings};
use crate::diag::{num, Diag};
use crate::model::contacts::BondValues;
use crate::model::World;
use crate::scene::{Boundary, Scene};

impl BoundaryKind for AbsorbingLayerKind {
    fn add_side(&self, b: &Boundary, outer: Vec<u32>, w: &mut World, _: &Scene, out: &mut BoundaryStages) -> Result<(), Diag> {
        add_layer_side(b, outer, w, out)
    }
}

/// An absorbing layer side: the closing dashpots (and springs) on the
/// side's (outer) disks, and after the positions are updated the layer's
/// dashpots `m sigma` and the relaxation of its bonds. Refused where the
/// layer has disks but no bond.
fn add_layer_side(spec: &Boundary, outer: Vec<u32>, w: &mut World, out: &mut BoundaryStages) -> Result<(), Diag> {
    let layer = spec.spec::<AbsorbingLayer>().expect("an absorbing_layer side's spec");
    let free_field = layer.free_field.then(SharedFreeField::default);
    if free_field.is_some() {
        // The free-field side's dashpots on v - v_ff and the column's seam force.
        super::free_field::add_free_field_side(spec, outer, w, out);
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
    if !(0..d.len()).any(|k| layer.depth(spec.side, d.x[k], d.y[k]) > 0.0) {
        return Err(Diag::at(
            spec.span,
            format!(
                "absorbing layer {}: its width, {} m, holds no disk (a disk's centre must lie in the layer); it would be its closing boundary alone",
                spec.side.name(),
                num(layer.width)
            ),
        )
        .with_help("make the layer a wavelength or more wide, or take `kind = viscous`"));
    }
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
    // The layer is not ground: its bonds (and those across its edge) hold
    // whatever their material's strength, so the damage is the region's.
    if let Some(st) = w.bonds.strength.as_mut() {
        for &b in &bonds {
            st.tensile[b as usize] = f64::INFINITY;
            st.shear[b as usize] = f64::INFINITY;
        }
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
    out.after_positions.push(Box::new(LayerRelaxation::new(spec.side, &bonds, bond_sigma, layer.shift, free_field, w)));
    Ok(())
}

/// Bonds (or disks) done in one task.
const SERIAL_SPAN: usize = 4096;

//! The `absorbing_layer` boundary's fields, and the layer of disks it adds
//! outside its side: the packs that reach the side are extended by the
//! layer's width, so the box the scene gives stays the region of interest.

use crate::lang::diag::{num, Diag, Span};
use crate::lang::fields::{keyword, Fields};
use crate::lang::units::Dim;
use crate::scene::{AbsorbingLayer, Boundary, Pack, Pattern, Side};

/// The default `damping_max` is this many times `cp / width` (1/s): about
/// the smallest reflection of the raised-cosine pulse on the Pattern A, B
/// and C bars at 40 disks per wavelength, over layers 1 to 3 wavelengths
/// wide (4 to 12 leave it within 1.5 times its least; `docs/boundaries.md`,
/// "Absorbing layer").
pub const DEFAULT_STRENGTH: f64 = 8.0;
/// The default profile exponent: damping grows as the depth squared.
pub const DEFAULT_POWER: f64 = 2.0;

/// Reads `width`, `damping_max`, `power`, `shift` and `closure`; `None`
/// unless the kind is `absorbing_layer` (the fields are read and ignored on
/// the other kinds, so `--set` can switch a scene's boundary kind). The
/// flag: `closure = viscous_spring` (the caller reads the springs' fields).
/// `closure = free_field` is for a left or right side.
/// `inner` is set when the packs are extended ([`extend_packs`]).
pub fn read_fields(f: &mut Fields, side: Side, is_layer: bool, cp: f64, span: Span) -> Result<(Option<AbsorbingLayer>, bool), Diag> {
    if !is_layer {
        for k in LAYER_FIELDS {
            let _ = f.value(k)?;
        }
        return Ok((None, false));
    }
    let width = match f.num("width", Dim::LENGTH)? {
        Some((w, at)) if w <= 0.0 => return Err(Diag::at(at, format!("`width` must be positive, got {}", num(w)))),
        Some((w, _)) => w,
        None => {
            return Err(Diag::at(span, "an absorbing_layer boundary needs its `width`, e.g. `width = 20 m`")
                .with_help("about one wavelength of the slowest wave that matters absorbs to well under 1 %"))
        }
    };
    let power = f.positive("power", Dim::NONE, Some(DEFAULT_POWER), false)?;
    if power > 8.0 {
        let at = f.value("power")?.map(|v| v.span).unwrap_or(span);
        return Err(Diag::at(at, format!("`power` ({}) must be at most 8: a steeper profile is a wall", num(power))));
    }
    let damping_max = f.positive("damping_max", Dim::FREQUENCY, Some(DEFAULT_STRENGTH * cp / width), true)?;
    let shift = f.positive("shift", Dim::FREQUENCY, Some(0.0), true)?;
    let closure = match f.value("closure")? {
        Some(v) => {
            let closure = keyword(&v, &["viscous", "viscous_spring", "free_field"], "layer closure")?;
            if closure == "free_field" && side.normal_axis() != 0 {
                return Err(Diag::at(
                    v.span,
                    format!(
                        "a layer closed by the free field is a left or right side (its free-field column is vertical), not the {} side",
                        side.name()
                    ),
                ));
            }
            closure
        }
        None => "viscous".to_string(),
    };
    let free_field = closure == "free_field";
    Ok((Some(AbsorbingLayer { width, inner: f64::NAN, damping_max, power, shift, springs: None, free_field }), closure == "viscous_spring"))
}

/// The fields only an absorbing layer reads.
const LAYER_FIELDS: [&str; 5] = ["width", "damping_max", "power", "shift", "closure"];

/// Extends every pack that reaches a layer's side by the layer's width
/// (Pattern A: rounded up to whole lattice spacings, so the lattice runs on
/// unchanged), and records where each layer begins. A pbrick pack keeps
/// its tiling origin, so its disks inside the old box are the same disks.
/// Corners where two layers meet are filled by the packs that reach both.
pub fn extend_packs(packs: &mut [Pack], boundaries: &mut [Boundary]) -> Result<(), Diag> {
    // Every side's extent is taken before any pack moves: the layers meet
    // the region of interest, not each other's layers.
    let extent = |packs: &[Pack], side: Side| -> f64 {
        let axis = side.normal_axis();
        if side.normal()[axis] > 0.0 {
            packs.iter().map(|p| p.region[axis + 2]).fold(f64::NEG_INFINITY, f64::max)
        } else {
            packs.iter().map(|p| p.region[axis]).fold(f64::INFINITY, f64::min)
        }
    };
    let edges: Vec<f64> = boundaries.iter().map(|b| extent(packs, b.side)).collect();
    for (b, edge) in boundaries.iter_mut().zip(edges) {
        let Some(layer) = b.layer.as_mut() else { continue };
        let side = b.side;
        let (axis, outward) = (side.normal_axis(), side.normal()[side.normal_axis()]);
        let scale = packs.iter().map(|p| p.region[axis + 2] - p.region[axis]).fold(0.0, f64::max);
        let reaches = |p: &Pack| {
            let e = if outward > 0.0 { p.region[axis + 2] } else { p.region[axis] };
            (e - edge).abs() <= 1e-9 * scale
        };
        // One width for all the packs of the side: the coarsest lattice's
        // whole number of spacings.
        let mut width = layer.width;
        for p in packs.iter().filter(|p| reaches(p) && p.pattern == Pattern::A) {
            width = width.max((layer.width / p.spacing).ceil() * p.spacing);
        }
        if width > 1e3 * scale {
            return Err(Diag::at(
                b.span,
                format!("the layer's `width` ({} m) is over a thousand times the model's size ({} m)", num(width), num(scale)),
            ));
        }
        for p in packs.iter_mut().filter(|p| reaches(p)) {
            if outward > 0.0 {
                p.region[axis + 2] += width;
            } else {
                p.region[axis] -= width;
            }
        }
        layer.width = width;
        layer.inner = edge;
    }
    Ok(())
}

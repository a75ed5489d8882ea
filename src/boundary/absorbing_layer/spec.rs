//! The `absorbing_layer` kind's fields, and the layer of disks it adds
//! outside its side: the packs that reach the side are extended by the
//! layer's width, so the box the scene gives stays the region of interest.

use crate::boundary::springs::{read_springs, BoundarySpring};
use crate::diag::{num, Diag, Span};
use crate::lang::fields::{keyword, Fields};
use crate::lang::kinds::{KindReader, SideFacts};
use crate::lang::units::Dim;
use crate::scene::{KindSpec, Pack, Pattern, Side};

/// The default `damping_max` is this many times `cp / width` (1/s): about
/// the smallest reflection of the raised-cosine pulse on the Pattern A, B
/// and C bars at 40 disks per wavelength, over layers 1 to 3 wavelengths
/// wide (4 to 12 leave it within 1.5 times its least; `docs/boundaries.md`,
/// "Absorbing layer").
pub const DEFAULT_STRENGTH: f64 = 8.0;
/// The default profile exponent: damping grows as the depth squared.
pub const DEFAULT_POWER: f64 = 2.0;

/// An absorbing layer's geometry and damping profile: a disk at depth `d`
/// into the layer (from `inner`, the edge of the region of interest)
/// carries the force `-m a(d) v`, `a(d) = damping_max (d / width)^power`.
#[derive(Clone, Debug, PartialEq)]
pub struct AbsorbingLayer {
    /// The layer's width as built (Pattern A: a whole number of spacings).
    pub width: f64,
    /// The coordinate, along the side's normal axis, where the layer begins.
    pub inner: f64,
    /// Largest mass-proportional damping coefficient (1/s), at the outer edge.
    pub damping_max: f64,
    pub power: f64,
    /// The complex-frequency shift `alpha` (1/s): the damping acts on what
    /// changes faster than `alpha` and leaves the slower motion elastic
    /// (the layer keeps `alpha / (alpha + sigma)` of its static stiffness).
    /// Zero: the layer damps every frequency and holds no static load.
    pub shift: f64,
    /// Springs at the layer's outer edge beside its closing dashpots
    /// (`closure = viscous_spring`), `distance` as written: the source's
    /// distance to the region of interest's edge (the springs stand `width`
    /// further out).
    pub springs: Option<BoundarySpring>,
    /// `closure = free_field`: the layer damps the scattered field only
    /// (the motion less the free-field column's, disk for disk where the
    /// layer's pack repeats the column's), and a free-field side closes it.
    pub free_field: bool,
}

impl AbsorbingLayer {
    /// Depth of a point into the layer of `side` (negative inside the
    /// region of interest).
    pub fn depth(&self, side: Side, x: f64, y: f64) -> f64 {
        let along = [x, y][side.normal_axis()];
        (along - self.inner) * side.normal()[side.normal_axis()]
    }
    /// The damping coefficient (1/s) at depth `d`.
    pub fn damping_at(&self, d: f64) -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        self.damping_max * (d / self.width).min(1.0).powf(self.power)
    }
}

/// The kind's reader (its line in `boundary::KINDS`).
pub struct AbsorbingLayerKind;

/// The fields the layer reads (the springs' with `closure = viscous_spring`).
const FIELDS: &[&str] = &["alpha_n", "alpha_s", "L", "G", "width", "damping_max", "power", "shift", "closure"];

impl KindReader for AbsorbingLayerKind {
    fn name(&self) -> &'static str {
        "absorbing_layer"
    }
    fn fields(&self) -> &'static [&'static str] {
        FIELDS
    }
    fn read(&self, f: &mut Fields, at: &SideFacts) -> Result<Box<dyn KindSpec>, Diag> {
        let (mut layer, closed_by_springs) = read_layer(f, at.side, at.cp, at.span)?;
        if closed_by_springs {
            layer.springs = Some(read_springs(f, at.material)?);
        }
        Ok(Box::new(layer))
    }
}

impl KindSpec for AbsorbingLayer {
    fn name(&self) -> &'static str {
        "absorbing_layer"
    }
    fn check_packs(&self, packs: &[Pack], span: Span) -> Result<(), Diag> {
        if self.free_field {
            crate::boundary::free_field::one_pack(packs, span)?;
        }
        Ok(())
    }
    fn extend_packs(&mut self, side: Side, edge: f64, packs: &mut [Pack], span: Span) -> Result<(), Diag> {
        self.width = extend_packs(side, edge, self.width, packs, span)?;
        self.inner = edge;
        Ok(())
    }
}

/// Reads `width`, `damping_max`, `power`, `shift` and `closure`; the flag:
/// `closure = viscous_spring` (the caller reads the springs' fields).
/// `closure = free_field` is for a left or right side. `inner` is set when
/// the packs are extended ([`extend_packs`]).
fn read_layer(f: &mut Fields, side: Side, cp: f64, span: Span) -> Result<(AbsorbingLayer, bool), Diag> {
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
            if closure == "free_field" {
                crate::boundary::free_field::left_or_right(side, v.span, "a layer closed by the free field")?;
            }
            closure
        }
        None => "viscous".to_string(),
    };
    let free_field = closure == "free_field";
    Ok((AbsorbingLayer { width, inner: f64::NAN, damping_max, power, shift, springs: None, free_field }, closure == "viscous_spring"))
}

/// Extends every pack that reaches `side` (at `edge`) by the layer's
/// `width` (Pattern A: rounded up to whole lattice spacings, so the
/// lattice runs on unchanged), and returns the width as built. A pbrick
/// pack keeps its tiling origin, so its disks inside the old box are the
/// same disks. Corners where two layers meet are filled by the packs that
/// reach both.
pub fn extend_packs(side: Side, edge: f64, width: f64, packs: &mut [Pack], span: Span) -> Result<f64, Diag> {
    let (axis, outward) = (side.normal_axis(), side.normal()[side.normal_axis()]);
    let scale = packs.iter().map(|p| p.region[axis + 2] - p.region[axis]).fold(0.0, f64::max);
    let reaches = |p: &Pack| {
        let e = if outward > 0.0 { p.region[axis + 2] } else { p.region[axis] };
        (e - edge).abs() <= 1e-9 * scale
    };
    // One width for all the packs of the side: the coarsest lattice's
    // whole number of spacings.
    let mut built = width;
    for p in packs.iter().filter(|p| reaches(p) && p.pattern == Pattern::A) {
        built = built.max((width / p.spacing).ceil() * p.spacing);
    }
    if built > 1e3 * scale {
        return Err(Diag::at(
            span,
            format!("the layer's `width` ({} m) is over a thousand times the model's size ({} m)", num(built), num(scale)),
        ));
    }
    for p in packs.iter_mut().filter(|p| reaches(p)) {
        if outward > 0.0 {
            p.region[axis + 2] += built;
        } else {
            p.region[axis] -= built;
        }
    }
    Ok(built)
}

//! `region NAME { material = M  box = (x0, y0, x1, y1) | below = ((x, y), ...) | above = ... [pack = P] }`:
//! materials by region inside a pack (layers, lenses), and packs bonded
//! to each other where they touch (`bonded_to`).

use super::Checker;
use crate::diag::{Diag, Span};
use crate::lang::ast::Block;
use crate::lang::fields::{numbers, reference, tuple, Fields};
use crate::lang::units::Dim;
use crate::scene::*;

const BLOCK_FIELDS_REGION: &[&str] = &["material", "box", "below", "above", "pack"];

/// Most points a region's polyline may have.
const MAX_POLYLINE_POINTS: usize = 10_000;

impl Checker {
    pub(super) fn region(&self, b: &Block, materials: &[Material], packs: &[Pack]) -> Result<Region, Diag> {
        let name = self.block_name(b, "region")?;
        let mut f = Fields::new(b, &self.env, format!("region `{name}`"))?;
        let mv = f.required("material")?;
        let (m, span) = reference(&mv, "material")?;
        let material = materials
            .iter()
            .position(|x| x.name == m)
            .ok_or_else(|| Diag::at(span, format!("unknown material `{m}`")).suggest(&m, materials.iter().map(|x| x.name.as_str())))?;
        let pack = match f.value("pack")? {
            Some(v) => {
                let (p, span) = reference(&v, "pack")?;
                Some(
                    packs
                        .iter()
                        .position(|x| x.name == p)
                        .ok_or_else(|| Diag::at(span, format!("unknown pack `{p}`")).suggest(&p, packs.iter().map(|x| x.name.as_str())))?,
                )
            }
            None => None,
        };
        let given: Vec<(&str, crate::lang::value::Value)> = ["box", "below", "above"]
            .into_iter()
            .filter_map(|k| f.value(k).transpose().map(|v| v.map(|v| (k, v))))
            .collect::<Result<_, _>>()?;
        f.finish(BLOCK_FIELDS_REGION)?;
        let shape = match given.as_slice() {
            [("box", v)] => {
                let bx = numbers(v, 4, Dim::LENGTH, "box (x0, y0, x1, y1)")?;
                if bx[2] <= bx[0] || bx[3] <= bx[1] {
                    return Err(Diag::at(v.span, "box must be (x0, y0, x1, y1) with x1 > x0 and y1 > y0"));
                }
                RegionShape::Box([bx[0], bx[1], bx[2], bx[3]])
            }
            [(k, v)] => {
                let line = polyline(v, k)?;
                if *k == "below" {
                    RegionShape::Below(line)
                } else {
                    RegionShape::Above(line)
                }
            }
            [] => {
                return Err(Diag::at(
                    b.span,
                    format!("region `{name}` needs its shape: `box = (x0, y0, x1, y1)`, `below = ((x, y), ...)` or `above = ...`"),
                ))
            }
            [_, (k, v), ..] => return Err(Diag::at(v.span, format!("region `{name}` has two shapes (`{k}` and another): give one"))),
        };
        Ok(Region { name, material, shape, pack, span: b.span })
    }
}

/// `((x, y), (x, y), ...)` with x increasing, at least two points.
fn polyline(v: &crate::lang::value::Value, key: &str) -> Result<Vec<[f64; 2]>, Diag> {
    let crate::lang::value::ValueKind::Tuple(items) = &v.kind else {
        return Err(Diag::at(v.span, format!("`{key}` takes a polyline, e.g. `{key} = ((0, 40 m), (300 m, 35 m))`")));
    };
    if items.len() < 2 || items.len() > MAX_POLYLINE_POINTS {
        return Err(Diag::at(v.span, format!("a polyline has 2 to {MAX_POLYLINE_POINTS} points, this one {}", items.len())));
    }
    let mut line = Vec::with_capacity(items.len());
    for it in items {
        let p = tuple(it, 2, "a point (x, y)")?;
        let xy = [crate::lang::fields::number(&p[0], Dim::LENGTH, "x")?, crate::lang::fields::number(&p[1], Dim::LENGTH, "y")?];
        if let Some(last) = line.last() {
            let last: &[f64; 2] = last;
            if xy[0] <= last[0] {
                return Err(Diag::at(it.span, "the polyline's x must increase from point to point"));
            }
        }
        line.push(xy);
    }
    Ok(line)
}

/// Resolves each pack's `bonded_to` names (both ways: a bond between two
/// packs is one declaration).
pub(super) fn bond_packs(packs: &mut [Pack], names: &[Vec<(String, Span)>]) -> Result<(), Diag> {
    for (p, list) in names.iter().enumerate() {
        for (name, span) in list {
            let q = packs
                .iter()
                .position(|x| &x.name == name)
                .ok_or_else(|| Diag::at(*span, format!("unknown pack `{name}`")).suggest(name, packs.iter().map(|x| x.name.as_str())))?;
            if q == p {
                return Err(Diag::at(*span, format!("pack `{name}` is bonded to itself: its disks bond to each other already")));
            }
            if !packs[q].bonds {
                return Err(Diag::at(*span, format!("pack `{name}` has no bonds, so it cannot be bonded to `{}`", packs[p].name)));
            }
            for (a, b) in [(p, q), (q, p)] {
                if !packs[a].bonded_to.contains(&b) {
                    packs[a].bonded_to.push(b);
                }
            }
        }
    }
    Ok(())
}

/// A bonded pack's regions must have a bond to give.
pub(super) fn check_bonds(regions: &[Region], materials: &[Material], packs: &[Pack]) -> Result<(), Diag> {
    for r in regions {
        let bonded = match r.pack {
            Some(p) => packs[p].bonds,
            None => packs.iter().any(|p| p.bonds),
        };
        if bonded && materials[r.material].bond.is_none() {
            return Err(Diag::at(
                r.span,
                format!("region `{}`: material `{}` has no bond block, but its pack is bonded", r.name, materials[r.material].name),
            )
            .with_help("give the material a `bond { ... }` block, or the pack `bonds = false`"));
        }
    }
    Ok(())
}

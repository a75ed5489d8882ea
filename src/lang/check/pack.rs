//! A pack block: its material, pattern and box, its disks' sizes, a
//! pbrick's tiling, Pattern C's rows, holes, periodicity and bonds.

use super::blocks::SIDES;
use super::Checker;
use crate::diag::{num, Diag, Span};
use crate::lang::ast::Block;
use crate::lang::fields::{keyword, number, numbers, reference, Fields};
use crate::lang::units::Dim;
use crate::lang::value::ValueKind;
use crate::scene::*;

/// Seeds from 0 to 2^53 - 1: every one of them a distinct number.
const MAX_SEED: f64 = 9_007_199_254_740_992.0;

const BLOCK_FIELDS_PACK: &[&str] = &[
    "material",
    "pattern",
    "box",
    "radius",
    "spacing",
    "r_min",
    "lambda",
    "seed",
    "brick",
    "origin",
    "rows",
    "row_radius",
    "tiled_rows",
    "holes",
    "within",
    "periodic",
    "bonds",
    "bond_gap",
    "interface",
    "bonded_to",
];

/// The disks' sizes: radius, spacing (Pattern A), r_min, lambda, seed.
struct Sizes {
    radius: f64,
    spacing: f64,
    r_min: f64,
    lambda: f64,
    seed: u64,
}

/// A pack's bonds: whether it has them, the gap they span, the interface
/// rule and the packs it is declared bonded to.
struct PackBonds {
    bonds: bool,
    bond_gap: f64,
    interface: InterfaceBond,
    bonded_to: Vec<(String, Span)>,
}

impl Checker {
    /// A pack, and the names of the packs it is declared bonded to (`bonded_to`).
    pub(super) fn pack(&self, b: &Block, materials: &[Material]) -> Result<(Pack, Vec<(String, Span)>), Diag> {
        let name = b.name.as_ref().map(|n| n.name.clone()).unwrap_or_else(|| "pack".into());
        let mut f = Fields::new(b, &self.env, format!("pack `{name}`"))?;
        let material = pack_material(&mut f, b, materials)?;
        let pattern = match f.value("pattern")? {
            None => Pattern::A,
            Some(v) => match keyword(&v, &["A", "B", "C"], "pattern")?.as_str() {
                "A" => Pattern::A,
                "B" => Pattern::B,
                _ => Pattern::C,
            },
        };
        let region = pack_box(&mut f)?;
        let Sizes { radius, spacing, r_min, lambda, seed } = sizes(&mut f, b, pattern)?;
        let mean_r = r_min * (1.0 + lambda) / 2.0;
        let (brick, origin) = tiling(&mut f, pattern, region, r_min, lambda, mean_r)?;
        let (rows, row_radius, tiled_rows) = rows(&mut f, b, pattern, r_min, lambda, mean_r)?;
        let holes = holes(&mut f)?;
        let within = within(&mut f, region)?;
        let periodic = self.periodic(&mut f, pattern, region, radius, spacing, brick, &rows, mean_r)?;
        let brick = periodic.1;
        let periodic = periodic.0;
        let PackBonds { bonds, bond_gap, interface, bonded_to } = pack_bonds(&mut f, b, &name, &materials[material], r_min)?;
        f.finish(BLOCK_FIELDS_PACK)?;
        let size = (region[2] - region[0]).min(region[3] - region[1]);
        if 2.0 * r_min * lambda > size {
            return Err(Diag::at(b.span, format!("the largest disk (diameter {}) does not fit in the box", 2.0 * r_min * lambda)));
        }
        Ok((
            Pack {
                name,
                material,
                pattern,
                region,
                radius,
                spacing,
                r_min,
                lambda,
                seed,
                brick,
                origin,
                rows,
                row_radius,
                tiled_rows,
                holes,
                within,
                periodic,
                bonds,
                bond_gap,
                interface,
                bonded_to: Vec::new(),
                span: b.span,
            },
            bonded_to,
        ))
    }
}

fn pack_material(f: &mut Fields, b: &Block, materials: &[Material]) -> Result<usize, Diag> {
    Ok(match f.value("material")? {
        Some(v) => {
            let (m, span) = reference(&v, "material")?;
            materials
                .iter()
                .position(|x| x.name == m)
                .ok_or_else(|| Diag::at(span, format!("unknown material `{m}`")).suggest(&m, materials.iter().map(|x| x.name.as_str())))?
        }
        None if materials.len() == 1 => 0,
        None => return Err(Diag::at(b.span, "this pack needs `material = NAME` (the scene has several)")),
    })
}

fn pack_box(f: &mut Fields) -> Result<[f64; 4], Diag> {
    let bv = f.required("box")?;
    let bx = numbers(&bv, 4, Dim::LENGTH, "box (x0, y0, x1, y1)")?;
    if bx[2] <= bx[0] || bx[3] <= bx[1] {
        return Err(Diag::at(bv.span, "box must be (x0, y0, x1, y1) with x1 > x0 and y1 > y0"));
    }
    Ok([bx[0], bx[1], bx[2], bx[3]])
}

fn sizes(f: &mut Fields, b: &Block, pattern: Pattern) -> Result<Sizes, Diag> {
    let (radius, r_min, lambda, seed);
    let mut spacing = 0.0;
    if pattern == Pattern::A {
        radius = f.positive("radius", Dim::LENGTH, None, false)?;
        spacing = f.positive("spacing", Dim::LENGTH, Some(2.0 * radius), false)?;
        if spacing < radius {
            return Err(Diag::at(b.span, format!("`spacing` ({spacing}) must be at least the radius ({radius})")));
        }
        r_min = radius;
        lambda = 1.0;
        // A lattice's disks take no seed; its bonds' scattered strengths do.
        seed = match f.num("seed", Dim::NONE)? {
            Some((s, span)) => whole_seed(s, span)?,
            None => 0,
        };
        for k in ["r_min", "lambda", "brick", "origin", "rows", "row_radius", "tiled_rows"] {
            if f.has(k) {
                // Let a scene keep its Pattern B/C params when switched to A.
                let _ = f.value(k)?;
            }
        }
    } else {
        r_min = f.positive("r_min", Dim::LENGTH, None, false)?;
        let (l, lspan) = f.req_num("lambda", Dim::NONE)?;
        if l < 1.0 {
            return Err(Diag::at(lspan, format!("`lambda` (r_max / r_min) must be at least 1, got {l}")));
        }
        lambda = l;
        let (s, sspan) = f.req_num("seed", Dim::NONE)?;
        seed = whole_seed(s, sspan)?;
        radius = f.positive("radius", Dim::LENGTH, Some(r_min * (1.0 + lambda) / 2.0), false)?;
    }
    Ok(Sizes { radius, spacing, r_min, lambda, seed })
}

/// A seed as a whole number: seeds are read as numbers, and past 2^53 two
/// seeds could be the same number, so two packs meant to differ would not.
fn whole_seed(s: f64, span: crate::diag::Span) -> Result<u64, Diag> {
    if s < 0.0 || s.fract() != 0.0 || s >= MAX_SEED {
        return Err(Diag::at(span, format!("`seed` must be a whole number from 0 to 2^53 - 1 ({}), got {}", MAX_SEED - 1.0, num(s)))
            .with_help("larger numbers cannot all be told apart, so two different seeds could give the same pack"));
    }
    Ok(s as u64)
}

/// A pbrick's tile (`brick`) and tiling origin.
fn tiling(f: &mut Fields, pattern: Pattern, region: [f64; 4], r_min: f64, lambda: f64, mean_r: f64) -> Result<([f64; 2], [f64; 2]), Diag> {
    let brick = match f.value("brick")? {
        Some(v) => {
            let n = numbers(&v, 2, Dim::LENGTH, "brick (width, height)")?;
            if n[0] <= 0.0 || n[1] <= 0.0 {
                return Err(Diag::at(v.span, "brick sides must be positive"));
            }
            if n[0] < 6.0 * r_min * lambda || n[1] < 6.0 * r_min * lambda {
                return Err(Diag::at(v.span, "a brick must be at least 3 largest-disk diameters on each side"));
            }
            [n[0], n[1]]
        }
        None => [(region[2] - region[0]).min(24.0 * mean_r), (region[3] - region[1]).min(24.0 * mean_r)],
    };
    let origin = match f.value("origin")? {
        Some(v) if pattern != Pattern::A => {
            let n = numbers(&v, 2, Dim::LENGTH, "origin (x, y)")?;
            // Far away, the tiles' coordinates lose the digits that
            // place the disks.
            let reach = 1e3 * (region[2] - region[0]).max(region[3] - region[1]);
            if (n[0] - region[0]).abs() > reach || (n[1] - region[1]).abs() > reach {
                return Err(Diag::at(
                    v.span,
                    format!("`origin` ({}, {}) is more than a thousand box sizes from the box", num(n[0]), num(n[1])),
                ));
            }
            [n[0], n[1]]
        }
        _ => [region[0], region[1]],
    };
    Ok((brick, origin))
}

/// Pattern C's boundary rows: their sides, their disks' radius, tiled or not.
fn rows(f: &mut Fields, b: &Block, pattern: Pattern, r_min: f64, lambda: f64, mean_r: f64) -> Result<(Vec<Side>, f64, bool), Diag> {
    let rows = match f.list("rows")? {
        // A side named twice has one row (so `if(...)` can pick a side or repeat one).
        Some(vs) => {
            let mut rows: Vec<Side> = Vec::new();
            for v in &vs {
                let side = Side::parse(&keyword(v, SIDES, "side")?).unwrap();
                if !rows.contains(&side) {
                    rows.push(side);
                }
            }
            rows
        }
        None if pattern == Pattern::C => Side::ALL.to_vec(),
        None => Vec::new(),
    };
    let row_radius = f.positive("row_radius", Dim::LENGTH, Some(1.04 * mean_r), false)?;
    // A row disk far smaller or larger than the interior's is no
    // boundary row (and a tiny one would mean billions of disks).
    let (row_lo, row_hi) = (0.1 * r_min, 10.0 * r_min * lambda);
    if pattern == Pattern::C && !(row_lo..=row_hi).contains(&row_radius) {
        let at = f.value("row_radius")?.map(|v| v.span).unwrap_or(b.span);
        return Err(Diag::at(
            at,
            format!(
                "`row_radius` ({} m) must lie between a tenth of `r_min` and ten largest radii ({} to {} m)",
                num(row_radius),
                num(row_lo),
                num(row_hi)
            ),
        ));
    }
    let tiled_rows = f.boolean("tiled_rows", false)?;
    Ok((rows, row_radius, tiled_rows))
}

/// `within = circle(x, y, radius)`: the pack is the box's disks whose
/// centres lie in the circle (a disk-shaped sample), which must lie in the box.
fn within(f: &mut Fields, region: [f64; 4]) -> Result<Option<Hole>, Diag> {
    let Some(v) = f.value("within")? else { return Ok(None) };
    let ValueKind::Call(n, args) = &v.kind else { return Err(Diag::at(v.span, "expected `within = circle(x, y, radius)`")) };
    if n != "circle" || args.len() != 3 {
        return Err(Diag::at(v.span, "expected `within = circle(x, y, radius)`"));
    }
    let x = number(&args[0], Dim::LENGTH, "the circle's x")?;
    let y = number(&args[1], Dim::LENGTH, "the circle's y")?;
    let r = number(&args[2], Dim::LENGTH, "the circle's radius")?;
    if !(r > 0.0 && r.is_finite()) {
        return Err(Diag::at(args[2].span, "the circle's radius must be positive"));
    }
    if x - r < region[0] || x + r > region[2] || y - r < region[1] || y + r > region[3] {
        return Err(Diag::at(v.span, "the circle must lie within the pack's box"));
    }
    Ok(Some(Hole { x, y, radius: r }))
}

fn holes(f: &mut Fields) -> Result<Vec<Hole>, Diag> {
    let mut holes = Vec::new();
    if let Some(vs) = f.list("holes")? {
        for v in vs {
            match &v.kind {
                ValueKind::Call(n, args) if n == "circle" && args.len() == 3 => {
                    let x = number(&args[0], Dim::LENGTH, "hole x")?;
                    let y = number(&args[1], Dim::LENGTH, "hole y")?;
                    let r = number(&args[2], Dim::LENGTH, "hole radius")?;
                    if r <= 0.0 {
                        return Err(Diag::at(v.span, "a hole radius must be positive"));
                    }
                    holes.push(Hole { x, y, radius: r });
                }
                _ => return Err(Diag::at(v.span, "expected a hole as circle(x, y, radius)")),
            }
        }
    }
    Ok(holes)
}

fn pack_bonds(f: &mut Fields, b: &Block, name: &str, material: &Material, r_min: f64) -> Result<PackBonds, Diag> {
    let has_bond = material.bond.is_some();
    let bonds = f.boolean("bonds", has_bond)?;
    if bonds && !has_bond {
        return Err(Diag::at(b.span, format!("bonds = true, but material `{}` has no bond block", material.name)));
    }
    let bond_gap = f.positive("bond_gap", Dim::LENGTH, Some(0.05 * r_min), true)?;
    let interface = match f.value("interface")? {
        Some(v) => match keyword(&v, &["weaker", "stronger"], "interface bond")?.as_str() {
            "stronger" => InterfaceBond::Stronger,
            _ => InterfaceBond::Weaker,
        },
        None => InterfaceBond::Weaker,
    };
    let bonded_to = match f.list("bonded_to")? {
        Some(list) => list.iter().map(|v| reference(v, "pack")).collect::<Result<Vec<_>, _>>()?,
        None => Vec::new(),
    };
    if !bonds && !bonded_to.is_empty() {
        return Err(Diag::at(
            bonded_to[0].1,
            format!("pack `{name}` has no bonds (`bonds = false` or a material without a bond block), so it bonds to no other pack"),
        ));
    }
    Ok(PackBonds { bonds, bond_gap, interface, bonded_to })
}

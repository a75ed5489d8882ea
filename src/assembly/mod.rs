//! The particle assembly: the scene's packs made disks (lattice, pbrick
//! tiling, Pattern C rows), holes, bonds and groups, with the size
//! estimate that comes before any of it is allocated.

pub mod brick;
pub mod groups;
pub mod lattice;
pub mod pairs;
pub mod rows;
pub mod size;
mod strength;

use crate::diag::Diag;
use crate::model::contacts::{BondSet, BondStrengths, BondValues};
use crate::model::period::separation;
use crate::model::{Period, World};
use crate::physics::contact_law::{bond_params, linear_params};
use crate::scene::{BondSpec, Density, InterfaceBond, Material, Pack, Pattern, Scene};

/// What the build reports about one pack.
#[derive(Clone, Debug)]
pub struct PackReport {
    pub name: String,
    pub pattern: Pattern,
    pub disks: usize,
    pub bonds: usize,
    pub brick: Option<[f64; 2]>,
    pub brick_disks: usize,
    pub porosity: f64,
    pub coordination: f64,
    pub disk_density: f64,
}

pub struct Built {
    pub world: World,
    /// Disk indices of each scene group, in scene order.
    pub groups: Vec<Vec<u32>>,
    pub packs: Vec<PackReport>,
    /// Disks each scene region gave its material, in scene order (a region
    /// a later one covers gives none).
    pub region_disks: Vec<usize>,
}

struct PackDisks {
    x: Vec<f64>,
    y: Vec<f64>,
    r: Vec<f64>,
    /// Disks of a Pattern C boundary row.
    row: Vec<bool>,
    porosity: f64,
    brick: Option<[f64; 2]>,
    brick_disks: usize,
    /// The region the disks fill: the box, except along a periodic axis of
    /// a pbrick pack, where it is the whole bricks the box asked for (the
    /// brick comes out of jamming a little larger or smaller than asked).
    region: [f64; 4],
}

/// Whether a disk centred at `(x, y)` is left out: in a hole, or outside
/// the pack's `within` circle.
fn in_hole(pack: &Pack, x: f64, y: f64) -> bool {
    pack.holes.iter().any(|h| (x - h.x).powi(2) + (y - h.y).powi(2) < h.radius * h.radius)
        || pack.within.as_ref().is_some_and(|c| (x - c.x).powi(2) + (y - c.y).powi(2) > c.radius * c.radius)
}

fn layout(pack: &Pack) -> PackDisks {
    let mut out = PackDisks {
        x: Vec::new(),
        y: Vec::new(),
        r: Vec::new(),
        row: Vec::new(),
        porosity: 0.0,
        brick: None,
        brick_disks: 0,
        region: pack.region,
    };
    if pack.pattern == Pattern::A {
        for [x, y] in lattice::square_lattice(pack.region, pack.radius, pack.spacing) {
            if !in_hole(pack, x, y) {
                out.x.push(x);
                out.y.push(y);
                out.r.push(pack.radius);
                out.row.push(false);
            }
        }
        out.porosity = 1.0 - std::f64::consts::FRAC_PI_4;
        return out;
    }
    let b = brick::periodic_brick(pack.brick[0], pack.brick[1], pack.r_min, pack.lambda, pack.seed);
    out.porosity = b.porosity();
    out.brick = Some([b.width, b.height]);
    out.brick_disks = b.r.len();
    for (a, size) in [b.width, b.height].into_iter().enumerate() {
        if pack.periodic[a] {
            let tiles = ((pack.region[a + 2] - pack.region[a]) / pack.brick[a]).round().max(1.0);
            out.region[a + 2] = pack.region[a] + tiles * size;
        }
    }
    let region = out.region;
    let [x0, y0, x1, y1] = region;
    // Tiles from the pack's origin (along a periodic axis, the box's
    // corner: the period is whole bricks from there), covering the box.
    let origin = [0, 1].map(|a| if pack.periodic[a] { region[a] } else { pack.origin[a] });
    let rows = if pack.pattern == Pattern::C { rows::rows(pack, region, [origin[0], b.width]) } else { Vec::new() };
    // Interior disks fill up to the rows: any disk that overlaps no row disk
    // and lies inward of each row's centre line stays, so the random
    // interior meets the row closely (bonds need near neighbours).
    let keep = |x: f64, y: f64, r: f64| -> bool {
        x >= x0 && x < x1 && y >= y0 && y < y1 && rows.iter().all(|row| row.inward(x, y, region) && !row.overlaps(x, y, r))
    };
    let first = [((x0 - origin[0]) / b.width).floor(), ((y0 - origin[1]) / b.height).floor()];
    let nx = ((x1 - origin[0]) / b.width).ceil() - first[0];
    let ny = ((y1 - origin[1]) / b.height).ceil() - first[1];
    for tj in 0..ny.max(0.0) as usize {
        for ti in 0..nx.max(0.0) as usize {
            for k in 0..b.r.len() {
                let x = origin[0] + b.x[k] + (first[0] + ti as f64) * b.width;
                let y = origin[1] + b.y[k] + (first[1] + tj as f64) * b.height;
                if keep(x, y, b.r[k]) && !in_hole(pack, x, y) {
                    out.x.push(x);
                    out.y.push(y);
                    out.r.push(b.r[k]);
                    out.row.push(false);
                }
            }
        }
    }
    for row in &rows {
        for k in 0..row.n {
            let [x, y] = row.centre(k);
            if !in_hole(pack, x, y) {
                out.x.push(x);
                out.y.push(y);
                out.r.push(row.radius);
                out.row.push(true);
            }
        }
    }
    sweep_order(&mut out, 2.0 * pack.r_min * pack.lambda);
    out
}

/// Numbers a pbrick pack's disks strip by strip across its longer side
/// (strips `width` wide, each taken along the shorter side), instead of
/// brick by brick with the rows last: a contact's two disks are then at
/// most about a strip's count apart in number (1300 in a 390 m square),
/// where brick by brick they were a row of bricks apart (10 000). Disks
/// near in number are near in memory, and the blocked step
/// (`physics::blocked`) needs that band to be narrow.
fn sweep_order(out: &mut PackDisks, width: f64) {
    let [x0, y0, x1, y1] = out.region;
    let along_x = x1 - x0 >= y1 - y0;
    let (long, short, start) = if along_x { (&out.x, &out.y, x0) } else { (&out.y, &out.x, y0) };
    let strip = |k: u32| ((long[k as usize] - start) / width).floor() as i64;
    let mut order: Vec<u32> = (0..long.len() as u32).collect();
    order.sort_unstable_by(|&a, &b| strip(a).cmp(&strip(b)).then(short[a as usize].total_cmp(&short[b as usize])).then(a.cmp(&b)));
    // Disk `k` of the new order is disk `order[k]` of the old. Moved cycle
    // by cycle in place (a copy of the arrays would stay in the heap as
    // holes, a tenth more peak memory on a small model); a moved slot is
    // marked by the top bit of its `order` entry.
    const MOVED: u32 = 1 << 31;
    for s in 0..order.len() {
        if order[s] & MOVED != 0 {
            continue;
        }
        let held = (out.x[s], out.y[s], out.r[s], out.row[s]);
        let mut k = s;
        loop {
            let from = order[k] as usize;
            order[k] |= MOVED;
            if from == s {
                (out.x[k], out.y[k], out.r[k], out.row[k]) = held;
                break;
            }
            (out.x[k], out.y[k], out.r[k], out.row[k]) = (out.x[from], out.y[from], out.r[from], out.row[from]);
            k = from;
        }
    }
}

/// The periodic cell of a pack that declares one (check.rs has made sure
/// the pack repeats with it): a lattice repeats every `spacing` from half a
/// spacing before its first centre, a pbrick pack with its whole bricks.
fn period_of(pack: &Pack, region: [f64; 4]) -> Period {
    let (mut origin, mut length) = ([0.0; 2], [0.0; 2]);
    for a in 0..2 {
        if !pack.periodic[a] {
            continue;
        }
        let (lo, hi) = (region[a], region[a + 2]);
        if pack.pattern == Pattern::A {
            let n = lattice::count(hi - lo, pack.radius, pack.spacing) as f64;
            origin[a] = lo + pack.radius - 0.5 * pack.spacing;
            length[a] = n * pack.spacing;
        } else {
            origin[a] = lo;
            length[a] = hi - lo;
        }
    }
    Period::new(origin, length)
}

/// Bonding gap for pairs with a Pattern C row disk: the interior, cut from
/// a periodic brick, meets the row with voids up to about a disk radius, so
/// pairs are bonded across up to the largest interior radius (bond forces
/// are incremental from the bonding state: a gap carries no force).
fn row_gap(pk: &Pack) -> f64 {
    if pk.pattern == Pattern::C {
        pk.bond_gap.max(pk.lambda * pk.r_min)
    } else {
        pk.bond_gap
    }
}

/// The bond between disks of materials `a` and `b` (the same material's,
/// or across an interface the weaker or stronger one's, by `E_b`).
fn interface_bond<'a>(a: &'a Material, b: &'a Material, rule: InterfaceBond) -> &'a BondSpec {
    let (sa, sb) = (a.bond.as_ref().expect("a bonded pack's materials have bonds"), b.bond.as_ref().expect("checked"));
    let b_weaker = sb.e_b < sa.e_b;
    match rule {
        InterfaceBond::Weaker if b_weaker => sb,
        InterfaceBond::Stronger if !b_weaker && sb.e_b > sa.e_b => sb,
        _ => sa,
    }
}

pub fn build(scene: &Scene) -> Result<Built, Diag> {
    size::check(scene, &scene.limits)?;
    let mut world = World::default();
    let mut reports = Vec::new();
    let mut region_disks = vec![0usize; scene.regions.len()];
    let mut pack_of = Vec::new();
    let mut is_row = Vec::new();
    for (p, pack) in scene.packs.iter().enumerate() {
        let l = layout(pack);
        if pack.periodic.contains(&true) {
            world.period = Some(period_of(pack, l.region));
        }
        if l.x.is_empty() {
            return Err(Diag::at(
                pack.span,
                format!("pack `{}` holds no disk (is the box smaller than a disk, or inside a hole?)", pack.name),
            ));
        }
        // A disk's material: its pack's, or the last region's that holds
        // its centre; its mass from that material's bulk density.
        let disk_density = |m: usize| match scene.materials[m].density {
            Density::Bulk(rho) => rho / (1.0 - l.porosity),
            Density::Disk(rho) => rho,
        };
        let regions: Vec<usize> = (0..scene.regions.len()).filter(|&r| scene.regions[r].pack.is_none_or(|q| q == p)).collect();
        world.disks.reserve_exact(l.x.len());
        pack_of.reserve_exact(l.x.len());
        is_row.reserve_exact(l.x.len());
        for k in 0..l.x.len() {
            let region = regions.iter().rev().copied().find(|&r| scene.regions[r].shape.contains(l.x[k], l.y[k]));
            let material = region.map_or(pack.material, |r| scene.regions[r].material);
            if let Some(r) = region {
                region_disks[r] += 1;
            }
            let m = disk_density(material) * std::f64::consts::PI * l.r[k] * l.r[k] * crate::physics::contact_law::THICKNESS;
            world.disks.push(l.x[k], l.y[k], l.r[k], m, material as u16);
            pack_of.push(p);
            is_row.push(l.row[k]);
        }
        let disk_density = disk_density(pack.material);
        reports.push(PackReport {
            name: pack.name.clone(),
            pattern: pack.pattern,
            disks: l.x.len(),
            bonds: 0,
            brick: l.brick,
            brick_disks: l.brick_disks,
            porosity: l.porosity,
            coordination: 0.0,
            disk_density,
        });
    }
    // Bonds between near neighbours of the same bonded pack. Pattern C rows
    // meet the random interior irregularly, so pairs touching a row disk are
    // bonded across a wider gap (bond forces are incremental: a gap at
    // creation carries no force).
    let d = &world.disks;
    let gap = |i: usize, j: usize| -> f64 {
        let (pi, pj) = (pack_of[i], pack_of[j]);
        if !scene.packs[pi].bonds || (pi != pj && !scene.packs[pi].bonded_to.contains(&pj)) {
            return -1.0;
        }
        // Across two packs, the wider of their gaps.
        let of = |pk: &Pack, row: bool| if row { row_gap(pk) } else { pk.bond_gap };
        let (a, b) = (&scene.packs[pi], &scene.packs[pj]);
        of(a, is_row[i] || is_row[j]).max(of(b, is_row[i] || is_row[j]))
    };
    let max_gap = scene.packs.iter().map(row_gap).fold(0.0, f64::max);
    let bonded_pairs = if scene.packs.iter().any(|p| p.bonds) {
        pairs::pairs_within(&d.x, &d.y, &d.r, max_gap, world.period.as_ref(), gap)
    } else {
        Vec::new()
    };
    // Strengths are kept only where a bond can break (a bonded material
    // with a finite strength); exact sizes, since the arrays are most of
    // the model's memory.
    let breakable = |m: usize| scene.materials[m].bond.as_ref().is_some_and(|b| b.breakable());
    let can_break =
        scene.packs.iter().filter(|p| p.bonds).any(|p| breakable(p.material)) || scene.regions.iter().any(|r| breakable(r.material));
    // A pair's stiffness set, and what its strength test needs: area,
    // inertia, radius, tensile and shear strength (or cohesion), tan phi;
    // the strengths drawn for the pair where they scatter.
    let set_of = |i: usize, j: usize| -> (BondSet, [f64; 6]) {
        let (mi, mj) = (&scene.materials[d.material[i] as usize], &scene.materials[d.material[j] as usize]);
        let (kn, ks, mu) = linear_params(d.r[i], d.r[j], mi, mj);
        let spec = interface_bond(mi, mj, scene.packs[pack_of[i]].interface);
        let [kna, ksa, kni, area, inertia, radius] = bond_params(d.r[i], d.r[j], spec);
        let [tensile, shear] = strength::drawn(spec, scene.packs[pack_of[i]].seed, i as u32, j as u32);
        ([kn, ks, mu, kna, ksa, kni], [area, inertia, radius, tensile, shear, spec.tan_phi])
    };
    // One set stored once when every bond has it (equal disks of one
    // material): the per-bond sets would be a quarter of the model. The
    // same for the overlaps at bonding, to the bit (a lattice's are all 0).
    let pair = |b: usize| (bonded_pairs[b].0 as usize, bonded_pairs[b].1 as usize);
    let nb = bonded_pairs.len();
    world.bonds.stiffness = BondValues::of(nb, |b| set_of(pair(b).0, pair(b).1).0, |s, t| s == t);
    let overlap_at_bonding = |b: usize| {
        let (i, j) = pair(b);
        let (dx, dy) = separation(world.period.as_ref(), d.x[j] - d.x[i], d.y[j] - d.y[i]);
        d.r[i] + d.r[j] - (dx * dx + dy * dy).sqrt()
    };
    world.bonds.ref_overlap = BondValues::of(nb, overlap_at_bonding, |a, b| a.to_bits() == b.to_bits());
    let mut strengths = BondStrengths::default();
    world.contacts.reserve_bonded(bonded_pairs.len());
    world.bonds.reserve_exact(bonded_pairs.len());
    if can_break {
        strengths.reserve_exact(bonded_pairs.len());
    }
    for &(i, j) in &bonded_pairs {
        let (i, j) = (i as usize, j as usize);
        world.contacts.push_bonded(i as u32, j as u32);
        let b = &mut world.bonds;
        if can_break {
            let (_, [area, inertia, radius, tensile, shear, tan_phi]) = set_of(i, j);
            strengths.area.push(area);
            strengths.inertia.push(inertia);
            strengths.radius.push(radius);
            strengths.tensile.push(tensile);
            strengths.shear.push(shear);
            strengths.tan_phi.push(tan_phi);
        }
        b.state.push([0.0; 2]);
        b.broken.push(false);
        reports[pack_of[i]].bonds += 1;
    }
    drop(bonded_pairs);
    world.bonds.strength = can_break.then_some(strengths);
    for (p, r) in reports.iter_mut().enumerate() {
        let n = pack_of.iter().filter(|&&q| q == p).count();
        r.coordination = 2.0 * r.bonds as f64 / n as f64;
    }
    world.contacts.rebuild_adjacency(world.disks.len());

    let mut groups = Vec::new();
    for g in &scene.groups {
        groups.push(groups::select(&world.disks, &g.selector));
    }
    Ok(Built { world, groups, packs: reports, region_disks })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn random_disks(n: usize, region: [f64; 4], seed: u64) -> PackDisks {
        let mut rng = SplitMix64::new(seed);
        let mut d =
            PackDisks { x: Vec::new(), y: Vec::new(), r: Vec::new(), row: Vec::new(), porosity: 0.0, brick: None, brick_disks: 0, region };
        for k in 0..n {
            d.x.push(region[0] + rng.uniform() * (region[2] - region[0]));
            d.y.push(region[1] + rng.uniform() * (region[3] - region[1]));
            d.r.push(k as f64);
            d.row.push(k % 7 == 0);
        }
        d
    }

    #[test]
    fn sweep_order_keeps_every_disk_and_numbers_them_strip_by_strip() {
        for (region, along_x) in [([0.0, 0.0, 40.0, 10.0], true), ([0.0, 0.0, 10.0, 40.0], false)] {
            let before = random_disks(5000, region, 3);
            let mut after = random_disks(5000, region, 3);
            sweep_order(&mut after, 0.6);
            // Each disk keeps its own x, y and row flag (r holds its old
            // number here), and every old number appears once.
            let mut seen = vec![false; 5000];
            for k in 0..5000 {
                let old = after.r[k] as usize;
                assert!(!seen[old]);
                seen[old] = true;
                assert_eq!((after.x[k], after.y[k], after.row[k]), (before.x[old], before.y[old], before.row[old]));
            }
            let key = |k: usize| {
                let (long, short) = if along_x { (after.x[k], after.y[k]) } else { (after.y[k], after.x[k]) };
                ((long / 0.6).floor(), short)
            };
            for k in 1..5000 {
                assert!(key(k - 1) <= key(k), "disk {k} out of strip order");
            }
        }
    }
}

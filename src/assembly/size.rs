//! How big a model a scene asks for, estimated from its packs' boxes and
//! radii before anything is allocated: a scene that would need more disks
//! than the limit is refused at its pack, with the figures, instead of
//! running the machine out of memory.

use crate::diag::Diag;
use crate::scene::{Limits, Pack, Pattern, Scene, Side};

/// Bytes a disk takes in a running model, its contacts and bonds included
/// (measured: 310 to 375 B a disk from 40k disks up), rounded up.
const BYTES_PER_DISK: f64 = 400.0;

/// Random-close packing of the pbrick packs (assembly::brick's target).
const PACKING: f64 = 0.83;

/// Estimated disks of a pack: the lattice's exact count, or a random
/// pack's box over its mean disk area at the bricks' packing, with its
/// boundary rows; and the disks of its one pbrick, which is built whole.
pub fn pack_disks(pack: &Pack) -> (f64, f64) {
    let [x0, y0, x1, y1] = pack.region;
    let (w, h) = (x1 - x0, y1 - y0);
    if pack.pattern == Pattern::A {
        let along = |len: f64| ((len - 2.0 * pack.radius) / pack.spacing + 1.0).floor().max(0.0);
        return (along(w) * along(h), 0.0);
    }
    let (r, l) = (pack.r_min, pack.lambda);
    let mean_area = std::f64::consts::PI * r * r * (1.0 + l + l * l) / 3.0;
    let brick = (PACKING * pack.brick[0] * pack.brick[1] / mean_area).max(4.0);
    let interior = PACKING * w * h / mean_area;
    let rows: f64 = pack
        .rows
        .iter()
        .map(|s| match s {
            Side::Bottom | Side::Top => w,
            Side::Left | Side::Right => h,
        })
        .map(|len| len / (2.0 * pack.row_radius))
        .sum();
    (interior + rows, brick)
}

/// The most disks any model may have, `--max-disks` or not.
pub const MAX_DISKS_EVER: u64 = i32::MAX as u64;

/// Refuses a scene whose packs together (or whose one pbrick) would hold
/// more than `limits.max_disks` disks.
pub fn check(scene: &Scene, limits: &Limits) -> Result<(), Diag> {
    // Disk numbers are 32-bit, and a snapshot writes them as Int32:
    // whatever `--max-disks` says, a model stays below 2^31 disks.
    let limit = limits.max_disks.min(MAX_DISKS_EVER);
    let max = limit as f64;
    let mut total = 0.0;
    for pack in &scene.packs {
        let (disks, brick) = pack_disks(pack);
        total += disks;
        let (what, n) = if brick > max { ("its pbrick", brick) } else { ("it", total) };
        if n.is_nan() || n > max {
            let scope = if n > disks + brick { " with the packs before it" } else { "" };
            return Err(Diag::at(
                pack.span,
                format!(
                    "pack `{}`: {what} would hold {}{scope}, over the limit of {} disks{}",
                    pack.name,
                    count_text(n),
                    limit,
                    gigabytes(n)
                ),
            )
            .with_help("use a smaller box or larger disks, or raise the limit with --max-disks N if the machine has the memory"));
        }
    }
    Ok(())
}

fn count_text(n: f64) -> String {
    if !n.is_finite() {
        "more disks than a number can count".into()
    } else if n < 1e6 {
        format!("about {n:.0} disks")
    } else {
        format!("about {n:.2e} disks")
    }
}

fn gigabytes(n: f64) -> String {
    let gb = n * BYTES_PER_DISK / 1e9;
    if !gb.is_finite() {
        String::new()
    } else if gb < 1e4 {
        format!(" (a model of about {gb:.1} GB)")
    } else {
        format!(" (a model of about {gb:.1e} GB)")
    }
}

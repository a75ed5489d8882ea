//! The blocked step (contacts, gather and update block by block of disks)
//! against the separate passes it replaces: the same bits, for every
//! contact kind it handles and for layouts cut for 1, 2 and 3 threads (so
//! runs, and the seams computed before the pipelines, fall in different
//! places). A block whose disks moved before a neighbouring block's
//! contacts were computed, or a record gathered before it was written,
//! would change the bits.

mod common;
use common::*;

use demwave::model::World;
use demwave::physics::blocked::{blocked_step, BlockLayout, InCache};
use demwave::physics::integrator::InverseMasses;
use demwave::physics::record_ring::RecordRings;
use demwave::physics::same_value;
use demwave::physics::{forces, integrator};

/// The world of a scene, compiled (contacts found), with every disk given
/// a pseudo-random velocity and spin of about `amp` m/s.
fn moving_world(path: &std::path::Path, sets: &[&str], amp: f64) -> World {
    let scene = demwave::load_scene(path, sets).unwrap_or_else(|e| panic!("{e}"));
    let mut w = demwave::compile(&scene).unwrap_or_else(|d| panic!("{}", d.message)).world;
    let mut seed = 0x9e3779b97f4a7c15u64;
    let mut next = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let d = &mut w.disks;
    for k in 0..d.len() {
        d.vx[k] = amp * next();
        d.vy[k] = amp * next();
        d.spin[k] = amp * next() / d.r[k];
    }
    w
}

/// An unbonded Pattern B pack (friction 0.5, 6 m bricks) filling
/// `width` x `height`, moving as `moving_world` makes it.
fn sand_pack(name: &str, width: f64, height: f64, amp: f64) -> World {
    let text = format!(
        "material sand {{ density = 2000 kg/m3  E_c = 1e8 Pa  friction = 0.5 }}\n\
         pack bed {{ pattern = B  box = (0, 0, {width}, {height})  r_min = 0.2  lambda = 1.5  seed = 1  brick = (6, 6) }}\n\
         run {{ duration = 0.1 s }}\n"
    );
    moving_world(&write_scene(&tmp_dir(name), "bed.dem", &text), &[], amp)
}

fn separate_passes(w: &mut World) {
    if !w.bonds.is_empty() {
        demwave::physics::bonded_kernel::bonded_forces(w);
    }
    forces::unbonded_forces(w, w.bonds.len());
    integrator::gather_and_integrate(w, true, InverseMasses::PerDisk);
}

/// The first array of the two worlds that differs in some bit, if any:
/// the state, then the disk forces and the contact records.
fn first_difference(a: &World, b: &World) -> Option<String> {
    if let Some(d) = first_state_difference(a, b) {
        return Some(d);
    }
    let (da, db) = (&a.disks, &b.disks);
    for (name, u, v) in [("fx", &da.fx, &db.fx), ("fy", &da.fy, &db.fy), ("torque", &da.torque, &db.torque)] {
        if let Some(k) = (0..u.len()).find(|&k| u[k].to_bits() != v[k].to_bits()) {
            return Some(format!("{name}[{k}]: {} vs {}", u[k], v[k]));
        }
    }
    let bits = |r: &[f64]| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (ra, rb) = (|k| a.contacts.record(k, &a.disks.r), |k| b.contacts.record(k, &b.disks.r));
    (0..a.contacts.len()).find(|&k| bits(&ra(k)) != bits(&rb(k))).map(|k| format!("contact record {k}: {:?} vs {:?}", ra(k), rb(k)))
}

/// The first state array (positions, velocities, spins, shear, bond state)
/// of the two worlds that differs in some bit, if any: what a step that
/// keeps its records in cache only must leave as the separate passes do.
fn first_state_difference(a: &World, b: &World) -> Option<String> {
    let (da, db) = (&a.disks, &b.disks);
    let arrays = [
        ("x", &da.x, &db.x),
        ("y", &da.y, &db.y),
        ("vx", &da.vx, &db.vx),
        ("vy", &da.vy, &db.vy),
        ("spin", &da.spin, &db.spin),
        ("shear", &a.contacts.shear, &b.contacts.shear),
    ];
    for (name, u, v) in arrays {
        if let Some(k) = (0..u.len()).find(|&k| u[k].to_bits() != v[k].to_bits()) {
            return Some(format!("{name}[{k}]: {} vs {}", u[k], v[k]));
        }
    }
    let bits = |s: &[f64; 2]| s.map(f64::to_bits);
    if let Some(k) = (0..a.bonds.len()).find(|&k| bits(&a.bonds.state[k]) != bits(&b.bonds.state[k])) {
        return Some(format!("bond state {k}"));
    }
    (a.bonds.broken != b.bonds.broken).then(|| "broken bonds".to_string())
}

/// A world stepped block by block with its records kept in cache only,
/// and the disks (every 7th and the last) whose forces it stores meanwhile.
struct InCacheWorld {
    w: World,
    layout: BlockLayout,
    rings: RecordRings,
    kept: Vec<u32>,
}

impl InCacheWorld {
    fn step(&mut self, masses: InverseMasses) {
        let cache = InCache { rings: &mut self.rings, kept: &self.kept };
        let one_r = same_value(&self.w.disks.r);
        blocked_step::<false>(&mut self.w, &self.layout, masses, one_r, Some(cache));
    }

    /// Whether the state and the kept disks' forces are those of `reference`.
    fn check(&self, reference: &World) -> Option<String> {
        if let Some(d) = first_state_difference(reference, &self.w) {
            return Some(d);
        }
        let (a, b) = (&reference.disks, &self.w.disks);
        let force = |d: &demwave::model::Disks, k: usize| [d.fx[k], d.fy[k], d.torque[k]];
        let k = self.kept.iter().map(|&k| k as usize).find(|&k| force(a, k).map(f64::to_bits) != force(b, k).map(f64::to_bits))?;
        Some(format!("kept disk {k}'s force {:?} vs {:?}", force(a, k), force(b, k)))
    }
}

/// Runs `steps` steps both ways for layouts cut for 1, 2 and 3 threads and
/// checks every state bit after each; returns the world stepped the
/// separate way. The separate passes read the inverse masses from three
/// arrays, the blocked step as `InverseMasses::of` says (from registers
/// where they are all the same, x and y from one array where those agree
/// disk by disk), and the radius from a register where every disk has the
/// same. Each layout is
/// also stepped with its records kept in cache only, where the list has
/// no periodic tail (`in_cache`: whether it has none).
fn same_bits(w: &World, steps: usize) -> World {
    let masses = InverseMasses::of(&w.disks);
    let mut reference = w.clone();
    let mut blocked: Vec<(usize, World, BlockLayout)> = [1, 2, 3]
        .into_iter()
        .map(|threads| {
            let layout = BlockLayout::cut(&w.contacts, w.disks.len(), threads).expect("the list is banded");
            if threads > 1 {
                assert!(layout.tasks >= threads, "{threads} threads: {layout:?}");
            }
            (threads, w.clone(), layout)
        })
        .collect();
    let n = w.disks.len() as u32;
    let kept: Vec<u32> = (0..n).filter(|k| k % 7 == 3 || k + 1 == n).collect();
    let mut in_cache: Vec<InCacheWorld> = blocked
        .iter()
        .filter_map(|(_, _, layout)| {
            let rings = RecordRings::for_layout(layout)?;
            Some(InCacheWorld { w: w.clone(), layout: layout.clone(), rings, kept: kept.clone() })
        })
        .collect();
    assert_eq!(in_cache.is_empty(), w.contacts.wrapped_from < w.contacts.len(), "rings exactly for lists without a periodic tail");
    for step in 0..steps {
        separate_passes(&mut reference);
        for (threads, b, layout) in blocked.iter_mut() {
            let one_r = same_value(&b.disks.r);
            blocked_step::<true>(b, layout, masses, one_r, None);
            if let Some(d) = first_difference(&reference, b) {
                panic!(
                    "layout for {threads} threads ({} runs of {} blocks of {}), step {step}: {d}",
                    layout.tasks, layout.per_task, layout.block
                );
            }
        }
        for c in in_cache.iter_mut() {
            c.step(masses);
            if let Some(d) = c.check(&reference) {
                let l = &c.layout;
                panic!("records in cache, {} runs of {} blocks of {}, step {step}: {d}", l.tasks, l.per_task, l.block);
            }
        }
    }
    reference
}

#[test]
fn a_bonded_bar_steps_to_the_same_bits_block_by_block() {
    let w = moving_world(&bar(), SMALL_BAR, 0.5);
    // Equal disks, all fixed in y: the one-inverse-mass path is compared too.
    assert!(matches!(InverseMasses::of(&w.disks), InverseMasses::Uniform(_)));
    assert!(same_value(&w.disks.r).is_some());
    same_bits(&w, 30);
}

#[test]
fn breaking_bonds_step_to_the_same_bits_block_by_block() {
    let dir = tmp_dir("blocked-breaking");
    let text = "material rock { density = 2000 kg/m3  E_c = 1e8 Pa  friction = 0.5  \
                bond { E_b = 1e8 Pa  tensile_strength = 1e5 Pa  shear_strength = 1e5 Pa } }\n\
                pack slab { pattern = A  box = (0, 0, 40, 10)  radius = 0.1 }\n\
                run { duration = 0.1 s }\n";
    let w = moving_world(&write_scene(&dir, "slab.dem", text), &[], 0.5);
    let after = same_bits(&w, 40);
    let broken = after.bonds.broken.iter().filter(|&&b| b).count();
    // Some bonds broke within the steps compared (the path that matters
    // here), and not all: the intact path was compared too.
    assert!(broken > 10 && broken < after.bonds.len() / 2, "{broken} of {} bonds broke", after.bonds.len());
}

#[test]
fn an_unbonded_random_pack_steps_to_the_same_bits_block_by_block() {
    let w = sand_pack("blocked-random", 30.0, 90.0, 0.5);
    // Disks of many sizes, none fixed: one inverse-mass array for x and y.
    assert_eq!(InverseMasses::of(&w.disks), InverseMasses::Isotropic);
    assert!(same_value(&w.disks.r).is_none());
    let after = same_bits(&w, 30);
    // Pairs slid: the friction cap was reached on some contacts.
    assert!(after.contacts.shear.iter().any(|&s| s != 0.0));
}

#[test]
fn a_periodic_lattice_with_its_wrapped_tail_steps_to_the_same_bits_block_by_block() {
    let dir = tmp_dir("blocked-periodic");
    let text = "material ref { disk_density = 625 / (pi * 0.25^2)  E_c = 2.5e9 Pa  friction = 0.5 }\n\
                pack grid { pattern = A  box = (0, 0, 40, 40)  radius = 0.25  spacing = 0.4995  periodic = x, y }\n\
                run { duration = 0.02 s  dt = 1e-4 s  force_dt = true }\n";
    let w = moving_world(&write_scene(&dir, "grid.dem", text), &[], 0.05);
    assert!(w.contacts.wrapped_from < w.contacts.len(), "the list has a wrapped tail");
    same_bits(&w, 30);
}

#[test]
fn only_a_large_banded_list_is_blocked() {
    let w = moving_world(&bar(), SMALL_BAR, 0.0);
    let n = w.disks.len();
    // The small bar could be cut into blocks, but the step leaves a model
    // this size (all in cache) to the separate passes.
    assert!(BlockLayout::cut(&w.contacts, n, 2).is_some());
    assert!(BlockLayout::of(&w.contacts, n, 2).is_none());
    // Too few blocks for 64 threads, and none when the list is out of order.
    assert!(BlockLayout::cut(&w.contacts, n, 64).is_none());
    let mut shuffled = w.contacts.clone();
    shuffled.i.swap(0, 5);
    assert!(BlockLayout::cut(&shuffled, n, 2).is_none());
}

#[test]
fn periodic_unbonded_lists_block_from_a_larger_size_than_the_others() {
    use demwave::physics::blocked::{min_disks, MIN_DISKS, MIN_DISKS_PERIODIC};
    const { assert!(MIN_DISKS < MIN_DISKS_PERIODIC) };
    let bonded = moving_world(&bar(), SMALL_BAR, 0.0);
    assert!(bonded.contacts.bonded > 0);
    assert_eq!(min_disks(&bonded.contacts), MIN_DISKS);
    let sand = sand_pack("blocked-threshold", 30.0, 90.0, 0.5);
    assert_eq!(sand.contacts.bonded, 0);
    assert_eq!(min_disks(&sand.contacts), MIN_DISKS);
    let dir = tmp_dir("blocked-threshold-periodic");
    let text = "material ref { disk_density = 625 / (pi * 0.25^2)  E_c = 2.5e9 Pa  friction = 0.5 }\n\
                pack grid { pattern = A  box = (0, 0, 20, 20)  radius = 0.25  spacing = 0.4995  periodic = x, y }\n\
                run { duration = 0.02 s  dt = 1e-4 s  force_dt = true }\n";
    let grid = moving_world(&write_scene(&dir, "grid.dem", text), &[], 0.0);
    assert!(grid.contacts.wrapped_from < grid.contacts.len());
    assert_eq!(min_disks(&grid.contacts), MIN_DISKS_PERIODIC);
}

/// Runs a paper scene as given (the stages that add forces to a few disks
/// redone after the fused gather and update) and with a per-step callback
/// that does nothing (which keeps every stage apart): every history and
/// world bit must agree. `apart_has` names a stage of the separate plan.
fn same_bits_fused_as_apart(scene: &str, sets: &[&str], apart_has: &str) -> demwave::plan::run::Outcome {
    let dir = tmp_dir(&format!("blocked-redo-{scene}"));
    let text = std::fs::read_to_string(root().join("scripts/paper").join(scene)).unwrap();
    std::fs::write(dir.join("noop.rhai"), "fn nothing(sim) {}\n").unwrap();
    let fused = write_scene(&dir, "fused.dem", &text);
    let apart =
        write_scene(&dir, "apart.dem", &format!("{text}\ncallback noop {{ script = \"noop.rhai\"  function = nothing  at = step }}\n"));
    // The names of the plan's own stages (a free-field column's sub-plan
    // is in its stage's detail).
    let stages = |p: &std::path::Path| -> Vec<String> {
        let scene = demwave::load_scene(p, sets).unwrap();
        let plan = demwave::compile(&scene).unwrap_or_else(|d| panic!("{}", d.message)).plan.describe();
        plan.lines().filter_map(|l| l.split_once(". ")).map(|(_, rest)| rest.split("  ").next().unwrap().to_string()).collect()
    };
    assert!(stages(&fused).iter().any(|s| s == REDO), "{:?}", stages(&fused));
    let apart_stages = stages(&apart);
    assert!(!apart_stages.iter().any(|s| s == REDO) && apart_stages.iter().any(|s| s == apart_has), "{apart_stages:?}");
    let (a, b) = (run_scene(&fused, sets), run_scene(&apart, sets));
    assert!(a.recorder.t.len() > 100);
    for name in &a.recorder.names {
        let (u, v) = (col(&a.recorder, name), col(&b.recorder, name));
        assert!(u.iter().zip(v).all(|(x, y)| x.to_bits() == y.to_bits()), "{name} differs");
    }
    assert!(first_difference(&a.world, &b.world).is_none(), "{:?}", first_difference(&a.world, &b.world));
    // The wave arrived: the comparison is of a moving model.
    assert!(a.recorder.names.iter().any(|n| col(&a.recorder, n).iter().any(|x| x.abs() > 1e-6)));
    a
}

const REDO: &str = "loads and boundary forces";

#[test]
fn point_loads_and_boundary_springs_give_the_same_bits_fused_as_apart() {
    same_bits_fused_as_apart("lamb.dem", &["size=25", "T=0.1", "monitor_x=5", "duration=0.3"], "load source");
}

/// The tunnel's incident wave and free-field column (which adds torques to
/// the side disks, so their spin is redone too).
#[test]
fn incident_waves_and_the_free_field_column_give_the_same_bits_fused_as_apart() {
    let small = ["width=60", "height=60", "tunnel_r=5", "T=0.05", "duration=0.15"];
    // The paper's free-field sides, and the shipped layer on the scattered
    // field (whose column also feeds the layer's stages).
    let a = same_bits_fused_as_apart("tunnel.dem", &[&small[..], &["sides=free_field", "tiled_rows=false"]].concat(), "free-field column");
    assert!(a.world.disks.spin.iter().any(|&s| s.abs() > 1e-9), "the model turned");
    same_bits_fused_as_apart("tunnel.dem", &small, "free-field column");
}

#[test]
fn a_random_pack_is_numbered_strip_by_strip_so_its_pairs_are_near_in_number() {
    // 90 m x 30 m of 6 m bricks: numbered brick by brick, a pair across a
    // row of bricks would be 15 bricks of about 150 disks apart. Numbered
    // in strips of one largest-disk diameter (0.6 m) across the long side,
    // a pair is at most about a strip and a half apart.
    let w = sand_pack("blocked-band", 90.0, 30.0, 0.0);
    let c = &w.contacts;
    let band = (0..c.len()).map(|k| c.j[k] - c.i[k]).max().unwrap() as f64;
    let per_strip = w.disks.len() as f64 * 0.6 / 90.0;
    assert!(band < 2.0 * per_strip, "pairs {band} apart in number, {per_strip:.0} disks a strip");
    // Each strip runs along y: the disks' x never goes back by more than a
    // strip's width.
    let x = &w.disks.x;
    assert!(x.windows(2).all(|p| p[1] > p[0] - 0.6), "not numbered strip by strip across x");
}

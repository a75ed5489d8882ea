//! The static-to-dynamic switch: gravity equilibrium, then release with the
//! recorded reactions applied on a viscous boundary.

mod common;
use common::*;

const COLUMN: &str = r#"
material soil {
  density = 2000 kg/m3
  E_c = 1e8 Pa
  bond { E_b = 1e8 Pa }
}
pack column { pattern = A  box = (0, 0, 2 m, 20 m)  radius = 0.25 m }
gravity = (0, -9.81 m/s2)
fix all x
fix all rotation
static { steps = 40000  damping = 0.8  ratio = 1e-6 }
boundary bottom { kind = viscous }
monitor base { at = (0.25, 0.25)  record = vy, uy, fy }
monitor top { at = (0.25, 19.75)  record = vy, uy }
run { duration = 0.5 s }
"#;

#[test]
fn static_reactions_keep_the_column_in_equilibrium_after_release() {
    let dir = tmp_dir("statics");
    let path = write_scene(&dir, "column.dem", COLUMN);
    let o = run_scene(&path, &[]);
    let r = &o.recorder;
    // Static settlement under its own weight is left behind; the dynamic
    // stage starts from rest and must stay there.
    let vmax = col(r, "top.vy").iter().chain(col(r, "base.vy")).map(|v| v.abs()).fold(0.0, f64::max);
    let umax = col(r, "top.uy").iter().map(|v| v.abs()).fold(0.0, f64::max);
    // The column's weight: rho g H per metre of width, over 2 m of width.
    let weight = 2000.0 * 9.81 * 20.0 * 2.0;
    // Free fall for 0.5 s would reach 4.9 m/s; compare against that scale.
    eprintln!("after release: max |vy| {vmax:.3e} m/s, max |uy| at top {umax:.3e} m, weight {weight:.3e} N");
    // docs/boundaries.md states about 2e-6 m/s.
    assert!(vmax < 1e-5, "column moved after release: {vmax} m/s");
    assert!(umax < 1e-4, "column settled after release: {umax} m");

    // Without the static stage the same column falls onto its dashpots.
    let no_static = COLUMN.replace("static { steps = 40000  damping = 0.8  ratio = 1e-6 }", "static = none");
    let path2 = write_scene(&dir, "column_nostatic.dem", &no_static);
    let o2 = run_scene(&path2, &[]);
    let v2 = col(&o2.recorder, "top.vy").iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(v2 > 100.0 * vmax.max(1e-6), "no-static column did not move: {v2}");
}

#[test]
fn static_reactions_carry_the_column_weight() {
    let dir = tmp_dir("statics-reactions");
    let path = write_scene(&dir, "column.dem", COLUMN);
    let scene = demwave::load_scene(&path, &[]).unwrap();
    let mut c = demwave::compile(&scene).unwrap_or_else(|d| panic!("{}", d.render(&scene.path, &scene.text)));
    let held = c.statics.as_ref().expect("a static stage").held.clone();
    let (steps, ratio) = demwave::plan::run::start(&mut c).unwrap_or_else(|e| panic!("{}", e.message));
    // The held base disks' reactions are what the forces on them leave
    // unbalanced at the end of the static stage.
    let reaction: f64 = held.iter().map(|&k| -c.world.disks.fy[k as usize]).sum();
    // The column's weight: bulk density x g x its 20 m x 2 m.
    let weight = 2000.0 * 9.81 * 20.0 * 2.0;
    eprintln!(
        "{} held disks, static stage {steps} steps (ratio {ratio:.1e}): reactions {reaction:.6e} N, weight {weight:.6e} N ({:+.2e})",
        held.len(),
        reaction / weight - 1.0
    );
    assert!((reaction / weight - 1.0).abs() < 1e-3, "reactions {reaction} N against the weight {weight} N");
}

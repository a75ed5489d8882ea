//! Pattern C (Pattern B interior, one row of equal disks along the sides):
//! the rows touch along each side, every disk is bonded into the model, and
//! the scaled paper bar carries the pulse to the boundary row.

mod common;
use common::*;

#[test]
fn pattern_c_rows_are_bonded_into_the_pack_and_carry_the_wave() {
    let o = run_with(&bar(), SMALL_BAR, &["pattern=C", "beta_p=1.0"]);
    let (w, d) = (&o.world, &o.world.disks);
    let mut bonds = vec![0u32; d.len()];
    for b in 0..w.bonds.len() {
        bonds[w.contacts.i[b] as usize] += 1;
        bonds[w.contacts.j[b] as usize] += 1;
    }
    let loose = bonds.iter().filter(|&&n| n == 0).count();
    // The right row (between the top and bottom rows): the disks touching x = 200.
    let row: Vec<usize> = (0..d.len()).filter(|&k| (d.x0[k] + d.r[k] - 200.0).abs() < 1e-9 && d.y0[k] > 0.6 && d.y0[k] < 4.4).collect();
    let row_bonds: Vec<u32> = row.iter().map(|&k| bonds[k]).collect();
    let gaps: Vec<f64> = {
        let mut ys: Vec<(f64, f64)> = row.iter().map(|&k| (d.y0[k], d.r[k])).collect();
        ys.sort_by(|a, b| a.0.total_cmp(&b.0));
        ys.windows(2).map(|p| p[1].0 - p[0].0 - p[0].1 - p[1].1).collect()
    };
    let v = col(&o.recorder, "P5.vx");
    let p5 = v.iter().map(|x| x.abs()).fold(0.0, f64::max);
    eprintln!(
        "Pattern C: {} disks, {} bonds, {loose} unbonded; right row of {}: bonds per disk {:?}, largest gap {:.2e} m; P5 peak {p5:.4} m/s",
        d.len(),
        w.bonds.len(),
        row.len(),
        row_bonds,
        gaps.iter().cloned().fold(0.0, f64::max)
    );
    assert_eq!(loose, 0, "disks without a bond float free");
    assert!(row.len() >= 7, "right row of {} disks on a 5 m side", row.len());
    assert!(gaps.iter().all(|g| g.abs() < 1e-9), "row disks do not touch: gaps {gaps:?}");
    assert!(row_bonds.iter().all(|&n| n >= 2), "row disks bonded {row_bonds:?}");
    // The pulse reaches the boundary row (M = 0.5 m/s; a free row would see
    // about 2 M, a row cut off from the interior almost nothing).
    assert!((p5 - 0.5).abs() < 0.15, "P5 peak {p5}");
}

#[test]
fn tiled_rows_are_the_same_disks_in_packs_of_any_width_and_whole_on_a_period() {
    let dir = tmp_dir("tiled-rows");
    // Bottom-row disks (touching y = 0: interior disks stay above the row's
    // centre line) of a pack `width` wide, by x.
    let bottom_row = |width: f64, periodic: bool, tiled: bool| -> Vec<(f64, f64)> {
        let text = format!(
            "material rock {{ density = 2500 kg/m3  E_c = 1.25e9 Pa  bond {{ E_b = 1.25e9 Pa }} }}\n\
             pack p {{ pattern = C  box = (0, 0, {width}, 6)  r_min = 0.2  lambda = 1.5  seed = 1  brick = (3, 3)  rows = bottom, top  \
             tiled_rows = {tiled}  periodic = {} }}\nrun {{ duration = 0.001 }}\n",
            if periodic { "x" } else { "none" }
        );
        let path = write_scene(&dir, "rows.dem", &text);
        let scene = demwave::load_scene(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
        let w = demwave::compile(&scene).unwrap_or_else(|d| panic!("{}", d.message)).world;
        let d = &w.disks;
        let mut row: Vec<(f64, f64)> = (0..d.len()).filter(|&k| (d.y[k] - d.r[k]).abs() < 1e-12).map(|k| (d.x[k], d.r[k])).collect();
        row.sort_by(|a, b| a.0.total_cmp(&b.0));
        row
    };
    let same_disks = |a: &[(f64, f64)], b: &[(f64, f64)], upto: f64| {
        a.iter().filter(|p| p.0 + p.1 <= upto).all(|p| b.iter().any(|q| (q.0 - p.0).abs() < 1e-9 && (q.1 - p.1).abs() < 1e-12))
    };
    let (narrow, wide) = (bottom_row(10.0, false, true), bottom_row(17.0, false, true));
    // Six row disks to a brick (3.06 m as built: the default row radius
    // 0.26 m becomes 0.255), in whole steps from x = 0 within the 10 m.
    let r = narrow[0].1;
    assert!(narrow.iter().all(|p| p.1 == r) && (r - 0.26).abs() < 0.01, "{narrow:?}");
    assert_eq!(narrow.len(), (10.0 / (2.0 * r)).floor() as usize, "whole steps within 10 m: {narrow:?}");
    assert!((narrow[0].0 - r).abs() < 1e-12, "the first row disk touches x = 0");
    assert!(same_disks(&narrow, &wide, 10.0), "10 m and 17 m rows differ:\n{narrow:?}\n{wide:?}");
    // Periodic, three bricks: 18 disks touching all round.
    let period = bottom_row(9.0, true, true);
    assert_eq!(period.len(), 18);
    assert!(period.windows(2).all(|p| (p[1].0 - p[0].0 - 2.0 * r).abs() < 1e-9), "{period:?}");
    assert!(same_disks(&period, &wide, 9.0), "the periodic row is not the wide pack's");
    // Untiled rows are resized to fill each width: 10 m and 17 m differ.
    let (narrow, wide) = (bottom_row(10.0, false, false), bottom_row(17.0, false, false));
    assert!(!same_disks(&narrow, &wide, 10.0));
}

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

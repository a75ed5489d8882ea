//! Periodic models: pairs across a periodic edge see each other by the
//! minimum image, in bond detection, the neighbour grid and the force
//! kernels. Each test runs an open control next to the periodic model, so
//! a periodicity that silently did nothing would fail it.

mod common;
use common::*;

/// The benchmark reference lattice at 20 x 20: r = 0.25 m at spacing
/// 0.4995 m (every neighbour pair pre-compressed), unbonded, no damping.
fn reference(periodic: bool) -> String {
    format!(
        "material ref {{ disk_density = 625 / (pi * 0.25^2)  E_c = 2.5e9 Pa  friction = 0.5 }}\n\
         pack grid {{ pattern = A  box = (0, 0, 10, 10)  radius = 0.25  spacing = 0.4995 {} }}\n\
         run {{ duration = 0.02 s  dt = 1e-4 s  force_dt = true }}\n",
        if periodic { "periodic = x, y" } else { "" }
    )
}

fn touching_contacts(o: &demwave::plan::run::Outcome) -> usize {
    let (d, c) = (&o.world.disks, &o.world.contacts);
    let p = o.world.period;
    (0..c.len())
        .filter(|&k| {
            let (i, j) = (c.i[k] as usize, c.j[k] as usize);
            let (dx, dy) = demwave::model::period::separation(p.as_ref(), d.x[j] - d.x[i], d.y[j] - d.y[i]);
            (dx * dx + dy * dy).sqrt() < d.r[i] + d.r[j]
        })
        .count()
}

fn max_speed(o: &demwave::plan::run::Outcome) -> f64 {
    let d = &o.world.disks;
    (0..d.len()).map(|k| d.vx[k].hypot(d.vy[k])).fold(0.0, f64::max)
}

#[test]
fn periodic_reference_lattice_has_four_contacts_a_disk_and_stays_at_rest() {
    let dir = tmp_dir("periodic-ref");
    let per = run_scene(&write_scene(&dir, "per.dem", &reference(true)), &[]);
    let open = run_scene(&write_scene(&dir, "open.dem", &reference(false)), &[]);
    let n = per.world.disks.len();
    assert_eq!(n, 400);
    // 2 contacts per disk in the list (4 per disk, each shared by two).
    assert_eq!(per.world.contacts.len(), 2 * n, "periodic contact list");
    assert_eq!(touching_contacts(&per), 2 * n, "periodic contacts in touch after 200 steps");
    let (v_per, v_open) = (max_speed(&per), max_speed(&open));
    eprintln!("max |v| after 200 steps: periodic {v_per:.3e}, open {v_open:.3e} m/s; open contacts {}", open.world.contacts.len());
    // Every disk is pushed equally from all sides: nothing moves. The open
    // lattice's unbalanced edges spring out at about strain * c = 1 m/s.
    assert!(v_per < 1e-9, "periodic lattice moves: {v_per}");
    assert!(v_open > 0.1, "open control did not spring out: {v_open}");
    assert_eq!(open.world.contacts.len(), 2 * n - 40, "open lattice: the edge pairs have no partner");
}

/// A bonded 1D bar (100 m, 200 columns, y fixed) periodic along x or not,
/// its column 49 (x = 24.75 m) driven by a raised-cosine pulse that leaves
/// both ways.
fn ring(periodic: bool) -> String {
    format!(
        "param rho = 2500 kg/m3\nparam cp = 1000 m/s\n\
         material rock {{ density = rho  E_c = rho * cp^2 / 2  friction = 0  bond {{ E_b = rho * cp^2 / 2 }} }}\n\
         pack bar {{ pattern = A  box = (0, 0, 100, 1)  radius = 0.25 {} }}\n\
         fix all y\n\
         group source = box(24.5, 0, 25, 1)\n\
         wave pulse = raised_cosine(0.5 m/s, 0.01 s)\n\
         drive source {{ x = pulse }}\n\
         monitor meet {{ at = (74.75, 0.25)  record = vx }}\n\
         monitor seam {{ at = (99.75, 0.25)  record = vx }}\n\
         run {{ duration = 0.08 s }}\n",
        if periodic { "periodic = x" } else { "" }
    )
}

#[test]
fn a_pulse_wraps_through_the_seam_and_meets_itself_opposite_the_source() {
    let dir = tmp_dir("periodic-ring");
    let per = run_scene(&write_scene(&dir, "per.dem", &ring(true)), &[]);
    let open = run_scene(&write_scene(&dir, "open.dem", &ring(false)), &[]);
    let (p_meet, t_meet) = peak_in(&per.recorder, "meet.vx", 0.0, 0.08);
    let (o_meet, _) = peak_in(&open.recorder, "meet.vx", 0.0, 0.08);
    let (p_seam, t_seam) = peak_in(&per.recorder, "seam.vx", 0.0, 0.045);
    let (o_seam, _) = peak_in(&open.recorder, "seam.vx", 0.0, 0.045);
    eprintln!(
        "opposite the source: periodic {p_meet:.6} m/s at {t_meet:.5} s, open {o_meet:.6}; \
         last column before t = 0.045 s: periodic {p_seam:.6} at {t_seam:.5} s, open {o_seam:.3e}"
    );
    // The two halves travel 100 columns each way (one through the seam)
    // and arrive together: twice one pulse, to the lattice's symmetry.
    assert!((p_meet / o_meet - 2.0).abs() < 1e-3, "periodic / open peak opposite the source: {}", p_meet / o_meet);
    // Peak at 50 m / cp plus half the pulse.
    assert!((t_meet - 0.055).abs() < 0.01 * 0.055, "meeting time {t_meet}");
    // The left-going half crosses the seam 25 m from the source: it reaches
    // the last column at 25 m / cp (+ T/2); in the open bar nothing does.
    assert!((t_seam - 0.030).abs() < 0.02 * 0.030, "seam arrival {t_seam}");
    assert!(p_seam > 0.45 && o_seam < 1e-6, "seam peaks: periodic {p_seam}, open {o_seam}");
}

#[test]
fn periodic_runs_are_bit_identical_on_one_and_two_threads() {
    let dir = tmp_dir("periodic-threads");
    let path = write_scene(&dir, "per.dem", &ring(true));
    let pool = |n: usize| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
    let one = pool(1).install(|| run_scene(&path, &[]));
    let two = pool(2).install(|| run_scene(&path, &[]));
    for (a, b) in one.recorder.cols.iter().zip(&two.recorder.cols) {
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    assert_eq!(one.world.disks.x, two.world.disks.x);
}

/// A Pattern B pack of `tiles` x `tiles` copies of one 3 m brick.
fn tiled(tiles: usize, periodic: bool) -> String {
    let side = 3.0 * tiles as f64;
    format!(
        "material rock {{ density = 2500 kg/m3  E_c = 1e9 Pa  bond {{ E_b = 1e9 Pa }} }}\n\
         pack ground {{ pattern = B  box = (0, 0, {side}, {side})  r_min = 0.2  lambda = 1.5  seed = 3  brick = (3, 3) {} }}\n\
         run {{ duration = 0.001 s }}\n",
        if periodic { "periodic = x, y" } else { "" }
    )
}

#[test]
fn a_periodic_pbrick_pack_is_bonded_across_its_edges_like_its_inside() {
    let dir = tmp_dir("periodic-brick");
    let bonds = |tiles: usize, periodic: bool| {
        let o = run_scene(&write_scene(&dir, &format!("b{tiles}{periodic}.dem"), &tiled(tiles, periodic)), &[]);
        (o.world.disks.len(), o.world.bonds.len())
    };
    let (n1, b1) = bonds(1, true);
    let (n2, b2) = bonds(2, true);
    let (_, o1) = bonds(1, false);
    let (_, o2) = bonds(2, false);
    eprintln!("periodic: 1 brick {n1} disks {b1} bonds, 2x2 bricks {n2} disks {b2} bonds; open: {o1}, {o2} bonds");
    // Tiles of a periodic brick are exact copies with every seam bonded:
    // four tiles hold exactly four times the disks and the bonds.
    assert_eq!(n2, 4 * n1);
    assert_eq!(b2, 4 * b1);
    // Open, the outer edges lose their bonds (and inner seams keep theirs).
    assert!(o1 < b1 && o2 != 4 * o1, "open bonds {o1}, {o2}");
}

#[test]
fn a_periodic_pbrick_pack_repeats_with_the_real_brick_so_no_seam_pair_overlaps() {
    let dir = tmp_dir("periodic-seam");
    let o = run_scene(&write_scene(&dir, "seam.dem", &tiled(2, true)), &[]);
    let (d, period) = (&o.world.disks, o.world.period.expect("periodic"));
    // The brick comes out of jamming a little larger than the 3 m asked
    // for; the period must be two of it, not the 6 m box.
    eprintln!("period {:?}", period.length);
    assert!(period.length.iter().all(|&l| l > 6.0 && l < 6.1), "period {:?}", period.length);
    // The brick is opened until no pair overlaps, so no pair of the tiled
    // periodic pack may overlap either, across a seam or not (with the box
    // as period the seam pairs overlapped by up to 6.6 mm).
    let mut worst = f64::INFINITY;
    for i in 0..d.len() {
        for j in i + 1..d.len() {
            let (dx, dy) = demwave::model::period::separation(Some(&period), d.x[j] - d.x[i], d.y[j] - d.y[i]);
            worst = worst.min(dx.hypot(dy) - d.r[i] - d.r[j]);
        }
    }
    eprintln!("smallest gap {worst:.3e} m");
    assert!(worst > -1e-9, "a pair overlaps by {:.3e} m", -worst);
}

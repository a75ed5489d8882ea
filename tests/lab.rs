//! The lab tests (`scripts/lab/ucs.dem`, `scripts/lab/brazilian.dem`,
//! `demwave post uniaxial` and `brazilian`): the uniaxial strength and
//! modulus converge as the sample's disks halve in area, the Brazilian
//! strength over the uniaxial is a bonded-particle model's, the commands'
//! files read back, and the calibration script finds its strength.

mod common;
use common::*;

fn ucs() -> std::path::PathBuf {
    root().join("scripts/lab/ucs.dem")
}

/// Strength (Pa), Young's modulus (Pa), Poisson's ratio and disk count.
type Figures = (f64, f64, f64, usize);

/// The figures of the sample at `r_min` and `seed`.
fn test_at(r_min: &str, seed: &str) -> Figures {
    let (r, s) = (format!("r_min={r_min}"), format!("seed={seed}"));
    let o = run_scene(&ucs(), &[r.as_str(), s.as_str()]);
    let u = demwave::post::lab::uniaxial(&demwave::post::Histories::recorded(&o.recorder), 2.0, 4.0).unwrap();
    (u.strength, u.modulus, u.poisson, o.world.disks.len())
}

/// The Brazilian tensile strength (Pa) of the disk at `r_min` and `seed`.
fn brazilian_at(r_min: &str, seed: &str) -> f64 {
    let (r, s) = (format!("r_min={r_min}"), format!("seed={seed}"));
    let o = run_scene(&root().join("scripts/lab/brazilian.dem"), &[r.as_str(), s.as_str()]);
    demwave::post::lab::brazilian(&demwave::post::Histories::recorded(&o.recorder), 4.0).unwrap().strength
}

#[test]
fn uniaxial_strength_and_modulus_converge_as_the_disk_count_doubles() {
    // Three seeds at each size, 1 650 and 3 300 disks (a sample scatters
    // by some 12 % in strength from seed to seed: weakest links), the
    // means compared. The pack is one pbrick (tiled 2 x 2, the tiles'
    // repeats made it 14 % stronger at the coarser size than at the
    // finer). The runs go side by side: making a pack is one thread's work.
    let sizes = ["0.0283m", "0.02m"];
    let (runs, brazilian): (Vec<Vec<Figures>>, Vec<f64>) = std::thread::scope(|s| {
        let handles: Vec<Vec<_>> =
            sizes.iter().map(|r_min| ["1", "2", "3"].iter().map(|seed| s.spawn(move || test_at(r_min, seed))).collect()).collect();
        let disks: Vec<_> = ["1", "2", "3"].iter().map(|seed| s.spawn(move || brazilian_at("0.04m", seed))).collect();
        (
            handles.into_iter().map(|h| h.into_iter().map(|h| h.join().unwrap()).collect()).collect(),
            disks.into_iter().map(|h| h.join().unwrap()).collect(),
        )
    });
    let mut means = Vec::new();
    for (r_min, runs) in sizes.iter().zip(&runs) {
        let mean = |k: usize| runs.iter().map(|r| [r.0, r.1, r.2][k]).sum::<f64>() / runs.len() as f64;
        let (strength, modulus, poisson) = (mean(0), mean(1), mean(2));
        eprintln!(
            "uniaxial, r_min {r_min} ({}-{} disks): strength {:.3} MPa (seeds {:?}), E {:.3} GPa, Poisson's ratio {poisson:.4}",
            runs.iter().map(|r| r.3).min().unwrap(),
            runs.iter().map(|r| r.3).max().unwrap(),
            strength / 1e6,
            runs.iter().map(|r| format!("{:.3}", r.0 / 1e6)).collect::<Vec<_>>(),
            modulus / 1e9
        );
        // A bonded pack of these moduli: E near rho cp^2 (2.5 GPa), up to twice it.
        assert!((2.5e9..5e9).contains(&modulus), "E {modulus}");
        assert!((0.0..0.5).contains(&poisson), "Poisson's ratio {poisson}");
        means.push((strength, modulus));
    }
    // The Brazilian test of the same material (at 0.04 m, where the
    // uniaxial strength is within 6 % of these): its strength in tension
    // over the uniaxial strength. Bonded disks and
    // spheres give a ratio several times a rock's (about 1/20 to 1/10),
    // which is what clumped and flat-jointed particles were made to lower
    // (Potyondy & Cundall 2004; Cho, Martin & Sego 2007).
    let tension = brazilian.iter().sum::<f64>() / brazilian.len() as f64;
    let ratio = tension / means[0].0;
    eprintln!(
        "Brazilian, r_min 0.04m: {:.3} MPa (seeds {:?}), over the uniaxial strength {ratio:.3}",
        tension / 1e6,
        brazilian.iter().map(|b| format!("{:.3}", b / 1e6)).collect::<Vec<_>>()
    );
    assert!((0.1..0.4).contains(&ratio), "Brazilian over uniaxial strength {ratio}");
    let (coarse, fine) = (means[0], means[1]);
    let (ds, de) = (fine.0 / coarse.0 - 1.0, fine.1 / coarse.1 - 1.0);
    eprintln!("uniaxial, twice the disks: strength {:+.2} %, E {:+.2} %", 100.0 * ds, 100.0 * de);
    // Both within 5 % (from 830 to 1 650 disks the strength moved 5.4 %).
    assert!(de.abs() < 0.05, "E {:.3} GPa at twice the disks, {:.3} GPa", fine.1 / 1e9, coarse.1 / 1e9);
    assert!(ds.abs() < 0.05, "strength {:.3} MPa at twice the disks, {:.3} MPa", fine.0 / 1e6, coarse.0 / 1e6);
}

#[test]
fn the_uniaxial_command_writes_its_curve_and_refuses_what_it_cannot_read() {
    let dir = tmp_dir("lab-uniaxial");
    let run = dir.join("run");
    let demwave = |args: &[&str]| std::process::Command::new(env!("CARGO_BIN_EXE_demwave")).args(args).output().unwrap();
    let o = demwave(&["run", ucs().to_str().unwrap(), "--quiet", "--out", run.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = demwave(&["post", "uniaxial", run.to_str().unwrap(), "--width", "2", "--height", "4"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("uniaxial strength"));
    let mut reader = csv::Reader::from_path(run.join("uniaxial.csv")).unwrap();
    assert_eq!(reader.headers().unwrap().iter().collect::<Vec<_>>(), ["axial_strain", "lateral_strain", "stress"]);
    let rows: Vec<Vec<f64>> = reader.records().map(|r| r.unwrap().iter().map(|v| v.parse().unwrap()).collect()).collect();
    assert!(rows.len() > 100 && rows.iter().all(|r| r.len() == 3));
    assert!(rows.windows(2).all(|w| w[1][0] >= w[0][0]), "the axial strain goes back");
    assert_eq!(image::open(run.join("uniaxial.png")).unwrap().to_rgb8().dimensions(), (800, 500));
    // A run without the test's monitors, and a sample of no size.
    let bar = dir.join("bar");
    let o = demwave(&["run", root().join("scripts/verify/spall.dem").to_str().unwrap(), "--quiet", "--out", bar.to_str().unwrap()]);
    assert!(o.status.success());
    for (args, message) in [
        (vec!["post", "uniaxial", bar.to_str().unwrap(), "--width", "2", "--height", "4"], "no history `top_platen.fy`"),
        (vec!["post", "uniaxial", run.to_str().unwrap(), "--width", "0", "--height", "4"], "must be positive lengths"),
    ] {
        let o = demwave(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(message), "expected `{message}` in {err}");
    }
}

#[test]
fn the_calibration_script_finds_the_bond_strength_for_a_target_uniaxial_strength() {
    // scripts/lab/calibrate_ucs.rhai: the tensile strength scaled by the
    // target over the strength measured, run after run, to within 1 %.
    let dir = tmp_dir("lab-calibrate");
    let script = root().join("scripts/lab/calibrate_ucs.rhai");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_demwave"))
        .args(["script", script.to_str().unwrap(), "--", "target=5e6"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "{out}\n{err}");
    eprintln!("{out}");
    let mut reader = csv::Reader::from_path(dir.join("out/calibrate_ucs/runs.csv")).unwrap();
    let rows: Vec<Vec<f64>> = reader.records().map(|r| r.unwrap().iter().map(|v| v.parse().unwrap()).collect()).collect();
    let last = rows.last().unwrap();
    assert!((last[3] / 5e6 - 1.0).abs() < 0.01, "the last run's strength {} Pa", last[3]);
    // From 2 MPa (7.2 MPa of strength) in a few runs: the strength goes
    // nearly as the bonds' strengths.
    assert!(rows.len() <= 4, "{} runs", rows.len());
    assert!(rows.iter().all(|r| (r[2] / r[1] - 2.0).abs() < 1e-12), "the shear strength is twice the tensile");
}

#[test]
fn a_disk_shaped_pack_keeps_the_disks_in_its_circle_and_a_bad_circle_is_refused_at_its_place() {
    let scene = demwave::load_scene(&root().join("scripts/lab/brazilian.dem"), &["r_min=0.08m"]).unwrap();
    let c = demwave::compile_unmeasured(&scene).unwrap();
    let d = &c.world.disks;
    assert!(d.len() > 100);
    assert!((0..d.len()).all(|k| (d.x[k] - 2.0).hypot(d.y[k] - 2.0) <= 2.0), "a disk outside the circle");
    let dir = tmp_dir("lab-within");
    let text = std::fs::read_to_string(root().join("scripts/lab/brazilian.dem")).unwrap();
    for (within, message) in [
        ("circle(R, R, 3 m)", "the circle must lie within the pack's box"),
        ("circle(R, R, -1 m)", "the circle's radius must be positive"),
        ("box(0, 0, 1, 1)", "expected `within = circle(x, y, radius)`"),
        ("circle(R, R, 1 s)", "unit mismatch"),
    ] {
        let bad = write_scene(&dir, "bad.dem", &text.replace("circle(R, R, R)", within));
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_demwave")).args(["check", bad.to_str().unwrap()]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{within}: {err}");
        assert!(err.contains("bad.dem:") && err.contains(message), "{within}: expected `{message}` in {err}");
    }
}

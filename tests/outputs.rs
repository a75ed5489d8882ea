//! Output files: histories.csv, result.h5 (read back), summary.json, and the
//! `.partial` discipline.

mod common;
use common::*;
use demwave::io::h5;

#[test]
fn run_writes_csv_hdf5_and_summary_that_agree() {
    let dir = tmp_dir("outputs");
    let out = dir.join("barA");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_demwave"))
        .args(["run", bar().to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap()])
        .args(SMALL_BAR.iter().flat_map(|s| ["--set", s]))
        .status()
        .unwrap();
    assert!(status.success());
    for f in ["histories.csv", "result.h5", "summary.json"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let leftovers: Vec<_> =
        std::fs::read_dir(&out).unwrap().filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().contains("partial")).collect();
    assert!(leftovers.is_empty(), "partial files left: {leftovers:?}");

    let csv = std::fs::read_to_string(out.join("histories.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "t");
    assert!(header.contains(&"P5.vx") && header.contains(&"P1.ux"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    let k = header.iter().position(|h| *h == "P5.vx").unwrap();
    let csv_p5: Vec<f64> = rows.iter().map(|r| r[k]).collect();

    let h5_path = out.join("result.h5");
    let t = h5::read_f64(&h5_path, "histories/t").unwrap();
    let p5 = h5::read_f64(&h5_path, "histories/P5.vx").unwrap();
    assert_eq!(t.len(), rows.len());
    for (a, b) in p5.iter().zip(&csv_p5) {
        assert!((a - b).abs() <= 1e-8 * a.abs().max(1e-12), "{a} vs {b}");
    }
    let x = h5::read_f64(&h5_path, "particles/x").unwrap();
    assert_eq!(x.len(), 4000);
    let scene_attr = h5::read_attr(&h5_path, "scene").unwrap().unwrap();
    assert!(scene_attr.contains("raised_cosine"));
    // Typed attributes: numbers as numbers, each param in /params with its unit.
    use demwave::io::h5::{read_group_attr, Attr};
    assert!(matches!(read_group_attr(&h5_path, "", "dt").unwrap(), Some(Attr::Number(dt)) if dt > 0.0));
    assert!(matches!(read_group_attr(&h5_path, "", "steps").unwrap(), Some(Attr::Integer(n)) if n > 0));
    assert_eq!(read_group_attr(&h5_path, "params", "length").unwrap(), Some(Attr::Number(200.0)));
    assert_eq!(read_group_attr(&h5_path, "params", "length.unit").unwrap(), Some(Attr::Text("m".into())));
    assert_eq!(read_group_attr(&h5_path, "params", "cp.unit").unwrap(), Some(Attr::Text("m/s".into())));
    assert_eq!(read_group_attr(&h5_path, "params", "right").unwrap(), Some(Attr::Text("viscous".into())));

    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["particles"], 4000);
    let peak = summary["peaks"]["P5.vx"]["peak_abs"].as_f64().unwrap();
    assert!((peak - 0.5).abs() < 0.005, "summary peak {peak}");
    assert!(summary["particle_steps_per_second"].as_f64().unwrap() > 0.0);
    assert!(summary["stage_seconds"].as_array().unwrap().iter().any(|s| s["stage"] == "viscous boundary right"));

    // If h5py is importable, it must read the file too.
    let py = std::process::Command::new("python3")
        .args([
            "-c",
            &format!(
                "import h5py; f = h5py.File('{}'); assert f.attrs['dt'] * 2 == 2 * float(f.attrs['dt']); assert f['params'].attrs['length'] == 200.0; print(len(f['histories/P5.vx']), f['particles/x'].shape[0])",
                h5_path.display()
            ),
        ])
        .output();
    if let Ok(py) = py {
        if py.status.success() {
            let s = String::from_utf8_lossy(&py.stdout);
            assert_eq!(s.trim(), format!("{} 4000", rows.len()));
        }
    }
}

#[test]
fn plan_lists_only_declared_effects() {
    let run = |sets: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_demwave"))
            .args(["plan", bar().to_str().unwrap()])
            .args(sets.iter().flat_map(|s| ["--set", *s]))
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    let viscous = run(SMALL_BAR);
    assert!(viscous.contains("viscous boundary right"));
    assert!(viscous.contains("bonded contacts"));
    assert!(!viscous.contains("gravity"));
    assert!(!viscous.contains("local damping"));
    assert!(!viscous.contains("static"));
    let free = run(&[SMALL_BAR, &["right=free"]].concat());
    assert!(!free.contains("viscous boundary"), "{free}");
    assert!(free.contains("boundary right: free"));
}

/// With no monitor of forces, the fused gather does not store the disk
/// forces each step; the final world's are made from the contact list.
/// They must be the same bits as a run that stores them every step (a
/// monitor of `fx` makes it), and nothing else may change.
#[test]
fn disk_forces_made_on_demand_equal_the_stored_ones() {
    let dir = tmp_dir("forces-on-demand");
    let text = std::fs::read_to_string(bar()).unwrap();
    let stored = write_scene(&dir, "bar_fx.dem", &(text + "\nmonitor F { at = (100, 2.5)  record = fx }\n"));
    let plain = run_with(&bar(), SMALL_BAR, &[]);
    let with_fx = run_with(&stored, SMALL_BAR, &[]);
    let (a, b) = (&plain.world.disks, &with_fx.world.disks);
    let moving = a.fx.iter().filter(|f| **f != 0.0).count();
    assert!(moving > 100, "only {moving} disks carry a force at the end: the comparison would be empty");
    for k in 0..a.len() {
        assert_eq!(a.fx[k].to_bits(), b.fx[k].to_bits(), "disk {k}: fx {} against {}", a.fx[k], b.fx[k]);
        assert_eq!(a.fy[k].to_bits(), b.fy[k].to_bits(), "disk {k}: fy");
        assert_eq!(a.torque[k].to_bits(), b.torque[k].to_bits(), "disk {k}: torque");
        assert_eq!(a.vx[k].to_bits(), b.vx[k].to_bits(), "disk {k}: vx");
    }
    for (name, c) in plain.recorder.names.iter().zip(&plain.recorder.cols) {
        assert_eq!(c, col(&with_fx.recorder, name), "history {name} changed with a force monitor");
    }
}

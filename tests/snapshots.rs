//! Snapshots for ParaView: `.vtu` files and a `.pvd` series in the run's
//! folder and `/snapshots` in `result.h5`, read back and checked against
//! the run's own histories and the model's start.

mod common;

use common::{tmp_dir, write_scene};

const SCENE: &str = "\
material rock { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }
pack bar { box = (0, 0, 20, 2)  radius = 0.25 m }
wave pulse = raised_cosine(0.5 m/s, 5 ms)
drive left { x = pulse }
boundary right { kind = viscous }
snapshot { every = 5 ms  fields = vx, ux, omega }
monitor P { at = (10.25 m, 1.25 m)  record = vx, ux }
run { duration = 0.02 s }
";

/// A `.vtu` as its XML header (text) and its raw appended data (bytes after `_`).
struct Vtu {
    xml: String,
    data: Vec<u8>,
}

fn read_vtu(path: &std::path::Path) -> Vtu {
    let bytes = std::fs::read(path).unwrap();
    let marker = b"<AppendedData encoding=\"raw\">\n_";
    let at = bytes.windows(marker.len()).position(|w| w == marker).expect("raw appended data");
    Vtu { xml: String::from_utf8(bytes[..at].to_vec()).unwrap(), data: bytes[at + marker.len()..].to_vec() }
}

/// The values of the appended DataArray named `name`, each `N` bytes,
/// checked against its byte count.
fn array<const N: usize>(v: &Vtu, name: &str) -> Vec<[u8; N]> {
    let key = format!("Name=\"{name}\"");
    let at = v.xml.find(&key).unwrap_or_else(|| panic!("no DataArray {name}"));
    let tag = &v.xml[at..at + v.xml[at..].find("/>").unwrap()];
    let offset: usize = tag.split("offset=\"").nth(1).unwrap().split('"').next().unwrap().parse().unwrap();
    let count = u64::from_le_bytes(v.data[offset..offset + 8].try_into().unwrap()) as usize;
    assert_eq!(count % N, 0, "{name}");
    v.data[offset + 8..offset + 8 + count].chunks(N).map(|c| c.try_into().unwrap()).collect()
}

fn f64s(v: &Vtu, name: &str) -> Vec<f64> {
    array::<8>(v, name).into_iter().map(f64::from_le_bytes).collect()
}

/// A `.pvd` collection's entries: (time, file).
fn pvd_files(path: &std::path::Path) -> Vec<(f64, String)> {
    let pvd = std::fs::read_to_string(path).unwrap();
    pvd.lines()
        .filter(|l| l.starts_with("<DataSet"))
        .map(|l| {
            let field = |k: &str| l.split(&format!("{k}=\"")).nth(1).unwrap().split('"').next().unwrap().to_string();
            (field("timestep").parse().unwrap(), field("file"))
        })
        .collect()
}

/// `demwave run SCENE --out OUT`, which must succeed; `out`.
fn run_into(scene: &std::path::Path, out: &std::path::Path) -> std::path::PathBuf {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_demwave"))
        .args(["run", scene.to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out.to_path_buf()
}

#[test]
fn snapshots_read_back_agree_with_the_histories_and_the_hdf5_copy() {
    let dir = tmp_dir("snapshots");
    let scene = write_scene(&dir, "bar.dem", SCENE);
    let out = run_into(&scene, &dir.join("out"));
    // The series: snapshots at 0, 5, 10, 15 and 20 ms.
    let files = pvd_files(&out.join("snapshots.pvd"));
    assert_eq!(files.len(), 5, "{files:?}");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let dt = summary["dt"].as_f64().unwrap();
    for (k, (t, _)) in files.iter().enumerate() {
        // The first step's end within half a step of the snapshot time.
        assert!((t - 0.005 * k as f64).abs() <= 0.5 * dt * (1.0 + 1e-9), "snapshot {k} at {t} (dt {dt})");
    }
    let csv = std::fs::read_to_string(out.join("histories.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    let h5 = out.join("result.h5");
    let h5_history = ["P.vx", "P.ux"].map(|n| demwave::io::h5::read_f64(&h5, &format!("histories/{n}")).unwrap());
    for (k, (t, file)) in files.iter().enumerate() {
        let vtu = read_vtu(&out.join(file));
        let (r, vx, ux, spin) = (f64s(&vtu, "radius"), f64s(&vtu, "vx"), f64s(&vtu, "ux"), f64s(&vtu, "spin"));
        assert_eq!(r.len(), 160);
        assert!(r.iter().all(|&r| r == 0.25));
        assert_eq!((vx.len(), ux.len(), spin.len()), (160, 160, 160));
        let materials: Vec<i32> = array::<4>(&vtu, "material").into_iter().map(i32::from_le_bytes).collect();
        assert_eq!(materials, vec![0; 160]);
        let offsets: Vec<i32> = array::<4>(&vtu, "offsets").into_iter().map(i32::from_le_bytes).collect();
        assert_eq!(offsets, (1..=160).collect::<Vec<i32>>(), "one vertex cell a disk");
        assert_eq!(array::<1>(&vtu, "types"), vec![[1u8]; 160], "VTK_VERTEX");
        // The monitored disk (the lattice point (10.25, 1.25)) in the
        // snapshot equals the histories' row at the snapshot's time.
        let row = rows.iter().position(|row| (row[0] - t).abs() < 1e-12).unwrap_or_else(|| panic!("no history row at {t}"));
        let disk = monitored(&vtu);
        // (the HDF5 histories: full precision; the CSV has ten digits)
        assert_eq!(vx[disk], h5_history[0][row], "snapshot {k}: vx");
        assert_eq!(ux[disk], h5_history[1][row], "snapshot {k}: ux");
        assert!((vx[disk] - rows[row][1]).abs() <= 1e-9 * vx[disk].abs().max(1e-12));
        if k == 0 {
            assert!(ux.iter().all(|&u| u == 0.0) && vx.iter().all(|&v| v == 0.0));
        }
        // The HDF5 copy holds the same numbers.
        let h5_vx = demwave::io::h5::read_f64(&h5, &format!("snapshots/{k:04}/vx")).unwrap();
        assert_eq!(h5_vx, vx, "snapshot {k}: HDF5 vx");
        let h5_t = demwave::io::h5::read_group_attr(&h5, &format!("snapshots/{k:04}"), "t").unwrap();
        assert_eq!(h5_t, Some(demwave::io::h5::Attr::Number(*t)));
    }
    // The pulse has passed the middle by the last snapshot.
    let last = read_vtu(&out.join(&files[4].1));
    assert!(f64s(&last, "ux").iter().any(|&u| u > 1e-3));
}

/// Index of the disk that started at (10.25, 1.25) among the snapshot's points.
fn monitored(vtu: &Vtu) -> usize {
    let p = f64s(vtu, "points");
    // Displaced by at most micrometres: the nearest point.
    let d = |k: usize| (p[3 * k] - 10.25).hypot(p[3 * k + 1] - 1.25);
    let k = (0..p.len() / 3).min_by(|&a, &b| d(a).total_cmp(&d(b))).unwrap();
    assert!(d(k) < 0.01, "the monitored disk is {} m away", d(k));
    k
}

/// `bonds = true`: each snapshot's intact bonds as lines with their force;
/// summed per disk by this test, they give the disk force the run
/// gathered itself (a lattice's disks touch through their bonds only),
/// and the `pack` cell data numbers the packs in order.
#[test]
fn bond_snapshots_sum_to_the_disk_forces_and_packs_are_cell_data() {
    let dir = tmp_dir("snapshots-bonds");
    let text = SCENE
        .replace("snapshot { every = 5 ms  fields = vx, ux, omega }", "snapshot { every = 5 ms  fields = fx, fy  bonds = true }")
        .replace(
            "pack bar { box = (0, 0, 20, 2)  radius = 0.25 m }",
            "pack bar { box = (0, 0, 10, 2)  radius = 0.25 m }\npack far { box = (10, 0, 20, 2)  radius = 0.25 m  bonded_to = bar }",
        );
    let out = run_into(&write_scene(&dir, "bonds.dem", &text), &dir.join("out"));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let bonds = summary["bonds"].as_u64().unwrap() as usize;
    let pvd = std::fs::read_to_string(out.join("bonds.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 5, "{pvd}");
    let mut worst = 0.0f64;
    for k in 1..5 {
        let disks = read_vtu(&out.join(format!("snapshots/snapshot_{k:04}.vtu")));
        let lines = read_vtu(&out.join(format!("snapshots/bonds_{k:04}.vtu")));
        let pack: Vec<i32> = array::<4>(&disks, "pack").into_iter().map(i32::from_le_bytes).collect();
        let n = pack.len();
        assert!(pack.windows(2).all(|w| w[0] <= w[1]) && pack[0] == 0 && pack[n - 1] == 1, "packs in build order");
        assert_eq!(pack.iter().filter(|&&p| p == 0).count(), n / 2, "two packs of the same size");
        let ends: Vec<i32> = array::<4>(&lines, "connectivity").into_iter().map(i32::from_le_bytes).collect();
        let force = f64s(&lines, "force");
        assert_eq!(ends.len(), 2 * bonds, "every bond a line");
        let (fx, fy) = (f64s(&disks, "fx"), f64s(&disks, "fy"));
        let (mut sx, mut sy) = (vec![0.0; n], vec![0.0; n]);
        for b in 0..bonds {
            let (i, j) = (ends[2 * b] as usize, ends[2 * b + 1] as usize);
            sx[j] += force[3 * b];
            sy[j] += force[3 * b + 1];
            sx[i] -= force[3 * b];
            sy[i] -= force[3 * b + 1];
        }
        let scale = fx.iter().map(|f| f.abs()).fold(0.0, f64::max);
        assert!(scale > 0.0, "snapshot {k}: no force");
        for d in 0..n {
            worst = worst.max((sx[d] - fx[d]).abs().max((sy[d] - fy[d]).abs()) / scale);
        }
    }
    eprintln!("bond forces summed per disk against the disk forces: largest difference {worst:.2e} of the peak");
    assert!(worst < 1e-9, "{worst}");
}

/// `cracks = true`: each snapshot's cracks so far as lines (two points a
/// crack), with their time and mode, read back against `cracks.csv`.
#[test]
fn crack_snapshots_hold_the_cracks_so_far_as_lines() {
    let dir = tmp_dir("snapshots-cracks");
    let spall = std::fs::read_to_string(common::root().join("scripts/verify/spall.dem")).unwrap()
        + "snapshot { at = (0.2 s, 0.3 s, 0.42 s)  fields = vx  cracks = true }\n";
    let scene = write_scene(&dir, "spall.dem", &spall);
    let out = run_into(&scene, &dir.join("out"));
    let files = pvd_files(&out.join("cracks.pvd"));
    assert_eq!(files.len(), 3, "{files:?}");
    let mut csv = csv::Reader::from_path(out.join("cracks.csv")).unwrap();
    let cracks: Vec<(f64, String)> = csv.records().map(|r| r.unwrap()).map(|r| (r[1].parse().unwrap(), r[4].to_string())).collect();
    for (t, file) in &files {
        let vtu = read_vtu(&out.join(file));
        let so_far: Vec<&(f64, String)> = cracks.iter().filter(|c| c.0 <= t + 1e-9).collect();
        let times = f64s(&vtu, "time");
        let modes: Vec<i32> = array::<4>(&vtu, "mode").into_iter().map(i32::from_le_bytes).collect();
        assert_eq!(times.len(), so_far.len(), "snapshot at {t}");
        assert_eq!(f64s(&vtu, "points").len(), 6 * so_far.len(), "two points a crack");
        assert_eq!(array::<1>(&vtu, "types"), vec![[3u8]; so_far.len()], "VTK_LINE");
        for (k, c) in so_far.iter().enumerate() {
            assert!((times[k] - c.0).abs() <= 1e-9 * c.0, "crack {k}: time {} against {}", times[k], c.0);
            assert_eq!(modes[k], if c.1 == "tension" { 1 } else { 2 });
        }
        eprintln!("cracks snapshot at {t} s: {} cracks", so_far.len());
    }
    // Before the pulse is back from the free end: none; at the end, some.
    assert_eq!(f64s(&read_vtu(&out.join(&files[0].1)), "time").len(), 0);
    assert!(!f64s(&read_vtu(&out.join(&files[2].1)), "time").is_empty());
}

//! Outputs are all or nothing: a run that fails at its last write leaves
//! none of its three files under a final name; a run killed at any moment
//! leaves a partial HDF5 file whose histories all have one length (and
//! `complete = 0`), and what it had recorded reached the disk within
//! seconds.

mod common;
use common::script::demwave;
use common::*;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use demwave::io::h5::{read_attr, read_f64};

/// 20 000 disks recorded every step for 20 s of simulated time: it runs
/// for far longer than the kills below wait.
const LONG: &str = "\
material rock { density = 2500 kg/m3  E_c = 1e9 Pa }
pack ground { pattern = A  box = (0, 0, 100, 50)  radius = 0.25 }
monitor a { at = (50, 25)  record = vx, vy, ux }
monitor b { at = (10, 10)  record = uy }
wave pulse = raised_cosine(0.1 m/s, 0.5 s)
drive left { x = pulse }
run { duration = 20 s }
";

const SHORT: &str = "\
material rock { density = 2500 kg/m3  E_c = 1e9 Pa }
pack ground { pattern = A  box = (0, 0, 10, 2)  radius = 0.25 }
monitor a { at = (5, 1)  record = vx }
run { duration = 0.01 s }
";

#[test]
fn a_run_whose_last_write_fails_leaves_no_final_file() {
    let dir = tmp_dir("all-or-nothing");
    write_scene(&dir, "scene.dem", SHORT);
    // A folder where summary.json should go: its rename fails.
    std::fs::create_dir_all(dir.join("out/summary.json")).unwrap();
    let o = demwave(&["run", "scene.dem", "--quiet", "--out", "out"], &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("summary.json"), "{err}");
    let out = dir.join("out");
    assert!(!out.join("histories.csv").exists() && !out.join("result.h5").exists(), "a final name after a failed run");
    assert!(out.join("histories.csv.partial").is_file() && out.join("result.h5.partial").is_file());
    assert!(out.join("summary.json.partial").is_file(), "the summary's partial name is summary.json.partial");
    // And a run that succeeds gives all three their names, with complete = 1.
    std::fs::remove_dir_all(&out).unwrap();
    let o = demwave(&["run", "scene.dem", "--quiet", "--out", "out"], &dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["histories.csv", "result.h5", "summary.json"] {
        assert!(out.join(f).is_file(), "{f}");
        assert!(!out.join(format!("{f}.partial")).exists(), "{f}.partial left behind");
    }
    assert_eq!(read_attr(&out.join("result.h5"), "complete").unwrap().as_deref(), Some("1"));
}

#[test]
fn a_killed_run_leaves_consistent_partial_files_flushed_within_seconds() {
    let dir = tmp_dir("kill");
    write_scene(&dir, "scene.dem", LONG);
    let names = ["t", "a.vx", "a.vy", "a.ux", "b.uy"];
    for (k, wait) in [3.5, 2.3, 4.1, 2.9].into_iter().enumerate() {
        let out = dir.join(format!("out{k}"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_demwave"))
            .args(["run", "scene.dem", "--quiet", "--threads", "1", "--out", out.to_str().unwrap()])
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        std::thread::sleep(Duration::from_secs_f64(wait));
        assert!(child.try_wait().unwrap().is_none(), "the run ended before the kill; make it longer");
        // What was recorded more than a flush interval (2 s) ago is on disk.
        let csv = std::fs::read_to_string(out.join("histories.csv.partial")).unwrap_or_default();
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let elapsed = start.elapsed().as_secs_f64();
        assert!(csv.lines().count() > 10, "after {elapsed:.1} s only {} lines of histories on disk", csv.lines().count());
        let h5 = out.join("result.h5.partial");
        assert!(!out.join("result.h5").exists() && !out.join("histories.csv").exists());
        let lens: Vec<usize> = names.iter().map(|n| read_f64(&h5, &format!("histories/{n}")).unwrap().len()).collect();
        assert!(lens.iter().all(|&l| l == lens[0]), "kill {k} after {wait} s: datasets of lengths {lens:?}");
        assert!(lens[0] > 0, "kill {k}: nothing in the HDF5 file after {wait} s");
        // In whole batches of 1024 rows (one chunk): by count, so the
        // file's bytes do not depend on the clock.
        assert_eq!(lens[0] % 1024, 0, "kill {k}: {} rows in the HDF5 file", lens[0]);
        assert_eq!(read_attr(&h5, "complete").unwrap().as_deref(), Some("0"));
        // The rows in the file are the run's first rows, in order.
        let t = read_f64(&h5, "histories/t").unwrap();
        assert!(t.windows(2).all(|w| w[1] > w[0]) && t[0] == 0.0);
    }
}

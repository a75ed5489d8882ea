//! One model over MPI ranks (`--features mpi`, run under `mpirun`): the
//! scaled paper scenes and a flowing pack give the bytes of one process
//! on 1 to 4 ranks, a checkpoint written on N ranks resumes on M, and
//! faults end every rank with one message. `.ci/run` runs it:
//!
//! ```text
//! CARGO_TARGET_DIR=target/mpi cargo test --release --features mpi --test ranks
//! ```
//!
//! With `DEMWAVE_SERIAL_BIN` set (CI sets it to the default build's
//! binary), the one-process reference is that build's too.
#![cfg(feature = "mpi")]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{root, tmp_dir};

const BIN: &str = env!("CARGO_BIN_EXE_demwave");

fn mpirun(ranks: usize) -> Command {
    let mut c = Command::new("mpirun");
    c.args(["--oversubscribe", "--allow-run-as-root", "-np", &ranks.to_string(), BIN]);
    c.current_dir(root());
    c
}

fn one_process(bin: &str) -> Command {
    let mut c = Command::new(bin);
    c.current_dir(root());
    c
}

fn out_of(c: &mut Command) -> Output {
    c.output().expect("the command starts")
}

fn ran(o: &Output, what: &str) {
    assert!(o.status.success(), "{what}: {}\n{}", o.status, String::from_utf8_lossy(&o.stderr));
}

fn bytes(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&bytes(dir, "summary.json")).expect("summary.json")
}

/// The scaled scenes of the issue, each with what it exercises.
fn scenes() -> Vec<(&'static str, &'static str, Vec<&'static str>)> {
    vec![
        ("bar", "scripts/paper/bar_lf_rv.dem", vec!["length=200", "height=5", "T=0.1", "duration=0.45"]),
        ("lamb", "scripts/paper/lamb.dem", vec!["size=25", "T=0.1", "monitor_x=5", "duration=0.45"]),
        ("tunnel", "scripts/paper/tunnel.dem", vec!["width=60", "height=60", "tunnel_r=5", "T=0.05", "duration=0.15"]),
        (
            "tunnel_ff",
            "scripts/paper/tunnel.dem",
            vec!["width=60", "height=60", "tunnel_r=5", "T=0.05", "duration=0.15", "sides=free_field", "tiled_rows=false"],
        ),
        ("site", "scripts/site/layer_on_rock.dem", vec!["width=10", "H=10", "depth=20", "duration=1"]),
        (
            "site_constant_q",
            "scripts/site/layer_on_rock.dem",
            vec!["width=10", "H=10", "depth=20", "duration=1", "damping_form=constant", "f_xi1=0.3Hz", "f_xi2=30Hz"],
        ),
        ("box", "scripts/verify/point_source_box.dem", vec!["half=15", "sides=viscous_spring"]),
        ("collapse", "scripts/verify/collapse.dem", vec![]),
    ]
}

fn with_sets(c: &mut Command, scene: &str, sets: &[&str], out: &Path) {
    c.args(["run", scene, "--quiet", "--out"]).arg(out);
    for s in sets {
        c.args(["--set", s]);
    }
}

#[test]
fn every_scene_gives_one_process_s_bytes_on_one_to_four_ranks() {
    let dir = tmp_dir("ranks-identity");
    let mut references: Vec<(String, PathBuf)> = vec![("this build".into(), BIN.into())];
    if let Ok(serial) = std::env::var("DEMWAVE_SERIAL_BIN") {
        references.push(("the build without MPI".into(), serial.into()));
    }
    for (name, scene, sets) in scenes() {
        let reference = dir.join(format!("{name}-one"));
        let mut c = one_process(BIN);
        with_sets(&mut c, scene, &sets, &reference);
        ran(&out_of(&mut c), name);
        let (csv, h5) = (bytes(&reference, "histories.csv"), bytes(&reference, "result.h5"));
        for (what, bin) in &references[1..] {
            let out = dir.join(format!("{name}-serial"));
            let mut c = one_process(bin.to_str().unwrap());
            with_sets(&mut c, scene, &sets, &out);
            ran(&out_of(&mut c), what);
            assert!(bytes(&out, "histories.csv") == csv && bytes(&out, "result.h5") == h5, "{name}: {what} differs");
        }
        for ranks in 1..=4 {
            let out = dir.join(format!("{name}-{ranks}"));
            let mut c = mpirun(ranks);
            with_sets(&mut c, scene, &sets, &out);
            ran(&out_of(&mut c), &format!("{name} on {ranks} ranks"));
            assert!(bytes(&out, "histories.csv") == csv, "{name}: histories.csv on {ranks} ranks differs from one process's");
            assert!(bytes(&out, "result.h5") == h5, "{name}: result.h5 on {ranks} ranks differs from one process's");
            let s = summary(&out);
            if ranks > 1 {
                let r = &s["ranks"];
                assert_eq!(r["count"], ranks, "{name}");
                let disks: f64 = r["disks"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).sum();
                assert_eq!(disks as u64, s["particles"].as_u64().unwrap(), "{name}: every disk owned once");
                if name == "collapse" {
                    let moved: f64 = r["disks_received"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).sum();
                    assert!(moved > 100.0, "the collapse moves disks between ranks: {moved} moved on {ranks} ranks");
                }
            }
        }
    }
}

#[test]
fn snapshots_are_one_process_s_on_ranks() {
    let dir = tmp_dir("ranks-snapshots");
    let text = std::fs::read_to_string(root().join("scripts/verify/collapse.dem")).unwrap();
    let text = text.replace("run { duration", "snapshot { every = 0.25 s  fields = vx, vy, ux, fy }\nrun { duration");
    let scene = dir.join("collapse.dem");
    std::fs::write(&scene, text).unwrap();
    let files = |out: &Path| {
        let mut names: Vec<String> =
            std::fs::read_dir(out.join("snapshots")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        names.push("../snapshots.pvd".into());
        names.push("../result.h5".into());
        names.iter().map(|n| (n.clone(), bytes(&out.join("snapshots"), n))).collect::<Vec<_>>()
    };
    let one = dir.join("one");
    ran(&out_of(one_process(BIN).arg("run").arg(&scene).arg("--quiet").arg("--out").arg(&one)), "one process");
    let reference = files(&one);
    assert!(reference.len() >= 6, "snapshots written: {}", reference.len());
    for ranks in [2, 3] {
        let out = dir.join(format!("r{ranks}"));
        ran(&out_of(mpirun(ranks).arg("run").arg(&scene).arg("--quiet").arg("--out").arg(&out)), "ranks");
        let got = files(&out);
        assert_eq!(got.len(), reference.len(), "{ranks} ranks: the same files");
        for ((name, a), (_, b)) in reference.iter().zip(&got) {
            assert!(a == b, "{ranks} ranks: {name} differs from one process's");
        }
    }
}

/// The collapse, longer, with checkpoints every 0.05 s.
fn long_collapse(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scripts/verify/collapse.dem")).unwrap();
    let text = text.replace("run { duration", "checkpoint { every = 0.05 s }\nrun { duration");
    let path = dir.join("collapse.dem");
    std::fs::write(&path, text).unwrap();
    path
}

const LONG: [&str; 3] = ["width=8", "height=16", "duration=4"];

/// The long collapse run through in one process: the reference.
fn uninterrupted(scene: &Path, dir: &Path) -> PathBuf {
    let reference = dir.join("reference");
    let mut c = one_process(BIN);
    c.args(["run"]).arg(scene).args(["--quiet", "--out"]).arg(&reference);
    for s in LONG {
        c.args(["--set", s]);
    }
    ran(&out_of(&mut c), "the uninterrupted run");
    reference
}

fn start_run(ranks: usize, scene: &Path, out: &Path) -> std::process::Child {
    let mut c = if ranks == 1 { one_process(BIN) } else { mpirun(ranks) };
    c.args(["run"]).arg(scene).args(["--quiet", "--out"]).arg(out);
    for s in LONG {
        c.args(["--set", s]);
    }
    c.stdout(Stdio::null()).stderr(Stdio::piped()).spawn().expect("the run starts")
}

/// Waits for the run's first checkpoint.
fn wait_for_checkpoint(out: &Path) {
    let begun = Instant::now();
    while !out.join("checkpoint.bin").exists() {
        assert!(begun.elapsed() < Duration::from_secs(120), "no checkpoint in {}", out.display());
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(300));
}

fn resume(ranks: usize, out: &Path) -> Output {
    let mut c = if ranks == 1 { one_process(BIN) } else { mpirun(ranks) };
    c.args(["resume"]).arg(out).arg("--quiet");
    out_of(&mut c)
}

fn signal(pid: u32, sig: &str) {
    let s = Command::new("kill").args([sig, &pid.to_string()]).status().unwrap();
    assert!(s.success());
}

#[test]
fn a_stopped_run_resumes_on_another_rank_count_to_the_same_bytes() {
    let dir = tmp_dir("ranks-resume");
    let scene = long_collapse(&dir);
    let reference = uninterrupted(&scene, &dir);
    let (csv, h5) = (bytes(&reference, "histories.csv"), bytes(&reference, "result.h5"));
    for (from, to) in [(2, 3), (1, 2), (3, 1)] {
        let out = dir.join(format!("stopped-{from}-{to}"));
        let child = start_run(from, &scene, &out);
        wait_for_checkpoint(&out);
        // SIGTERM to mpirun (or the one process): every rank stops at one step.
        signal(child.id(), "-TERM");
        let o = child.wait_with_output().unwrap();
        assert!(!o.status.success(), "{from} ranks: the run was to be stopped ({})", String::from_utf8_lossy(&o.stderr));
        let s = summary(&out);
        assert_eq!(s["complete"], false, "{from} ranks: outputs marked incomplete");
        assert!(out.join("checkpoint.bin").exists(), "a stop writes a checkpoint");
        let o = resume(to, &out);
        ran(&o, &format!("resumed on {to} ranks"));
        assert!(bytes(&out, "histories.csv") == csv, "stopped on {from}, resumed on {to}: histories.csv differs");
        assert!(bytes(&out, "result.h5") == h5, "stopped on {from}, resumed on {to}: result.h5 differs");
        assert_eq!(summary(&out)["complete"], true);
    }
}

#[test]
fn a_rank_killed_leaves_no_final_output_and_its_last_checkpoint_resumes() {
    let dir = tmp_dir("ranks-kill");
    let scene = long_collapse(&dir);
    let reference = uninterrupted(&scene, &dir);
    let out = dir.join("killed");
    let child = start_run(2, &scene, &out);
    wait_for_checkpoint(&out);
    // SIGKILL one rank (a child of mpirun): the job ends, nothing is committed.
    let ranks = Command::new("pgrep").args(["-P", &child.id().to_string()]).output().unwrap();
    let pids: Vec<u32> = String::from_utf8_lossy(&ranks.stdout).split_whitespace().filter_map(|p| p.parse().ok()).collect();
    assert!(!pids.is_empty(), "mpirun's ranks");
    signal(*pids.last().unwrap(), "-KILL");
    let o = child.wait_with_output().unwrap();
    assert!(!o.status.success(), "a killed rank fails the job");
    for f in ["histories.csv", "result.h5", "summary.json"] {
        assert!(!out.join(f).exists(), "{f} is not left under its final name");
    }
    let o = resume(2, &out);
    ran(&o, "resumed after the kill");
    assert!(bytes(&out, "histories.csv") == bytes(&reference, "histories.csv"), "histories.csv after the kill");
    assert!(bytes(&out, "result.h5") == bytes(&reference, "result.h5"), "result.h5 after the kill");
}

#[test]
fn faults_end_every_rank_with_one_message() {
    let dir = tmp_dir("ranks-faults");
    // Bad input: exit 2, one located message.
    let bad = dir.join("bad.dem");
    std::fs::write(&bad, "material m { density = 2500 kg/m3 E_c = 1e9 Pa }\npack p { pattern = A box = (0,0,10,1) radius = 0.25 }\nrun { duration = 1 s dt = oops }\n").unwrap();
    let o = out_of(mpirun(3).arg("run").arg(&bad).arg("--out").arg(dir.join("bad")));
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("bad.dem:3:27:").count(), 1, "one message, from one rank:\n{err}");

    // A blow-up: exit 3 on every rank, naming the disk one process names.
    let unstable = dir.join("unstable.dem");
    std::fs::write(
        &unstable,
        "material rock { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }\n\
         pack bar { pattern = A  box = (0, 0, 40, 2)  radius = 0.25  bonds = true }\n\
         wave pulse = raised_cosine(1, 0.05)\n\
         drive left { x = pulse }\n\
         monitor P { at = (20, 1)  record = vx }\n\
         run { dt = 1e-3 s  force_dt = true  duration = 0.5 s }\n",
    )
    .unwrap();
    let one = out_of(one_process(BIN).arg("run").arg(&unstable).arg("--out").arg(dir.join("u1")));
    assert_eq!(one.status.code(), Some(3));
    let said = |o: &Output| {
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        e.lines()
            .find(|l| l.starts_with("error: the run went unstable"))
            .map(str::to_string)
            .unwrap_or_else(|| panic!("no diagnosis:\n{e}"))
    };
    for ranks in [2, 4] {
        let o = out_of(mpirun(ranks).arg("run").arg(&unstable).arg("--out").arg(dir.join(format!("u{ranks}"))));
        assert!(!o.status.success());
        assert_eq!(said(&o), said(&one), "{ranks} ranks");
        assert_eq!(String::from_utf8_lossy(&o.stderr).matches("went unstable").count(), 1, "one message");
        assert!(!dir.join(format!("u{ranks}")).join("histories.csv").exists(), "no final-named output after a failure");
    }

    // A command that does not run on ranks says so.
    let o = out_of(mpirun(2).args(["study", "accuracy", "--quick"]));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("more than one rank"));
}

/// The `mpi` examples of docs/parallel.md run as written (`mpirun` told by
/// its environment to run as root and oversubscribed, as CI needs).
#[test]
fn the_parallel_guide_s_mpi_examples_run() {
    let doc = std::fs::read_to_string(root().join("docs/parallel.md")).unwrap();
    let blocks: Vec<common::docs::Block> = common::docs::fenced_blocks(&doc).into_iter().filter(|b| b.info == "mpi").collect();
    assert!(blocks.len() >= 2, "the guide's mpi examples");
    let bin_dir = Path::new(BIN).parent().unwrap().to_path_buf();
    let path =
        std::env::join_paths(std::iter::once(bin_dir).chain(std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default()))).unwrap();
    for b in blocks {
        let dir = tmp_dir(&format!("ranks-doc-{}", b.line));
        // The examples' paths are the repository's: run from a copy of its scripts.
        assert!(Command::new("cp").arg("-r").arg(root().join("scripts")).arg(&dir).status().unwrap().success());
        let o = Command::new("sh")
            .args(["-e", "-c", &b.text])
            .current_dir(&dir)
            .env("PATH", &path)
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .env("OMPI_MCA_rmaps_base_oversubscribe", "1")
            .output()
            .unwrap();
        assert!(o.status.success(), "docs/parallel.md:{}: {}", b.line, String::from_utf8_lossy(&o.stderr));
    }
}

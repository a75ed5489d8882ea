//! Checkpoints and `demwave resume`: a run killed with SIGKILL after a
//! checkpoint and resumed from it writes the same bytes as a run never
//! stopped (histories, result.h5, snapshots), on another thread count;
//! a checkpoint that is damaged, from another version, or whose scene's
//! files changed is refused with a message (exit 2).

#![cfg(unix)]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{root, tmp_dir};

fn demwave(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_demwave")).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A copy of a shipped scene in `dir`, its text edited by `edit`, with
/// the files it reads beside it.
fn scene_copy(dir: &Path, shipped: &str, edit: impl Fn(String) -> String, beside: &[&str]) -> PathBuf {
    let from = root().join(shipped);
    let text = edit(std::fs::read_to_string(&from).unwrap());
    let path = common::write_scene(dir, from.file_name().unwrap().to_str().unwrap(), &text);
    for f in beside {
        std::fs::copy(from.parent().unwrap().join(f), dir.join(f)).unwrap();
    }
    path
}

/// `demwave run SCENE --quiet --out OUT --set ...`'s arguments.
fn run_args(scene: &Path, sets: &[&str], out: &Path) -> Vec<String> {
    let mut args = vec!["run".to_string(), scene.display().to_string(), "--quiet".into(), "--out".into(), out.display().to_string()];
    for s in sets {
        args.extend(["--set".to_string(), s.to_string()]);
    }
    args
}

/// The script-callback example (a Rhai viscous boundary) with a checkpoint
/// every 0.05 s, copied into `dir`, run with `sets` and killed after its
/// first checkpoint: its output folder.
fn killed_callback_run(dir: &Path, sets: &[&str]) -> PathBuf {
    let scene =
        scene_copy(dir, "scripts/examples/viscous_in_rhai.dem", |t| t + "\ncheckpoint { every = 0.05 s }\n", &["viscous_in_rhai.rhai"]);
    let cut = dir.join("cut");
    run_and_kill(&scene, sets, &[], &cut);
    cut
}

/// Runs `scene` into `out`, kills it with SIGKILL as soon as it has
/// written its first checkpoint, and checks it was stopped before its end.
fn run_and_kill(scene: &Path, sets: &[&str], extra: &[&str], out: &Path) {
    let mut args = run_args(scene, sets, out);
    args.extend(extra.iter().map(|s| s.to_string()));
    let mut child = Command::new(env!("CARGO_BIN_EXE_demwave")).args(&args).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let checkpoint = out.join("checkpoint.bin");
    let start = Instant::now();
    while !checkpoint.exists() {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before its first checkpoint");
        assert!(start.elapsed() < Duration::from_secs(120), "no checkpoint after 120 s");
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap(); // SIGKILL: no handler runs, nothing is flushed
    child.wait().unwrap();
    assert!(!out.join("summary.json").exists(), "the run finished before it was killed");
    assert!(!out.join("histories.csv").exists());
}

/// The reference run, never stopped, into `out`.
fn run_through(scene: &Path, sets: &[&str], out: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_demwave")).args(run_args(scene, sets, out)).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
}

fn resume(out: &Path, threads: &str) -> String {
    let o = demwave(&["resume", out.to_str().unwrap(), "--threads", threads]);
    assert!(o.status.success(), "resume failed: {}", stderr(&o));
    stderr(&o)
}

/// Every output file of `a` and `b` is the same, byte for byte; in
/// `summary.json` all but the wall times and rates.
fn assert_same_outputs(a: &Path, b: &Path) -> usize {
    let mut files = vec![PathBuf::from("histories.csv"), PathBuf::from("result.h5")];
    if a.join("cracks.csv").exists() {
        files.push("cracks.csv".into());
    }
    if a.join("snapshots.pvd").exists() {
        files.push("snapshots.pvd".into());
        for e in std::fs::read_dir(a.join("snapshots")).unwrap() {
            files.push(Path::new("snapshots").join(e.unwrap().file_name()));
        }
    }
    for f in &files {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).map_err(|e| format!("{}: {e}", f.display())).unwrap());
        assert!(x == y, "{} differs ({} and {} bytes)", f.display(), x.len(), y.len());
    }
    let summary = |d: &Path| {
        let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
        let m = v.as_object_mut().unwrap();
        for k in [
            "wall_seconds",
            "wall_seconds_total",
            "particle_steps_per_second",
            "stage_seconds",
            "threads",
            "resumed_from_step",
            "peak_rss_bytes",
        ] {
            m.remove(k);
        }
        v
    };
    assert_eq!(summary(a), summary(b));
    assert!(!b.join("checkpoint.bin").exists(), "a finished run keeps no checkpoint");
    let left: Vec<_> = std::fs::read_dir(b)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".partial"))
        .collect();
    assert!(left.is_empty(), "partial files left: {left:?}");
    files.len()
}

/// The paper's LF-RV bar (a lattice, viscous sides, an input pulse), with
/// snapshots, a checkpoint every 0.1 s of simulated time; resumed on one
/// thread after a run on all of them.
#[test]
fn a_killed_bar_resumes_to_the_same_bytes_with_its_snapshots() {
    let dir = tmp_dir("checkpoint-bar");
    let scene = scene_copy(
        &dir,
        "scripts/paper/bar_lf_rv.dem",
        |t| t + "\nsnapshot { every = 0.05 s  fields = vx, vy, ux }\ncheckpoint { every = 0.1 s }\n",
        &[],
    );
    let sets = ["length=400", "height=10", "T=0.1", "duration=0.9"];
    run_through(&scene, &sets, &dir.join("ref"));
    let cut = dir.join("cut");
    run_and_kill(&scene, &sets, &[], &cut);
    let said = resume(&cut, "1");
    assert!(said.contains("resuming ") && said.contains(" at step "), "{said}");
    let n = assert_same_outputs(&dir.join("ref"), &cut);
    eprintln!("bar: {said} -> {n} files byte-identical");
}

/// A layered site under gravity: the static stage's reactions, the
/// free-field column (its own model and static stage), an outcrop record,
/// frequency-independent damping (its bonds' memory, in the model and the
/// column); and a callback whose state (`sim.put`, a script dashpot)
/// changes the histories. Checkpoints by wall time.
#[test]
fn a_killed_site_with_statics_free_field_and_callbacks_resumes_to_the_same_bytes() {
    let dir = tmp_dir("checkpoint-site");
    let scene = scene_copy(
        &dir,
        "scripts/site/layer_on_rock.dem",
        |t| {
            t.replace(
                "run {",
                "gravity = (0, -9.81 m/s2)\nstatic { steps = 40000  ratio = 1e-6 }\n\
                 callback damp { script = \"count.rhai\"  function = tick  every = 25 }\nrun {",
            )
        },
        &["synthetic.AT2"],
    );
    // (The dynamic stage takes some 0.4 s alone: a checkpoint every 0.15 s
    // of wall time or less comes well before its end.)
    // The dashpot on the surface grows with the calls counted in the store:
    // a resumed run that lost the count would damp otherwise.
    std::fs::write(
        dir.join("count.rhai"),
        "fn tick(sim) {\n  let n = sim.get(\"calls\");\n  if n == () { n = 0; }\n  n += 1;\n  sim.put(\"calls\", n);\n  \
         sim.put(\"history\", [n, n * 0.5, #{ last: n }]);\n  let c = sim.r(\"top_middle\").map(|r| 1e3 * n * r);\n  \
         sim.set_dashpot(\"top_middle\", c, c);\n}\n",
    )
    .unwrap();
    let sets = ["width=10", "H=10", "depth=20", "duration=1.5", "damping_form=constant", "f_xi1=0.3Hz", "f_xi2=30Hz"];
    run_through(&scene, &sets, &dir.join("ref"));
    // Killed at four places (wall-clock checkpoints fall on other steps
    // each time): each resumed run is the uninterrupted one, to the byte.
    for every in ["0.02s", "0.05s", "0.1s", "0.15s"] {
        let cut = dir.join(format!("cut-{every}"));
        run_and_kill(&scene, &sets, &["--checkpoint-every", every], &cut);
        let said = resume(&cut, "2");
        let n = assert_same_outputs(&dir.join("ref"), &cut);
        eprintln!("site, a checkpoint every {every}: {} -> {n} files byte-identical", said.trim());
    }
}

/// Viscous-spring sides (their start positions and the incident
/// displacement) and absorbing layers (their bonds' start state; on the
/// scattered field, the free-field column's too).
#[test]
fn killed_runs_with_springs_and_absorbing_layers_resume_to_the_same_bytes() {
    let dir = tmp_dir("checkpoint-layers");
    let every = |t: String| t + "\ncheckpoint { every = 0.05 s }\n";
    let lamb = scene_copy(&dir, "scripts/paper/lamb.dem", every, &[]);
    let sets = ["size=25", "T=0.1", "monitor_x=5", "duration=0.45"];
    run_through(&lamb, &sets, &dir.join("lamb-ref"));
    run_and_kill(&lamb, &sets, &[], &dir.join("lamb-cut"));
    resume(&dir.join("lamb-cut"), "1");
    assert_same_outputs(&dir.join("lamb-ref"), &dir.join("lamb-cut"));
    // With the energy budget's books (kept in the world's state).
    let books = |t: String| every(t) + "monitor E { record = input, layers, springs, absorbed, balance }\n";
    let lamb = scene_copy(&dir, "scripts/paper/lamb.dem", books, &[]);
    run_through(&lamb, &sets, &dir.join("books-ref"));
    run_and_kill(&lamb, &sets, &[], &dir.join("books-cut"));
    resume(&dir.join("books-cut"), "2");
    assert_same_outputs(&dir.join("books-ref"), &dir.join("books-cut"));

    let boxed = scene_copy(&dir, "scripts/verify/point_source_box.dem", |t| t + "\ncheckpoint { every = 0.01 s }\n", &[]);
    let sets = ["half=15", "sides=absorbing_layer", "layer=1"];
    run_through(&boxed, &sets, &dir.join("box-ref"));
    run_and_kill(&boxed, &sets, &[], &dir.join("box-cut"));
    resume(&dir.join("box-cut"), "2");
    assert_same_outputs(&dir.join("box-ref"), &dir.join("box-cut"));

    // The tunnel's layers on the scattered field: the column's bonds'
    // start and last values go with the column.
    let tunnel = scene_copy(&dir, "scripts/paper/tunnel.dem", |t| t + "\ncheckpoint { every = 0.03 s }\n", &[]);
    let sets = ["width=60", "height=60", "tunnel_r=5", "T=0.05", "duration=0.15"];
    run_through(&tunnel, &sets, &dir.join("tunnel-ref"));
    run_and_kill(&tunnel, &sets, &[], &dir.join("tunnel-cut"));
    resume(&dir.join("tunnel-cut"), "1");
    assert_same_outputs(&dir.join("tunnel-ref"), &dir.join("tunnel-cut"));
}

/// Bonds breaking on both sides of the checkpoint: the cracks before it
/// go with the model's state, and the rows after it follow them.
#[test]
fn a_killed_spall_resumes_to_the_same_cracks() {
    let dir = tmp_dir("checkpoint-cracks");
    let spall = scene_copy(&dir, "scripts/verify/spall.dem", |t| t + "\ncheckpoint { every = 0.3 s }\n", &[]);
    run_through(&spall, &[], &dir.join("ref"));
    run_and_kill(&spall, &[], &[], &dir.join("cut"));
    resume(&dir.join("cut"), "2");
    let n = assert_same_outputs(&dir.join("ref"), &dir.join("cut"));
    let rows = std::fs::read_to_string(dir.join("ref").join("cracks.csv")).unwrap().lines().count() - 1;
    let before = std::fs::read_to_string(dir.join("ref").join("cracks.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(1).and_then(|t| t.parse::<f64>().ok()).is_some_and(|t| t < 0.3))
        .count();
    eprintln!("spall: {n} files byte-identical, {rows} cracks ({before} before the checkpoint)");
    assert!(before > 0 && before < rows, "the cracks are not on both sides of the checkpoint");
}

/// What cannot be resumed says why and exits 2.
#[test]
fn damaged_foreign_or_stale_checkpoints_are_refused() {
    let dir = tmp_dir("checkpoint-refused");
    let out = killed_callback_run(&dir, &["length=100", "height=5", "T=0.1", "duration=0.4"]);
    let saved = std::fs::read(out.join("checkpoint.bin")).unwrap();
    let refused = |what: &str, fragments: &[&str]| {
        let o = demwave(&["resume", out.to_str().unwrap()]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{what}: {e}");
        for f in fragments {
            assert!(e.contains(f), "{what}: `{f}` not in: {e}");
        }
        eprintln!("{what}: {}", e.trim());
    };
    let write = |bytes: &[u8]| std::fs::write(out.join("checkpoint.bin"), bytes).unwrap();
    // With the checksum made again, so that the version check is what refuses it.
    let resealed = |mut body: Vec<u8>| {
        body.truncate(body.len() - 8);
        let sum = demwave::model::state::fnv1a(&body);
        body.extend_from_slice(&sum.to_le_bytes());
        body
    };

    let mut flipped = saved.clone();
    let k = flipped.len() / 2;
    flipped[k] ^= 0x55;
    write(&flipped);
    refused("a flipped byte", &["damaged", "checksum"]);

    write(&saved[..saved.len() / 3]);
    refused("a cut file", &["damaged"]);

    let version = env!("CARGO_PKG_VERSION").as_bytes();
    let at = saved.windows(version.len()).position(|w| w == version).unwrap();
    let mut other = saved.clone();
    other[at..at + version.len()].copy_from_slice(&vec![b'9'; version.len()]);
    write(&resealed(other));
    refused("another version", &["written by demwave 9", "this is demwave"]);

    write(&saved);
    std::fs::write(dir.join("viscous_in_rhai.rhai"), std::fs::read_to_string(dir.join("viscous_in_rhai.rhai")).unwrap() + "\n// edited\n")
        .unwrap();
    refused("an edited script", &["viscous_in_rhai.rhai has changed since the checkpoint"]);

    std::fs::remove_file(out.join("checkpoint.bin")).unwrap();
    refused("no checkpoint", &["no checkpoint here"]);
}

/// A hostile checkpoint (bytes changed anywhere, the checksum made again so
/// that the reader sees them) ends in a message or a run, never a panic,
/// an abort or a hang.
#[test]
fn mutated_checkpoints_end_in_a_message_or_a_run_never_a_panic() {
    let dir = tmp_dir("checkpoint-fuzz");
    let cut = killed_callback_run(&dir, &["length=60", "height=3", "T=0.1", "duration=0.3"]);
    let saved = std::fs::read(cut.join("checkpoint.bin")).unwrap();
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (mut refused, mut ran, mut failed) = (0, 0, 0);
    for case in 0..60 {
        let mut bytes = saved.clone();
        for _ in 0..1 + next() % 3 {
            let at = 20 + (next() as usize) % (bytes.len() - 28);
            bytes[at] = next() as u8;
        }
        let body = bytes.len() - 8;
        let sum = demwave::model::state::fnv1a(&bytes[..body]);
        bytes[body..].copy_from_slice(&sum.to_le_bytes());
        let out = dir.join(format!("case{case}"));
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("checkpoint.bin"), &bytes).unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_demwave"))
            .args(["resume", out.to_str().unwrap(), "--quiet"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while child.try_wait().unwrap().is_none() {
            if start.elapsed() > Duration::from_secs(30) {
                child.kill().unwrap();
                panic!("case {case}: no end after 30 s");
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let o = child.wait_with_output().unwrap();
        let e = stderr(&o);
        assert!(!e.contains("panicked") && matches!(o.status.code(), Some(0 | 2 | 3)), "case {case}: exit {:?}: {e}", o.status);
        match o.status.code() {
            Some(0) => ran += 1,
            Some(2) => refused += 1,
            _ => failed += 1,
        }
        let _ = std::fs::remove_dir_all(&out);
    }
    eprintln!("60 mutated checkpoints: {refused} refused, {ran} ran to the end, {failed} failed runs (exit 3)");
    assert!(refused > 0);
}

//! The REPL, driven through a pipe (no terminal: no prompts).

mod common;
use common::*;

fn session(args: &[&str], input: &str) -> (Option<i32>, String, String) {
    let o = common::script::repl(args, &root(), input.as_bytes());
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn multi_command_session_steps_queries_and_sets_params() {
    let input = "\
sim.disks
sim.advance(100)
sim.step
let v = sim.mean_vx(\"left\");
v > 0.0
sim.run_to(0.2)
print(sim.history(\"P5.vx\").len() > 100)
sim.peak_abs_vx(\"all\") <= 0.5 * 1.0001
sim.set(\"beta_p\", 2.0)
sim.params[\"beta_p\"]
sim.t
:groups
:quit
";
    let (code, out, err) = session(&["scripts/paper/bar_lf_rv.dem", "--set", "length=100", "--set", "height=2", "--set", "T=0.1"], input);
    assert_eq!(code, Some(0), "stderr: {err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "800", "{out}");
    assert_eq!(lines[1], "100");
    assert_eq!(lines[2], "true");
    assert_eq!(lines[3], "true", "history length: {out}");
    assert_eq!(lines[4], "true");
    assert_eq!(lines[5], "2", "{out}");
    assert_eq!(lines[6], "0.0", "set rebuilds from t = 0: {out}");
    assert!(out.contains("right: 4 disks"), "{out}");
}

#[test]
fn an_error_in_the_middle_does_not_end_the_session() {
    let input = "\
let a = 2;
sim.mean_vz(\"left\")
sim.mean_vx(\"nowhere\")
:frobnicate
let b = a * 21;
b
";
    let (code, out, err) = session(&["scripts/paper/bar_lf_rv.dem", "--set", "length=20", "--set", "height=2"], input);
    assert!(err.contains("did you mean `mean_vx`"), "{err}");
    assert!(err.contains("unknown group `nowhere`"), "{err}");
    assert!(err.contains("unknown command :frobnicate"), "{err}");
    assert_eq!(out.trim(), "42", "later commands still run: {out}");
    // Piped sessions report failures in the exit code.
    assert_eq!(code, Some(2));
    assert!(err.contains("3 command(s) failed"), "{err}");
}

#[test]
fn load_command_and_functions_persist() {
    let input = "\
fn twice(x) { x * 2 }
:load scripts/paper/bar_lf_rv.dem length=20 height=2
twice(sim.count(\"left\"))
";
    let (code, out, err) = session(&[], input);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("loaded scripts/paper/bar_lf_rv.dem: 160 disks"), "{out}");
    assert_eq!(out.lines().last().unwrap(), "8");
}

/// The step leaves interior disks' force arrays unwritten when no monitor
/// records forces; the session makes them current after each advance, so
/// a disk inside the pulse shows its force (0 exactly if they were stale).
#[test]
fn disk_forces_are_current_after_advancing() {
    let input = "\
sim.advance(200)
let f = sim.disk(20).fx;
print(f != 0.0)
print(sim.peak_abs_fx(\"all\") > 0.0)
:quit
";
    let (code, out, err) = session(&["scripts/paper/bar_lf_rv.dem", "--set", "length=100", "--set", "height=2", "--set", "T=0.1"], input);
    assert_eq!(code, Some(0), "stderr: {err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines, ["true", "true"], "the force on disk 20 (or on all) is 0 after 200 steps: {out}");
}

#[test]
fn errors_hint_at_the_fix() {
    // No scene loaded: `sim` is not there, and the message says how to load one.
    let (code, _, err) = session(&[], "sim.t\n");
    assert_eq!(code, Some(2));
    assert!(err.contains("no scene is loaded, so there is no `sim`: `:load SCENE.dem` first"), "{err}");
    // A whole number where a float is expected.
    let bar = common::bar();
    let (code, _, err) =
        session(&[bar.to_str().unwrap(), "--set", "length=200", "--set", "height=5"], "sim.run_to(1)\nsim.run_to(0.001)\n");
    assert_eq!(code, Some(2), "one of two commands failed");
    assert!(
        err.contains("unknown function `run_to (Session, i64)`; a whole number where a float is expected? write `1.0`, not `1`"),
        "{err}"
    );
}

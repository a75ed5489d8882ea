//! Hostile scripts and command lines: values that grow without bound,
//! import cycles, reads outside the sandbox (a scene a script writes and
//! runs, symlinks), absurd step counts, empty paths, REPL input that is not
//! UTF-8, flags out of range. Each ends in exit 2 with the script's place
//! and within seconds, never a panic, an abort or a hang.

mod common;
use common::script::*;
use common::*;
use std::time::{Duration, Instant};

const SCENE: &str = "\
material rock { density = 2500 kg/m3  E_c = 1e9 Pa }
pack ground { pattern = A  box = (0, 0, 10, 2)  radius = 0.25 }
run { duration = 0.01 s }
";

/// A folder with `scene.dem` and one script.
fn with_script(tag: &str, name: &str, script: &str) -> std::path::PathBuf {
    let dir = tmp_dir(tag);
    write_scene(&dir, "scene.dem", SCENE);
    write_scene(&dir, name, script);
    dir
}

/// `demwave script NAME` fails with the fragments, in a few seconds.
fn script_refused(tag: &str, script: &str, fragments: &[&str]) {
    let dir = with_script(tag, "s.rhai", script);
    let start = Instant::now();
    assert_bad(&demwave(&["script", "s.rhai"], &dir), fragments);
    assert!(start.elapsed() < Duration::from_secs(20), "took {:?}", start.elapsed());
}

#[test]
fn values_that_keep_growing_stop_at_the_engine_limits() {
    script_refused("grow-array", "let a = [1];\nloop { a += a; }\n", &["s.rhai:2:", "size of array/blob", "10000000 elements"]);
    script_refused("grow-string", "let s = \"x\";\nloop { s += s; }\n", &["s.rhai:2:", "length of string", "bytes"]);
    script_refused("pad", "let a = [];\na.pad(1000000000000, 0);\n", &["s.rhai:2:", "size of array/blob"]);
    script_refused("blob", "let b = blob(100000000000);\n", &["s.rhai:1:", "size of array/blob"]);
}

#[test]
fn import_cycles_are_refused_with_the_cycle() {
    let dir = with_script("import-self", "s.rhai", "import \"s\" as m;\n");
    assert_bad(&demwave(&["script", "s.rhai"], &dir), &["s.rhai:1:", "import cycle:", "s.rhai imports", "s.rhai"]);
    let dir = with_script("import-ab", "a.rhai", "import \"b\" as m;\n");
    write_scene(&dir, "b.rhai", "import \"a\" as m;\n");
    write_scene(&dir, "main.rhai", "import \"a\" as m;\n");
    assert_bad(&demwave(&["script", "main.rhai"], &dir), &["import cycle:", "a.rhai imports", "b.rhai imports"]);
}

#[test]
fn a_scene_that_a_script_writes_and_runs_reads_only_inside_the_sandbox() {
    let scene = "material rock { density = 2500 kg/m3  E_c = 1e9 Pa }\\npack ground { pattern = A  box = (0, 0, 10, 2)  radius = 0.25 }\\nwave w = table(\\\"/etc/passwd\\\")\\ndrive left { x = w }\\nrun { duration = 0.01 s }\\n";
    let script = format!("save_text(\"evil.dem\", \"{scene}\");\nrun(scene(\"out/evil.dem\"));\n");
    let dir = with_script("evil", "s.rhai", &script);
    let o = demwave(&["script", "s.rhai"], &dir);
    assert_bad(&o, &["s.rhai:2:", "table `/etc/passwd`", "outside the folders a script may read"]);
    assert!(!stderr(&o).contains("root:"), "the file's content leaked:\n{}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn symlinks_that_lead_outside_are_not_followed() {
    let dir = with_script("symlink", "s.rhai", "let s = scene(\"etc/passwd\");\n");
    std::os::unix::fs::symlink("/etc", dir.join("etc")).unwrap();
    assert_bad(&demwave(&["script", "s.rhai"], &dir), &["s.rhai:1:", "outside the folders a script may read", "leads to /etc/passwd"]);
    let outside = tmp_dir("symlink-target");
    write_scene(&outside, "m.rhai", "fn f() { 1 }\n");
    write_scene(&dir, "i.rhai", "import \"lib/m\" as m;\n");
    std::os::unix::fs::symlink(&outside, dir.join("lib")).unwrap();
    assert_bad(&demwave(&["script", "i.rhai"], &dir), &["i.rhai:1:", "cannot import `lib/m`", "outside"]);
}

#[test]
fn stepping_refuses_negative_and_absurd_counts() {
    script_refused(
        "advance-max",
        "let s = load(\"scene.dem\");\ns.advance(9223372036854775807);\n",
        &["s.rhai:2:", "over the limit of 1e10 steps"],
    );
    script_refused("advance-neg", "let s = load(\"scene.dem\");\ns.advance(-5);\n", &["s.rhai:2:", "cannot be negative"]);
    script_refused("run-to", "let s = load(\"scene.dem\");\ns.run_to(1e300);\n", &["s.rhai:2:", "run_to(1e300)", "over the limit"]);
}

#[test]
fn empty_output_paths_are_refused() {
    script_refused("save-empty", "save_csv(\"\", [\"a\"], []);\n", &["s.rhai:1:", "an empty path"]);
}

#[test]
fn a_callback_timeout_holds_inside_slow_built_in_calls() {
    let dir = tmp_dir("cb-pad");
    let scene = format!("{SCENE}callback c {{ script = \"cb.rhai\"  function = \"f\"  timeout = 0.5 s }}\n");
    write_scene(&dir, "scene.dem", &scene);
    write_scene(&dir, "cb.rhai", "fn f(sim) {\n  let a = [1];\n  for i in 0..100 { a.pad(9000000 + i, 1); }\n}\n");
    let start = Instant::now();
    let o = demwave(&["run", "scene.dem", "--quiet", "--out", "out"], &dir);
    assert_bad(&o, &["cb.rhai:1:1:", "wall-clock limit of 0.5 s", "in function `f`", "in callback `c`"]);
    // 100 pads of 9e6 elements take tens of seconds unchecked.
    assert!(start.elapsed() < Duration::from_secs(8), "took {:?}", start.elapsed());
}

#[test]
fn the_repl_skips_a_line_that_is_not_utf8_and_numbers_errors_by_line() {
    let dir = with_script("repl-utf8", "unused.rhai", "");
    let o = repl(&["scene.dem"], &dir, b"sim.advance(2)\n\xff\xfe\nsim.advance(-1)\n:load /dev/zero\nprint(sim.step)\n");
    let e = stderr(&o);
    assert!(e.contains("repl:2:1: this line is not UTF-8 text; skipped"), "{e}");
    assert!(e.contains("repl:3:"), "{e}");
    assert!(e.contains("cannot be negative"), "{e}");
    assert!(e.contains("repl:4: /dev/zero: cannot read the scene file: it is not a regular file"), "{e}");
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "2", "the session went on after the errors");
}

#[test]
fn flags_out_of_range_are_refused() {
    let dir = with_script("flags", "s.rhai", "print(1);\n");
    for t in ["-1", "nan", "inf", "0"] {
        assert_bad(&demwave(&["script", &format!("--timeout={t}"), "s.rhai"], &dir), &["--timeout must be a positive number"]);
    }
    let cal = |extra: &[&str]| {
        let mut args = vec!["calibrate", "scene.dem", "--side", "right", "--monitor", "P.vx"];
        args.extend_from_slice(extra);
        demwave(&args, &dir)
    };
    assert_bad(&cal(&["--eps", "inf"]), &["--eps and --beta0 must be positive finite numbers"]);
    assert_bad(&cal(&["--eps", "2"]), &["--eps is a relative tolerance below 1"]);
    assert_bad(&cal(&["--m-in", "0"]), &["--m-in, the input's peak, must be a positive finite number"]);
    assert_bad(&cal(&["--max-iter", "0"]), &["--max-iter must be from 1 to 1000"]);
}

#[test]
fn scripts_and_modules_that_are_not_utf8_are_located() {
    let dir = with_script("script-utf8", "main.rhai", "import \"bad\" as m;\n");
    std::fs::write(dir.join("bad.rhai"), b"print(1); // caf\xe9\n").unwrap();
    assert_bad(&demwave(&["script", "bad.rhai"], &dir), &["bad.rhai:1:17: byte 0xE9 is not UTF-8 text"]);
    assert_bad(&demwave(&["script", "main.rhai"], &dir), &["main.rhai:1:8:", "cannot import `bad`", "bad.rhai:1:17: byte 0xE9"]);
}

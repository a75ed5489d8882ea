//! Bad scripts: each a clear message with the script's place, exit 2, never
//! a panic.

mod common;
use common::script::*;
use common::*;
use std::process::Output;

const SCENE: &str = r#"
param fn_name = step
param every = 1
material rock { density = 2500 kg/m3  E_c = 1.25e9 Pa  bond { E_b = 1.25e9 Pa } }
pack bar { pattern = A  box = (0, 0, 10, 1)  radius = 0.25 }
fix all y
monitor P { at = (9.75, 0.25)  record = vx }
callback cb { script = "cb.rhai"  function = fn_name  every = every  timeout = 1 s }
run { duration = 0.01 s }
"#;

fn scene_with(tag: &str, script: &str) -> std::path::PathBuf {
    let dir = tmp_dir(tag);
    write_scene(&dir, "scene.dem", SCENE);
    write_scene(&dir, "cb.rhai", script);
    dir
}

fn run_in(dir: &std::path::Path, sets: &[&str]) -> Output {
    let mut args = vec!["run", "scene.dem", "--quiet", "--out", "out"];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    demwave(&args, dir)
}

#[test]
fn syntax_error_names_the_script_line() {
    let dir = scene_with("syn", "fn step(sim) {\n    let x = ;\n}\n");
    assert_bad(&run_in(&dir, &[]), &["cb.rhai:2:", "syntax error"]);
}

#[test]
fn runtime_error_in_a_callback_names_line_step_and_time() {
    let dir = scene_with("rt", "fn step(sim) {\n    if sim.step >= 5 {\n        throw \"boom\";\n    }\n}\n");
    assert_bad(&run_in(&dir, &[]), &["cb.rhai:3:", "boom", "callback `cb` at step 5", "t = "]);
}

#[test]
fn endless_loop_in_a_callback_is_stopped() {
    let dir = scene_with("loop", "fn step(sim) {\n    let i = 0;\n    loop { i += 1; }\n}\n");
    let start = std::time::Instant::now();
    let o = run_in(&dir, &[]);
    assert!(start.elapsed().as_secs_f64() < 20.0, "took {:?}", start.elapsed());
    assert_bad(&o, &["cb.rhai:", "callback `cb`"]);
    let e = stderr(&o);
    assert!(e.contains("wall-clock limit") || e.contains("operation limit"), "{e}");
}

#[test]
fn unknown_api_function_suggests_the_nearest() {
    let dir = scene_with("unk", "fn step(sim) {\n    let v = sim.mean_vz(\"right\");\n}\n");
    assert_bad(&run_in(&dir, &[]), &["cb.rhai:2:", "mean_vz", "did you mean `mean_vx`"]);
}

#[test]
fn unknown_group_in_the_api_suggests_the_nearest() {
    let dir = scene_with("grp", "fn step(sim) {\n    sim.mean_vx(\"rigth\");\n}\n");
    assert_bad(&run_in(&dir, &[]), &["cb.rhai:2:", "unknown group `rigth`", "did you mean `right`"]);
}

#[test]
fn missing_callback_function_is_a_scene_error() {
    let dir = scene_with("nofn", "fn stop(sim) {}\n");
    assert_bad(&run_in(&dir, &[]), &["scene.dem:8:1:", "no function `step(sim)`", "did you mean `stop`"]);
}

#[test]
fn missing_script_file_is_a_scene_error() {
    let dir = tmp_dir("nofile");
    write_scene(&dir, "scene.dem", SCENE);
    assert_bad(&run_in(&dir, &[]), &["scene.dem:8:24:", "cb.rhai", "not found"]);
}

#[test]
fn wrong_array_length_is_reported() {
    let dir = scene_with("len", "fn step(sim) {\n    sim.add_force_x(\"right\", [1.0, 2.0, 3.0]);\n}\n");
    assert_bad(&run_in(&dir, &[]), &["cb.rhai:2:", "3 values for 2 disks"]);
}

#[test]
fn endless_recursion_is_stopped() {
    let dir = scene_with("rec", "fn deep(n) { deep(n + 1) }\nfn step(sim) {\n    deep(0);\n}\n");
    assert_bad(&run_in(&dir, &[]), &["cb.rhai:", "call"]);
}

#[test]
fn import_outside_the_script_folder_is_refused() {
    let dir = scene_with("imp", "import \"../secret\" as s;\nfn step(sim) {}\n");
    assert_bad(&run_in(&dir, &[]), &["cb.rhai:1:", "outside the script's folder"]);
}

#[test]
fn standalone_script_errors_exit_2() {
    let dir = tmp_dir("standalone");
    write_scene(&dir, "bad.rhai", "let a = 1;\nlet b = a + undefined_thing;\n");
    let o = demwave(&["script", "bad.rhai"], &dir);
    assert_bad(&o, &["bad.rhai:2:", "undefined_thing"]);
    write_scene(&dir, "spin.rhai", "let i = 0;\nwhile true { i += 1; }\n");
    let start = std::time::Instant::now();
    let o = demwave(&["script", "spin.rhai", "--timeout", "1"], &dir);
    assert!(start.elapsed().as_secs_f64() < 10.0);
    assert_bad(&o, &["spin.rhai:", "wall-clock limit of 1 s"]);
}

#[test]
fn writing_outside_the_output_folder_is_refused() {
    let dir = tmp_dir("write");
    write_scene(&dir, "w.rhai", "save_csv(\"../../escape.csv\", [\"a\"], [[1]]);\n");
    assert_bad(&demwave(&["script", "w.rhai"], &dir), &["w.rhai:1:", "outside the output folder"]);
}

#[test]
fn bad_scene_in_a_script_run_reports_the_scene_place() {
    let dir = tmp_dir("badscene");
    write_scene(&dir, "s.dem", "materal rock {}\n");
    write_scene(&dir, "r.rhai", "let r = run(scene(\"s.dem\"));\n");
    assert_bad(&demwave(&["script", "r.rhai"], &dir), &["r.rhai:1:", "s.dem:1:1:", "unknown keyword `materal`"]);
}

#[test]
fn a_good_callback_runs_and_can_keep_state() {
    let dir = scene_with("good", "fn step(sim) {\n    let n = sim.get(\"n\");\n    if type_of(n) == \"()\" { n = 0; }\n    sim.put(\"n\", n + 1);\n    if sim.step == 10 { sim.log(`calls ${n + 1}`); }\n}\n");
    let o = run_in(&dir, &["every=2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("calls 6"), "{}", stderr(&o));
}

#[test]
fn session_load_and_save_stay_in_the_sandbox() {
    let dir = scene_with("session", "fn step(sim) {}\n");
    // Allowed: a scene beside the script, histories below out/.
    write_scene(
        &dir,
        "ok.rhai",
        "let s = load(\"scene.dem\");\ns.advance(5);\nif s.step != 5 { throw \"step\"; }\nlet p = s.save(\"sess\");\nif !p.ends_with(\"histories.csv\") { throw p; }\n",
    );
    let o = demwave(&["script", "ok.rhai"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("out/sess/histories.csv").is_file());
    write_scene(&dir, "w.rhai", "let s = load(\"scene.dem\");\ns.save(\"../../escape\");\n");
    assert_bad(&demwave(&["script", "w.rhai"], &dir), &["w.rhai:2:", "outside the output folder"]);
    write_scene(&dir, "r.rhai", "let s = load(\"../outside.dem\");\n");
    assert_bad(&demwave(&["script", "r.rhai"], &dir), &["r.rhai:1:", "outside the folders a script may read"]);
}

#[test]
fn callbacks_read_params_and_group_indices() {
    let script = "fn step(sim) {\n    if sim.param(\"every\") != 3.0 || sim.param(\"fn_name\") != \"step\" { throw \"params\"; }\n    let i = sim.indices(\"right\");\n    if i.len() != sim.count(\"right\") || sim.disk(i[0]).x != sim.x(\"right\")[0] { throw \"indices\"; }\n    sim.param(\"evrey\");\n}\n";
    let dir = scene_with("param", script);
    assert_bad(&run_in(&dir, &["every=3"]), &["cb.rhai:5:", "unknown param `evrey`", "did you mean `every`"]);
}

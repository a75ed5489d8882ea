//! The energy budget (material damping issue, point 4): the books close
//! within 0.5 % of the input work on the bar, Lamb's problem, the tunnel
//! and the damped layered site, on a column collapsing with friction and
//! on a bar whose bonds break; the bar's input is the closed form's; the
//! books do not depend on the thread count; a stage they cannot count is
//! refused.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

const BOOKS: &str = "monitor E { record = kinetic, strain, input, work_drives, work_inputs, work_loads, work_gravity, \
                     absorbed, springs, layers, damped, local_damping, friction, broken, balance }\n";

/// A copy of a shipped scene (and the files beside it it reads) with the
/// budget's monitor.
fn with_books(tag: &str, shipped: &str, beside: &[&str]) -> PathBuf {
    let dir = tmp_dir(tag);
    let from = root().join(shipped);
    for b in beside {
        std::fs::copy(from.parent().unwrap().join(b), dir.join(b)).unwrap();
    }
    let text = std::fs::read_to_string(&from).unwrap() + BOOKS;
    write_scene(&dir, from.file_name().unwrap().to_str().unwrap(), &text)
}

fn last(r: &demwave::io::record::Recorder, name: &str) -> f64 {
    *col(r, name).last().unwrap()
}

fn peak(r: &demwave::io::record::Recorder, name: &str) -> f64 {
    col(r, name).iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The books' worst balance over the run, as a fraction of the largest
/// input work; asserted within 0.5 %.
fn closes(what: &str, r: &demwave::io::record::Recorder) -> f64 {
    let (input, balance) = (peak(r, "E.input"), peak(r, "E.balance"));
    assert!(input > 0.0, "{what}: no input work");
    let worst = balance / input;
    let terms =
        ["work_drives", "work_inputs", "work_loads", "work_gravity", "absorbed", "springs", "layers", "damped", "friction", "broken"];
    let at_end: Vec<String> = terms.iter().map(|t| format!("{t} {:.4e}", last(r, &format!("E.{t}")))).collect();
    eprintln!(
        "{what}: largest input {input:.4e} J, worst |balance| {balance:.3e} J = {:.3e} of it; at the end {}",
        worst,
        at_end.join(", ")
    );
    closes_at(what, worst)
}

#[test]
fn the_bar_books_close_and_its_input_is_the_pulse_energy() {
    let scene = with_books("budget-bar", "scripts/paper/bar_lf_rv.dem", &[]);
    let o = run_scene(&scene, SMALL_BAR);
    let r = &o.recorder;
    closes("bar", r);
    // A velocity pulse v(t) driving a bar of impedance rho c A puts in
    // rho c A integral v^2 dt: for the raised cosine of peak M and length
    // T, rho c A M^2 (3/8) T (here A = 5 m x 1 m).
    let (rho, c, area, m, t) = (2500.0, 1000.0, 5.0, 0.5, 0.1);
    let exact = rho * c * area * m * m * 0.375 * t;
    let input = last(r, "E.work_drives");
    eprintln!("bar: the drive's work {input:.6e} J, closed form {exact:.6e} J ({:+.3e})", input / exact - 1.0);
    assert!((input / exact - 1.0).abs() < 0.01, "drive work {input} against {exact}");
    // The viscous end takes what came in, once the pulse has left.
    let absorbed = last(r, "E.absorbed");
    assert!((absorbed / input - 1.0).abs() < 1e-3, "absorbed {absorbed} of {input}");
}

#[test]
fn lamb_s_books_close_with_a_load_springs_and_absorbing_layers() {
    let scene = with_books("budget-lamb", "scripts/paper/lamb.dem", &[]);
    let o = run_scene(&scene, &["size=25", "T=0.1", "monitor_x=5", "duration=0.45"]);
    let r = &o.recorder;
    closes("Lamb", r);
    // The load's net work left the model through the layers and their closure.
    let out = last(r, "E.layers") + last(r, "E.absorbed") + last(r, "E.springs");
    let input = last(r, "E.input");
    assert!(out > 0.95 * input, "the layers and the closure took {out} of {input}");
    assert!(last(r, "E.layers") > 0.1 * input, "the layers took {}", last(r, "E.layers"));
}

#[test]
fn the_tunnel_s_books_close_with_free_field_sides_and_layers() {
    let scene = with_books("budget-tunnel", "scripts/paper/tunnel.dem", &[]);
    let o = run_scene(&scene, &["width=60", "height=60", "tunnel_r=5", "T=0.05", "duration=0.3"]);
    let r = &o.recorder;
    closes("tunnel", r);
    assert!(last(r, "E.work_inputs") > 0.0 && last(r, "E.layers") > 0.0);
}

#[test]
fn the_damped_site_s_books_close_in_both_forms() {
    let scene = with_books("budget-site", "scripts/site/layer_on_rock.dem", &["synthetic.AT2"]);
    let base = ["width=30", "H=20", "depth=30", "duration=3"];
    for form in [&["damping_form=rayleigh"][..], &["damping_form=constant", "f_xi1=0.3Hz", "f_xi2=30Hz", "xi_soil=0.03"]] {
        let o = run_with(&scene, &base, form);
        let r = &o.recorder;
        let worst = closes(&format!("site, {}", form[0]), r);
        // What the damping took is far beyond what the books miss: a
        // wrong dashpot or mechanism account would show.
        let damped = last(r, "E.damped");
        assert!(damped > 0.0 && worst * peak(r, "E.input") < 0.01 * damped, "damped {damped}, worst {worst}");
    }
}

fn demwave_cmd(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_demwave")).args(args).env("DEMWAVE_CACHE", own_cache_dir()).output().unwrap()
}

#[test]
fn the_books_are_the_same_bits_on_one_and_two_threads() {
    let scene = with_books("budget-threads", "scripts/paper/bar_lf_rv.dem", &[]);
    let dir = scene.parent().unwrap().to_path_buf();
    let histories = |threads: &str| {
        let out = dir.join(format!("t{threads}"));
        let mut args = vec!["run", scene.to_str().unwrap(), "--quiet", "--threads", threads, "--out", out.to_str().unwrap()];
        let sets: Vec<String> = SMALL_BAR.iter().map(|s| s.to_string()).collect();
        for s in &sets {
            args.extend(["--set", s]);
        }
        let o = demwave_cmd(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(Path::new(&out).join("histories.csv")).unwrap()
    };
    assert_eq!(histories("1"), histories("2"));
}

#[test]
fn a_stage_the_books_cannot_count_is_refused_by_name() {
    let dir = tmp_dir("budget-refused");
    // A callback may change anything: its stage is named.
    std::fs::write(dir.join("c.rhai"), "fn tick(sim) { }\n").unwrap();
    let text = "material rock {\n  density = 2500 kg/m3  E_c = 1e9 Pa\n  bond { E_b = 1e9 Pa }\n}\n\
                pack p { material = rock  box = (0, 0, 5, 5)  radius = 0.25 m }\n\
                callback c { script = \"c.rhai\"  function = tick }\n\
                monitor E { record = kinetic, balance }\nrun { duration = 0.01 s }\n";
    let path = write_scene(&dir, "callback.dem", text);
    let o = demwave_cmd(&["run", path.to_str().unwrap(), "--quiet", "--out", dir.join("out").to_str().unwrap()]);
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    eprintln!("callback: {}", e.trim());
    assert_eq!(o.status.code(), Some(2), "callback: {e}");
    assert!(e.contains("stage `callback c`") && e.contains("callback.dem:7:1"), "callback: {e}");
}

/// A granular column collapsing under gravity with friction 0.5: gravity's
/// work goes into motion and friction. Friction's account (the friction
/// force times the slip, per contact and step) is first order in dt where
/// the scheme's is second: the books close within 0.5 % at half the
/// shipped step's safety, and halving the step more than halves the gap.
#[test]
fn a_collapsing_column_s_books_close_with_friction() {
    let scene = with_books("budget-collapse", "scripts/verify/collapse.dem", &[]);
    let text = std::fs::read_to_string(&scene).unwrap();
    let worst_at = |safety: &str| {
        let path = write_scene(
            scene.parent().unwrap(),
            &format!("collapse_{safety}.dem"),
            &text.replace("safety = 0.5", &format!("safety = {safety}")),
        );
        let o = run_scene(&path, &[]);
        let r = &o.recorder;
        let (input, balance) = (peak(r, "E.input"), peak(r, "E.balance"));
        let friction = last(r, "E.friction");
        eprintln!(
            "collapse, safety {safety}: gravity's work {input:.4e} J, friction took {friction:.4e} J, worst |balance| {:.3e} of the input",
            balance / input
        );
        assert!(friction > 0.1 * input, "friction took {friction} of {input}");
        (balance / input, r.t.len())
    };
    let (coarse, _) = worst_at("0.5");
    let fine = closes_at("collapse, safety 0.25", worst_at("0.25").0);
    assert!(fine < coarse / 2.0, "halving the step took the gap from {coarse:.3e} to {fine:.3e}");
}

/// `worst` (a balance over the input), asserted within 0.5 %.
fn closes_at(what: &str, worst: f64) -> f64 {
    assert!(worst <= 0.005, "{what}: the books are out by {:.3} % of the input", 100.0 * worst);
    worst
}

/// The bar with a tensile strength and a free far end: the pulse comes
/// back as tension and breaks bonds; the strain energy they held goes to
/// `broken`.
#[test]
fn the_bar_s_books_close_as_its_bonds_break() {
    let dir = tmp_dir("budget-breaks");
    let text =
        std::fs::read_to_string(bar()).unwrap().replace("    radius_mult = 1", "    radius_mult = 1\n    tensile_strength = 0.8e6 Pa")
            + BOOKS;
    let scene = write_scene(&dir, "bar.dem", &text);
    let o = run_with(&scene, SMALL_BAR, &["right=free", "duration=0.7"]);
    let r = &o.recorder;
    closes("breaking bar", r);
    let broken = last(r, "E.broken");
    let count = o.world.bonds.broken_count();
    eprintln!("breaking bar: {count} bonds broke, holding {broken:.4e} J");
    assert!(count > 50 && broken > 0.1 * last(r, "E.input"), "{count} bonds broke, holding {broken}");
}

/// Under gravity, after a static stage: gravity's work and the static
/// reactions' (a stage the static stage puts in the plan after it was
/// compiled) go into the books, and the prestress is where they start.
#[test]
fn the_books_close_under_gravity_after_a_static_stage() {
    let dir = tmp_dir("budget-gravity");
    let from = root().join("scripts/site/layer_on_rock.dem");
    std::fs::copy(from.parent().unwrap().join("synthetic.AT2"), dir.join("synthetic.AT2")).unwrap();
    let text = std::fs::read_to_string(&from)
        .unwrap()
        .replace("run {", "gravity = (0, -9.81 m/s2)\nstatic { steps = 40000  ratio = 1e-6 }\nrun {")
        + BOOKS;
    let scene = write_scene(&dir, "layer_on_rock.dem", &text);
    let o = run_scene(&scene, &["width=30", "H=20", "depth=30", "duration=3"]);
    let r = &o.recorder;
    closes("site under gravity", r);
    let (gravity, reactions) = (last(r, "E.work_gravity"), last(r, "E.work_loads"));
    assert!(gravity != 0.0 && reactions != 0.0, "gravity {gravity}, reactions {reactions}");
    // The model starts prestressed: the books count from there.
    assert!(col(r, "E.strain")[0] > 0.0);
}
